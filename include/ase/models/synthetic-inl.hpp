#pragma once
/// \file synthetic-inl.hpp
/// \brief Definitions of <ase/models/synthetic.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/models/synthetic.hpp"

#include <random>

namespace ase::models {

ASE_INLINE SyntheticModel synthetic_rational(const SyntheticOptions& o, const Eigen::VectorXd& k) {
  const char* where = "ase::models::synthetic_rational";
  ASE_THROW_UNLESS(o.nh >= 1, where << ": argument 'nh' must be >= 1; found " << o.nh);
  ASE_THROW_UNLESS(o.nc >= 0 && o.ng >= 0 && o.nl >= 0,
                   where << ": arguments 'nc', 'ng', 'nl' must be >= 0; found " << o.nc << ", "
                         << o.ng << ", " << o.nl);
  validate::reduced_frequencies(where, "k", k);
  std::mt19937 gen(o.seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) m(i, j) = U(gen);
    return m;
  };
  const double kmax = std::max(k.maxCoeff(), 1e-3);
  Eigen::VectorXd roots = o.roots;
  if (roots.size() == 0) {
    ASE_THROW_UNLESS(o.lags >= 1, where << ": argument 'lags' must be >= 1; found " << o.lags);
    roots.resize(o.lags);
    std::uniform_real_distribution<double> u(0.2, 0.8);
    for (Eigen::Index n = 0; n < o.lags; ++n)
      roots(n) = -kmax * (0.05 + 1.45 * (double(n) + u(gen)) / double(o.lags));
  }
  for (Eigen::Index n = 0; n < roots.size(); ++n)
    ASE_THROW_UNLESS(std::isfinite(roots(n)) && roots(n) < 0,
                     where << ": argument 'roots' must be negative; found roots[" << n
                           << "] = " << roots(n));
  const Eigen::Index rows = o.nh + o.nl, cols = o.nh + o.nc + o.ng, n_lags = roots.size();
  SyntheticModel m;
  m.roots = roots;
  rfa::Approximation<double>& a = m.truth;
  a.nh = o.nh; a.nc = o.nc; a.ng = o.ng; a.nl = o.nl;
  a.A0 = rnd(rows, cols);
  a.A1 = rnd(rows, cols);
  a.A2 = 0.1 * rnd(rows, cols);
  if (o.zero_A1) a.A1.setZero();
  if (o.zero_A2) a.A2.setZero();
  a.A2.rightCols(o.ng).setZero();  // gust columns: A_G2 = 0 (chapter 7)
  if (o.form == SyntheticForm::minimum_state) {
    a.R = roots;
    a.D = rnd(rows, n_lags);
    a.E = rnd(n_lags, cols);
  } else {
    const Eigen::Index na = n_lags * o.nh;
    a.R.resize(na);
    a.D = Eigen::MatrixXd::Zero(rows, na);
    for (Eigen::Index n = 0; n < n_lags; ++n)
      for (Eigen::Index i = 0; i < o.nh; ++i) {
        a.R(n * o.nh + i) = roots(n);
        a.D(i, n * o.nh + i) = 1.0;
      }
    a.D.bottomRows(o.nl) = rnd(o.nl, na);
    a.E = rnd(na, cols);
  }
  AeroTable& t = m.table;
  t.k = k;
  t.nh = o.nh; t.nc = o.nc; t.ng = o.ng; t.nl = o.nl;
  t.semichord = o.semichord;
  t.Q.resize(std::size_t(k.size()));
  Eigen::MatrixXd re, im;
  for (Eigen::Index l = 0; l < k.size(); ++l) {
    a.evaluate_ik(k(l), re, im);
    t.Q[std::size_t(l)] = re.cast<std::complex<double>>() +
                          std::complex<double>(0, 1) * im.cast<std::complex<double>>();
  }
  return m;
}

}  // namespace ase::models
