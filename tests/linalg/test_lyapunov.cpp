// Tests of ase/linalg/lyapunov.hpp: Bartels-Stewart Lyapunov, Stein and Sylvester
// solvers on a reusable real Schur form.
#include <ase/core/dual.hpp>
#include <ase/linalg/lyapunov.hpp>
#include <ase/testing/derivatives.hpp>

#include <Eigen/Dense>
#include <random>

#include "linalg/random_matrices.hpp"
#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
using ase_test::random_matrix;
using ase_test::random_stable;

namespace {
Eigen::MatrixXd random_spd(Eigen::Index n, unsigned seed) {
  const Eigen::MatrixXd B = random_matrix(n, n, seed);
  return B * B.transpose() + Eigen::MatrixXd::Identity(n, n);
}
}  // namespace

// SLICOT example data for SB03MD (SLICOT-Reference, examples/SB03MD.dat/.res):
// DICO = 'D', TRANA = 'N': A^T X A - X = C with
//   A = [3 1 1; 1 3 0; 0 0 3],  C = [25 24 15; 24 32 8; 15 8 40]
// published solution X = [2 1 1; 1 3 0; 1 0 4], scale 1.
// In our convention (A X A^T - X + Q = 0) that is A -> A^T, Q = -C.
TEST_CASE("Lyapunov: SLICOT SB03MD example (discrete) is reproduced", "[linalg][slicot]") {
  Eigen::Matrix3d A, C, Xpub;
  A << 3, 1, 1, 1, 3, 0, 0, 0, 3;
  C << 25, 24, 15, 24, 32, 8, 15, 8, 40;
  Xpub << 2, 1, 1, 1, 3, 0, 1, 0, 4;
  SECTION("fixed 3x3") {
    ase::linalg::Lyapunov<double, 3> lyap(A.transpose());
    const auto r = lyap.solve_stein(-C);
    REQUIRE(r.status == ase::Status::ok);
    CHECK((r.X - Xpub).cwiseAbs().maxCoeff() < 1e-13);
    CHECK(r.residual < 1e-15);
  }
  SECTION("Dynamic") {
    const Eigen::MatrixXd Ad = A.transpose();
    ase::linalg::Lyapunov<> lyap(Ad);
    const auto r = lyap.solve_stein(-Eigen::MatrixXd(C));
    REQUIRE(r.status == ase::Status::ok);
    CHECK((r.X - Xpub).cwiseAbs().maxCoeff() < 1e-13);
  }
}

// The continuous equation A^T X + X A = C on the same data: the SLICOT example
// results of SB03QD print X = [3.2604 2.7187 1.8616; 2.7187 4.4271 0.5699;
// 1.8616 0.5699 6.0461] (4 decimals); the exact solution has the rational entries
// below (X(0,0) = 313/96 etc., verified by substitution in the test).
TEST_CASE("Lyapunov: continuous equation on the SLICOT example data", "[linalg][slicot]") {
  Eigen::Matrix3d A, C, Xpub;
  A << 3, 1, 1, 1, 3, 0, 0, 0, 3;
  C << 25, 24, 15, 24, 32, 8, 15, 8, 40;
  Xpub << 3.2604, 2.7187, 1.8616, 2.7187, 4.4271, 0.5699, 1.8616, 0.5699, 6.0461;
  ase::linalg::Lyapunov<double, 3> lyap(A);
  const auto r = lyap.solve_transposed(-C);  // A^T X + X A - C = 0
  REQUIRE(r.status == ase::Status::ok);
  CHECK((r.X - Xpub).cwiseAbs().maxCoeff() < 1e-4);
  CHECK(((A.transpose() * r.X + r.X * A - C).norm() / C.norm()) < 1e-14);
  // the same through solve() on A^T
  const auto r2 = ase::linalg::Lyapunov<double, 3>(A.transpose()).solve(-C);
  CHECK((r2.X - r.X).norm() < 1e-13 * r.X.norm());
}

