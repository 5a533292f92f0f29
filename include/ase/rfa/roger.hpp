#pragma once
/// \file roger.hpp
/// \brief Roger's method (3.3)-(3.4), (3.10): a Method policy of rfa::Fitter.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/rfa/approximation.hpp"
#include "ase/rfa/constraints.hpp"
#include "ase/rfa/options.hpp"
#include "ase/rfa/term_solver.hpp"

namespace ase::rfa {

/// \brief Method policy (docs/rfa.md, "Method policies"): Roger's approximation (3.3),
/// solved term by term with (3.10) and cast into the form (3.2) by (3.4): n_a = n_l n_h.
/// It has no options of its own (the shared ones are FitOptions).
struct Roger {
  /// \brief The method's name in a model file and the results: "roger".
  static const char* name() noexcept { return "roger"; }

  /// \brief Fit Q_h term by term, then Q_L with the resulting E (3.3.3) (when
  /// `o.fit_loads`). Reads only the shared members of `o`.
  template <class Scalar>
  static FitResult<Scalar> run(const char* where, const AeroTable& t,
                               const std::vector<Eigen::MatrixXd>& W,
                               const ConstraintGrid& g,
                               const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& r,
                               const FitOptions& o) {
    using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
    using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
    const Eigen::Index nh = t.nh, nc = t.cols(), n_lags = r.size(), na = nh * n_lags;
    FitResult<Scalar> res;
    res.lag_roots = r;
    res.approximation = zero_approximation<Scalar>(t, na);
    Approximation<Scalar>& a = res.approximation;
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
          fill_errors(res, t, W);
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
    fill_errors(res, t, W);
    res.history.push_back(res.error_h);
    return res;
  }
};

}  // namespace ase::rfa
