#pragma once
// Exact rational p-k test models: random SPD M and K (in-vacuo frequencies 1 to 20),
// Q(ik) = A0 + ik A1 + (ik)^2 A2 + D diag(ik / (ik - g)) E tabulated at k = 0 and
// n_k values from 0.01 to 2, with A0 = -K^(1/2) S K^(1/2) built so that K + q A0 is
// singular exactly at the given dynamic pressures (divergence, det(K + q Q(0)) = 0).
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "ase/core/aero_table.hpp"
#include "ase/modal/generalized.hpp"

namespace ase_test {

struct RationalPkModel {
  ase::modal::GeneralizedMatrices<double> structure;
  ase::AeroTable table;
  std::vector<double> q_divergence;  ///< the dynamic pressures where K + q A0 is singular
};

inline RationalPkModel rational_pk_model(Eigen::Index nh, unsigned seed, std::vector<double> q_div = {},
                                         Eigen::Index n_k = 19) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rnd = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < c; ++j) m(i, j) = u(gen);
    return m;
  };
  auto orth = [&](Eigen::Index n) { return Eigen::HouseholderQR<Eigen::MatrixXd>(rnd(n, n)).householderQ() * Eigen::MatrixXd::Identity(n, n); };
  RationalPkModel m;
  const Eigen::MatrixXd Um = orth(nh), Uk = orth(nh);
  Eigen::VectorXd mass(nh), w(nh);
  for (Eigen::Index i = 0; i < nh; ++i) {
    mass(i) = 1.0 + 0.5 * (u(gen) + 1.0);
    w(i) = 1.0 + 19.0 * double(i) / double(std::max<Eigen::Index>(nh - 1, 1));
  }
  const Eigen::MatrixXd M = Um * mass.asDiagonal() * Um.transpose();
  // K = M^(1/2) Uk diag(w^2) Uk^T M^(1/2): frequencies exactly w
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> em(M);
  const Eigen::MatrixXd Mh = em.operatorSqrt();
  Eigen::MatrixXd K = Mh * Uk * w.array().square().matrix().asDiagonal() * Uk.transpose() * Mh;
  K = 0.5 * (K + K.transpose()).eval();
  m.structure.Mhh = M;
  m.structure.Khh = K;
  m.structure.Bhh = Eigen::MatrixXd::Zero(nh, nh);
  m.structure.Mhc = Eigen::MatrixXd::Zero(nh, 0);
  m.structure.psi = Eigen::MatrixXd::Identity(nh, nh);
  // S: eigenvalues 1/q for the divergence pressures, the rest negative (stiffening)
  Eigen::VectorXd sig(nh);
  for (Eigen::Index i = 0; i < nh; ++i) sig(i) = -0.002 * (1.0 + 0.5 * (u(gen) + 1.0));
  for (size_t i = 0; i < q_div.size() && Eigen::Index(i) < nh; ++i) sig(Eigen::Index(i)) = 1.0 / q_div[i];
  const Eigen::MatrixXd Us = orth(nh);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ek(K);
  const Eigen::MatrixXd Kh = ek.operatorSqrt();
  const Eigen::MatrixXd A0 = -Kh * Us * sig.asDiagonal() * Us.transpose() * Kh;
  const Eigen::MatrixXd R1 = rnd(nh, nh), R2 = rnd(nh, nh);
  const Eigen::MatrixXd A1 = 0.02 * (R1 * R1.transpose() + double(nh) * Eigen::MatrixXd::Identity(nh, nh)) / double(nh) + 0.01 * rnd(nh, nh);
  const Eigen::MatrixXd A2 = 0.01 * (R2 * R2.transpose()) / double(nh);
  const Eigen::MatrixXd D = 0.02 * rnd(nh, 2), E = 0.02 * rnd(2, nh);
  const double g[2] = {-0.2, -0.8};
  m.table.nh = nh;
  m.table.semichord = 1.0;
  m.table.k.resize(n_k + 1);
  m.table.k(0) = 0.0;
  m.table.k.tail(n_k) = Eigen::VectorXd::LinSpaced(n_k, 0.01, 2.0);
  for (Eigen::Index i = 0; i <= n_k; ++i) {
    const std::complex<double> s(0.0, m.table.k(i));
    Eigen::MatrixXcd Q = A0.cast<std::complex<double>>() + s * A1.cast<std::complex<double>>() + s * s * A2.cast<std::complex<double>>();
    for (int l = 0; l < 2; ++l) Q += (s / (s - g[l])) * (D.col(l).cast<std::complex<double>>() * E.row(l).cast<std::complex<double>>());
    m.table.Q.push_back(Q);
  }
  m.q_divergence = q_div;
  return m;
}

}  // namespace ase_test
