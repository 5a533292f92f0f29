// Tests of ase/core/bracketing.hpp: the crossing scan (sign_changes) and the Illinois
// root finder (illinois_root) shared by the k-method, p-k, state-space and margin
// sweeps. Roots are checked against closed forms; the iteration counts against
// bisection's (which needs log2(width / tol) steps).
#include <ase/core/bracketing.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "support/catch.hpp"

using ase::BracketEnd;
using ase::BracketOptions;
using ase::Index;
using ase::NeutralSamples;
using ase::SampleSign;
using ase::Status;
using ase_test::WithinRel;

namespace test_bracketing {
// Wallis's cubic x^3 - 2x - 5, its real root to 20 digits (the classic secant test).
double wallis(double x) { return (x * x - 2) * x - 5; }
constexpr double wallis_root = 2.0945514815423265915;
}  // namespace test_bracketing

TEST_CASE("illinois_root: exact roots of known functions, superlinear iteration count", "[core][bracketing]") {
  BracketOptions o;
  o.rel_tol = 1e-15;
  SECTION("x^2 - 2 on [1, 2]: sqrt(2)") {
    const auto r = ase::illinois_root([](double x) { return x * x - 2; }, 1.0, 2.0, -1.0, 2.0, o);
    REQUIRE(r.status == Status::ok);
    CHECK_THAT(r.x, WithinRel(std::sqrt(2.0), 4e-16));
    // bisection needs log2(1 / 1e-15) = 50 steps; Illinois (order ~1.44) about a quarter
    CHECK(r.iterations <= 12);
    CHECK(r.iterations >= 3);  // not a lucky first step
  }
  SECTION("Wallis's cubic on [2, 3] (a function regula falsi alone converges to one-sidedly)") {
    const auto r = ase::illinois_root(test_bracketing::wallis, 2.0, 3.0, test_bracketing::wallis(2.0),
                                      test_bracketing::wallis(3.0), o);
    REQUIRE(r.status == Status::ok);
    CHECK_THAT(r.x, WithinRel(test_bracketing::wallis_root, 4e-16));
    CHECK(r.iterations <= 20);  // measured 16; bisection 50
    // plain regula falsi (written out here) keeps the end x = 3 and converges linearly
    // (error ratio ~0.37 per step): 16 of its steps leave an error above 1e-8
    double a = 2, b = 3, fa = test_bracketing::wallis(a), fb = test_bracketing::wallis(b);
    for (int it = 0; it < 16; ++it) {
      const double c = (a * fb - b * fa) / (fb - fa), fc = test_bracketing::wallis(c);
      if ((fc > 0) == (fb > 0)) { b = c; fb = fc; } else { a = c; fa = fc; }
    }
    CHECK(b == 3.0);
    CHECK(test_bracketing::wallis_root - a > 1e-8);
    CHECK(std::abs(r.b - r.a) <= 1e-15 * 3);
    CHECK(std::min(r.a, r.b) <= test_bracketing::wallis_root);
    CHECK(std::max(r.a, r.b) >= test_bracketing::wallis_root);
  }
  SECTION("superlinear: the error at least squares every ~2 steps on a smooth root") {
    std::vector<double> xs;
    const auto f = [&](double x) {
      xs.push_back(x);
      return std::exp(x) - 3;  // root ln 3
    };
    o.rel_tol = 0;
    o.abs_tol = 0;
    o.max_iter = 60;
    o.f_tol = 0;
    const auto r = ase::illinois_root(f, 0.0, 2.0, f(0.0), f(2.0), o);
    xs.erase(xs.begin(), xs.begin() + 2);  // the two end evaluations
    REQUIRE(xs.size() >= 6);
    // error after 8 steps below 1e-12 (bisection: 2 / 2^8 = 8e-3)
    CHECK(std::abs(xs[7] - std::log(3.0)) < 1e-12);
    CHECK_THAT(r.x, WithinRel(std::log(3.0), 4e-16));
  }
  SECTION("a linear function is solved in one step") {
    const auto r = ase::illinois_root([](double x) { return 3 * x - 1.5; }, 0.0, 4.0, -1.5, 10.5, o);
    REQUIRE(r.status == Status::ok);
    CHECK(r.x == 0.5);
    CHECK(r.fx == 0.0);
    CHECK(r.iterations == 1);
  }
}

