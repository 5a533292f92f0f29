#pragma once
/// \file fitter.hpp
/// \brief The rational-approximation fitter of chapter 3 as three orthogonal
/// policies: method (Roger (3.3)-(3.4), (3.10) or minimum-state (3.11)-(3.16)),
/// weighting (section 3.5) and the default constraint set (section 3.4).
///
/// \code
/// using Fit = ase::rfa::Fitter<double, ase::rfa::MinimumState<>, ase::rfa::UniformWeighting,
///                              ase::rfa::Constraints<ase::rfa::SteadyMatch, ase::rfa::ImagMatchAt>>;
/// ase::rfa::FitOptions o; o.lag_count = 4;             // shared: roots, constraints, load rows
/// ase::rfa::MinimumStateOptions ms; ms.max_iterations = 100;  // the method's own options
/// ase::rfa::FitResult<double> r = Fit(o, ase::rfa::MinimumState<>(ms)).fit(table);
/// Eigen::MatrixXcd q = r.approximation.evaluate({0.0, 0.3});   // Q~(p) at p = 0.3 i
/// \endcode
///
/// All least-squares problems are written in the real form (3.8): for a term
/// (i, j) and a tabulated k the real equation (3.5) and the imaginary equation
/// (3.6), with the constrained coefficients eliminated (3.22)-(3.28). In the
/// minimum-state E step the unknowns are \f$A_{0j}, A_{1j}, A_{2j}\f$ and
/// \f$E_j\f$ (3.11); in the D step \f$A_{0i}^T, A_{1i}^T, A_{2i}^T\f$ and
/// \f$D_i^T\f$ (3.12). The two are the same problem with the roles of D and E
/// exchanged, because \f$D_i K E_j = \sum_n D_{in} K_n E_{nj}\f$, so one kernel
/// serves both: "terms" sharing an unknown vector x, each with its partner vector d.

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "ase/core/aero_table.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/rfa/approximation.hpp"
#include "ase/rfa/constraints.hpp"
#include "ase/rfa/weighting.hpp"

namespace ase::rfa {

/// \brief A run-time choice of the approximation method (ch. 3): the Fitter's Method
/// tag rfa::MinimumState<> or rfa::Roger (what a model file's "rfa.method" names).
enum class FitMethod { minimum_state, roger };

/// \brief Which fit an analysis asks for (model file "rfa": docs/model-format.md): one type
/// for the model-file reader (io::ModelSpec::rfa) and the analysis pipeline
/// (analysis::Problem::fit, analysis::FitSpec).
struct FitSettings {
  FitMethod method = FitMethod::minimum_state;  ///< ("method") "roger" or "minimum_state"
  Eigen::VectorXd lag_roots;     ///< ("lag_roots") empty: default roots of lag_count
  Eigen::Index lag_count = 4;    ///< ("lag_count") lags when lag_roots is empty
  bool steady_match = true;      ///< ("steady_match") match Q(0) exactly (3.17)
  int max_iterations = 50;       ///< ("max_iterations") minimum-state iteration limit
  bool optimize_roots = false;   ///< ("optimize_roots") minimum state: lag roots by rfa::optimize_roots
};

/// \brief Short name of a FitMethod ("minimum_state", "roger").
inline const char* to_string(FitMethod m) noexcept {
  return m == FitMethod::roger ? "roger" : "minimum_state";
}

/// \brief Which linear solver the minimum-state iteration uses.
enum class Solver {
  reduced,  ///< production: Eqs. (3.13)-(3.16), an n_l x n_l system per column / row
  dense     ///< naive normal equations (3.9) of order 3 n + n_l; tests and benchmarks only (double)
};

/// \brief Options of the minimum-state method (3.11)-(3.16), owned by the method:
/// `MinimumState<NLag>::options` (`MinimumState<>::Options`). They were members of the
/// shared FitOptions before issue 15; those members stay one release as deprecated
/// forwards (FitOptions below; docs/architecture.md, "Fit options").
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

namespace detail {
/// The relative decrease of the error (3.7) the minimum-state iteration has still to make,
/// estimated from its history (errors after each iteration): geometric extrapolation of the
/// last two changes, or the last relative change when they are not geometric.
inline double ms_remaining(const std::vector<double>& h, double floor) {
  const std::size_t n = h.size();
  if (n < 2) return std::numeric_limits<double>::infinity();
  const double e = std::max(h[n - 1], floor), d = h[n - 2] - h[n - 1];
  if (n >= 3) {
    const double d0 = h[n - 3] - h[n - 2];
    if (d0 > 0 && d >= 0 && d < d0) {
      const double rho = d / d0;
      return d * rho / (1 - rho) / e;
    }
  }
  return std::abs(d) / e;
}
/// The minimum-state convergence test of MinimumStateOptions::tolerance.
inline bool ms_converged(const std::vector<double>& h, double tolerance, double floor) {
  if (h.empty()) return false;
  if (h.back() <= floor) return true;
  if (h.size() >= 2 && std::abs(h[h.size() - 2] - h.back()) <= 1e-15 * h.back()) return true;  // stalled at round-off
  // the estimate needs two changes: the first iteration alone never converges
  return h.size() >= 3 && ms_remaining(h, floor) <= tolerance;
}
}  // namespace detail

/// \brief Options of Roger's method (3.3)-(3.4), owned by the method (`Roger::options`):
/// none today (the shared ones, roots, lags, constraints and fit_loads, are in FitOptions).
struct RogerOptions {};

namespace detail {
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#endif
/// \brief The minimum-state members FitOptions had before issue 15, deprecated; a base
/// of FitOptions whose special members are written out here, where the deprecation
/// warning is off, so that constructing or copying a FitOptions does not warn (only
/// naming a member does). Precedence: see MinimumStateOptions and merge_deprecated.
struct DeprecatedFitOptions {
  [[deprecated("set ase::rfa::MinimumStateOptions::max_iterations (MinimumState<>::options)")]]
  int max_iterations = 50;
  [[deprecated("set ase::rfa::MinimumStateOptions::tolerance (MinimumState<>::options)")]]
  double tolerance = 1e-10;
  [[deprecated("set ase::rfa::MinimumStateOptions::solver (MinimumState<>::options)")]]
  Solver solver = Solver::reduced;
  [[deprecated("set ase::rfa::MinimumStateOptions::initial_D (MinimumState<>::options)")]]
  Eigen::MatrixXd initial_D;
  [[deprecated("set ase::rfa::MinimumStateOptions::on_iteration (MinimumState<>::options)")]]
  std::function<void(int iteration, double error_h)> on_iteration;

