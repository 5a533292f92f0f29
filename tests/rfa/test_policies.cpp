// Tests of the three policy concepts of the fitter (docs/rfa.md, "Policies"): the user-written
// policies of docs/rfa.md, compiled and run here, and the run-time policies AnyMethod,
// AnyWeighting, AnyConstraints against the typed fitters.
#include <ase/models/synthetic.hpp>
#include <ase/rfa.hpp>

#include <Eigen/Cholesky>

#include "rfa/rfa_fixtures.hpp"
#include "support/catch.hpp"

namespace rfa = ase::rfa;
namespace models = ase::models;

namespace test_policies {

// ---- docs/rfa.md, "Method policies": a quasi-steady method (A0 + A1 p + A2 p^2, no lags) ----
struct QuasiSteady {
  template <class S>
  rfa::FitResult<S> run(const char* /*where*/, const ase::AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                        const rfa::ConstraintGrid& g, const Eigen::Matrix<S, Eigen::Dynamic, 1>& /*roots*/,
                        const rfa::FitOptions& /*options*/) const {
    rfa::FitResult<double> res;
    res.approximation = rfa::zero_approximation<double>(t, 0);  // no lag states
    rfa::Approximation<double>& a = res.approximation;
    a.R = Eigen::VectorXd(0);
    const Eigen::MatrixXd K(t.size(), 0);  // no lag roots: the lag coefficients of (3.5)-(3.6) are empty
    const Eigen::VectorXd r(0);
    Eigen::VectorXd uR(0), uI(0);
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i) {
        const rfa::ResolvedConstraint& c = g(i, j);
        Eigen::Matrix2d N = Eigen::Matrix2d::Zero();  // normal equations of (A0, A2), and of A1
        Eigen::Vector2d b = Eigen::Vector2d::Zero();
        double n1 = 0, b1 = 0;
        for (Eigen::Index l = 0; l < t.size(); ++l) {
          double cA0, cA2, bR, cA1, bI;
          c.impose(t, i, j, l, K, r, cA0, cA2, bR, cA1, bI, uR, uI);  // the term's constraints
          const double w2 = W[std::size_t(l)](i, j) * W[std::size_t(l)](i, j);
          const Eigen::Vector2d u(cA0, cA2);
          N += w2 * u * u.transpose();
          b += w2 * bR * u;
          n1 += w2 * cA1 * cA1;
          b1 += w2 * cA1 * bI;
        }
        if (N(0, 0) == 0) N(0, 0) = 1;  // an unknown the constraint removed solves to 0
        if (N(1, 1) == 0) N(1, 1) = 1;
        if (n1 == 0) n1 = 1;
        const Eigen::Vector2d s = N.llt().solve(b);
        c.recover(t, i, j, static_cast<const double*>(nullptr), r, K, r, s(0), b1 / n1, s(1), a.A0(i, j),
                  a.A1(i, j), a.A2(i, j));  // the removed coefficients, (3.17)-(3.21)
      }
    rfa::fill_errors(res, t, W);
    return res.template cast<S>();
  }
};

// ---- docs/rfa.md, "Weighting policies": weights falling off above a reference frequency ----
struct LowFrequencyWeighting {
  double k_ref = 0.5;
  std::vector<Eigen::MatrixXd> weights(const ase::AeroTable& t) const {
    std::vector<Eigen::MatrixXd> W;
    for (Eigen::Index l = 0; l < t.size(); ++l) {
      const double x = t.k(l) / k_ref;
      W.push_back(Eigen::MatrixXd::Constant(t.rows(), t.cols(), 1.0 / (1.0 + x * x)));
    }
    return W;
  }
};

// ---- docs/rfa.md, "Constraint policies": steady match on the structural columns only ----
struct SteadyOnModes {
  rfa::ConstraintGrid resolve(const char* where, const ase::AeroTable& t, const rfa::ConstraintOptions& o) const {
    rfa::ConstraintOptions with = o;
    rfa::TermConstraint steady;
    steady.steady = true;
    for (Eigen::Index j = 0; j < t.nh; ++j) with.columns[j] = steady;
    return rfa::resolve_constraints(where, t, rfa::TermConstraint{}, with);
  }
};

