#pragma once
/// \file evaluate-inl.hpp
/// \brief Definitions of <ase/design/evaluate.hpp> (core/config.hpp, `ASE_INLINE`).

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "ase/design/evaluate.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/flutter/sensitivity.hpp"
#include "ase/linalg/eigen_solver.hpp"
#include "ase/margins/siso_sensitivity.hpp"
#include "ase/statespace/derivatives.hpp"

namespace ase::design {

namespace detail {

ASE_INLINE bool natural_modes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M, Eigen::VectorXd& w2,
                              Eigen::MatrixXd& modes) {
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success || !M.allFinite()) return false;
  // positive definite to working precision: the smallest pivot of the Cholesky factor
  const Eigen::VectorXd d = Eigen::MatrixXd(llt.matrixL()).diagonal();
  if (!(d.minCoeff() > 1e-7 * d.maxCoeff())) return false;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  if (es.info() != Eigen::Success) return false;
  w2 = es.eigenvalues();
  modes = es.eigenvectors();  // M-orthonormal
  return true;
}

/// The SISO margins of one loop at one velocity and their sensitivities, shared by the gain
/// and phase margin rows of that loop.
struct SisoData {
  margins::SisoMargins<double> margins;
  bool has_sensitivities = false;
  margins::SisoSensitivities sensitivities;
};

/// The singular-value margins of the loop at one velocity (6.36)-(6.37): mimo_margins' set-up
/// (closed-loop check, grid, frequency response) is shared by every σ_min row at that velocity;
/// each minimum (loop point, matrix) is searched only when a row asks for it, as
/// margins::mimo_margins searches it.
struct MimoData {
  margins::detail::MimoSetup setup;
  std::map<std::pair<int, int>, margins::SigmaMinimum> minima;  ///< by (LoopPoint, ReturnMatrix)
};

/// The loop at one velocity with the derivatives of its matrices per design variable, and
/// what the rows at that velocity compute from it (each once, on first use).
struct LoopData {
  bool ok = true;
  std::string message;
  statespace::AeroelasticPlant<double> plant;
  statespace::Vehicle<double> vehicle;
  statespace::ClosedLoop<double> loop;
  Eigen::MatrixXd A;                                   ///< the loop matrix (plant A or Ā_v)
  std::vector<margins::VehicleDerivative> dvehicle;    ///< per variable (gain: empty = zero)
  std::vector<Eigen::MatrixXd> dA;                     ///< per variable: ∂A of the loop matrix
  std::optional<Eigen::VectorXcd> eigenvalues;         ///< of A
  std::map<std::pair<Eigen::Index, Eigen::Index>, SisoData> siso;  ///< by loop (input, output)
  std::optional<MimoData> mimo;
};

ASE_INLINE LoopData loop_data(const DesignProblem& p, const Context& c, const modal::GeneralizedMatrices<double>& g,
                              const Eigen::MatrixXd& G, double V, bool closed, bool gradients) {
  LoopData d;
  d.plant = plant_at(p, c, g, V);
  d.vehicle = vehicle_of(p, c, d.plant);
  if (G.size() > 0) {
    d.loop = statespace::closed_loop(d.vehicle, G);
    if (closed && !d.loop.ok()) {
      d.ok = false;
      d.message = d.loop.message;
      return d;
    }
  }
  d.A = closed ? d.loop.A : d.plant.ss.A;
  if (!gradients) return d;
  const Eigen::Index nh = d.plant.nh, nx = d.plant.ss.A.rows(), n = d.A.rows();
  // the plant the vehicle was built on (augmented by the actuators): built once for all
  // control variables
  std::optional<statespace::StateSpace<double>> vehicle_plant;
  for (const Variable& var : p.variables) {
    if (var.kind == VariableKind::structural) {
      const Eigen::MatrixXd dK = var.dK.size() ? var.dK : Eigen::MatrixXd::Zero(nh, nh);
      const Eigen::MatrixXd dM = var.dM.size() ? var.dM : Eigen::MatrixXd::Zero(nh, nh);
      // (4.36) and the vehicle's derivative (4.38)
      const Eigen::MatrixXd dAp2 = statespace::plant_derivative(d.plant, dK, dM, var.dMhc, var.dB);
      const statespace::VehicleDerivative<double> vd = statespace::vehicle_derivative(d.vehicle, dAp2);
      d.dvehicle.push_back({vd.dA, vd.dB, vd.dC, vd.dD});
      if (closed) {  // (4.34) through the kernel
        d.dA.push_back(statespace::closed_loop_matrix_derivative(d.loop, vd.dA, vd.dB, vd.dC, vd.dD, Eigen::MatrixXd()));
      } else {
        Eigen::MatrixXd dA = Eigen::MatrixXd::Zero(nx, nx);
        dA.middleRows(nh, nh) = dAp2.leftCols(nx);
        d.dA.push_back(std::move(dA));
      }
    } else if (var.kind == VariableKind::control) {
      // the vehicle is affine in the element's entry: its exact slope (adapter.hpp)
      if (!vehicle_plant)
        vehicle_plant = p.analysis.actuators.empty() ? d.plant.ss
                                                     : statespace::augmented_plant(d.plant, p.analysis.actuators).ss;
      statespace::VehicleDerivative<double> vd = vehicle_control_derivative(d.vehicle, *vehicle_plant, control_slope(p, c, var));
      for (Eigen::MatrixXd* m : {&vd.dB, &vd.dD})  // zero on the augmented plant: left out
        if ((m->array() == 0.0).all()) m->resize(0, 0);
      d.dvehicle.push_back({vd.dA, vd.dB, vd.dC, vd.dD});
      d.dA.push_back(closed ? statespace::closed_loop_matrix_derivative(d.loop, vd.dA, vd.dB, vd.dC, vd.dD, Eigen::MatrixXd())
                            : Eigen::MatrixXd(Eigen::MatrixXd::Zero(n, n)));
    } else {
      d.dvehicle.push_back({});
      d.dA.push_back(closed ? statespace::closed_loop_gain_derivative(d.loop, var.row, var.col) : Eigen::MatrixXd::Zero(n, n));
    }
  }
  return d;
}

