// Tests of ase/linalg/real_schur.hpp: the Householder-Hessenberg + Francis double-shift QR
// real Schur decomposition A = U T U^T behind the Lyapunov and Sylvester solvers.
#include <ase/linalg/real_schur.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "linalg/random_matrices.hpp"
#include "support/catch.hpp"

namespace test_real_schur {

using ase_test::random_matrix;
constexpr double eps = std::numeric_limits<double>::epsilon();

struct Schur {
  Eigen::MatrixXd T, U;
  ase::Status status;
  std::string message;
};

Schur schur_of(const Eigen::MatrixXd& A, const ase::linalg::RealSchurOptions& opt = {}) {
  Schur s{A, Eigen::MatrixXd(A.rows(), A.rows()), ase::Status::ok, {}};
  s.status = ase::linalg::real_schur(s.T, s.U, s.message, opt);
  return s;
}

// T quasi-upper-triangular in the standard form: zeros below the subdiagonal, no two
// adjacent nonzero subdiagonal entries, every 2x2 block with equal diagonal entries and
// off-diagonal entries of opposite sign (a complex pair).
bool standardized(const Eigen::MatrixXd& T) {
  const Eigen::Index n = T.rows();
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 2; i < n; ++i)
      if (T(i, j) != 0.0) return false;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    if (T(i + 1, i) == 0.0) continue;
    if (i + 2 < n && T(i + 2, i + 1) != 0.0) return false;
    // signs, not the product: at the scale 1e-300 the product underflows
    if (T(i, i) != T(i + 1, i + 1) || T(i, i + 1) == 0.0 ||
        std::signbit(T(i, i + 1)) == std::signbit(T(i + 1, i)))
      return false;
  }
  return true;
}

// ||A - U T U^T||_F / ||A||_F and ||U^T U - I||_F
double backward_error(const Eigen::MatrixXd& A, const Schur& s) {
  // stableNorm: the entries of the "tiny and huge" cases square to under- and overflow
  const double na = A.stableNorm();
  const double r = (A - s.U * s.T * s.U.transpose()).stableNorm();
  return na > 0 ? r / na : r;
}
double orthogonality(const Schur& s) {
  const Eigen::Index n = s.U.rows();
  return (s.U.transpose() * s.U - Eigen::MatrixXd::Identity(n, n)).norm();
}

std::vector<std::complex<double>> eigenvalues_of_T(const Eigen::MatrixXd& T) {
  std::vector<std::complex<double>> ev;
  const Eigen::Index n = T.rows();
  for (Eigen::Index i = 0; i < n;) {
    if (i + 1 < n && T(i + 1, i) != 0.0) {
      const double w = std::sqrt(std::abs(T(i, i + 1))) * std::sqrt(std::abs(T(i + 1, i)));
      ev.emplace_back(T(i, i), w);
      ev.emplace_back(T(i, i), -w);
      i += 2;
    } else {
      ev.emplace_back(T(i, i), 0.0);
      ++i;
    }
  }
  return ev;
}

// largest distance from an eigenvalue of T to its nearest unmatched reference eigenvalue
double set_distance(std::vector<std::complex<double>> ours, std::vector<std::complex<double>> ref) {
  double worst = 0;
  for (const auto& z : ours) {
    auto it = std::min_element(ref.begin(), ref.end(), [&](const auto& a, const auto& b) {
      return std::abs(a - z) < std::abs(b - z);
    });
    if (it == ref.end()) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, std::abs(*it - z));
    ref.erase(it);
  }
  return worst;
}

std::vector<std::complex<double>> reference_eigenvalues(const Eigen::MatrixXd& A) {
  const Eigen::VectorXcd e = A.eigenvalues();
  return {e.data(), e.data() + e.size()};
}

TEST_CASE("real_schur: random matrices n = 1..60, backward stable and standardized",
          "[linalg][real_schur]") {
  double worst_back = 0, worst_orth = 0;
  for (Eigen::Index n = 1; n <= 60; ++n) {
    const Eigen::MatrixXd A = random_matrix(n, n, unsigned(1000 + n));
    const Schur s = schur_of(A);
    REQUIRE(s.status == ase::Status::ok);
    REQUIRE(s.message.empty());
    CHECK(standardized(s.T));
    const double nd = double(n);
    worst_back = std::max(worst_back, backward_error(A, s) / (nd * eps));
    worst_orth = std::max(worst_orth, orthogonality(s) / (nd * eps));
    CHECK(set_distance(eigenvalues_of_T(s.T), reference_eigenvalues(A)) <= 1e-10 * A.norm());
  }
  CHECK(worst_back <= 10.0);
  CHECK(worst_orth <= 10.0);
}

