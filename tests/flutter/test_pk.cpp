// Tests of ase/flutter/pk.hpp: the k-spline of Q_hh, the p-k sweep against the
// exact k-method flutter point, and the state-space vs p-k comparison.
#include "support/catch.hpp"

#include <cmath>
#include <complex>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "ase/flutter/pk.hpp"
#include "support/models_fixture.hpp"  // strip_wing, k_method compiled once
#include "flutter/flutter_models.hpp"

using cd = std::complex<double>;
namespace fl = ase::flutter;
using ase_test::four_lags;
using ase_test::section_case;

TEST_CASE("Q_hh spline: exact on linear data, accurate on Theodorsen, linear extrapolation",
          "[flutter][pk]") {
  ase::AeroTable t;
  t.nh = 1;
  t.k = Eigen::VectorXd::LinSpaced(5, 0.0, 2.0);
  for (Eigen::Index i = 0; i < 5; ++i) t.Q.push_back(Eigen::MatrixXcd::Constant(1, 1, cd(1 + 2 * t.k(i), -t.k(i))));
  const fl::QhhSpline s(t);
  CHECK(std::abs(s.value(0.7)(0, 0) - cd(2.4, -0.7)) < 1e-14);
  ase::AeroTable t2 = t;  // quadratics are exact too (parabolic run-out)
  for (Eigen::Index i = 0; i < 5; ++i) t2.Q[size_t(i)](0, 0) = cd(t.k(i) * t.k(i), 1.0 - t.k(i) * t.k(i));
  CHECK(std::abs(fl::QhhSpline(t2).value(1.7)(0, 0) - cd(2.89, -1.89)) < 1e-13);
  CHECK(std::abs(s.derivative(1.3)(0, 0) - cd(2.0, -1.0)) < 1e-13);
  CHECK_FALSE(s.extrapolated());
  CHECK(std::abs(s.value(3.0)(0, 0) - cd(7.0, -3.0)) < 1e-13);
  CHECK(s.extrapolated());
  // Theodorsen's section on 31 points of k in [0, 1.5]
  const ase_test::Section sec;
  const ase::AeroTable th = ase_test::section_table(sec, Eigen::VectorXd::LinSpaced(31, 0.0, 1.5));
  const fl::QhhSpline q(th);
  // (C(k) has a k log k term, so the spline is poorer below k ~ 2 steps)
  double err = 0;
  for (double k = 0.1; k < 1.5; k += 0.0137)
    err = std::max(err, (q.value(k) - ase_test::section_Q(sec, cd(0, k), ase_test::theodorsen(k))).norm());
  CHECK(err < 1e-2);  // |Q| ~ 10 here: 1e-3 relative
  ase::AeroTable empty;
  REQUIRE_THROWS_WITH(fl::QhhSpline(empty), ASE_CONTAINS("argument 'k'"));
}

TEST_CASE("p-k on the exact Theodorsen table reproduces the exact flutter and divergence speeds",
          "[flutter][pk]") {
  const ase_test::Section s;
  const ase::AeroTable tab = ase_test::section_table(s, Eigen::VectorXd::LinSpaced(51, 0.0, 2.5));
  const fl::PkSweep pk = fl::pk_sweep(ase_test::section_structure(s), tab, section_case());
  REQUIRE(pk.status == ase::Status::ok);
  const Eigen::Index i = pk.first();
  REQUIRE(i >= 0);
  const ase_test::ExactFlutter ex = ase_test::exact_flutter(s, 2.18, 0.3);
  REQUIRE(ex.converged);
  CHECK(std::abs(pk.crossings[size_t(i)].speed() / ex.V - 1) < 1e-5);  // spline error only
  CHECK(std::abs(pk.crossings[size_t(i)].omega() / ex.omega - 1) < 1e-5);
  const Eigen::Index d = pk.first(fl::CrossingKind::divergence);
  REQUIRE(d >= 0);
  CHECK_THAT(pk.crossings[size_t(d)].speed(), ase_test::WithinRel(2 * std::sqrt(2.0), 1e-8));
  CHECK_FALSE(pk.extrapolated);
}

