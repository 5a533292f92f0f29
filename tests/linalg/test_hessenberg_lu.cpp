// Tests of ase/linalg/hessenberg_lu.hpp: the O(n^2) LU of H - sigma I against Eigen's
// PartialPivLU on random Hessenberg matrices and complex shifts, and its zero-pivot policy
// (a zero pivot, a singular matrix, a shift on an eigenvalue).
#include <ase/linalg/hessenberg_lu.hpp>

#include <complex>
#include <limits>

#include <Eigen/Dense>

#include "linalg/random_matrices.hpp"
#include "support/catch.hpp"

namespace test_hessenberg_lu {

using cd = std::complex<double>;

/// Random n x n upper-Hessenberg matrix (entries uniform in [-1, 1] on and above the
/// first subdiagonal, exact zeros below it).
Eigen::MatrixXd random_hessenberg(Eigen::Index n, unsigned seed) {
  Eigen::MatrixXd H = ase_test::random_matrix(n, n, seed);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 2; i < n; ++i) H(i, j) = 0.0;
  return H;
}

Eigen::MatrixXcd shifted(const Eigen::MatrixXd& H, cd sigma) {
  Eigen::MatrixXcd A = H.cast<cd>();
  A.diagonal().array() -= sigma;
  return A;
}

/// ||A x - b|| / (||A|| ||x|| + ||b||): the backward error of a computed solution.
double backward_error(const Eigen::MatrixXcd& A, const Eigen::VectorXcd& x, const Eigen::VectorXcd& b) {
  return (A * x - b).norm() / (A.norm() * x.norm() + b.norm());
}

}  // namespace test_hessenberg_lu

using namespace test_hessenberg_lu;

TEST_CASE("HessenbergLU solves like PartialPivLU on random Hessenberg matrices and complex shifts",
          "[linalg][hessenberg_lu]") {
  const double eps = std::numeric_limits<double>::epsilon();
  for (Eigen::Index n : {1, 2, 3, 7, 20, 60}) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const Eigen::MatrixXd H = random_hessenberg(n, 100 * unsigned(n) + seed);
      const Eigen::VectorXcd b =
          ase_test::random_matrix(n, 1, seed).cast<cd>() + cd(0, 1) * ase_test::random_matrix(n, 1, seed + 7).cast<cd>();
      for (const cd sigma : {cd(0, 0), cd(0, 0.7), cd(-0.3, 2.0), cd(1.5, -0.2)}) {
        const Eigen::MatrixXcd A = shifted(H, sigma);
        const ase::linalg::HessenbergLU lu(H, sigma);
        REQUIRE(lu.rows() == n);
        REQUIRE_FALSE(lu.singular());
        const Eigen::VectorXcd x = lu.solve(b);
        const Eigen::VectorXcd xr = A.partialPivLu().solve(b);
        // both are backward stable; the forward difference is bounded by the condition number
        CHECK(backward_error(A, x, b) < 50 * eps * double(n));
        const double cond = A.norm() * A.inverse().norm();
        CHECK((x - xr).norm() <= 100 * eps * double(n) * cond * xr.norm());
        // the in-place solve is the same computation
        Eigen::VectorXcd y = b;
        lu.solve_in_place(y);
        CHECK(y == x);
        // U is upper triangular and |det U| = |det(H - sigma I)|
        const auto& U = lu.matrixU();
        CHECK(U.triangularView<Eigen::StrictlyLower>().toDenseMatrix().isZero(0.0));
        const double logdet = U.diagonal().array().abs().log().sum();
        const double logdet_ref = A.partialPivLu().matrixLU().diagonal().array().abs().log().sum();
        CHECK(std::abs(logdet - logdet_ref) < 1e-9 * (1.0 + std::abs(logdet_ref)));
      }
    }
  }
}

TEST_CASE("HessenbergLU reads only the Hessenberg part and accepts either storage order",
          "[linalg][hessenberg_lu]") {
  const Eigen::MatrixXd H = random_hessenberg(9, 3);
  Eigen::MatrixXd Hjunk = H;
  for (Eigen::Index j = 0; j < 9; ++j)
    for (Eigen::Index i = j + 2; i < 9; ++i) Hjunk(i, j) = 1e300;  // never read
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Hrow = H;
  const Eigen::VectorXcd b = Eigen::VectorXcd::Ones(9);
  const cd sigma(0.1, 0.4);
  const Eigen::VectorXcd x = ase::linalg::HessenbergLU(H, sigma).solve(b);
  CHECK(ase::linalg::HessenbergLU(Hjunk, sigma).solve(b) == x);
  CHECK(ase::linalg::HessenbergLU(Hrow, sigma).solve(b) == x);
}