/// The eigenvalues of the loop matrix, computed once per loop.
ASE_INLINE const Eigen::VectorXcd& loop_eigenvalues(LoopData& d) {
  if (!d.eigenvalues) d.eigenvalues = ase::linalg::RealEigenSolver().compute(d.A, false).eigenvalues();
  return *d.eigenvalues;
}

/// The SISO margins of loop (input, output) at the vehicle of `d` closed by G, computed once
/// per loop; with `sensitivities`, also (6.21)-(6.33) for the variables' vehicle derivatives.
ASE_INLINE SisoData& siso_data(LoopData& d, const Eigen::MatrixXd& G, Eigen::Index input, Eigen::Index output,
                               bool sensitivities) {
  const auto key = std::make_pair(input, output);
  auto it = d.siso.find(key);
  if (it == d.siso.end()) {
    SisoData x;
    x.margins = margins::siso_margins(d.vehicle.ss, G, input, output);
    it = d.siso.emplace(key, std::move(x)).first;
  }
  SisoData& x = it->second;
  if (sensitivities && !x.has_sensitivities && x.margins.status == Status::ok) {
    // d.dvehicle: the vehicle derivatives in variable order (gains: zero entries)
    x.sensitivities = margins::siso_margin_sensitivities(d.vehicle.ss, G, x.margins, d.dvehicle);
    x.has_sensitivities = true;
  }
  return x;
}

/// The minimum of σ(I - L) or σ(I - L⁻¹) at one loop point, as margins::mimo_margins finds it
/// (same grid, same search), with the closed-loop check once per velocity. `status` and
/// `message` receive the check's outcome; the minimum is meaningful when it is ok.
ASE_INLINE const margins::SigmaMinimum& sigma_minimum(LoopData& d, const Eigen::MatrixXd& G, margins::LoopPoint point,
                                                      margins::ReturnMatrix matrix, Status& status,
                                                      std::string& message) {
  const statespace::StateSpace<double>& veh = d.vehicle.ss;
  const margins::MimoOptions opt;  // mimo_margins' defaults: the same grid and search
  if (!d.mimo) d.mimo = MimoData{margins::detail::mimo_setup(veh, G, opt), {}};
  MimoData& m = *d.mimo;
  status = m.setup.status;
  message = m.setup.message;
  const auto key = std::make_pair(int(point), int(matrix));
  auto it = m.minima.find(key);
  if (it == m.minima.end()) {
    margins::SigmaMinimum s;
    if (m.setup.status == Status::ok)
      s = margins::detail::minimize_sigma(m.setup.response, veh.D, G, point, matrix, m.setup.grid, opt);
    it = m.minima.emplace(key, std::move(s)).first;
  }
  return it->second;
}

ASE_INLINE std::string num(double x) { return number(x); }

/// A row that could not be computed: violated (g = 1) or satisfied (g = -1), no derivative.
ASE_INLINE Row undefined_row(std::string label, size_t k, Eigen::Index nv, double value, Status s, std::string why) {
  Row r;
  r.label = std::move(label);
  r.constraint = k;
  r.value = value;
  r.gradient = Eigen::RowVectorXd::Zero(nv);
  r.smoothness = Smoothness::undefined;
  r.status = s;
  r.message = std::move(why);
  return r;
}