TEST_CASE("state-space vs p-k: equal on the fitted table, the fit error on the exact table",
          "[flutter][pk]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  auto sys = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  const fl::FlutterSweep ss = fl::flutter_sweep(sys, section_case());
  const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(31, 0.0, 1.5);
  // p-k on the tabulated rational approximation: the same model in the frequency domain
  const fl::PkSweep pk_fit = fl::pk_sweep(ase_test::section_structure(s), ase_test::section_table(s, k, &f), section_case());
  const fl::FlutterComparison same = fl::compare_flutter(ss, pk_fit);
  REQUIRE(same.status == ase::Status::ok);
  CHECK(std::abs(same.relative_difference) < 1e-5);
  CHECK(std::abs(same.frequency_relative_difference) < 1e-5);
  // p-k on the exact table: the difference is the rational-approximation error
  const fl::PkSweep pk = fl::pk_sweep(ase_test::section_structure(s), ase_test::section_table(s, k), section_case());
  const fl::FlutterComparison cmp = fl::compare_flutter(ss, pk);
  REQUIRE(cmp.status == ase::Status::ok);
  CHECK(std::abs(cmp.relative_difference) < 2e-3);
  CHECK(std::abs(cmp.relative_difference) > 1e-5);  // the fit is not exact: the check sees it
  CHECK_THAT(cmp.velocity_difference, ase_test::WithinAbs(cmp.velocity_state_space - cmp.velocity_pk, 1e-15));
  // no flutter in one of them -> no_crossing
  fl::SweepCase low = section_case(2);
  low.velocities = Eigen::VectorXd::LinSpaced(3, 0.5, 1.5);
  const fl::PkSweep none = fl::pk_sweep(ase_test::section_structure(s), ase_test::section_table(s, k), low);
  CHECK(none.status == ase::Status::no_crossing);
  CHECK(fl::compare_flutter(ss, none).status == ase::Status::no_crossing);
}

TEST_CASE("p-k rejects inconsistent input", "[flutter][pk]") {
  const ase_test::Section s;
  const ase::AeroTable tab = ase_test::section_table(s, Eigen::VectorXd::LinSpaced(5, 0.0, 1.5));
  auto st = ase_test::section_structure(s);
  fl::SweepCase c = section_case(2);
  c.semichord = 2.0;
  REQUIRE_THROWS_WITH(fl::pk_sweep(st, tab, c), ASE_CONTAINS("semichord"));
  ase::AeroTable t3 = tab;
  t3.nh = 1;
  t3.Q.clear();
  for (Eigen::Index i = 0; i < 5; ++i) t3.Q.push_back(Eigen::MatrixXcd::Zero(1, 1));
  REQUIRE_THROWS_WITH(fl::pk_sweep(st, t3, section_case(2)), ASE_CONTAINS("argument 'table' must have nh = 2"));
  st.Mhh.setZero();
  REQUIRE_THROWS_WITH(fl::pk_sweep(st, tab, section_case(2)), ASE_CONTAINS("structure.Mhh"));
}

namespace test_pk {
// Every field of two p-k sweeps equal bit for bit.
void require_identical(const fl::PkSweep& a, const fl::PkSweep& b) {
  REQUIRE(a.status == b.status);
  CHECK(a.message == b.message);
  CHECK(a.extrapolated == b.extrapolated);
  REQUIRE(a.roots.cols() == b.roots.cols());
  REQUIRE(a.roots.rows() == b.roots.rows());
  CHECK((a.roots.array() == b.roots.array()).all());
  CHECK((a.k.array() == b.k.array()).all());
  CHECK((a.damping.array() == b.damping.array()).all());
  REQUIRE(a.crossings.size() == b.crossings.size());
  for (size_t i = 0; i < a.crossings.size(); ++i) {
    const fl::Crossing &x = a.crossings[i], &y = b.crossings[i];
    CHECK(x.kind == y.kind);
    CHECK(x.onset == y.onset);
    CHECK(x.branch == y.branch);
    CHECK(x.point == y.point);
    CHECK(x.velocity == y.velocity);
    CHECK(x.frequency == y.frequency);
    CHECK(x.refine_status == y.refine_status);
    CHECK(x.velocity_refined == y.velocity_refined);
    CHECK(x.frequency_refined == y.frequency_refined);
  }
}
}  // namespace test_pk

TEST_CASE("p-k threads 1, 2, 3 and several cases at once: identical bit for bit", "[flutter][pk][threads]") {
  const ase_test::Section s;
  const ase::AeroTable tab = ase_test::section_table(s, Eigen::VectorXd::LinSpaced(51, 0.0, 2.5));
  const auto st = ase_test::section_structure(s);
  const fl::PkSweep ref = fl::pk_sweep(st, tab, section_case());
  REQUIRE(ref.status == ase::Status::ok);
  REQUIRE(ref.first() >= 0);  // flutter and divergence, refined (exact values: test above)
  REQUIRE(ref.first(fl::CrossingKind::divergence) >= 0);
  for (const fl::Crossing& c : ref.crossings) CHECK(c.refine_status == ase::Status::ok);
  for (int t : {2, 3}) {
    fl::PkOptions o;
    o.threads = t;
    test_pk::require_identical(ref, fl::pk_sweep(st, tab, section_case(), o));
  }
  std::vector<fl::SweepCase> cases;
  for (double rho : {1.0, 0.9, 1.1}) {
    cases.push_back(section_case(6));
    cases.back().density = rho;
  }
  for (int t : {1, 2, 4}) {
    fl::PkOptions o;
    o.threads = t;
    const std::vector<fl::PkSweep> all = fl::pk_sweeps(st, tab, cases, o);
    REQUIRE(all.size() == cases.size());
    for (size_t i = 0; i < cases.size(); ++i) test_pk::require_identical(fl::pk_sweep(st, tab, cases[i]), all[i]);
  }
  fl::PkOptions bad;
  bad.threads = 0;
  REQUIRE_THROWS_WITH(fl::pk_sweep(st, tab, section_case(2), bad), ASE_CONTAINS("options.threads"));
  REQUIRE_THROWS_WITH(fl::pk_sweeps(st, tab, cases, bad), ASE_CONTAINS("options.threads"));
}

