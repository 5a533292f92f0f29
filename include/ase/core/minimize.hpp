#pragma once
/// \file minimize.hpp
/// \brief One-dimensional minimization without derivatives (brent_min): the MIMO margins
/// refine the frequency of a minimum singular value with it (margins/mimo.hpp), next to
/// the bracketing root finder of core/bracketing.hpp. Plain scalar code, no Eigen kernels.

#include <cmath>

namespace ase {

/// \brief Brent's minimization of f on [a, b]: golden-section steps with parabolic
/// interpolation through the three best points when it is safe (R. P. Brent, "Algorithms
/// for Minimization without Derivatives", 1973, ch. 5).
///
/// Stops when the bracket around the best point x is within 2 (rel_tol |x| + 1e-300) of it
/// (`converged` true) or after max_iter evaluations beyond the first (`converged` false).
/// A local minimizer: f is assumed unimodal on [a, b].
/// \tparam F callable double -> double
/// \param fmin f at the returned point
/// \return the best point found
template <class F>
double brent_min(const F& f, double a, double b, double rel_tol, int max_iter, double& fmin,
                 bool& converged) {
  const double cg = 0.3819660112501051;
  double x = a + cg * (b - a), w = x, v = x;
  double fx = f(x), fw = fx, fv = fx;
  double dd = 0, e = 0;
  converged = false;
  for (int it = 0; it < max_iter; ++it) {
    const double xm = 0.5 * (a + b);
    const double tol1 = rel_tol * std::abs(x) + 1e-300, tol2 = 2 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (b - a)) {
      converged = true;
      break;
    }
    bool golden = true;
    if (std::abs(e) > tol1) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::abs(q);
      const double etemp = e;
      e = dd;
      if (!(std::abs(p) >= std::abs(0.5 * q * etemp) || p <= q * (a - x) || p >= q * (b - x))) {
        dd = p / q;
        const double u = x + dd;
        if (u - a < tol2 || b - u < tol2) dd = xm >= x ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x >= xm) ? a - x : b - x;
      dd = cg * e;
    }
    const double u = std::abs(dd) >= tol1 ? x + dd : x + (dd >= 0 ? tol1 : -tol1);
    const double fu = f(u);
    if (fu <= fx) {
      if (u >= x) a = x; else b = x;
      v = w; fv = fw; w = x; fw = fx; x = u; fx = fu;
    } else {
      if (u < x) a = u; else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw; w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  fmin = fx;
  return x;
}

}  // namespace ase
