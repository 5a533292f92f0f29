// Tests of ase/flutter/continuation.hpp: the sweep of selected branches by continuation
// against the full sweep (flutter_sweep, every_point) of the same branches on several
// models: the roots of the tracked rows, every crossing of those rows (kind, branch,
// onset, point, refined speed and frequency); a forced-doubt case; statuses and bad input.
#include "support/catch.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "ase/flutter/continuation.hpp"
#include "flutter/flutter_models.hpp"
#include "../../bench/synthetic_plant.hpp"  // the benchmarks' plant, at a small size

namespace fl = ase::flutter;

namespace test_continuation {
using cd = std::complex<double>;

// Two modes given by their roots as functions of V, hidden by a fixed similarity.
inline Eigen::MatrixXd two_modes(cd la, cd lb) {
  Eigen::Matrix4d J = Eigen::Matrix4d::Zero();
  J(0, 0) = J(1, 1) = la.real();
  J(0, 1) = la.imag();
  J(1, 0) = -la.imag();
  J(2, 2) = J(3, 3) = lb.real();
  J(2, 3) = lb.imag();
  J(3, 2) = -lb.imag();
  Eigen::Matrix4d T;
  T << 1, 0.2, 0.1, 0, 0.1, 1, 0, 0.3, 0, 0.2, 1, 0.1, 0.3, 0, 0.2, 1;
  return T * J * T.inverse();
}

// The continuation b against the full sweep a of the same system: every tracked row is a
// row of a (the same root at the first velocity) with the same roots to 1e-10 of the
// largest root, and the crossings of those rows are b's (kind, branch, onset, point,
// refined speed and frequency). Returns the number of crossings compared.
inline size_t require_same_branches(const fl::FlutterSweep& a, const fl::BranchSweep& b, double tol = 1e-10) {
  REQUIRE(a.status != ase::Status::not_finite);
  REQUIRE(b.roots.cols() == a.roots.cols());
  const double scale = a.roots.cwiseAbs().maxCoeff();
  std::map<Eigen::Index, Eigen::Index> row_of;  // a's row -> b's row
  for (Eigen::Index i = 0; i < b.roots.rows(); ++i) {
    Eigen::Index r = -1;
    for (Eigen::Index j = 0; j < a.roots.rows(); ++j)
      if (std::abs(a.roots(j, 0) - b.roots(i, 0)) <= 1e-12 * scale) r = j;
    INFO("tracked branch " << i << " at V_0: " << b.roots(i, 0));
    REQUIRE(r >= 0);
    const double d = (a.roots.row(r) - b.roots.row(i)).cwiseAbs().maxCoeff();
    INFO("full-sweep row " << r << ": max |difference| " << d << ", largest root " << scale);
    CHECK(d <= tol * scale);
    row_of[r] = i;
  }
  std::vector<fl::Crossing> expect;
  for (const fl::Crossing& c : a.crossings)
    if (row_of.count(c.branch)) expect.push_back(c);
  REQUIRE(b.crossings.size() == expect.size());
  for (size_t q = 0; q < expect.size(); ++q) {
    const fl::Crossing& x = expect[q];
    INFO("crossing " << q << " at " << x.speed());
    // the same crossing: on the same branch at the same point (crossings at one speed
    // may come in either order)
    size_t u = 0;
    while (u < b.crossings.size() &&
           !(b.crossings[u].branch == row_of[x.branch] && b.crossings[u].point == x.point && b.crossings[u].kind == x.kind))
      ++u;
    REQUIRE(u < b.crossings.size());
    const fl::Crossing& y = b.crossings[u];
    CHECK(y.kind == x.kind);
    CHECK(y.onset == x.onset);
    CHECK(y.branch == row_of[x.branch]);
    CHECK(y.point == x.point);
    CHECK(y.refine_status == x.refine_status);
    CHECK_THAT(y.velocity, ase_test::WithinRel(x.velocity, 1e-8));
    CHECK_THAT(y.speed(), ase_test::WithinRel(x.speed(), 1e-9));
    if (x.kind == fl::CrossingKind::flutter) CHECK_THAT(y.omega(), ase_test::WithinRel(x.omega(), 1e-8));
  }
  return expect.size();
}
}  // namespace test_continuation

using test_continuation::cd;

