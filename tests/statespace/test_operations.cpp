// Tests of ase/statespace/operations.hpp: append, series, parallel, frequency
// response, poles, DC gain and the fixed-connection closure (4.22)-(4.25).
#include <Eigen/Dense>

#include <ase/core/dual.hpp>
#include <ase/statespace/operations.hpp>

#include "support/catch.hpp"
#include "support_statespace.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
using namespace ase_test_ss;
using cd = std::complex<double>;

namespace {
double rel(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}
// junction: y = D u, no states
ase::statespace::StateSpaceX<double> junction(const Eigen::MatrixXd& D, const std::string& prefix) {
  ase::statespace::StateSpaceX<double> s;
  s.A.resize(0, 0);
  s.B.resize(0, D.cols());
  s.C.resize(D.rows(), 0);
  s.D = D;
  for (Eigen::Index i = 0; i < D.cols(); ++i) s.input_names.push_back(prefix + ".u" + std::to_string(i));
  for (Eigen::Index i = 0; i < D.rows(); ++i) s.output_names.push_back(prefix + ".y" + std::to_string(i));
  return s;
}
}  // namespace

TEST_CASE("operations: append, series, parallel equal block-diagram algebra at s = iw",
          "[operations]") {
  std::mt19937 g(21);
  const auto a = random_system(g, 3, 2, 2, "a");
  const auto b = random_system(g, 4, 2, 3, "b");
  const auto c = random_system(g, 2, 2, 2, "c");
  const auto ab = ase::statespace::append(a, b);
  const auto sr = ase::statespace::series(a, b);
  const auto pr = ase::statespace::parallel(a, c);
  CHECK(ab.input_names.size() == 4);
  CHECK(ab.output_names[2] == "b.y0");
  double worst = 0.0;
  for (double w : {0.0, 0.7, 3.0, 25.0}) {
    const Eigen::MatrixXcd Ga = ase::statespace::frequency_response(a, w), Gb = ase::statespace::frequency_response(b, w),
                           Gc = ase::statespace::frequency_response(c, w);
    Eigen::MatrixXcd Gab = Eigen::MatrixXcd::Zero(5, 4);
    Gab.topLeftCorner(2, 2) = Ga;
    Gab.bottomRightCorner(3, 2) = Gb;
    worst = std::max(worst, rel(ase::statespace::frequency_response(ab, w), Gab));
    worst = std::max(worst, rel(ase::statespace::frequency_response(sr, w), Gb * Ga));
    worst = std::max(worst, rel(ase::statespace::frequency_response(pr, w), Ga + Gc));
    // direct definition C (iwI - A)^{-1} B + D with an explicit inverse, as an independent check
    const Eigen::MatrixXcd inv =
        (cd(0, w) * Eigen::MatrixXcd::Identity(3, 3) - a.A.cast<cd>()).inverse();
    worst = std::max(worst, rel(Ga, a.C.cast<cd>() * inv * a.B.cast<cd>() + a.D.cast<cd>()));
  }
  INFO("worst " << worst);
  CHECK(worst < 1e-12);
  REQUIRE_THROWS_WITH(ase::statespace::series(b, a), ASE_CONTAINS("as many inputs as 'first' has outputs"));
  REQUIRE_THROWS_WITH(ase::statespace::parallel(a, b), ASE_CONTAINS("argument 'b' must have 2 inputs"));
}

TEST_CASE("operations: fixed-size operands keep fixed sizes", "[operations]") {
  ase::statespace::StateSpace<double, 2, 1, 1> a;
  a.A << -1, 1, 0, -2;
  a.B << 0, 1;
  a.C << 1, 0;
  a.D << 0.5;
  const auto s = ase::statespace::series(a, a);
  STATIC_REQUIRE(decltype(s.A)::RowsAtCompileTime == 4);
  const auto ap = ase::statespace::append(a, a);
  STATIC_REQUIRE(decltype(ap.B)::ColsAtCompileTime == 2);
  const cd G = ase::statespace::frequency_response(a, 2.0)(0, 0);
  const cd s2(0, 2.0);
  CHECK(std::abs(G - (1.0 / ((s2 + 1.0) * (s2 + 2.0)) + 0.5)) < 1e-14);
  const cd Gs = ase::statespace::frequency_response(s, 2.0)(0, 0);
  CHECK(std::abs(Gs - G * G) < 1e-14);
}

