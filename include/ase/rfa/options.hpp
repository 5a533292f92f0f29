#pragma once
/// \file options.hpp
/// \brief The options and the result of a fit of chapter 3: the options every method shares
/// (FitOptions: roots, lag count, constraints, load rows), the minimum-state method's own
/// (MinimumStateOptions), the result (FitResult) with its weighted errors (3.7), and the lag
/// roots (default_roots, validate_roots).

#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/rfa/approximation.hpp"
#include "ase/rfa/constraints.hpp"

namespace ase::rfa {

/// \brief Which linear solver the minimum-state iteration uses.
enum class Solver {
  reduced,  ///< production: Eqs. (3.13)-(3.16), an n_l x n_l system per column / row
  dense     ///< naive normal equations (3.9) of order 3 n + n_l; tests and benchmarks only (double)
};

/// \brief Options of the minimum-state method (3.11)-(3.16), owned by the method:
/// `MinimumState<NLag>::options` (`MinimumState<>::Options`).
struct MinimumStateOptions {
  int max_iterations = 50;  ///< D->E->D iteration limit (>= 1)
  /// Convergence: the iteration converges linearly, so the error (3.7) still to be gained,
  /// estimated from the last two changes by geometric extrapolation (δ ρ / (1 - ρ), ρ the
  /// ratio of the last change to the one before; the last relative change itself when the
  /// changes are not geometric), is at most `tolerance` times the error; or the error is at
  /// round-off (1e-12 of the data norm). 1e-4: the fit error is known to 0.01 % of itself.
  double tolerance = 1e-4;
  Solver solver = Solver::reduced;  ///< linear solver of the E and D steps
  /// nh x n_l start of the iteration. Empty: the leading left singular vector of
  /// each lag matrix of a Roger fit (3.3) with the same roots, weights and
  /// constraints (exact when the data come from a minimum-state model), or, when
  /// that fit is not possible, D(i, i mod n_l) = 1.
  Eigen::MatrixXd initial_D;
  /// Called after each iteration with its number and error_h (progress reporting,
  /// e.g. the `ase` program); empty: not called.
  std::function<void(int iteration, double error_h)> on_iteration;
};

/// \brief Options common to every method: roots, lag count, constraints, load rows.
/// The options of one method are that method's (MinimumStateOptions).
struct FitOptions {
  /// Lag roots (distinct, negative). Empty: default_roots(lag_count, k_max).
  Eigen::VectorXd roots;
  Eigen::Index lag_count = 4;     ///< number of lag roots n_l when `roots` is empty
  ConstraintOptions constraints;  ///< match frequencies and run-time overrides
  bool fit_loads = true;          ///< fit the load rows Q_L with the E of Q_h (3.3.3)
};

/// \brief The fit: approximation (3.2), errors (3.7), history and status.
/// \tparam Scalar double or ase::dual (coefficients); errors are reported as doubles
template <class Scalar>
struct FitResult {
  Approximation<Scalar> approximation;  ///< A0 A1 A2 D E R of Eq. (3.2)
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> lag_roots;  ///< the n_l distinct roots used
  Status status = Status::ok;  ///< ok, not_converged, error_increased, singular, not_finite
  std::string message;         ///< details when status != ok, or a note (e.g. minimum-norm load rows)
  double error = 0.0;          ///< total weighted error (3.7), all rows
  double relative_error = 0.0;  ///< error / sqrt(sum W^2 |Q|^2)
  double error_h = 0.0;         ///< error (3.7) over the rows of Q_h only
  Eigen::MatrixXd error_per_term;  ///< sqrt(sum_l W^2 |Q~ - Q|^2), (nh+nL) x (nh+nc+nG)
  Eigen::VectorXd error_per_k;     ///< sqrt(sum_ij W^2 |Q~ - Q|^2) per tabulated k
  std::vector<double> history;     ///< error_h after the first E step and after each iteration
  int iterations = 0;              ///< completed D->E->D iterations (0 for Roger)
  /// k of the table entry that stood for Q(0) in a steady match (3.17): 0 for a table
  /// with k = 0, the lowest k when it is small (ConstraintOptions::steady_k_max), -1 if none
  double steady_k = -1.0;

