// Tests of ase/analysis/validated_flutter.hpp: the state-space flutter answer
// checked against p-k on the same table and against exact references, on
// typical sections (exact k-method), a free-free strip wing with rigid-body and
// aerodynamically uncoupled modes (NASTRAN-like table, k = 0.001..10), and the
// real BAH wing of the NASTRAN aeroelastic handbook (OP4, skipped when absent).
#include <ase/analysis/validated_flutter.hpp>
#include <ase/analysis/pipeline.hpp>
#include <ase/io/model.hpp>
#include <ase/io/op4_reader.hpp>
#include <ase/flutter/k_method.hpp>
#include <ase/models/strip_wing.hpp>
#include <ase/models/typical_section.hpp>
#include <ase/models/rational_model.hpp>
#include <ase/models/theodorsen_laplace.hpp>
#include <ase/statespace/plant.hpp>
#include "support/bah_wing.hpp"
#include "support/models_fixture.hpp"  // strip_wing, k_method compiled once

#include <algorithm>
#include <fstream>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
namespace an = ase::analysis;
namespace fl = ase::flutter;
using ase::Status;

namespace test_validated_flutter {

ase::flutter::SweepCase sweep_of(const ase::models::ModelData& m, double v0, double v1, int n, int n_dev) {
  ase::flutter::SweepCase s;
  s.velocities = Eigen::VectorXd::LinSpaced(n, v0, v1);
  s.n_dev = n_dev;
  s.density = m.density;
  s.semichord = m.semichord;
  return s;
}

/// Reduced frequencies 0..k_max, quadratically spaced (dense at low k).
Eigen::VectorXd quadratic_k(int n, double kmax) {
  Eigen::VectorXd k(n);
  for (int l = 0; l < n; ++l) k(l) = kmax * double(l * l) / double((n - 1) * (n - 1));
  return k;
}

/// The free-free strip wing: rigid plunge and pitch (fuselage mass ahead of the
/// aerodynamic centre), 3 + 3 elastic shapes, 2 modes without aerodynamic coupling;
/// Q at 15 k from 0.001 to 10, no k = 0, as a NASTRAN SOL 145 table.
ase::models::ModelData free_free_wing() {
  return ase::models::free_free_strip_wing();
}

void print_attempts(const an::ValidatedFlutterResult& r) {
  for (const an::FitAttempt& a : r.attempts)
    UNSCOPED_INFO("attempt: lags " << a.lags << ", " << a.weighting << (a.optimized_roots ? ", optimized" : "")
                                   << ", fit " << ase::to_string(a.fit_status) << " err " << a.fit_error << ", dV "
                                   << a.speed_difference << ", dw " << a.frequency_difference << ", spurious "
                                   << a.spurious << (a.accepted ? " ACCEPTED" : "") << " " << a.note);
}

}  // namespace test_validated_flutter

TEST_CASE("validated_flutter: helpers (roots over the flutter k range, the k_f point added)", "[analysis]") {
  const Eigen::VectorXd r = an::flutter_roots(4, 0.05, 0.4);
  CHECK_THAT(r(0), WithinRel(-0.05, 1e-15));
  CHECK_THAT(r(3), WithinRel(-0.4, 1e-14));
  CHECK_THAT(r(1) / r(0), WithinRel(r(2) / r(1), 1e-12));
  CHECK_THAT(an::flutter_roots(1, 0.1, 0.4)(0), WithinRel(-0.2, 1e-15));
  REQUIRE_THROWS_WITH(an::flutter_roots(2, 0.4, 0.1), ASE_CONTAINS("argument 'k_lo', 'k_hi'") || ASE_CONTAINS("arguments 'k_lo', 'k_hi'"));

  ase::models::TypicalSectionParams p;
  p.flap = ase::models::FlapKind::control;
  p.loads = true;
  const ase::models::ModelData m = ase::models::typical_section(p, test_validated_flutter::quadratic_k(14, 1.5));
  const double kf = 0.2345;
  const ase::AeroTable t = an::with_point(m.table, kf);
  REQUIRE(t.size() == m.table.size() + 1);
  const Eigen::Index l = ase::rfa::detail::find_k(t, kf);
  REQUIRE(l >= 1);
  CHECK(t.k(l - 1) < kf);
  CHECK(t.k(l + 1) > kf);
  // the Q_hh block is exactly what the p-k solver evaluates there (same spline)
  const fl::QhhSpline s(m.table);
  CHECK((t.Qhh(l) - s.value(kf)).cwiseAbs().maxCoeff() == 0.0);
  // the other blocks are interpolated too (close to the exact Theodorsen values)
  CHECK((t.Q[std::size_t(l)] - m.exact(kf)).cwiseAbs().maxCoeff() < 2e-3 * m.exact(kf).cwiseAbs().maxCoeff());
  // a tabulated k is not added twice
  CHECK(an::with_point(m.table, m.table.k(3)).size() == m.table.size());
}

TEST_CASE("validated_flutter: typical sections over a parameter family are within 0.2 % of exact", "[analysis]") {
  using ase::models::FlapKind;
  struct Set {
    const char* name;
    double a, x_alpha, r_alpha2, omega_ratio, mu;
    FlapKind flap;
    double omega_beta_ratio;
  };
  const Set sets[] = {
      {"default", -0.2, 0.1, 0.24, 0.4, 20, FlapKind::none, 0},
      {"light (mu 10)", -0.2, 0.1, 0.24, 0.4, 10, FlapKind::none, 0},
      {"heavy (mu 50)", -0.2, 0.1, 0.24, 0.4, 50, FlapKind::none, 0},
      {"low frequency ratio", -0.2, 0.1, 0.24, 0.2, 20, FlapKind::none, 0},
      {"high frequency ratio", -0.2, 0.1, 0.24, 0.6, 20, FlapKind::none, 0},
      {"forward EA", -0.4, 0.2, 0.25, 0.4, 20, FlapKind::none, 0},
      {"aft EA", 0.1, 0.15, 0.3, 0.3, 30, FlapKind::none, 0},
      {"flap DOF", -0.2, 0.1, 0.24, 0.4, 20, FlapKind::structural, 1.5},
  };
  for (const Set& s : sets) {
    ase::models::TypicalSectionParams p;
    p.a = s.a; p.x_alpha = s.x_alpha; p.r_alpha2 = s.r_alpha2; p.omega_ratio = s.omega_ratio; p.mu = s.mu;
    p.flap = s.flap;
    p.omega_beta_ratio = s.omega_beta_ratio;
    const ase::models::ModelData m = ase::models::typical_section(p, test_validated_flutter::quadratic_k(21, 2.0));
    ase::flutter::KMethodOptions ro;
    ro.k_min = 0.02;
    const ase::flutter::KMethodResult ex = ase::flutter::k_method(m, ro);
    INFO(s.name << ": exact " << ex.speed << " " << ex.message);
    REQUIRE(ex.status == Status::ok);
    const auto sw = test_validated_flutter::sweep_of(m, 0.4 * ex.speed, 1.6 * ex.speed, 9, 8);
    const an::ValidatedFlutterResult r = an::validated_flutter(m.structure, m.table, sw);
    test_validated_flutter::print_attempts(r);
    INFO(r.message << "; state space " << r.flutter_speed << ", p-k " << r.pk_flutter_speed);
    REQUIRE(r.status == Status::ok);
    CHECK(r.validated);
    CHECK(r.aero_states() <= 8);
    CHECK(std::abs(r.speed_difference) <= 1e-3);
    CHECK(std::abs(r.frequency_difference) <= 5e-3);
    CHECK_THAT(r.flutter_speed, WithinRel(ex.speed, 2e-3));      // against the exact answer
    CHECK_THAT(r.flutter_frequency, WithinRel(ex.frequency, 5e-3));
    CHECK_THAT(r.pk_flutter_speed, WithinRel(ex.speed, 2e-3));  // p-k's interpolation error in k
  }
}

