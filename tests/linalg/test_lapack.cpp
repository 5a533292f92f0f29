// Tests of ase/linalg/lapack.hpp and of the LAPACK backend of ase/linalg/lyapunov.hpp
// (LyapunovOptions::backend). Built with and without ASE_USE_LAPACK: without it the
// header is an empty shell and requesting the backend must throw with a clear message;
// with it the LAPACK backend (dgees + the recursive blocked solves) must agree with the Eigen backend, reproduce
// the SLICOT examples and report near-singular problems as a status.
// Double only (the dual path falls back to Eigen by a compile-time test and is covered
// by test_lyapunov.cpp).
#include <ase/linalg/lapack.hpp>
#include <ase/linalg/lyapunov.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "linalg/random_matrices.hpp"
#include "support/catch.hpp"

namespace test_lapack {

using ase_test::random_matrix;
using ase_test::random_stable;

Eigen::MatrixXd random_spd(Eigen::Index n, unsigned seed) {
  const Eigen::MatrixXd B = random_matrix(n, n, seed);
  return B * B.transpose() + Eigen::MatrixXd::Identity(n, n);
}

ase::linalg::LyapunovOptions with_backend(ase::linalg::Backend b) {
  ase::linalg::LyapunovOptions o;
  o.backend = b;
  return o;
}

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const double d = b.norm();
  return d > 0 ? (a - b).norm() / d : (a - b).norm();
}

}  // namespace test_lapack

TEST_CASE("lapack: availability flag matches ASE_USE_LAPACK", "[linalg][lapack]") {
#if defined(ASE_USE_LAPACK)
  CHECK(ase::linalg::lapack_available);
#else
  CHECK_FALSE(ase::linalg::lapack_available);
#endif
  CHECK(std::string(ase::linalg::to_string(ase::linalg::Backend::lapack)) == "lapack");
  CHECK(std::string(ase::linalg::to_string(ase::linalg::Backend::eigen)) == "eigen");
  // the default is the LAPACK backend when it is compiled in, the Eigen backend otherwise
  const Eigen::MatrixXd A = test_lapack::random_stable(4, 1);
  ase::linalg::Lyapunov<> lyap(A);
  CHECK(lyap.backend() == (ase::linalg::lapack_available ? ase::linalg::Backend::lapack
                                                          : ase::linalg::Backend::eigen));
  CHECK(ase::linalg::LyapunovOptions{}.backend == lyap.backend());
  CHECK(lyap.solve(test_lapack::random_spd(4, 2)).residual < 1e-14);
  // fixed sizes always run the Eigen kernels
  const Eigen::Matrix4d A4 = A;
  CHECK(ase::linalg::Lyapunov<double, 4>(A4).backend() == ase::linalg::Backend::eigen);
}

