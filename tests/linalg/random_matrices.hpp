#pragma once
// Seeded random test matrices shared by the linalg and gust tests.
#include <random>

#include <Eigen/Dense>

namespace ase_test {

/// r x c matrix with entries uniform in [-1, 1], reproducible from `seed`.
inline Eigen::MatrixXd random_matrix(Eigen::Index r, Eigen::Index c, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = u(g);
  return m;
}

/// Random n x n matrix shifted so that its spectrum lies in Re(lambda) <= -0.5; it
/// has complex and real eigenvalues (2x2 blocks in its real Schur form).
inline Eigen::MatrixXd random_stable(Eigen::Index n, unsigned seed) {
  const Eigen::MatrixXd B = random_matrix(n, n, seed);
  if (n == 0) return B;
  const double shift = B.eigenvalues().real().maxCoeff() + 0.5;
  return B - shift * Eigen::MatrixXd::Identity(n, n);
}

}  // namespace ase_test