  DeprecatedFitOptions() {}
  DeprecatedFitOptions(const DeprecatedFitOptions& o)
      : max_iterations(o.max_iterations), tolerance(o.tolerance), solver(o.solver),
        initial_D(o.initial_D), on_iteration(o.on_iteration) {}
  DeprecatedFitOptions(DeprecatedFitOptions&& o) noexcept
      : max_iterations(o.max_iterations), tolerance(o.tolerance), solver(o.solver),
        initial_D(std::move(o.initial_D)), on_iteration(std::move(o.on_iteration)) {}
  DeprecatedFitOptions& operator=(const DeprecatedFitOptions& o) {
    max_iterations = o.max_iterations; tolerance = o.tolerance; solver = o.solver;
    initial_D = o.initial_D; on_iteration = o.on_iteration;
    return *this;
  }
  DeprecatedFitOptions& operator=(DeprecatedFitOptions&& o) noexcept {
    max_iterations = o.max_iterations; tolerance = o.tolerance; solver = o.solver;
    initial_D = std::move(o.initial_D); on_iteration = std::move(o.on_iteration);
    return *this;
  }
  ~DeprecatedFitOptions() = default;
};
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
}  // namespace detail

/// \brief Options common to every method: roots, lag count, constraints, load rows.
/// The options of one method are that method's (MinimumStateOptions, RogerOptions).
///
/// The members max_iterations, tolerance, solver, initial_D and on_iteration (from the
/// base) are deprecated forwards to MinimumStateOptions, kept one release with their old
/// meaning: a deprecated member that differs from its default is used when the method's
/// own member is at its default; when both differ from their defaults and from each
/// other the Fitter throws ase::invalid_input naming both. Roger ignores them, as before.
struct FitOptions : detail::DeprecatedFitOptions {
  /// Lag roots (distinct, negative). Empty: default_roots(lag_count, k_max).
  Eigen::VectorXd roots;
  Eigen::Index lag_count = 4;  ///< number of lag roots n_l when `roots` is empty
  ConstraintOptions constraints;    ///< match frequencies and run-time overrides
  bool fit_loads = true;            ///< fit the load rows Q_L with the E of Q_h (3.3.3)
};

namespace detail {
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#endif
/// \brief The minimum-state options in effect: `own` with each deprecated FitOptions
/// member that was set (differs from its default) taken where `own` is at its default.
/// Throws ase::invalid_input naming both when both are set and differ.
template <class = void>
MinimumStateOptions merge_deprecated(const char* where, const FitOptions& o, MinimumStateOptions own) {
  const DeprecatedFitOptions old_default;
  const MinimumStateOptions own_default;
  auto conflict = [&](const char* name, const auto& deprecated_value, const auto& own_value) {
    std::ostringstream os;
    os << where << ": arguments 'FitOptions::" << name << "' (deprecated) and 'MinimumStateOptions::" << name
       << "' (the method's options) are both set and differ; expected one of them (set the method's options "
          "only); found "
       << deprecated_value << " and " << own_value;
    throw invalid_input(os.str());
  };
  if (o.max_iterations != old_default.max_iterations) {
    if (own.max_iterations != own_default.max_iterations && own.max_iterations != o.max_iterations)
      conflict("max_iterations", o.max_iterations, own.max_iterations);
    own.max_iterations = o.max_iterations;
  }
  if (!(o.tolerance == old_default.tolerance)) {
    if (!(own.tolerance == own_default.tolerance) && !(own.tolerance == o.tolerance))
      conflict("tolerance", o.tolerance, own.tolerance);
    own.tolerance = o.tolerance;
  }
  if (o.solver != old_default.solver) {
    auto name = [](Solver s) { return s == Solver::dense ? "dense" : "reduced"; };
    if (own.solver != own_default.solver && own.solver != o.solver)
      conflict("solver", name(o.solver), name(own.solver));
    own.solver = o.solver;
  }
  if (o.initial_D.size() > 0) {
    const bool same = own.initial_D.rows() == o.initial_D.rows() && own.initial_D.cols() == o.initial_D.cols() &&
                      own.initial_D == o.initial_D;
    if (own.initial_D.size() > 0 && !same) {
      std::ostringstream a, b;
      a << o.initial_D.rows() << " x " << o.initial_D.cols() << " matrix";
      b << own.initial_D.rows() << " x " << own.initial_D.cols() << " matrix"
        << (own.initial_D.rows() == o.initial_D.rows() && own.initial_D.cols() == o.initial_D.cols()
                ? " with other entries" : "");
      conflict("initial_D", a.str(), b.str());
    }
    own.initial_D = o.initial_D;
  }
  if (o.on_iteration) {
    if (own.on_iteration) conflict("on_iteration", "a callback", "a callback");
    own.on_iteration = o.on_iteration;
  }
  return own;
}
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

/// \brief `o` with the deprecated members at their defaults: the shared options only,
/// once the deprecated ones have been merged into the method's (so that merging again,
/// e.g. in MinimumState::run, finds nothing to merge or to conflict with).
inline FitOptions without_deprecated(FitOptions o) {
  static_cast<DeprecatedFitOptions&>(o) = DeprecatedFitOptions();
  return o;
}
}  // namespace detail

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
inline Eigen::VectorXd default_roots(Eigen::Index count, double k_max) {
  ASE_THROW_UNLESS(count >= 1, "ase::rfa::default_roots: argument 'count' must be >= 1; found "
                                   << count);
  ASE_THROW_UNLESS(std::isfinite(k_max) && k_max > 0,
                   "ase::rfa::default_roots: argument 'k_max' must be positive; found " << k_max);
  Eigen::VectorXd r(count);
  for (Eigen::Index n = 1; n <= count; ++n) {
    const double x = double(n) / double(count + 1);
    r(n - 1) = -1.7 * k_max * x * x;
  }
  return r;
}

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
template <class Defer = void>
ErrorReport weighted_error_of(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                              const Approximation<double>& v, Eigen::Index rows) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  ErrorReport e;
  const Eigen::Index nc = t.cols(), na = v.R.size();
  e.per_term = MatrixXd::Zero(rows, nc);
  e.per_k = VectorXd::Zero(t.size());
  // Lag part of (3.5)-(3.6) at k: D diag(k^2 / (k^2 + r^2)) E and D diag(-k r / (k^2 + r^2)) E,
  // one product D [Kr E, Ki E] (rows x 2 nc) per k
  MatrixXd KE(na, 2 * nc), F(rows, 2 * nc);
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    const double k = t.k(l), k2 = k * k;
    for (Eigen::Index n = 0; n < na; ++n) {
      const double den = k2 + v.R(n) * v.R(n);
      KE.row(n).head(nc) = (k2 / den) * v.E.row(n);
      KE.row(n).tail(nc) = (-k * v.R(n) / den) * v.E.row(n);
    }
    F.noalias() = v.D.topRows(rows) * KE;
    const MatrixXcd& Q = t.Q[std::size_t(l)];
    const MatrixXd& Wl = W[std::size_t(l)];
    for (Eigen::Index j = 0; j < nc; ++j)
      for (Eigen::Index i = 0; i < rows; ++i) {
        const double w2 = Wl(i, j) * Wl(i, j);
        const double re = v.A0(i, j) - k2 * v.A2(i, j) + F(i, j);
        const double im = k * v.A1(i, j) + F(i, nc + j);
        const double dr = re - Q(i, j).real(), di = im - Q(i, j).imag();
        const double r2 = w2 * (dr * dr + di * di);
        const double q2 = w2 * std::norm(Q(i, j));
        e.per_term(i, j) += r2;
        e.per_k(l) += r2;
        e.total += r2;
        e.data_norm += q2;
        if (i < t.nh) { e.total_h += r2; e.data_norm_h += q2; }
      }
  }
  e.per_term = e.per_term.cwiseSqrt();
  e.per_k = e.per_k.cwiseSqrt();
  e.total = std::sqrt(e.total);
  e.total_h = std::sqrt(e.total_h);
  e.data_norm = std::sqrt(e.data_norm);
  e.data_norm_h = std::sqrt(e.data_norm_h);
  return e;
}

template <class Scalar>
ErrorReport weighted_error(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                           const Approximation<Scalar>& a, Eigen::Index rows) {
  if constexpr (std::is_same_v<Scalar, double>) return weighted_error_of(t, W, a, rows);
  else return weighted_error_of(t, W, a.template cast<double>(), rows);
}

/// A term (i, j) of the merged matrix.
struct Term {
  Eigen::Index i, j;
};

/// \brief The least-squares kernel shared by Roger, the E step and the D step.
///
/// For a set of terms sharing the unknown vector x (length n), each term with a
/// partner vector d (column t of `partners`), it builds Eq. (3.8) with the
/// constraints applied and solves either by the reduction (3.13)-(3.16) or by
/// the dense normal equations (3.9).
/// \tparam Scalar double or dual
/// \tparam NLag compile-time length of x (lag count) or Dynamic
template <class Scalar, int NLag>
class TermSolver {
 public:
  using V = Eigen::Matrix<Scalar, NLag, 1>;
  using RowV = Eigen::Matrix<Scalar, 1, NLag>;
  using M = Eigen::Matrix<Scalar, NLag, NLag>;
  using Partners = Eigen::Matrix<Scalar, NLag, Eigen::Dynamic>;
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  TermSolver(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W, const ConstraintGrid& g,
             const Eigen::Matrix<Scalar, NLag, 1>& r)
      : t_(t), W_(W), g_(g), r_(r), n_(r.size()) {
    K_.resize(t.size(), n_);
    for (Eigen::Index l = 0; l < t.size(); ++l)
      for (Eigen::Index n = 0; n < n_; ++n) {
        const Scalar den = Scalar(t.k(l) * t.k(l)) + r(n) * r(n);
        K_(l, n) = Scalar(1.0) / den;
      }
    uR_.resize(n_);
    uI_.resize(n_);
  }

