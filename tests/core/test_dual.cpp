// Tests of ase/core/dual.hpp: arithmetic, math functions, Eigen integration.
#include <ase/core/dual.hpp>

#include <Eigen/Dense>

#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;

namespace {
template <class F, class G>
void check_unary(F f, G exact_derivative, double x0) {
  using D = ase::dual<double, 1>;
  const D y = f(D::variable(x0, 0));
  CHECK_THAT(y.value(), WithinRel(f(x0), 1e-15));
  CHECK_THAT(y.derivative(0), WithinRel(exact_derivative(x0), 1e-13));
}
}  // namespace

TEST_CASE("dual: constants have zero derivatives, variables unit seeds", "[dual]") {
  using D = ase::dual<double, 3>;
  const D c(2.5);
  CHECK(c.value() == 2.5);
  CHECK(c.derivatives().isZero());
  const D x = D::variable(1.0, 1);
  CHECK(x.derivatives() == Eigen::Vector3d(0, 1, 0));
  using DD = ase::dual<double>;
  const DD cd(3.0);
  CHECK(cd.derivatives().size() == 0);  // Dynamic constant: empty means zero
  const DD xd = DD::variable(2.0, 0, 2);
  const DD y = cd * xd + cd;  // mixing an empty and a sized derivative vector
  CHECK(y.value() == 9.0);
  CHECK(y.derivatives() == Eigen::Vector2d(3.0, 0.0));
}

TEMPLATE_TEST_CASE_SIG("dual: arithmetic rules over fixed and Dynamic directions", "[dual]",
                       ((int N), N), 1, 2, 3, 4, -1) {
  using D = ase::dual<double, N>;
  const int n = N == Eigen::Dynamic ? 5 : N;
  const D x = D::variable(1.5, 0, n);
  const D y = n > 1 ? D::variable(-0.75, n - 1, n) : D(-0.75);
  const D p = x * y, q = x / y, s = x - y + 2.0, t = 3.0 / x;
  CHECK_THAT(p.derivative(0), WithinRel(-0.75, 1e-15));
  CHECK_THAT(q.derivative(0), WithinRel(1.0 / -0.75, 1e-15));
  if (n > 1) {
    CHECK_THAT(p.derivative(n - 1), WithinRel(1.5, 1e-15));
    CHECK_THAT(q.derivative(n - 1), WithinRel(-1.5 / (0.75 * 0.75), 1e-15));
    CHECK_THAT(s.derivative(n - 1), WithinRel(-1.0, 1e-15));
  }
  CHECK_THAT(t.derivative(0), WithinRel(-3.0 / (1.5 * 1.5), 1e-15));
  D a = x;
  a *= y; a += x; a -= 1.0; a /= y;  // (x y + x - 1) / y
  const double dadx = (-0.75 + 1.0) / -0.75;
  CHECK_THAT(a.derivative(0), WithinRel(dadx, 1e-14));
  CHECK((x < y) == false);
  CHECK(x > 1.0);
  CHECK(2.0 > y);
}

TEST_CASE("dual: math functions match their exact derivatives", "[dual]") {
  using std::cos; using std::exp; using std::log; using std::sin; using std::sqrt;
  using std::tan; using std::atan; using std::sinh; using std::cosh; using std::tanh;
  check_unary([](auto x) { using std::sqrt; return sqrt(x); }, [](double x) { return 0.5 / std::sqrt(x); }, 2.3);
  check_unary([](auto x) { using std::exp; return exp(x); }, [](double x) { return std::exp(x); }, 0.7);
  check_unary([](auto x) { using std::log; return log(x); }, [](double x) { return 1 / x; }, 0.7);
  check_unary([](auto x) { using std::sin; return sin(x); }, [](double x) { return std::cos(x); }, 0.7);
  check_unary([](auto x) { using std::cos; return cos(x); }, [](double x) { return -std::sin(x); }, 0.7);
  check_unary([](auto x) { using std::tan; return tan(x); }, [](double x) { return 1 / (std::cos(x) * std::cos(x)); }, 0.7);
  check_unary([](auto x) { using std::atan; return atan(x); }, [](double x) { return 1 / (1 + x * x); }, 0.7);
  check_unary([](auto x) { using std::asin; return asin(x); }, [](double x) { return 1 / std::sqrt(1 - x * x); }, 0.3);
  check_unary([](auto x) { using std::acos; return acos(x); }, [](double x) { return -1 / std::sqrt(1 - x * x); }, 0.3);
  check_unary([](auto x) { using std::sinh; return sinh(x); }, [](double x) { return std::cosh(x); }, 0.7);
  check_unary([](auto x) { using std::cosh; return cosh(x); }, [](double x) { return std::sinh(x); }, 0.7);
  check_unary([](auto x) { using std::tanh; return tanh(x); }, [](double x) { return 1 - std::tanh(x) * std::tanh(x); }, 0.7);
  check_unary([](auto x) { using std::abs; return abs(x); }, [](double) { return -1.0; }, -0.7);
  check_unary([](auto x) { using std::pow; return pow(x, 2.5); }, [](double x) { return 2.5 * std::pow(x, 1.5); }, 1.7);
  check_unary([](auto x) { using std::pow; return pow(2.0, x); }, [](double x) { return std::log(2.0) * std::pow(2.0, x); }, 1.7);
  check_unary([](auto x) { using std::cbrt; return cbrt(x); }, [](double x) { return 1.0 / (3 * std::cbrt(x) * std::cbrt(x)); }, 1.7);

  using D = ase::dual<double, 2>;
  const D x = D::variable(0.3, 0), y = D::variable(-1.1, 1);
  const D a = atan2(y, x);
  const double r2 = 0.3 * 0.3 + 1.1 * 1.1;
  CHECK_THAT(a.value(), WithinRel(std::atan2(-1.1, 0.3), 1e-15));
  CHECK_THAT(a.derivative(0), WithinRel(1.1 / r2, 1e-14));
  CHECK_THAT(a.derivative(1), WithinRel(0.3 / r2, 1e-14));
  const D h = hypot(x, y);
  CHECK_THAT(h.derivative(0), WithinRel(0.3 / std::hypot(0.3, 1.1), 1e-14));
  const D p = pow(x, y);
  CHECK_THAT(p.derivative(0), WithinRel(-1.1 * std::pow(0.3, -2.1), 1e-13));
  CHECK_THAT(p.derivative(1), WithinRel(std::pow(0.3, -1.1) * std::log(0.3), 1e-13));
  CHECK(isfinite(x));
  CHECK_FALSE(isfinite(D(std::numeric_limits<double>::infinity())));
  CHECK(isnan(D(std::numeric_limits<double>::quiet_NaN())));
}