TEST_CASE("lapack: solve_output gives C X C^T without forming X, on every backend",
          "[linalg][lapack]") {
  using ase::linalg::Backend;
  std::vector<Backend> backends{Backend::eigen};
  if (ase::linalg::lapack_available) backends.push_back(Backend::lapack);
  // n = 90 takes the LAPACK backend's recursive solve (diagonal blocks of order <= 64)
  for (Eigen::Index n : {0, 1, 6, 90}) {
    const Eigen::MatrixXd A = test_lapack::random_stable(n, 500 + unsigned(n));
    const Eigen::MatrixXd B = test_lapack::random_matrix(n, 2, 600 + unsigned(n));
    const Eigen::MatrixXd C = test_lapack::random_matrix(3, n, 700 + unsigned(n));
    for (const Backend b : backends) {
      const ase::linalg::Lyapunov<> lyap(A, test_lapack::with_backend(b));
      REQUIRE(lyap.status() == ase::Status::ok);
      const auto full = lyap.solve(Eigen::MatrixXd(B * B.transpose()));
      const auto out = lyap.solve_output(B, C);
      REQUIRE(full.status == ase::Status::ok);
      REQUIRE(out.status == ase::Status::ok);
      REQUIRE(out.X.rows() == 3);
      REQUIRE(out.X.cols() == 3);
      const Eigen::MatrixXd Y = C * full.X * C.transpose();
      INFO("n = " << n << ", backend " << ase::linalg::to_string(b) << ": rel. difference "
                  << test_lapack::rel_diff(out.X, Y) << ", residuals " << out.residual << " / "
                  << full.residual);
      CHECK(test_lapack::rel_diff(out.X, Y) < 1e-12);
      CHECK(out.residual >= 0.0);
      CHECK(out.residual < 1e-14);
      CHECK((out.X - out.X.transpose()).norm() == 0.0);
      // one input column, as the gust solve (7.26) has
      const Eigen::VectorXd b1 = B.col(0);
      const auto out1 = lyap.solve_output(b1, C);
      const Eigen::MatrixXd Y1 = C * lyap.solve(Eigen::MatrixXd(b1 * b1.transpose())).X * C.transpose();
      CHECK(test_lapack::rel_diff(out1.X, Y1) < 1e-12);
    }
  }
  // argument checks and the solver's own status
  const Eigen::MatrixXd A = test_lapack::random_stable(4, 9);
  const ase::linalg::Lyapunov<> lyap(A);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(4, 1), C = Eigen::MatrixXd::Ones(2, 4);
  REQUIRE_THROWS_WITH(lyap.solve_output(Eigen::MatrixXd::Ones(3, 1), C),
                      ASE_CONTAINS("solve_output: argument 'B' must be 4 x any"));
  REQUIRE_THROWS_WITH(lyap.solve_output(B, Eigen::MatrixXd::Ones(2, 5)),
                      ASE_CONTAINS("argument 'C' must be any x 4"));
  Eigen::MatrixXd Bn = B;
  Bn(1, 0) = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(lyap.solve_output(Bn, C), ASE_CONTAINS("finite"));
  REQUIRE_THROWS_WITH(ase::linalg::Lyapunov<>().solve_output(B, C),
                      ASE_CONTAINS("compute(A) must be called"));
  Eigen::MatrixXd As = A;
  As.row(0).setZero();
  As.col(0).setZero();  // eigenvalue 0: lambda_0 + lambda_0 = 0
  const auto bad = ase::linalg::Lyapunov<>(As).solve_output(B, C);
  CHECK(bad.status == ase::Status::no_unique_solution);
  CHECK(bad.X.size() == 0);
  CHECK_THAT(bad.message, ASE_CONTAINS("no unique solution"));
}

#if !defined(ASE_USE_LAPACK)

TEST_CASE("lapack: requesting the backend without ASE_USE_LAPACK throws", "[linalg][lapack]") {
  using ase::linalg::Backend;
  const auto opt = test_lapack::with_backend(Backend::lapack);
  const Eigen::MatrixXd A = test_lapack::random_stable(5, 3);
  const Eigen::MatrixXd Q = test_lapack::random_spd(5, 4);
  REQUIRE_THROWS_AS(ase::linalg::Lyapunov<>(A, opt), ase::invalid_input);
  REQUIRE_THROWS_WITH(ase::linalg::Lyapunov<>(A, opt), ASE_CONTAINS("option 'backend'"));
  REQUIRE_THROWS_WITH(ase::linalg::Lyapunov<>(A, opt), ASE_CONTAINS("-DASE_USE_LAPACK=ON"));
  REQUIRE_THROWS_WITH(ase::linalg::lyapunov(A, Q, opt), ASE_CONTAINS("Lyapunov::compute"));
  // also for the sizes that would fall back to Eigen in a LAPACK build: the request
  // itself is what this build cannot honour
  const Eigen::Matrix3d A3 = A.topLeftCorner(3, 3);
  REQUIRE_THROWS_WITH((ase::linalg::Lyapunov<double, 3>(A3, opt)), ASE_CONTAINS("built without LAPACK"));
  REQUIRE_THROWS_WITH(ase::linalg::sylvester(A, A, Q, opt), ASE_CONTAINS("Sylvester::compute"));
  // the Eigen backend asked for explicitly works
  const auto r = ase::linalg::lyapunov(A, Q, test_lapack::with_backend(Backend::eigen));
  CHECK(r.status == ase::Status::ok);
  CHECK(r.residual < 1e-14);
}

#else  // ASE_USE_LAPACK