TEST_CASE("continuation: typical section, the two structural branches and a seeded divergence root",
          "[flutter][continuation]") {
  const ase_test::Section s;
  const ase_test::LagFit f = ase_test::four_lags();
  auto sys = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  const fl::FlutterSweep a = fl::flutter_sweep(sys, ase_test::section_case());
  fl::BranchSelection sel;
  sel.lowest = 2;
  sel.seeds = {cd(-0.02, 0.0)};  // the real aerodynamic root that diverges at 2 sqrt 2
  const fl::BranchSweep b = fl::flutter_sweep_branches(sys, ase_test::section_case(), sel);
  REQUIRE(b.status == ase::Status::ok);
  REQUIRE(b.roots.rows() == 3);
  // rows: the lowest frequencies in increasing order, then the seed
  CHECK(b.roots(0, 0).imag() > 0);
  CHECK(b.roots(0, 0).imag() < b.roots(1, 0).imag());
  CHECK(b.roots(2, 0).imag() == 0.0);
  CHECK(test_continuation::require_same_branches(a, b) == 2);  // flutter and divergence
  const Eigen::Index i = b.first();
  REQUIRE(i >= 0);
  CHECK(std::abs(b.crossings[size_t(i)].speed() / 2.18391496 - 1) < 2e-3);  // exact k-method
  const Eigen::Index d = b.first(fl::CrossingKind::divergence);
  REQUIRE(d >= 0);
  CHECK_THAT(b.crossings[size_t(d)].speed(), ase_test::WithinRel(2 * std::sqrt(2.0), 1e-9));
  // cheap: a full decomposition at the first velocity and at few others
  CHECK(b.full_points >= 1);
  CHECK(b.full_points <= 3);
  CHECK(b.vector_points == b.full_points);
  REQUIRE(b.doubts.size() == size_t(b.full_points));
  CHECK(b.doubts[0].point == 0);
  CHECK(b.doubts[0].reason == fl::DoubtReason::first_point);
  CHECK(b.factorizations >= 3 * (b.roots.cols() - b.full_points));
  // keep_vectors: unit eigenvectors of the tracked roots, in row order
  fl::SweepOptions kv;
  kv.keep_vectors = true;
  kv.refine = false;
  const fl::BranchSweep v = fl::flutter_sweep_branches(sys, ase_test::section_case(), sel, kv);
  REQUIRE(v.vectors.size() == size_t(v.roots.cols()));
  for (Eigen::Index k = 0; k < v.roots.cols(); k += 7) {
    const Eigen::MatrixXd A = sys(v.conditions[size_t(k)]);
    for (Eigen::Index r = 0; r < 3; ++r) {
      const Eigen::VectorXcd x = v.vectors[size_t(k)].col(r);
      CHECK_THAT(x.norm(), ase_test::WithinRel(1.0, 1e-12));
      CHECK((A.cast<cd>() * x - v.roots(r, k) * x).norm() <= 1e-12 * A.norm());
    }
  }
}

TEST_CASE("continuation: synthetic plant (bench_large's, 48 states, strong coupling), the 10 lowest branches",
          "[flutter][continuation]") {
  const ase_bench::SyntheticPlant p(20, 8, 30.0, 0.3);
  fl::SweepCase c;
  c.velocities.resize(2);
  c.velocities << 1.0, 40.0;
  c.n_dev = 99;
  c.density = 0.02;
  const fl::FlutterSweep a = fl::flutter_sweep(p, c);
  fl::BranchSelection sel;
  sel.lowest = 10;
  const fl::BranchSweep b = fl::flutter_sweep_branches(p, c, sel);
  CHECK(test_continuation::require_same_branches(a, b) >= 1);
  CHECK(b.full_points < b.roots.cols() / 4);
  // the rows are the 10 lowest frequencies at V_0
  std::vector<double> w;
  for (Eigen::Index j = 0; j < a.roots.rows(); ++j)
    if (a.roots(j, 0).imag() > 0) w.push_back(a.roots(j, 0).imag());
  std::sort(w.begin(), w.end());
  for (Eigen::Index i = 0; i < 10; ++i) CHECK_THAT(b.roots(i, 0).imag(), ase_test::WithinRel(w[size_t(i)], 1e-12));
  // refinements in parallel: identical
  fl::SweepOptions o3;
  o3.threads = 3;
  const fl::BranchSweep b3 = fl::flutter_sweep_branches(p, c, sel, o3);
  CHECK((b3.roots - b.roots).cwiseAbs().maxCoeff() == 0.0);
  REQUIRE(b3.crossings.size() == b.crossings.size());
  for (size_t q = 0; q < b.crossings.size(); ++q) CHECK(b3.crossings[q].speed() == b.crossings[q].speed());
}