/// ∂g/∂v of a margin quantity q (g = 1 - q / required) from its derivatives by the vehicle
/// (structural and control variables) and by the gains.
ASE_INLINE Eigen::RowVectorXd margin_gradient(const DesignProblem& p, const Eigen::VectorXd& dq_structural,
                                              const Eigen::MatrixXd& dq_gains, double sign, double required) {
  const Eigen::Index nv = Eigen::Index(p.variables.size());
  Eigen::RowVectorXd gr = Eigen::RowVectorXd::Zero(nv);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Variable& var = p.variables[size_t(i)];
    // structural and control variables through the vehicle derivative, gains through dG
    const double dq = var.kind != VariableKind::gain ? (dq_structural.size() ? dq_structural(i) : 0.0)
                                                     : (dq_gains.size() ? dq_gains(var.row, var.col) : 0.0);
    gr(i) = -sign * dq / required;
  }
  return gr;
}

}  // namespace detail

ASE_INLINE Evaluation evaluate(const DesignProblem& p, const Context& c0, const Eigen::VectorXd& v,
                               const EvaluateOptions& o) {
  const char* where = "ase::design::evaluate";
  const Eigen::Index nv = Eigen::Index(p.variables.size());
  ASE_THROW_UNLESS(v.size() == nv, where << ": argument 'v' must hold " << nv << " design values; found " << v.size());
  ASE_THROW_UNLESS(v.allFinite(), where << ": argument 'v' must be finite");
  // the control system at the design (control-element variables), else the context as given
  std::optional<Context> moved;
  if (has_control_variables(p)) moved = context_at(p, c0, v);
  const Context& c = moved ? *moved : c0;
  const bool grad = o.gradients;
  Evaluation e;
  e.v = v;
  // ---- objective --------------------------------------------------------------
  e.objective_gradient = Eigen::VectorXd::Zero(nv);
  if (p.objective.custom) {
    e.objective = p.objective.custom(v, e.objective_gradient);
    ASE_THROW_UNLESS(e.objective_gradient.size() == nv,
                     where << ": the objective callable must write a gradient of size " << nv << "; found "
                           << e.objective_gradient.size());
  } else {
    e.objective = p.objective.mass0;
    for (Eigen::Index i = 0; i < nv; ++i) {
      const Variable& var = p.variables[size_t(i)];
      e.objective += var.mass * (v(i) - var.baseline);
      e.objective_gradient(i) = var.mass;
    }
  }
  const modal::GeneralizedMatrices<double> g = structure_at<double>(p, v);
  const Eigen::MatrixXd G = gains_at<double>(p, v);
  // ---- the structure: a design with a mass matrix that is not positive definite has no analysis
  Eigen::VectorXd w2;
  Eigen::MatrixXd modes;
  if (!detail::natural_modes(g.Khh, g.Mhh, w2, modes)) {
    e.status = Status::singular;
    std::ostringstream os;
    os << where << ": the mass matrix M_hh is not positive definite at the design v = [" << v.transpose()
       << "] (a structural variable moves it through zero: tighten its bounds)";
    e.message = os.str();
    return e;
  }
  // loops by velocity, each computed once per evaluation
  std::map<std::pair<double, bool>, detail::LoopData> loops;
  auto loop_at = [&](double V, bool closed) -> detail::LoopData& {
    const auto key = std::make_pair(V, closed);
    auto it = loops.find(key);
    if (it == loops.end()) it = loops.emplace(key, detail::loop_data(p, c, g, G, V, closed, grad)).first;
    return it->second;
  };
  // ---- gust (once, shared by its rows) --------------------------------------------
  bool gust_done = false;
  GustEvaluation ge;
  gust::GustSensitivity gsens;
  auto gust_eval = [&] {
    if (gust_done) return;
    gust_done = true;
    ge = gust_evaluation(p, c, v);
    if (ge.status != Status::ok) return;
    const Eigen::Index nh = ge.plant.nh, nz = Eigen::Index(c.gust.sensor_rows.size() + c.gust.control_rows.size());
    e.gust.A1 = ge.sys.A;
    if (c.gust.loads) {
      const double qd = ge.fc.dynamic_pressure(), V = ge.fc.velocity, b = ge.fc.semichord;
      e.gust.L = ge.sys.C.bottomRows(ge.sys.outputs() - nz);
      e.gust.W = qd * b * b / (V * V) * c.fit.approximation.ALh(2) + g.MLh;
      e.gust.MLh = g.MLh;
    }
    if (!grad) return;
    std::vector<Eigen::MatrixXd> dA(static_cast<size_t>(nv)), dC(static_cast<size_t>(nv));
    std::vector<Eigen::VectorXd> dB;
    const Eigen::Index n = ge.v.A.rows(), n1 = ge.sys.states(), nw = ge.m.B.cols() - ge.ncu;
    for (Eigen::Index i = 0; i < nv; ++i) {
      const Variable& var = p.variables[size_t(i)];
      if (var.kind != VariableKind::gain) {
        gust_system_derivative(p, c, ge, var, g.MLh, dA[size_t(i)], dC[size_t(i)]);
      } else {
        // a gain entry: ∂K = (I - G D)⁻¹ E (I - D G)⁻¹ in (7.9), through A, B_w, C and C_G
        Eigen::MatrixXd E = Eigen::MatrixXd::Zero(G.rows(), G.cols());
        E(var.row, var.col) = 1.0;
        const Eigen::MatrixXd dK = statespace::closed_loop_gain_factor_derivative(ge.loop.loop, Eigen::MatrixXd(), E);
        const Eigen::MatrixXd Bc = ge.m.B.leftCols(ge.ncu), Dw = ge.m.Dv.rightCols(nw), Dzc = ge.m.Dz.leftCols(ge.ncu);
        const Eigen::MatrixXd dKC = dK * ge.m.Cv, dKD = dK * Dw;
        Eigen::MatrixXd& a = dA[size_t(i)];
        Eigen::MatrixXd& cc = dC[size_t(i)];
        a.setZero(n1, n1);
        a.topLeftCorner(n, n) = Bc * dKC;
        a.topRightCorner(n, n1 - n) = (Bc * dKD) * c.gust.filter.C;
        cc.setZero(ge.sys.outputs(), n1);
        cc.topLeftCorner(nz, n) = Dzc * dKC;
        cc.topRightCorner(nz, n1 - n) = (Dzc * dKD) * c.gust.filter.C;
        if (c.gust.loads) cc.bottomRows(ge.sys.outputs() - nz) = -e.gust.W * a.middleRows(nh, nh);
      }
    }
    if (ge.reduced) {  // (7.24) moves with the zero-root eigenvector
      dB.resize(size_t(nv));
      for (size_t i = 0; i < size_t(nv); ++i) {
        Eigen::MatrixXd a, cc;
        gust::reduce_derivative(ge.red, ge.sys, dA[i], dC[i], a, dB[i], cc);
        dA[i] = std::move(a);
        dC[i] = std::move(cc);
      }
    }
    gsens = gust::sensitivity(ge.resp, ge.analysed(), dA, dC, dB);
  };

  for (size_t k = 0; k < p.constraints.size(); ++k) {
    const Constraint& con = p.constraints[k];
    const std::string base = con.name.empty() ? std::string(to_string(con.kind)) : con.name;
    switch (con.kind) {
      // ---- flutter damping (5.1)-(5.2) ------------------------------------------------
      case ConstraintKind::flutter_damping: {
        for (double V : con.velocities) {
          const std::string at = base + "[V=" + detail::num(V);
          detail::LoopData& d = loop_at(V, con.closed);
          const int nrows = con.roots > 0 ? con.roots : 1;
          if (!d.ok) {
            for (int t = 0; t < nrows; ++t)
              e.rows.push_back(detail::undefined_row(at + "]", k, nv, 1.0, Status::ill_posed, d.message));
            continue;
          }
          const Eigen::VectorXcd& ev = detail::loop_eigenvalues(d);
          std::vector<std::pair<double, std::complex<double>>> cand;  // (g, λ), Im λ > 0
          for (Eigen::Index i = 0; i < ev.size(); ++i) {
            const std::complex<double> l = ev(i);
            if (l.imag() > 1e-10 * std::max(1.0, std::abs(l))) cand.push_back({(l.real() / l.imag() - con.gamma_req) / con.gfact, l});
          }
          std::stable_sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
          auto root_row = [&](std::complex<double> l, Row& r, Eigen::RowVectorXd& gr) {
            const flutter::EigenPair pair = flutter::eigenvectors(d.A, l, 0);
            r.frozen.lambda.push_back(pair.lambda);
            r.frozen.vectors.push_back(pair.right);
            gr = Eigen::RowVectorXd::Zero(nv);
            if (pair.status != Status::ok) return false;
            if (grad) {
              const flutter::EigenvalueSensitivity s = flutter::eigenvalue_sensitivity(pair, d.dA);
              if (s.status != Status::ok) return false;
              gr = flutter::constraint_sensitivity(l, s.dlambda, con.gfact).transpose();  // (5.2)
            }
            return true;
          };
          if (con.roots > 0) {
            for (int t = 0; t < con.roots; ++t) {
              if (size_t(t) >= cand.size()) {
                e.rows.push_back(detail::undefined_row(at + ", root " + std::to_string(t + 1) + "]", k, nv, -1.0,
                                                       Status::no_crossing, "fewer complex roots than rows"));
                continue;
              }
              Row r;
              r.label = at + ", root " + std::to_string(t + 1) + "]";
              r.constraint = k;
              r.frozen.velocity = V;
              r.value = cand[size_t(t)].first;
              r.quantity = cand[size_t(t)].second.real() / cand[size_t(t)].second.imag();
              if (!root_row(cand[size_t(t)].second, r, r.gradient)) {
                r.smoothness = Smoothness::coalescence;
                r.message = "the root " + detail::num(cand[size_t(t)].second.real()) + " + " +
                            detail::num(cand[size_t(t)].second.imag()) +
                            "i is not simple (two roots coalesce): (5.18) is undefined, gradient zero";
              } else {
                const bool tie_up = t > 0 && cand[size_t(t) - 1].first - r.value < o.tie_tol;
                const bool tie_down = size_t(t) + 1 < cand.size() && r.value - cand[size_t(t) + 1].first < o.tie_tol;
                if (tie_up || tie_down) {
                  r.smoothness = Smoothness::switching;
                  r.message = "two roots tie for this row (|Δg| < " + detail::num(o.tie_tol) +
                              "): the row switches root, the gradient is that of one of them";
                }
              }
              e.rows.push_back(std::move(r));
            }
          } else {
            // KS = g_max + ln Σ exp(ρ (g_k - g_max)) / ρ, ∂KS = Σ w_k ∂g_k with w_k the normalized exponentials
            Row r;
            r.label = at + ", KS]";
            r.constraint = k;
            r.frozen.velocity = V;
            r.gradient = Eigen::RowVectorXd::Zero(nv);
            if (cand.empty()) {
              e.rows.push_back(detail::undefined_row(r.label, k, nv, -1.0, Status::no_crossing, "no complex roots"));
              continue;
            }
            const double gmax = cand.front().first;
            double sum = 0.0;
            for (const auto& x : cand) sum += std::exp(con.ks_rho * (x.first - gmax));
            r.value = gmax + std::log(sum) / con.ks_rho;
            r.quantity = cand.front().second.real() / cand.front().second.imag();
            for (const auto& x : cand) {
              const double w = std::exp(con.ks_rho * (x.first - gmax)) / sum;
              if (w < 1e-14) continue;
              Eigen::RowVectorXd gq;
              if (!root_row(x.second, r, gq)) {
                r.smoothness = Smoothness::coalescence;
                r.message = "a root of the aggregate is not simple (two roots coalesce): its term is left out";
              }
              r.frozen.weights.push_back(w);
              r.gradient += w * gq;
            }
            e.rows.push_back(std::move(r));
          }
        }
        break;
      }
      // ---- first flutter velocity >= required ------------------------------------------
      case ConstraintKind::flutter_velocity: {
        const double Vr = con.required_velocity;
        flutter::SweepCase sc = sweep_case(p);
        sc.loop = con.closed ? flutter::Loop::closed : flutter::Loop::open;
        const Eigen::Index n = loop_matrix<double>(p, c, g, G, p.analysis.velocities(0), con.closed).rows();
        if (n == 0) {
          e.rows.push_back(detail::undefined_row(base, k, nv, 1.0, Status::ill_posed,
                                                 "the closed loop is ill posed at the first sweep velocity"));
          break;
        }
        const flutter::FlutterSweep sw = flutter::flutter_sweep(
            [&](const FlightCondition& fc) {
              const Eigen::MatrixXd A = loop_matrix<double>(p, c, g, G, fc.velocity, con.closed);
              return A.size() ? A : Eigen::MatrixXd(Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN()));
            },
            sc);
        const flutter::InitialInstability u = flutter::initial_instability(sw);
        const Eigen::Index first = sw.first(flutter::CrossingKind::flutter);
        if (u.unstable) {
          Row r = detail::undefined_row(base, k, nv, 1.0 - u.velocity / Vr, Status::unstable,
                                        "unstable from the first sweep velocity " + detail::num(u.velocity) +
                                            ": V_f is below it");
          r.value = std::max(r.value, 1e-3);  // violated whatever the first velocity
          r.quantity = u.velocity;
          e.rows.push_back(std::move(r));
          break;
        }
        if (first < 0) {
          const double Vend = sw.conditions.empty() ? 0.0 : sw.conditions.back().velocity;
          Row r = detail::undefined_row(base, k, nv, 1.0 - Vend / Vr, Status::no_crossing,
                                        "no onset up to the last sweep velocity " + detail::num(Vend) +
                                            ": V_f > " + detail::num(Vend) + " is a bound, no derivative");
          r.quantity = Vend;
          e.rows.push_back(std::move(r));
          break;
        }
        const flutter::Crossing& cr = sw.crossings[size_t(first)];
        const double Vf = cr.speed(), wf = cr.omega();
        Row r;
        r.label = base;
        r.constraint = k;
        r.value = 1.0 - Vf / Vr;
        r.quantity = Vf;
        r.gradient = Eigen::RowVectorXd::Zero(nv);
        r.frozen.velocity = Vf;
        for (const flutter::Crossing& x : sw.crossings)
          if (&x != &cr && x.kind == flutter::CrossingKind::flutter && x.onset && x.branch != cr.branch &&
              std::abs(x.speed() - Vf) < 1e-3 * Vf) {
            r.smoothness = Smoothness::switching;
            r.message = "two branches become unstable within 0.1 % of V_f (" + detail::num(Vf) + ", " +
                        detail::num(x.speed()) + "): the first onset switches branch";
          }
        detail::LoopData& d = loop_at(Vf, con.closed);
        if (!d.ok) {
          e.rows.push_back(detail::undefined_row(base, k, nv, r.value, Status::ill_posed, d.message));
          break;
        }
        const Eigen::VectorXcd& ev = detail::loop_eigenvalues(d);
        Eigen::Index best = -1;
        for (Eigen::Index i = 0; i < ev.size(); ++i) {
          const std::complex<double> l = ev(i);
          if (l.imag() > 0 && (best < 0 || std::abs(l - std::complex<double>(0, wf)) <
                                               std::abs(ev(best) - std::complex<double>(0, wf))))
            best = i;
        }
        const flutter::EigenPair pair = flutter::eigenvectors(d.A, ev(best), 0);
        r.frozen.lambda.push_back(pair.lambda);
        r.frozen.vectors.push_back(pair.right);
        if (pair.status != Status::ok) {
          r.smoothness = Smoothness::coalescence;
          r.message = "the flutter root at V_f is not simple (a coalescence): dV_f/dv is undefined";
        } else if (grad) {
          // Re λ(V_f(v), v) = 0: dV_f/dv = -Re ∂λ/∂v / Re ∂λ/∂V, both by (5.18); ∂A/∂V by central differences
          const double h = 1e-6 * Vf;
          const Eigen::MatrixXd Ap = loop_matrix<double>(p, c, g, G, Vf + h, con.closed);
          const Eigen::MatrixXd Am = loop_matrix<double>(p, c, g, G, Vf - h, con.closed);
          std::vector<Eigen::MatrixXd> dA = {(Ap - Am) / (2 * h)};
          for (const Eigen::MatrixXd& x : d.dA) dA.push_back(x);
          const flutter::EigenvalueSensitivity s = flutter::eigenvalue_sensitivity(pair, dA);
          const double den = s.status == Status::ok ? s.dlambda(0).real() : 0.0;
          if (!(std::abs(den) > 0)) {
            r.smoothness = Smoothness::undefined;
            r.message = "the flutter root crosses the axis tangentially (Re ∂λ/∂V = 0): dV_f/dv is undefined";
          } else {
            r.frozen.dre_dV = den;
            for (Eigen::Index i = 0; i < nv; ++i) r.gradient(i) = s.dlambda(i + 1).real() / den / Vr;
          }
        }
        e.rows.push_back(std::move(r));
        break;
      }
      // ---- SISO gain and phase margins (ch. 6) ------------------------------------------
      case ConstraintKind::gain_margin:
      case ConstraintKind::phase_margin: {
        const bool gain = con.kind == ConstraintKind::gain_margin;
        const std::string label = base + "[V=" + detail::num(con.velocity) + ", loop " + std::to_string(con.input) +
                                  "," + std::to_string(con.output) + "]";
        detail::LoopData& d = loop_at(con.velocity, true);
        if (!d.ok) {
          e.rows.push_back(detail::undefined_row(label, k, nv, 1.0, Status::ill_posed, d.message));
          break;
        }
        const detail::SisoData& sd = detail::siso_data(d, G, con.input, con.output, grad);
        const margins::SisoMargins<double>& m = sd.margins;
        if (m.status != Status::ok) {
          e.rows.push_back(detail::undefined_row(label, k, nv, 1.0, m.status, "the margins are undefined: " + m.message));
          break;
        }
        const double qu = detail::margin_quantity(m, gain, 0), ql = detail::margin_quantity(m, gain, 1);
        if (!std::isfinite(qu) && !std::isfinite(ql)) {
          Row r = detail::undefined_row(label, k, nv, -1.0, Status::no_crossing,
                                        std::string("no ") + (gain ? "phase" : "gain") + " crossover: the margin is infinite");
          r.quantity = std::numeric_limits<double>::infinity();
          e.rows.push_back(std::move(r));
          break;
        }
        Row r;
        r.label = label;
        r.constraint = k;
        r.frozen.velocity = con.velocity;
        r.frozen.pick = qu <= ql ? 0 : 1;
        r.quantity = std::min(qu, ql);
        r.value = 1.0 - r.quantity / con.required;
        r.gradient = Eigen::RowVectorXd::Zero(nv);
        if (std::isfinite(qu) && std::isfinite(ql) && std::abs(qu - ql) / con.required < o.tie_tol) {
          r.smoothness = Smoothness::switching;
          r.message = "the upper and the lower margin tie: the row switches between them";
        }
        if (gain) {  // another crossover of (nearly) the same margin: the minimum switches crossing
          const int idx = r.frozen.pick == 0 ? m.gm_upper_index : m.gm_lower_index;
          for (size_t q = 0; q < m.phase_crossovers.size(); ++q) {
            const margins::PhaseCrossover<double>& pc = m.phase_crossovers[q];
            if (int(q) == idx || !pc.positive()) continue;
            const double other = r.frozen.pick == 0 ? pc.gain_margin_db : -pc.gain_margin_db;
            if (other > 0 && std::abs(other - r.quantity) / con.required < o.tie_tol) {
              r.smoothness = Smoothness::switching;
              r.message = "two phase crossovers give the same gain margin: the row switches crossover";
            }
          }
        } else {  // another gain crossover of (nearly) the same phase margin on the same side
          const int idx = r.frozen.pick == 0 ? m.pm_upper_index : m.pm_lower_index;
          for (size_t q = 0; q < m.gain_crossovers.size(); ++q) {
            if (int(q) == idx) continue;
            const double ph = m.gain_crossovers[q].phase_deg;
            if ((r.frozen.pick == 0) != (ph >= 0)) continue;
            if (std::abs(std::abs(ph) - r.quantity) / con.required < o.tie_tol) {
              r.smoothness = Smoothness::switching;
              r.message = "two gain crossovers give the same phase margin (omega = " +
                          detail::num(m.gain_crossovers[size_t(idx)].omega) + ", " +
                          detail::num(m.gain_crossovers[q].omega) + "): the row switches crossover";
            }
          }
        }
        if (grad) {
          const margins::SisoSensitivities& s = sd.sensitivities;
          const bool up = r.frozen.pick == 0;
          const Eigen::VectorXd& dv = gain ? (up ? s.gm_upper_db_dv : s.gm_lower_db_dv) : (up ? s.pm_upper_deg_dv : s.pm_lower_deg_dv);
          const Eigen::MatrixXd& dG = gain ? (up ? s.gm_upper_db_dG : s.gm_lower_db_dG) : (up ? s.pm_upper_deg_dG : s.pm_lower_deg_dG);
          r.gradient = detail::margin_gradient(p, dv, dG, up ? 1.0 : -1.0, con.required);
          if (s.status != Status::ok) {
            r.smoothness = Smoothness::coalescence;
            r.message = s.message;
          }
        }
        if (r.value < -1.0) {  // the floor: continuous with the infinite margin of a loop without crossover
          r.value = -1.0;
          r.gradient.setZero();
          r.smoothness = Smoothness::smooth;  // constant near the design, whichever crossover sets the margin
          r.message = "the margin is above twice the requirement: the row is floored at g = -1";
        }
        e.rows.push_back(std::move(r));
        break;
      }
      // ---- MIMO singular-value margin (6.36)-(6.38) ----------------------------------------
      case ConstraintKind::sigma_min: {
        const std::string label = base + "[V=" + detail::num(con.velocity) + ", " +
                                  (con.point == margins::LoopPoint::input ? "input" : "output") + ", " +
                                  (con.matrix == margins::ReturnMatrix::return_difference ? "I-L" : "I-1/L") + "]";
        detail::LoopData& d = loop_at(con.velocity, true);
        if (!d.ok) {
          e.rows.push_back(detail::undefined_row(label, k, nv, 1.0, Status::ill_posed, d.message));
          break;
        }
        Status ms = Status::ok;
        std::string mmsg;
        const margins::SigmaMinimum& at = detail::sigma_minimum(d, G, con.point, con.matrix, ms, mmsg);
        if (ms != Status::ok) {
          e.rows.push_back(detail::undefined_row(label, k, nv, 1.0, ms, "the margins are undefined: " + mmsg));
          break;
        }
        Row r;
        r.label = label;
        r.constraint = k;
        r.frozen.velocity = con.velocity;
        r.frozen.sigma = at;
        r.quantity = at.sigma;
        r.value = 1.0 - at.sigma / con.required;
        r.gradient = Eigen::RowVectorXd::Zero(nv);
        r.status = at.status;
        if (std::isfinite(at.runner_up) && (at.runner_up - at.sigma) / con.required < o.tie_tol) {
          r.smoothness = Smoothness::switching;
          r.message = "two local minima over frequency tie (omega = " + detail::num(at.omega) + ", " +
                      detail::num(at.runner_up_omega) + ", sigma " + detail::num(at.sigma) + ", " +
                      detail::num(at.runner_up) + "): the row switches minimum";
        }
        if (grad && at.status == Status::ok) {
          const margins::SigmaSensitivity s =
              margins::sigma_sensitivity(d.vehicle.ss, G, at, con.point, con.matrix, d.dvehicle);
          r.gradient = detail::margin_gradient(p, s.dv, s.dG, 1.0, con.required);
          if (s.status != Status::ok) {
            r.smoothness = Smoothness::undefined;
            r.message = "L is singular at the minimum: (6.38) of I - L^-1 is undefined";
          }
        }
        e.rows.push_back(std::move(r));
        break;
      }
      // ---- gust RMS (7.28)-(7.30) ---------------------------------------------------------
      case ConstraintKind::gust_rms: {
        gust_eval();
        const std::string label = base + "[" + con.gust_output + "]";
        if (ge.status != Status::ok) {
          e.rows.push_back(detail::undefined_row(label, k, nv, 1.0, ge.status, "no gust RMS: " + ge.message));
          break;
        }
        const auto it = std::find(c.gust.names.begin(), c.gust.names.end(), con.gust_output);
        const Eigen::Index j = Eigen::Index(it - c.gust.names.begin());
        Row r;
        r.label = label;
        r.constraint = k;
        r.frozen.index = j;
        r.quantity = ge.resp.rms(j);
        r.value = r.quantity / con.allowable - 1.0;
        r.gradient = Eigen::RowVectorXd::Zero(nv);
        if (grad) {
          r.gradient = gsens.d_rms.row(j) / con.allowable;
          if (gsens.status != Status::ok) {
            r.smoothness = Smoothness::undefined;
            r.message = std::string("the sensitivity solves (7.30): status ") + to_string(gsens.status);
          }
        }
        e.rows.push_back(std::move(r));
        break;
      }
      // ---- natural frequencies (2.20) -------------------------------------------------------
      case ConstraintKind::frequency: {
        const Eigen::Index j = con.mode;
        const double l = w2(j), w = std::sqrt(std::max(l, 0.0));
        const Eigen::VectorXd phi = modes.col(j);
        Eigen::RowVectorXd dw = Eigen::RowVectorXd::Zero(nv);
        for (Eigen::Index i = 0; i < nv; ++i) {
          const Variable& var = p.variables[size_t(i)];
          if (var.kind != VariableKind::structural || w <= 0) continue;
          double dl = 0.0;  // φᵀ (∂K - λ ∂M) φ with φᵀ M φ = 1
          if (var.dK.size()) dl += phi.dot(var.dK * phi);
          if (var.dM.size()) dl -= l * phi.dot(var.dM * phi);
          dw(i) = dl / (2 * w);
        }
        const double scale = std::max(1e-300, w2.cwiseAbs().maxCoeff());
        const bool repeated = (j > 0 && std::abs(l - w2(j - 1)) < 1e-8 * scale) ||
                              (j + 1 < w2.size() && std::abs(w2(j + 1) - l) < 1e-8 * scale);
        for (int side = 0; side < 2; ++side) {
          const double bound = side == 0 ? con.lower : con.upper;
          if (!(bound > 0)) continue;
          Row r;
          r.label = base + "[mode " + std::to_string(j) + (side == 0 ? " >= " : " <= ") + detail::num(bound) + "]";
          r.constraint = k;
          r.quantity = w;
          r.frozen.index = j;
          r.frozen.upper = side == 1;
          r.frozen.lambda.push_back(std::complex<double>(l, 0.0));
          r.frozen.vectors.push_back(phi.cast<std::complex<double>>());
          r.value = side == 0 ? 1.0 - w / bound : w / bound - 1.0;
          r.gradient = (side == 0 ? -1.0 : 1.0) / bound * dw;
          if (w <= 0) {
            r.smoothness = Smoothness::undefined;
            r.message = "a rigid-body mode (ω = 0): dω/dv is undefined";
          } else if (repeated) {
            r.smoothness = Smoothness::coalescence;
            r.message = "a repeated natural frequency: the modes switch, dω/dv is one-sided";
          }
          e.rows.push_back(std::move(r));
        }
        break;
      }
    }
  }
  for (const Row& r : e.rows)
    if (r.status != Status::ok && r.status != Status::no_crossing && e.status == Status::ok) {
      e.status = r.status;
      e.message = r.label + ": status " + to_string(r.status) + (r.message.empty() ? "" : ": " + r.message);
    }
  return e;
}

}  // namespace ase::design