TEST_CASE("lapack: real_schur wrapper (dgees) gives A = U T U^T", "[linalg][lapack]") {
  for (Eigen::Index n : {0, 1, 2, 7, 40}) {
    const Eigen::MatrixXd A = test_lapack::random_matrix(n, n, 10 + unsigned(n));
    Eigen::MatrixXd T = A, U;
    Eigen::VectorXd wr, wi;
    std::string msg;
    REQUIRE(ase::linalg::lapack::real_schur(T, U, wr, wi, msg) == ase::Status::ok);
    CHECK(msg.empty());
    INFO("n = " << n);
    REQUIRE(U.rows() == n);
    if (n == 0) continue;
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    CHECK((U.transpose() * U - I).norm() < 1e-13);
    CHECK((U * T * U.transpose() - A).norm() < 1e-13 * A.norm());
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = j + 2; i < n; ++i) CHECK(T(i, j) == 0.0);
    // eigenvalues agree with Eigen's (as a set: compare sorted sums of |.|)
    const Eigen::VectorXcd ev = A.eigenvalues();
    double s1 = 0, s2 = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      s1 += std::abs(ev(i));
      s2 += std::hypot(wr(i), wi(i));
    }
    CHECK(std::abs(s1 - s2) < 1e-12 * s1);
  }
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(2, 2), U;
  bad(1, 0) = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd wr, wi;
  std::string msg;
  REQUIRE_THROWS_WITH(ase::linalg::lapack::real_schur(bad, U, wr, wi, msg),
                      ASE_CONTAINS("argument 'A' must be finite"));
}

namespace test_lapack {
// Upper quasi-triangular n x n with a 2x2 block (complex pair, standardized) at every
// even index: each split point of the recursion that lands inside a block must move.
inline Eigen::MatrixXd all_pairs_quasi_triangular(Eigen::Index n, unsigned seed) {
  Eigen::MatrixXd T = random_matrix(n, n, seed).triangularView<Eigen::Upper>();
  for (Eigen::Index i = 0; i + 1 < n; i += 2) {
    const double re = -1.0 - 0.05 * double(i), b = 0.7 + 0.01 * double(i), c = 0.4;
    T(i, i) = T(i + 1, i + 1) = re;
    T(i, i + 1) = b;
    T(i + 1, i) = -c;
  }
  return T;
}
}  // namespace test_lapack

TEST_CASE("lapack: recursive Sylvester solves S Y + Y op(T) = C, op(T) = T and T^T",
          "[linalg][lapack]") {
  using ase::linalg::detail::sylvester_recursive;
  // S, T upper quasi-triangular: real Schur forms of random matrices (real and complex
  // eigenvalues) and the all-pairs matrices above; spectra in Re < 0 and Re > 0 so that
  // lambda_i(S) + mu_j(T) stays away from 0. Orders below, at and above the leaf order
  // (64): the row split (m >= n), the column split, both, and the leaf alone.
  const auto schur_of = [](Eigen::Index n, unsigned seed, double shift) {
    Eigen::MatrixXd T = test_lapack::random_matrix(n, n, seed) + shift * Eigen::MatrixXd::Identity(n, n);
    Eigen::MatrixXd U;
    Eigen::VectorXd wr, wi;
    std::string msg;
    REQUIRE(ase::linalg::lapack::real_schur(T, U, wr, wi, msg) == ase::Status::ok);
    return T;
  };
  struct Case { Eigen::Index m, n; bool pairs; };
  for (const Case c : {Case{3, 5, false}, Case{64, 64, false}, Case{70, 9, false},
                       Case{9, 70, false}, Case{130, 67, false}, Case{70, 130, true},
                       Case{131, 131, true}}) {
    const Eigen::MatrixXd S =
        c.pairs ? test_lapack::all_pairs_quasi_triangular(c.m, 31) : schur_of(c.m, 31, -20.0);
    const Eigen::MatrixXd Tp =
        c.pairs ? Eigen::MatrixXd(12.0 * Eigen::MatrixXd::Identity(c.n, c.n) -
                                  test_lapack::all_pairs_quasi_triangular(c.n, 32))
                : schur_of(c.n, 32, 20.0);
    const Eigen::MatrixXd C = test_lapack::random_matrix(c.m, c.n, 33);
    for (bool transposed : {false, true}) {
      Eigen::MatrixXd Y = C, Yk = C;
      const double smin = 1e-300;
      bool ok = false, okk = false;
      if (transposed) {
        ok = sylvester_recursive<true>(S, Tp, Y, smin);
        okk = ase::linalg::detail::sylvester_schur_solve_transposed(S, Tp, Yk, smin);
      } else {
        ok = sylvester_recursive<false>(S, Tp, Y, smin);
        okk = ase::linalg::detail::sylvester_schur_solve(S, Tp, Yk, smin);
      }
      const Eigen::MatrixXd opT = transposed ? Eigen::MatrixXd(Tp.transpose()) : Tp;
      const double res = (S * Y + Y * opT - C).norm() / ((S.norm() + Tp.norm()) * Y.norm() + C.norm());
      INFO("m = " << c.m << ", n = " << c.n << (c.pairs ? " (all pairs)" : "")
                  << (transposed ? ", op(T) = T^T" : ", op(T) = T") << ": residual " << res
                  << ", rel. difference to the column kernel " << test_lapack::rel_diff(Y, Yk));
      CHECK(ok);
      CHECK(okk);
      CHECK(res < 1e-15);
      CHECK(test_lapack::rel_diff(Y, Yk) < 1e-12);
    }
  }
}