  Eigen::Index n() const { return n_; }

  /// Coefficients of the real and imaginary equations of term (i, j) at k_l:
  /// real: cA0 A0 + cA2 A2 + (d o uR) x = bR ; imag: cA1 A1 + (d o uI) x = bI.
  void equation(const ResolvedConstraint& c, Eigen::Index i, Eigen::Index j, Eigen::Index l,
                double& cA0, double& cA2, double& bR, double& cA1, double& bI) {
    const double k = t_.k(l), k2 = k * k;
    const std::complex<double> q = t_.Q[std::size_t(l)](i, j);
    const double rf = c.real == RealRule::match ? k2 / (c.kf * c.kf) : 0.0;
    cA0 = c.steady ? 0.0 : 1.0 - rf;  // (3.28)
    cA2 = c.real == RealRule::free ? -k2 : 0.0;
    bR = q.real();
    if (c.steady) bR -= t_.Q[0](i, j).real() * (1.0 - rf);  // (3.22), (3.26)
    if (c.real == RealRule::match) bR -= rf * t_.Q[std::size_t(c.lf)](i, j).real();  // (3.27)
    cA1 = c.imag == ImagRule::free ? k : 0.0;
    bI = q.imag();
    if (c.imag == ImagRule::match) bI -= k / c.kg * t_.Q[std::size_t(c.lg)](i, j).imag();  // (3.24)
    for (Eigen::Index n = 0; n < n_; ++n) {
      Scalar kr = K_(l, n), ki = K_(l, n);
      if (c.real == RealRule::match) kr -= K_(c.lf, n);  // K_f (3.25)
      if (c.imag == ImagRule::match) ki -= K_(c.lg, n);  // K_g (3.23)
      uR_(n) = k2 * kr;
      uI_(n) = -k * r_(n) * ki;
    }
    if (c.steady && l == 0) {  // the real equation at the steady point is the constraint itself
      cA2 = 0.0;
      bR = 0.0;
      for (Eigen::Index n = 0; n < n_; ++n) uR_(n) = Scalar(0);
    }
  }

  /// \brief Size of the partner-free block of one term (see build()).
  Eigen::Index stride() const { return n_ * (n_ + 1) / 2 + 4 * n_ + 8; }

  /// \brief The reduced pieces (3.13)-(3.16) of term (i, j) without its partner vector.
  ///
  /// Every lag coefficient of the term's equations is its partner entry d_n times a
  /// coefficient that does not depend on d (D_i K E_j = sum_n D_in K_n E_nj), and the
  /// local block (A0, A2 | A1) does not involve d at all. So the Schur complement of
  /// the local block is diag(d) Ct diag(d), its right-hand side d o bt, and the local
  /// unknowns are Lr^-1 (br - P (d o x)), with Ct, bt, P, Lr fixed by the table, the
  /// weights, the constraints and the roots. A solve only scales and sums these blocks;
  /// with cache_terms() they are built once and shared by the D and E steps of every
  /// iteration. Layout of the stride() scalars at s: Ct (lower triangle packed by
  /// columns, n(n+1)/2), bt (n), P0 and P2 (the A0 and A2 rows of the real equations'
  /// lag coupling, n each), Pi (imaginary, n), Lr^-1 (2x2 by columns), br (2), Li, bi.
  /// Returns false when the local block is numerically singular.
  bool build(Eigen::Index i, Eigen::Index j, Scalar* s) {
    const ResolvedConstraint& c = g_(i, j);
    const Eigen::Index tri = n_ * (n_ + 1) / 2;
    Scalar* Ct = s;
    Scalar* bt = s + tri;
    Scalar* P0 = bt + n_;
    Scalar* P2 = P0 + n_;
    Scalar* Pi = P2 + n_;
    Scalar* tail = Pi + n_;
    for (Eigen::Index q = 0; q < stride(); ++q) s[q] = Scalar(0);
    Scalar L00(0), L01(0), L11(0), br0(0), br1(0), Li(0), bi(0);
    double cA0, cA2, bR, cA1, bI;
    for (Eigen::Index l = 0; l < t_.size(); ++l) {
      const double w = W_[std::size_t(l)](i, j);
      const double w2 = w * w;
      if (w2 == 0.0) continue;
      equation(c, i, j, l, cA0, cA2, bR, cA1, bI);
      L00 += w2 * cA0 * cA0;
      L01 += w2 * cA0 * cA2;
      L11 += w2 * cA2 * cA2;
      br0 += w2 * cA0 * bR;
      br1 += w2 * cA2 * bR;
      Li += w2 * cA1 * cA1;
      bi += w2 * cA1 * bI;
      const double a0 = w2 * cA0, a2 = w2 * cA2, a1 = w2 * cA1;
      Eigen::Index q = 0;
      for (Eigen::Index n = 0; n < n_; ++n) {
        P0[n] += a0 * uR_(n);
        P2[n] += a2 * uR_(n);
        Pi[n] += a1 * uI_(n);
        const Scalar sr = w2 * uR_(n), si = w2 * uI_(n);
        for (Eigen::Index m = n; m < n_; ++m, ++q) Ct[q] += sr * uR_(m) + si * uI_(m);
        bt[n] += sr * bR + si * bI;
      }
    }
    // Constrained slots have zero coefficients: give them a unit pivot so the
    // slot solves to 0 and the rest is untouched (elimination of the unknown).
    if (c.steady) L00 = Scalar(1);
    if (c.real != RealRule::free) L11 = Scalar(1);
    if (c.imag != ImagRule::free) Li = Scalar(1);
    Eigen::Matrix<Scalar, 2, 2> Lr, Lri;
    Lr << L00, L01, L01, L11;
    if (!inv2(Lr, Lri) || !(double(value_of(Li)) > 0)) return false;
    // (3.14)-(3.16): C~ = C44 - C14^T C11^-1 C14 ..., here with the 2x2 (A0, A2) block
    // (the order of the operations is that of the partner-scaled form used before the
    // blocks were kept, so that a unit partner, as in the Roger fit, gives the same bits)
    const Scalar tb0 = Lri(0, 0) * br0 + Lri(0, 1) * br1, tb1 = Lri(1, 0) * br0 + Lri(1, 1) * br1;
    Eigen::Index q = 0;
    for (Eigen::Index n = 0; n < n_; ++n) {
      const Scalar T0 = Lri(0, 0) * P0[n] + Lri(0, 1) * P2[n];
      const Scalar T1 = Lri(1, 0) * P0[n] + Lri(1, 1) * P2[n];
      for (Eigen::Index m = n; m < n_; ++m, ++q)
        Ct[q] = Ct[q] - P0[m] * T0 - P2[m] * T1 - Pi[m] * Pi[n] / Li;
      bt[n] = bt[n] - P0[n] * tb0 - P2[n] * tb1 - Pi[n] * bi / Li;
    }
    tail[0] = Lri(0, 0); tail[1] = Lri(1, 0); tail[2] = Lri(0, 1); tail[3] = Lri(1, 1);
    tail[4] = br0; tail[5] = br1; tail[6] = Li; tail[7] = bi;
    return true;
  }

  /// \brief Keep the blocks of build() for up to `max_terms` terms between solves.
  ///
  /// The minimum-state iteration solves every term twice per iteration with the same
  /// block; Roger and the load rows solve each term once and leave this off. The
  /// cache holds max_terms * stride() scalars; above 512 MB it stays off (the blocks
  /// are then rebuilt in every solve, the same arithmetic).
  void cache_terms(Eigen::Index max_terms) {
    const double bytes = double(max_terms) * double(stride()) * double(sizeof(Scalar));
    if (max_terms <= 0 || bytes > 512e6) return;
    slot_.assign(std::size_t(t_.rows() * t_.cols()), -1);
    store_.clear();
    store_.reserve(std::size_t(max_terms * stride()));
    ok_.clear();
    cache_limit_ = max_terms;
  }