TEST_CASE("validated_flutter: free-free wing with rigid-body and uncoupled modes, k = 0.001..10", "[analysis]") {
  const ase::models::ModelData m = test_validated_flutter::free_free_wing();
  ase::flutter::KMethodOptions ro;
  ro.k_min = 0.02;
  ro.k_max = 2.0;
  const ase::flutter::KMethodResult ex = ase::flutter::k_method(m, ro);
  INFO("exact k-method: " << ex.speed << " m/s, " << ex.frequency << " rad/s, " << ex.message);
  REQUIRE(ex.status == Status::ok);
  const auto sw = test_validated_flutter::sweep_of(m, 20, 260, 13, 6);
  const an::ValidatedFlutterResult r = an::validated_flutter(m.structure, m.table, sw);
  test_validated_flutter::print_attempts(r);
  INFO(r.message << "; state space " << r.flutter_speed << ", p-k " << r.pk_flutter_speed << " (" << r.pk.message << ")");
  REQUIRE(r.status == Status::ok);
  CHECK(r.validated);
  CHECK(r.aero_states() <= 8);
  CHECK(std::abs(r.speed_difference) <= 1e-3);
  CHECK(std::abs(r.frequency_difference) <= 5e-3);
  // no spurious onset is ever the first flutter speed, and none lies below it
  REQUIRE(r.first >= 0);
  CHECK(!r.comparison[std::size_t(r.first)].spurious);
  CHECK(r.comparison[std::size_t(r.first)].matched);
  for (const an::CrossingComparison& c : r.comparison)
    if (c.spurious) CHECK(c.state_space.speed() > r.flutter_speed);
  // p-k on the table against the exact k-method (spline in k over a 15-point log table)
  CHECK_THAT(r.pk_flutter_speed, WithinRel(ex.speed, 1e-2));
  CHECK_THAT(r.flutter_speed, WithinRel(ex.speed, 1e-2));
}

TEST_CASE("validated_flutter: a branch unstable from the first velocity is spurious (free-free wing, steady match)",
          "[analysis]") {
  // The `ase` program's default on a NASTRAN table: the steady match (3.17) at the
  // lowest k = 0.001. Some fits then put unstable aerodynamic roots at every sweep
  // velocity (found: real part 286 1/s at V = 20 m/s), which no crossing reports; p-k is
  // stable there, so such a fit must not validate.
  const ase::models::ModelData m = test_validated_flutter::free_free_wing();
  const auto sw = test_validated_flutter::sweep_of(m, 20, 260, 13, 6);
  an::ValidatedFlutterOptions o;
  ase::rfa::TermConstraint steady;
  steady.steady = true;
  o.fit.constraints.default_set = steady;
  const an::ValidatedFlutterResult r = an::validated_flutter(m.structure, m.table, sw, o);
  test_validated_flutter::print_attempts(r);
  INFO(r.message);
  REQUIRE(r.status == Status::ok);
  CHECK(r.validated);
  CHECK(r.fit.steady_k == 0.001);
  CHECK(std::abs(r.speed_difference) <= 1e-3);
  CHECK(std::abs(r.frequency_difference) <= 5e-3);
  // p-k is stable at the first velocity, and so is the validated state space
  CHECK(!fl::initial_instability(r.pk, o.sweep).unstable);
  const fl::InitialInstability u = fl::initial_instability(r.state_space);
  CHECK(!u.unstable);
  // every attempt records the branches it had unstable at the start; the accepted one none
  bool accepted = false;
  for (const an::FitAttempt& a : r.attempts) {
    if (a.accepted) {
      accepted = true;
      CHECK(a.unstable_at_start == 0);
    }
    if (a.unstable_at_start > 0) CHECK(!a.accepted);
  }
  CHECK(accepted);
}

TEST_CASE("initial_instability: negative stiffness is unstable from the first velocity, the neutral bands hold",
          "[analysis][flutter]") {
  // a 1-DOF system x'' + c x' + (k + 0.1 V) x = 0: negative stiffness gives a positive real root
  fl::SweepCase sc;
  sc.velocities = Eigen::VectorXd::LinSpaced(3, 1.0, 3.2);
  sc.n_dev = 2;
  sc.density = 1.0;
  sc.semichord = 1.0;
  auto sys = [](double k, double c) {
    return [k, c](const ase::FlightCondition& fc) {
      Eigen::MatrixXd A(2, 2);
      A << 0, 1, -k - 0.1 * fc.velocity, -c;  // the stiffness grows with V
      return A;
    };
  };
  // k = -0.25: unstable real root until the stiffness -0.25 + 0.1 V turns positive at V = 2.5
  // (c = 1 keeps both roots real over the sweep: the unstable one passes through zero at V = 2.5)
  const fl::FlutterSweep s = fl::flutter_sweep(sys(-0.25, 1.0), sc);
  const fl::InitialInstability u = fl::initial_instability(s);
  REQUIRE(u.unstable);
  CHECK(u.velocity == 1.0);
  REQUIRE(u.branches.size() == 1);
  // s^2 + s - 0.15 = 0 at V = 1
  CHECK_THAT(u.roots[0].real(), WithinRel((-1.0 + std::sqrt(1.0 + 0.6)) / 2, 1e-12));
  CHECK_THAT(u.stable_from[0], WithinRel(2.5, 1e-9));
  CHECK_THAT(u.until, WithinRel(2.5, 1e-9));
  CHECK(!u.to_end);
  // a stable damped oscillator is not unstable; an undamped one sits in the neutral band
  CHECK(!fl::initial_instability(fl::flutter_sweep(sys(1.0, 0.1), sc)).unstable);
  CHECK(!fl::initial_instability(fl::flutter_sweep(sys(1.0, 0.0), sc)).unstable);
}

TEST_CASE("validated_flutter: switched off it is the plain pipeline; spurious onsets are marked", "[analysis]") {
  ase::models::TypicalSectionParams p;
  const ase::models::ModelData m = ase::models::typical_section(p, test_validated_flutter::quadratic_k(21, 2.0));
  const ase::flutter::KMethodResult ex = ase::flutter::k_method(m);
  const auto sw = test_validated_flutter::sweep_of(m, 0.4 * ex.speed, 1.6 * ex.speed, 9, 8);
  an::ValidatedFlutterOptions o;
  o.validate = false;
  const an::ValidatedFlutterResult off = an::validated_flutter(m.structure, m.table, sw, o);
  CHECK(off.status == Status::ok);
  CHECK(!off.validated);
  CHECK(off.pk.crossings.empty());
  CHECK(off.attempts.empty());
  CHECK_THAT(off.message, ASE_CONTAINS("validation off"));
  CHECK(off.aero_states() == 4);
  // the same fit and sweep by hand
  const ase::rfa::FitResult<double> fit = ase::rfa::fit_minimum_state(m.table, 4);
  CHECK((off.fit.approximation.E - fit.approximation.E).norm() == 0.0);
  CHECK_THAT(off.flutter_speed, WithinRel(ex.speed, 2e-2));

  // matching: a state-space onset far from every p-k crossing is spurious
  const an::ValidatedFlutterResult on = an::validated_flutter(m.structure, m.table, sw);
  REQUIRE(on.status == Status::ok);
  fl::FlutterSweep ss = on.state_space;
  REQUIRE(!ss.crossings.empty());
  fl::Crossing fake = ss.crossings.front();
  fake.velocity_refined = 0.5 * on.pk_flutter_speed;
  fake.frequency_refined = 3.0 * on.pk_flutter_frequency;
  ss.crossings.insert(ss.crossings.begin(), fake);
  std::vector<an::CrossingComparison> cmp;
  std::vector<Eigen::Index> missed;
  an::detail::compare_crossings(ss, on.pk, an::ValidatedFlutterOptions{}, cmp, missed);
  REQUIRE(cmp.size() == ss.crossings.size());
  CHECK(cmp[0].spurious);
  CHECK(!cmp[0].matched);
  int matched = 0;
  for (const an::CrossingComparison& c : cmp) matched += c.matched ? 1 : 0;
  CHECK(matched == int(on.pk.crossings.size()) - int(missed.size()));
}