TEST_CASE("illinois_root: reversed bracket, root at an end, float and long double", "[core][bracketing]") {
  const auto f = [](double x) { return x * x - 2; };
  BracketOptions o;
  o.rel_tol = 1e-15;
  const auto fwd = ase::illinois_root(f, 1.0, 2.0, f(1.0), f(2.0), o);
  const auto rev = ase::illinois_root(f, 2.0, 1.0, f(2.0), f(1.0), o);
  REQUIRE(rev.status == Status::ok);
  CHECK_THAT(rev.x, WithinRel(std::sqrt(2.0), 4e-16));
  CHECK(std::abs(rev.x - fwd.x) <= 4e-16);
  CHECK(rev.a > rev.b);  // the ends keep their roles

  // an end that is already a root is returned without an evaluation
  int calls = 0;
  const auto counted = [&](double x) {
    ++calls;
    return x - 1;
  };
  const auto at_a = ase::illinois_root(counted, 1.0, 3.0, 0.0, 2.0, o);
  CHECK(at_a.status == Status::ok);
  CHECK(at_a.x == 1.0);
  CHECK(at_a.iterations == 0);
  const auto at_b = ase::illinois_root(counted, -2.0, 1.0, -3.0, 0.0, o);
  CHECK(at_b.x == 1.0);
  CHECK(calls == 0);

  // generic in the scalar
  BracketOptions of;
  of.rel_tol = 1e-6;
  const auto rf = ase::illinois_root([](float x) { return x * x - 2.0f; }, 1.0f, 2.0f, -1.0f, 2.0f, of);
  REQUIRE(rf.status == Status::ok);
  CHECK(std::abs(rf.x - std::sqrt(2.0f)) <= 4e-6f);
  BracketOptions ol;
  ol.rel_tol = 1e-18;
  const auto rl = ase::illinois_root([](long double x) { return x * x - 2.0L; }, 1.0L, 2.0L, -1.0L, 2.0L, ol);
  REQUIRE(rl.status == Status::ok);
  CHECK(std::abs(rl.x - std::sqrt(2.0L)) <= 4 * std::numeric_limits<long double>::epsilon());
}

TEST_CASE("illinois_root: statuses when it does not converge, invalid brackets", "[core][bracketing]") {
  SECTION("max_iter reached: not_converged, the last iterate inside the bracket") {
    BracketOptions o;
    o.rel_tol = 1e-15;
    o.max_iter = 3;
    const auto r = ase::illinois_root(test_bracketing::wallis, 2.0, 3.0, -1.0, 16.0, o);
    CHECK(r.status == Status::not_converged);
    CHECK_THAT(r.message, ASE_CONTAINS("opt.max_iter"));
    CHECK(r.iterations == 3);
    CHECK(r.x > 2.0);
    CHECK(r.x < 3.0);
    CHECK(std::abs(r.x - test_bracketing::wallis_root) < 1e-2);  // progress, not the root
  }
  SECTION("a discontinuity is not a root: the bracket shrinks onto it, f does not vanish") {
    // sign(x - 1/3): the bracket converges to 1/3 to the width tolerance (ok), |f| = 1 there
    BracketOptions o;
    o.rel_tol = 1e-12;
    const auto r = ase::illinois_root([](double x) { return x < 1.0 / 3 ? -1.0 : 1.0; }, 0.0, 1.0, -1.0, 1.0, o);
    CHECK(r.status == Status::ok);
    CHECK(std::abs(r.x - 1.0 / 3) <= 1e-12);
    CHECK(std::abs(r.fx) == 1.0);
    CHECK(r.iterations <= 45);  // bisection steps: RF falls back to the midpoint
  }
  SECTION("f returns NaN inside the bracket: not_finite") {
    const auto r = ase::illinois_root([](double x) { return x > 0.4 ? std::sqrt(-x) : x - 0.5; }, 0.0, 1.0,
                                      -0.5, 0.5);
    CHECK(r.status == Status::not_finite);
    CHECK_THAT(r.message, ASE_CONTAINS("not finite"));
    CHECK(r.iterations == 1);
    CHECK(std::isnan(r.fx));
  }
  SECTION("f_tol accepts a near root") {
    BracketOptions o;
    o.rel_tol = 0;
    o.f_tol = 1e-3;
    const auto r = ase::illinois_root([](double x) { return x * x - 2; }, 1.0, 2.0, -1.0, 2.0, o);
    CHECK(r.status == Status::ok);
    CHECK(std::abs(r.fx) <= 1e-3);
    CHECK(std::abs(r.x - std::sqrt(2.0)) < 1e-3);
  }
  SECTION("invalid input names the argument") {
    const auto f = [](double x) { return x; };
    REQUIRE_THROWS_AS(ase::illinois_root(f, -1.0, 2.0, -1.0, -2.0), ase::invalid_input);
    REQUIRE_THROWS_WITH(ase::illinois_root(f, -1.0, 2.0, 1.0, 2.0), ASE_CONTAINS("'fa', 'fb'"));
    REQUIRE_THROWS_WITH(ase::illinois_root(f, -1.0, 2.0, std::nan(""), 2.0), ASE_CONTAINS("'fa', 'fb'"));
    REQUIRE_THROWS_WITH(ase::illinois_root(f, -1.0, HUGE_VAL, -1.0, 2.0), ASE_CONTAINS("'a', 'b'"));
    BracketOptions o;
    o.max_iter = 0;
    REQUIRE_THROWS_WITH(ase::illinois_root(f, -1.0, 2.0, -1.0, 2.0, o), ASE_CONTAINS("max_iter"));
  }
}