  /// Invert the 2x2 local block; false when numerically singular.
  static bool inv2(const Eigen::Matrix<Scalar, 2, 2>& A, Eigen::Matrix<Scalar, 2, 2>& Ai) {
    const Scalar det = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
    using std::abs;
    const double scale = double(value_of(abs(A(0, 0) * A(1, 1))) + value_of(abs(A(0, 1) * A(1, 0))));
    if (!(double(value_of(abs(det))) > 1e-13 * scale)) return false;
    Ai(0, 0) = A(1, 1) / det;
    Ai(1, 1) = A(0, 0) / det;
    Ai(0, 1) = -A(0, 1) / det;
    Ai(1, 0) = -A(1, 0) / det;
    return true;
  }

  /// Write the coefficients of term (i, j) from its solved local slots and x,
  /// recovering the constrained ones by (3.17)-(3.21).
  void finish(Eigen::Index i, Eigen::Index j, const Scalar* d, const V& x, Scalar s0, Scalar s1,
              Scalar s2, Mat& A0, Mat& A1, Mat& A2) const {
    const ResolvedConstraint& c = g_(i, j);
    Scalar a0 = c.steady ? Scalar(t_.Q[0](i, j).real()) : s0;
    Scalar a1 = s1, a2 = s2;
    if (c.imag == ImagRule::zero) a1 = Scalar(0);
    if (c.imag == ImagRule::match) {
      Scalar s = Scalar(t_.Q[std::size_t(c.lg)](i, j).imag() / c.kg);
      for (Eigen::Index n = 0; n < n_; ++n) s += d[n] * K_(c.lg, n) * r_(n) * x(n);  // (3.18)
      a1 = s;
    }
    if (c.real == RealRule::zero) a2 = Scalar(0);
    if (c.real == RealRule::match) {
      Scalar s = (a0 - t_.Q[std::size_t(c.lf)](i, j).real()) / (c.kf * c.kf);
      for (Eigen::Index n = 0; n < n_; ++n) s += d[n] * K_(c.lf, n) * x(n);  // (3.20)
      a2 = s;
    }
    A0(i, j) = a0;
    A1(i, j) = a1;
    A2(i, j) = a2;
  }

  /// \brief Reduced solve (3.13)-(3.16): eliminate each term's A0, A1, A2
  /// (2x2 and 1x1 blocks, "term by term"), solve the n x n system for x, recover.
  Status solve_reduced(const std::vector<Term>& terms, const Partners& P, V& x, Mat& A0, Mat& A1,
                       Mat& A2) {
    const std::size_t nt = terms.size();
    const Eigen::Index tri = n_ * (n_ + 1) / 2, st = stride();
    // Scratch for the blocks that are not (and will not be) cached, sized before any
    // pointer into it is taken.
    std::size_t scratch = nt;
    if (!slot_.empty()) {
      scratch = 0;
      Eigen::Index room = cache_limit_ - Eigen::Index(ok_.size());
      for (const Term& tm : terms) {
        if (slot_[std::size_t(tm.i * t_.cols() + tm.j)] >= 0) continue;
        if (room > 0) --room;
        else ++scratch;
      }
    }
    if (work_.size() < scratch * std::size_t(st)) work_.resize(scratch * std::size_t(st));
    blocks_.resize(nt);
    C_.setZero(n_, n_);
    b_.setZero(n_);
    std::size_t used = 0;
    for (std::size_t tt = 0; tt < nt; ++tt) {
      const Eigen::Index i = terms[tt].i, j = terms[tt].j;
      const Scalar* s = nullptr;
      bool ok = true;
      if (!slot_.empty()) {
        int& sl = slot_[std::size_t(i * t_.cols() + j)];
        if (sl < 0 && Eigen::Index(ok_.size()) < cache_limit_) {
          sl = int(ok_.size());
          store_.resize(store_.size() + std::size_t(st));  // within the reserved capacity
          ok_.push_back(build(i, j, &store_[std::size_t(sl) * std::size_t(st)]) ? 1 : 0);
        }
        if (sl >= 0) {
          s = &store_[std::size_t(sl) * std::size_t(st)];
          ok = ok_[std::size_t(sl)] != 0;
        }
      }
      if (!s) {
        Scalar* w = &work_[used++ * std::size_t(st)];
        ok = build(i, j, w);
        s = w;
      }
      if (!ok) return Status::singular;
      blocks_[tt] = s;
      const Scalar* d = P.col(Eigen::Index(tt)).data();
      const Scalar* Ct = s;
      const Scalar* bt = s + tri;
      Eigen::Index q = 0;
      for (Eigen::Index n = 0; n < n_; ++n) {
        const Scalar dn = d[n];
        for (Eigen::Index m = n; m < n_; ++m, ++q) C_(m, n) += (dn * d[m]) * Ct[q];
        b_(n) += dn * bt[n];
      }
    }
    for (Eigen::Index n = 0; n < n_; ++n)
      for (Eigen::Index m = n + 1; m < n_; ++m) C_(n, m) = C_(m, n);
    const Status s = solve_spd(C_, b_, x);
    if (s != Status::ok) return s;
    for (std::size_t tt = 0; tt < nt; ++tt) {
      const Scalar* d = P.col(Eigen::Index(tt)).data();
      const Scalar* P0 = blocks_[tt] + tri + n_;
      const Scalar* P2 = P0 + n_;
      const Scalar* Pi = P2 + n_;
      const Scalar* tail = Pi + n_;
      Scalar r0 = tail[4], r2 = tail[5], ri = tail[7];
      for (Eigen::Index n = 0; n < n_; ++n) {  // (3.14)-(3.15): br - P (d o x)
        const Scalar y = d[n] * x(n);
        r0 -= P0[n] * y;
        r2 -= P2[n] * y;
        ri -= Pi[n] * y;
      }
      finish(terms[tt].i, terms[tt].j, d, x, tail[0] * r0 + tail[2] * r2, ri / tail[6],
             tail[1] * r0 + tail[3] * r2, A0, A1, A2);
    }
    return Status::ok;
  }

  /// \brief Dense path: the explicit weighted matrix [W*][A*] of (3.8) with all
  /// terms' A0, A1, A2 and x as unknowns, normal equations (3.9), one LDLT.
  Status solve_dense(const std::vector<Term>& terms, const Partners& P, V& x, Mat& A0, Mat& A1,
                     Mat& A2) {
    const Eigen::Index nt = Eigen::Index(terms.size()), nk = t_.size();
    const Eigen::Index nu = 3 * nt + n_;
    Mat A = Mat::Zero(2 * nk * nt, nu);
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rhs = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Zero(2 * nk * nt);
    double cA0, cA2, bR, cA1, bI;
    for (Eigen::Index tt = 0; tt < nt; ++tt) {
      const Eigen::Index i = terms[std::size_t(tt)].i, j = terms[std::size_t(tt)].j;
      const ResolvedConstraint& c = g_(i, j);
      for (Eigen::Index l = 0; l < nk; ++l) {
        const double w = W_[std::size_t(l)](i, j);
        equation(c, i, j, l, cA0, cA2, bR, cA1, bI);
        const Eigen::Index rr = 2 * (tt * nk + l), ri = rr + 1;
        A(rr, 3 * tt + 0) = w * cA0;
        A(rr, 3 * tt + 2) = w * cA2;
        A(ri, 3 * tt + 1) = w * cA1;
        for (Eigen::Index n = 0; n < n_; ++n) {
          A(rr, 3 * nt + n) = w * P(n, tt) * uR_(n);
          A(ri, 3 * nt + n) = w * P(n, tt) * uI_(n);
        }
        rhs(rr) = w * bR;
        rhs(ri) = w * bI;
      }
    }
    Mat C(nu, nu);
    if constexpr (std::is_same_v<Scalar, double>) {
      C.setZero();
      C.template selfadjointView<Eigen::Lower>().rankUpdate(A.transpose());
      C.template triangularView<Eigen::StrictlyUpper>() = C.transpose();
    } else {
      C = (A.transpose() * A).eval();
    }
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> b = (A.transpose() * rhs).eval();
    for (Eigen::Index tt = 0; tt < nt; ++tt) {
      const ResolvedConstraint& c = g_(terms[std::size_t(tt)].i, terms[std::size_t(tt)].j);
      if (c.steady) C(3 * tt, 3 * tt) = Scalar(1);
      if (c.imag != ImagRule::free) C(3 * tt + 1, 3 * tt + 1) = Scalar(1);
      if (c.real != RealRule::free) C(3 * tt + 2, 3 * tt + 2) = Scalar(1);
    }
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> sol;
    const Status s = solve_spd(C, b, sol);
    if (s != Status::ok) return s;
    x = sol.tail(n_);
    for (Eigen::Index tt = 0; tt < nt; ++tt)
      finish(terms[std::size_t(tt)].i, terms[std::size_t(tt)].j, P.col(tt).data(), x,
             sol(3 * tt), sol(3 * tt + 1), sol(3 * tt + 2), A0, A1, A2);
    return Status::ok;
  }

