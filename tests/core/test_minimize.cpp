// Tests of ase/core/minimize.hpp: Brent's minimization against closed-form minimizers, its
// stopping rule (the bracket around the best point) and its evaluation count against
// golden-section search's (which needs log(width / tol) / log(1.618) steps).
#include <ase/core/minimize.hpp>

#include <cmath>

#include "support/catch.hpp"

TEST_CASE("brent_min finds the minimizer of smooth unimodal functions", "[core][minimize]") {
  struct Case {
    double (*f)(double);
    double a, b, xmin;
  };
  const Case cases[] = {
      {[](double x) { return (x - 0.3) * (x - 0.3) + 1.0; }, -2.0, 5.0, 0.3},
      {[](double x) { return std::cosh(x - 1.25); }, 0.0, 4.0, 1.25},
      {[](double x) { return -x * std::exp(-x); }, 0.0, 10.0, 1.0},
      {[](double x) { return std::pow(x - 2.0, 4) + x; }, 0.0, 4.0, 2.0 - std::cbrt(0.25)},
  };
  for (const Case& c : cases) {
    int evaluations = 0;
    const auto f = [&](double x) {
      ++evaluations;
      return c.f(x);
    };
    double fmin = 0;
    bool converged = false;
    const double x = ase::brent_min(f, c.a, c.b, 1e-10, 200, fmin, converged);
    CHECK(converged);
    // a minimum is located to about sqrt(eps) relative to its own scale
    CHECK(std::abs(x - c.xmin) <= 1e-6 * (1 + std::abs(c.xmin)));
    CHECK(fmin == c.f(x));
    CHECK(fmin <= c.f(c.xmin) + 1e-12);
    // parabolic steps: far fewer evaluations than golden section to the same bracket
    const double golden = std::log((c.b - c.a) / 1e-10) / std::log(1.618033988749895);
    CHECK(evaluations < golden);
  }
}

TEST_CASE("brent_min reports not converged when the iterations run out", "[core][minimize]") {
  int evaluations = 0;
  const auto f = [&](double x) {
    ++evaluations;
    return std::abs(x - 0.123456789);  // a kink: parabolic steps do not help
  };
  double fmin = 0;
  bool converged = true;
  const double x = ase::brent_min(f, 0.0, 1.0, 1e-14, 5, fmin, converged);
  CHECK_FALSE(converged);
  CHECK(evaluations == 6);  // the first point and one per iteration
  CHECK(x >= 0.0);
  CHECK(x <= 1.0);
  CHECK(fmin == f(x));
}

TEST_CASE("brent_min at a minimum on the end of the interval", "[core][minimize]") {
  double fmin = 0;
  bool converged = false;
  const double x = ase::brent_min([](double t) { return t; }, 1.0, 3.0, 1e-12, 200, fmin, converged);
  CHECK(converged);
  CHECK(std::abs(x - 1.0) < 1e-9);
}