/// A table of the quadratic part alone, Q(ik) = A0 + ik A1 - k^2 A2 (the lag part of the
/// synthetic model dropped), and its coefficients.
inline models::SyntheticModel quadratic() {
  models::SyntheticModel m = ase_test::synthetic(models::SyntheticForm::minimum_state);
  m.truth.D.setZero();
  Eigen::MatrixXd re, im;
  for (Eigen::Index l = 0; l < m.table.size(); ++l) {
    m.truth.evaluate_ik(m.table.k(l), re, im);
    m.table.Q[std::size_t(l)] = re.cast<std::complex<double>>() + std::complex<double>(0, 1) * im.cast<std::complex<double>>();
  }
  return m;
}

}  // namespace test_policies

TEST_CASE("policies: a user-written Method (quasi-steady, no lags) fits with the public helpers", "[policies]") {
  static_assert(rfa::detail::is_fit_method<test_policies::QuasiSteady, double>::value, "QuasiSteady is a Method");
  const models::SyntheticModel m = test_policies::quadratic();
  rfa::FitOptions o;
  o.lag_count = 1;  // roots are made (and checked) by the Fitter; this method ignores them
  const rfa::FitResult<double> r = rfa::Fitter<double, test_policies::QuasiSteady>(o).fit(m.table);
  CHECK(r.status == ase::Status::ok);
  CHECK(r.aero_states() == 0);
  CHECK(r.relative_error < 1e-12);
  CHECK(ase_test::max_rel_diff(r.approximation.A0, m.truth.A0) < 1e-12);
  CHECK(ase_test::max_rel_diff(r.approximation.A1, m.truth.A1) < 1e-12);
  CHECK(ase_test::max_rel_diff(r.approximation.A2, m.truth.A2) < 1e-12);
  // the constraints of the policy act on it: steady match holds exactly, A2 = 0 on the gust column
  const rfa::FitResult<double> s =
      rfa::Fitter<double, test_policies::QuasiSteady, rfa::UniformWeighting, rfa::Constraints<rfa::SteadyMatch>>(o)
          .fit(ase_test::perturbed(m.table, 0.05));
  const ase::AeroTable tp = ase_test::perturbed(m.table, 0.05);
  CHECK(s.approximation.A0 == tp.Q[0].real());
  CHECK(s.approximation.A2.col(tp.cols() - 1).isZero(0.0));
}

TEST_CASE("policies: a user-written Weighting equals the same weights given", "[policies]") {
  const ase::AeroTable t = ase_test::perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state).table, 0.05);
  rfa::FitOptions o;
  o.lag_count = 3;
  const test_policies::LowFrequencyWeighting lw{0.4};
  const rfa::FitResult<double> a = rfa::Fitter<double, rfa::MinimumState<>, test_policies::LowFrequencyWeighting>(o, {}, lw).fit(t);
  const rfa::FitResult<double> b =
      rfa::Fitter<double, rfa::MinimumState<>, rfa::GivenWeighting>(o, {}, rfa::GivenWeighting{lw.weights(t)}).fit(t);
  CHECK(a.status == b.status);
  CHECK(a.approximation.E == b.approximation.E);
  CHECK(a.error == b.error);
  // and it changes the fit: the uniform one differs
  CHECK(rfa::Fitter<double>(o).fit(t).error != a.error);
}

TEST_CASE("policies: a user-written ConstraintPolicy decides each term's rule", "[policies]") {
  const ase::AeroTable t = ase_test::perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state).table, 0.05);
  rfa::FitOptions o;
  o.lag_count = 3;
  const rfa::FitResult<double> r =
      rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, test_policies::SteadyOnModes>(o).fit(t);
  REQUIRE(r.status != ase::Status::singular);
  CHECK(r.approximation.A0.leftCols(t.nh) == t.Q[0].real().leftCols(t.nh));  // (3.17) on the h columns
  CHECK(r.approximation.A0.rightCols(t.nc + t.ng) != t.Q[0].real().rightCols(t.nc + t.ng));  // free elsewhere
}

