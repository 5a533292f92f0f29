// Tests of ase/flutter/pk.hpp: the k-spline of Q_hh, the p-k sweep against the
// exact k-method flutter point, and the state-space vs p-k comparison.
#include "support/catch.hpp"

#include <cmath>
#include <complex>
#include <iostream>
#include <string>
#include <utility>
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
  CHECK_FALSE(pk.any_extrapolated());
  CHECK(pk.warnings.empty());
  CHECK(pk.converged.all());
}

TEST_CASE("p-k: modes unstable at the first velocity (initial_instability), stable ones not",
          "[flutter][pk]") {
  const ase_test::Section s;
  const ase::AeroTable tab = ase_test::section_table(s, Eigen::VectorXd::LinSpaced(51, 0.0, 2.5));
  const auto st = ase_test::section_structure(s);
  const fl::PkSweep full = fl::pk_sweep(st, tab, section_case());
  REQUIRE(full.status == ase::Status::ok);
  const Eigen::Index i = full.first();
  REQUIRE(i >= 0);
  const fl::Crossing& onset = full.crossings[size_t(i)];
  // the whole sweep starts stable: nothing unstable at its first velocity
  CHECK_FALSE(fl::initial_instability(full).unstable);
  // a sweep that starts past the flutter onset (and below divergence, 2 sqrt 2): the
  // fluttering mode is unstable at its first velocity and the crossings have no onset of it
  // (a sweep point of the full sweep, so that the two sweeps' roots there can be compared)
  Eigen::Index c0 = 0;
  while (full.conditions[size_t(c0)].velocity < 1.03 * onset.speed()) ++c0;
  const double v0 = full.conditions[size_t(c0)].velocity;
  REQUIRE(v0 < 2.6);
  fl::SweepCase late = section_case();
  late.velocities = Eigen::Vector2d(v0, 2.6);
  const fl::PkSweep pk = fl::pk_sweep(st, tab, late);
  const fl::InitialInstability u = fl::initial_instability(pk);
  REQUIRE(u.unstable);
  CHECK(u.velocity == v0);
  REQUIRE(u.branches.size() == 1);
  CHECK(u.roots[0] == pk.roots(u.branches[0], 0));
  CHECK(u.roots[0].real() > 0);
  CHECK(u.to_end);
  CHECK(u.stable_from[0] == 0.0);
  // the same root as the full sweep's fluttering mode there (the modes' numbering may differ:
  // each sweep starts its modes at their in-vacuo roots)
  INFO("late sweep " << u.roots[0] << ", full sweep " << full.roots(onset.branch, c0));
  CHECK(std::abs(u.roots[0] - full.roots(onset.branch, c0)) < 1e-8 * std::abs(u.roots[0]));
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
  CHECK(a.warnings == b.warnings);
  CHECK(a.newton_roots == b.newton_roots);
  CHECK(a.eigen_roots == b.eigen_roots);
  REQUIRE(a.extrapolated.rows() == b.extrapolated.rows());
  REQUIRE(a.extrapolated.cols() == b.extrapolated.cols());
  CHECK((a.extrapolated == b.extrapolated).all());
  CHECK((a.converged == b.converged).all());
  REQUIRE(a.roots.cols() == b.roots.cols());
  REQUIRE(a.roots.rows() == b.roots.rows());
  CHECK((a.roots.array() == b.roots.array()).all());
  CHECK((a.k.array() == b.k.array()).all());
  CHECK((a.damping.array() == b.damping.array()).all());
  // the second real roots, NaN where there is none
  REQUIRE(a.second_roots.rows() == b.second_roots.rows());
  REQUIRE(a.second_roots.cols() == b.second_roots.cols());
  CHECK((a.second_roots.array() == b.second_roots.array() ||
         (a.second_roots.array().isNaN() && b.second_roots.array().isNaN()))
            .all());
  CHECK(a.second_newton == b.second_newton);
  CHECK(a.second_solutions == b.second_solutions);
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
  REQUIRE(ref.second_roots.array().isFinite().any());  // the divergent pair's second real root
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
  // progress: one call per velocity, monotone, ending at the total (all cases for pk_sweeps)
  const auto monotone_to = [](const std::vector<std::pair<long, long>>& calls, long total) {
    REQUIRE(calls.size() == size_t(total));
    for (size_t i = 0; i < calls.size(); ++i) {
      CHECK(calls[i].first == long(i) + 1);
      CHECK(calls[i].second == total);
    }
  };
  for (int t : {1, 2}) {
    std::vector<std::pair<long, long>> calls;
    fl::PkOptions o;
    o.threads = t;
    o.on_progress = [&](long done, long total) { calls.emplace_back(done, total); };
    test_pk::require_identical(ref, fl::pk_sweep(st, tab, section_case(), o));
    monotone_to(calls, long(ref.conditions.size()));
    calls.clear();
    const std::vector<fl::PkSweep> all = fl::pk_sweeps(st, tab, cases, o);
    long total = 0;
    for (const fl::PkSweep& x : all) total += long(x.conditions.size());
    monotone_to(calls, total);
  }
  fl::PkOptions bad;
  bad.threads = 0;
  REQUIRE_THROWS_WITH(fl::pk_sweep(st, tab, section_case(2), bad), ASE_CONTAINS("options.threads"));
  REQUIRE_THROWS_WITH(fl::pk_sweeps(st, tab, cases, bad), ASE_CONTAINS("options.threads"));
}

