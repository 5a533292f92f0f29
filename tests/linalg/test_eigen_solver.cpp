// Tests of ase/linalg/eigen_solver.hpp: RealEigenSolver on both backends (LAPACK dgeev when
// ASE_USE_LAPACK is defined, Eigen's EigenSolver always). Also built without ASE_USE_LAPACK
// (test_linalg_eigen_only), where requesting the LAPACK backend must throw.
#include <ase/linalg/eigen_solver.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "linalg/random_matrices.hpp"
#include "support/catch.hpp"

namespace test_eigen_solver {

using ase::linalg::Backend;
using ase::linalg::RealEigenSolver;

std::vector<Backend> backends() {
  std::vector<Backend> b{Backend::eigen};
  if (ase::linalg::lapack_available) b.push_back(Backend::lapack);
  return b;
}

/// Largest relative residual ||A v - λ v|| / (||A||_F ||v||) over the pairs, and largest |‖v‖ - 1|.
void check_pairs(const Eigen::MatrixXd& A, const RealEigenSolver& es, double tol) {
  const Eigen::VectorXcd& l = es.eigenvalues();
  const Eigen::MatrixXcd& V = es.eigenvectors();
  REQUIRE(V.rows() == A.rows());
  REQUIRE(V.cols() == A.rows());
  const Eigen::MatrixXcd Ac = A.cast<std::complex<double>>();
  for (Eigen::Index j = 0; j < l.size(); ++j) {
    CHECK(std::abs(V.col(j).norm() - 1.0) < 1e-12);
    CHECK((Ac * V.col(j) - l(j) * V.col(j)).norm() <= tol * A.norm());
  }
}

/// Conjugate pairs adjacent, the one with Im > 0 first; real eigenvalues have Im exactly 0.
void check_order(const Eigen::VectorXcd& l) {
  for (Eigen::Index j = 0; j < l.size(); ++j) {
    if (l(j).imag() == 0.0) continue;
    REQUIRE(l(j).imag() > 0.0);
    REQUIRE(j + 1 < l.size());
    CHECK(l(j + 1) == std::conj(l(j)));
    ++j;
  }
}

/// max_i min_j |a_i - b_j| / max(1, |a_i|): every value of a is in b.
double spectrum_distance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < b.size(); ++j) best = std::min(best, std::abs(a(i) - b(j)));
    worst = std::max(worst, best / std::max(1.0, std::abs(a(i))));
  }
  return worst;
}

}  // namespace test_eigen_solver

TEST_CASE("RealEigenSolver: eigenpairs of random matrices on every backend", "[linalg][eigen_solver]") {
  using namespace test_eigen_solver;
  for (const Eigen::Index n : {1, 2, 7, 60}) {
    const Eigen::MatrixXd A = ase_test::random_matrix(n, n, unsigned(10 + n));
    // the reference: Eigen's own solver, independent of the wrapper
    const Eigen::VectorXcd ref = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    for (const Backend b : backends()) {
      CAPTURE(n, ase::linalg::to_string(b));
      RealEigenSolver es(b);
      CHECK(es.backend() == b);
      CHECK(es.info() == Eigen::InvalidInput);  // nothing computed yet
      es.compute(A, true);
      REQUIRE(es.info() == Eigen::Success);
      REQUIRE(es.eigenvalues().size() == n);
      check_pairs(A, es, 1e-13);
      check_order(es.eigenvalues());
      CHECK(spectrum_distance(es.eigenvalues(), ref) < 1e-12);
      CHECK(spectrum_distance(ref, es.eigenvalues()) < 1e-12);
      // values only: the same spectrum, no vectors; the workspace is reused at another size
      es.compute(A, false);
      REQUIRE(es.info() == Eigen::Success);
      CHECK(es.eigenvectors().size() == 0);
      CHECK(spectrum_distance(es.eigenvalues(), ref) < 1e-12);
      const Eigen::MatrixXd B = ase_test::random_matrix(n + 3, n + 3, unsigned(20 + n));
      es.compute(B, true);
      REQUIRE(es.info() == Eigen::Success);
      check_pairs(B, es, 1e-13);
    }
  }
}

