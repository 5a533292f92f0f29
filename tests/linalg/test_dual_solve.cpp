// Tests of ase/linalg/dual_solve.hpp: DualPartialPivLU against Eigen's PartialPivLU in
// dual arithmetic (the reference path) and against central differences.
#include <ase/linalg/dual_solve.hpp>

#include <Eigen/Dense>

#include "linalg/random_matrices.hpp"
#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;

namespace test_dual_solve {

/// A(t) = A0 + sum_d t_d A_d and B(t) = B0 + sum_d t_d B_d as dual matrices (k directions).
template <class D, int R, int C>
void make_system(Eigen::Index n, Eigen::Index m, Eigen::Index k, unsigned seed,
                 Eigen::Matrix<D, R, R>& A, Eigen::Matrix<D, R, C>& B,
                 std::vector<Eigen::MatrixXd>& Ad, std::vector<Eigen::MatrixXd>& Bd,
                 Eigen::MatrixXd& A0, Eigen::MatrixXd& B0) {
  A0 = ase_test::random_matrix(n, n, seed) + 2.0 * Eigen::MatrixXd::Identity(n, n);
  B0 = ase_test::random_matrix(n, m, seed + 1);
  Ad.clear();
  Bd.clear();
  for (Eigen::Index d = 0; d < k; ++d) {
    Ad.push_back(ase_test::random_matrix(n, n, seed + 10 + unsigned(d)));
    Bd.push_back(ase_test::random_matrix(n, m, seed + 50 + unsigned(d)));
  }
  A.resize(n, n);
  B.resize(n, m);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      A(i, j) = D(A0(i, j));
      A(i, j).derivatives().setZero(k);
      for (Eigen::Index d = 0; d < k; ++d) A(i, j).derivatives()(d) = Ad[std::size_t(d)](i, j);
    }
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      B(i, j) = D(B0(i, j));
      B(i, j).derivatives().setZero(k);
      for (Eigen::Index d = 0; d < k; ++d) B(i, j).derivatives()(d) = Bd[std::size_t(d)](i, j);
    }
}

template <class MX, class MY>
double max_rel_diff(const MX& X, const MY& Y, Eigen::Index k) {
  double num = 0, den = 0;
  for (Eigen::Index j = 0; j < X.cols(); ++j)
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      num = std::max(num, std::abs(X(i, j).value() - Y(i, j).value()));
      den = std::max(den, std::abs(Y(i, j).value()));
      for (Eigen::Index d = 0; d < k; ++d) {
        num = std::max(num, std::abs(X(i, j).derivative(d) - Y(i, j).derivative(d)));
        den = std::max(den, std::abs(Y(i, j).derivative(d)));
      }
    }
  return num / std::max(den, 1e-300);
}

}  // namespace test_dual_solve

// (directions, rows): one direction, fixed directions and Dynamic each with a Dynamic and a
// fixed-size matrix. DualPartialPivLU has no path that depends on the values of N or R, so
// further fixed pairs would instantiate the same code again without testing anything new.
TEMPLATE_TEST_CASE_SIG("dual_solve: equals Eigen's dual PartialPivLU and central differences",
                       "[linalg][dual]", ((int N, int R), N, R), (1, -1), (4, -1), (-1, -1),
                       (4, 7), (-1, 6)) {
  namespace t = test_dual_solve;
  using D = ase::dual<double, N>;
  const Eigen::Index k = N == Eigen::Dynamic ? 3 : N;
  const Eigen::Index n = R == Eigen::Dynamic ? 23 : R;
  const Eigen::Index m = 2;
  Eigen::Matrix<D, R, R> A;
  Eigen::Matrix<D, R, Eigen::Dynamic> B;
  std::vector<Eigen::MatrixXd> Ad, Bd;
  Eigen::MatrixXd A0, B0;
  t::make_system<D, R, Eigen::Dynamic>(n, m, k, 17u + unsigned(n), A, B, Ad, Bd, A0, B0);

  const ase::linalg::DualPartialPivLU<double, N, R> lu(A);
  REQUIRE(lu.status() == ase::Status::ok);
  CHECK(lu.directions() == k);
  const Eigen::Matrix<D, R, Eigen::Dynamic> X = lu.solve(B);
  // reference path: Eigen's PartialPivLU run in dual arithmetic
  const Eigen::Matrix<D, R, Eigen::Dynamic> Xref = Eigen::PartialPivLU<Eigen::Matrix<D, R, R>>(A).solve(B);
  CHECK(t::max_rel_diff(X, Xref, k) <= 1e-14);
  // the free function gives the same
  const Eigen::Matrix<D, R, Eigen::Dynamic> X2 = ase::linalg::dual_solve(A, B);
  CHECK(t::max_rel_diff(X2, X, k) == 0.0);

  // central differences of X(t) = A(t)^{-1} B(t) in each direction
  const double h = 1e-6;
  for (Eigen::Index d = 0; d < k; ++d) {
    const Eigen::MatrixXd& Ai = Ad[std::size_t(d)];
    const Eigen::MatrixXd& Bi = Bd[std::size_t(d)];
    const Eigen::MatrixXd Xp = (A0 + h * Ai).partialPivLu().solve(B0 + h * Bi);
    const Eigen::MatrixXd Xm = (A0 - h * Ai).partialPivLu().solve(B0 - h * Bi);
    const Eigen::MatrixXd fd = (Xp - Xm) / (2 * h);
    Eigen::MatrixXd ad(n, m);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < n; ++i) ad(i, j) = X(i, j).derivative(d);
    CHECK((ad - fd).norm() <= 1e-7 * std::max(1.0, fd.norm()));
  }
  // the value part is the plain solve
  Eigen::MatrixXd xv(n, m);
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < n; ++i) xv(i, j) = X(i, j).value();
  CHECK((A0 * xv - B0).norm() <= 1e-13 * B0.norm() * A0.norm());
}