TEST_CASE("continuation: crossing frequencies, and rigid-body zero roots with an uncoupled mode",
          "[flutter][continuation]") {
  // mode A: w = 10, Re = 0.1 (V - 30.5): flutter at 30.5; mode B's frequency crosses 10 there
  auto crossing = [](const ase::FlightCondition& c) {
    const double V = c.velocity;
    return test_continuation::two_modes(cd(0.1 * (V - 30.5), 10.0), cd(-0.5, 5.0 + 5.0 * V / 30.5));
  };
  fl::SweepCase sc;
  sc.velocities.resize(2);
  sc.velocities << 20, 40;
  sc.n_dev = 40;
  sc.density = 1;
  fl::BranchSelection two;
  two.lowest = 2;
  const fl::BranchSweep b = fl::flutter_sweep_branches(crossing, sc, two);
  CHECK(test_continuation::require_same_branches(fl::flutter_sweep(crossing, sc), b) == 1);
  REQUIRE(b.crossings.size() == 1);
  CHECK_THAT(b.crossings[0].speed(), ase_test::WithinAbs(30.5, 1e-10));
  CHECK_THAT(b.roots(b.crossings[0].branch, 0).imag(), ase_test::WithinAbs(10.0, 1e-12));
  CHECK(b.full_points == 1);

  // the section with a rigid-body mode (double zero root) and an uncoupled mode at 0.7
  const ase_test::Section s;
  const ase_test::LagFit f = ase_test::four_lags();
  auto free_free = [&](const ase::FlightCondition& c) {
    const Eigen::MatrixXd A = ase_test::section_A(s, f, c.velocity, c.density);
    const Eigen::Index n = A.rows() + 4;
    auto idx = [&](Eigen::Index i) { return i < 2 ? i : (i < 4 ? i + 2 : i + 4); };
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      for (Eigen::Index j = 0; j < A.cols(); ++j) B(idx(i), idx(j)) = A(i, j);
    B(2, 6) = 1;
    B(3, 7) = 1;
    B(7, 3) = -0.7 * 0.7;
    return B;
  };
  const fl::FlutterSweep a = fl::flutter_sweep(free_free, ase_test::section_case());
  fl::BranchSelection three;
  three.lowest = 3;  // plunge, the uncoupled mode, pitch: not the zero roots
  const fl::BranchSweep r = fl::flutter_sweep_branches(free_free, ase_test::section_case(), three);
  CHECK(test_continuation::require_same_branches(a, r) == 1);
  CHECK_THAT(r.roots(1, 0).imag(), ase_test::WithinRel(0.7, 1e-12));
  for (Eigen::Index i = 0; i < 3; ++i) CHECK(std::abs(r.roots(i, 0)) > 0.3);
  // the 8 roots of the section plus 4: 3 oscillatory pairs and no more
  three.lowest = 4;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(free_free, ase_test::section_case(), three),
                      ASE_CONTAINS("selection.lowest") && ASE_CONTAINS("3 oscillatory roots"));
}

#if __has_include("ase/models/strip_wing.hpp") && __has_include("ase/statespace/plant.hpp") && \
    __has_include("ase/rfa/fitter.hpp")
#include "ase/models/strip_wing.hpp"
#include "ase/statespace/plant.hpp"
#include "support/models_fixture.hpp"
#include "support/rfa_fit.hpp"