TEST_CASE("validated_flutter: the minimum-state options reach the fits",
          "[analysis][options]") {
  // the free-free wing: its minimum-state fit does not converge in 50 iterations, so an
  // iteration limit shows in the fit
  const ase::models::ModelData m = test_validated_flutter::free_free_wing();
  const auto sw = test_validated_flutter::sweep_of(m, 20, 260, 4, 2);
  an::ValidatedFlutterOptions o;
  o.validate = false;
  o.minimum_state.max_iterations = 3;
  const an::ValidatedFlutterResult three = an::validated_flutter(m.structure, m.table, sw, o);
  CHECK(three.fit.iterations == 3);
  CHECK(three.fit.status == Status::not_converged);
  CHECK_THAT(three.fit.message, ASE_CONTAINS("no convergence in 3"));
  ase::rfa::MinimumStateOptions ms;
  ms.max_iterations = 3;
  const ase::rfa::FitResult<double> by_hand = ase::rfa::fit_minimum_state(m.table, 4, {}, ms);
  CHECK((three.fit.approximation.E - by_hand.approximation.E).norm() == 0.0);
  CHECK(ase::rfa::fit_minimum_state(m.table, 4).iterations > 3);  // the limit made the difference
}

TEST_CASE("validated_flutter: the BAH wing (NASTRAN HA145B, OP4) within 0.2 % of p-k", "[analysis][data]") {
  ase_test::BahWing bah;
  if (!bah.load()) {
    WARN("skipped: " << bah.path << " not found");
    return;
  }
  const ase::modal::GeneralizedMatrices<double>& s = bah.structure;
  const ase::AeroTable& t = bah.table;
  const fl::SweepCase& sw = bah.sweep;
  an::ValidatedFlutterOptions ro;
  const an::ValidatedFlutterResult r = an::validated_flutter(s, t, sw, ro);
  test_validated_flutter::print_attempts(r);
  INFO(r.message << "; state space " << r.flutter_speed << ", p-k " << r.pk_flutter_speed);
  REQUIRE(r.status == Status::ok);
  CHECK(r.validated);
  CHECK(r.aero_states() <= 8);
  CHECK(std::abs(r.speed_difference) <= 2e-3);
  // p-k on the QHHL (cubic spline in k, as NASTRAN's PK): 12 882.6 in/s at 19.40 rad/s
  CHECK_THAT(r.pk_flutter_speed, WithinRel(12882.6, 1e-4));
  CHECK_THAT(r.pk_flutter_frequency, WithinRel(19.40, 1e-3));
  // every root of every mode at every major velocity against p-k, none spurious
  INFO(r.roots.note);
  CHECK(r.roots.compared);
  CHECK(r.roots.within);
  CHECK(r.roots.spurious.empty());
  for (const an::ModeRootError& me : r.roots.modes)
    UNSCOPED_INFO("BAH mode " << me.mode << ": worst error " << me.worst_error << " (" << an::to_string(me.rule)
                              << ") at V = " << me.velocity);
}

namespace test_validated_flutter {
/// A p-k sweep and a state-space sweep with given roots at one velocity (V = 10, b = 1).
void one_point(fl::PkSweep& pk, fl::FlutterSweep& ss, const std::vector<std::complex<double>>& p,
               const std::vector<std::complex<double>>& s) {
  ase::FlightCondition c;
  c.velocity = 10.0;
  c.density = 1.0;
  c.semichord = 1.0;
  pk.conditions = {c};
  ss.conditions = {c};
  pk.roots.resize(Eigen::Index(p.size()), 1);
  pk.k.resize(Eigen::Index(p.size()), 1);
  for (size_t i = 0; i < p.size(); ++i) {
    pk.roots(Eigen::Index(i), 0) = p[i];
    pk.k(Eigen::Index(i), 0) = std::abs(p[i].imag()) / 10.0;
  }
  ss.roots.resize(Eigen::Index(s.size()), 1);
  for (size_t i = 0; i < s.size(); ++i) ss.roots(Eigen::Index(i), 0) = s[i];
}
}  // namespace test_validated_flutter