TEST_CASE("illinois_root: on_update reports the end each step replaced", "[core][bracketing]") {
  double a = 2.0, b = 3.0, last = 0;
  int na = 0, nb = 0;
  BracketOptions o;
  o.rel_tol = 1e-15;
  const auto r = ase::illinois_root(
      [&](double x) {
        last = x;
        return test_bracketing::wallis(x);
      },
      a, b, -1.0, 16.0, o, [&](BracketEnd e) {
        (e == BracketEnd::a ? a : b) = last;
        ++(e == BracketEnd::a ? na : nb);
      });
  REQUIRE(r.status == Status::ok);
  CHECK(na + nb == r.iterations);
  CHECK(na >= 1);
  CHECK(nb >= 1);  // Illinois moves both ends (plain regula falsi would keep b = 3)
  CHECK(a == r.a);
  CHECK(b == r.b);
  CHECK(test_bracketing::wallis(a) < 0);
  CHECK(test_bracketing::wallis(b) > 0);
  // the same bookkeeping by BracketEnds, with f at each end as the payload
  ase::BracketEnds<double, double> ends{2.0, 3.0, -1.0, 16.0};
  const auto r2 = ase::illinois_root(
      [&](double x) {
        ends.x = x;
        ends.at_x = test_bracketing::wallis(x);
        return ends.at_x;
      },
      2.0, 3.0, -1.0, 16.0, o, ends);
  CHECK(r2.x == r.x);
  CHECK(ends.a == a);
  CHECK(ends.b == b);
  CHECK(ends.at_a == test_bracketing::wallis(a));
  CHECK(ends.at_b == test_bracketing::wallis(b));
}