TEST_CASE("dual_solve: plain right-hand sides, constant entries and Dynamic without directions",
          "[linalg][dual]") {
  using D = ase::dual<double>;
  const Eigen::Index n = 9;
  const Eigen::MatrixXd A0 = ase_test::random_matrix(n, n, 5) + 2.0 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd A1 = ase_test::random_matrix(n, n, 6);
  const Eigen::VectorXd b = ase_test::random_matrix(n, 1, 7);
  // A(t) = A0 + t A1 with the entries of row 0 constant (empty derivative vectors)
  Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> A(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      A(i, j) = i == 0 ? D(A0(i, j)) : D(A0(i, j), Eigen::VectorXd::Constant(1, A1(i, j)));
  Eigen::MatrixXd A1m = A1;
  A1m.row(0).setZero();
  const ase::linalg::DualPartialPivLU<double> lu(A);
  REQUIRE(lu.status() == ase::Status::ok);
  const Eigen::Matrix<D, Eigen::Dynamic, 1> x = lu.solve(b);  // double right-hand side
  const Eigen::VectorXd x0 = A0.partialPivLu().solve(b);
  const Eigen::VectorXd dx = -A0.partialPivLu().solve(A1m * x0);
  for (Eigen::Index i = 0; i < n; ++i) {
    CHECK_THAT(x(i).value(), WithinAbs(x0(i), 1e-13));
    CHECK_THAT(x(i).derivative(0), WithinAbs(dx(i), 1e-13));
  }
  // no directions anywhere: constant results with empty derivative vectors
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> C = A0.cast<D>();
  const Eigen::Matrix<D, Eigen::Dynamic, 1> y = ase::linalg::DualPartialPivLU<double>(C).solve(b);
  for (Eigen::Index i = 0; i < n; ++i) {
    CHECK(y(i).derivatives().size() == 0);
    CHECK_THAT(y(i).value(), WithinAbs(x0(i), 1e-13));
  }
  // constant matrix, dual right-hand side: x' = A0^{-1} b'
  Eigen::Matrix<D, Eigen::Dynamic, 1> bd(n);
  for (Eigen::Index i = 0; i < n; ++i) bd(i) = D(b(i), Eigen::VectorXd::Constant(2, double(i)));
  const Eigen::Matrix<D, Eigen::Dynamic, 1> z = ase::linalg::DualPartialPivLU<double>(C).solve(bd);
  const Eigen::VectorXd dz = A0.partialPivLu().solve(Eigen::VectorXd::LinSpaced(n, 0, double(n - 1)));
  for (Eigen::Index i = 0; i < n; ++i) {
    REQUIRE(z(i).derivatives().size() == 2);
    CHECK_THAT(z(i).derivative(1), WithinAbs(dz(i), 1e-13));
  }
  // size 0
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> E(0, 0);
  const ase::linalg::DualPartialPivLU<double> lu0(E);
  CHECK(lu0.status() == ase::Status::ok);
  CHECK(lu0.solve(Eigen::VectorXd(0)).size() == 0);
}

TEST_CASE("dual_solve: a singular value part is a status and solve throws, not NaN",
          "[linalg][dual]") {
  using D = ase::dual<double, 2>;
  Eigen::Matrix<D, 3, 3> A;
  const Eigen::Matrix3d A0 = (Eigen::Matrix3d() << 1, 2, 3, 2, 4, 6, 0, 1, 1).finished();  // rank 2
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) A(i, j) = D(A0(i, j), Eigen::Vector2d(1.0 + i, double(j)));
  const ase::linalg::DualPartialPivLU<double, 2, 3> lu(A);
  CHECK(lu.status() == ase::Status::singular);
  CHECK(lu.rcond() == 0.0);
  CHECK_THROWS_AS(lu.solve(Eigen::Vector3d(1, 2, 3)), ase::invalid_input);
  // nearly singular beyond round-off: also singular
  Eigen::Matrix<D, 3, 3> An = A;
  An(1, 2).value() = std::nextafter(6.0, 7.0);  // one ulp from exactly singular
  CHECK(ase::linalg::DualPartialPivLU<double, 2, 3>(An).status() == ase::Status::singular);
  // NaN in the value part
  Eigen::Matrix<D, 3, 3> Anan = A;
  Anan(0, 0).value() = std::numeric_limits<double>::quiet_NaN();
  CHECK(ase::linalg::DualPartialPivLU<double, 2, 3>(Anan).status() != ase::Status::ok);
  // wrong shapes and mismatched Dynamic direction counts are input errors
  using DD = ase::dual<double>;
  Eigen::Matrix<DD, Eigen::Dynamic, Eigen::Dynamic> M = Eigen::MatrixXd::Identity(2, 2).cast<DD>();
  M(0, 0) = DD(1.0, Eigen::VectorXd::Ones(2));
  M(1, 1) = DD(1.0, Eigen::VectorXd::Ones(3));
  CHECK_THROWS_AS(ase::linalg::DualPartialPivLU<double>(M), ase::invalid_input);
  CHECK_THROWS_AS(ase::linalg::DualPartialPivLU<double>(Eigen::MatrixXd::Identity(2, 3)),
                  ase::invalid_input);
  const ase::linalg::DualPartialPivLU<double> ok(Eigen::MatrixXd::Identity(2, 2));
  CHECK_THROWS_AS(ok.solve(Eigen::VectorXd::Ones(3)), ase::invalid_input);
}

