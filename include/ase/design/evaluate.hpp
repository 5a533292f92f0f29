#pragma once
/// \file evaluate.hpp
/// \brief One design evaluation: the objective, every constraint row g <= 0 and the
/// Jacobian from the analytic sensitivities with the rational approximation held fixed
/// (flutter (5.18), (5.2); dV_f/dv from (5.18) on the onset; SISO margins (6.21)-(6.33);
/// σ_min (6.38); gust RMS (7.29)-(7.30); natural frequencies from the symmetric eigenproblem
/// of (2.20)). Where a row's derivative does not exist (two roots that tie for the most
/// critical, a coalescence of two roots, a margin that switches crossing) the row says so
/// in `smoothness`; the gradient is then the one-sided one of the root it picked.
///
/// row_values<S>() recomputes every row in any scalar with the discrete choices of an
/// evaluation frozen (which root, which crossing, which frequency): with S = ase::dual it
/// gives the dual-number leg of the three-way Jacobian check (tests/design).

#include <cmath>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/design/adapter.hpp"
#include "ase/design/problem.hpp"
#include "ase/flutter/eigenvectors.hpp"
#include "ase/margins/mimo.hpp"
#include "ase/margins/siso.hpp"

namespace ase::design {

/// \brief Whether a row is differentiable at the design.
enum class Smoothness {
  smooth,       ///< the gradient is the derivative
  switching,    ///< two candidates tie (roots, crossings, margins): only one-sided derivatives
  coalescence,  ///< the root is not simple (two roots coalesce, (5.18) undefined): gradient zero
  undefined     ///< no derivative: the quantity is a bound (no onset in the sweep) or not computed
};
/// \brief A short lowercase name of a smoothness.
inline const char* to_string(Smoothness s) noexcept {
  switch (s) {
    case Smoothness::smooth: return "smooth";
    case Smoothness::switching: return "switching";
    case Smoothness::coalescence: return "coalescence";
    case Smoothness::undefined: return "undefined";
  }
  return "?";
}

/// \brief The discrete choices of a row (for row_values()).
struct Frozen {
  double velocity = 0.0;                       ///< where the row was computed
  std::vector<std::complex<double>> lambda;    ///< the root(s) used (flutter, frequency)
  std::vector<Eigen::VectorXcd> vectors;       ///< their right eigenvectors
  std::vector<double> weights;                 ///< KS weights of the roots (flutter_damping, roots = 0)
  double dre_dV = 0.0;                         ///< ∂Re λ/∂V at the onset (flutter_velocity)
  int pick = 0;                                ///< margins: 0 the upper, 1 the lower margin
  margins::SigmaMinimum sigma;                 ///< sigma_min: the minimum used
  Eigen::Index index = 0;                      ///< gust: the output; frequency: the mode
  bool upper = false;                          ///< frequency: the upper bound's row
};

/// \brief One constraint row g <= 0.
struct Row {
  std::string label;        ///< e.g. "flutter_damping[V=2.5, root 1]"
  size_t constraint = 0;    ///< index into DesignProblem::constraints
  double value = 0.0;       ///< g
  Eigen::RowVectorXd gradient;  ///< ∂g/∂v (size n_v)
  Smoothness smoothness = Smoothness::smooth;
  Status status = Status::ok;   ///< the analysis status behind the row
  std::string message;          ///< why, when not smooth or not ok
  double quantity = 0.0;        ///< the physical value (γ, V_f, GM dB, PM deg, σ, RMS, ω)
  Frozen frozen;
};

/// \brief Options of evaluate().
struct EvaluateOptions {
  bool gradients = true;   ///< false: values only
  /// Two candidates whose values differ by less than this (in g) are a tie: `switching`.
  double tie_tol = 1e-6;
};

/// \brief The result of one evaluation.
struct Evaluation {
  Status status = Status::ok;  ///< singular: the mass matrix is not positive definite (nothing else computed)
  std::string message;
  Eigen::VectorXd v;           ///< the design
  double objective = 0.0;
  Eigen::VectorXd objective_gradient;
  std::vector<Row> rows;
  GustFrozen gust;             ///< the gust system's double data (row_values)
  /// g of every row.
  Eigen::VectorXd values() const {
    Eigen::VectorXd g(Eigen::Index(rows.size()));
    for (size_t k = 0; k < rows.size(); ++k) g(Eigen::Index(k)) = rows[k].value;
    return g;
  }
  /// The Jacobian, one row per constraint row.
  Eigen::MatrixXd jacobian() const {
    Eigen::MatrixXd J(Eigen::Index(rows.size()), v.size());
    for (size_t k = 0; k < rows.size(); ++k) J.row(Eigen::Index(k)) = rows[k].gradient;
    return J;
  }
  /// max(0, max g).
  double max_violation() const {
    double m = 0.0;
    for (const Row& r : rows) m = std::max(m, r.value);
    return m;
  }
};

/// \brief The objective, every constraint row and (with options.gradients) the Jacobian at v.
/// \throws ase::invalid_input for a design vector of the wrong size or not finite
ASE_INLINE Evaluation evaluate(const DesignProblem& p, const Context& c, const Eigen::VectorXd& v,
                               const EvaluateOptions& options = {});

namespace detail {
/// The natural frequencies squared (ascending) and M-orthonormal modes of (K, M); false when
/// M is not positive definite.
ASE_INLINE bool natural_modes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M, Eigen::VectorXd& w2,
                              Eigen::MatrixXd& modes);

/// g of a SISO margin row from the margins (quantity: GM dB or PM deg; pick 0 upper, 1 lower).
template <class S>
S margin_quantity(const margins::SisoMargins<S>& m, bool gain, int pick) {
  if (gain) return pick == 0 ? m.gm_upper_db : S(-m.gm_lower_db);
  return pick == 0 ? m.pm_upper_deg : S(-m.pm_lower_deg);
}
}  // namespace detail

