// Tests of ase/statespace/control.hpp: SISO realization (4.16)-(4.18), MIMO and
// junction elements (4.19)-(4.20), assembly and fixed connections (4.21)-(4.25).
#include <Eigen/Dense>

#include <ase/statespace/control.hpp>

#include "support/catch.hpp"
#include "support_statespace.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
using cd = std::complex<double>;

namespace {
cd polyval(const std::vector<double>& c, cd s) {
  cd r = 0.0;
  for (double x : c) r = r * s + x;
  return r;
}
}  // namespace

TEST_CASE("control: realized transfer function response equals the polynomial ratio",
          "[control]") {
  const std::vector<std::pair<std::vector<double>, std::vector<double>>> cases{
      {{1.0, 0.4, 400.0}, {1.0, 8.0, 400.0}},            // biproper notch
      {{10.0}, {1.0, 10.0}},                             // first-order lag
      {{0.0, 0.0, 3.0, 1.0}, {2.0, 3.0, 5.0, 7.0}},      // leading zeros, non-monic
      {{-2.5, 1.0, 0.5, 4.0}, {0.0, 4.0, 1.0, 2.0, 3.0}},  // leading zero in den, biproper
      {{2.0}, {4.0}},                                    // pure gain
      {{0.0}, {1.0, 1.0}},                               // zero numerator
  };
  double worst = 0.0;
  for (const auto& [num, den] : cases) {
    const auto s = ase::statespace::transfer_function(num, den);
    std::size_t j0 = 0;
    while (den[j0] == 0.0) ++j0;
    CHECK(s.states() == Eigen::Index(den.size() - j0 - 1));
    for (double w : {0.0, 0.3, 2.0, 19.0, 150.0}) {
      const cd sv(0.0, w);
      const cd expect = polyval(num, sv) / polyval(den, sv);
      const cd got = ase::statespace::frequency_response(s, w)(0, 0);
      worst = std::max(worst, std::abs(got - expect) / std::max(1.0, std::abs(expect)));
    }
  }
  INFO("worst " << worst);
  CHECK(worst < 1e-13);
  // structure of (4.18) on a monic cubic
  const auto s = ase::statespace::transfer_function({2.0, 3.0, 5.0, 7.0}, {1.0, 11.0, 13.0, 17.0});
  CHECK(s.A(2, 0) == -17.0);
  CHECK(s.A(2, 2) == -11.0);
  CHECK(s.A(0, 1) == 1.0);
  CHECK(s.C(0, 0) == 7.0 - 2.0 * 17.0);
  CHECK(s.C(0, 2) == 3.0 - 2.0 * 11.0);
  CHECK(s.D(0, 0) == 2.0);
  CHECK(s.B(2, 0) == 1.0);
}

TEST_CASE("control: improper or degenerate transfer functions are rejected", "[control][errors]") {
  REQUIRE_THROWS_WITH(ase::statespace::transfer_function({1.0, 0.0, 0.0}, {1.0, 1.0}),
                      ASE_CONTAINS("must be proper") && ASE_CONTAINS("numerator degree 2 > "
                                                                     "denominator degree 1"));
  REQUIRE_THROWS_WITH(ase::statespace::transfer_function({1.0, 2.0}, {0.0, 0.0, 3.0}),
                      ASE_CONTAINS("numerator degree 1 > denominator degree 0"));
  REQUIRE_THROWS_WITH(ase::statespace::transfer_function({1.0}, {0.0, 0.0}),
                      ASE_CONTAINS("argument 'den' must have a nonzero coefficient; found all zeros"));
  REQUIRE_THROWS_WITH(ase::statespace::transfer_function({1.0}, {}), ASE_CONTAINS("found no coefficients"));
  REQUIRE_THROWS_WITH(ase::statespace::transfer_function({std::nan("")}, {1.0}),
                      ASE_CONTAINS("argument 'num' must have finite coefficients"));
  // leading zeros that leave it proper are fine
  CHECK_NOTHROW(ase::statespace::transfer_function({0.0, 0.0, 1.0, 2.0}, {1.0, 1.0}));
}