TEST_CASE("compare_root_loci: assignment, the rules, the floor, spurious unstable roots (hand-made roots)",
          "[analysis][roots]") {
  using C = std::complex<double>;
  fl::PkSweep pk;
  fl::FlutterSweep ss;
  fl::SweepCase sw;
  sw.semichord = 1.0;
  sw.n_dev = 1;
  an::ValidatedFlutterOptions o;  // root_tolerance 0.02 + 2 zeta^2, floor 0.05 V/b = 0.5 1/s
  const double kmax = 3.0;        // |Im| b / V above 3 (|Im| > 30 1/s) is extrapolated
  SECTION("a distinct counterpart for each mode, nearest by total error, conjugates and lag roots ignored") {
    // two p-k modes close together: nearest-root guessing would give both the same root
    test_validated_flutter::one_point(pk, ss, {C(-0.1, 10.0), C(-0.1, 10.1)},
                                      {C(-0.1, 10.05), C(-0.1, -10.05), C(-0.1, 10.18), C(-0.1, -10.18), C(-3.0, 0.0)});
    const an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    REQUIRE(r.compared);
    REQUIRE(r.matches.size() == 2);
    CHECK(r.matches[0].branch == 0);  // 10.0 -> 10.05, 10.1 -> 10.18: total error 0.13 (vs 0.23 crossed)
    CHECK(r.matches[1].branch == 2);
    CHECK_THAT(r.matches[0].error, WithinRel(0.05 / std::abs(C(-0.1, 10.0)), 1e-12));
    CHECK(r.within);  // 0.5 % and 0.8 % errors, tolerance 2 %
    CHECK(r.spurious.empty());
  }
  SECTION("an error beyond 2 % + 2 zeta^2 is outside; the excess is error / tolerance") {
    test_validated_flutter::one_point(pk, ss, {C(-1.0, 10.0)}, {C(-1.0, 10.8), C(-1.0, -10.8)});
    const an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    const double zeta = 1.0 / std::abs(C(-1.0, 10.0)), tol = 0.02 + o.damping_growth * zeta * zeta;
    REQUIRE(r.matches.size() == 1);
    CHECK(r.matches[0].rule == an::RootRule::normal);
    CHECK_THAT(r.matches[0].tolerance, WithinRel(tol, 1e-12));
    CHECK(!r.within);
    CHECK_THAT(r.modes[0].worst_excess, WithinRel(0.8 / std::abs(C(-1.0, 10.0)) / tol, 1e-12));
    CHECK_THAT(r.note, ASE_CONTAINS("worst mode 0"));
  }
  SECTION("roots near zero are measured against the floor root_floor V / b; a real root must keep its stability") {
    // a slow real root: 0.004 1/s apart is 0.8 % of the floor 0.5 1/s, 40 % of |lambda|
    test_validated_flutter::one_point(pk, ss, {C(0.01, 0.0)}, {C(0.014, 0.0), C(-2.0, 0.0)});
    an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK_THAT(r.matches[0].error, WithinRel(0.004 / 0.5, 1e-9));
    CHECK(r.matches[0].rule == an::RootRule::real);  // a real root: its stability is judged
    CHECK(r.within);
    // +0.03 (p-k, unstable) against -0.05: both near zero, but the stability differs
    test_validated_flutter::one_point(pk, ss, {C(0.03, 0.0)}, {C(-0.05, 0.0), C(-2.0, 0.0)});
    r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK(r.matches[0].stability_differs);
    CHECK(!r.within);
    // two round-off zeros of opposite sign are the same root
    test_validated_flutter::one_point(pk, ss, {C(1e-9, 0.0)}, {C(-1e-9, 0.0), C(-2.0, 0.0)});
    r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK(r.within);
  }
  SECTION("heavily damped roots: qualitative, but the stability must agree") {
    test_validated_flutter::one_point(pk, ss, {C(-3.0, 4.0)}, {C(-2.0, 5.0), C(-2.0, -5.0)});
    an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK(r.matches[0].rule == an::RootRule::damped);  // zeta 0.6
    CHECK(r.within);                                   // 28 % apart, within damped_tolerance 1
    test_validated_flutter::one_point(pk, ss, {C(-3.0, 4.0)}, {C(0.5, 4.0), C(0.5, -4.0)});
    r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK(r.matches[0].stability_differs);
    CHECK(!r.within);
    CHECK(r.modes[0].worst_excess >= 10.0);
  }
  SECTION("a root beyond the table's k is extrapolated and judged by at least 15 %") {
    test_validated_flutter::one_point(pk, ss, {C(-0.5, 40.0)}, {C(-0.5, 44.0), C(-0.5, -44.0)});
    const an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK(r.matches[0].rule == an::RootRule::extrapolated);
    CHECK(r.modes[0].extrapolated);
    CHECK(r.within);  // 10 %
  }
  SECTION("a real p-k root pairs with a state-space root of its own stability, even a farther one") {
    // p-k's divergent real root +0.18 (quasi-steady: too slow) against the state space's +0.56;
    // the stable -0.17 is nearer but of the other stability
    test_validated_flutter::one_point(pk, ss, {C(0.18, 0.0)}, {C(-0.17, 0.0), C(0.56, 0.0)});
    const an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK(r.matches[0].branch == 1);
    CHECK(r.within);
    CHECK(r.spurious.empty());
  }
  SECTION("an unstable state-space root that no p-k root accounts for is spurious; neutral roots are not") {
    test_validated_flutter::one_point(pk, ss, {C(-0.1, 10.0)},
                                      {C(-0.1, 10.0), C(-0.1, -10.0), C(0.3, 0.0), C(1e-13, 0.0), C(0.0, 0.0)});
    const an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    REQUIRE(r.spurious.size() == 1);
    CHECK(r.spurious[0].root == C(0.3, 0.0));
    CHECK(r.spurious[0].branch == 2);
    CHECK(!r.within);
    CHECK_THAT(r.note, ASE_CONTAINS("unstable state-space root"));
  }
  SECTION("the second real root of a split pair accounts for the state space's unstable real root") {
    // a mode's pair split on the real axis: p-k's mode root -1.0, its second root +0.9
    test_validated_flutter::one_point(pk, ss, {C(-1.0, 0.0)}, {C(-1.02, 0.0), C(0.92, 0.0), C(-4.0, 0.0)});
    an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    REQUIRE(r.spurious.size() == 1);  // without the second root +0.92 has no p-k counterpart
    CHECK(!r.within);
    pk.second_roots = Eigen::MatrixXd::Constant(1, 1, 0.9);
    r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    REQUIRE(r.matches.size() == 2);
    CHECK(!r.matches[0].second);
    CHECK(r.matches[1].second);
    CHECK(r.matches[1].mode == 0);
    CHECK(r.matches[1].branch == 1);
    CHECK(r.matches[1].rule == an::RootRule::real);
    CHECK(r.spurious.empty());
    CHECK(r.within);
    // a second root of the other stability is refused like a mode's real root
    pk.second_roots(0, 0) = -0.9;
    r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK(!r.within);
  }
  SECTION("fewer state-space roots than p-k modes: the mode left over has no counterpart") {
    test_validated_flutter::one_point(pk, ss, {C(-0.1, 10.0), C(-0.1, 20.0)}, {C(-0.1, 10.0), C(-0.1, -10.0)});
    const an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
    CHECK(!r.within);
    CHECK(r.matches[1].branch == -1);
    CHECK(!r.modes[1].within);
  }
}

namespace test_validated_flutter {
/// The state-space sweep of one approximation on a structure (the plant validated_flutter sweeps).
fl::FlutterSweep sweep_of_fit(const ase::modal::GeneralizedMatrices<double>& st, const ase::rfa::Approximation<double>& ap,
                              const fl::SweepCase& sw) {
  ase::statespace::PlantOptions po;
  po.names = false;
  po.apply_psi = false;
  return fl::flutter_sweep(
      [&](const ase::FlightCondition& fc) {
        return Eigen::MatrixXd(ase::statespace::aeroelastic_plant(st, ap, fc, {}, po).ss.A);
      },
      sw, {});
}
/// What compare_root_loci() needs for p-k on a fit.
an::detail::PkOnFit pk_on_fit(const ase::modal::GeneralizedMatrices<double>& st, const ase::AeroTable& t,
                              const ase::rfa::Approximation<double>& ap) {
  an::detail::PkOnFit f;
  f.M = st.Mhh;
  f.B = st.Bhh;
  f.K = st.Khh;
  f.table = &t;
  f.fit = &ap;
  return f;
}
}  // namespace test_validated_flutter

TEST_CASE("validated_flutter: root loci of the free-free wing against p-k at every major velocity", "[analysis][roots]") {
  // The NASTRAN-like hard case: rigid plunge and pitch, a short period, modes without
  // aerodynamic coupling, k = 0.001..10 without k = 0. Every p-k root must have its
  // state-space counterpart, and the state space no unstable root p-k does not have.
  const ase::models::ModelData m = test_validated_flutter::free_free_wing();
  const auto sw = test_validated_flutter::sweep_of(m, 20, 260, 13, 6);
  an::ValidatedFlutterOptions ro;
  const an::ValidatedFlutterResult r = an::validated_flutter(m.structure, m.table, sw, ro);
  test_validated_flutter::print_attempts(r);
  INFO(r.message << "; " << r.roots.note);
  REQUIRE(r.status == Status::ok);
  CHECK(r.validated);
  REQUIRE(r.roots.compared);
  CHECK(r.roots.within);
  CHECK(r.roots.spurious.empty());
  // the major velocities up to 1.5 V_f (p-k 165.8 m/s): 20, 40, ..., 240
  CHECK(r.roots.points.size() == 12);
  // one match per mode and point, and one per second real root (an elastic pair split on
  // the real axis: 3 of them)
  std::size_t seconds = 0;
  for (const Eigen::Index kpt : r.roots.points)
    for (Eigen::Index j = 0; j < m.table.nh; ++j) seconds += std::isfinite(r.pk.second_root(j, kpt)) ? 1 : 0;
  CHECK(seconds > 0);
  CHECK(r.roots.matches.size() == r.roots.points.size() * std::size_t(m.table.nh) + seconds);
  // every attempt with spurious unstable roots or roots outside was refused
  for (const an::FitAttempt& a : r.attempts)
    if (a.spurious_roots > 0 || a.modes_outside > 0) CHECK(!a.accepted);
  // the lightly damped elastic roots within 2 % + zeta^2, and the real roots and those with
  // |zeta| > 0.3 (the short period among them) of the same stability
  int normal = 0, damped = 0;
  for (const an::RootMatch& x : r.roots.matches) {
    if (x.rule == an::RootRule::normal) {
      ++normal;
      CHECK(x.error <= x.tolerance);
    }
    if (x.rule == an::RootRule::damped || x.rule == an::RootRule::real) {
      ++damped;
      CHECK(!x.stability_differs);  // a stable p-k root away from the axis has a stable counterpart
    }
  }
  CHECK(normal > 0);
  CHECK(damped > 0);
  // the flutter onset stays within 0.1 % speed and 0.5 % frequency of p-k
  CHECK(std::abs(r.speed_difference) <= 1e-3);
  CHECK(std::abs(r.frequency_difference) <= 5e-3);
}