// ---- the chapter 2-4 pipeline: models (ch. 2) -> minimum-state fit (ch. 3) -> plant (ch. 4)
#if __has_include("ase/rfa/fitter.hpp") && __has_include("ase/models/typical_section.hpp") && \
    __has_include("ase/flutter/k_method.hpp") && __has_include("ase/statespace/plant.hpp")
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
    return Eigen::MatrixXd(ase::statespace::aeroelastic_plant(model.structure, fit.approximation, fc).ss.A);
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
  // the iteration creeps: its estimated remaining decrease is above 1e-5 of the error after
  // 200 iterations, so it reports not_converged; the comparison uses the fit as it is
  REQUIRE((fit.status == ase::Status::ok || fit.status == ase::Status::not_converged));
  ase::AeroTable fitted = m.table;
  for (Eigen::Index i = 0; i < k.size(); ++i)
    fitted.Q[size_t(i)] = fit.evaluate(std::complex<double>(0.0, k(i)));
  fl::SweepCase c;
  c.velocities = Eigen::VectorXd::LinSpaced(8, 60.0, 200.0);
  c.n_dev = 8;
  c.density = p.density;
  c.semichord = m.semichord;
  auto sys = [&](const ase::FlightCondition& fc) {
    return Eigen::MatrixXd(ase::statespace::aeroelastic_plant(m.structure, fit.approximation, fc).ss.A);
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
  // Newton (the default) converges every root, the short period included; the eigen
  // reference iteration does not settle for the short period at 33 m/s (its fixed point
  // oscillates): then the status says so, naming the mode, its start root and the velocity
  CHECK(pk.status == ase::Status::ok);
  CHECK(pk.converged.all());
  fl::PkOptions oe;
  oe.solver = fl::PkSolver::eigen;
  const fl::PkSweep pe = fl::pk_sweep(m.structure, m.table, c, oe);
  if (pe.status != ase::Status::ok) {
    CHECK(pe.status == ase::Status::not_converged);
    CHECK_THAT(pe.message, Catch::Matchers::Contains("p-k iteration of mode "));
    CHECK_THAT(pe.message, Catch::Matchers::Contains("(in-vacuo root "));
    CHECK_THAT(pe.message, Catch::Matchers::Contains("did not converge at V = "));
    CHECK_THAT(pe.message, Catch::Matchers::Contains("last root s = "));
  }
  // threads: the modes of each velocity in parallel, the rigid-body separation serial
  fl::PkOptions o3;
  o3.threads = 3;
  test_pk::require_identical(pk, fl::pk_sweep(m.structure, m.table, c, o3));
}
#endif

// ---- Newton p-k (PkSolver::newton) against the eigen reference; classification; rigid bodies
#include "flutter/pk_models.hpp"
#include <fstream>
#if __has_include("ase/io/op4_reader.hpp")
#include "ase/io/op4_reader.hpp"
#include "support/bah_wing.hpp"
#endif

