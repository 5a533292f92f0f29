#pragma once
/// \file adapter.hpp
/// \brief The one place where the design loop meets the analysis (analysis/pipeline.hpp):
/// the problem at a design, the fixed rational fit, the vehicle, the loop matrix and the
/// gust system at a design, in any scalar (double, or ase::dual for the dual-number check).
///
/// Everything else in design/ talks to the analysis through these functions only, so a
/// change of the analysis entry points is one edit here.

#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "ase/analysis/pipeline.hpp"
#include "ase/core/scalar.hpp"
#include "ase/design/problem.hpp"
#include "ase/gust/response.hpp"
#include "ase/statespace/closed_loop.hpp"
#include "ase/statespace/derivatives.hpp"
#include "ase/statespace/plant.hpp"

namespace ase::design {

/// \brief What the design loop holds fixed: the rational approximation (the manual's
/// prescription: the fit of the baseline, never redone inside the loop), the control
/// wiring and the gust set-up of the problem.
struct Context {
  rfa::FitResult<double> fit;          ///< the approximation held fixed
  analysis::ControlWiring wiring;      ///< control elements as one system and its fixed connections
  bool has_gust = false;
  analysis::detail::GustSetup gust;    ///< filter, response rows, load rows (has_gust)
  std::string fit_source;              ///< "validated" (checked against p-k at the baseline) or "rfa"
};

/// \brief The fit the loop holds fixed: with validation on, the validated state-space model
/// of analysis::analyze at the initial design (flutter only); else the problem's "rfa" fit.
ASE_INLINE rfa::FitResult<double> baseline_fit(const DesignProblem& p, std::string* source = nullptr);

/// \brief The context of a design loop with the given fixed fit.
/// \throws ase::invalid_input from design::check or the control wiring
ASE_INLINE Context prepare(const DesignProblem& p, const rfa::FitResult<double>& fit, const std::string& source = "rfa");

/// \brief The analysis problem at design v: structure K, M, B, M_hc, M_Lh moved by the
/// structural variables, gain entries set by the gain variables, control-element entries by
/// the control variables; no design variables of its own.
ASE_INLINE analysis::Problem problem_at(const DesignProblem& p, const Eigen::VectorXd& v);

/// \brief The sweep case of the problem (its velocities, n_dev, density, Mach, semichord).
ASE_INLINE flutter::SweepCase sweep_case(const DesignProblem& p);

/// \brief A number for messages: the shortest decimal that reads back exactly.
ASE_INLINE std::string number(double x);

/// \brief The analysis' gust evaluation (7.20)-(7.28): plant, vehicle, gust loop (7.9), filter,
/// load rows, reduction and covariance of the problem at design v with the fixed fit.
using GustEvaluation = analysis::detail::GustEval;
ASE_INLINE GustEvaluation gust_evaluation(const DesignProblem& p, const Context& c, const Eigen::VectorXd& v);

/// \brief ∂A_1 and ∂C_1 of (7.20)-(7.22) for a structural or control variable at the design of
/// `e` (gust_evaluation, `c` the context at that design, `MLh` the design's M_Lh): (4.36) with
/// ∂M_hc, or the control system's slope, through the vehicle, the gust loop and the load rows
/// (with ∂M_Lh).
ASE_INLINE void gust_system_derivative(const DesignProblem& p, const Context& c, const GustEvaluation& e,
                                       const Variable& var, const Eigen::MatrixXd& MLh, Eigen::MatrixXd& dA1,
                                       Eigen::MatrixXd& dC1);

/// \brief The structure at design v (2.10)-(2.11): K_hh + Σ (v_i - v_b,i) dK_i, likewise M, B,
/// M_hc (2.29) and M_Lh (2.36).
template <class S>
modal::GeneralizedMatrices<S> structure_at(const DesignProblem& p, const Eigen::Matrix<S, Eigen::Dynamic, 1>& v) {
  modal::GeneralizedMatrices<S> g = p.analysis.structure.template cast<S>();
  for (size_t i = 0; i < p.variables.size(); ++i) {
    const Variable& d = p.variables[i];
    if (d.kind != VariableKind::structural) continue;
    const S h = v(Eigen::Index(i)) - S(d.baseline);
    if (d.dK.size()) g.Khh += h * d.dK.template cast<S>();
    if (d.dM.size()) g.Mhh += h * d.dM.template cast<S>();
    if (d.dB.size()) g.Bhh += h * d.dB.template cast<S>();
    if (d.dMhc.size()) g.Mhc += h * d.dMhc.template cast<S>();
    if (d.dMLh.size()) g.MLh += h * d.dMLh.template cast<S>();
  }
  return g;
}

/// \brief The gain matrix at design v (the problem's gains with the gain variables' entries).
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> gains_at(const DesignProblem& p,
                                                          const Eigen::Matrix<S, Eigen::Dynamic, 1>& v) {
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> G = p.analysis.gains.template cast<S>();
  for (size_t i = 0; i < p.variables.size(); ++i)
    if (p.variables[i].kind == VariableKind::gain) G(p.variables[i].row, p.variables[i].col) = v(Eigen::Index(i));
  return G;
}

/// \brief The aeroelastic plant (4.5) at velocity V on structure g with the fixed fit.
template <class S>
statespace::AeroelasticPlant<S> plant_at(const DesignProblem& p, const Context& c, const modal::GeneralizedMatrices<S>& g,
                             double V) {
  return statespace::aeroelastic_plant(g, c.fit.approximation, analysis::condition(p.analysis, V), p.analysis.sensors);
}

/// \brief Whether any variable is a control-element entry (VariableKind::control).
ASE_INLINE bool has_control_variables(const DesignProblem& p);

/// \brief The problem's control elements at design v: each control variable's entry set.
ASE_INLINE std::vector<statespace::ControlElement> control_at(const DesignProblem& p, const Eigen::VectorXd& v);

/// \brief The context at design v: `c` with the control wiring assembled from control_at(p, v)
/// (the same context when p has no control variables).
ASE_INLINE Context context_at(const DesignProblem& p, const Context& c, const Eigen::VectorXd& v);

/// \brief ∂ of the assembled control system (4.24) of the wiring of `c` per unit of the control
/// variable `var`'s entry. The pipeline's control system connects only splitting junctions (all
/// ones) to element inputs, so no algebraic loop closes through an element's D: A_c is the
/// block diagonal of the elements' A, B_c = blockdiag(B) S, C_c = blockdiag(C),
/// D_c = blockdiag(D) S with S the 0/1 sensor-to-input selection. The assembly is affine in
/// every entry and the slope is a unit entry (two when an element reads one sensor twice).
ASE_INLINE statespace::StateSpaceX<double> control_slope(const DesignProblem& p, const Context& c, const Variable& var);

/// \brief ∂ of the gain-open vehicle (4.28)-(4.29), (7.8) for a derivative `dc` of the control
/// system it was built from (its plant `pss` fixed): with the partitions of (4.26),
/// ∂A_v = [B_p2 ∂D_c22 C_p2, B_p2 ∂C_c2; ∂B_c2 C_p2, ∂A_c], ∂B_v = [0, B_p2 ∂D_c21; ∂B_c2 D_p2, ∂B_c1],
/// ∂C_v = [0, 0; ∂D_c12 C_p2, ∂C_c1], ∂D_v = [0, 0; ∂D_c12 D_p2, ∂D_c11] (D_p2 only on a plant
/// without actuators), ∂B_vw = [B_p2 ∂D_c22 C_G2; ∂B_c2 C_G2], ∂C_Gv = [0; ∂D_c12 C_G2].
/// The vehicle is affine in the control system, so this is exact for any step.
template <class S, class PSS>
statespace::VehicleDerivative<S> vehicle_control_derivative(const statespace::Vehicle<S>& v, const PSS& pss,
                                                            const statespace::StateSpaceX<double>& dc) {
  namespace sd = statespace::detail;
  using Mat = typename statespace::Vehicle<S>::Mat;
  std::vector<Eigen::Index> allx(static_cast<size_t>(v.nxc));
  for (Eigen::Index i = 0; i < v.nxc; ++i) allx[size_t(i)] = i;
  const Mat dAc = dc.A.template cast<S>();
  const Mat dBc1 = sd::pick(dc.B, allx, v.uc1).template cast<S>(), dBc2 = sd::pick(dc.B, allx, v.uc2).template cast<S>();
  const Mat dCc1 = sd::pick(dc.C, v.yc1, allx).template cast<S>(), dCc2 = sd::pick(dc.C, v.yc2, allx).template cast<S>();
  const Mat dDc11 = sd::pick(dc.D, v.yc1, v.uc1).template cast<S>(), dDc12 = sd::pick(dc.D, v.yc1, v.uc2).template cast<S>();
  const Mat dDc21 = sd::pick(dc.D, v.yc2, v.uc1).template cast<S>(), dDc22 = sd::pick(dc.D, v.yc2, v.uc2).template cast<S>();
  const Mat Cp = pss.C, Dp = pss.D;
  const Mat Cp2 = sd::pick_rows<Mat>(Cp, v.yp2);
  const Mat CG2 = sd::pick_rows<Mat>(Mat(Dp.rightCols(2 * v.ng)), v.yp2);
  const Eigen::Index nxp = v.nxp, nxc = v.nxc, nx = nxp + nxc, ny = v.outputs(), nu = v.inputs();
  const Eigen::Index np1 = Eigen::Index(v.yp1.size()), nu1 = Eigen::Index(v.up1.size());
  statespace::VehicleDerivative<S> d;
  d.dA = Mat::Zero(nx, nx);
  if (sd::has_entries(d.dA)) {
    d.dA.topLeftCorner(nxp, nxp) = v.Bp2 * (dDc22 * Cp2);
    d.dA.topRightCorner(nxp, nxc) = v.Bp2 * dCc2;
    d.dA.bottomLeftCorner(nxc, nxp) = dBc2 * Cp2;
    d.dA.bottomRightCorner(nxc, nxc) = dAc;
  }
  Mat Dp2;
  if (v.nu_ae > 0) Dp2 = sd::pick_cols<Mat>(sd::pick_rows<Mat>(Mat(Dp.leftCols(v.nc)), v.yp2), v.up1);
  d.dB = Mat::Zero(nx, nu);
  if (sd::has_entries(d.dB)) {
    d.dB.topRightCorner(nxp, nu - nu1) = v.Bp2 * dDc21;
    d.dB.bottomRightCorner(nxc, nu - nu1) = dBc1;
    if (v.nu_ae > 0) d.dB.bottomLeftCorner(nxc, nu1) = dBc2 * Dp2;
  }
  d.dC = Mat::Zero(ny, nx);
  if (sd::has_entries(d.dC)) {
    d.dC.bottomLeftCorner(ny - np1, nxp) = dDc12 * Cp2;
    d.dC.bottomRightCorner(ny - np1, nxc) = dCc1;
  }
  d.dD = Mat::Zero(ny, nu);
  if (sd::has_entries(d.dD)) {
    d.dD.bottomRightCorner(ny - np1, nu - nu1) = dDc11;
    if (v.nu_ae > 0) d.dD.bottomLeftCorner(ny - np1, nu1) = dDc12 * Dp2;
  }
  d.dBw = Mat::Zero(nx, 2 * v.ng);
  if (sd::has_entries(d.dBw)) {
    d.dBw.topRows(nxp) = v.Bp2 * (dDc22 * CG2);
    d.dBw.bottomRows(nxc) = dBc2 * CG2;
  }
  d.dCw = Mat::Zero(ny, 2 * v.ng);
  if (sd::has_entries(d.dCw)) d.dCw.bottomRows(ny - np1) = dDc12 * CG2;
  // the plant does not depend on the control system
  d.plant.dA = Mat::Zero(nxp, nxp);
  d.plant.dBw = Mat::Zero(nxp, 2 * v.ng);
  d.plant.dC = Mat::Zero(Cp.rows(), nxp);
  d.plant.dCw = Mat::Zero(Cp.rows(), 2 * v.ng);
  if (v.nu_ae > 0) {
    d.plant.dB = Mat::Zero(nxp, v.nc);
    d.plant.dD = Mat::Zero(Cp.rows(), v.nc);
  }
  return d;
}

namespace detail {
/// The vehicle at a design v in scalar S from the vehicle of the control system at the value
/// of v (the context at value_of(v)): each control variable adds (v_i - value_of(v_i)) times
/// its exact slope (vehicle_control_derivative), so dual numbers carry the element entries.
template <class S, class PSS>
void add_control_slopes(const DesignProblem& p, const Context& c, statespace::Vehicle<S>& veh, const PSS& pss,
                        const Eigen::Matrix<S, Eigen::Dynamic, 1>* v) {
  if constexpr (!std::is_same_v<S, double>) {
    if (!v) return;
    for (size_t i = 0; i < p.variables.size(); ++i) {
      const Variable& var = p.variables[i];
      if (var.kind != VariableKind::control) continue;
      const S h = (*v)(Eigen::Index(i)) - S(value_of((*v)(Eigen::Index(i))));
      const statespace::VehicleDerivative<S> d = vehicle_control_derivative(veh, pss, control_slope(p, c, var));
      veh.ss.A += h * d.dA;
      if (d.dB.size()) veh.ss.B += h * d.dB;
      veh.ss.C += h * d.dC;
      if (d.dD.size()) veh.ss.D += h * d.dD;
      if (veh.Bw.size()) veh.Bw += h * d.dBw;
      if (veh.Cw.size()) veh.Cw += h * d.dCw;
    }
  } else {
    (void)p, (void)c, (void)veh, (void)pss, (void)v;
  }
}
}  // namespace detail

/// \brief The gain-open vehicle (4.28)-(4.29) of a plant: on the augmented plant (4.14) when
/// the problem has actuators, as analysis::problem_vehicle builds it, with the control system
/// of `c` (the context at the design, context_at). With `v` (dual numbers): the control
/// variables' entries carried as in detail::add_control_slopes.
template <class S>
statespace::Vehicle<S> vehicle_of(const DesignProblem& p, const Context& c, const statespace::AeroelasticPlant<S>& pl,
                                  const Eigen::Matrix<S, Eigen::Dynamic, 1>* v = nullptr) {
  if (p.analysis.actuators.empty()) {
    statespace::Vehicle<S> veh = statespace::gain_open_vehicle(pl, c.wiring.control, c.wiring.fixed, c.wiring.options);
    detail::add_control_slopes(p, c, veh, pl.ss, v);
    return veh;
  }
  const statespace::AugmentedPlant<S> a = statespace::augmented_plant(pl, p.analysis.actuators);
  statespace::Vehicle<S> veh = statespace::gain_open_vehicle(a, c.wiring.control, c.wiring.fixed, c.wiring.options);
  detail::add_control_slopes(p, c, veh, a.ss, v);
  return veh;
}

/// \brief The system matrix of the loop at V: the plant's A (open) or Ā_v (4.33) closed by G
/// (closed); empty when the closed loop is ill posed. `v`: as for vehicle_of().
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> loop_matrix(const DesignProblem& p, const Context& c,
                                                             const modal::GeneralizedMatrices<S>& g,
                                                             const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& G,
                                                             double V, bool closed,
                                                             const Eigen::Matrix<S, Eigen::Dynamic, 1>* v = nullptr) {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  const statespace::AeroelasticPlant<S> pl = plant_at(p, c, g, V);
  if (!closed) return pl.ss.A;
  const statespace::ClosedLoop<S> cl = statespace::closed_loop(vehicle_of(p, c, pl, v), G);
  return cl.ok() ? Mat(cl.A) : Mat();
}

/// \brief The double data of the gust system at the design where it was evaluated: A_1 of
/// (7.20) and the section-load rows (7.22), so that the load rows at a nearby design are
/// L - W (A_1(v) - A_1)[ξ̇ rows] (they depend on the design only through ξ̈).
struct GustFrozen {
  Eigen::MatrixXd A1;  ///< A_1 of the full system (7.20)
  Eigen::MatrixXd L;   ///< load rows of C_1 (n_L x n_1), empty without loads
  Eigen::MatrixXd W;   ///< q b²/V² A_Lh(2) + M_Lh: the load rows' factor on ξ̈
  Eigen::MatrixXd MLh; ///< M_Lh at that design (a design moving M_Lh adds -ΔM_Lh ξ̈ to the load rows)
};

/// \brief The RMS of every gust output (7.28) at structure g and gains G, in scalar S: the
/// vehicle, the gust loop (7.9), the filter (7.20)-(7.21), the load rows, the reduction
/// (7.23)-(7.24) and the Lyapunov covariance, as analysis::detail::gust_eval computes them
/// in double. `status` receives the response's status; `v`: as for vehicle_of().
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> gust_rms(const DesignProblem& p, const Context& c,
                                             const modal::GeneralizedMatrices<S>& g,
                                             const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& G,
                                             const GustFrozen& frozen, Status& status,
                                             const Eigen::Matrix<S, Eigen::Dynamic, 1>* v = nullptr) {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  const analysis::detail::GustSetup& u = c.gust;
  const double V = p.analysis.gust->velocity;
  const statespace::AeroelasticPlant<S> pl = plant_at(p, c, g, V);
  const bool augmented = !p.analysis.actuators.empty();
  statespace::StateSpaceX<S> P;
  statespace::Vehicle<S> veh;
  if (augmented) {
    const statespace::AugmentedPlant<S> a = statespace::augmented_plant(pl, p.analysis.actuators);
    P = a.ss;
    veh = statespace::gain_open_vehicle(a, c.wiring.control, c.wiring.fixed, c.wiring.options);
    detail::add_control_slopes(p, c, veh, a.ss, v);
  } else {
    P = pl.ss;
    veh = statespace::gain_open_vehicle(pl, c.wiring.control, c.wiring.fixed, c.wiring.options);
    detail::add_control_slopes(p, c, veh, pl.ss, v);
  }
  const Eigen::Index n = veh.ss.A.rows(), nc = veh.ss.B.cols(), nw = veh.Bw.cols();
  // the vehicle with its gust columns (7.8): B = [B_v B_vw], D = [D_v C_Gv]
  Mat B(n, nc + nw), D(veh.ss.C.rows(), nc + nw);
  B << veh.ss.B, veh.Bw;
  D << veh.ss.D, veh.Cw;
  const Eigen::Index nz = Eigen::Index(u.sensor_rows.size() + u.control_rows.size());
  Mat Cz = Mat::Zero(nz, n), Dz = Mat::Zero(nz, nc + nw);
  Eigen::Index k = 0;
  for (Eigen::Index r : u.sensor_rows) {
    Cz.row(k).head(P.A.rows()) = P.C.row(r);
    Dz.row(k++) = P.D.row(r);
  }
  for (Eigen::Index j : u.control_rows) {
    Cz.row(k) = veh.ss.C.row(j);
    Dz.row(k++) = D.row(j);
  }
  Mat A = veh.ss.A, Bw = B.rightCols(nw), C = Cz, CG = Dz.rightCols(nw);
  if (G.size() > 0) {  // the loop u = G y closed by the kernel (7.9)
    const statespace::ClosedLoop<S> cl = statespace::closed_loop(veh.ss.A, veh.ss.B, veh.ss.C, veh.ss.D, G);
    if (!cl.ok()) {
      status = Status::ill_posed;
      return Eigen::Matrix<S, Eigen::Dynamic, 1>();
    }
    const Mat KC = cl.K * veh.ss.C, KD = cl.K * D.rightCols(nw);
    A = cl.A;
    Bw += cl.BGL * D.rightCols(nw);
    C += Dz.leftCols(nc) * KC;
    CG += Dz.leftCols(nc) * KD;
  }
  gust::GustSystem<S> sys = gust::augment(A, Bw, C, CG, u.filter);
  if (u.loads) {
    const Eigen::Index nh = pl.nh, n1 = sys.states();
    const Mat dA1 = sys.A - frozen.A1.template cast<S>();
    Mat L = frozen.L.template cast<S>() - frozen.W.template cast<S>() * dA1.middleRows(nh, nh);
    if (frozen.MLh.size() && g.MLh.size()) L -= (g.MLh - frozen.MLh.template cast<S>()) * sys.A.middleRows(nh, nh);
    Mat Ct(sys.C.rows() + L.rows(), n1);
    Ct << sys.C, L;
    sys.C = Ct;
  }
  if (p.analysis.gust->reduces()) {
    const gust::ReducedSystem<S> red = gust::reduce(sys, analysis::detail::rigid_body_reduction(*p.analysis.gust));
    if (red.status != Status::ok) {
      status = red.status;
      return Eigen::Matrix<S, Eigen::Dynamic, 1>();
    }
    const gust::GustResponse<S> r = gust::analyze(red.system);
    status = r.status;
    return r.rms;
  }
  const gust::GustResponse<S> r = gust::analyze(sys);
  status = r.status;
  return r.rms;
}

}  // namespace ase::design

#if !ASE_COMPILED
#include "ase/design/adapter-inl.hpp"
#endif