TEST_CASE("validated_flutter: supplied fits are tried first; a bad one is refused and the adaptation goes on",
          "[analysis][roots]") {
  ase::models::TypicalSectionParams p;
  const ase::models::ModelData m = ase::models::typical_section(p, test_validated_flutter::quadratic_k(21, 2.0));
  const ase::flutter::KMethodResult ex = ase::flutter::k_method(m);
  const auto sw = test_validated_flutter::sweep_of(m, 0.4 * ex.speed, 0.98 * ex.speed, 8, 4);
  // a good fit: 4 lags over the table (the flutter onset lies beyond the sweep: no crossing)
  an::ValidatedFlutterOptions o;
  o.candidates.push_back(ase::rfa::fit_minimum_state(m.table, 4));
  an::ValidatedFlutterResult r = an::validated_flutter(m.structure, m.table, sw, o);
  test_validated_flutter::print_attempts(r);
  REQUIRE(!r.attempts.empty());
  CHECK(r.attempts[0].supplied);
  CHECK(r.attempts[0].accepted);
  CHECK(r.attempts.size() == 1);
  CHECK(r.validated);
  CHECK((r.fit.approximation.E - o.candidates[0].approximation.E).norm() == 0.0);
  // a wrong one: the fit of another table (Q x 1.5), refused by the root loci
  ase::AeroTable other = m.table;
  for (Eigen::MatrixXcd& q : other.Q) q *= 1.5;
  o.candidates = {ase::rfa::fit_minimum_state(other, 4)};
  r = an::validated_flutter(m.structure, m.table, sw, o);
  test_validated_flutter::print_attempts(r);
  REQUIRE(r.attempts.size() >= 2);
  CHECK(r.attempts[0].supplied);
  CHECK(!r.attempts[0].accepted);
  CHECK(r.validated);
  CHECK(!r.attempts.back().supplied);
  // the band check: a tolerance no fit meets; the validated fits are kept, the adaptation looks
  // two lag counts further, and the validated fit nearest the band is returned, saying so
  o.candidates.clear();
  o.band_k_max = 2.0;
  o.band_tolerance = 1e-12;
  std::size_t reported = 0;  // every attempt reaches the progress callback
  o.on_attempt = [&reported](const an::FitAttempt&) { ++reported; };
  r = an::validated_flutter(m.structure, m.table, sw, o);
  o.on_attempt = nullptr;
  test_validated_flutter::print_attempts(r);
  CHECK(reported == r.attempts.size());
  CHECK(r.validated);
  CHECK(!r.band_met);
  CHECK_THAT(r.message, ASE_CONTAINS("band"));
  double nearest = std::numeric_limits<double>::infinity();
  Eigen::Index first_validated = -1, last_lags = 0;
  for (const an::FitAttempt& a : r.attempts) {
    last_lags = std::max(last_lags, a.lags);
    if (!a.accepted) continue;
    CHECK(a.band_error > 1e-12);
    nearest = std::min(nearest, a.band_error);
    if (first_validated < 0) first_validated = a.lags;
  }
  REQUIRE(first_validated > 0);
  CHECK(last_lags <= first_validated + 2);
  CHECK(an::detail::band_error(r.fit.approximation, m.table, 2.0) == nearest);
  REQUIRE(r.attempt >= 0);
  CHECK(r.attempts[std::size_t(r.attempt)].accepted);
  CHECK(r.attempts[std::size_t(r.attempt)].band_error == nearest);
  // a fit no nearer the band than a validated one cannot be the answer: it is not swept
  // (no crossings, no root loci), and its band error shows that it could not have won
  int not_swept = 0;
  for (const an::FitAttempt& a : r.attempts) {
    if (a.note.rfind("not swept", 0) != 0) continue;
    ++not_swept;
    CHECK(!a.accepted);
    CHECK(a.band_error >= nearest);
    CHECK(std::isnan(a.root_excess));
  }
  CHECK(not_swept > 0);
  // a band every fit meets: the validated fit nearest to it is returned, band met
  o.band_tolerance = 0.5;
  r = an::validated_flutter(m.structure, m.table, sw, o);
  CHECK(r.validated);
  CHECK(r.band_met);
  for (const an::FitAttempt& a : r.attempts)
    if (a.accepted) CHECK(an::detail::band_error(r.fit.approximation, m.table, 2.0) <= a.band_error);
}