TEST_CASE("continuation: strip-theory wing, the 4 lowest branches", "[flutter][continuation][pipeline]") {
  const ase::models::StripWingParams p;
  const ase::models::ModelData m = ase::models::strip_wing(p, Eigen::VectorXd::LinSpaced(31, 0.0, 1.5));
  ase::rfa::MinimumStateOptions mso;  // test_pk's fit of the same table
  mso.tolerance = 1e-5;
  mso.max_iterations = 200;
  const auto fit = ase_test::fit_minimum_state(m.table, 6, {}, mso);
  // the iteration creeps: its estimated remaining decrease is above 1e-5 of the error after
  // 200 iterations, so it reports not_converged; the comparison uses the fit as it is
  REQUIRE((fit.status == ase::Status::ok || fit.status == ase::Status::not_converged));
  auto sys = [&](const ase::FlightCondition& fc) {
    return Eigen::MatrixXd(ase::statespace::aeroelastic_plant(m.structure, fit.approximation, fc).ss.A);
  };
  fl::SweepCase c;
  c.velocities = Eigen::VectorXd::LinSpaced(8, 60.0, 200.0);
  c.n_dev = 8;
  c.density = p.density;
  c.semichord = m.semichord;
  const fl::FlutterSweep a = fl::flutter_sweep(sys, c);
  REQUIRE(a.first() >= 0);
  fl::BranchSelection sel;
  sel.lowest = 4;
  const fl::BranchSweep b = fl::flutter_sweep_branches(sys, c, sel);
  // the roots reach 1900 rad/s (lag states) and the matrix is far from normal; the
  // reference is a long double decomposition at every 8th point (independent of both)
  CHECK(test_continuation::require_same_branches(a, b) >= 1);
  const double scale = a.roots.cwiseAbs().maxCoeff();
  double err_cont = 0, err_full = 0, err_schur = 0;
  for (Eigen::Index k = 0; k < b.roots.cols(); k += 8) {
    using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
    const Eigen::EigenSolver<MatL> el(MatL(sys(b.conditions[size_t(k)]).cast<long double>()), false);
    REQUIRE(el.info() == Eigen::Success);
    // the continuation's own kind of decomposition: an unbalanced real Schur form in double
    const Eigen::EigenSolver<Eigen::MatrixXd> ed(sys(b.conditions[size_t(k)]), false);
    REQUIRE(ed.info() == Eigen::Success);
    for (Eigen::Index i = 0; i < b.roots.rows(); ++i) {
      long double best = std::numeric_limits<long double>::infinity();
      std::complex<long double> exact;
      for (Eigen::Index j = 0; j < el.eigenvalues().size(); ++j) {
        const std::complex<long double> l = el.eigenvalues()(j);
        const std::complex<long double> bl(b.roots(i, k).real(), b.roots(i, k).imag());
        if (std::abs(l - bl) < best) {
          best = std::abs(l - bl);
          exact = l;
        }
      }
      err_cont = std::max(err_cont, double(best));
      double e_full = std::numeric_limits<double>::infinity();  // the full sweep's nearest root
      for (Eigen::Index j = 0; j < a.roots.rows(); ++j)
        e_full = std::min(e_full, double(std::abs(std::complex<long double>(a.roots(j, k).real(), a.roots(j, k).imag()) - exact)));
      err_full = std::max(err_full, e_full);
      double e_schur = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < ed.eigenvalues().size(); ++j)
        e_schur = std::min(e_schur, double(std::abs(std::complex<long double>(ed.eigenvalues()(j).real(),
                                                                              ed.eigenvalues()(j).imag()) - exact)));
      err_schur = std::max(err_schur, e_schur);
    }
  }
  INFO("largest error against long double: continuation " << err_cont << ", full sweep " << err_full
                                                          << ", Eigen's unbalanced Schur form " << err_schur
                                                          << ", largest root " << scale);
  // measured: continuation 8.7e-10, Eigen's unbalanced Schur form 1.3e-9 (without the polish
  // solve, ContinuationOptions::polish = 0: 4e-7 for the continuation, the Rayleigh quotient
  // being first-order in the vector); the full sweep 1.3e-12 on the LAPACK backend (dgeev
  // balances the matrix first), 1.3e-9 on the Eigen backend
  CHECK(err_cont <= 1e-11 * scale);
  CHECK(err_full <= 1e-11 * scale);
  CHECK(err_cont <= 3 * err_schur + 1e-14 * scale);
  REQUIRE(b.first() >= 0);
  CHECK_THAT(b.crossings[size_t(b.first())].speed(),
             ase_test::WithinRel(a.crossings[size_t(a.first())].speed(), 1e-9));
  CHECK(b.full_points < b.roots.cols() / 4);
}
#endif

