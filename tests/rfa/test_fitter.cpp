// Tests of ase/rfa/fitter.hpp: Roger and minimum-state fits, reduced vs dense
// solves, constraints, load rows, dual numbers, fixed sizes, bad input.
#include <ase/models/synthetic.hpp>
#include <ase/rfa/fitter.hpp>

#include <random>

#include <Eigen/QR>

#include "rfa/rfa_fixtures.hpp"
#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
namespace rfa = ase::rfa;
namespace models = ase::models;

using ase_test::max_rel_diff;
using ase_test::perturbed;
using ase_test::table_k;
namespace test_fitter {
// the synthetic model of this file: 4 lag terms
inline ase::models::SyntheticModel make(ase::models::SyntheticForm form, Eigen::Index nh = 3, Eigen::Index nc = 1,
                                        Eigen::Index ng = 1, Eigen::Index nl = 2, unsigned seed = 1) {
  return ase_test::synthetic(form, nh, nc, ng, nl, seed, 4);
}
}  // namespace test_fitter

TEST_CASE("fitter: minimum-state recovers synthetic minimum-state data exactly", "[fitter]") {
  const models::SyntheticModel m = test_fitter::make(models::SyntheticForm::minimum_state);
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

TEST_CASE("fitter: Roger recovers synthetic Roger data exactly and casts by (3.4)", "[fitter]") {
  const models::SyntheticModel m = test_fitter::make(models::SyntheticForm::roger);
  const rfa::FitResult<double> r = rfa::fit_roger(m.table, m.roots);
  CHECK(r.status == ase::Status::ok);
  CHECK(r.relative_error < 1e-9);
  CHECK(r.aero_states() == 12);  // n_l x n_h
  CHECK(max_rel_diff(r.approximation.E, m.truth.E) < 1e-9);
  CHECK(max_rel_diff(r.approximation.D, m.truth.D) < 1e-9);  // D_h = [I I I I], D_L fitted
  CHECK(r.approximation.R == m.truth.R);
}

TEST_CASE("fitter: Roger equals a direct least-squares solve of (3.10)", "[fitter]") {
  const ase::AeroTable t = perturbed(test_fitter::make(models::SyntheticForm::minimum_state).table, 0.05);
  const Eigen::VectorXd g = rfa::default_roots(3, t.k.maxCoeff());
  rfa::FitOptions o;
  o.fit_loads = false;
  const rfa::FitResult<double> r = rfa::fit_roger(t, g, o);
  REQUIRE(r.status == ase::Status::ok);
  for (Eigen::Index j = 0; j < t.cols(); ++j)
    for (Eigen::Index i = 0; i < t.nh; ++i) {
      const bool gust = j >= t.nh + t.nc;  // A2 = 0 by default on gust columns
      const Eigen::Index nu = gust ? 5 : 6;
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * t.size(), nu);
      Eigen::VectorXd b(2 * t.size());
      for (Eigen::Index l = 0; l < t.size(); ++l) {
        const double k = t.k(l);
        A(2 * l, 0) = 1;
        A(2 * l + 1, 1) = k;
        Eigen::Index c = 2;
        if (!gust) A(2 * l, c++) = -k * k;
        for (Eigen::Index n = 0; n < 3; ++n) {
          const double gam = -g(n);
          A(2 * l, c + n) = k * k / (k * k + gam * gam);
          A(2 * l + 1, c + n) = k * gam / (k * k + gam * gam);
        }
        b(2 * l) = t.Q[std::size_t(l)](i, j).real();
        b(2 * l + 1) = t.Q[std::size_t(l)](i, j).imag();
      }
      const Eigen::VectorXd x = A.householderQr().solve(b);
      CHECK_THAT(r.approximation.A0(i, j), WithinAbs(x(0), 1e-11));
      CHECK_THAT(r.approximation.A1(i, j), WithinAbs(x(1), 1e-11));
      if (!gust) CHECK_THAT(r.approximation.A2(i, j), WithinAbs(x(2), 1e-11));
      for (Eigen::Index n = 0; n < 3; ++n)
        CHECK_THAT(r.approximation.E(n * t.nh + i, j), WithinAbs(x(nu - 3 + n), 1e-10));
    }
}