TEST_CASE("lapack: backend agrees with the Eigen backend on random stable matrices",
          "[linalg][lapack]") {
  using ase::linalg::Backend;
  // n = 1 .. 50 against the Eigen backend. n = 200 (past LAPACK's blocked-Hessenberg
  // crossover, 128, so the workspace queries of the blocked paths are exercised) is checked
  // by its residuals in the next test case, without the Eigen backend: at that size the
  // Eigen backend compiled at the suite's -O0 (under the sanitizers) dominates the suite.
  for (Eigen::Index n : {1, 5, 50}) {
    const Eigen::MatrixXd A = test_lapack::random_stable(n, 100 + unsigned(n));
    const Eigen::MatrixXd Q = test_lapack::random_spd(n, 200 + unsigned(n));
    const Eigen::MatrixXd As = A / (1.5 * A.norm());  // Schur-stable for the Stein equation
    ase::linalg::Lyapunov<> le(A, test_lapack::with_backend(Backend::eigen));
    ase::linalg::Lyapunov<> ll(A, test_lapack::with_backend(Backend::lapack));
    REQUIRE(ll.backend() == Backend::lapack);
    REQUIRE(ll.status() == ase::Status::ok);
    CHECK_THAT(ll.separation(), ase_test::WithinRel(le.separation(), 1e-6));
    const auto re = le.solve(Q), rl = ll.solve(Q);
    const auto te = le.solve_transposed(Q), tl = ll.solve_transposed(Q);
    const auto se =
        ase::linalg::Lyapunov<>(As, test_lapack::with_backend(Backend::eigen)).solve_stein(Q);
    const auto sl =
        ase::linalg::Lyapunov<>(As, test_lapack::with_backend(Backend::lapack)).solve_stein(Q);
    REQUIRE(rl.status == ase::Status::ok);
    REQUIRE(tl.status == ase::Status::ok);
    REQUIRE(sl.status == ase::Status::ok);
    const double d = test_lapack::rel_diff(rl.X, re.X), dt = test_lapack::rel_diff(tl.X, te.X),
                 ds = test_lapack::rel_diff(sl.X, se.X);
    INFO("n = " << n << ": rel. difference lapack vs eigen: solve " << d << ", transposed " << dt
                << ", stein " << ds << "; residuals lapack " << rl.residual << " / " << tl.residual
                << " / " << sl.residual << ", eigen " << re.residual << " / " << te.residual
                << " / " << se.residual);
    CHECK(d < 1e-12);
    CHECK(dt < 1e-12);
    CHECK(ds < 1e-12);
    CHECK(rl.residual < 1e-14);
    CHECK(tl.residual < 1e-14);
    CHECK(sl.residual < 1e-14);
    CHECK((rl.X - rl.X.transpose()).norm() == 0.0);
    // Sylvester A X + X B = C, m != n
    const Eigen::MatrixXd B = test_lapack::random_stable(n + 2, 300 + unsigned(n));
    const Eigen::MatrixXd C = test_lapack::random_matrix(n, n + 2, 400 + unsigned(n));
    const auto ye = ase::linalg::sylvester(A, B, C, test_lapack::with_backend(Backend::eigen));
    ase::linalg::Sylvester<> syl(A, B, test_lapack::with_backend(Backend::lapack));
    REQUIRE(syl.backend() == Backend::lapack);
    const auto yl = syl.solve(C);
    REQUIRE(yl.status == ase::Status::ok);
    INFO("Sylvester: rel. difference " << test_lapack::rel_diff(yl.X, ye.X) << ", residual lapack "
                                       << yl.residual << ", eigen " << ye.residual);
    CHECK(test_lapack::rel_diff(yl.X, ye.X) < 1e-12);
    CHECK(yl.residual < 1e-14);
  }
}

