// Tests of ase/rfa/root_optimization.hpp: the envelope gradient (dual numbers)
// against central differences of the fitted error, the optimization itself,
// and the fitter run in dual numbers (derivatives of the coefficients w.r.t. roots).
#include <ase/core/dual.hpp>
#include <ase/models/synthetic.hpp>
#include <ase/rfa/root_optimization.hpp>

#include <random>

#include "rfa/rfa_fixtures.hpp"
#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
namespace rfa = ase::rfa;
namespace models = ase::models;

using ase_test::max_rel_diff;
using ase_test::perturbed;
using ase_test::table_k;
namespace test_root_optimization {
// the synthetic model of this file: 3 lag terms
inline ase::models::SyntheticModel make(ase::models::SyntheticForm form, Eigen::Index nh = 3, Eigen::Index nc = 1,
                                        Eigen::Index ng = 1, Eigen::Index nl = 2, unsigned seed = 1) {
  return ase_test::synthetic(form, nh, nc, ng, nl, seed, 3);
}
}  // namespace test_root_optimization

TEST_CASE("root optimization: envelope gradient equals central differences of the fitted error", "[roots]") {
  const ase::AeroTable t = perturbed(test_root_optimization::make(models::SyntheticForm::minimum_state).table, 0.05);
  const Eigen::VectorXd g = rfa::default_roots(3, t.k.maxCoeff());
  rfa::FitOptions o;
  o.fit_loads = false;
  rfa::MinimumStateOptions mso;
  mso.max_iterations = 400;
  mso.tolerance = 1e-15;
  o.constraints.kf = t.k(9);
  o.constraints.default_set = rfa::TermConstraint{true, rfa::ImagRule::match, 0.0, rfa::RealRule::match, t.k(9)};
  const std::vector<Eigen::MatrixXd> W = rfa::UniformWeighting{}.weights(t);
  const rfa::ConstraintGrid grid =
      rfa::resolve_constraints("test", t, rfa::TermConstraint{}, o.constraints);
  auto check_method = [&](auto method, bool roger) {
    std::vector<Eigen::Index> root_of;
    for (Eigen::Index s = 0; s < (roger ? 3 * t.nh : 3); ++s) root_of.push_back(roger ? s / t.nh : s);
    auto value = [&](const Eigen::VectorXd& r) {
      const rfa::FitResult<double> f = method.template run<double>("test", t, W, grid, r, o);
      return f.error_h * f.error_h;
    };
    const rfa::FitResult<double> f0 = method.template run<double>("test", t, W, grid, g, o);
    Eigen::VectorXd grad;
    const double f = rfa::detail::error_h2_and_gradient(t, W, grid, f0.approximation, g, root_of, grad);
    CHECK_THAT(f, WithinRel(f0.error_h * f0.error_h, 1e-10));
    for (int n = 0; n < 3; ++n) {
      const double h = 1e-5 * std::abs(g(n));
      Eigen::VectorXd gp = g, gm = g;
      gp(n) += h; gm(n) -= h;
      const double fd = (value(gp) - value(gm)) / (2 * h);
      CHECK_THAT(grad(n), WithinAbs(fd, 1e-5 * std::max(1.0, std::abs(fd))));
    }
  };
  check_method(rfa::Roger{}, true);
  check_method(rfa::MinimumState<>(mso), false);
}

TEST_CASE("root optimization: moves the roots and lowers the error", "[roots]") {
  // data from a minimum-state model with known roots; start from the default roots
  const models::SyntheticModel m = test_root_optimization::make(models::SyntheticForm::minimum_state, 3, 1, 1, 1, 4);
  const Eigen::VectorXd start = rfa::default_roots(3, m.table.k.maxCoeff());
  rfa::FitOptions o;
  rfa::MinimumStateOptions mso;
  mso.max_iterations = 100;
  const rfa::Fitter<double, rfa::MinimumState<>> fit_ms(o, rfa::MinimumState<>(mso));
  rfa::RootOptimizationOptions ro;
  ro.max_iterations = 15;
  const rfa::RootOptimizationResult r = rfa::optimize_roots(fit_ms, m.table, start, ro);
  CHECK(r.error_after < 0.5 * r.error_before);
  CHECK(r.roots_after.maxCoeff() < 0);
  CHECK(r.roots_before == start);
  CHECK(r.iterations >= 1);
  for (std::size_t i = 1; i < r.history.size(); ++i) CHECK(r.history[i] <= r.history[i - 1]);
  CHECK_THAT(r.fit.error_h, WithinRel(r.error_after, 1e-6));
  CHECK(r.fit.approximation.DL().rows() == 1);  // final fit includes the load rows
  // Roger on the same data
  const rfa::Fitter<double, rfa::Roger> fit_r(o);
  const rfa::RootOptimizationResult rr = rfa::optimize_roots(fit_r, m.table, start, ro);
  CHECK(rr.error_after < rr.error_before);
}