TEST_CASE("fitter: reduced solve (3.13)-(3.16) equals the dense normal equations", "[fitter]") {
  const ase::AeroTable t = perturbed(test_fitter::make(models::SyntheticForm::minimum_state, 4, 1, 1, 1).table, 0.05);
  rfa::FitOptions o;
  rfa::MinimumStateOptions ms;
  ms.max_iterations = 6;
  o.constraints.default_set = rfa::TermConstraint{true, rfa::ImagRule::free, 0.0, rfa::RealRule::free, 0.0};
  o.constraints.columns[1] = rfa::TermConstraint{true, rfa::ImagRule::match, 0.0, rfa::RealRule::match, t.k(9)};
  o.constraints.terms[{2, 3}] = rfa::TermConstraint{false, rfa::ImagRule::zero, 0.0, rfa::RealRule::zero, 0.0};
  const Eigen::VectorXd g = rfa::default_roots(4, t.k.maxCoeff());
  const rfa::FitResult<double> red = rfa::fit_minimum_state(t, g, o, ms);
  ms.solver = rfa::Solver::dense;
  const rfa::FitResult<double> den = rfa::fit_minimum_state(t, g, o, ms);
  REQUIRE(red.history.size() == den.history.size());
  for (std::size_t i = 0; i < red.history.size(); ++i)
    CHECK_THAT(red.history[i], WithinRel(den.history[i], 1e-10));
  CHECK(max_rel_diff(red.approximation.A0, den.approximation.A0) < 1e-10);
  CHECK(max_rel_diff(red.approximation.A1, den.approximation.A1) < 1e-10);
  CHECK(max_rel_diff(red.approximation.A2, den.approximation.A2) < 1e-10);
  CHECK(max_rel_diff(red.approximation.D, den.approximation.D) < 1e-10);
  CHECK(max_rel_diff(red.approximation.E, den.approximation.E) < 1e-10);
  // the D-E iteration never increases the error
  for (std::size_t i = 1; i < red.history.size(); ++i) CHECK(red.history[i] <= red.history[i - 1] * (1 + 1e-12));
}

TEST_CASE("fitter: constraints hold exactly at their match points", "[fitter]") {
  const ase::AeroTable t = perturbed(test_fitter::make(models::SyntheticForm::minimum_state).table, 0.1);
  const double kg = t.k(1), kf = t.k(8);
  rfa::FitOptions o;
  o.constraints.kf = kf;
  rfa::MinimumStateOptions mso;
  mso.max_iterations = 10;
  o.constraints.columns[0] = rfa::TermConstraint{true, rfa::ImagRule::zero, 0.0, rfa::RealRule::zero, 0.0};
  o.constraints.terms[{1, 2}] = rfa::TermConstraint{};  // one term unconstrained
  const Eigen::VectorXd g = rfa::default_roots(4, t.k.maxCoeff());
  using Set = rfa::Constraints<rfa::SteadyMatch, rfa::ImagMatchAt, rfa::RealMatchAt>;
  const rfa::FitResult<double> ms = rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, Set>(o, rfa::MinimumState<>(mso)).fit(t, g);
  o.roots = g;
  const rfa::FitResult<double> ro = rfa::Fitter<double, rfa::Roger, rfa::UniformWeighting, Set>(o).fit(t);
  for (const rfa::FitResult<double>* r : {&ms, &ro}) {
    CHECK(r->status != ase::Status::error_increased);
    const Eigen::MatrixXcd q0 = r->evaluate(0.0), qg = r->evaluate({0.0, kg}), qf = r->evaluate({0.0, kf});
    const rfa::Approximation<double>& a = r->approximation;
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i) {
        const bool gust = j == 4;
        if (j == 0) {  // column override: steady match, A1 = A2 = 0
          CHECK_THAT(q0(i, j).real(), WithinAbs(t.Q[0](i, j).real(), 1e-12));
          CHECK(a.A1(i, j) == 0.0);
          CHECK(a.A2(i, j) == 0.0);
          continue;
        }
        if (i == 1 && j == 2) continue;
        CHECK_THAT(q0(i, j).real(), WithinAbs(t.Q[0](i, j).real(), 1e-12));
        CHECK_THAT(qg(i, j).imag(), WithinAbs(t.Q[1](i, j).imag(), 1e-12));
        if (gust) CHECK(a.A2(i, j) == 0.0);  // A_G2 = 0 overrides the real-part match
        else CHECK_THAT(qf(i, j).real(), WithinAbs(t.Q[8](i, j).real(), 1e-12));
      }
    // the unconstrained term does not match (the data are noisy)
    CHECK(std::abs(qg(1, 2).imag() - t.Q[1](1, 2).imag()) > 1e-6);
  }
}

