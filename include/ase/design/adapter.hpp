#pragma once
/// \file adapter.hpp
/// \brief The one place where the design loop meets the analysis (analysis/pipeline.hpp):
/// the problem at a design, the fixed rational fit, the vehicle, the loop matrix and the
/// gust system at a design, in any scalar (double, or ase::dual for the dual-number check).
///
/// Everything else in design/ talks to the analysis through these functions only, so a
/// change of the analysis entry points is one edit here.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/analysis/pipeline.hpp"
#include "ase/core/scalar.hpp"
#include "ase/design/problem.hpp"
#include "ase/gust/response.hpp"
#include "ase/statespace/closed_loop.hpp"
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

/// \brief The analysis problem at design v: structure K, M, B moved by the structural
/// variables, gain entries set by the gain variables; no design variables of its own.
ASE_INLINE analysis::Problem problem_at(const DesignProblem& p, const Eigen::VectorXd& v);

/// \brief The sweep case of the problem (its velocities, n_dev, density, Mach, semichord).
ASE_INLINE flutter::SweepCase sweep_case(const DesignProblem& p);

/// \brief A number for messages: the shortest decimal that reads back exactly.
ASE_INLINE std::string number(double x);

/// \brief The analysis' gust evaluation (7.20)-(7.28): plant, vehicle, gust loop (7.9), filter,
/// load rows, reduction and covariance of the problem at design v with the fixed fit.
using GustEvaluation = analysis::detail::GustEval;
ASE_INLINE GustEvaluation gust_evaluation(const DesignProblem& p, const Context& c, const Eigen::VectorXd& v);

/// \brief ∂A_1 and ∂C_1 of (7.20)-(7.22) for a structural variable at the design of `e`
/// (gust_evaluation): (4.36) through the vehicle, the gust loop and the load rows.
ASE_INLINE void gust_system_derivative(const DesignProblem& p, const Context& c, const GustEvaluation& e,
                                       const Variable& var, Eigen::MatrixXd& dA1, Eigen::MatrixXd& dC1);

/// \brief The structure at design v (2.10)-(2.11): K_hh + Σ (v_i - v_b,i) dK_i, likewise M, B.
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

/// \brief The gain-open vehicle (4.28)-(4.29) of a plant: on the augmented plant (4.14) when
/// the problem has actuators, as analysis::problem_vehicle builds it.
template <class S>
statespace::Vehicle<S> vehicle_of(const DesignProblem& p, const Context& c, const statespace::AeroelasticPlant<S>& pl) {
  if (p.analysis.actuators.empty())
    return statespace::gain_open_vehicle(pl, c.wiring.control, c.wiring.fixed, c.wiring.options);
  return statespace::gain_open_vehicle(statespace::augmented_plant(pl, p.analysis.actuators), c.wiring.control, c.wiring.fixed,
                           c.wiring.options);
}

/// \brief The system matrix of the loop at V: the plant's A (open) or Ā_v (4.33) closed by G
/// (closed); empty when the closed loop is ill posed.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> loop_matrix(const DesignProblem& p, const Context& c,
                                                             const modal::GeneralizedMatrices<S>& g,
                                                             const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& G,
                                                             double V, bool closed) {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  const statespace::AeroelasticPlant<S> pl = plant_at(p, c, g, V);
  if (!closed) return pl.ss.A;
  const statespace::ClosedLoop<S> cl = statespace::closed_loop(vehicle_of(p, c, pl), G);
  return cl.ok() ? Mat(cl.A) : Mat();
}

/// \brief The double data of the gust system at the design where it was evaluated: A_1 of
/// (7.20) and the section-load rows (7.22), so that the load rows at a nearby design are
/// L - W (A_1(v) - A_1)[ξ̇ rows] (they depend on the design only through ξ̈).
struct GustFrozen {
  Eigen::MatrixXd A1;  ///< A_1 of the full system (7.20)
  Eigen::MatrixXd L;   ///< load rows of C_1 (n_L x n_1), empty without loads
  Eigen::MatrixXd W;   ///< q b²/V² A_Lh(2) + M_Lh: the load rows' factor on ξ̈
};

/// \brief The RMS of every gust output (7.28) at structure g and gains G, in scalar S: the
/// vehicle, the gust loop (7.9), the filter (7.20)-(7.21), the load rows, the reduction
/// (7.23)-(7.24) and the Lyapunov covariance, as analysis::detail::gust_eval computes them
/// in double. `status` receives the response's status.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> gust_rms(const DesignProblem& p, const Context& c,
                                             const modal::GeneralizedMatrices<S>& g,
                                             const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& G,
                                             const GustFrozen& frozen, Status& status) {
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
  } else {
    P = pl.ss;
    veh = statespace::gain_open_vehicle(pl, c.wiring.control, c.wiring.fixed, c.wiring.options);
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