TEST_CASE("operations: real/imaginary parts in double and dual match the complex response",
          "[operations][dual]") {
  std::mt19937 g(4);
  const auto a = random_system(g, 4, 2, 3);
  const auto parts = ase::statespace::frequency_response_parts(a, 1.7);
  const Eigen::MatrixXcd G = ase::statespace::frequency_response(a, 1.7);
  CHECK((parts.re - G.real()).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((parts.im - G.imag()).cwiseAbs().maxCoeff() < 1e-13);
  using D = ase::dual<double>;
  ase::statespace::StateSpaceX<D> ad;
  ad.A = a.A.cast<D>();
  ad.B = a.B.cast<D>();
  ad.C = a.C.cast<D>();
  ad.D = a.D.cast<D>();
  ad.A(0, 0) = D::variable(a.A(0, 0), 0, 1);
  const auto pd = ase::statespace::frequency_response_parts(ad, 1.7);
  CHECK((ase::value_of(pd.re) - G.real()).cwiseAbs().maxCoeff() < 1e-13);
  // dG/dA00 = C (sI-A)^{-1} e0 e0^T (sI-A)^{-1} B
  const Eigen::MatrixXcd M = cd(0, 1.7) * Eigen::MatrixXcd::Identity(4, 4) - a.A.cast<cd>();
  const Eigen::MatrixXcd L = a.C.cast<cd>() * M.inverse(), R = M.inverse() * a.B.cast<cd>();
  const cd d01 = L(0, 0) * R(0, 1);
  CHECK_THAT(pd.re(0, 1).derivative(0), WithinAbs(d01.real(), 1e-12));
  CHECK_THAT(pd.im(0, 1).derivative(0), WithinAbs(d01.imag(), 1e-12));
}

TEST_CASE("operations: poles and DC gain", "[operations]") {
  ase::statespace::StateSpaceX<double> s;
  s.A = Eigen::MatrixXd::Zero(3, 3);
  s.A << 0, 1, 0, -4, -0.4, 0, 0, 0, -3;
  s.B = Eigen::MatrixXd::Ones(3, 1);
  s.C = Eigen::MatrixXd::Ones(1, 3);
  s.D = Eigen::MatrixXd::Constant(1, 1, 0.25);
  Eigen::VectorXcd p = ase::statespace::poles(s);
  std::sort(p.data(), p.data() + 3, [](cd x, cd y) { return x.imag() < y.imag(); });
  CHECK_THAT(p(0).real(), WithinAbs(-0.2, 1e-13));
  CHECK_THAT(p(0).imag(), WithinAbs(-std::sqrt(4.0 - 0.04), 1e-13));
  CHECK_THAT(p(1).real(), WithinAbs(-3.0, 1e-13));
  const auto dc = ase::statespace::dc_gain(s);
  REQUIRE(dc.status == ase::Status::ok);
  CHECK_THAT(dc.gain(0, 0), WithinRel(ase::statespace::transfer_matrix(s, 0.0)(0, 0).real(), 1e-13));
  s.A(1, 0) = 0.0;  // pole at the origin
  CHECK(ase::statespace::dc_gain(s).status == ase::Status::singular);
}

TEST_CASE("operations: connect closes a loop equal to the block-diagram algebra",
          "[operations][connect]") {
  std::mt19937 g(9);
  // r --> J(+) --> P --y0--> K --+
  //        ^       |y1 (output)  |
  //        +---------------------+
  const auto J = junction((Eigen::MatrixXd(1, 2) << 1.0, 1.0).finished(), "J");
  const auto P = random_system(g, 3, 1, 2, "P");
  const auto K = random_system(g, 2, 1, 1, "K");
  const auto all = ase::statespace::append(ase::statespace::append(J, P), K);
  const auto cl = ase::statespace::connect(all, std::vector<ase::statespace::Connection>{
                                        {"J.y0", "P.u0"}, {"P.y0", "K.u0"}, {"K.y0", "J.u1"}});
  REQUIRE(cl.inputs() == 1);
  REQUIRE(cl.outputs() == 1);
  CHECK(cl.input_names[0] == "J.u0");
  CHECK(cl.output_names[0] == "P.y1");
  double worst = 0.0;
  for (double w : {0.0, 0.4, 2.2, 11.0}) {
    const Eigen::MatrixXcd Gp = ase::statespace::frequency_response(P, w), Gk = ase::statespace::frequency_response(K, w);
    const cd e = 1.0 / (1.0 - Gk(0, 0) * Gp(0, 0));  // e = r + K P0 e
    const cd y = Gp(1, 0) * e;
    worst = std::max(worst, std::abs(ase::statespace::frequency_response(cl, w)(0, 0) - y) / std::abs(y));
  }
  INFO("worst " << worst);
  CHECK(worst < 1e-12);
  // the index form gives the same system
  const auto cl2 = ase::statespace::connect(all, std::vector<ase::statespace::IndexConnection>{{0, 2}, {1, 3}, {3, 1}});
  CHECK((cl2.A - cl.A).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("operations: bad connections are rejected naming the connection",
          "[operations][connect][errors]") {
  std::mt19937 g(10);
  const auto J = junction((Eigen::MatrixXd(1, 2) << 1.0, 1.0).finished(), "J");
  const auto P = random_system(g, 2, 1, 2, "P");
  const auto all = ase::statespace::append(J, P);  // inputs J.u0 J.u1 P.u0, outputs J.y0 P.y0 P.y1
  using C = std::vector<ase::statespace::Connection>;
  SECTION("output in two connections") {
    REQUIRE_THROWS_WITH(ase::statespace::connect(all, C{{"P.y0", "J.u0"}, {"P.y0", "J.u1"}}),
                        ASE_CONTAINS("connection #1 (output 1 'P.y0' -> input 1 'J.u1'): output 1 "
                                     "'P.y0' already appears in connection #0"));
  }
  SECTION("input in two connections") {
    REQUIRE_THROWS_WITH(ase::statespace::connect(all, C{{"P.y0", "J.u0"}, {"P.y1", "J.u0"}}),
                        ASE_CONTAINS("input 0 'J.u0' already appears in connection #0"));
  }
  SECTION("unknown names") {
    REQUIRE_THROWS_WITH(ase::statespace::connect(all, C{{"P.y7", "J.u0"}}),
                        ASE_CONTAINS("connection #0 ('P.y7' -> 'J.u0'): no output named 'P.y7'"));
    REQUIRE_THROWS_WITH(ase::statespace::connect(all, C{{"P.y0", "X"}}), ASE_CONTAINS("no input named 'X'"));
  }
  SECTION("index out of range") {
    REQUIRE_THROWS_WITH(
        ase::statespace::connect(all, std::vector<ase::statespace::IndexConnection>{{5, 0}}),
        ASE_CONTAINS("output index must be in [0, 3); found 5"));
  }
  SECTION("own input") {
    ase::statespace::ConnectOptions opt;
    opt.input_element = {0, 0, 1};
    opt.output_element = {0, 1, 1};
    REQUIRE_THROWS_WITH(ase::statespace::connect(all, C{{"P.y1", "P.u0"}}, opt),
                        ASE_CONTAINS("connection #0 (output 2 'P.y1' -> input 2 'P.u0'): an "
                                     "element's output cannot be connected to its own input"));
  }
  SECTION("ill-posed algebraic loop") {
    const auto G = junction(Eigen::MatrixXd::Constant(1, 1, 1.0), "G");
    const auto sys = ase::statespace::append(J, G);  // J.y0 = J.u0 + J.u1, G.y0 = G.u0
    REQUIRE_THROWS_WITH(ase::statespace::connect(sys, C{{"J.y0", "G.u0"}, {"G.y0", "J.u1"}}),
                        ASE_CONTAINS("not well posed"));
    REQUIRE_THROWS_WITH(ase::statespace::connect(sys, C{{"J.y0", "G.u0"}, {"G.y0", "J.u1"}}),
                        ASE_CONTAINS("connection #1 (output 1 'G.y0' -> input 1 'J.u1')"));
  }
}