TEST_CASE("fitter: the default constraint set is a compile-time policy or a run-time value, not both",
          "[fitter][constraints]") {
  static_assert(!rfa::Constraints<>::fixes_default_set, "no policy: the run-time set is used");
  static_assert(rfa::Constraints<rfa::SteadyMatch>::fixes_default_set, "a policy fixes the set");
  static_assert(rfa::detail::is_term_policy<rfa::SteadyMatch>::value, "SteadyMatch is a term policy");
  static_assert(!rfa::detail::is_term_policy<int>::value, "int is not");
  static_assert(rfa::detail::is_fit_method<rfa::Roger, double>::value &&
                    rfa::detail::is_fit_method<rfa::MinimumState<4>, double>::value &&
                    rfa::detail::is_fit_method<rfa::AnyMethod, double>::value &&
                    !rfa::detail::is_fit_method<rfa::UniformWeighting, double>::value,
                "Roger, MinimumState and AnyMethod are fit methods, a weighting is not");
  static_assert(rfa::detail::is_constraint_policy<rfa::Constraints<rfa::SteadyMatch>>::value &&
                    rfa::detail::is_constraint_policy<rfa::AnyConstraints>::value &&
                    !rfa::detail::is_constraint_policy<rfa::SteadyMatch>::value,
                "Constraints<...> are constraint policies, a term policy is not");
  const ase::AeroTable t = perturbed(test_fitter::make(models::SyntheticForm::minimum_state).table, 0.1);
  const Eigen::VectorXd g = rfa::default_roots(4, t.k.maxCoeff());
  rfa::FitOptions o;
  rfa::MinimumState<> ms5;
  ms5.options.max_iterations = 5;
  o.roots = g;
  const rfa::TermConstraint steady{true, rfa::ImagRule::free, 0.0, rfa::RealRule::free, 0.0};
  using Steady = rfa::Constraints<rfa::SteadyMatch>;
  // the policy alone and the run-time value alone are the same fit
  const rfa::FitResult<double> by_policy = rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, Steady>(o, ms5).fit(t);
  rfa::FitOptions ov = o;
  ov.constraints.default_set = steady;
  const rfa::FitResult<double> by_value = rfa::Fitter<double, rfa::MinimumState<>>(ov, ms5).fit(t);
  CHECK(by_policy.approximation.A0 == by_value.approximation.A0);
  CHECK(by_policy.approximation.D == by_value.approximation.D);
  CHECK(by_policy.error == by_value.error);
  // both: an input error naming the run-time set
  REQUIRE_THROWS_WITH((rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, Steady>(ov, ms5).fit(t)),
                      ASE_CONTAINS("argument 'constraints.default_set' must be empty when the ConstraintPolicy"));
  REQUIRE_THROWS_WITH((rfa::Fitter<double, rfa::Roger, rfa::UniformWeighting, Steady>(ov).fit(t)),
                      ASE_CONTAINS("constraints.default_set"));
}

TEST_CASE("fitter: default roots, root validation and result accessors", "[fitter]") {
  const Eigen::VectorXd r = rfa::default_roots(4, 2.0);
  for (int n = 1; n <= 4; ++n) CHECK_THAT(r(n - 1), WithinRel(-1.7 * 2.0 * (n / 5.0) * (n / 5.0), 1e-15));
  const models::SyntheticModel m = test_fitter::make(models::SyntheticForm::minimum_state);
  rfa::FitOptions o;
  o.lag_count = 5;
  const rfa::FitResult<double> f = rfa::Fitter<double>(o).fit(m.table);
  CHECK(f.lag_roots.size() == 5);
  CHECK(f.lag_roots == rfa::default_roots(5, m.table.k.maxCoeff()));
  CHECK(f.error_per_term.rows() == 5);
  CHECK(f.error_per_term.cols() == 5);
  CHECK(f.error_per_k.size() == 14);
  CHECK_THAT(f.error_per_k.norm(), WithinRel(f.error, 1e-12));
  CHECK_THAT(f.error_per_term.norm(), WithinRel(f.error, 1e-12));
  CHECK(f.error_h <= f.error);
  CHECK(!f.history.empty());
  const rfa::FitResult<double> f2 = rfa::fit_minimum_state(m.table, Eigen::Index(5));
  CHECK_THAT(f2.error, WithinRel(f.error, 1e-12));
}