TEST_CASE("continuation: a frequency coalescence forces full decompositions and still matches",
          "[flutter][continuation]") {
  // equal damping, frequencies crossing on a parabola: a double root at V = 30.5 (a sweep
  // point), both branches flutter at V = 32
  auto coalescing = [](const ase::FlightCondition& c) {
    const double V = c.velocity, x = V / 30.5;
    return test_continuation::two_modes(cd(0.1 * (V - 32.0), 10.0), cd(0.1 * (V - 32.0), 5.0 + 5.0 * x * x));
  };
  fl::SweepCase sc;
  sc.velocities.resize(2);
  sc.velocities << 20, 40;
  sc.n_dev = 40;
  sc.density = 1;
  fl::BranchSelection two;
  two.lowest = 2;
  const fl::BranchSweep b = fl::flutter_sweep_branches(coalescing, sc, two);
  REQUIRE(b.status == ase::Status::ok);
  CHECK(test_continuation::require_same_branches(fl::flutter_sweep(coalescing, sc), b) == 2);
  CHECK(b.full_points >= 2);
  bool coalesced = false;
  for (const fl::ContinuationDoubt& d : b.doubts)
    if (d.reason == fl::DoubtReason::coalescence) {
      coalesced = true;
      CHECK_THAT(b.conditions[size_t(d.point)].velocity, ase_test::WithinAbs(30.5, 1e-12));
    }
  CHECK(coalesced);
  CHECK(std::string(fl::to_string(fl::DoubtReason::coalescence)) == "coalescence");
  // the constant-frequency branch keeps its frequency through the coalescence
  Eigen::Index br = b.roots(0, 0).imag() > b.roots(1, 0).imag() ? 0 : 1;
  CHECK((b.roots.row(br).imag().array() - 10.0).abs().maxCoeff() < 1e-9);
  for (const fl::Crossing& c : b.crossings) CHECK_THAT(c.speed(), ase_test::WithinAbs(32.0, 1e-9));
}

TEST_CASE("continuation: statuses and bad input name the argument", "[flutter][continuation]") {
  const ase_test::Section s;
  const ase_test::LagFit f = ase_test::four_lags();
  auto sys = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  const fl::SweepCase sc = ase_test::section_case(2);
  fl::BranchSelection sel;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel), ASE_CONTAINS("'selection'"));
  sel.lowest = -1;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel), ASE_CONTAINS("selection.lowest"));
  sel.lowest = 3;  // the section has 2 oscillatory pairs
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel),
                      ASE_CONTAINS("selection.lowest") && ASE_CONTAINS("2 oscillatory roots"));
  sel.lowest = 1;
  sel.seeds = {cd(0.0, 0.39)};  // the lowest root again
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel), ASE_CONTAINS("selection.seeds"));
  sel.seeds = {cd(std::numeric_limits<double>::quiet_NaN(), 0.0)};
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel), ASE_CONTAINS("selection.seeds"));
  sel.seeds.clear();
  fl::SweepOptions o;
  o.threads = 0;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel, o), ASE_CONTAINS("options.threads"));
  fl::ContinuationOptions co;
  co.max_iterations = 0;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel, {}, co), ASE_CONTAINS("continuation.max_iterations"));
  co = {};
  co.residual_tol = 0;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel, {}, co), ASE_CONTAINS("continuation.residual_tol"));
  co = {};
  co.mac_min = 1.5;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel, {}, co), ASE_CONTAINS("continuation.mac_min"));
  co = {};
  co.polish = -1;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel, {}, co), ASE_CONTAINS("continuation.polish"));
  co = {};
  co.candidates = 0;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel, {}, co), ASE_CONTAINS("continuation.candidates"));
  co = {};
  co.step_tol = 0;
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(sys, sc, sel, {}, co), ASE_CONTAINS("continuation.step_tol"));
  // an empty system matrix, one that changes size, or becomes non-finite
  auto empty = [](const ase::FlightCondition&) { return Eigen::MatrixXd(0, 0); };
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(empty, sc, sel), ASE_CONTAINS("'system'"));
  auto grows = [&](const ase::FlightCondition& c) {
    return c.velocity > 1.0 ? Eigen::MatrixXd::Identity(3, 3) : Eigen::MatrixXd(sys(c));
  };
  REQUIRE_THROWS_WITH(fl::flutter_sweep_branches(grows, sc, sel), ASE_CONTAINS("'system'"));
  auto nan_at = [&](const ase::FlightCondition& c) {
    Eigen::MatrixXd A = sys(c);
    if (c.velocity > 1.4) A(5, 5) = std::numeric_limits<double>::quiet_NaN();
    return A;
  };
  const fl::BranchSweep bad = fl::flutter_sweep_branches(nan_at, sc, sel);
  CHECK(bad.status == ase::Status::not_finite);
  CHECK(bad.roots.size() == 0);
  CHECK_THAT(bad.message, ASE_CONTAINS("flutter_sweep_branches") && ASE_CONTAINS("not finite"));
  // no crossing in range: status no_crossing, the roots are there
  fl::SweepCase low = sc;
  low.velocities = Eigen::VectorXd::LinSpaced(3, 0.5, 1.0);
  const fl::BranchSweep none = fl::flutter_sweep_branches(sys, low, sel);
  CHECK(none.status == ase::Status::no_crossing);
  CHECK(none.roots.allFinite());
  CHECK(none.crossings.empty());
}
