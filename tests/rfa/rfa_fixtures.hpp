#pragma once
// Synthetic aerodynamic tables shared by the rfa tests.
#include <complex>
#include <random>

#include <Eigen/Core>

#include <ase/core/aero_table.hpp>
#include <ase/models/synthetic.hpp>

namespace ase_test {

/// n reduced frequencies in [0, kmax], quadratically spaced (dense at low k).
inline Eigen::VectorXd table_k(int n = 14, double kmax = 1.5) {
  Eigen::VectorXd k(n);
  for (int i = 0; i < n; ++i) k(i) = kmax * double(i * i) / double((n - 1) * (n - 1));
  return k;
}

/// Data generated from a known rational model with `lags` lag terms (exact recovery).
inline ase::models::SyntheticModel synthetic(ase::models::SyntheticForm form, Eigen::Index nh = 3,
                                             Eigen::Index nc = 1, Eigen::Index ng = 1, Eigen::Index nl = 2,
                                             unsigned seed = 1, int lags = 4) {
  ase::models::SyntheticOptions o;
  o.nh = nh;
  o.nc = nc;
  o.ng = ng;
  o.nl = nl;
  o.lags = lags;
  o.form = form;
  o.seed = seed;
  return ase::models::synthetic_rational(o, table_k());
}

/// Data that no rational model of the fitted order reproduces exactly.
inline ase::AeroTable perturbed(ase::AeroTable t, double eps, unsigned seed = 7) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (auto& q : t.Q)
    for (Eigen::Index j = 0; j < q.cols(); ++j)
      for (Eigen::Index i = 0; i < q.rows(); ++i) q(i, j) += std::complex<double>(eps * U(gen), eps * U(gen));
  t.Q[0].imag().setZero();  // steady data are real
  return t;
}

/// max |a - b| relative to max(1, max |b|).
inline double max_rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

}  // namespace ase_test