TEST_CASE("fitter: bad input raises invalid_input with a precise message", "[fitter][input]") {
  const models::SyntheticModel m = test_fitter::make(models::SyntheticForm::minimum_state);
  const Eigen::VectorXd g = rfa::default_roots(4, 1.5);
  SECTION("k not strictly increasing / negative") {
    ase::AeroTable t = m.table;
    std::swap(t.k(3), t.k(4));
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(t, g), ASE_CONTAINS("argument 'k' must be strictly increasing"));
    t = m.table;
    t.k(0) = -0.1;
    REQUIRE_THROWS_WITH(rfa::fit_roger(t, g), ASE_CONTAINS("argument 'k' must be non-negative"));
  }
  SECTION("NaN / Inf in Q") {
    ase::AeroTable t = m.table;
    t.Q[5](1, 2) = std::complex<double>(std::numeric_limits<double>::quiet_NaN(), 0);
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(t, g), ASE_CONTAINS("argument 'Q[5]' must have finite entries"));
    t.Q[5](1, 2) = std::complex<double>(0, std::numeric_limits<double>::infinity());
    REQUIRE_THROWS_WITH(rfa::fit_roger(t, g), ASE_CONTAINS("'Q[5]' must have finite entries"));
  }
  SECTION("roots not negative / not distinct") {
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(m.table, Eigen::Vector3d(-0.1, 0.2, -0.3)),
                        ASE_CONTAINS("argument 'roots' must be negative; found roots[1] = 0.2"));
    REQUIRE_THROWS_WITH(rfa::fit_roger(m.table, Eigen::Vector3d(-0.1, -0.3, -0.1)),
                        ASE_CONTAINS("argument 'roots' must be distinct"));
    REQUIRE_THROWS_WITH(rfa::fit_roger(m.table, Eigen::Vector2d(-0.1, std::nan(""))),
                        ASE_CONTAINS("argument 'roots' must have finite entries"));
  }
  SECTION("k = 0 absent when the steady constraint needs it") {
    ase::AeroTable t = m.table;
    t.k = t.k.tail(13).eval();
    t.Q.erase(t.Q.begin());
    rfa::FitOptions o;
    REQUIRE_NOTHROW(rfa::fit_roger(t, g, o));
    using Fit = rfa::Fitter<double, rfa::Roger, rfa::UniformWeighting, rfa::Constraints<rfa::SteadyMatch>>;
    o.roots = g;
    // k[0] = 0.0089 stands for k = 0 under the default steady_k_max = 0.01, not under 0.005
    REQUIRE_NOTHROW(Fit(o).fit(t));
    o.constraints.steady_k_max = 0.005;
    REQUIRE_THROWS_WITH(Fit(o).fit(t), ASE_CONTAINS("argument 'table.k' must contain k = 0 (or a lowest k <= steady_k_max = 0.005) because the steady constraint"));
  }
  SECTION("match frequencies not tabulated") {
    rfa::FitOptions o;
    o.constraints.default_set = rfa::TermConstraint{false, rfa::ImagRule::match, 0.333, rfa::RealRule::free, 0.0};
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(m.table, g, o), ASE_CONTAINS("argument 'kg' must be a nonzero tabulated"));
    o.constraints.default_set = rfa::TermConstraint{false, rfa::ImagRule::free, 0.0, rfa::RealRule::match, 0.0};
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(m.table, g, o), ASE_CONTAINS("argument 'kf' must be a nonzero tabulated"));
    o.constraints.default_set.reset();
    o.constraints.columns[9] = rfa::TermConstraint{};
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(m.table, g, o), ASE_CONTAINS("argument 'constraints.columns (column index)' must be in [0, 5)"));
  }
  SECTION("fewer equations than unknowns") {
    ase::AeroTable t = m.table;
    t.k = t.k.head(3).eval();
    t.Q.resize(3);
    REQUIRE_THROWS_WITH(rfa::fit_roger(t, g), ASE_CONTAINS("fewer equations than unknowns"));
    t.k = t.k.head(2).eval();
    t.Q.resize(2);
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(t, g), ASE_CONTAINS("minimum-state E step (3.11) of a column has fewer equations than unknowns"));
  }
  SECTION("size mismatch") {
    ase::AeroTable t = m.table;
    t.Q[2] = Eigen::MatrixXcd::Zero(4, 5);
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(t, g), ASE_CONTAINS("argument 'Q[2]' must be 5 x 5; found 4 x 5"));
    t = m.table;
    t.Q.pop_back();
    REQUIRE_THROWS_WITH(rfa::fit_roger(t, g), ASE_CONTAINS("must have size 14; found 13"));
    rfa::FitOptions o;
    rfa::MinimumStateOptions ms;
    ms.initial_D = Eigen::MatrixXd::Ones(2, 4);
    REQUIRE_THROWS_WITH(rfa::fit_minimum_state(m.table, g, o, ms), ASE_CONTAINS("argument 'initial_D' must be 3 x 4; found 2 x 4"));
    rfa::GivenWeighting w;
    w.W.assign(14, Eigen::MatrixXd::Ones(5, 4));
    REQUIRE_THROWS_WITH((rfa::Fitter<double, rfa::Roger, rfa::GivenWeighting>(o, w).fit(m.table, g)),
                        ASE_CONTAINS("argument 'weights[0]' must be 5 x 5; found 5 x 4"));
  }
}