TEST_CASE("real_schur: structured and hard matrices", "[linalg][real_schur]") {
  SECTION("n = 0, 1 and 2") {
    const Schur s0 = schur_of(Eigen::MatrixXd(0, 0));
    CHECK(s0.status == ase::Status::ok);
    const Schur s1 = schur_of(Eigen::MatrixXd::Constant(1, 1, -3.5));
    CHECK(s1.T(0, 0) == -3.5);
    CHECK(s1.U(0, 0) == 1.0);
    Eigen::MatrixXd C(2, 2), R(2, 2);
    C << 1, 2, -3, 4;  // complex pair 2.5 +- 1.936i
    R << 1, 2, 3, 4;   // real eigenvalues (5 +- sqrt(33)) / 2
    for (const Eigen::MatrixXd& A : {C, R}) {
      const Schur s = schur_of(A);
      REQUIRE(s.status == ase::Status::ok);
      CHECK(standardized(s.T));
      CHECK(backward_error(A, s) <= 4 * eps);
      CHECK(set_distance(eigenvalues_of_T(s.T), reference_eigenvalues(A)) <= 1e-14 * A.norm());
    }
    CHECK(schur_of(C).T(1, 0) != 0.0);
    CHECK(schur_of(R).T(1, 0) == 0.0);
  }
  SECTION("zero, identity and upper triangular matrices come back unchanged") {
    for (const Eigen::MatrixXd& A :
         {Eigen::MatrixXd(Eigen::MatrixXd::Zero(7, 7)), Eigen::MatrixXd(Eigen::MatrixXd::Identity(7, 7)),
          Eigen::MatrixXd(random_matrix(7, 7, 3).triangularView<Eigen::Upper>())}) {
      const Schur s = schur_of(A);
      REQUIRE(s.status == ase::Status::ok);
      CHECK(standardized(s.T));
      CHECK(backward_error(A, s) <= 7 * eps);
      CHECK(orthogonality(s) <= 7 * eps);
      for (Eigen::Index j = 0; j < 7; ++j) CHECK(s.T(j, j) == A(j, j));
    }
  }
  SECTION("a Jordan block: eigenvalues to the accuracy its condition allows") {
    const Eigen::Index n = 6;
    Eigen::MatrixXd J = 2.0 * Eigen::MatrixXd::Identity(n, n);
    for (Eigen::Index i = 0; i + 1 < n; ++i) J(i, i + 1) = 1.0;
    const Schur s = schur_of(J);
    REQUIRE(s.status == ase::Status::ok);
    CHECK(standardized(s.T));
    CHECK(backward_error(J, s) <= 6 * eps);
    for (const auto& z : eigenvalues_of_T(s.T)) CHECK(std::abs(z - 2.0) <= 1e-2);
  }
  SECTION("a companion matrix: the roots of its polynomial") {
    // (x - 1)(x - 2)(x + 3)(x^2 + 2x + 5): roots 1, 2, -3, -1 +- 2i
    const std::vector<std::complex<double>> roots = {1.0, 2.0, -3.0, {-1.0, 2.0}, {-1.0, -2.0}};
    Eigen::VectorXcd p = Eigen::VectorXcd::Zero(6);  // monic, p(0) = 1 leading
    p(0) = 1.0;
    for (std::size_t k = 0; k < roots.size(); ++k)
      for (Eigen::Index i = Eigen::Index(k) + 1; i >= 1; --i) p(i) -= roots[k] * p(i - 1);
    Eigen::MatrixXd Cm = Eigen::MatrixXd::Zero(5, 5);
    for (Eigen::Index j = 0; j < 5; ++j) Cm(0, j) = -p(j + 1).real();
    for (Eigen::Index i = 1; i < 5; ++i) Cm(i, i - 1) = 1.0;
    const Schur s = schur_of(Cm);
    REQUIRE(s.status == ase::Status::ok);
    CHECK(standardized(s.T));
    CHECK(backward_error(Cm, s) <= 5 * eps * 4);
    CHECK(set_distance(eigenvalues_of_T(s.T), roots) <= 1e-10);
  }
  SECTION("the cyclic permutation needs the exceptional shifts") {
    // Francis's standard shifts stall on it (every sweep maps it to itself)
    Eigen::MatrixXd P(3, 3);
    P << 0, 0, 1, 1, 0, 0, 0, 1, 0;
    const Schur s = schur_of(P);
    REQUIRE(s.status == ase::Status::ok);
    CHECK(standardized(s.T));
    CHECK(backward_error(P, s) <= 3 * eps * 4);
    const double h = std::sqrt(3.0) / 2;
    CHECK(set_distance(eigenvalues_of_T(s.T), {1.0, {-0.5, h}, {-0.5, -h}}) <= 1e-14);
  }
  SECTION("graded matrices, entries from 1e-8 to 1e8") {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const Eigen::Index n = 9;
      Eigen::VectorXd d(n);
      for (Eigen::Index i = 0; i < n; ++i) d(i) = std::pow(10.0, double(i) - 4.0);
      const Eigen::MatrixXd R = random_matrix(n, n, 50 + seed);
      const Eigen::MatrixXd A = d.asDiagonal() * R * d.cwiseInverse().asDiagonal();
      const Schur s = schur_of(A);
      REQUIRE(s.status == ase::Status::ok);
      CHECK(standardized(s.T));
      CHECK(backward_error(A, s) <= 10 * n * eps);
      CHECK(orthogonality(s) <= 10 * n * eps);
      // no check of the eigenvalues: those of an unbalanced graded matrix are determined only
      // to eps ||A|| times their condition numbers (Eigen's EigenSolver and this routine both
      // miss the eigenvalues of R, to which A is similar, by 1e-5 to 1e-1 here)
    }
  }
  SECTION("tiny and huge scales") {
    const Eigen::MatrixXd R = random_matrix(12, 12, 77);
    for (double scale : {1e-300, 1e-150, 1e150, 1e300}) {
      const Eigen::MatrixXd A = scale * R;
      const Schur s = schur_of(A);
      REQUIRE(s.status == ase::Status::ok);
      CHECK(standardized(s.T));
      CHECK(s.T.allFinite());
      INFO("scale " << scale);
      CHECK(backward_error(A, s) <= 10 * 12 * eps);
    }
  }
}