TEST_CASE("dual: nested duals give second derivatives", "[dual]") {
  using D1 = ase::dual<double, 1>;
  using D2 = ase::dual<D1, 1>;
  // f(x) = x^3 at x = 2: f' = 12, f'' = 12
  const D2 x(D1::variable(2.0, 0), Eigen::Matrix<D1, 1, 1>(D1(1.0)));
  const D2 f = x * x * x;
  CHECK(f.value().value() == 8.0);
  CHECK(f.derivative(0).value() == 12.0);
  CHECK(f.derivative(0).derivative(0) == 12.0);
  CHECK(ase::value_of(f) == 8.0);
}

// Sizes: 1 (the degenerate fixed size), 3 (a generic fixed size: Eigen's LU and QR have
// no special path for small fixed sizes, so 2 and 4 would instantiate the same code
// again, at the cost of a whole instantiation each) and Dynamic.
TEMPLATE_TEST_CASE_SIG("dual: Eigen PartialPivLU and HouseholderQR solve with derivatives",
                       "[dual][eigen]", ((int N), N), 1, 3, -1) {
  using D = ase::dual<double>;
  const int n = N == Eigen::Dynamic ? 6 : N;
  using MatD = Eigen::Matrix<D, N, N>;
  using VecD = Eigen::Matrix<D, N, 1>;
  // A(t) = A0 + t A1, b fixed; x(t) = A(t)^{-1} b; dx/dt = -A^{-1} A1 x
  std::srand(7);
  Eigen::MatrixXd A0 = Eigen::MatrixXd::Random(n, n) + 3.0 * Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd A1 = Eigen::MatrixXd::Random(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  const D t = D::variable(0.0, 0, 1);
  MatD A(n, n);
  VecD bd(n);
  for (int i = 0; i < n; ++i) {
    bd(i) = b(i);
    for (int j = 0; j < n; ++j) A(i, j) = A0(i, j) + t * A1(i, j);
  }
  const Eigen::VectorXd x = A0.lu().solve(b);
  const Eigen::VectorXd dx = -A0.lu().solve(A1 * x);
  const VecD xlu = A.partialPivLu().solve(bd);
  const VecD xqr = A.householderQr().solve(bd);
  for (int i = 0; i < n; ++i) {
    CHECK_THAT(xlu(i).value(), WithinAbs(x(i), 1e-12));
    CHECK_THAT(xlu(i).derivative(0), WithinAbs(dx(i), 1e-11));
    CHECK_THAT(xqr(i).derivative(0), WithinAbs(dx(i), 1e-11));
  }
  // mixed products with double matrices
  const VecD y = A0 * xlu;
  CHECK_THAT(y(0).value(), WithinAbs((A0 * x)(0), 1e-12));
}

TEST_CASE("dual: size-0 matrices work", "[dual][eigen]") {
  using D = ase::dual<double>;
  Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> A(0, 0);
  Eigen::Matrix<D, Eigen::Dynamic, 1> b(0);
  const Eigen::Matrix<D, Eigen::Dynamic, 1> x = A.partialPivLu().solve(b);
  CHECK(x.size() == 0);
}