namespace test_pk {
// The residual sigma_min(F(s)) / sigma_max(F(s)) of the p-k matrix at a root.
double pk_residual(const ase::modal::GeneralizedMatrices<double>& st, const ase::AeroTable& t, double V,
                   double rho, cd s) {
  const fl::QhhSpline Q(t);
  const double q = 0.5 * rho * V * V, b = t.semichord, k = std::abs(s.imag()) * b / V;
  const Eigen::MatrixXcd Qk = Q.value(k);
  const Eigen::MatrixXd G = k > 1e-8 ? Eigen::MatrixXd(Qk.imag() / k) : Eigen::MatrixXd(Q.derivative(0.0).imag());
  Eigen::MatrixXcd F = st.Mhh.cast<cd>() * (s * s) + (st.Bhh + (q * b / V) * G).cast<cd>() * s;
  F.real() += st.Khh + q * Qk.real();
  const Eigen::JacobiSVD<Eigen::MatrixXcd> sv(F);
  return sv.singularValues()(F.rows() - 1) / sv.singularValues()(0);
}
// Newton and eigen p-k: every root equal to 1e-8 relative to |s| (floor 1e-8 V/b), or,
// where the reference eigen-solution is less accurate (a near-double real root: its
// error is ~sqrt(eps)), Newton's root has the smaller residual and agrees to 1e-5;
// crossings equal. Returns the largest relative difference.
template <class St>
double same_as_reference(const St& st, const ase::AeroTable& t, const fl::SweepCase& c, int threads = 1) {
  fl::PkOptions on, oe;
  on.threads = threads;
  oe.solver = fl::PkSolver::eigen;
  const fl::PkSweep a = fl::pk_sweep(st, t, c, on), e = fl::pk_sweep(st, t, c, oe);
  REQUIRE(a.roots.cols() == e.roots.cols());
  CHECK(a.newton_roots > 0);
  double worst = 0;
  ase::modal::GeneralizedMatrices<double> g;
  g.Mhh = st.Mhh;
  g.Khh = st.Khh;
  g.Bhh = st.Bhh;
  for (Eigen::Index p = 0; p < a.roots.cols(); ++p)
    for (Eigen::Index j = 0; j < a.roots.rows(); ++j) {
      if (!e.converged(j, p)) continue;  // the reference did not settle: nothing to compare
      const double V = a.conditions[size_t(p)].velocity;
      const double scale = std::max(std::abs(e.roots(j, p)), 1e-8 * V / t.semichord);
      const double d = std::abs(a.roots(j, p) - e.roots(j, p)) / scale;
      worst = std::max(worst, d);
      if (d <= 1e-8) continue;
      INFO("mode " << j << " V " << V << ": newton " << a.roots(j, p) << " eigen " << e.roots(j, p));
      CHECK(d < 1e-5);
      const double rho = a.conditions[size_t(p)].density;
      CHECK(pk_residual(g, t, V, rho, a.roots(j, p)) < pk_residual(g, t, V, rho, e.roots(j, p)));
    }
  REQUIRE(a.crossings.size() == e.crossings.size());
  for (size_t i = 0; i < a.crossings.size(); ++i) {
    CHECK(a.crossings[i].kind == e.crossings[i].kind);
    CHECK(a.crossings[i].branch == e.crossings[i].branch);
    CHECK_THAT(a.crossings[i].speed(), ase_test::WithinRel(e.crossings[i].speed(), 1e-8));
    CHECK(std::abs(a.crossings[i].omega() - e.crossings[i].omega()) <= 1e-8 * std::max(1.0, e.crossings[i].omega()));
  }
  return worst;
}
}  // namespace test_pk

TEST_CASE("p-k Newton = the eigen reference: typical sections, free plunge, random 20 modes, threads",
          "[flutter][pk][newton]") {
  const ase_test::Section s;
  const ase::AeroTable tab = ase_test::section_table(s, Eigen::VectorXd::LinSpaced(51, 0.0, 2.5));
  CHECK(test_pk::same_as_reference(ase_test::section_structure(s), tab, section_case()) < 1e-10);
  // random exact rational model, 20 modes, 8 velocities
  const ase_test::RationalPkModel r = ase_test::rational_pk_model(20, 11u, {50.0});
  fl::SweepCase c;
  c.velocities.resize(2);
  c.velocities << 2.0, 16.0;
  c.n_dev = 7;
  c.density = 1.0;
  c.semichord = 1.0;
  const double d = test_pk::same_as_reference(r.structure, r.table, c, 2);
  std::cout << "[flutter] p-k Newton vs eigen, 20 random modes: largest root difference " << d << "\n";
  CHECK(d < 1e-8);
  fl::PkOptions o1, o3;
  o3.threads = 3;
  test_pk::require_identical(fl::pk_sweep(r.structure, r.table, c, o1), fl::pk_sweep(r.structure, r.table, c, o3));
}