/// \brief Every row of `at` recomputed at v in scalar S with the discrete choices of `at`
/// frozen: flutter roots by one Newton step on the frozen eigenpair (exact first derivatives
/// in dual numbers), the onset's velocity by the implicit function theorem on Re λ = 0,
/// SISO margins by siso_margins in S (the frozen side), σ_min at the frozen minimum
/// (margins::sigma_at), gust RMS by the whole gust pipeline in S, frequencies by one Newton
/// step on M⁻¹K; a control-element variable through the vehicle's exact slope in its entry
/// (vehicle_of with v). A row whose status is not ok, or is undefined or a coalescence, returns its
/// value as a constant.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> row_values(const DesignProblem& p, const Context& c0, const Evaluation& at,
                                               const Eigen::Matrix<S, Eigen::Dynamic, 1>& v) {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using std::exp;
  using std::log;
  using std::sqrt;
  const modal::GeneralizedMatrices<S> g = structure_at<S>(p, v);
  const Mat G = gains_at<S>(p, v);
  // control-element variables: the control system at the value of v, their entries carried
  // by the vehicle's exact slope (adapter.hpp)
  std::optional<Context> moved;
  if (has_control_variables(p)) moved = context_at(p, c0, Eigen::VectorXd(value_of(v)));
  const Context& c = moved ? *moved : c0;
  const Vec* pv = &v;
  Vec out(Eigen::Index(at.rows.size()));
  auto damping_g = [&](const Mat& A, const Constraint& k, std::complex<double> l0, const Eigen::VectorXcd& x0) -> S {
    const flutter::EigenpairStep<S> st = flutter::eigenpair_newton_step(A, l0, x0);
    return (st.re / st.im - S(k.gamma_req)) / S(k.gfact);
  };
  for (size_t r = 0; r < at.rows.size(); ++r) {
    const Row& row = at.rows[r];
    const Constraint& k = p.constraints[row.constraint];
    const Frozen& f = row.frozen;
    if (row.status != Status::ok || row.smoothness == Smoothness::undefined ||
        row.smoothness == Smoothness::coalescence) {
      out(Eigen::Index(r)) = S(row.value);
      continue;
    }
    switch (k.kind) {
      case ConstraintKind::flutter_damping: {
        const Mat A = loop_matrix<S>(p, c, g, G, f.velocity, k.closed, pv);
        if (k.roots > 0) {
          out(Eigen::Index(r)) = damping_g(A, k, f.lambda[0], f.vectors[0]);
        } else {  // KS over the frozen roots
          std::vector<S> gs;
          double gmax = -std::numeric_limits<double>::infinity();
          for (size_t q = 0; q < f.lambda.size(); ++q) {
            gs.push_back(damping_g(A, k, f.lambda[q], f.vectors[q]));
            gmax = std::max(gmax, double(value_of(gs.back())));
          }
          S sum = S(0);
          for (const S& x : gs) sum += exp(S(k.ks_rho) * (x - S(gmax)));
          out(Eigen::Index(r)) = S(gmax) + log(sum) / S(k.ks_rho);
        }
        break;
      }
      case ConstraintKind::flutter_velocity: {
        const Mat A = loop_matrix<S>(p, c, g, G, f.velocity, k.closed, pv);
        const flutter::EigenpairStep<S> st = flutter::eigenpair_newton_step(A, f.lambda[0], f.vectors[0]);
        const S Vf = S(f.velocity) - st.re / S(f.dre_dV);
        out(Eigen::Index(r)) = S(1) - Vf / S(k.required_velocity);
        break;
      }
      case ConstraintKind::gain_margin:
      case ConstraintKind::phase_margin: {
        const statespace::Vehicle<S> veh = vehicle_of(p, c, plant_at(p, c, g, k.velocity), pv);
        const margins::SisoMargins<S> m = margins::siso_margins(veh.ss, G, k.input, k.output);
        const S q = detail::margin_quantity(m, k.kind == ConstraintKind::gain_margin, f.pick);
        const S gq = S(1) - q / S(k.required);
        out(Eigen::Index(r)) = value_of(gq) < -1.0 ? S(-1) : gq;
        break;
      }
      case ConstraintKind::sigma_min: {
        const statespace::Vehicle<S> veh = vehicle_of(p, c, plant_at(p, c, g, k.velocity), pv);
        const S s = margins::sigma_at(veh.ss, G, f.sigma, k.point, k.matrix);
        out(Eigen::Index(r)) = S(1) - s / S(k.required);
        break;
      }
      case ConstraintKind::gust_rms: {
        Status st = Status::ok;
        const Vec rms = gust_rms<S>(p, c, g, G, at.gust, st, pv);
        out(Eigen::Index(r)) = st == Status::ok ? S(rms(f.index) / S(k.allowable) - S(1)) : S(row.value);
        break;
      }
      case ConstraintKind::frequency: {
        const Mat A = Eigen::PartialPivLU<Mat>(g.Mhh).solve(g.Khh);
        const flutter::EigenpairStep<S> st = flutter::eigenpair_newton_step(A, f.lambda[0], f.vectors[0]);
        const S w = sqrt(st.re);
        out(Eigen::Index(r)) = f.upper ? S(w / S(k.upper) - S(1)) : S(S(1) - w / S(k.lower));
        break;
      }
    }
  }
  return out;
}

}  // namespace ase::design

#if !ASE_COMPILED
#include "ase/design/evaluate-inl.hpp"
#endif