// SLICOT example data for SB04MD (examples/SB04MD.dat/.res): A X + X B = C with
// A = [2 1 3; 0 2 1; 6 1 2], B = [2 1; 1 6], C = [2 1; 1 4; 0 5];
// published X = [-2.7685 0.5498; -1.0531 0.6865; 4.5257 -0.4389].
TEST_CASE("Sylvester: SLICOT SB04MD example", "[linalg][slicot]") {
  Eigen::Matrix3d A;
  Eigen::Matrix2d B;
  Eigen::Matrix<double, 3, 2> C, Xpub;
  A << 2, 1, 3, 0, 2, 1, 6, 1, 2;
  B << 2, 1, 1, 6;
  C << 2, 1, 1, 4, 0, 5;
  Xpub << -2.7685, 0.5498, -1.0531, 0.6865, 4.5257, -0.4389;
  const auto r = ase::linalg::sylvester(A, B, C);
  REQUIRE(r.status == ase::Status::ok);
  CHECK((r.X - Xpub).cwiseAbs().maxCoeff() < 1e-4);
  CHECK(r.residual < 1e-15);
  const auto rd = ase::linalg::sylvester(Eigen::MatrixXd(A), Eigen::MatrixXd(B), Eigen::MatrixXd(C));
  CHECK((rd.X - r.X).norm() < 1e-14);
}

TEST_CASE("Lyapunov: scalar and empty cases", "[linalg]") {
  Eigen::Matrix<double, 1, 1> a, q;
  a << -2.0;
  q << 3.0;
  const auto r = ase::linalg::lyapunov(a, q);  // -4 x + 3 = 0
  REQUIRE(r.status == ase::Status::ok);
  CHECK_THAT(r.X(0, 0), WithinRel(0.75, 1e-15));
  const auto rs = ase::linalg::Lyapunov<double, 1>(a * 0.25).solve_stein(q);  // 0.25x - x + 3 = 0
  CHECK_THAT(rs.X(0, 0), WithinRel(4.0, 1e-15));
  const Eigen::MatrixXd e(0, 0);
  const auto r0 = ase::linalg::lyapunov(e, e);
  CHECK(r0.status == ase::Status::ok);
  CHECK(r0.X.size() == 0);
}

// One fixed size, the SLICOT examples' 3 (so the fixed-size kernels are instantiated once
// for both; a 3 x 3 real Schur form holds a 2 x 2 block and a 1 x 1 block when the matrix
// has a complex pair). The kernels have no path that depends on the size, so a second fixed
// size would instantiate the same real_schur() and Bartels-Stewart code again without testing
// anything new. Dynamic sizes up to 400 are below.
TEMPLATE_TEST_CASE_SIG("Lyapunov: small residuals on random stable matrices, fixed sizes",
                       "[linalg]", ((int N), N), 3) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Eigen::Matrix<double, N, N> A = random_stable(N, seed);
    const Eigen::Matrix<double, N, N> Q = random_spd(N, 100 + seed);
    ase::linalg::Lyapunov<double, N> lyap(A);
    REQUIRE(lyap.status() == ase::Status::ok);
    const auto r = lyap.solve(Q);
    REQUIRE(r.status == ase::Status::ok);
    INFO("seed " << seed << " residual " << r.residual);
    CHECK(r.residual < 1e-14);
    CHECK((r.X - r.X.transpose()).norm() == 0.0);
    // X of a stable A with Q > 0 is positive definite
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>>(r.X).eigenvalues().minCoeff() > 0);
    const auto rt = lyap.solve_transposed(Q);
    CHECK(rt.residual < 1e-14);
  }
}

TEST_CASE("Lyapunov: residuals on random stable matrices, Dynamic sizes up to 400", "[linalg]") {
  for (Eigen::Index n : {3, 17, 60, 400}) {
    const Eigen::MatrixXd A = random_stable(n, unsigned(n));
    const Eigen::MatrixXd Q = random_spd(n, unsigned(n) + 7);
    ase::linalg::Lyapunov<> lyap(A);
    REQUIRE(lyap.status() == ase::Status::ok);
    const auto r = lyap.solve(Q);
    INFO("n = " << n << " residual " << r.residual);
    CHECK(r.residual < 1e-14);
    if (n <= 17) {
      // against the Kronecker-product formulation
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
      Eigen::MatrixXd K(n * n, n * n);
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j)
          K.block(i * n, j * n, n, n) = A(i, j) * I + (i == j ? A : Eigen::MatrixXd::Zero(n, n));
      // vec(A X + X A^T) = (I (x) A + A (x) I) vec X
      const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
      const Eigen::VectorXd x = K.partialPivLu().solve(-q);
      const Eigen::MatrixXd Xk = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
      CHECK((Xk - r.X).norm() < 1e-11 * Xk.norm());
    }
  }
}

TEST_CASE("Sylvester and Stein: residuals on random matrices", "[linalg]") {
  for (Eigen::Index n : {1, 5, 30}) {
    const Eigen::MatrixXd A = random_stable(n, 3 + unsigned(n));
    const Eigen::MatrixXd B = random_stable(n + 3, 5 + unsigned(n));
    const Eigen::MatrixXd C = random_matrix(n, n + 3, 9);
    const auto r = ase::linalg::sylvester(A, B, C);
    INFO("n = " << n);
    CHECK(r.residual < 1e-14);
    const Eigen::MatrixXd As = A / (1.5 * A.norm());
    const auto rs = ase::linalg::Lyapunov<>(As).solve_stein(random_spd(n, 4));
    CHECK(rs.residual < 1e-14);
  }
}