TEST_CASE("p-k Newton = the eigen reference: random 48 modes, doubtful roots from shared eigen-solutions",
          "[flutter][pk][newton]") {
  // a dense spectrum (48 in-vacuo frequencies from 1 to 20) on a coarse sweep: roots come
  // near each other, so some are doubtful and take the shared eigen-solutions
  const ase_test::RationalPkModel r = ase_test::rational_pk_model(48, 5u, {50.0, 120.0});
  fl::SweepCase c;
  c.velocities.resize(2);
  c.velocities << 1.0, 16.0;
  c.n_dev = 11;
  c.density = 1.0;
  c.semichord = 1.0;
  const double d = test_pk::same_as_reference(r.structure, r.table, c, 2);
  std::cout << "[flutter] p-k Newton vs eigen, 48 random modes: largest root difference " << d << "\n";
  CHECK(d < 1e-8);
  const fl::PkSweep a = fl::pk_sweep(r.structure, r.table, c);
  std::cout << "[flutter] p-k 48 random modes: " << a.newton_roots << " roots by Newton, " << a.doubtful_roots
            << " doubtful (" << a.eigen_solutions << " shared eigen-solutions), " << a.eigen_roots
            << " by the eigen iteration\n";
  std::cout << "[flutter] p-k 48 random modes, doubtful after the prediction / the previous root / the shared "
               "eigenvalue (not converged, moved far, switching, claimed twice): "
            << a.doubt_prediction.not_converged << " " << a.doubt_prediction.moved_far << " "
            << a.doubt_prediction.switching << " " << a.doubt_prediction.claimed_twice << " / "
            << a.doubt_previous.not_converged << " " << a.doubt_previous.moved_far << " " << a.doubt_previous.switching
            << " " << a.doubt_previous.claimed_twice << " / " << a.doubt_shared.not_converged << " "
            << a.doubt_shared.moved_far << " " << a.doubt_shared.switching << " " << a.doubt_shared.claimed_twice
            << "; separations " << a.separate_solutions << " (" << a.separate_iterations << " by the eigen iteration)\n";
  CHECK(a.doubtful_roots > 0);
  // every doubtful root was doubtful after both Newton starts, for one counted reason
  CHECK(a.doubt_previous.total() == a.doubtful_roots);
  CHECK(a.doubt_prediction.total() >= a.doubtful_roots);
  CHECK(a.doubt_shared.total() <= a.doubtful_roots);
  CHECK(a.eigen_solutions <= a.doubtful_roots);
  // the eigen iteration solves the 48 start roots and the doubtful roots the shared
  // eigen-solutions did not settle: fewer than all of them
  CHECK(a.eigen_roots < 48 + a.doubtful_roots);
}

TEST_CASE("p-k: a real root through zero is divergence, at the exact speed det(K + q Q(0)) = 0",
          "[flutter][pk][newton]") {
  // 8 modes; q = 50 and 120 (V = 10, sqrt(240)). At V = 10 the root of mode 1 is complex
  // (frequency 1.7) at the sweep point before and real (+1.36) at the one after: the
  // root at the crossing decides (the old rule, both ends real, called it flutter).
  const ase_test::RationalPkModel r = ase_test::rational_pk_model(8, 7u, {50.0, 120.0});
  fl::SweepCase c;
  c.velocities.resize(2);
  c.velocities << 1.0, 20.0;
  c.n_dev = 56;
  c.density = 1.0;
  c.semichord = 1.0;
  for (fl::PkSolver solver : {fl::PkSolver::newton, fl::PkSolver::eigen}) {
    fl::PkOptions o;
    o.solver = solver;
    const fl::PkSweep pk = fl::pk_sweep(r.structure, r.table, c, o);
    REQUIRE(pk.status == ase::Status::ok);
    CHECK(pk.converged.all());
    std::vector<double> div;
    for (const fl::Crossing& x : pk.crossings) {
      CHECK(x.refine_status == ase::Status::ok);
      if (x.kind == fl::CrossingKind::divergence && x.onset) {
        div.push_back(x.speed());
        CHECK(x.omega() == 0.0);
      }
    }
    CHECK(pk.first(fl::CrossingKind::flutter) < 0);  // nothing here flutters
    REQUIRE(div.size() == 2);
    CHECK_THAT(div[0], ase_test::WithinRel(10.0, 1e-10));
    CHECK_THAT(div[1], ase_test::WithinRel(std::sqrt(240.0), 1e-10));
    // the modes above k_max = 2 at low speed: extrapolated, a warning, status ok
    CHECK(pk.extrapolated(7, 0));
    CHECK_FALSE(pk.extrapolated(0, 0));
    REQUIRE_FALSE(pk.warnings.empty());
    CHECK_THAT(pk.warnings.back(), Catch::Matchers::Contains("mode 7: k up to"));
    CHECK_THAT(pk.warnings.back(), Catch::Matchers::Contains("beyond the table (k from 0 to 2)"));
    CHECK(pk.any_extrapolated());
  }
}