  Status solve(Solver s, const std::vector<Term>& terms, const Partners& P, V& x, Mat& A0,
               Mat& A1, Mat& A2) {
    // The dense path is a double-precision reference (tests, benchmarks); other
    // scalars always take the reduced path, which keeps dual builds light.
    if constexpr (std::is_same_v<Scalar, double>) {
      if (s == Solver::dense) return solve_dense(terms, P, x, A0, A1, A2);
    }
    (void)s;
    return solve_reduced(terms, P, x, A0, A1, A2);
  }

  const Eigen::Matrix<Scalar, Eigen::Dynamic, NLag>& K() const { return K_; }

  /// Accept rank-deficient systems with the minimum-norm solution (double only);
  /// used for the load rows, whose lag part may not determine D_L uniquely.
  void allow_minimum_norm(bool on) { min_norm_ = on; }
  /// Number of systems solved in the minimum-norm sense.
  int rank_deficient() const { return rank_deficient_; }

 private:
  template <class MC, class VB, class VX>
  Status solve_spd(const MC& C, const VB& b, VX& x) {
    using MatrixXd = ase::detail::dependent<MC, Eigen::MatrixXd>;
    using VectorXd = ase::detail::dependent<MC, Eigen::VectorXd>;
    if (C.rows() == 0) { x.resize(0); return Status::ok; }
    Eigen::LDLT<MC> ldlt(C);
    double dmax = 0, dmin = std::numeric_limits<double>::infinity();
    for (Eigen::Index n = 0; n < C.rows(); ++n) {
      const double v = double(value_of(ldlt.vectorD()(n)));
      dmax = std::max(dmax, std::abs(v));
      dmin = std::min(dmin, v);
    }
    if (ldlt.info() != Eigen::Success || !(dmin > 1e-15 * dmax)) {
      if constexpr (std::is_same_v<Scalar, double>) {
        if (min_norm_) {  // rank-deficient but consistent: the minimum-norm least-squares solution
          // C is symmetric positive semi-definite (normal equations): its pseudo-inverse from
          // the symmetric eigensolver, eigenvalues below 1e-13 of the largest dropped (the
          // fit instantiates that solver anyway; an orthogonal decomposition cost 7 s more
          // of g++ -O1 per translation unit)
          const Eigen::SelfAdjointEigenSolver<MatrixXd> es{MatrixXd(C)};
          if (es.info() != Eigen::Success) return Status::singular;
          const VectorXd& lam = es.eigenvalues();
          const double lmax = lam.cwiseAbs().maxCoeff();
          VectorXd y = es.eigenvectors().transpose() * VectorXd(b);
          for (Eigen::Index n = 0; n < y.size(); ++n) y(n) = std::abs(lam(n)) > 1e-13 * lmax ? y(n) / lam(n) : 0.0;
          x = es.eigenvectors() * y;
          ++rank_deficient_;
          return Status::ok;
        }
      }
      return Status::singular;
    }
    x = ldlt.solve(b);
    for (Eigen::Index n = 0; n < x.size(); ++n)
      if (!std::isfinite(double(value_of(x(n))))) return Status::not_finite;
    return Status::ok;
  }

  const AeroTable& t_;
  const std::vector<Eigen::MatrixXd>& W_;
  const ConstraintGrid& g_;
  Eigen::Matrix<Scalar, NLag, 1> r_;
  Eigen::Index n_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, NLag> K_;  ///< K(k_l) of (3.5), nk x n
  Eigen::Matrix<Scalar, NLag, 1> uR_, uI_;
  M C_;   ///< reduced matrix of one solve (lower triangle summed, then mirrored)
  V b_;   ///< its right-hand side
  std::vector<int> slot_;         ///< term i * cols + j -> cached block, -1 none; empty: no cache
  std::vector<Scalar> store_;     ///< cached blocks (build()), reserved by cache_terms()
  std::vector<char> ok_;          ///< per cached block: local block regular
  Eigen::Index cache_limit_ = 0;  ///< most blocks the cache holds
  std::vector<Scalar> work_;      ///< blocks of one solve that are not cached
  std::vector<const Scalar*> blocks_;  ///< the block of each term of the current solve
  bool min_norm_ = false;
  int rank_deficient_ = 0;
};

/// Check the number of equations against the unknowns of one least-squares solve.
inline void check_counts(const char* where, const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                         const ConstraintGrid& g, const std::vector<Term>& terms, Eigen::Index n,
                         const char* what) {
  Eigen::Index eq = 0, un = n;
  for (const Term& tm : terms) {
    const ResolvedConstraint& c = g(tm.i, tm.j);
    un += g.free_locals(tm.i, tm.j);
    for (Eigen::Index l = 0; l < t.size(); ++l) {
      if (W[std::size_t(l)](tm.i, tm.j) == 0.0) continue;
      const bool k0 = t.k(l) == 0.0;
      if (!(c.steady && l == 0) && !(c.real == RealRule::match && l == c.lf)) ++eq;  // real rows
      if (!k0 && !(c.imag == ImagRule::match && l == c.lg)) ++eq;               // imag rows
    }
  }
  ASE_THROW_UNLESS(eq >= un, where << ": the " << what << " has fewer equations than unknowns: "
                                   << eq << " nontrivial weighted equations for " << un
                                   << " unknowns (add reduced frequencies or fewer lag roots / "
                                      "constraints); expected at least "
                                   << un);
}

/// Common validation of a fit request.
template <class = void>
void validate_request(const char* where, const AeroTable& t,
                      const std::vector<Eigen::MatrixXd>& W) {
  t.validate(where);
  ASE_THROW_UNLESS(t.nh >= 1, where << ": argument 'table.nh' must be >= 1; found " << t.nh);
  validate::size(where, "weights (number of matrices)", Eigen::Index(W.size()), t.size());
  for (std::size_t l = 0; l < W.size(); ++l) {
    const std::string name = "weights[" + std::to_string(l) + "]";
    validate::shape(where, name, W[l], t.rows(), t.cols());
    validate::finite(where, name, W[l]);
    ASE_THROW_UNLESS(W[l].minCoeff() >= 0, where << ": argument '" << name
                                                 << "' must be non-negative; found "
                                                 << W[l].minCoeff());
  }
}

template <class Scalar>
void fill_errors(FitResult<Scalar>& res, const AeroTable& t, const std::vector<Eigen::MatrixXd>& W) {
  const ErrorReport e = weighted_error(t, W, res.approximation, t.rows());
  res.error = e.total;
  res.error_h = e.total_h;
  res.relative_error = e.data_norm > 0 ? e.total / e.data_norm : e.total;
  res.error_per_term = e.per_term;
  res.error_per_k = e.per_k;
}

/// Load rows (3.3.3): one D step per load row with the E (and R) of Q_h.
template <class Scalar, int NA>
Status fit_load_rows(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                     const ConstraintGrid& g, Approximation<Scalar>& a, Solver solver,
                     std::string* note = nullptr) {
  if (t.nl == 0) return Status::ok;
  const Eigen::Index na = a.R.size();
  std::vector<Term> terms(static_cast<std::size_t>(t.cols()));
  const Eigen::Matrix<Scalar, NA, 1> r = a.R;
  TermSolver<Scalar, NA> ts(t, W, g, r);
  ts.allow_minimum_norm(true);
  const Eigen::Matrix<Scalar, NA, Eigen::Dynamic> P = a.E;
  Eigen::Matrix<Scalar, NA, 1> x(na);
  for (Eigen::Index i = t.nh; i < t.rows(); ++i) {
    for (Eigen::Index j = 0; j < t.cols(); ++j) terms[std::size_t(j)] = Term{i, j};
    const Status s = ts.solve(solver, terms, P, x, a.A0, a.A1, a.A2);
    if (s != Status::ok) return s;
    a.D.row(i) = x.transpose();
  }
  if (note && ts.rank_deficient() > 0)
    *note = "load rows (3.3.3): " + std::to_string(ts.rank_deficient()) +
            " rank-deficient row fit(s) (the lag part of E does not determine D_L uniquely); "
            "minimum-norm least-squares solution used";
  return Status::ok;
}

}  // namespace detail