TEST_CASE("real_schur: the iteration limit and invalid arguments", "[linalg][real_schur]") {
  SECTION("the iteration limit returns not_converged with a message, A = U H U^T kept") {
    const Eigen::MatrixXd A = random_matrix(10, 10, 9);
    ase::linalg::RealSchurOptions opt;
    opt.max_iterations_per_eigenvalue = 0;
    const Schur s = schur_of(A, opt);
    CHECK(s.status == ase::Status::not_converged);
    CHECK_THAT(s.message, ASE_CONTAINS("did not converge"));
    CHECK_THAT(s.message, ASE_CONTAINS("max_iterations_per_eigenvalue"));
    CHECK(s.T.allFinite());
    CHECK(backward_error(A, s) <= 100 * eps);
  }
  SECTION("NaN or Inf in A") {
    Eigen::MatrixXd A = random_matrix(4, 4, 2), U(4, 4);
    std::string why;
    A(2, 1) = std::numeric_limits<double>::quiet_NaN();
    REQUIRE_THROWS_WITH(ase::linalg::real_schur(A, U, why), ASE_CONTAINS("'A' must be finite"));
    A(2, 1) = std::numeric_limits<double>::infinity();
    REQUIRE_THROWS_WITH(ase::linalg::real_schur(A, U, why), ASE_CONTAINS("'A' must be finite"));
  }
  SECTION("shapes") {
    Eigen::MatrixXd A(3, 4), U(3, 3), B = random_matrix(3, 3, 1), V(2, 2);
    std::string why;
    REQUIRE_THROWS_WITH(ase::linalg::real_schur(A, U, why), ASE_CONTAINS("'A' must be square"));
    REQUIRE_THROWS_WITH(ase::linalg::real_schur(B, V, why), ASE_CONTAINS("'U' must be 3 x 3"));
  }
  SECTION("fixed-size matrices and blocks of larger ones") {
    Eigen::Matrix4d A = random_matrix(4, 4, 5), T = A, U;
    std::string why;
    REQUIRE(ase::linalg::real_schur(T, U, why) == ase::Status::ok);
    CHECK((A - U * T * U.transpose()).norm() <= 16 * eps * A.norm());
    Eigen::MatrixXd big = random_matrix(9, 9, 6);
    const Eigen::MatrixXd blk = big.block(2, 1, 5, 5);
    Eigen::MatrixXd Ub(5, 5);
    Eigen::Block<Eigen::MatrixXd> inner = big.block(2, 1, 5, 5);
    REQUIRE(ase::linalg::real_schur(inner, Ub, why) == ase::Status::ok);
    CHECK(standardized(big.block(2, 1, 5, 5)));
    CHECK((blk - Ub * big.block(2, 1, 5, 5) * Ub.transpose()).norm() <= 25 * eps * blk.norm());
  }
}

}  // namespace test_real_schur
