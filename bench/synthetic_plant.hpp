#pragma once
// The synthetic plant of the flutter benchmarks (bench_flutter: n_h = 50, n_l = 8;
// bench_large: n_h = 200, n_l = 10): A(V) in the layout of (4.5),
//   [0 I 0; -(K + q A0), -(q b/V) A1, -q D; 0 E (V/b) R],
// K = diag(omega²) with omega linearly spaced from 1 to omega_max, A0 and A1 random
// couplings of size `coupling` (A1 with 0.05 on its diagonal), D and E random of size
// 0.05, R the lag roots -0.1 .. -2 (std::srand(42) before the draws: deterministic).
#include <cstdlib>

#include <Eigen/Core>

#include "ase/core/flight_condition.hpp"

namespace ase_bench {

struct SyntheticPlant {
  Eigen::Index nh, nl;
  Eigen::VectorXd omega;
  Eigen::MatrixXd A0, A1, D, E;
  Eigen::VectorXd R;
  SyntheticPlant(Eigen::Index n_h, Eigen::Index n_l, double omega_max, double coupling) : nh(n_h), nl(n_l) {
    std::srand(42u);
    omega = Eigen::VectorXd::LinSpaced(nh, 1.0, omega_max);
    A0 = coupling * Eigen::MatrixXd::Random(nh, nh);
    A1 = coupling * Eigen::MatrixXd::Random(nh, nh);
    A1.diagonal().array() += 0.05;
    D = 0.05 * Eigen::MatrixXd::Random(nh, nl);
    E = 0.05 * Eigen::MatrixXd::Random(nl, nh);
    R = -Eigen::VectorXd::LinSpaced(nl, 0.1, 2.0);
  }
  Eigen::MatrixXd operator()(const ase::FlightCondition& c) const {
    const double V = c.velocity, b = c.semichord, q = c.dynamic_pressure();
    const Eigen::Index n = 2 * nh + nl;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    A.block(0, nh, nh, nh).setIdentity();
    A.block(nh, 0, nh, nh) = -q * A0;
    A.block(nh, 0, nh, nh).diagonal() -= omega.array().square().matrix();  // -(K + q A0)
    A.block(nh, nh, nh, nh) = -(q * b / V) * A1;
    A.block(nh, 2 * nh, nh, nl) = -q * D;
    A.block(2 * nh, nh, nl, nh) = E;
    A.block(2 * nh, 2 * nh, nl, nl) = (V / b) * R.asDiagonal();
    return A;
  }
};

}  // namespace ase_bench
