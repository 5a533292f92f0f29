// Tests of ase/linalg/complex_lu.hpp: ComplexLU on both backends (LAPACK zgetrf/zgetrs when
// ASE_USE_LAPACK is defined, Eigen's PartialPivLU always). Also built without ASE_USE_LAPACK
// (test_linalg_eigen_only), where requesting the LAPACK backend must throw.
#include <ase/linalg/complex_lu.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "linalg/random_matrices.hpp"
#include "support/catch.hpp"

namespace test_complex_lu {

using ase::linalg::Backend;
using ase::linalg::ComplexLU;
using cd = std::complex<double>;

std::vector<Backend> backends() {
  std::vector<Backend> b{Backend::eigen};
  if (ase::linalg::lapack_available) b.push_back(Backend::lapack);
  return b;
}

// A complex n x n matrix built like p-k's flutter matrix, F = M s^2 + D s + K + i G, with
// real random M, D, K, G: not symmetric, not diagonally dominant.
Eigen::MatrixXcd flutter_like(Eigen::Index n, unsigned seed) {
  const Eigen::MatrixXd M = ase_test::random_matrix(n, n, seed), D = ase_test::random_matrix(n, n, seed + 1),
                        K = ase_test::random_matrix(n, n, seed + 2), G = ase_test::random_matrix(n, n, seed + 3);
  const cd s(-0.3, 2.1);
  Eigen::MatrixXcd F = (s * s) * M.cast<cd>() + s * D.cast<cd>() + K.cast<cd>();
  F.imag() += G;
  return F;
}

}  // namespace test_complex_lu

TEST_CASE("ComplexLU: F x = b to rounding on every backend, the backends agree", "[linalg][complex_lu]") {
  using namespace test_complex_lu;
  for (Eigen::Index n : {1, 2, 7, 40, 150}) {
    const Eigen::MatrixXcd F = flutter_like(n, 10 + unsigned(n));
    Eigen::VectorXcd b(n);
    b.real() = ase_test::random_matrix(n, 1, 20 + unsigned(n));
    b.imag() = ase_test::random_matrix(n, 1, 30 + unsigned(n));
    std::vector<Eigen::VectorXcd> x;
    for (Backend be : backends()) {
      ComplexLU lu(be);
      CHECK(lu.backend() == be);
      lu.compute(F);
      CHECK(lu.rows() == n);
      x.push_back(lu.solve(b));
      const double res = (F * x.back() - b).norm() / (F.norm() * x.back().norm() + b.norm());
      INFO("n = " << n << ", backend " << ase::linalg::to_string(be) << ": relative residual " << res);
      CHECK(res < 1e-15);
      // a second right-hand side on the same factors, and the factors reused for another F
      const Eigen::VectorXcd x2 = lu.solve(b.conjugate());
      CHECK((F * x2 - b.conjugate()).norm() <= 1e-14 * (F.norm() * x2.norm() + b.norm()));
      const Eigen::MatrixXcd F2 = flutter_like(n, 50 + unsigned(n));
      lu.compute(F2);
      const Eigen::VectorXcd x3 = lu.solve(b);
      CHECK((F2 * x3 - b).norm() <= 1e-14 * (F2.norm() * x3.norm() + b.norm()));
    }
    // both backends: Gaussian elimination with row pivoting, the same solution to the
    // conditioning of F times rounding
    if (x.size() == 2) {
      const double cond = F.jacobiSvd().singularValues()(0) / F.jacobiSvd().singularValues()(n - 1);
      INFO("n = " << n << ": cond(F) = " << cond);
      CHECK((x[0] - x[1]).norm() <= 1e-14 * cond * x[0].norm());
    }
  }
}

TEST_CASE("ComplexLU: singular and non-finite F give non-finite solutions, bad sizes throw",
          "[linalg][complex_lu]") {
  using namespace test_complex_lu;
  for (Backend be : backends()) {
    ComplexLU lu(be);
    REQUIRE_THROWS_WITH(lu.solve(Eigen::VectorXcd::Ones(2)), ASE_CONTAINS("compute(F) must be called"));
    REQUIRE_THROWS_WITH(lu.compute(Eigen::MatrixXcd::Ones(2, 3)), ASE_CONTAINS("argument 'F' must be square"));
    // an exact zero pivot (a zero column): the solves divide by it
    Eigen::MatrixXcd S = flutter_like(5, 3);
    S.col(2).setZero();
    lu.compute(S);
    CHECK_FALSE(lu.solve(Eigen::VectorXcd::Ones(5)).allFinite());
    Eigen::MatrixXcd N = flutter_like(4, 4);
    N(1, 3) = cd(std::numeric_limits<double>::quiet_NaN(), 0.0);
    lu.compute(N);
    const Eigen::VectorXcd xn = lu.solve(Eigen::VectorXcd::Ones(4));
    CHECK(xn.size() == 4);
    CHECK(xn.array().isNaN().all());
    REQUIRE_THROWS_WITH(lu.solve(Eigen::VectorXcd::Ones(3)), ASE_CONTAINS("argument 'b' must have 4 entries"));
    // the empty matrix
    lu.compute(Eigen::MatrixXcd(0, 0));
    CHECK(lu.solve(Eigen::VectorXcd(0)).size() == 0);
  }
  if (!ase::linalg::lapack_available)
    REQUIRE_THROWS_WITH(ComplexLU(Backend::lapack), ASE_CONTAINS("argument 'backend' = Backend::lapack"));
}