TEST_CASE("validated_flutter: exact rational models of 8, 16 and 40 modes validate, every divergence found",
          "[analysis][roots]") {
  // Q(ik) = A0 + ik A1 + (ik)^2 A2 + D diag(ik/(ik - g)) E, g = -0.2, -0.8: the state space of
  // its true lag roots is exact, and its divergence speeds (17.3, 26.9, 41.7) are known
  // exactly. Complex pairs coalesce on the real axis and one of the two real roots crosses
  // zero: p-k follows both (PkSweep::second_roots), so the state space's unstable real root
  // has its p-k counterpart.
  for (const Eigen::Index n : {8, 16, 40}) {
    CAPTURE(n);
    ase::models::RationalModelOptions ro;
    ro.modes = n;
    ro.seed = 7 + std::uint32_t(n);
    ro.divergence_speeds = Eigen::Vector3d(17.3, 26.9, 41.7);
    const ase::models::RationalModel x = ase::models::rational_model(ro);
    fl::SweepCase sw;
    sw.velocities = Eigen::VectorXd::LinSpaced(10, 5.0, 50.0);
    sw.n_dev = 3;
    sw.density = ro.density;
    sw.semichord = ro.semichord;
    an::ValidatedFlutterOptions o;
    o.candidates.push_back(ase::rfa::fit_minimum_state(x.model.table, x.lag_roots));  // the user's true roots
    const an::ValidatedFlutterResult r = an::validated_flutter(x.model.structure, x.model.table, sw, o);
    test_validated_flutter::print_attempts(r);
    INFO(r.message << "; " << r.roots.note << "; p-k: " << r.pk.message);
    CHECK(r.attempts.front().supplied);
    CHECK(r.attempts.front().fit_error < 1e-12);
    CHECK(r.validated);
    CHECK(r.roots.within);
    CHECK(r.roots.spurious.empty());
    // every divergence: state space and p-k, each within 1e-8 of the exact speed, once
    for (Eigen::Index d = 0; d < x.divergence_speeds.size(); ++d) {
      const double vd = x.divergence_speeds(d);
      int ss = 0, pk = 0;
      for (const an::CrossingComparison& c : r.comparison)
        if (c.state_space.kind == fl::CrossingKind::divergence && std::abs(c.state_space.speed() / vd - 1) < 1e-8) {
          ++ss;
          CHECK(c.matched);
        }
      for (const fl::Crossing& c : r.pk.crossings)
        if (c.kind == fl::CrossingKind::divergence && std::abs(c.speed() / vd - 1) < 1e-8) ++pk;
      CHECK(ss == 1);
      CHECK(pk == 1);
    }
    // p-k labels no divergence as flutter
    for (const fl::Crossing& c : r.pk.crossings)
      for (Eigen::Index d = 0; d < x.divergence_speeds.size(); ++d)
        if (std::abs(c.speed() / x.divergence_speeds(d) - 1) < 1e-6) CHECK(c.kind == fl::CrossingKind::divergence);
    // The real roots against the exact state space (the fit's A(V) is exact): each real
    // eigenvalue of A(V) is paired with the nearest p-k real root (a mode's or a second one,
    // nearest pairs first) within 0.1 of max(|lambda|, 0.05 V/b). That is p-k's own error on
    // the real axis, not a solver tolerance: the aerodynamic-damping form sees Q there
    // through Q(0) and dQ/dk(0) only (Q^I/k -> dQ^I/dk), and the lag terms
    // p_b/(p_b - g) (p_b = p b/V) bend away from that line by about p_b/|g|. Left unpaired
    // are the two lag roots and, at some points, a stable root where a lag root couples
    // with a structural real root (there the p-k root lies farther off); every unstable
    // real eigenvalue has its p-k root, and second roots are among the pairs.
    int seconds = 0, most_unpaired = 0;
    double worst = 0, worst_second = 0;
    for (Eigen::Index kpt = 0; kpt < r.pk.roots.cols(); ++kpt) {
      const double V = r.pk.conditions[size_t(kpt)].velocity, floor = 0.05 * V / ro.semichord;
      const Eigen::MatrixXd A =
          ase::statespace::aeroelastic_plant(x.model.structure, x.approximation, r.pk.conditions[size_t(kpt)]).ss.A;
      const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
      std::vector<double> exact, pk;
      std::vector<bool> pk_second;
      for (const std::complex<double> l : ev)
        if (l.imag() == 0.0) exact.push_back(l.real());
      for (Eigen::Index j = 0; j < n; ++j) {
        if (r.pk.roots(j, kpt).imag() == 0.0) {
          pk.push_back(r.pk.roots(j, kpt).real());
          pk_second.push_back(false);
        }
        if (std::isfinite(r.pk.second_root(j, kpt))) {
          pk.push_back(r.pk.second_root(j, kpt));
          pk_second.push_back(true);
        }
      }
      struct Pair { double e; size_t i, p; };
      std::vector<Pair> pairs;
      for (size_t i = 0; i < exact.size(); ++i)
        for (size_t p = 0; p < pk.size(); ++p)
          pairs.push_back({std::abs(exact[i] - pk[p]) / std::max(std::abs(exact[i]), floor), i, p});
      std::sort(pairs.begin(), pairs.end(), [](const Pair& u, const Pair& v) { return u.e < v.e; });
      std::vector<bool> ei(exact.size(), false), pj(pk.size(), false);
      for (const Pair& q : pairs) {
        if (q.e > 0.1 || ei[q.i] || pj[q.p]) continue;
        ei[q.i] = pj[q.p] = true;
        UNSCOPED_INFO("V " << V << ": exact " << exact[q.i] << ", p-k " << pk[q.p] << (pk_second[q.p] ? " (second)" : "")
                           << ": " << q.e);
        worst = std::max(worst, q.e);
        if (pk_second[q.p]) {
          ++seconds;
          worst_second = std::max(worst_second, q.e);
        }
      }
      int unpaired = 0;
      for (size_t i = 0; i < exact.size(); ++i)
        if (!ei[i]) {
          ++unpaired;
          CHECK(exact[i] < 0);
        }
      most_unpaired = std::max(most_unpaired, unpaired);
    }
    WARN(n << " modes: real roots p-k vs exact, worst " << worst << ", of the second roots " << worst_second << " ("
           << seconds << " pairs); at most " << most_unpaired << " stable real eigenvalues unpaired at a point");
    CHECK(seconds > 0);
  }
}

TEST_CASE("validated_flutter: damped roots of the typical section against Theodorsen continued to complex p",
          "[analysis][roots]") {
  // The exact Laplace-domain roots (C(p) = K1/(K0 + K1)) are the reference p-k only
  // approximates off the imaginary axis: the validated state space must be as near to them
  ase::models::TypicalSectionParams p;
  const ase::models::ModelData m = ase::models::typical_section(p, test_validated_flutter::quadratic_k(21, 2.0));
  const ase::flutter::KMethodResult ex = ase::flutter::k_method(m);
  const auto sw = test_validated_flutter::sweep_of(m, 0.3 * ex.speed, 0.95 * ex.speed, 8, 2);
  an::ValidatedFlutterOptions ro;  // the root loci decide (roots_decide)
  const an::ValidatedFlutterResult r = an::validated_flutter(m.structure, m.table, sw, ro);
  REQUIRE(r.roots.compared);
  CHECK(r.roots.within);
  Eigen::VectorXd V(Eigen::Index(r.roots.points.size()));
  for (size_t i = 0; i < r.roots.points.size(); ++i) V(Eigen::Index(i)) = r.pk.conditions[size_t(r.roots.points[i])].velocity;
  const ase::models::LaplaceLocus exact = ase::models::typical_section_laplace_locus(p, V);
  REQUIRE(exact.status == Status::ok);
  double worst_ss = 0, worst_pk = 0;
  for (const an::RootMatch& x : r.roots.matches) {
    const Eigen::Index col = Eigen::Index(std::find(r.roots.points.begin(), r.roots.points.end(), x.point) - r.roots.points.begin());
    // the exact root nearest to the p-k root of this mode
    std::complex<double> e = exact.roots(0, col);
    for (Eigen::Index i = 1; i < exact.roots.rows(); ++i)
      if (std::abs(exact.roots(i, col) - x.pk) < std::abs(e - x.pk)) e = exact.roots(i, col);
    const double ess = std::abs(x.state_space - e) / std::abs(e), epk = std::abs(x.pk - e) / std::abs(e);
    UNSCOPED_INFO("mode " << x.mode << " V " << x.velocity << ": exact " << e << ", state space " << x.state_space
                          << " (" << ess << "), p-k " << x.pk << " (" << epk << ")");
    worst_ss = std::max(worst_ss, ess);
    worst_pk = std::max(worst_pk, epk);
    if (-e.real() / std::abs(e) <= 0.3) CHECK(ess < 0.02);  // lightly damped: within 2 % of exact
  }
  // measured (21 k to 2, 0.3-0.95 V_f): the state space is 2-4 times nearer the exact roots than
  // p-k; at 0.95 V_f the plunge root (zeta 0.35) is 2.8 % off in the state space, 12.5 % in p-k
  CHECK(worst_ss < 0.05);
  CHECK(worst_ss < worst_pk);
  // p-k's own error measured on the fit (e_pk = |state space - p-k on Q~| / |p-k|), every
  // complex root forced onto the fit by a tolerance of 1e-14, against p-k's error from the
  // exact Laplace-domain root: the fit's Q~ is near Q, so the two agree to about the fit's
  // own root error
  an::ValidatedFlutterOptions forced = ro;
  forced.root_tolerance = 1e-14;
  forced.damping_growth = 0.0;
  const an::detail::PkOnFit f = test_validated_flutter::pk_on_fit(m.structure, m.table, r.fit.approximation);
  const an::RootLocusComparison rf =
      an::detail::compare_root_loci(r.state_space, r.pk, sw, m.table.k(m.table.size() - 1), forced, 0.0, f);
  int judged = 0;
  double worst_gap = 0;
  for (const an::RootMatch& x : rf.matches) {
    if (!x.by_fit) continue;
    ++judged;
    const Eigen::Index col = Eigen::Index(std::find(rf.points.begin(), rf.points.end(), x.point) - rf.points.begin());
    std::complex<double> e = exact.roots(0, col);
    for (Eigen::Index i = 1; i < exact.roots.rows(); ++i)
      if (std::abs(exact.roots(i, col) - x.pk) < std::abs(e - x.pk)) e = exact.roots(i, col);
    const double epk = std::abs(x.pk - e) / std::abs(x.pk);
    UNSCOPED_INFO("mode " << x.mode << " V " << x.velocity << ": e_pk " << x.pk_error << " vs exact " << epk
                          << ", e_fit " << x.fit_error);
    worst_gap = std::max(worst_gap, std::abs(x.pk_error - epk));
    CHECK(std::abs(x.pk_error - epk) <= 0.003);  // measured: 0.0012 at most
  }
  WARN("typical section: p-k's own error on the fit against the exact one, largest difference " << worst_gap << " ("
                                                                                                 << judged << " roots)");
  CHECK(judged > 0);
}

