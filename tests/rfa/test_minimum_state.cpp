// Tests of ase/rfa/minimum_state.hpp: the minimum-state iteration (3.11)-(3.16), exact
// recovery, fixed lag counts, the start D and the method's own options.
#include <ase/models/synthetic.hpp>
#include <ase/rfa/fitter.hpp>

#include <utility>
#include <vector>

#include "rfa/rfa_fixtures.hpp"
#include "support/catch.hpp"

namespace rfa = ase::rfa;
namespace models = ase::models;
using ase_test::max_rel_diff;
using ase_test::perturbed;
using ase_test::table_k;

TEST_CASE("fitter: minimum-state recovers synthetic minimum-state data exactly", "[fitter]") {
  const models::SyntheticModel m = ase_test::synthetic(models::SyntheticForm::minimum_state);
  rfa::FitOptions o;
  rfa::MinimumStateOptions ms;  // the method's own options
  ms.max_iterations = 200;
  SECTION("Dynamic lag count") {
    const rfa::FitResult<double> r = rfa::fit_minimum_state(m.table, m.roots, o, ms);
    CHECK(r.status == ase::Status::ok);
    CHECK(r.relative_error < 1e-9);
    CHECK(r.aero_states() == 4);
    CHECK(max_rel_diff(r.approximation.A0, m.truth.A0) < 1e-9);
    CHECK(max_rel_diff(r.approximation.A1, m.truth.A1) < 1e-9);
    CHECK(max_rel_diff(r.approximation.A2, m.truth.A2) < 1e-9);
    // off the table, anywhere in the p plane (the load rows included)
    for (std::complex<double> p : {std::complex<double>(0.1, 0.7), std::complex<double>(-0.05, 2.0)})
      CHECK((r.evaluate(p) - m.truth.evaluate(p)).norm() < 1e-8 * m.truth.evaluate(p).norm());
  }
  SECTION("fixed size: 3 modes, MinimumState<4>") {
    using Fit = rfa::Fitter<double, rfa::MinimumState<4>>;
    o.roots = m.roots;
    const rfa::FitResult<double> r = Fit(o, rfa::MinimumState<4>(ms)).fit(m.table);
    CHECK(r.status == ase::Status::ok);
    CHECK(r.relative_error < 1e-9);
    o.roots = Eigen::Vector3d(-0.1, -0.2, -0.3);
    REQUIRE_THROWS_WITH(Fit(o, rfa::MinimumState<4>(ms)).fit(m.table), ASE_CONTAINS("argument 'roots' must have 4 entries"));
  }
  SECTION("the start D (leading left singular vectors of the Roger lag matrices) recovers the data at the first iteration") {
    // the truth's lag part has rank one per root, so the Roger fit's lag matrix of root n
    // is d_n e_n^T and its leading left singular vector spans d_n: the first E step is exact
    rfa::MinimumStateOptions one = ms;
    one.max_iterations = 1;
    const rfa::FitResult<double> r = rfa::fit_minimum_state(m.table, m.roots, o, one);
    CHECK(r.iterations == 1);
    CHECK(r.relative_error < 1e-9);
  }
  SECTION("one mode, one lag") {
    const models::SyntheticModel m1 = [] {
      models::SyntheticOptions so; so.nh = 1; so.lags = 1;
      return models::synthetic_rational(so, table_k());
    }();
    const rfa::FitResult<double> r = rfa::fit_minimum_state(m1.table, m1.roots, o, ms);
    CHECK(r.relative_error < 1e-9);
  }
}


TEST_CASE("fitter: a method carries its own options", "[fitter][options]") {
  static_assert(std::is_same_v<rfa::MinimumState<>::Options, rfa::MinimumStateOptions> &&
                    std::is_same_v<rfa::MinimumState<4>::Options, rfa::MinimumStateOptions>,
                "the minimum-state method names its options type");
  const ase::AeroTable t = perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state).table, 0.1);
  const Eigen::VectorXd g = rfa::default_roots(4, 1.5);
  rfa::FitOptions o;
  o.roots = g;
  // the reference: the default method, 50 iterations at most
  const rfa::FitResult<double> r50 = rfa::Fitter<double>(o).fit(t);
  REQUIRE(r50.iterations >= 3);
  CHECK(rfa::Fitter<double>(o).method().options.max_iterations == 50);

  rfa::MinimumStateOptions ms;
  ms.max_iterations = 1;
  std::vector<std::pair<int, double>> calls;
  ms.on_iteration = [&](int it, double e) { calls.emplace_back(it, e); };
  const rfa::Fitter<double, rfa::MinimumState<>> fitter(o, rfa::MinimumState<>(ms));
  CHECK(fitter.method().options.max_iterations == 1);
  const rfa::FitResult<double> r1 = fitter.fit(t);
  CHECK(r1.status == ase::Status::not_converged);
  CHECK_THAT(r1.message, ASE_CONTAINS("no convergence in 1 D->E->D iterations"));
  CHECK(r1.iterations == 1);
  REQUIRE(r1.history.size() == 2);  // after the first E step and after iteration 1
  REQUIRE(calls.size() == 1);
  CHECK(calls[0].first == 1);
  CHECK(calls[0].second == r1.history[1]);
  // the one iteration is the first iteration of the 50-iteration fit
  CHECK(r1.history[0] == r50.history[0]);
  CHECK(r1.history[1] == r50.history[1]);

  // the tolerance and the start reach the fit too: a loose tolerance stops earlier, and a
  // given D start changes the first E step
  ms.on_iteration = nullptr;
  ms.max_iterations = 50;
  ms.tolerance = 0.5;
  const rfa::FitResult<double> loose = rfa::fit_minimum_state(t, g, rfa::FitOptions{}, ms);
  CHECK(loose.status == ase::Status::ok);
  CHECK(loose.iterations < r50.iterations);
  ms.tolerance = 1e-10;
  ms.initial_D = Eigen::MatrixXd::Identity(3, 4);
  ms.initial_D(0, 3) = 1.0;  // a nonzero term in every row and column
  const rfa::FitResult<double> started = rfa::fit_minimum_state(t, g, rfa::FitOptions{}, ms);
  CHECK(started.history[0] != r50.history[0]);

  // Roger has no options of its own: a Roger fitter with an explicit method is the same fit
  const rfa::FitResult<double> ra = rfa::Fitter<double, rfa::Roger>(o).fit(t);
  const rfa::FitResult<double> rb = rfa::Fitter<double, rfa::Roger>(o, rfa::Roger{}).fit(t);
  CHECK(ra.approximation.E == rb.approximation.E);
  CHECK(ra.error == rb.error);
}