TEST_CASE("policies: one run-time Fitter (AnyMethod, AnyWeighting, AnyConstraints) equals the typed fitters",
          "[policies]") {
  using Any = rfa::Fitter<double, rfa::AnyMethod, rfa::AnyWeighting, rfa::AnyConstraints>;
  const ase::AeroTable t = ase_test::perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state).table, 0.05);
  rfa::FitOptions o;
  o.lag_count = 3;
  rfa::MinimumStateOptions ms;
  ms.max_iterations = 7;
  rfa::FitOptions steady = o;
  steady.constraints.default_set = rfa::TermConstraint{true, rfa::ImagRule::free, 0.0, rfa::RealRule::free, 0.0};
  const rfa::FitResult<double> typed_ms =
      rfa::Fitter<double, rfa::MinimumState<>, rfa::NormalizationWeighting, rfa::Constraints<rfa::SteadyMatch>>(
          o, rfa::MinimumState<>(ms))
          .fit(t);
  const rfa::FitResult<double> any_ms = Any(steady, rfa::MinimumState<>(ms), rfa::NormalizationWeighting{}).fit(t);
  CHECK(any_ms.approximation.D == typed_ms.approximation.D);
  CHECK(any_ms.approximation.E == typed_ms.approximation.E);
  CHECK(any_ms.error == typed_ms.error);
  CHECK(any_ms.iterations == typed_ms.iterations);
  const rfa::FitResult<double> typed_roger = rfa::Fitter<double, rfa::Roger>(o).fit(t);
  const Any any_roger(o, rfa::Roger{});
  CHECK(std::string(any_roger.method().name()) == "roger");
  CHECK(std::string(any_roger.weighting().name()) == "uniform");
  const rfa::FitResult<double> r = any_roger.fit(t);
  CHECK(r.approximation.E == typed_roger.approximation.E);
  CHECK(r.error == typed_roger.error);
  // the root optimization takes the run-time fitter too
  const rfa::RootOptimizationResult ro = rfa::optimize_roots(any_roger, t, rfa::default_roots(3, t.k.maxCoeff()));
  const rfa::RootOptimizationResult rt =
      rfa::optimize_roots(rfa::Fitter<double, rfa::Roger>(o), t, rfa::default_roots(3, t.k.maxCoeff()));
  CHECK(ro.roots_after == rt.roots_after);
  CHECK(ro.error_after == rt.error_after);
}

TEST_CASE("policies: FitSettings holds the method with its options; names come from the policies", "[policies]") {
  rfa::FitSettings s;  // docs/rfa.md, "Policies": minimum state, 4 default roots, steady match
  REQUIRE(s.method.minimum_state() != nullptr);
  CHECK(s.method.minimum_state()->options.max_iterations == 50);
  s.method.minimum_state()->options.max_iterations = 100;
  CHECK(s.method.minimum_state()->options.max_iterations == 100);
  CHECK(std::string(s.method.name()) == "minimum_state");
  s.method = rfa::Roger{};
  CHECK(s.method.minimum_state() == nullptr);
  CHECK(std::string(s.method.name()) == "roger");
  CHECK(std::string(rfa::AnyWeighting(rfa::UniformWeighting{}).name()) == "uniform");
  CHECK(std::string(rfa::AnyWeighting(rfa::NormalizationWeighting{}).name()) == "normalization");
  CHECK(std::string(rfa::AnyWeighting(rfa::PhysicalWeighting{}).name()) == "physical");
  CHECK(std::string(rfa::AnyWeighting(rfa::GivenWeighting{}).name()) == "given");
  // the concepts the Fitter checks, detected on the built-in and non-policy types
  STATIC_REQUIRE(rfa::detail::is_weighting<rfa::AnyWeighting>::value);
  STATIC_REQUIRE(!rfa::detail::is_weighting<rfa::Roger>::value);
  STATIC_REQUIRE(rfa::detail::is_fit_method<rfa::AnyMethod, double>::value);
  STATIC_REQUIRE(!rfa::detail::is_fit_method<rfa::UniformWeighting, double>::value);
  STATIC_REQUIRE(rfa::detail::is_constraint_policy<rfa::AnyConstraints>::value);
  STATIC_REQUIRE(!rfa::detail::is_constraint_policy<rfa::Roger>::value);
  STATIC_REQUIRE(rfa::detail::is_term_policy<rfa::SteadyMatch>::value);
  STATIC_REQUIRE(!rfa::detail::is_term_policy<rfa::Roger>::value);
}