TEST_CASE("dual_solve: lu_solve, the call sites' helper, equals the old Eigen path", "[linalg][dual]") {
  namespace t = test_dual_solve;
  using D = ase::dual<double>;
  const Eigen::Index n = 14;
  Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> A, B;
  std::vector<Eigen::MatrixXd> Ad, Bd;
  Eigen::MatrixXd A0, B0;
  t::make_system<D, Eigen::Dynamic, Eigen::Dynamic>(n, 3, 2, 99u, A, B, Ad, Bd, A0, B0);
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> X = ase::linalg::lu_solve(A, B);
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> Xref =
      Eigen::PartialPivLU<Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic>>(A).solve(B);
  CHECK(t::max_rel_diff(X, Xref, 2) <= 1e-14);
  // double: bit for bit the old call
  const Eigen::MatrixXd Y = ase::linalg::lu_solve(A0, B0);
  const Eigen::MatrixXd Yref = Eigen::PartialPivLU<Eigen::MatrixXd>(A0).solve(B0);
  CHECK((Y - Yref).cwiseAbs().maxCoeff() == 0.0);
  // singular value part: no exception, exactly what Eigen's dual LU returns (inf/NaN or huge)
  Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> S = A;
  S.row(1) = S.row(0);
  REQUIRE(ase::linalg::DualPartialPivLU<double>(S).status() == ase::Status::singular);
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> Xs = ase::linalg::lu_solve(S, B);
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> Xsref =
      Eigen::PartialPivLU<Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic>>(S).solve(B);
  const auto same_bits = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  bool identical = true;
  for (Eigen::Index j = 0; j < Xs.cols(); ++j)
    for (Eigen::Index i = 0; i < Xs.rows(); ++i) {
      identical = identical && same_bits(Xs(i, j).value(), Xsref(i, j).value());
      for (Eigen::Index d = 0; d < 2; ++d)
        identical = identical && same_bits(Xs(i, j).derivative(d), Xsref(i, j).derivative(d));
    }
  CHECK(identical);
}
