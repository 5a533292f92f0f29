#pragma once
// Seeded random gain-open vehicles with a stabilizing gain matrix, for the margins tests.
#include <cmath>
#include <random>

#include <Eigen/Core>
#include <Eigen/QR>

#include "ase/margins/open_loop.hpp"

namespace ase_test {

struct RandomLoop {
  ase::statespace::StateSpace<double> vehicle;
  Eigen::MatrixXd G;
};

/// n states; modes with frequencies log-uniform in [0.1, 100] rad/s and damping
/// in [0.03, 0.4], rotated by a random orthogonal similarity; random B, C, D, G,
/// G halved until the closed loop (4.33) is stable.
inline RandomLoop random_loop(int n, int nu, int ny, unsigned seed, bool feedthrough = true) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  RandomLoop r;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  int k = 0;
  for (; k + 1 < n; k += 2) {
    const double w = std::pow(10.0, -1 + 3 * U(gen)), z = 0.03 + 0.37 * U(gen);
    A(k, k) = A(k + 1, k + 1) = -z * w;
    A(k, k + 1) = w * std::sqrt(1 - z * z);
    A(k + 1, k) = -w * std::sqrt(1 - z * z);
  }
  if (k < n) A(k, k) = -std::pow(10.0, -1 + 2 * U(gen));
  Eigen::MatrixXd X(n, n);
  for (int i = 0; i < n * n; ++i) X(i) = N01(gen);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(X).householderQ();
  r.vehicle.A = Q * A * Q.transpose();
  r.vehicle.B.resize(n, nu);
  r.vehicle.C.resize(ny, n);
  r.vehicle.D = Eigen::MatrixXd::Zero(ny, nu);
  for (int i = 0; i < n * nu; ++i) r.vehicle.B(i) = N01(gen);
  for (int i = 0; i < n * ny; ++i) r.vehicle.C(i) = N01(gen);
  if (feedthrough)
    for (int i = 0; i < ny * nu; ++i) r.vehicle.D(i) = 0.3 * N01(gen);
  r.G.resize(nu, ny);
  for (int i = 0; i < nu * ny; ++i) r.G(i) = N01(gen) * std::sqrt(double(n));
  for (int it = 0; it < 200; ++it) {
    const auto cl = ase::margins::closed_loop_matrix(r.vehicle, r.G);
    if (cl.status == ase::Status::ok && ase::margins::spectral_abscissa(cl.A) < 0) break;
    r.G *= 0.5;
  }
  return r;
}

}  // namespace ase_test
