#pragma once
// Shared fixtures of the statespace tests: random structures and approximations
// with a known rational form, so identities can be checked exactly.
#include <complex>
#include <random>

#include <Eigen/Dense>

#include <ase/modal/generalized.hpp>
#include <ase/rfa/approximation.hpp>
#include <ase/statespace/operations.hpp>
#include <ase/statespace/plant.hpp>

namespace ase_test_ss {

inline Eigen::MatrixXd random_matrix(std::mt19937& g, Eigen::Index r, Eigen::Index c,
                                     double lo = -1.0, double hi = 1.0) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = u(g);
  return m;
}

inline Eigen::MatrixXd random_spd(std::mt19937& g, Eigen::Index n, double shift) {
  const Eigen::MatrixXd x = random_matrix(g, n, n);
  return (x * x.transpose() * 0.3 + shift * Eigen::MatrixXd::Identity(n, n)).eval();
}

/// Random h-set matrices: M ~ I, K with frequencies of order 1..10, light damping.
inline ase::modal::GeneralizedMatrices<double> random_structure(std::mt19937& g, Eigen::Index nh,
                                                                Eigen::Index nc,
                                                                bool with_psi = true) {
  ase::modal::GeneralizedMatrices<double> s;
  s.Mhh = random_spd(g, nh, 1.0);
  s.Khh = random_spd(g, nh, 4.0) * 10.0;
  s.Bhh = random_spd(g, nh, 0.1) * 0.05;
  s.Mhc = random_matrix(g, nh, nc) * 0.1;
  if (with_psi)
    s.psi = Eigen::MatrixXd::Identity(nh, nh) + 0.2 * random_matrix(g, nh, nh);
  else
    s.psi = Eigen::MatrixXd::Identity(nh, nh);
  s.omega2 = s.Khh.diagonal();
  return s;
}

/// Random rational approximation with negative distinct roots and A_hG2 = 0.
inline ase::rfa::Approximation<double> random_approximation(std::mt19937& g, Eigen::Index nh,
                                                            Eigen::Index nc, Eigen::Index ng,
                                                            Eigen::Index na,
                                                            Eigen::Index nl = 0) {
  ase::rfa::Approximation<double> a;
  a.nh = nh;
  a.nc = nc;
  a.ng = ng;
  a.nl = nl;
  const Eigen::Index r = nh + nl, c = nh + nc + ng;
  a.A0 = random_matrix(g, r, c) * 0.5;
  a.A1 = random_matrix(g, r, c) * 0.5;
  a.A2 = random_matrix(g, r, c) * 0.2;
  a.A2.rightCols(ng).setZero();
  a.D = random_matrix(g, r, na);
  a.E = random_matrix(g, na, c);
  a.R.resize(na);
  for (Eigen::Index j = 0; j < na; ++j) a.R(j) = -0.2 * double(j + 1) - 0.05;
  return a;
}

}  // namespace ase_test_ss

namespace ase_test_ss {

/// Random stable system with n states, m inputs, p outputs and names prefix.
inline ase::statespace::StateSpaceX<double> random_system(std::mt19937& g, Eigen::Index n, Eigen::Index m,
                                              Eigen::Index p, const std::string& prefix = "") {
  ase::statespace::StateSpaceX<double> s;
  s.A = random_matrix(g, n, n) - 2.5 * Eigen::MatrixXd::Identity(n, n);
  s.B = random_matrix(g, n, m);
  s.C = random_matrix(g, p, n);
  s.D = random_matrix(g, p, m) * 0.3;
  if (!prefix.empty()) {
    for (Eigen::Index i = 0; i < m; ++i) s.input_names.push_back(prefix + ".u" + std::to_string(i));
    for (Eigen::Index i = 0; i < p; ++i) s.output_names.push_back(prefix + ".y" + std::to_string(i));
  }
  return s;
}

}  // namespace ase_test_ss