TEST_CASE("lapack: n = 200 (blocked LAPACK paths) solves to its residual tolerance",
          "[linalg][lapack]") {
  using ase::linalg::Backend;
  const Eigen::Index n = 200;
  // stable by Gershgorin (Re lambda <= -0.5) without an eigenvalue solve, which at -O0
  // under ASan costs more than the rest of this test
  const auto gershgorin_stable = [](Eigen::Index m, unsigned seed) {
    const Eigen::MatrixXd R = test_lapack::random_matrix(m, m, seed);
    const double shift = R.cwiseAbs().rowwise().sum().maxCoeff() + 0.5;
    return Eigen::MatrixXd(R - shift * Eigen::MatrixXd::Identity(m, m));
  };
  const Eigen::MatrixXd A = gershgorin_stable(n, 100 + unsigned(n));
  const Eigen::MatrixXd Q = test_lapack::random_spd(n, 200 + unsigned(n));
  const Eigen::MatrixXd As = A / (1.5 * A.norm());
  const auto opt = test_lapack::with_backend(Backend::lapack);
  ase::linalg::Lyapunov<> ll(A, opt);
  REQUIRE(ll.backend() == Backend::lapack);
  REQUIRE(ll.status() == ase::Status::ok);
  const Eigen::MatrixXd T = ll.matrixT(), U = ll.matrixU();
  CHECK((U * T * U.transpose() - A).norm() < 1e-13 * A.norm());
  CHECK((U.transpose() * U - Eigen::MatrixXd::Identity(n, n)).norm() < 1e-13);
  const auto rl = ll.solve(Q), tl = ll.solve_transposed(Q);
  const auto sl = ase::linalg::Lyapunov<>(As, opt).solve_stein(Q);
  REQUIRE(rl.status == ase::Status::ok);
  REQUIRE(tl.status == ase::Status::ok);
  REQUIRE(sl.status == ase::Status::ok);
  // independent residuals, computed here rather than read from the solver
  const double qn = Q.norm();
  CHECK((A * rl.X + rl.X * A.transpose() + Q).norm() < 1e-12 * qn);
  CHECK((A.transpose() * tl.X + tl.X * A + Q).norm() < 1e-12 * qn);
  CHECK((As * sl.X * As.transpose() - sl.X + Q).norm() < 1e-12 * qn);
  CHECK(rl.residual < 1e-14);
  CHECK(tl.residual < 1e-14);
  CHECK(sl.residual < 1e-14);
  CHECK((rl.X - rl.X.transpose()).norm() == 0.0);
  const Eigen::MatrixXd B = gershgorin_stable(n + 2, 300 + unsigned(n));
  const Eigen::MatrixXd C = test_lapack::random_matrix(n, n + 2, 400 + unsigned(n));
  ase::linalg::Sylvester<> syl(A, B, opt);
  REQUIRE(syl.backend() == Backend::lapack);
  const auto yl = syl.solve(C);
  REQUIRE(yl.status == ase::Status::ok);
  CHECK((A * yl.X + yl.X * B - C).norm() < 1e-12 * C.norm());
  CHECK(yl.residual < 1e-14);
}

TEST_CASE("lapack: the LAPACK Schur form is reused for many right-hand sides", "[linalg][lapack]") {
  using ase::linalg::Backend;
  const auto opt = test_lapack::with_backend(Backend::lapack);
  const Eigen::MatrixXd A = test_lapack::random_stable(30, 7);
  ase::linalg::Lyapunov<> lyap(A, opt);
  const Eigen::MatrixXd T = lyap.matrixT(), U = lyap.matrixU();
  CHECK((U * T * U.transpose() - A).norm() < 1e-13 * A.norm());
  const ase::linalg::Lyapunov<> eig(A, test_lapack::with_backend(Backend::eigen));
  for (unsigned k = 0; k < 4; ++k) {
    const Eigen::MatrixXd Q = test_lapack::random_spd(30, 60 + k);
    const auto r = lyap.solve(Q);
    const auto fresh = ase::linalg::lyapunov(A, Q, opt);
    CHECK((r.X - fresh.X).norm() == 0.0);
    CHECK(r.residual < 1e-14);
    CHECK(test_lapack::rel_diff(r.X, eig.solve(Q).X) < 1e-12);
    // a sensitivity-type right-hand side (7.30) on the same factorization
    const Eigen::MatrixXd dA = test_lapack::random_matrix(30, 30, 70 + k);
    const auto dr = lyap.solve(dA * r.X + r.X * dA.transpose());
    CHECK(dr.residual < 1e-14);
  }
}