TEST_CASE("root optimization: bad input", "[roots][input]") {
  const models::SyntheticModel m = test_root_optimization::make(models::SyntheticForm::minimum_state);
  const rfa::Fitter<double, rfa::Roger> f;
  REQUIRE_THROWS_WITH(rfa::optimize_roots(f, m.table, Eigen::Vector2d(-0.1, 0.1)),
                      ASE_CONTAINS("ase::rfa::optimize_roots: argument 'roots' must be negative"));
  rfa::RootOptimizationOptions ro;
  ro.min_separation = 0;
  REQUIRE_THROWS_WITH(rfa::optimize_roots(f, m.table, Eigen::Vector2d(-0.1, -0.2), ro),
                      ASE_CONTAINS("argument 'min_separation' must be in (0, 1)"));
}

TEST_CASE("fitter in dual numbers: dual roots give the derivatives of the coefficients", "[fitter][dual]") {
  using D = ase::dual<double>;
  const ase::AeroTable t = perturbed(test_root_optimization::make(models::SyntheticForm::minimum_state, 2, 1, 0, 1).table, 0.05);
  const Eigen::VectorXd g = rfa::default_roots(3, t.k.maxCoeff());
  rfa::FitOptions o;
  o.constraints.default_set = rfa::TermConstraint{true, rfa::ImagRule::match, 0.0, rfa::RealRule::free, 0.0};
  Eigen::Matrix<D, Eigen::Dynamic, 1> gd(3);
  for (int n = 0; n < 3; ++n) gd(n) = D::variable(g(n), n, 3);
  SECTION("Roger") {
    const rfa::FitResult<D> rd = rfa::Fitter<D, rfa::Roger>(o).fit(t, gd);
    const rfa::FitResult<double> r0 = rfa::Fitter<double, rfa::Roger>(o).fit(t, g);
    CHECK(max_rel_diff(ase::value_of(rd.approximation.E), r0.approximation.E) < 1e-13);
    for (int n = 0; n < 3; ++n) {
      const double h = 1e-6 * std::abs(g(n));
      Eigen::VectorXd gp = g, gm = g;
      gp(n) += h; gm(n) -= h;
      const rfa::FitResult<double> rp = rfa::Fitter<double, rfa::Roger>(o).fit(t, gp);
      const rfa::FitResult<double> rm = rfa::Fitter<double, rfa::Roger>(o).fit(t, gm);
      const Eigen::MatrixXd fd = (rp.approximation.A1 - rm.approximation.A1) / (2 * h);
      for (Eigen::Index j = 0; j < fd.cols(); ++j)
        for (Eigen::Index i = 0; i < fd.rows(); ++i)
          CHECK_THAT(rd.approximation.A1(i, j).derivative(n), WithinAbs(fd(i, j), 1e-5 * std::max(1.0, std::abs(fd(i, j)))));
    }
  }
  SECTION("minimum state: dual run has the double values") {
    rfa::MinimumState<> five;
    five.options.max_iterations = 5;
    const rfa::FitResult<D> rd = rfa::Fitter<D, rfa::MinimumState<>>(o, five).fit(t, gd);
    const rfa::FitResult<double> r0 = rfa::Fitter<double, rfa::MinimumState<>>(o, five).fit(t, g);
    CHECK(max_rel_diff(ase::value_of(rd.approximation.A0), r0.approximation.A0) < 1e-12);
    CHECK_THAT(rd.error, WithinRel(r0.error, 1e-12));
    const rfa::FitResult<double> back = rd.cast<double>();
    CHECK(back.approximation.A1 == ase::value_of(rd.approximation.A1));
  }
}