TEST_CASE("HessenbergLU: a zero pivot that is not a singular matrix", "[linalg][hessenberg_lu]") {
  // H - 0 I = [[0, 1], [1, 0]]: the first pivot is zero before the row swap; adjacent-row
  // pivoting takes the other row and the factorization is exact
  Eigen::MatrixXd H(2, 2);
  H << 0, 1, 1, 0;
  const ase::linalg::HessenbergLU lu(H, cd(0));
  CHECK_FALSE(lu.singular());
  CHECK(lu.min_pivot() == 1.0);
  const Eigen::VectorXcd x = lu.solve(Eigen::VectorXcd::Ones(2) * cd(2, -1));
  CHECK(x(0) == cd(2, -1));
  CHECK(x(1) == cd(2, -1));
  // a zero pivot later on with a zero subdiagonal: H = diag-blocks with a zero diagonal entry
  Eigen::MatrixXd G(3, 3);
  G << 2, 1, 0, 0, 0, 1, 0, 0, 3;  // h_21 = h_32 = 0: the pivots are 2, 0, 3
  const ase::linalg::HessenbergLU lg(G, cd(0));
  CHECK(lg.min_pivot() == 0.0);
  CHECK(lg.singular());
}

TEST_CASE("HessenbergLU: a singular matrix is reported and its solve stays finite (the zero-pivot policy)",
          "[linalg][hessenberg_lu]") {
  // rank-deficient H: two equal rows in the Hessenberg pattern
  Eigen::MatrixXd H(3, 3);
  H << 1, 2, 3, 1, 2, 3, 0, 1, 1;
  const ase::linalg::HessenbergLU lu(H, cd(0));
  CHECK(lu.singular());
  CHECK(lu.min_pivot() == 0.0);
  // a right-hand side outside the range of H: the solution is a large multiple of the null
  // vector (-1, -1, 1)/sqrt(3) plus O(1)
  const Eigen::VectorXcd x = lu.solve(Eigen::VectorXcd::Unit(3, 0));
  CHECK(x.allFinite());
  CHECK(x.norm() > 1e10);
  const Eigen::Vector3cd nullv = Eigen::Vector3cd(-1, -1, 1).normalized();
  const double along = std::abs(nullv.dot(x)) / x.norm();
  CHECK(along > 1 - 1e-10);
  CHECK((H.cast<cd>() * nullv).norm() < 1e-15);
}

TEST_CASE("HessenbergLU: a complex shift on an eigenvalue gives the eigenvector (inverse iteration)",
          "[linalg][hessenberg_lu]") {
  const Eigen::MatrixXd A = ase_test::random_matrix(12, 12, 42);
  const Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(A);
  const Eigen::MatrixXd H = hd.matrixH();
  const Eigen::ComplexEigenSolver<Eigen::MatrixXd> es(H);
  Eigen::Index j = 0;
  es.eigenvalues().imag().cwiseAbs().maxCoeff(&j);  // a complex eigenvalue
  const cd lambda = es.eigenvalues()(j);
  REQUIRE(std::abs(lambda.imag()) > 0.1);
  const ase::linalg::HessenbergLU lu(H, lambda);
  // a computed eigenvalue: H - lambda I is singular to within the eigenvalue's error
  CHECK(lu.min_pivot() < 1e-10 * lu.scale());
  Eigen::VectorXcd y = Eigen::VectorXcd::Ones(12);
  lu.solve_in_place(y);
  REQUIRE(y.allFinite());
  y.normalize();
  // one step from a generic start vector lands on the eigenvector to working precision
  CHECK((H.cast<cd>() * y - lambda * y).norm() < 1e-12 * H.norm());
  // a shift off the spectrum is regular
  CHECK_FALSE(ase::linalg::HessenbergLU(H, lambda + cd(0.05, 0.05)).singular());
}

TEST_CASE("HessenbergLU of an empty matrix", "[linalg][hessenberg_lu]") {
  const ase::linalg::HessenbergLU lu(Eigen::MatrixXd(0, 0), cd(0, 1));
  CHECK(lu.rows() == 0);
  CHECK_FALSE(lu.singular());
  CHECK(lu.solve(Eigen::VectorXcd(0)).size() == 0);
}
