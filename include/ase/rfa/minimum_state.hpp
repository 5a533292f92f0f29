#pragma once
/// \file minimum_state.hpp
/// \brief The minimum-state method (3.11)-(3.16): a Method policy of rfa::Fitter, the
/// D->E->D iteration with the reduced solve of term_solver.hpp.

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/rfa/approximation.hpp"
#include "ase/rfa/constraints.hpp"
#include "ase/rfa/options.hpp"
#include "ase/rfa/roger.hpp"
#include "ase/rfa/term_solver.hpp"

namespace ase::rfa {

namespace detail {
/// The relative decrease of the error (3.7) the minimum-state iteration has still to make,
/// estimated from its history (errors after each iteration): geometric extrapolation of the
/// last two changes, or the last relative change when they are not geometric.
ASE_INLINE double ms_remaining(const std::vector<double>& h, double floor);
/// The minimum-state convergence test of MinimumStateOptions::tolerance.
ASE_INLINE bool ms_converged(const std::vector<double>& h, double tolerance, double floor);
/// \brief Start of the iteration: D(:, n) = leading left singular vector of the Roger lag
/// matrix of root n (rows h, all columns; largest entry positive), from a Roger fit with the
/// same weights and constraints; fallback D(i, i mod n_l) = 1.
ASE_INLINE Eigen::MatrixXd minimum_state_start(const char* where, const AeroTable& t,
                                               const std::vector<Eigen::MatrixXd>& W, const ConstraintGrid& g,
                                               const Eigen::VectorXd& r, const FitOptions& o);
}  // namespace detail

/// \brief Method policy (docs/rfa.md, "Method policies"): minimum-state approximation, D->E->D iteration of
/// Eqs. (3.11)-(3.12) with the reduced solve (3.13)-(3.16).
/// \tparam NLag lag count n_l of the manual (the number of lag roots, n_lags in the code)
///         known at compile time, or Dynamic (`nl` is the number of load rows of AeroTable
///         and Approximation).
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
  /// \brief The method's name in a model file and the results: "minimum_state".
  static const char* name() noexcept { return "minimum_state"; }

  /// \brief Iterate D->E->D from `options.initial_D` (or the default start,
  /// detail::minimum_state_start), then fit Q_L with the final E (3.3.3) (when `o.fit_loads`).
  template <class Scalar>
  FitResult<Scalar> run(const char* where, const AeroTable& t,
                        const std::vector<Eigen::MatrixXd>& W,
                        const ConstraintGrid& g,
                        const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& r,
                        const FitOptions& o) const {
    using V = Eigen::Matrix<Scalar, NLag, 1>;
    const Eigen::Index nh = t.nh, nc = t.cols(), n_lags = r.size();
    if constexpr (NLag != Eigen::Dynamic)
      ASE_THROW_UNLESS(n_lags == NLag, where << ": argument 'roots' must have " << NLag
                                       << " entries for MinimumState<" << NLag << ">; found " << n_lags);
    const MinimumStateOptions& ms = options;
    ASE_THROW_UNLESS(ms.max_iterations >= 1, where << ": argument 'max_iterations' must be >= 1; found "
                                                   << ms.max_iterations);
    FitResult<Scalar> res;
    res.lag_roots = r;
    res.approximation = zero_approximation<Scalar>(t, n_lags);
    Approximation<Scalar>& a = res.approximation;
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
      a.D.topRows(nh) = ms.initial_D.cast<Scalar>();
    } else {
      const Eigen::MatrixXd D0 = detail::minimum_state_start(where, t, W, g, value_of(r), o);
      a.D.topRows(nh) = D0.cast<Scalar>();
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
      fill_errors(res, t, W);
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
    fill_errors(res, t, W);
    return res;
  }
};

}  // namespace ase::rfa

#if !ASE_COMPILED
#include "ase/rfa/minimum_state-inl.hpp"
#endif