#if __has_include("ase/models/strip_wing.hpp") && __has_include("ase/models/typical_section.hpp")
TEST_CASE("p-k rigid-body modes: every mode its own root (free-free wing, free-plunge section)",
          "[flutter][pk][newton][pipeline]") {
  // free plunge: omega_h = 0, the plunge root s = 0 stays a root at every speed
  ase::models::TypicalSectionParams p;
  p.omega_ratio = 0.0;
  const ase::models::ModelData fp = ase::models::typical_section(p, Eigen::VectorXd::LinSpaced(41, 0.0, 2.0));
  fl::SweepCase c;
  c.velocities = Eigen::VectorXd::LinSpaced(6, 0.5, 3.0) * fp.reference_speed;
  c.n_dev = 10;
  c.density = fp.density;
  c.semichord = fp.semichord;
  CHECK(test_pk::same_as_reference(fp.structure, fp.table, c) < 1e-10);
  const fl::PkSweep a = fl::pk_sweep(fp.structure, fp.table, c);
  REQUIRE(a.status == ase::Status::ok);
  CHECK(a.converged.all());
  CHECK(a.first() >= 0);  // the pitch-plunge flutter of the free section
  // free-free strip wing: two rigid-body modes (one start at s = 0 each), short period
  const ase::models::ModelData m = ase::models::free_free_strip_wing();
  fl::SweepCase cw;
  cw.velocities = Eigen::VectorXd::LinSpaced(13, 20.0, 260.0);
  cw.n_dev = 2;
  cw.density = m.density;
  cw.semichord = m.semichord;
  const double d = test_pk::same_as_reference(m.structure, m.table, cw);
  std::cout << "[flutter] p-k Newton vs eigen, free-free strip wing: largest root difference " << d << "\n";
  const fl::PkSweep w = fl::pk_sweep(m.structure, m.table, cw);
  REQUIRE(w.status == ase::Status::ok);
  CHECK(w.converged.all());
  for (Eigen::Index pt = 0; pt < w.roots.cols(); ++pt)
    for (Eigen::Index i = 0; i < w.roots.rows(); ++i)
      for (Eigen::Index j = i + 1; j < w.roots.rows(); ++j)
        CHECK(std::abs(w.roots(i, pt) - w.roots(j, pt)) > 1e-6 * std::max(std::abs(w.roots(i, pt)), 1e-3));
  // the short period (mode 1): a stable oscillatory root at low speed
  CHECK(w.roots(1, 0).imag() > 0);
  CHECK(w.roots(1, 0).real() < 0);
}

#endif

TEST_CASE("p-k Newton = the eigen reference on the BAH wing (NASTRAN HA145B)", "[flutter][pk][newton][data]") {
#if __has_include("ase/io/op4_reader.hpp")
  ase_test::BahWing bah;
  if (!bah.load()) {
    WARN("skipped: " << bah.path << " not found");
    return;
  }
  const ase::modal::GeneralizedMatrices<double>& s = bah.structure;
  const ase::AeroTable& t = bah.table;
  fl::SweepCase sw = bah.sweep;
  sw.n_dev = 4;
  const double d = test_pk::same_as_reference(s, t, sw);
  std::cout << "[flutter] p-k Newton vs eigen, BAH wing: largest root difference " << d << "\n";
  const fl::PkSweep pk = fl::pk_sweep(s, t, sw);
  const Eigen::Index i = pk.first();
  REQUIRE(i >= 0);
  CHECK_THAT(pk.crossings[size_t(i)].speed(), ase_test::WithinRel(12882.6, 1e-4));  // NASTRAN's PK on the BAH wing
#endif
}
