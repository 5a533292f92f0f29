// Tests of ase/rfa/fitter.hpp: constraints through the Fitter, the default-set rule, bad
// input, numerical statuses, the typical-section accuracy.
#include <ase/models/synthetic.hpp>
#include <ase/rfa/fitter.hpp>

#include "rfa/rfa_fixtures.hpp"
#include "support/catch.hpp"

namespace rfa = ase::rfa;
namespace models = ase::models;
using ase_test::WithinAbs;
using ase_test::perturbed;
using ase_test::table_k;

TEST_CASE("fitter: constraints hold exactly at their match points", "[fitter]") {
  const ase::AeroTable t = perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state).table, 0.1);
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
  const ase::AeroTable t = perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state).table, 0.1);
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


TEST_CASE("fitter: bad input raises invalid_input with a precise message", "[fitter][input]") {
  const models::SyntheticModel m = ase_test::synthetic(models::SyntheticForm::minimum_state);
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
  const models::SyntheticModel m = ase_test::synthetic(models::SyntheticForm::minimum_state);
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