/// \brief Method policy: Roger's approximation (3.3), solved term by term with
/// (3.10) and cast into the form (3.2) by (3.4): n_a = n_l n_h.
struct Roger {
  using Options = RogerOptions;
  Options options;  ///< none today; the shared options are FitOptions

  /// \brief Fit Q_h term by term, then Q_L with the resulting E (3.3.3) (when
  /// `o.fit_loads`). Reads only the shared members of `o`.
  template <class Scalar>
  static FitResult<Scalar> run(const char* where, const AeroTable& t,
                               const std::vector<Eigen::MatrixXd>& W,
                               const detail::ConstraintGrid& g,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& r,
                               const FitOptions& o) {
    using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
    using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
    const Eigen::Index nh = t.nh, nc = t.cols(), n_lags = r.size(), na = nh * n_lags;
    FitResult<Scalar> res;
    res.lag_roots = r;
    Approximation<Scalar>& a = res.approximation;
    a.nh = t.nh; a.nc = t.nc; a.ng = t.ng; a.nl = t.nl;
    a.A0 = Mat::Zero(t.rows(), nc); a.A1 = a.A0; a.A2 = a.A0;
    a.D = Mat::Zero(t.rows(), na);
    a.E = Mat::Zero(na, nc);
    a.R = Vec(na);
    for (Eigen::Index n = 0; n < n_lags; ++n)
      for (Eigen::Index i = 0; i < nh; ++i) {
        a.R(n * nh + i) = r(n);   // (3.4): R = -diag(gamma_1 I, gamma_2 I, ...)
        a.D(i, n * nh + i) = Scalar(1);  // D_h = [I I ...]
      }
    detail::TermSolver<Scalar, Eigen::Dynamic> ts(t, W, g, r);
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> ones = Mat::Ones(n_lags, 1);
    std::vector<detail::Term> one(1);
    Vec x(n_lags);
    for (Eigen::Index j = 0; j < nc; ++j)
      for (Eigen::Index i = 0; i < nh; ++i) {
        one[0] = detail::Term{i, j};
        detail::check_counts(where, t, W, g, one, n_lags, "Roger fit of one term (3.10)");
        const Status s = ts.solve_reduced(one, ones, x, a.A0, a.A1, a.A2);
        if (s != Status::ok) {
          res.status = s;
          res.message = "Roger fit of term " + detail::term_name(i, j) + ": " + to_string(s);
          detail::fill_errors(res, t, W);
          return res;
        }
        for (Eigen::Index n = 0; n < n_lags; ++n) a.E(n * nh + i, j) = x(n);  // (3.4): E = [A3; A4; ...]
      }
    if (o.fit_loads && t.nl > 0) {
      const Status s = detail::fit_load_rows<Scalar, Eigen::Dynamic>(t, W, g, a, Solver::reduced, &res.message);
      if (s != Status::ok) {
        res.status = s;
        res.message = std::string("load rows (3.3.3): ") + to_string(s);
      }
    }
    detail::fill_errors(res, t, W);
    res.history.push_back(res.error_h);
    return res;
  }
};

/// \brief Method policy: minimum-state approximation, D->E->D iteration of
/// Eqs. (3.11)-(3.12) with the reduced solve (3.13)-(3.16).
/// \tparam NLag lag count n_l of the manual (the number of lag roots, n_lags in the code)
///         known at compile time, or Dynamic. Formerly spelled `NL`; renamed because `nl`
///         is the number of load rows of AeroTable and Approximation (issue 15 item 5).
///
/// The method carries its options (iteration limit, tolerance, solver, start, progress):
/// \code
/// ase::rfa::MinimumStateOptions ms; ms.max_iterations = 200;
/// ase::rfa::Fitter<double, ase::rfa::MinimumState<>> fit(fit_options, ase::rfa::MinimumState<>(ms));
/// \endcode
template <int NLag = Eigen::Dynamic>
struct MinimumState {
  using Options = MinimumStateOptions;
  Options options;  ///< iteration limit, tolerance, solver, initial_D, on_iteration

  MinimumState() = default;
  /// \brief The method with its options.
  explicit MinimumState(Options o) : options(std::move(o)) {}

  /// \brief Start of the iteration: D(:, n) = leading left singular vector of the
  /// Roger lag matrix of root n (rows h, all columns; from the symmetric eigenproblem of
  /// L L^T, largest entry positive); fallback D(i, i mod n_l) = 1.
  template <class Scalar>
  static Eigen::MatrixXd roger_start(const char* where, const AeroTable& t,
                                     const std::vector<Eigen::MatrixXd>& W,
                                     const detail::ConstraintGrid& g,
                                     const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& r,
                                     const FitOptions& o) {
    using MatrixXd = ase::detail::dependent<Scalar, Eigen::MatrixXd>;
    using VectorXd = ase::detail::dependent<Scalar, Eigen::VectorXd>;
    const Eigen::Index nh = t.nh, n_lags = r.size();
    MatrixXd D0 = MatrixXd::Zero(nh, n_lags);
    for (Eigen::Index i = 0; i < nh; ++i) D0(i, i % n_lags) = 1.0;
    for (Eigen::Index n = nh; n < n_lags; ++n) D0(n % nh, n) = 1.0;
    FitOptions ro = o;
    ro.fit_loads = false;
    const VectorXd rv = value_of(r);
    FitResult<double> rg;
    try {
      rg = Roger::run<double>(where, t, W, g, rv, ro);
    } catch (const invalid_input&) {
      return D0;  // Roger has more unknowns per term than the data allow
    }
    if (rg.status != Status::ok) return D0;
    for (Eigen::Index n = 0; n < n_lags; ++n) {
      const MatrixXd L = rg.approximation.E.middleRows(n * nh, nh);
      if (!(L.norm() > 0)) continue;
      // the leading left singular vector of L is the eigenvector of L L^T of the largest
      // eigenvalue: a symmetric eigensolver of nh x nh, which validate::spsd instantiates
      // anyway, instead of an SVD (BDCSVD alone cost 24 s of g++ -O1 in every translation
      // unit that fits). Squaring the singular values costs this vector no accuracy that
      // matters: it is the iteration's starting point. Sign: its largest entry positive.
      const Eigen::SelfAdjointEigenSolver<MatrixXd> es(MatrixXd(L * L.transpose()));
      if (es.info() != Eigen::Success) continue;
      VectorXd u = es.eigenvectors().col(nh - 1);
      Eigen::Index imax = 0;
      u.cwiseAbs().maxCoeff(&imax);
      if (u(imax) < 0) u = -u;
      D0.col(n) = u;
    }
    for (Eigen::Index i = 0; i < nh; ++i)
      if (!(D0.row(i).cwiseAbs().maxCoeff() > 1e-12)) D0(i, i % n_lags) += 1.0;
    return D0;
  }

