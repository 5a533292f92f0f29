// Tests of ase/core/validate.hpp and ase/core/error.hpp: every helper rejects bad
// input with a message naming the function, the argument, expected and found.
#include <ase/core/dual.hpp>
#include <ase/core/error.hpp>
#include <ase/core/validate.hpp>

#include <limits>

#include <Eigen/Core>

#include "support/catch.hpp"

namespace v = ase::validate;

TEST_CASE("ASE_THROW_UNLESS throws ase::invalid_input with the streamed message", "[error]") {
  auto f = [](int k) { ASE_THROW_UNLESS(k >= 0, "f: argument 'k' must be >= 0; found " << k); };
  REQUIRE_NOTHROW(f(1));
  REQUIRE_THROWS_AS(f(-3), ase::invalid_input);
  REQUIRE_THROWS_AS(f(-3), std::invalid_argument);
  REQUIRE_THROWS_WITH(f(-3), "f: argument 'k' must be >= 0; found -3");
}

TEST_CASE("Status names are stable strings", "[error]") {
  CHECK(std::string(ase::to_string(ase::Status::ok)) == "ok");
  CHECK(std::string(ase::to_string(ase::Status::not_simple)) == "not_simple");
  CHECK(std::string(ase::to_string(ase::Status::unstable)) == "unstable");
  CHECK(std::string(ase::to_string(ase::Status::no_unique_solution)) == "no_unique_solution");
}

TEST_CASE("validate::finite names the entry that is not finite", "[validate]") {
  Eigen::MatrixXd m = Eigen::MatrixXd::Ones(2, 3);
  REQUIRE_NOTHROW(v::finite("fn", "M", m));
  m(1, 2) = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(v::finite("fn", "M", m), ASE_CONTAINS("fn: argument 'M' must have finite entries"));
  REQUIRE_THROWS_WITH(v::finite("fn", "M", m), ASE_CONTAINS("at (1, 2)"));
  Eigen::MatrixXcd c = Eigen::MatrixXcd::Ones(1, 1);
  c(0, 0) = {1.0, std::numeric_limits<double>::infinity()};
  REQUIRE_THROWS_AS(v::finite("fn", "Q", c), ase::invalid_input);
  using D = ase::dual<double>;
  Eigen::Matrix<D, 1, 1> d;
  d(0) = D(std::numeric_limits<double>::infinity());
  REQUIRE_THROWS_AS(v::finite("fn", "Md", d), ase::invalid_input);
}

TEST_CASE("validate::shape, square, size and index report expected and found", "[validate]") {
  Eigen::MatrixXd m(2, 3);
  m.setZero();
  REQUIRE_NOTHROW(v::shape("fn", "M", m, 2, 3));
  REQUIRE_NOTHROW(v::shape("fn", "M", m, -1, 3));
  REQUIRE_THROWS_WITH(v::shape("fn", "M", m, 3, 3), "fn: argument 'M' must be 3 x 3; found 2 x 3");
  REQUIRE_THROWS_WITH(v::square("fn", "M", m), "fn: argument 'M' must be square; found 2 x 3");
  REQUIRE_THROWS_WITH(v::size("fn", "roots", 2, 4), "fn: argument 'roots' must have size 4; found 2");
  REQUIRE_THROWS_WITH(v::index("fn", "i", 5, 3), "fn: argument 'i' must be in [0, 3); found 5");
  Eigen::MatrixXd empty(0, 0);
  REQUIRE_NOTHROW(v::square("fn", "E", empty));
  REQUIRE_NOTHROW(v::spd("fn", "E", empty));
}

TEST_CASE("validate::symmetric, spd and spsd", "[validate]") {
  Eigen::Matrix3d m;
  m << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2;
  REQUIRE_NOTHROW(v::symmetric("fn", "M", m));
  REQUIRE_NOTHROW(v::spd("fn", "M", m));
  Eigen::Matrix3d n = m;
  n(0, 2) = 1e-3;
  REQUIRE_THROWS_WITH(v::symmetric("fn", "M", n), ASE_CONTAINS("must be symmetric"));
  Eigen::Matrix3d k = Eigen::Matrix3d::Zero();
  k(1, 1) = 2.0;  // a rigid-body stiffness: semi-definite, not definite
  REQUIRE_NOTHROW(v::spsd("fn", "K", k));
  REQUIRE_THROWS_WITH(v::spd("fn", "K", k), ASE_CONTAINS("must be symmetric positive definite"));
  k(0, 0) = -1.0;
  REQUIRE_THROWS_WITH(v::spsd("fn", "K", k), ASE_CONTAINS("positive semi-definite"));
}

TEST_CASE("validate::strictly_increasing, positive, nonnegative", "[validate]") {
  Eigen::VectorXd k(4);
  k << 0.0, 0.1, 0.1, 0.3;
  REQUIRE_THROWS_WITH(v::strictly_increasing("fit", "k", k),
                      "fit: argument 'k' must be strictly increasing; found k[1] = 0.1 followed by k[2] = 0.1");
  k(2) = 0.2;
  REQUIRE_NOTHROW(v::strictly_increasing("fit", "k", k));
  REQUIRE_THROWS_WITH(v::positive("fn", "velocity", -2.0), "fn: argument 'velocity' must be positive; found -2");
  REQUIRE_THROWS_WITH(v::positive("fn", "velocity", std::numeric_limits<double>::quiet_NaN()),
                      ASE_CONTAINS("must be finite"));
  REQUIRE_NOTHROW(v::nonnegative("fn", "g", 0.0));
  REQUIRE_THROWS_AS(v::nonnegative("fn", "g", -1e-3), ase::invalid_input);
}

TEST_CASE("validate::reduced_frequencies: one or more, finite, increasing, from k >= 0", "[validate]") {
  REQUIRE_THROWS_WITH(v::reduced_frequencies("fit", "k", Eigen::VectorXd()),
                      "fit: argument 'k' must hold at least one reduced frequency; found none");
  Eigen::VectorXd k(3);
  k << 0.0, 0.5, std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(v::reduced_frequencies("fit", "k", k), ASE_CONTAINS("'k'") && ASE_CONTAINS("finite"));
  k << 0.0, 0.5, 0.5;
  REQUIRE_THROWS_WITH(v::reduced_frequencies("fit", "k", k), ASE_CONTAINS("must be strictly increasing"));
  k << -0.1, 0.5, 1.0;
  REQUIRE_THROWS_WITH(v::reduced_frequencies("fit", "k", k),
                      "fit: argument 'k' must be non-negative; found k[0] = -0.1");
  k << 0.001, 0.5, 10.0;  // no k = 0, as NASTRAN tables often are
  REQUIRE_NOTHROW(v::reduced_frequencies("fit", "k", k));
}