// ---- the chapter 2-4 pipeline: models (ch. 2) -> minimum-state fit (ch. 3) -> plant (ch. 4)
#if __has_include("ase/rfa/fitter.hpp") && __has_include("ase/models/typical_section.hpp") && \
    __has_include("ase/models/flutter_reference.hpp") && __has_include("ase/statespace/plant.hpp")
#include "ase/flutter/k_method.hpp"
#include "ase/models/strip_wing.hpp"
#include "ase/models/typical_section.hpp"
#include "support/rfa_fit.hpp"
#include "ase/statespace/plant.hpp"

TEST_CASE("pipeline: typical section, MS fit with 4 aero states, plant -> flutter within 0.2 % of exact",
          "[flutter][pk][pipeline]") {
  const ase::models::TypicalSectionParams p;  // Hodges-Pierce: a=-0.2 x_a=0.1 mu=20 r2=0.24 w=0.4
  const ase::models::ModelData model = ase::models::typical_section(p, Eigen::VectorXd::LinSpaced(41, 0.0, 2.0));
  const auto ref = ase::flutter::k_method(model);  // exact k-method, chapter 2
  REQUIRE(ref.status == ase::Status::ok);
  Eigen::VectorXd roots(4);
  roots << -0.04, -0.15, -0.45, -1.3;
  const auto fit = ase_test::fit_minimum_state(model.table, roots);
  REQUIRE(fit.status == ase::Status::ok);
  REQUIRE(fit.aero_states() <= 4);
  auto sys = [&](const ase::FlightCondition& fc) {
    return Eigen::MatrixXd(ase::aeroelastic_plant(model.structure, fit.approximation, fc).ss.A);
  };
  fl::SweepCase c;
  c.velocities = Eigen::VectorXd::LinSpaced(6, 0.5, 3.0) * model.reference_speed;
  c.n_dev = 10;
  c.density = model.density;
  c.semichord = model.semichord;
  const fl::FlutterSweep ss = fl::flutter_sweep(sys, c);
  const fl::PkSweep pk = fl::pk_sweep(model.structure, model.table, c);
  const fl::FlutterComparison cmp = fl::compare_flutter(ss, pk);
  REQUIRE(cmp.status == ase::Status::ok);
  INFO("state-space " << cmp.velocity_state_space << ", p-k " << cmp.velocity_pk << ", exact " << ref.speed);
  CHECK(std::abs(cmp.velocity_state_space / ref.speed - 1) < 2e-3);
  CHECK(std::abs(cmp.frequency_state_space / ref.frequency - 1) < 2e-3);
  CHECK(std::abs(cmp.velocity_pk / ref.speed - 1) < 1e-5);
  CHECK(std::abs(cmp.relative_difference) < 2e-3);
}
TEST_CASE("pipeline: strip-theory Goland wing, state space vs its own p-k within what the fit explains",
          "[flutter][pk][pipeline]") {
  // 8 normal modes (4 bending, 4 torsion), 40 strips, Theodorsen strips; a
  // minimum-state fit with 6 lags. The state-space flutter speed must equal p-k on
  // the table the fit itself reproduces (same model, other method), so the whole
  // difference to p-k on the exact table is the rational approximation's error.
  const ase::models::StripWingParams p;
  const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(31, 0.0, 1.5);
  const ase::models::ModelData m = ase::models::strip_wing(p, k);
  ase::rfa::MinimumStateOptions mso;  // the minimum-state method's options
  mso.tolerance = 1e-5;  // the D-E iteration creeps (relative change 2e-5 after 50 iterations)
  mso.max_iterations = 200;
  const auto fit = ase_test::fit_minimum_state(m.table, 6, {}, mso);  // = Fitter<double>(lag_count 6).fit
  REQUIRE(fit.status == ase::Status::ok);
  ase::AeroTable fitted = m.table;
  for (Eigen::Index i = 0; i < k.size(); ++i)
    fitted.Q[size_t(i)] = fit.evaluate(std::complex<double>(0.0, k(i)));
  fl::SweepCase c;
  c.velocities = Eigen::VectorXd::LinSpaced(8, 60.0, 200.0);
  c.n_dev = 8;
  c.density = p.density;
  c.semichord = m.semichord;
  auto sys = [&](const ase::FlightCondition& fc) {
    return Eigen::MatrixXd(ase::aeroelastic_plant(m.structure, fit.approximation, fc).ss.A);
  };
  const fl::FlutterSweep ss = fl::flutter_sweep(sys, c);
  const fl::PkSweep pk_fit = fl::pk_sweep(m.structure, fitted, c);
  const fl::PkSweep pk = fl::pk_sweep(m.structure, m.table, c);
  const fl::FlutterComparison same = fl::compare_flutter(ss, pk_fit);
  const fl::FlutterComparison cmp = fl::compare_flutter(ss, pk);
  REQUIRE(same.status == ase::Status::ok);
  REQUIRE(cmp.status == ase::Status::ok);
  ase::flutter::KMethodOptions o;
  o.k_min = 0.05;
  o.k_max = 1.5;
  o.n_k = 150;
  const auto ref = ase::flutter::k_method(m, o);  // k-method on the exact strip Q(ik)
  REQUIRE(ref.status == ase::Status::ok);
  std::cout << "[flutter] strip wing: state space " << cmp.velocity_state_space << " m/s, p-k on the fitted table "
            << same.velocity_pk << ", p-k on the exact table " << cmp.velocity_pk << ", k-method " << ref.speed
            << "; fit error " << fit.relative_error << ", state space vs exact p-k " << 100 * cmp.relative_difference
            << " %\n";
  // measured: 2.4e-7, 8e-8, 4e-7 and -0.88 % (fit error 3.7 %)
  CHECK(std::abs(same.relative_difference) < 1e-5);           // same model, two methods
  CHECK(std::abs(same.frequency_relative_difference) < 1e-5);
  CHECK(std::abs(cmp.velocity_pk / ref.speed - 1) < 1e-5);    // p-k = exact frequency domain
  CHECK(std::abs(cmp.relative_difference) > 1e-4);            // the fit is not exact: the check sees it
  CHECK(std::abs(cmp.relative_difference) < 2e-2);            // the fit's share
}
TEST_CASE("p-k with rigid-body modes: free-free strip wing, body-freedom flutter vs the k-method",
          "[flutter][pk][pipeline]") {
  // Rigid plunge and pitch (fuselage mass ahead of the aerodynamic centre), 3 + 3
  // elastic shapes, 2 uncoupled modes; Q at 15 k from 0.001 to 10 (no k = 0).
  const ase::models::ModelData m = ase::models::free_free_strip_wing();
  ase::flutter::KMethodOptions o;
  o.k_min = 0.02;
  o.k_max = 2.0;
  const auto ref = ase::flutter::k_method(m, o);  // k-method on the exact strip Q(ik)
  REQUIRE(ref.status == ase::Status::ok);
  fl::SweepCase c;
  c.velocities = Eigen::VectorXd::LinSpaced(13, 20.0, 260.0);
  c.n_dev = 6;
  c.density = m.density;
  c.semichord = m.semichord;
  const fl::PkSweep pk = fl::pk_sweep(m.structure, m.table, c);
  INFO("p-k status " << ase::to_string(pk.status) << ": " << pk.message << "; k-method " << ref.speed << " m/s, "
                     << ref.frequency << " rad/s");
  const Eigen::Index j = pk.first();
  REQUIRE(j >= 0);
  const fl::Crossing& f = pk.crossings[std::size_t(j)];
  // measured: 165.79 m/s, 42.56 rad/s (k-method 165.77): spline interpolation in k only
  CHECK(std::abs(f.speed() / ref.speed - 1) < 1e-3);
  CHECK(std::abs(f.omega() / ref.frequency - 1) < 5e-3);
  // Known limit: the short-period root does not settle at some low velocities; the
  // status says so, naming the mode, its start root, the velocity and the reason.
  if (pk.status != ase::Status::ok) {
    CHECK(pk.status == ase::Status::not_converged);
    CHECK_THAT(pk.message, Catch::Matchers::Contains("p-k iteration of mode "));
    CHECK_THAT(pk.message, Catch::Matchers::Contains("(in-vacuo root "));
    CHECK_THAT(pk.message, Catch::Matchers::Contains("did not converge at V = "));
    CHECK_THAT(pk.message, Catch::Matchers::Contains("the reduced frequency still changes after max_iterations") ||
                               Catch::Matchers::Contains("it shares its root with another mode"));
    CHECK_THAT(pk.message, Catch::Matchers::Contains("last root s = "));
  }
  // threads: the modes of each velocity in parallel, the rigid-body separation serial
  fl::PkOptions o3;
  o3.threads = 3;
  test_pk::require_identical(pk, fl::pk_sweep(m.structure, m.table, c, o3));
}
#endif