// The SLICOT example data of test_lyapunov.cpp, now through the LAPACK backend
// (Dynamic size: that is where the backend applies).
TEST_CASE("lapack: SLICOT SB03MD / SB03QD / SB04MD examples reproduced", "[linalg][lapack][slicot]") {
  using ase::linalg::Backend;
  const auto opt = test_lapack::with_backend(Backend::lapack);
  Eigen::MatrixXd A(3, 3), C(3, 3), Xd(3, 3), Xc(3, 3);
  A << 3, 1, 1, 1, 3, 0, 0, 0, 3;
  C << 25, 24, 15, 24, 32, 8, 15, 8, 40;
  Xd << 2, 1, 1, 1, 3, 0, 1, 0, 4;  // SB03MD, DICO = 'D': A^T X A - X = C
  Xc << 3.2604, 2.7187, 1.8616, 2.7187, 4.4271, 0.5699, 1.8616, 0.5699, 6.0461;  // A^T X + X A = C
  SECTION("SB03MD discrete (Stein kernel on the dgees Schur form)") {
    ase::linalg::Lyapunov<> lyap(Eigen::MatrixXd(A.transpose()), opt);
    REQUIRE(lyap.backend() == Backend::lapack);
    const auto r = lyap.solve_stein(-C);
    REQUIRE(r.status == ase::Status::ok);
    INFO("max error " << (r.X - Xd).cwiseAbs().maxCoeff() << ", residual " << r.residual);
    CHECK((r.X - Xd).cwiseAbs().maxCoeff() < 1e-13);
    CHECK(r.residual < 1e-15);
  }
  SECTION("SB03QD continuous, printed to 4 decimals") {
    ase::linalg::Lyapunov<> lyap(A, opt);
    const auto r = lyap.solve_transposed(-C);
    REQUIRE(r.status == ase::Status::ok);
    INFO("residual " << r.residual);
    CHECK((r.X - Xc).cwiseAbs().maxCoeff() < 1e-4);
    CHECK((A.transpose() * r.X + r.X * A - C).norm() / C.norm() < 1e-14);
    CHECK_THAT(r.X(0, 0), ase_test::WithinRel(313.0 / 96.0, 1e-14));
    const auto r2 = ase::linalg::Lyapunov<>(Eigen::MatrixXd(A.transpose()), opt).solve(-C);
    CHECK((r2.X - r.X).norm() < 1e-13 * r.X.norm());
  }
  SECTION("SB04MD Sylvester") {
    Eigen::MatrixXd As(3, 3), B(2, 2), Cs(3, 2), Xs(3, 2);
    As << 2, 1, 3, 0, 2, 1, 6, 1, 2;
    B << 2, 1, 1, 6;
    Cs << 2, 1, 1, 4, 0, 5;
    Xs << -2.7685, 0.5498, -1.0531, 0.6865, 4.5257, -0.4389;
    const auto r = ase::linalg::sylvester(As, B, Cs, opt);
    REQUIRE(r.status == ase::Status::ok);
    CHECK((r.X - Xs).cwiseAbs().maxCoeff() < 1e-4);
    CHECK(r.residual < 1e-15);
  }
}