  /// \brief Iterate D->E->D from `options.initial_D` (or the default start), then
  /// fit Q_L with the final E (3.3.3) (when `o.fit_loads`). The iteration options are
  /// `options`, with the deprecated members of `o` merged in (detail::merge_deprecated).
  template <class Scalar>
  FitResult<Scalar> run(const char* where, const AeroTable& t,
                        const std::vector<Eigen::MatrixXd>& W,
                        const detail::ConstraintGrid& g,
                        const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& r,
                        const FitOptions& o) const {
    using MatrixXd = ase::detail::dependent<Scalar, Eigen::MatrixXd>;
    using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
    using V = Eigen::Matrix<Scalar, NLag, 1>;
    const Eigen::Index nh = t.nh, nc = t.cols(), n_lags = r.size();
    if constexpr (NLag != Eigen::Dynamic)
      ASE_THROW_UNLESS(n_lags == NLag, where << ": argument 'roots' must have " << NLag
                                       << " entries for MinimumState<" << NLag << ">; found " << n_lags);
    const MinimumStateOptions ms = detail::merge_deprecated(where, o, options);
    ASE_THROW_UNLESS(ms.max_iterations >= 1, where << ": argument 'max_iterations' must be >= 1; found "
                                                   << ms.max_iterations);
    FitResult<Scalar> res;
    res.lag_roots = r;
    Approximation<Scalar>& a = res.approximation;
    a.nh = t.nh; a.nc = t.nc; a.ng = t.ng; a.nl = t.nl;
    a.A0 = Mat::Zero(t.rows(), nc); a.A1 = a.A0; a.A2 = a.A0;
    a.D = Mat::Zero(t.rows(), n_lags);
    a.E = Mat::Zero(n_lags, nc);
    a.R = r;
    if (ms.initial_D.size() > 0) {
      validate::shape(where, "initial_D", ms.initial_D, nh, n_lags);
      validate::finite(where, "initial_D", ms.initial_D);
      for (Eigen::Index n = 0; n < n_lags; ++n)
        ASE_THROW_UNLESS(ms.initial_D.col(n).cwiseAbs().maxCoeff() > 0,
                         where << ": argument 'initial_D' must have a nonzero term in each column; "
                                  "found column " << n << " zero");
      for (Eigen::Index i = 0; i < nh; ++i)
        ASE_THROW_UNLESS(ms.initial_D.row(i).cwiseAbs().maxCoeff() > 0,
                         where << ": argument 'initial_D' must have a nonzero term in each row; "
                                  "found row " << i << " zero");
      a.D.topRows(nh) = ms.initial_D.template cast<Scalar>();
    } else {
      const MatrixXd D0 = roger_start(where, t, W, g, r, o);
      a.D.topRows(nh) = D0.template cast<Scalar>();
    }
    const V rr = r;
    detail::TermSolver<Scalar, NLag> ts(t, W, g, rr);
    ts.cache_terms(nh * nc);  // every Q_h term is solved twice per iteration with the same block
    std::vector<detail::Term> colterms(static_cast<std::size_t>(nh));
    std::vector<detail::Term> rowterms(static_cast<std::size_t>(nc));
    for (Eigen::Index j = 0; j < nc; ++j) {
      for (Eigen::Index i = 0; i < nh; ++i) colterms[std::size_t(i)] = detail::Term{i, j};
      detail::check_counts(where, t, W, g, colterms, n_lags, "minimum-state E step (3.11) of a column");
    }
    for (Eigen::Index i = 0; i < nh; ++i) {
      for (Eigen::Index j = 0; j < nc; ++j) rowterms[std::size_t(j)] = detail::Term{i, j};
      detail::check_counts(where, t, W, g, rowterms, n_lags, "minimum-state D step (3.12) of a row");
    }
    V x(n_lags);
    auto e_step = [&]() -> Status {
      const Eigen::Matrix<Scalar, NLag, Eigen::Dynamic> P = a.D.topRows(nh).transpose();
      for (Eigen::Index j = 0; j < nc; ++j) {
        for (Eigen::Index i = 0; i < nh; ++i) colterms[std::size_t(i)] = detail::Term{i, j};
        const Status s = ts.solve(ms.solver, colterms, P, x, a.A0, a.A1, a.A2);
        if (s != Status::ok) return s;
        a.E.col(j) = x;
      }
      return Status::ok;
    };
    auto d_step = [&]() -> Status {
      const Eigen::Matrix<Scalar, NLag, Eigen::Dynamic> P = a.E;
      for (Eigen::Index i = 0; i < nh; ++i) {
        for (Eigen::Index j = 0; j < nc; ++j) rowterms[std::size_t(j)] = detail::Term{i, j};
        const Status s = ts.solve(ms.solver, rowterms, P, x, a.A0, a.A1, a.A2);
        if (s != Status::ok) return s;
        a.D.row(i) = x.transpose();
      }
      return Status::ok;
    };
    auto err_h = [&]() {
      const detail::ErrorReport e = detail::weighted_error(t, W, a, nh);
      return std::pair<double, double>(e.total_h, e.data_norm_h);
    };
    auto fail = [&](Status s, const std::string& what) {
      res.status = s;
      res.message = what + ": " + to_string(s);
    };
    Status s = e_step();
    if (s != Status::ok) {
      fail(s, "first E step (3.11)");
      detail::fill_errors(res, t, W);
      return res;
    }
    auto [e_prev, norm] = err_h();
    res.history.push_back(e_prev);
    const double floor = 1e-12 * norm;  // round-off level of the error (3.7)
    const double slack = 1e-9;  // relative round-off allowance of the monotone check
    bool converged = false;
    Approximation<Scalar> best = a;
    for (int it = 1; it <= ms.max_iterations && s == Status::ok; ++it) {
      best = a;
      s = d_step();
      if (s != Status::ok) { fail(s, "D step (3.12) of iteration " + std::to_string(it)); break; }
      const double e_d = err_h().first;
      s = e_step();
      if (s != Status::ok) { fail(s, "E step (3.11) of iteration " + std::to_string(it)); break; }
      const double e_e = err_h().first;
      res.iterations = it;
      res.history.push_back(e_e);
      if (ms.on_iteration) ms.on_iteration(it, e_e);
      if (!std::isfinite(e_e)) { fail(Status::not_finite, "iteration " + std::to_string(it)); break; }
      if (e_d > e_prev * (1 + slack) + floor || e_e > e_d * (1 + slack) + floor) {
        std::ostringstream os;
        os << "the error (3.7) increased in iteration " << it << ": " << e_prev << " -> " << e_d
           << " (D step) -> " << e_e << " (E step); returning the previous iterate";
        res.status = Status::error_increased;
        res.message = os.str();
        a = best;
        break;
      }
      if (detail::ms_converged(res.history, ms.tolerance, floor)) {
        converged = true;
        break;
      }
      e_prev = e_e;
    }
    if (res.status == Status::ok && !converged) {
      std::ostringstream os;
      os << "no convergence in " << ms.max_iterations << " D->E->D iterations (estimated remaining decrease of "
         << "the error " << detail::ms_remaining(res.history, floor) << " of itself, tolerance " << ms.tolerance
         << ")";
      res.status = Status::not_converged;
      res.message = os.str();
    }
    if (o.fit_loads && t.nl > 0 &&
        (res.status == Status::ok || res.status == Status::not_converged ||
         res.status == Status::error_increased)) {
      std::string note;
      const Status sl = detail::fit_load_rows<Scalar, NLag>(t, W, g, a, ms.solver, &note);
      if (!note.empty()) res.message += (res.message.empty() ? "" : "; ") + note;
      if (sl != Status::ok) fail(sl, "load rows (3.3.3)");
    }
    detail::fill_errors(res, t, W);
    return res;
  }
};

namespace detail {
template <class T, class = void>
struct is_weighting : std::false_type {};
template <class T>
struct is_weighting<T, std::void_t<decltype(std::declval<const T&>().weights(std::declval<const AeroTable&>()))>>
    : std::true_type {};
template <class M, class S, class = void>
struct is_fit_method : std::false_type {};
template <class M, class S>
struct is_fit_method<M, S, std::void_t<decltype(std::declval<const M&>().template run<S>(
                               std::declval<const char*>(), std::declval<const AeroTable&>(),
                               std::declval<const std::vector<Eigen::MatrixXd>&>(),
                               std::declval<const ConstraintGrid&>(),
                               std::declval<const Eigen::Matrix<S, Eigen::Dynamic, 1>&>(),
                               std::declval<const FitOptions&>()))>>
    : std::is_same<decltype(std::declval<const M&>().template run<S>(std::declval<const char*>(), std::declval<const AeroTable&>(),
                                               std::declval<const std::vector<Eigen::MatrixXd>&>(),
                                               std::declval<const ConstraintGrid&>(),
                                               std::declval<const Eigen::Matrix<S, Eigen::Dynamic, 1>&>(),
                                               std::declval<const FitOptions&>())),
                   FitResult<S>> {};
template <class T, class = void>
struct is_constraint_policy : std::false_type {};
template <class T>
struct is_constraint_policy<T, std::void_t<decltype(T::default_set(std::declval<const ConstraintOptions&>()))>>
    : std::true_type {};

/// A method's options in effect for the shared options `o`: the deprecated minimum-state
/// members of `o` merged into MinimumState<N>::options; other methods as given.
template <class Method>
Method with_deprecated_options(const char*, Method m, const FitOptions&) {
  return m;
}
template <int NLag>
MinimumState<NLag> with_deprecated_options(const char* where, MinimumState<NLag> m, const FitOptions& o) {
  m.options = merge_deprecated(where, o, std::move(m.options));
  return m;
}
}  // namespace detail