TEST_CASE("sign_changes: sign changes, zero at a sample, touching zero, NaN samples", "[core][bracketing]") {
  SECTION("a sampled sine: one change per zero, alternating direction") {
    const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(101, 0.1, 10.1);
    const Eigen::VectorXd f = x.array().sin();
    const ase::SignScan s = ase::sign_changes(f);
    REQUIRE(s.status == Status::ok);
    REQUIRE(s.changes.size() == 3);  // pi, 2 pi, 3 pi
    for (std::size_t i = 0; i < 3; ++i) {
      const ase::SignChange& c = s.changes[i];
      CHECK(c.hi == c.lo + 1);
      CHECK(x(c.lo) < (i + 1) * M_PI);
      CHECK(x(c.hi) > (i + 1) * M_PI);
      CHECK(c.rising == (i % 2 == 1));
      // the scan and the root finder together: the zeros of sin to round-off
      BracketOptions o;
      o.rel_tol = 1e-15;
      const auto r = ase::illinois_root([](double t) { return std::sin(t); }, x(c.lo), x(c.hi), f(c.lo), f(c.hi), o);
      CHECK_THAT(r.x, WithinRel((i + 1) * M_PI, 1e-15));
    }
  }
  SECTION("a function through zero at a sample: one change across it, the root is the sample") {
    const std::vector<double> x{0.0, 0.5, 1.0, 1.5, 2.0};
    std::vector<double> f;
    for (const double t : x) f.push_back(t - 1.0);
    const ase::SignScan s = ase::sign_changes(f);
    REQUIRE(s.changes.size() == 1);
    CHECK(s.changes[0].lo == 1);
    CHECK(s.changes[0].hi == 3);
    CHECK(s.changes[0].rising);
    const auto r = ase::illinois_root([](double t) { return t - 1.0; }, x[1], x[3], f[1], f[3]);
    CHECK(r.x == 1.0);
    // split: the zero sample breaks the scan, no change reported
    CHECK(ase::sign_changes(f, 0.0, NeutralSamples::split).changes.empty());
  }
  SECTION("touching zero without a sign change: no change (at a sample or between)") {
    std::vector<double> at, near;
    for (int i = 0; i <= 8; ++i) {
      const double t = 0.25 * i;
      at.push_back(-(t - 1) * (t - 1));         // 0 at t = 1, negative elsewhere
      near.push_back((t - 1.1) * (t - 1.1));    // minimum 0 at t = 1.1, between samples
    }
    CHECK(ase::sign_changes(at).changes.empty());
    CHECK(ase::sign_changes(near).changes.empty());
    CHECK(ase::sign_changes(at).status == Status::ok);
  }
  SECTION("a neutral band bridges round-off: +, tiny -, + is no change; -, tiny, + is one") {
    const std::vector<double> f1{1.0, -1e-12, 2.0};
    CHECK(ase::sign_changes(f1).changes.size() == 2);        // exact signs: two changes
    CHECK(ase::sign_changes(f1, 1e-9).changes.empty());      // within the band: none
    const std::vector<double> f2{-1.0, 1e-12, -1e-13, 2.0};
    const ase::SignScan s = ase::sign_changes(f2, 1e-9);
    REQUIRE(s.changes.size() == 1);
    CHECK(s.changes[0].lo == 0);
    CHECK(s.changes[0].hi == 3);
    CHECK(ase::sign_changes(f2, 1e-9, NeutralSamples::split).changes.empty());
  }
  SECTION("NaN and inf samples: status not_finite, no change across them, others kept") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<double> f{-1.0, nan, 1.0, 2.0, -2.0, HUGE_VAL, 3.0};
    const ase::SignScan s = ase::sign_changes(f);
    CHECK(s.status == Status::not_finite);
    CHECK_THAT(s.message, ASE_CONTAINS("invalid (NaN/inf) sample"));
    CHECK(s.invalid == 2);
    CHECK(s.first_invalid == 1);
    REQUIRE(s.changes.size() == 1);  // 2 -> -2 only
    CHECK(s.changes[0].lo == 3);
    CHECK(s.changes[0].hi == 4);
    CHECK_FALSE(s.changes[0].rising);
  }
  SECTION("a classifier callable and empty / single-sample scans") {
    const std::vector<int> signs{0, 1, 0, 0, -1, 2, -1, 1};
    const ase::SignScan s = ase::sign_changes(Index(signs.size()), [&](Index i) { return SampleSign(signs[size_t(i)]); });
    REQUIRE(s.changes.size() == 2);
    CHECK((s.changes[0].lo == 1 && s.changes[0].hi == 4 && !s.changes[0].rising));
    CHECK((s.changes[1].lo == 6 && s.changes[1].hi == 7 && s.changes[1].rising));
    CHECK(s.invalid == 1);
    CHECK(ase::sign_changes(std::vector<double>{}).changes.empty());
    CHECK(ase::sign_changes(std::vector<double>{1.0}).changes.empty());
    CHECK(ase::sample_sign(0.0) == SampleSign::neutral);
    CHECK(ase::sample_sign(-0.0) == SampleSign::neutral);
    CHECK(ase::sample_sign(-1e-300) == SampleSign::negative);
    CHECK(ase::sample_sign(std::nan("")) == SampleSign::invalid);
  }
}