TEST_CASE("lapack: lambda_i + lambda_j ~ 0 gives a status, not a crash", "[linalg][lapack]") {
  using ase::linalg::Backend;
  auto opt = test_lapack::with_backend(Backend::lapack);
  SECTION("zero root: caught by the separation check on the dgees Schur form") {
    Eigen::MatrixXd A(2, 2);
    A << 0, 1, 0, -1;
    ase::linalg::Lyapunov<> lyap(A, opt);
    CHECK(lyap.status() == ase::Status::no_unique_solution);
    const auto r = lyap.solve(Eigen::MatrixXd::Identity(2, 2));
    CHECK(r.status == ase::Status::no_unique_solution);
    CHECK(r.X.size() == 0);
    CHECK_THAT(r.message, ASE_CONTAINS("no unique solution"));
  }
  SECTION("undamped oscillator") {
    Eigen::MatrixXd A(2, 2);
    A << 0, 1, -4, 0;
    CHECK(ase::linalg::Lyapunov<>(A, opt).status() == ase::Status::no_unique_solution);
  }
  SECTION("mirror pair with the separation check disabled: the solve reports it") {
    opt.separation_tol = -1.0;  // let the singular problem reach the triangular solve
    // order 3: a diagonal block of the recursive solve, ase's kernel meets the pivot
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
    A.diagonal() << -2.0, 2.0, -5.0;
    ase::linalg::Lyapunov<> lyap(A, opt);
    REQUIRE(lyap.status() == ase::Status::ok);
    const auto r = lyap.solve(Eigen::MatrixXd::Identity(3, 3));
    CHECK(r.status == ase::Status::no_unique_solution);
    CHECK(r.X.size() == 0);
    CHECK_THAT(r.message, ASE_CONTAINS("near-singular block"));
    // order 70: lambda = 2 and -2 in different halves of the recursion, so the Sylvester
    // solve of the off-diagonal block (sylvester_recursive) meets them and says so
    Eigen::MatrixXd A70 = Eigen::MatrixXd::Zero(70, 70);
    for (Eigen::Index i = 0; i < 70; ++i) A70(i, i) = -1.0 - 0.01 * double(i);
    A70(0, 0) = 2.0;
    A70(69, 69) = -2.0;
    ase::linalg::Lyapunov<> lyap70(A70, opt);
    REQUIRE(lyap70.status() == ase::Status::ok);
    const auto r70 = lyap70.solve(Eigen::MatrixXd::Identity(70, 70));
    CHECK(r70.status == ase::Status::no_unique_solution);
    CHECK(r70.X.size() == 0);
    CHECK_THAT(r70.message, ASE_CONTAINS("near-singular block"));
    const Eigen::MatrixXd S = Eigen::Vector2d(1.0, -3.0).asDiagonal();
    const Eigen::MatrixXd T = Eigen::Vector2d(-1.0, 7.0).asDiagonal();
    const auto y = ase::linalg::sylvester(S, T, Eigen::MatrixXd::Ones(2, 2), opt);
    CHECK(y.status == ase::Status::no_unique_solution);
    CHECK_THAT(y.message, ASE_CONTAINS("near-singular block"));
  }
  SECTION("nearly but not quite singular still solves") {
    Eigen::MatrixXd A(2, 2);
    A << -1e-6, 1, 0, -1;
    const auto r = ase::linalg::Lyapunov<>(A, opt).solve(Eigen::MatrixXd::Identity(2, 2));
    const auto e = ase::linalg::Lyapunov<>(A).solve(Eigen::MatrixXd::Identity(2, 2));
    REQUIRE(r.status == ase::Status::ok);
    INFO("residual " << r.residual << ", rel. difference to eigen " << test_lapack::rel_diff(r.X, e.X));
    CHECK(r.residual < 1e-14);
    CHECK(test_lapack::rel_diff(r.X, e.X) < 1e-9);
  }
}

TEST_CASE("lapack: fixed sizes fall back to the Eigen backend; empty and bad input",
          "[linalg][lapack]") {
  using ase::linalg::Backend;
  const auto opt = test_lapack::with_backend(Backend::lapack);
  const Eigen::Matrix4d A = test_lapack::random_stable(4, 5);
  const Eigen::Matrix4d Q = test_lapack::random_spd(4, 6);
  ase::linalg::Lyapunov<double, 4> fixed(A, opt);
  CHECK(fixed.backend() == Backend::eigen);
  CHECK((fixed.solve(Q).X - ase::linalg::Lyapunov<double, 4>(A).solve(Q).X).norm() == 0.0);
  CHECK(ase::linalg::Sylvester<4, 4>(A, A, opt).backend() == Backend::eigen);
  const Eigen::MatrixXd e(0, 0);
  const auto r0 = ase::linalg::lyapunov(e, e, opt);
  CHECK(r0.status == ase::Status::ok);
  CHECK(r0.X.size() == 0);
  Eigen::MatrixXd An = -Eigen::MatrixXd::Identity(2, 2);
  An(0, 1) = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(ase::linalg::Lyapunov<>(An, opt), ASE_CONTAINS("argument 'A'"));
}

#endif  // ASE_USE_LAPACK
