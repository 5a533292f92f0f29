#pragma once
/// \file root_optimization.hpp
/// \brief Lag-root optimization: move the roots of R in Eq. (3.2) to reduce the
/// weighted error (3.7) of Q_h, starting from given roots.
///
/// The objective is \f$f(r) = \varepsilon_h^2(r) = \min_{A, D, E} \sum W^2 |\tilde Q_h - Q_h|^2\f$
/// (the value of the inner fit). By the envelope theorem (variable projection)
/// its gradient is the partial derivative of the squared error with respect to
/// r at the fitted coefficients held fixed -- with the constrained coefficients
/// of (3.18) and (3.20) recomputed, since they depend on r through K(k_g),
/// K(k_f). That partial derivative is computed exactly with dual numbers. The
/// roots are parameterized as \f$r_n = -e^{u_n}\f$ (they stay negative) and
/// moved by BFGS with an Armijo backtracking line search on the true objective,
/// so every accepted step lowers the error.

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/dual.hpp"
#include "ase/rfa/fitter.hpp"

namespace ase::rfa {

/// \brief Options of optimize_roots().
struct RootOptimizationOptions {
  int max_iterations = 20;       ///< BFGS iterations
  double tolerance = 1e-6;       ///< stop when f decreases by less than tolerance * f in an iteration
  double min_separation = 1e-3;  ///< roots closer than this (relative to max |r|) are rejected
  double max_step = 0.5;         ///< largest change of log|r_n| in one step
};

/// \brief Result of optimize_roots(): the final fit and the error before and after.
struct RootOptimizationResult {
  FitResult<double> fit;          ///< fit (with load rows) at the optimized roots
  Eigen::VectorXd roots_before;   ///< starting roots
  Eigen::VectorXd roots_after;    ///< optimized roots (negative, distinct)
  double error_before = 0.0;      ///< error_h (3.7) of Q_h at the starting roots
  double error_after = 0.0;       ///< error_h at the optimized roots (<= error_before)
  Eigen::VectorXd gradient;       ///< d(error_h^2)/dr at the optimized roots
  std::vector<double> history;    ///< error_h after each accepted step
  int iterations = 0;             ///< accepted steps
  Status status = Status::ok;     ///< ok, not_converged (iteration limit), or the inner fit's status
  std::string message;            ///< details
};

namespace detail {

/// \brief \f$\varepsilon_h^2\f$ and its gradient with respect to the n_l distinct
/// roots at fixed free coefficients (envelope theorem), by dual numbers.
/// `root_of[a]` maps aerodynamic state a of R to its distinct root.
ASE_INLINE double error_h2_and_gradient(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                             const ConstraintGrid& g, const Approximation<double>& a,
                             const Eigen::VectorXd& r,
                             const std::vector<Eigen::Index>& root_of,
                             Eigen::VectorXd& grad);
}  // namespace detail

/// \brief Optimize the lag roots of a fitter, starting from `roots`.
/// \tparam Method, Weighting, ConstraintPolicy as in Fitter (a Method with a Dynamic lag count;
///         each aerodynamic state of its approximation on one of the roots)
template <class Method, class Weighting, class ConstraintPolicy>
RootOptimizationResult optimize_roots(const Fitter<double, Method, Weighting, ConstraintPolicy>& fitter,
                                      const AeroTable& table, const Eigen::VectorXd& roots,
                                      const RootOptimizationOptions& opt = {}) {
  using Eigen::MatrixXd;
  using Eigen::VectorXd;
  const char* where = "ase::rfa::optimize_roots";
  table.validate(where);
  validate_roots(where, roots);
  ASE_THROW_UNLESS(opt.max_iterations >= 0, where << ": argument 'max_iterations' must be >= 0; found "
                                                  << opt.max_iterations);
  ASE_THROW_UNLESS(opt.min_separation > 0 && opt.min_separation < 1,
                   where << ": argument 'min_separation' must be in (0, 1); found " << opt.min_separation);
  const std::vector<MatrixXd> W = fitter.weighting().weights(table);
  detail::validate_request(where, table, W);
  const ConstraintGrid g = fitter.constraints().resolve(where, table, fitter.options().constraints);
  const Eigen::Index n_lags = roots.size();
  // the distinct root of each aerodynamic state: R repeats the roots (Roger (3.4): n_l nh
  // states) or is the roots (minimum state)
  std::vector<Eigen::Index> root_of;
  auto map_states = [&](const Eigen::VectorXd& R, const VectorXd& r) {
    root_of.assign(std::size_t(R.size()), 0);
    for (Eigen::Index s = 0; s < R.size(); ++s)
      for (Eigen::Index n = 0; n < r.size(); ++n)
        if (R(s) == r(n)) root_of[std::size_t(s)] = n;
  };

  FitOptions fo = fitter.options();
  fo.fit_loads = false;
  RootOptimizationResult res;
  res.roots_before = roots;
  auto evaluate = [&](const VectorXd& r, FitResult<double>& fit, VectorXd& grad) {
    fit = fitter.method().template run<double>(where, table, W, g, r, fo);
    map_states(fit.approximation.R, r);
    return detail::error_h2_and_gradient(table, W, g, fit.approximation, r, root_of, grad);
  };
  auto separated = [&](const VectorXd& r) {
    const double s = r.cwiseAbs().maxCoeff();
    for (Eigen::Index n = 0; n < r.size(); ++n)
      for (Eigen::Index m = 0; m < n; ++m)
        if (std::abs(r(n) - r(m)) < opt.min_separation * s) return false;
    return true;
  };
  VectorXd r = roots, gr;
  FitResult<double> fit;
  double f = evaluate(r, fit, gr);
  res.error_before = fit.error_h;
  if (fit.status != Status::ok && fit.status != Status::not_converged) {
    res.status = fit.status;
    res.message = "inner fit at the starting roots: " + fit.message;
  }
  VectorXd u = (-r.array()).log().matrix();
  VectorXd gu = gr.cwiseProduct(r);  // dr/du = r
  MatrixXd H = MatrixXd::Identity(n_lags, n_lags);  // inverse Hessian estimate
  bool converged = false;
  for (int it = 0; it < opt.max_iterations && res.status == Status::ok; ++it) {
    VectorXd p = -(H * gu);
    if (p.dot(gu) >= 0) { H.setIdentity(); p = -gu; }
    const double pmax = p.cwiseAbs().maxCoeff();
    if (!(pmax > 0)) { converged = true; break; }
    if (pmax > opt.max_step) p *= opt.max_step / pmax;
    double step = 1.0;
    bool accepted = false;
    VectorXd un, rn, gn;
    FitResult<double> fn;
    double fnv = f;
    for (int ls = 0; ls < 30; ++ls, step *= 0.5) {
      un = u + step * p;
      rn = -(un.array().exp()).matrix();
      if (!separated(rn)) continue;
      fnv = evaluate(rn, fn, gn);
      if (fn.status != Status::ok && fn.status != Status::not_converged) continue;
      if (fnv <= f + 1e-4 * step * p.dot(gu)) { accepted = true; break; }
    }
    if (!accepted) { converged = true; break; }  // no descent left along the gradient
    const VectorXd gun = gn.cwiseProduct(rn);
    const VectorXd s = un - u, y = gun - gu;
    const double sy = s.dot(y);
    if (sy > 1e-14 * s.norm() * y.norm()) {  // BFGS update of the inverse Hessian
      const double rho = 1.0 / sy;
      const MatrixXd I = MatrixXd::Identity(n_lags, n_lags);
      H = (I - rho * s * y.transpose()) * H * (I - rho * y * s.transpose()) + rho * s * s.transpose();
    }
    const double fold = f;
    u = un; r = rn; gu = gun; gr = gn; f = fnv; fit = fn;
    ++res.iterations;
    res.history.push_back(fit.error_h);
    if (fold - f <= opt.tolerance * fold) { converged = true; break; }
  }
  if (res.status == Status::ok && !converged && opt.max_iterations > 0) {
    res.status = Status::not_converged;
    res.message = "root optimization stopped at the iteration limit " + std::to_string(opt.max_iterations);
  }
  res.roots_after = r;
  res.gradient = gr;
  res.error_after = fit.error_h;
  // the final fit with the load rows, at the optimized roots, through Fitter::fit so that
  // it reports what every fit reports (steady_k and its note, the degenerate status)
  res.fit = fitter.fit(table, VectorXd(r));
  return res;
}

}  // namespace ase::rfa

#if !ASE_COMPILED
#include "ase/rfa/root_optimization-inl.hpp"
#endif