TEST_CASE("Lyapunov: the Schur form is reused for many right-hand sides", "[linalg]") {
  const Eigen::MatrixXd A = random_stable(25, 11);
  ase::linalg::Lyapunov<> lyap(A);
  const Eigen::MatrixXd T = lyap.matrixT(), U = lyap.matrixU();
  CHECK((U * T * U.transpose() - A).norm() < 1e-13 * A.norm());
  for (unsigned k = 0; k < 5; ++k) {
    const Eigen::MatrixXd Q = random_spd(25, 50 + k);
    const auto r = lyap.solve(Q);
    const auto fresh = ase::linalg::lyapunov(A, Q);
    CHECK((r.X - fresh.X).norm() == 0.0);
    CHECK(r.residual < 1e-14);
  }
}

TEST_CASE("Lyapunov: lambda_i + lambda_j ~ 0 gives Status::no_unique_solution", "[linalg]") {
  SECTION("eigenvalue on the imaginary axis (rigid-body zero root)") {
    Eigen::MatrixXd A(2, 2);
    A << 0, 1, 0, -1;  // eigenvalues 0, -1
    ase::linalg::Lyapunov<> lyap(A);
    CHECK(lyap.status() == ase::Status::no_unique_solution);
    const auto r = lyap.solve(Eigen::MatrixXd::Identity(2, 2));
    CHECK(r.status == ase::Status::no_unique_solution);
    CHECK(r.X.size() == 0);
    CHECK_THAT(r.message, ASE_CONTAINS("no unique solution"));
  }
  SECTION("mirror pair lambda, -lambda") {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
    A.diagonal() << -2.0, 2.0 * (1 + 1e-15), -5.0;
    const auto r = ase::linalg::lyapunov(A, Eigen::MatrixXd::Identity(3, 3));
    CHECK(r.status == ase::Status::no_unique_solution);
    CHECK(r.X.size() == 0);
  }
  SECTION("undamped oscillator (pair on the imaginary axis)") {
    Eigen::MatrixXd A(2, 2);
    A << 0, 1, -4, 0;
    CHECK(ase::linalg::Lyapunov<>(A).status() == ase::Status::no_unique_solution);
  }
  SECTION("Sylvester with lambda(A) = -mu(B)") {
    const Eigen::MatrixXd A = Eigen::Vector2d(1.0, -3.0).asDiagonal();
    const Eigen::MatrixXd B = Eigen::Vector2d(-1.0, 7.0).asDiagonal();
    const auto r = ase::linalg::sylvester(A, B, Eigen::MatrixXd::Ones(2, 2));
    CHECK(r.status == ase::Status::no_unique_solution);
  }
  SECTION("nearly but not quite singular still solves") {
    Eigen::MatrixXd A(2, 2);
    A << -1e-6, 1, 0, -1;
    const auto r = ase::linalg::Lyapunov<>(A).solve(Eigen::MatrixXd::Identity(2, 2));
    CHECK(r.status == ase::Status::ok);
    CHECK(r.residual < 1e-14);
  }
}

TEST_CASE("Lyapunov: bad input is reported with a complete message", "[linalg]") {
  REQUIRE_THROWS_WITH(ase::linalg::Lyapunov<>(Eigen::MatrixXd::Ones(2, 3)),
                      ASE_CONTAINS("argument 'A'"));
  Eigen::MatrixXd A = -Eigen::MatrixXd::Identity(2, 2);
  A(0, 1) = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_AS(ase::linalg::Lyapunov<>(A), ase::invalid_input);
  ase::linalg::Lyapunov<> lyap(-Eigen::MatrixXd::Identity(2, 2));
  REQUIRE_THROWS_WITH(lyap.solve(Eigen::MatrixXd::Ones(3, 3)), ASE_CONTAINS("argument 'Q'"));
  Eigen::MatrixXd Qn(2, 2);
  Qn << 1, 2, 0, 1;
  REQUIRE_THROWS_WITH(lyap.solve(Qn), ASE_CONTAINS("symmetric"));
  ase::linalg::Lyapunov<> empty;
  REQUIRE_THROWS_WITH(empty.solve(Eigen::MatrixXd::Ones(2, 2)), ASE_CONTAINS("compute(A)"));
}

