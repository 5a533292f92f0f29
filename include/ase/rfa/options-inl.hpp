#pragma once
/// \file options-inl.hpp
/// \brief Definitions of <ase/rfa/options.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/rfa/options.hpp"

namespace ase::rfa {

ASE_INLINE Eigen::VectorXd default_roots(Eigen::Index count, double k_max) {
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

namespace detail {

ASE_INLINE ErrorReport weighted_error_of(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                              const Approximation<double>& v, Eigen::Index rows) {
  ErrorReport e;
  const Eigen::Index nc = t.cols(), na = v.R.size();
  e.per_term = Eigen::MatrixXd::Zero(rows, nc);
  e.per_k = Eigen::VectorXd::Zero(t.size());
  // Lag part of (3.5)-(3.6) at k: D diag(k^2 / (k^2 + r^2)) E and D diag(-k r / (k^2 + r^2)) E,
  // one product D [Kr E, Ki E] (rows x 2 nc) per k
  Eigen::MatrixXd KE(na, 2 * nc), F(rows, 2 * nc);
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    const double k = t.k(l), k2 = k * k;
    for (Eigen::Index n = 0; n < na; ++n) {
      const double den = k2 + v.R(n) * v.R(n);
      KE.row(n).head(nc) = (k2 / den) * v.E.row(n);
      KE.row(n).tail(nc) = (-k * v.R(n) / den) * v.E.row(n);
    }
    F.noalias() = v.D.topRows(rows) * KE;
    const Eigen::MatrixXcd& Q = t.Q[std::size_t(l)];
    const Eigen::MatrixXd& Wl = W[std::size_t(l)];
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

}  // namespace detail
}  // namespace ase::rfa