TEST_CASE("compare_root_loci: p-k on an exact fit is p-k on the table (e_fit ~ 0)", "[analysis][roots]") {
  // The exact rational model with its true lag roots: Q~(ik) = Q(ik) to round-off, so p-k on
  // the fit's Q~ is p-k on the table. A tolerance of 1e-14 puts every complex root outside its
  // plain rule, so each is solved on the fit.
  ase::models::RationalModelOptions ro;
  ro.modes = 6;
  ro.seed = 11;
  const ase::models::RationalModel x = ase::models::rational_model(ro);
  fl::SweepCase sw;
  sw.velocities = Eigen::VectorXd::LinSpaced(4, 5.0, 35.0);
  sw.n_dev = 1;
  sw.density = ro.density;
  sw.semichord = ro.semichord;
  const fl::PkSweep pk = fl::pk_sweep(x.model.structure, x.model.table, sw);
  const fl::FlutterSweep ss = test_validated_flutter::sweep_of_fit(x.model.structure, x.approximation, sw);
  an::ValidatedFlutterOptions o;
  o.root_tolerance = 1e-14;
  o.damping_growth = 0.0;
  const an::detail::PkOnFit f = test_validated_flutter::pk_on_fit(x.model.structure, x.model.table, x.approximation);
  const double kmax = x.model.table.k(x.model.table.size() - 1);
  const an::RootLocusComparison r = an::detail::compare_root_loci(ss, pk, sw, kmax, o, 0.0, f);
  REQUIRE(r.compared);
  int complex_roots = 0, by_fit = 0;
  double worst_fit = 0, worst_pk = 0;
  for (const an::RootMatch& m : r.matches) {
    if (m.pk.imag() == 0.0) {
      CHECK(!m.by_fit);  // real roots keep the real rule
      CHECK(std::isnan(m.fit_error));
      continue;
    }
    ++complex_roots;
    if (m.error <= m.tolerance) continue;  // within the plain rule (the extrapolated rule's 15 %)
    CHECK(m.by_fit);
    if (!m.by_fit) continue;
    ++by_fit;
    CHECK(std::abs(m.pk_fit - m.pk) <= 1e-9 * std::abs(m.pk));
    worst_fit = std::max(worst_fit, m.fit_error);
    worst_pk = std::max(worst_pk, m.pk_error);
  }
  WARN("exact fit: " << by_fit << " of " << complex_roots << " complex roots on the fit, e_fit <= " << worst_fit
                     << ", e_pk <= " << worst_pk);
  CHECK(by_fit > 0);
  CHECK(r.fit_pk_roots == by_fit);
  CHECK(worst_fit < 1e-9);
  // without the fit the same roots are judged by the plain rule alone
  const an::RootLocusComparison plain = an::detail::compare_root_loci(ss, pk, sw, kmax, o);
  CHECK(plain.fit_pk_roots == 0);
  for (const an::RootMatch& m : plain.matches) CHECK(!m.by_fit);
}

TEST_CASE("compare_root_loci: a fit that moves the p-k roots is outside, and with roots_decide refused",
          "[analysis][roots]") {
  // The typical section's validated fit with its A1 (the aerodynamic damping) scaled by 1.5:
  // p-k on that Q~ moves away from p-k on the table, by more than the tolerance.
  ase::models::TypicalSectionParams p;
  const ase::models::ModelData m = ase::models::typical_section(p, test_validated_flutter::quadratic_k(21, 2.0));
  const ase::flutter::KMethodResult ex = ase::flutter::k_method(m);
  const auto sw = test_validated_flutter::sweep_of(m, 0.3 * ex.speed, 0.95 * ex.speed, 8, 2);
  an::ValidatedFlutterOptions o;
  const an::ValidatedFlutterResult good = an::validated_flutter(m.structure, m.table, sw, o);
  REQUIRE(good.validated);
  ase::rfa::FitResult<double> bad = good.fit;
  bad.approximation.A1 *= 1.5;
  const fl::FlutterSweep ss = test_validated_flutter::sweep_of_fit(m.structure, bad.approximation, sw);
  const an::detail::PkOnFit f = test_validated_flutter::pk_on_fit(m.structure, m.table, bad.approximation);
  const an::RootLocusComparison r =
      an::detail::compare_root_loci(ss, good.pk, sw, m.table.k(m.table.size() - 1), o, 0.0, f);
  CHECK(!r.within);
  CHECK(r.fit_pk_roots > 0);
  int outside_by_fit = 0;
  for (const an::RootMatch& x : r.matches)
    if (x.by_fit && !x.within) {
      ++outside_by_fit;
      CHECK(x.fit_error > x.tolerance);
    }
  CHECK(outside_by_fit > 0);
  INFO(r.note);
  CHECK_THAT(r.note, ASE_CONTAINS("judged by p-k on the fit"));
  // supplied to validated_flutter: refused by the root loci
  o.candidates.push_back(bad);
  const an::ValidatedFlutterResult v = an::validated_flutter(m.structure, m.table, sw, o);
  REQUIRE(!v.attempts.empty());
  CHECK(v.attempts.front().supplied);
  CHECK(!v.attempts.front().accepted);
  CHECK(v.attempts.front().root_excess > 1.0);
  CHECK_THAT(v.attempts.front().note, ASE_CONTAINS("root loci"));
  CHECK(v.validated);  // the adaptation's own fit
}

