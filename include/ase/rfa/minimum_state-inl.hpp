#pragma once
/// \file minimum_state-inl.hpp
/// \brief Definitions of <ase/rfa/minimum_state.hpp> (core/config.hpp, `ASE_INLINE`).

#include <Eigen/SVD>

#include "ase/rfa/minimum_state.hpp"

namespace ase::rfa::detail {

ASE_INLINE double ms_remaining(const std::vector<double>& h, double floor) {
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
ASE_INLINE bool ms_converged(const std::vector<double>& h, double tolerance, double floor) {
  if (h.empty()) return false;
  if (h.back() <= floor) return true;
  if (h.size() >= 2 && std::abs(h[h.size() - 2] - h.back()) <= 1e-15 * h.back()) return true;  // stalled at round-off
  // the estimate needs two changes: the first iteration alone never converges
  return h.size() >= 3 && ms_remaining(h, floor) <= tolerance;
}


/// \brief Start of the iteration: D(:, n) = leading left singular vector of the
/// Roger lag matrix of root n (rows h, all columns; largest entry positive); fallback
/// D(i, i mod n_l) = 1.
ASE_INLINE Eigen::MatrixXd minimum_state_start(const char* where, const AeroTable& t,
                                             const std::vector<Eigen::MatrixXd>& W, const ConstraintGrid& g,
                                             const Eigen::VectorXd& r, const FitOptions& o) {
  const Eigen::Index nh = t.nh, n_lags = r.size();
  Eigen::MatrixXd D0 = Eigen::MatrixXd::Zero(nh, n_lags);
  for (Eigen::Index i = 0; i < nh; ++i) D0(i, i % n_lags) = 1.0;
  for (Eigen::Index n = nh; n < n_lags; ++n) D0(n % nh, n) = 1.0;
  FitOptions ro = o;
  ro.fit_loads = false;
  FitResult<double> rg;
  try {
    rg = Roger::run<double>(where, t, W, g, r, ro);
  } catch (const invalid_input&) {
    return D0;  // Roger has more unknowns per term than the data allow
  }
  if (rg.status != Status::ok) return D0;
  for (Eigen::Index n = 0; n < n_lags; ++n) {
    const Eigen::MatrixXd L = rg.approximation.E.middleRows(n * nh, nh);
    if (!(L.norm() > 0)) continue;
    // the leading left singular vector of L, by a singular value decomposition of L itself
    // (not the eigenproblem of L L^T, which squares its condition); sign: largest entry positive
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(L, Eigen::ComputeThinU);
    if (svd.info() != Eigen::Success) continue;
    Eigen::VectorXd u = svd.matrixU().col(0);
    Eigen::Index imax = 0;
    u.cwiseAbs().maxCoeff(&imax);
    if (u(imax) < 0) u = -u;
    D0.col(n) = u;
  }
  for (Eigen::Index i = 0; i < nh; ++i)
    if (!(D0.row(i).cwiseAbs().maxCoeff() > 1e-12)) D0(i, i % n_lags) += 1.0;
  return D0;
}

}  // namespace ase::rfa::detail