/// \brief The fitter: method x weighting x default constraint set.
/// \tparam Scalar double or ase::dual (coefficients; derivatives w.r.t. roots)
/// \tparam Method Roger or MinimumState<NLag>, a value that carries its own options
///         (`Method::options`): `template <class S> FitResult<S> run(where, table, weights,
///         constraint grid, roots, shared options) const` (or static)
/// \tparam Weighting UniformWeighting, NormalizationWeighting, PhysicalWeighting,
///         GivenWeighting: `std::vector<Eigen::MatrixXd> weights(const AeroTable&) const`
/// \tparam ConstraintPolicy Constraints<...>: `static TermConstraint default_set(const ConstraintOptions&)`
template <class Scalar, class Method = MinimumState<>, class Weighting = UniformWeighting,
          class ConstraintPolicy = Constraints<>>
class Fitter {
  static_assert(detail::is_fit_method<Method, Scalar>::value,
                "ase::rfa::Fitter: the Method policy must provide template <class S> "
                "FitResult<S> run(const char*, const AeroTable&, const std::vector<Eigen::MatrixXd>&, "
                "const detail::ConstraintGrid&, const Eigen::Matrix<S, Eigen::Dynamic, 1>&, const FitOptions&) "
                "const (or static), e.g. Roger or MinimumState<>");
  static_assert(detail::is_weighting<Weighting>::value,
                "ase::rfa::Fitter: the Weighting policy must provide "
                "std::vector<Eigen::MatrixXd> weights(const ase::AeroTable&) const");
  static_assert(detail::is_constraint_policy<ConstraintPolicy>::value,
                "ase::rfa::Fitter: the ConstraintPolicy must provide "
                "static TermConstraint default_set(const ConstraintOptions&), e.g. Constraints<SteadyMatch>");

 public:
  /// \brief A fitter with the shared options, a default method and a weighting policy
  /// object. Deprecated minimum-state members of `options` become the method's options.
  explicit Fitter(FitOptions options = {}, Weighting weighting = {})
      : Fitter(std::move(options), Method{}, std::move(weighting)) {}

  /// \brief A fitter with the shared options, a method carrying its own options (e.g.
  /// `MinimumState<>(ms)`) and a weighting policy object. Deprecated minimum-state
  /// members of `options` move into the method's options (FitOptions: the rule);
  /// throws ase::invalid_input when such a member and the same member of the method's
  /// options are both set and differ.
  Fitter(FitOptions options, Method method, Weighting weighting = {})
      : method_(detail::with_deprecated_options("ase::rfa::Fitter", std::move(method), options)),
        options_(detail::without_deprecated(std::move(options))),
        weighting_(std::move(weighting)) {}

  /// The shared options (roots, lag count, constraints, load rows); the deprecated
  /// minimum-state members are at their defaults (they moved into `method().options`).
  const FitOptions& options() const { return options_; }
  /// The method and its options in effect (`method().options`).
  const Method& method() const { return method_; }
  const Weighting& weighting() const { return weighting_; }

  /// \brief Fit with the roots of the options (or the default roots).
  FitResult<Scalar> fit(const AeroTable& table) const {
    const char* where = "ase::rfa::Fitter::fit";
    table.validate(where);
    Eigen::VectorXd r = options_.roots;
    if (r.size() == 0) {
      ASE_THROW_UNLESS(options_.lag_count >= 1, where << ": argument 'lag_count' must be >= 1; found "
                                                      << options_.lag_count);
      r = default_roots(options_.lag_count, table.k.maxCoeff() > 0 ? table.k.maxCoeff() : 1.0);
    }
    return fit(table, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>(r.template cast<Scalar>()));
  }

  /// \brief Fit with the given lag roots (in Scalar: dual roots give the
  /// derivatives of the coefficients with respect to the roots).
  FitResult<Scalar> fit(const AeroTable& table,
                        const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& roots) const {
    const char* where = "ase::rfa::Fitter::fit";
    const std::vector<Eigen::MatrixXd> W = weighting_.weights(table);
    detail::validate_request(where, table, W);
    validate_roots(where, roots);
    detail::check_default_set<ConstraintPolicy>(where, options_.constraints);
    const detail::ConstraintGrid g = detail::resolve_constraints(
        where, table, ConstraintPolicy::default_set(options_.constraints), options_.constraints);
    FitResult<Scalar> res = method_.template run<Scalar>(where, table, W, g, roots, options_);
    res.steady_k = g.steady_k;
    if (g.steady_k > 0) {
      std::ostringstream os;
      os << "steady match (3.17) at the lowest tabulated k = " << g.steady_k << " (no k = 0 in the table)";
      res.message += (res.message.empty() ? "" : "; ") + os.str();
    }
    if (res.status == Status::ok && !(res.relative_error < 0.999)) {
      std::ostringstream os;
      os << "the fit reproduces none of the weighted data (relative error (3.7) " << res.relative_error
         << "): the weights single out terms the approximation cannot follow";
      res.status = Status::degenerate;
      res.message += (res.message.empty() ? "" : "; ") + os.str();
    }
    return res;
  }

 private:
  Method method_;
  FitOptions options_;
  Weighting weighting_;
};

/// \brief Roger fit with uniform weights and the run-time constraints of `o`.
template <class = void>
FitResult<double> fit_roger(const AeroTable& table, const Eigen::VectorXd& roots,
                            FitOptions o = {}) {
  o.roots = roots;
  return Fitter<double, Roger>(o).fit(table);
}

/// \brief Minimum-state fit with uniform weights and the run-time constraints of `o`.
template <class = void>
FitResult<double> fit_minimum_state(const AeroTable& table, const Eigen::VectorXd& roots,
                                    FitOptions o = {}) {
  o.roots = roots;
  return Fitter<double, MinimumState<>>(o).fit(table);
}

/// \brief Minimum-state fit with `lag_count` default roots (default_roots).
template <class = void>
FitResult<double> fit_minimum_state(const AeroTable& table, Eigen::Index lag_count,
                                    FitOptions o = {}) {
  o.roots.resize(0);
  o.lag_count = lag_count;
  return Fitter<double, MinimumState<>>(o).fit(table);
}

/// \brief Minimum-state fit with uniform weights, the run-time constraints of `o` and
/// the method's options `ms`.
template <class = void>
FitResult<double> fit_minimum_state(const AeroTable& table, const Eigen::VectorXd& roots,
                                    FitOptions o, MinimumStateOptions ms) {
  o.roots = roots;
  return Fitter<double, MinimumState<>>(o, MinimumState<>(std::move(ms))).fit(table);
}

/// \brief Minimum-state fit with `lag_count` default roots and the method's options `ms`.
template <class = void>
FitResult<double> fit_minimum_state(const AeroTable& table, Eigen::Index lag_count,
                                    FitOptions o, MinimumStateOptions ms) {
  o.roots.resize(0);
  o.lag_count = lag_count;
  return Fitter<double, MinimumState<>>(o, MinimumState<>(std::move(ms))).fit(table);
}

}  // namespace ase::rfa

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#if ASE_INSTANTIATE_RFA_FITTER
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::rfa {
ASE_INST_ FitResult<double> fit_roger<>(const AeroTable&, const Eigen::VectorXd&, FitOptions);
ASE_INST_ FitResult<double> fit_minimum_state<>(const AeroTable&, const Eigen::VectorXd&, FitOptions);
ASE_INST_ FitResult<double> fit_minimum_state<>(const AeroTable&, Eigen::Index, FitOptions);
ASE_INST_ FitResult<double> fit_minimum_state<>(const AeroTable&, const Eigen::VectorXd&, FitOptions,
                                                MinimumStateOptions);
ASE_INST_ FitResult<double> fit_minimum_state<>(const AeroTable&, Eigen::Index, FitOptions, MinimumStateOptions);
}  // namespace ase::rfa
#undef ASE_INST_
#endif