TEST_CASE("validated_flutter: the free-flyer validates by its root loci; p-k's own error at mode 1 measured on the fit",
          "[analysis][roots]") {
  // The shipped free-flyer (examples/data, Mach 0.3) with the options of its model file.
  const ase::analysis::Problem p = ase::io::read_model(std::string(ASE_SOURCE_DIR) + "/examples/data/free-flyer.json");
  const fl::SweepCase sw = ase::analysis::sweep_case(p);
  const an::ValidatedFlutterOptions o = ase::analysis::detail::validation_options(p, 1);
  REQUIRE(o.roots_decide);
  const an::ValidatedFlutterResult r = an::validated_flutter(p.structure, p.table, sw, o);
  test_validated_flutter::print_attempts(r);
  INFO(r.message << "; " << r.roots.note);
  for (const an::ModeRootError& me : r.roots.modes)
    UNSCOPED_INFO("free-flyer mode " << me.mode << " at V = " << me.velocity << " (" << an::to_string(me.rule)
                                     << "): error " << me.error << ", tolerance " << me.tolerance << ", e_fit "
                                     << me.fit_error << ", e_pk " << me.pk_error << ", excess " << me.worst_excess);
  REQUIRE(r.status == Status::ok);
  CHECK(r.validated);
  CHECK(r.roots.within);
  CHECK(std::abs(r.speed_difference) <= 1e-3);
  CHECK(std::abs(r.frequency_difference) <= 5e-3);
  // every mode at its worst point, e_fit and e_pk computed for every root (tolerance 1e-14)
  {
    an::ValidatedFlutterOptions forced = o;
    forced.root_tolerance = 1e-14;
    forced.damping_growth = 0.0;
    forced.damped_tolerance = 1e-14;  // the damped rule too
    const an::RootLocusComparison all = an::detail::compare_root_loci(
        r.state_space, r.pk, sw, p.table.k(p.table.size() - 1), forced, o.root_velocity_limit * r.pk_flutter_speed,
        test_validated_flutter::pk_on_fit(p.structure, p.table, r.fit.approximation));
    std::ostringstream os;
    for (const an::ModeRootError& me : r.roots.modes)
      for (const an::RootMatch& x : all.matches)
        if (x.mode == me.mode && !x.second && x.velocity == me.velocity)
          os << "\n  mode " << me.mode << " V " << me.velocity << " " << an::to_string(me.rule) << ": error " << me.error
             << ", tolerance " << me.tolerance << ", e_fit " << x.fit_error << ", e_pk " << x.pk_error << ", excess "
             << me.worst_excess << (me.by_fit ? " (by the fit)" : "");
    WARN("free-flyer, the validated fit (" << r.aero_states() << " lags), every mode at its worst point:" << os.str());
  }
  // Mode 1 at 140 m/s is damped and coupled: p-k on the table lies 8.85 % from the exact
  // Laplace-domain root, where the plain rule allows 7.48 %. A Roger fit (6 lags over
  // k = 0.01..1, matched at k_f like the adaptation's) lies 0.04-0.8 % from that exact root
  // and so fails the plain rule there; p-k on its Q~ has p-k's error against the fit's exact
  // roots (the state space), so e_pk is about the plain error and e_fit is small.
  ase::rfa::FitOptions fo;
  for (Eigen::Index j = 0; j < r.table.nh; ++j) {
    ase::rfa::TermConstraint c;
    c.imag = ase::rfa::ImagRule::match;
    c.kg = r.pk_flutter_k;
    c.real = ase::rfa::RealRule::match;
    c.kf = r.pk_flutter_k;
    fo.constraints.columns[j] = c;
  }
  const ase::rfa::FitResult<double> roger = ase::rfa::fit_roger(r.table, an::flutter_roots(6, 0.01, 1.0), fo);
  REQUIRE(roger.status == Status::ok);
  const fl::FlutterSweep ss = test_validated_flutter::sweep_of_fit(p.structure, roger.approximation, sw);
  const an::RootLocusComparison c = an::detail::compare_root_loci(
      ss, r.pk, sw, p.table.k(p.table.size() - 1), o, o.root_velocity_limit * r.pk_flutter_speed,
      test_validated_flutter::pk_on_fit(p.structure, p.table, roger.approximation));
  const an::RootMatch* m1 = nullptr;
  for (const an::RootMatch& x : c.matches)
    if (x.mode == 1 && !x.second && std::abs(x.velocity - 140.0) < 1e-9) m1 = &x;
  REQUIRE(m1 != nullptr);
  INFO("mode 1 at 140 m/s: p-k " << m1->pk << ", Roger state space " << m1->state_space << ", p-k on the fit "
                                 << m1->pk_fit << ": error " << m1->error << ", tolerance " << m1->tolerance
                                 << ", e_fit " << m1->fit_error << ", e_pk " << m1->pk_error);
  WARN("free-flyer mode 1 at 140 m/s, Roger 6 lags: error " << m1->error << ", tolerance " << m1->tolerance
                                                            << ", e_fit " << m1->fit_error << ", e_pk " << m1->pk_error
                                                            << "; " << c.fit_pk_roots << " roots on the fit");
  CHECK(m1->error > m1->tolerance);
  REQUIRE(m1->by_fit);
  CHECK(m1->within);
  CHECK(m1->fit_error < 0.25 * m1->tolerance);
  CHECK(std::abs(m1->pk_error - m1->error) < 0.1 * m1->error);
  for (const an::ModeRootError& me : c.modes)
    UNSCOPED_INFO("Roger: mode " << me.mode << " at V = " << me.velocity << " (" << an::to_string(me.rule) << "): error "
                                 << me.error << ", tolerance " << me.tolerance << ", e_fit " << me.fit_error << ", e_pk "
                                 << me.pk_error << ", excess " << me.worst_excess);
  CHECK(c.modes[1].within);
}

TEST_CASE("validated_flutter: attempts that fail at the first velocity are not swept, and the answer is the same",
          "[analysis][roots]") {
  // exact rational models as `ase_make_rational DIR MODES` writes them (aerodynamic damping
  // 0.01, divergence beyond the sweep 11..39): the plain fits' state space is unstable at the
  // first velocity or has a root there outside its tolerance, so they are rejected there
  int screened = 0;
  for (const Eigen::Index n : {12, 20}) {
    CAPTURE(n);
    ase::models::RationalModelOptions ro;
    ro.modes = n;
    ro.divergence_speeds = (Eigen::VectorXd(2) << 40.0, 60.0).finished();
    ro.damping_scale = 0.01;
    const ase::models::RationalModel x = ase::models::rational_model(ro);
    fl::SweepCase sw;
    sw.velocities = Eigen::Vector2d(11.0, 39.0);
    sw.n_dev = 14;
    sw.density = ro.density;
    sw.semichord = ro.semichord;
    for (const bool accept : {true, false}) {
      CAPTURE(accept);
      an::ValidatedFlutterOptions o;
      if (!accept) {  // nothing can be accepted: the best attempt by its score is returned
        o.max_lags = 2;
        o.optimize_roots = false;
        o.speed_tolerance = 1e-15;
      }
      const an::ValidatedFlutterResult r = an::validated_flutter(x.model.structure, x.model.table, sw, o);
      o.screen_first_velocity = false;
      const an::ValidatedFlutterResult all = an::validated_flutter(x.model.structure, x.model.table, sw, o);
      test_validated_flutter::print_attempts(r);
      CHECK(r.validated == accept);
      CHECK(all.validated == accept);
      REQUIRE(r.attempts.size() == all.attempts.size());
      CHECK(r.attempt == all.attempt);
      CHECK(r.flutter_speed == all.flutter_speed);
      CHECK(r.flutter_frequency == all.flutter_frequency);
      CHECK(r.fit.approximation.R == all.fit.approximation.R);
      CHECK(r.state_space.roots == all.state_space.roots);
      for (std::size_t i = 0; i < r.attempts.size(); ++i) {
        const an::FitAttempt &a = r.attempts[i], &b = all.attempts[i];
        CAPTURE(i, a.note, b.note);
        CHECK(b.swept);
        CHECK(a.accepted == b.accepted);
        if (!a.swept) {
          ++screened;
          CHECK(accept);  // when nothing is accepted every attempt is swept in the end
          CHECK_FALSE(b.accepted);
          CHECK(a.note.find("(seen at the first velocity; not swept)") != std::string::npos);
          CHECK(std::isnan(a.speed_difference));
          // what rejected it at the first velocity holds in the full sweep too
          CHECK(a.unstable_at_start == b.unstable_at_start);
          if (a.modes_outside + a.spurious_roots > 0) CHECK(b.modes_outside + b.spurious_roots > 0);
        } else {
          CHECK(a.note == b.note);
          CHECK(a.speed_difference == b.speed_difference);
        }
      }
    }
  }
  CHECK(screened >= 2);
}