// dual numbers: X(v) for A(v) = A0 + v0 A1, Q(v) = Q0 + v1 Q1 (+ v2 in both), derivatives
// by one Newton step on the double Schur form; checked against the analytic derivative
// L(dX) = -(dA X + X dA^T + dQ) and central differences.
// (Dynamic size only: the dual instantiation is the costliest part of this file to compile;
// the fixed-size double kernels are covered by the residual tests above.)
TEMPLATE_TEST_CASE_SIG("Lyapunov: derivatives three ways (analytic, dual, central)", "[linalg][dual]",
                       ((int N), N), -1) {
  const Eigen::Index n = N == Eigen::Dynamic ? 7 : N;
  const Eigen::MatrixXd A0 = random_stable(n, 21), A1 = random_matrix(n, n, 22);
  const Eigen::MatrixXd Q0 = random_spd(n, 23), Q1 = random_spd(n, 24);
  auto f = [&](const auto& v) {
    using S = typename std::decay_t<decltype(v)>::Scalar;
    using M = Eigen::Matrix<S, N, N>;
    const M A = A0.cast<S>() + v(0) * A1.cast<S>() + v(2) * Eigen::MatrixXd::Identity(n, n).cast<S>();
    const M Q = Q0.cast<S>() + v(1) * Q1.cast<S>() + v(2) * Q0.cast<S>();
    const auto r = ase::linalg::Lyapunov<S, N>(A).solve(Q);
    return Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(r.X);
  };
  const Eigen::VectorXd v0 = Eigen::Vector3d(0.1, 0.2, -0.05);
  const Eigen::MatrixXd A = A0 + v0(0) * A1 + v0(2) * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd Q = Q0 + v0(1) * Q1 + v0(2) * Q0;
  ase::linalg::Lyapunov<double, N> lyap(A);
  const Eigen::MatrixXd X = lyap.solve(Q).X;
  // analytic (7.30): A dX + dX A^T = -(dA X + X dA^T) - dQ, on the same Schur form
  std::vector<Eigen::MatrixXd> dX;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd dA[3] = {A1, Eigen::MatrixXd::Zero(n, n), I};
  const Eigen::MatrixXd dQ[3] = {Eigen::MatrixXd::Zero(n, n), Q1, Q0};
  for (int k = 0; k < 3; ++k) {
    const Eigen::MatrixXd rhs = dA[k] * X + X * dA[k].transpose() + dQ[k];
    dX.push_back(lyap.solve(rhs).X);
  }
  const auto chk = ase::testing::check_derivatives(f, v0, dX);
  INFO(chk.report);
  CHECK(chk.ok());
  CHECK(chk.err_dual < 1e-12);
}

TEST_CASE("Lyapunov: dual Stein and transposed solves carry derivatives", "[linalg][dual]") {
  using D = ase::dual<double>;
  const Eigen::MatrixXd A0 = random_stable(5, 31), A1 = random_matrix(5, 5, 32);
  const Eigen::MatrixXd Q0 = random_spd(5, 33);
  const double h = 1e-6;
  const Eigen::MatrixXd As = A0 / (1.5 * A0.norm());
  Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> Ad(5, 5), Asd(5, 5);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      Ad(i, j) = D(A0(i, j), Eigen::Matrix<double, 1, 1>(A1(i, j)));
      Asd(i, j) = D(As(i, j), Eigen::Matrix<double, 1, 1>(0.1 * A1(i, j)));
    }
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> Qd = Q0.cast<D>();
  const auto rt = ase::linalg::Lyapunov<D>(Ad).solve_transposed(Qd);
  const auto rs = ase::linalg::Lyapunov<D>(Asd).solve_stein(Qd);
  const Eigen::MatrixXd fdt = (ase::linalg::Lyapunov<>(A0 + h * A1).solve_transposed(Q0).X -
                               ase::linalg::Lyapunov<>(A0 - h * A1).solve_transposed(Q0).X) / (2 * h);
  const Eigen::MatrixXd fds = (ase::linalg::Lyapunov<>(As + 0.1 * h * A1).solve_stein(Q0).X -
                               ase::linalg::Lyapunov<>(As - 0.1 * h * A1).solve_stein(Q0).X) / (2 * h);
  Eigen::MatrixXd dt(5, 5), ds(5, 5);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      dt(i, j) = rt.X(i, j).derivative(0);
      ds(i, j) = rs.X(i, j).derivative(0);
    }
  CHECK((dt - fdt).norm() < 1e-6 * fdt.norm());
  CHECK((ds - fds).norm() < 1e-6 * fds.norm());
}