TEST_CASE("fitter: numerical trouble is a status, not an exception", "[fitter][status]") {
  const models::SyntheticModel m = test_fitter::make(models::SyntheticForm::minimum_state);
  rfa::FitOptions o;
  SECTION("iteration limit") {
    const ase::AeroTable t = perturbed(m.table, 0.1);
    rfa::MinimumStateOptions ms;  // the limit reaches the fit through the method's options
    ms.max_iterations = 1;
    ms.tolerance = 1e-15;
    const rfa::FitResult<double> r = rfa::fit_minimum_state(t, rfa::default_roots(4, 1.5), o, ms);
    CHECK(r.status == ase::Status::not_converged);
    CHECK_THAT(r.message, ASE_CONTAINS("no convergence in 1"));
    CHECK(r.iterations == 1);
  }
  SECTION("data without lag content leave the D step singular") {
    ase::AeroTable t = m.table;
    for (auto& q : t.Q) q.setZero();
    const rfa::FitResult<double> r = rfa::fit_minimum_state(t, m.roots, o);
    CHECK(r.status == ase::Status::singular);
    CHECK_THAT(r.message, ASE_CONTAINS("D step (3.12) of iteration 1: singular"));
  }
}

TEST_CASE("fitter: a method carries its own options", "[fitter][options]") {
  static_assert(std::is_same_v<rfa::MinimumState<>::Options, rfa::MinimumStateOptions> &&
                    std::is_same_v<rfa::MinimumState<4>::Options, rfa::MinimumStateOptions>,
                "the minimum-state method names its options type");
  const ase::AeroTable t = perturbed(test_fitter::make(models::SyntheticForm::minimum_state).table, 0.1);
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

#include <ase/models/typical_section.hpp>

TEST_CASE("fitter: typical section (Theodorsen, flap, Sears gust, loads) fit errors", "[fitter][typical_section]") {
  ase::models::TypicalSectionParams p;
  p.flap = ase::models::FlapKind::control;
  p.gust = true;
  p.loads = true;
  const Eigen::VectorXd k = table_k(14, 1.5);
  const ase::models::ModelData md = ase::models::typical_section(p, k);
  const ase::AeroTable& t = md.table;
  // relative error of Q~ against the exact Theodorsen/Sears Q off the table (midpoints)
  auto off_table = [&](const rfa::FitResult<double>& r) {
    double num = 0, den = 0;
    for (Eigen::Index i = 0; i + 1 < k.size(); ++i) {
      const double km = 0.5 * (k(i) + k(i + 1));
      const Eigen::MatrixXcd e = md.exact(km);
      num += (r.evaluate({0.0, km}) - e).squaredNorm();
      den += e.squaredNorm();
    }
    return std::sqrt(num / den);
  };
  rfa::FitOptions o;
  rfa::MinimumStateOptions ms;
  ms.max_iterations = 100;
  const rfa::FitResult<double> ms2 = rfa::fit_minimum_state(t, Eigen::Index(2), o, ms);
  const rfa::FitResult<double> ms4 = rfa::fit_minimum_state(t, Eigen::Index(4), o, ms);
  const rfa::FitResult<double> ms6 = rfa::fit_minimum_state(t, Eigen::Index(6), o, ms);
  CHECK(ms4.status == ase::Status::ok);
  CHECK(ms2.relative_error < 0.07);
  CHECK(ms4.relative_error < 0.025);
  CHECK(ms6.relative_error < 0.012);
  CHECK(ms6.relative_error < ms4.relative_error);
  CHECK(ms4.relative_error < ms2.relative_error);
  CHECK(off_table(ms4) < 0.025);
  // Roger: the load rows' D_L is not unique (Theodorsen's lag part has rank one)
  const rfa::FitResult<double> rg = rfa::fit_roger(t, rfa::default_roots(4, 1.5), o);
  CHECK(rg.status == ase::Status::ok);
  CHECK_THAT(rg.message, ASE_CONTAINS("minimum-norm"));
  CHECK(rg.relative_error < 0.025);
  // steady + imaginary-part match: exact at k = 0 and at k_g against the exact aerodynamics
  using Fit = rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting,
                          rfa::Constraints<rfa::SteadyMatch, rfa::ImagMatchAt>>;
  o.lag_count = 4;
  const rfa::FitResult<double> c = Fit(o, rfa::MinimumState<>(ms)).fit(t);
  CHECK((c.evaluate(0.0).real() - md.exact(0.0).real()).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((c.evaluate({0.0, k(1)}).imag() - md.exact(k(1)).imag()).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(c.relative_error < 0.07);
}

namespace test_fitter_cache {
// One E step (3.11) and one D step (3.12) through a TermSolver, as MinimumState::run does.
template <int NL>
void sweep(rfa::detail::TermSolver<double, NL>& ts, const ase::AeroTable& t, rfa::Solver s,
           Eigen::MatrixXd& A0, Eigen::MatrixXd& A1, Eigen::MatrixXd& A2, Eigen::MatrixXd& D,
           Eigen::MatrixXd& E) {
  const Eigen::Index nh = t.nh, nc = t.cols();
  std::vector<rfa::detail::Term> rows(static_cast<std::size_t>(nc)), cols(static_cast<std::size_t>(nh));
  Eigen::Matrix<double, NL, 1> x(D.cols());
  const Eigen::Matrix<double, NL, Eigen::Dynamic> PD = D.transpose();
  for (Eigen::Index j = 0; j < nc; ++j) {
    for (Eigen::Index i = 0; i < nh; ++i) cols[std::size_t(i)] = rfa::detail::Term{i, j};
    REQUIRE(ts.solve(s, cols, PD, x, A0, A1, A2) == ase::Status::ok);
    E.col(j) = x;
  }
  const Eigen::Matrix<double, NL, Eigen::Dynamic> PE = E;
  for (Eigen::Index i = 0; i < nh; ++i) {
    for (Eigen::Index j = 0; j < nc; ++j) rows[std::size_t(j)] = rfa::detail::Term{i, j};
    REQUIRE(ts.solve(s, rows, PE, x, A0, A1, A2) == ase::Status::ok);
    D.row(i) = x.transpose();
  }
}

struct State {
  Eigen::MatrixXd A0, A1, A2, D, E;
};

// `cache`: -1 no cache, otherwise the number of cached terms
template <int NL>
State run(const ase::AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
          const rfa::ConstraintGrid& g, const Eigen::VectorXd& roots, rfa::Solver s,
          Eigen::Index cache) {
  const Eigen::Matrix<double, NL, 1> r = roots;
  rfa::detail::TermSolver<double, NL> ts(t, W, g, r);
  if (cache >= 0) ts.cache_terms(cache);
  State st;
  st.A0 = Eigen::MatrixXd::Zero(t.rows(), t.cols());
  st.A1 = st.A0;
  st.A2 = st.A0;
  st.D = Eigen::MatrixXd::Zero(t.nh, roots.size());
  for (Eigen::Index i = 0; i < t.nh; ++i)
    for (Eigen::Index n = 0; n < roots.size(); ++n) st.D(i, n) = std::cos(0.9 * double(i + 1) * double(n + 1)) + 0.5;
  st.E = Eigen::MatrixXd::Zero(roots.size(), t.cols());
  for (int it = 0; it < 3; ++it) sweep<NL>(ts, t, s, st.A0, st.A1, st.A2, st.D, st.E);
  return st;
}
}  // namespace test_fitter_cache

TEST_CASE("fitter: cached per-term blocks of the reduced solve equal rebuilt blocks and the dense path",
          "[fitter]") {
  using namespace test_fitter_cache;
  const ase::AeroTable t = perturbed(test_fitter::make(models::SyntheticForm::minimum_state, 5, 1, 1, 0).table, 0.05);
  // weights that differ per term and per k, one term without weight at one k
  std::vector<Eigen::MatrixXd> W(static_cast<std::size_t>(t.size()));
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    W[std::size_t(l)] = Eigen::MatrixXd::Constant(t.rows(), t.cols(), 1.0);
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i)
        W[std::size_t(l)](i, j) = 0.5 + 0.1 * double((i + 2 * j + 3 * l) % 7);
  }
  W[4](1, 2) = 0.0;
  rfa::ConstraintOptions co;
  co.default_set = rfa::TermConstraint{true, rfa::ImagRule::free, 0.0, rfa::RealRule::free, 0.0};
  co.columns[1] = rfa::TermConstraint{true, rfa::ImagRule::match, 0.0, rfa::RealRule::match, t.k(9)};
  co.terms[{2, 3}] = rfa::TermConstraint{false, rfa::ImagRule::zero, 0.0, rfa::RealRule::zero, 0.0};
  const rfa::ConstraintGrid g = rfa::resolve_constraints("test", t, rfa::TermConstraint{}, co);
  const Eigen::VectorXd roots = rfa::default_roots(4, t.k.maxCoeff());
  const Eigen::Index nterms = t.nh * t.cols();
  const State dense = run<Eigen::Dynamic>(t, W, g, roots, rfa::Solver::dense, -1);
  const State none = run<Eigen::Dynamic>(t, W, g, roots, rfa::Solver::reduced, -1);
  const State all = run<Eigen::Dynamic>(t, W, g, roots, rfa::Solver::reduced, nterms);
  const State part = run<Eigen::Dynamic>(t, W, g, roots, rfa::Solver::reduced, nterms / 2 + 1);
  const State fixed = run<4>(t, W, g, roots, rfa::Solver::reduced, nterms);
  // the same arithmetic whether a block is kept or rebuilt: identical results
  for (const State* s : {&all, &part}) {
    CHECK(s->A0 == none.A0);
    CHECK(s->A1 == none.A1);
    CHECK(s->A2 == none.A2);
    CHECK(s->D == none.D);
    CHECK(s->E == none.E);
  }
  // fixed lag count and the dense normal equations (3.9): equal to round-off
  for (const State* s : {&fixed, &dense}) {
    CHECK(max_rel_diff(s->A0, none.A0) < 1e-10);
    CHECK(max_rel_diff(s->A1, none.A1) < 1e-10);
    CHECK(max_rel_diff(s->A2, none.A2) < 1e-10);
    CHECK(max_rel_diff(s->D, none.D) < 1e-10);
    CHECK(max_rel_diff(s->E, none.E) < 1e-10);
  }
  CHECK(none.E.cwiseAbs().maxCoeff() > 1e-3);  // the sweeps did something
}

TEST_CASE("fitter: the reported error (3.7) equals the weighted misfit of evaluate(p) at p = ik",
          "[fitter]") {
  const ase::AeroTable t = perturbed(test_fitter::make(models::SyntheticForm::minimum_state, 4, 1, 1, 2).table, 0.05);
  rfa::FitOptions o;
  rfa::MinimumStateOptions ms;
  ms.max_iterations = 5;
  using Fit = rfa::Fitter<double, rfa::MinimumState<>, rfa::NormalizationWeighting>;
  const rfa::FitResult<double> r = Fit(o, rfa::MinimumState<>(ms)).fit(t, rfa::default_roots(3, t.k.maxCoeff()));
  const std::vector<Eigen::MatrixXd> W = rfa::NormalizationWeighting{}.weights(t);
  double e2 = 0, eh2 = 0;
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    const Eigen::MatrixXcd q = r.evaluate({0.0, t.k(l)});
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i) {
        const double v = std::pow(W[std::size_t(l)](i, j) * std::abs(q(i, j) - t.Q[std::size_t(l)](i, j)), 2);
        e2 += v;
        if (i < t.nh) eh2 += v;
      }
  }
  CHECK(r.error > 1e-4);
  CHECK_THAT(r.error, WithinRel(std::sqrt(e2), 1e-12));
  CHECK_THAT(r.error_h, WithinRel(std::sqrt(eh2), 1e-12));
}