  /// Number of aerodynamic states n_a.
  Eigen::Index aero_states() const noexcept { return approximation.aero_states(); }
  /// \brief Q~(p) at a complex nondimensional Laplace variable p, Eq. (3.2).
  Eigen::MatrixXcd evaluate(std::complex<double> p) const { return approximation.evaluate(p); }
  /// \brief The same result with coefficients in another scalar type.
  template <class NewScalar>
  FitResult<NewScalar> cast() const {
    FitResult<NewScalar> o;
    o.approximation = approximation.template cast<NewScalar>();
    o.lag_roots.resize(lag_roots.size());
    for (Eigen::Index i = 0; i < lag_roots.size(); ++i)
      o.lag_roots(i) = scalar_cast<NewScalar>(lag_roots(i));
    o.status = status; o.message = message; o.error = error; o.relative_error = relative_error;
    o.error_h = error_h; o.error_per_term = error_per_term; o.error_per_k = error_per_k;
    o.history = history; o.iterations = iterations; o.steady_k = steady_k;
    return o;
  }
};

/// \brief Default lag roots \f$r_n = -1.7\,k_{max}\,(n/(N+1))^2\f$, n = 1..N.
ASE_INLINE Eigen::VectorXd default_roots(Eigen::Index count, double k_max);

/// \brief Throws ase::invalid_input unless the roots are finite, negative and distinct.
template <class Derived>
void validate_roots(const char* where, const Eigen::MatrixBase<Derived>& r) {
  ASE_THROW_UNLESS(r.size() >= 1, where << ": argument 'roots' must hold at least one lag "
                                           "root; found none");
  validate::finite(where, "roots", r);
  double scale = 0.0;
  for (Eigen::Index n = 0; n < r.size(); ++n) {
    const double v = double(value_of(r.derived().coeff(n)));
    ASE_THROW_UNLESS(v < 0, where << ": argument 'roots' must be negative; found roots["
                                  << n << "] = " << v);
    scale = std::max(scale, std::abs(v));
  }
  for (Eigen::Index n = 0; n < r.size(); ++n)
    for (Eigen::Index m = 0; m < n; ++m) {
      const double a = double(value_of(r.derived().coeff(n)));
      const double b = double(value_of(r.derived().coeff(m)));
      ASE_THROW_UNLESS(std::abs(a - b) > 1e-10 * scale,
                       where << ": argument 'roots' must be distinct; found roots[" << m
                             << "] = " << b << " and roots[" << n << "] = " << a);
    }
}

namespace detail {

/// Weighted error (3.7) of the coefficients against the table, in double.
struct ErrorReport {
  double total = 0, total_h = 0, data_norm = 0, data_norm_h = 0;
  Eigen::MatrixXd per_term;
  Eigen::VectorXd per_k;
};

/// Weighted error (3.7) of double coefficients over the first `rows` rows.
ASE_INLINE ErrorReport weighted_error_of(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                                         const Approximation<double>& v, Eigen::Index rows);

template <class Scalar>
ErrorReport weighted_error(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                           const Approximation<Scalar>& a, Eigen::Index rows) {
  if constexpr (std::is_same_v<Scalar, double>) return weighted_error_of(t, W, a, rows);
  else return weighted_error_of(t, W, a.template cast<double>(), rows);
}

}  // namespace detail

/// \brief A zero approximation with the partition of `t` (nh, nc, ng, nl) and `states`
/// aerodynamic states: the starting point of a Method's result (R is the method's to set).
template <class Scalar>
Approximation<Scalar> zero_approximation(const AeroTable& t, Eigen::Index states) {
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Approximation<Scalar> a;
  a.nh = t.nh; a.nc = t.nc; a.ng = t.ng; a.nl = t.nl;
  a.A0 = Mat::Zero(t.rows(), t.cols()); a.A1 = a.A0; a.A2 = a.A0;
  a.D = Mat::Zero(t.rows(), states);
  a.E = Mat::Zero(states, t.cols());
  return a;
}

/// \brief Fill the errors of `res` (error, error_h, relative_error, error_per_term,
/// error_per_k: the weighted error (3.7)) from its approximation, the table and the weights.
/// A Method calls it on every result it returns.
template <class Scalar>
void fill_errors(FitResult<Scalar>& res, const AeroTable& t, const std::vector<Eigen::MatrixXd>& W) {
  const detail::ErrorReport e = detail::weighted_error(t, W, res.approximation, t.rows());
  res.error = e.total;
  res.error_h = e.total_h;
  res.relative_error = e.data_norm > 0 ? e.total / e.data_norm : e.total;
  res.error_per_term = e.per_term;
  res.error_per_k = e.per_k;
}

}  // namespace ase::rfa

#if !ASE_COMPILED
#include "ase/rfa/options-inl.hpp"
#endif