TEST_CASE("RealEigenSolver: a flutter-like system with a rigid-body double zero and known roots",
          "[linalg][eigen_solver]") {
  using namespace test_eigen_solver;
  // first-order form of x'' + C x' + K x = 0 with K = diag(0, 4, 9), C = diag(0, 0.2, -0.3):
  // roots 0, 0 (a Jordan block: the rigid body), -0.1 ± i sqrt(3.99), 0.15 ± i sqrt(8.9775)
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  A.topRightCorner(3, 3).setIdentity();
  A.bottomLeftCorner(3, 3) = -Eigen::Vector3d(0, 4, 9).asDiagonal().toDenseMatrix();
  A.bottomRightCorner(3, 3) = -Eigen::Vector3d(0, 0.2, -0.3).asDiagonal().toDenseMatrix();
  Eigen::VectorXcd exact(6);
  exact << 0.0, 0.0, std::complex<double>(-0.1, std::sqrt(3.99)), std::complex<double>(-0.1, -std::sqrt(3.99)),
      std::complex<double>(0.15, std::sqrt(8.9775)), std::complex<double>(0.15, -std::sqrt(8.9775));
  for (const Backend b : backends()) {
    CAPTURE(ase::linalg::to_string(b));
    RealEigenSolver es(b);
    es.compute(A, true);
    REQUIRE(es.info() == Eigen::Success);
    check_order(es.eigenvalues());
    // the double zero of a Jordan block is determined to sqrt(eps) only
    CHECK(spectrum_distance(es.eigenvalues(), exact) < 1e-7);
    CHECK(spectrum_distance(exact, es.eigenvalues()) < 1e-7);
    for (Eigen::Index j = 0; j < 6; ++j)
      if (std::abs(es.eigenvalues()(j)) > 1e-3) CHECK(spectrum_distance(es.eigenvalues().segment(j, 1), exact) < 1e-13);
  }
}

TEST_CASE("RealEigenSolver: bad input is a status, never a call into LAPACK", "[linalg][eigen_solver]") {
  using namespace test_eigen_solver;
  for (const Backend b : backends()) {
    CAPTURE(ase::linalg::to_string(b));
    RealEigenSolver es(b);
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
    A(1, 2) = std::numeric_limits<double>::quiet_NaN();
    es.compute(A, true);
    CHECK(es.info() == Eigen::InvalidInput);
    CHECK(es.eigenvalues().size() == 0);
    A(1, 2) = std::numeric_limits<double>::infinity();
    es.compute(A, false);
    CHECK(es.info() == Eigen::InvalidInput);
    es.compute(Eigen::MatrixXd::Zero(2, 3), true);
    CHECK(es.info() == Eigen::InvalidInput);
    es.compute(Eigen::MatrixXd(0, 0), true);
    CHECK(es.info() == Eigen::Success);
    CHECK(es.eigenvalues().size() == 0);
    // after a failure the solver is usable again
    es.compute(Eigen::Matrix2d(Eigen::Vector2d(1, 2).asDiagonal()), true);
    REQUIRE(es.info() == Eigen::Success);
    CHECK(spectrum_distance(es.eigenvalues(), Eigen::Vector2cd(1, 2)) < 1e-15);
  }
}

TEST_CASE("RealEigenSolver: the default backend and an unavailable one", "[linalg][eigen_solver]") {
  CHECK(ase::linalg::RealEigenSolver().backend() == ase::linalg::default_backend);
  CHECK(ase::linalg::default_backend ==
        (ase::linalg::lapack_available ? ase::linalg::Backend::lapack : ase::linalg::Backend::eigen));
  if (!ase::linalg::lapack_available) {
    try {
      ase::linalg::RealEigenSolver es(ase::linalg::Backend::lapack);
      FAIL("no exception");
    } catch (const ase::invalid_input& e) {
      CHECK(std::string(e.what()).find("argument 'backend'") != std::string::npos);
    }
  }
}