TEST_CASE("control: assembled control system equals block-diagram algebra", "[control]") {
  std::mt19937 g(31);
  // e = r - F y_m ; K = notch * lag ; MIMO filter F (1 in, 2 out: second exported)
  ase::statespace::StateSpaceX<double> F = ase_test_ss::random_system(g, 2, 1, 2);
  F.input_names = {"in"};
  F.output_names = {"fb", "mon"};
  ase::statespace::ControlSystem cs;
  cs.add_transfer_function("notch", {1.0, 0.4, 400.0}, {1.0, 8.0, 400.0})
      .add_transfer_function("lag", {10.0}, {1.0, 10.0})
      .add_state_space("F", F)
      .add_junction("sum", (Eigen::MatrixXd(1, 2) << 1.0, -1.0).finished())
      .add_junction("split", (Eigen::MatrixXd(2, 1) << 1.0, 1.0).finished())
      .connect("sum", "notch")   // bare names: the only output / input
      .connect("notch.y", "lag.u")
      .connect("lag.y", "split.u")
      .connect("split.y0", "F.in")
      .connect("F.fb", "sum.u1");
  CHECK(cs.elements() == 5);
  const auto u = cs.unconnected();
  CHECK(u.states() == 2 + 1 + 2);
  CHECK(u.input_names[0] == "notch.u");
  CHECK(u.input_names[2] == "F.in");
  CHECK(u.output_names[4] == "sum.y");
  const auto c = cs.assemble();
  REQUIRE(c.inputs() == 1);
  REQUIRE(c.outputs() == 2);
  CHECK(c.input_names[0] == "sum.u0");
  CHECK(c.output_names[0] == "F.mon");
  CHECK(c.output_names[1] == "split.y1");
  double worst = 0.0;
  for (double w : {0.0, 1.0, 6.0, 20.0, 90.0}) {
    const cd s(0.0, w);
    const cd N = polyval({1.0, 0.4, 400.0}, s) / polyval({1.0, 8.0, 400.0}, s);
    const cd L = 10.0 / (s + 10.0);
    const Eigen::MatrixXcd Gf = ase::statespace::frequency_response(F, w);
    // e = r - Ffb K e  ->  K e = K r / (1 + Ffb K)
    const cd Ke = N * L / (1.0 + Gf(0, 0) * N * L);
    const cd mon = Gf(1, 0) * Ke, y1 = Ke;
    const Eigen::MatrixXcd G = ase::statespace::frequency_response(c, w);
    worst = std::max({worst, std::abs(G(0, 0) - mon) / std::abs(mon), std::abs(G(1, 0) - y1) / std::abs(y1)});
  }
  INFO("worst " << worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("control: bad elements and connections are rejected with clear messages",
          "[control][errors]") {
  ase::statespace::ControlSystem cs;
  cs.add_transfer_function("K", {1.0}, {1.0, 2.0})
      .add_junction("J", (Eigen::MatrixXd(1, 2) << 1.0, 1.0).finished());
  SECTION("own input") {
    ase::statespace::ControlSystem c2 = cs;
    c2.connect("K.y", "K.u");
    REQUIRE_THROWS_WITH(c2.assemble(), ASE_CONTAINS("connection #0 (output 0 'K.y' -> input 0 "
                                                    "'K.u'): an element's output cannot be "
                                                    "connected to its own input"));
  }
  SECTION("ambiguous bare name") {
    ase::statespace::ControlSystem c2 = cs;
    c2.connect("K", "J");
    REQUIRE_THROWS_WITH(c2.assemble(), ASE_CONTAINS("no input named 'J' (ambiguous"));
  }
  SECTION("unknown port") {
    ase::statespace::ControlSystem c2 = cs;
    c2.connect("K.z", "J.u0");
    REQUIRE_THROWS_WITH(c2.assemble(), ASE_CONTAINS("connection #0 ('K.z' -> 'J.u0'): no output "
                                                    "named 'K.z'"));
  }
  SECTION("input used twice") {
    ase::statespace::ControlSystem c2 = cs;
    c2.add_transfer_function("H", {1.0}, {1.0, 3.0}).connect("K.y", "J.u0").connect("H", "J.u0");
    REQUIRE_THROWS_WITH(c2.assemble(), ASE_CONTAINS("connection #1") &&
                                           ASE_CONTAINS("already appears in connection #0"));
  }
  SECTION("duplicate or bad element names") {
    REQUIRE_THROWS_WITH(cs.add_transfer_function("K", {1.0}, {1.0}),
                        ASE_CONTAINS("found a second element named 'K'"));
    REQUIRE_THROWS_WITH(cs.add_transfer_function("a.b", {1.0}, {1.0}),
                        ASE_CONTAINS("without '.'"));
  }
  SECTION("improper element") {
    REQUIRE_THROWS_WITH(cs.add_transfer_function("D", {1.0, 0.0}, {1.0}),
                        ASE_CONTAINS("must be proper"));
  }
}
