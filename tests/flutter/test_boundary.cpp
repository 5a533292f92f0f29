// Tests of ase/flutter/boundary.hpp: velocities (5.19), interpolation (5.20)-(5.24),
// the sweep with branch tracking, neutral roots, matched point, threads (identical
// results for any thread count), several cases at once, the eigenvector correlations.
#include "support/catch.hpp"

#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "ase/flutter/boundary.hpp"
#include "ase/models/rational_model.hpp"
#include "ase/statespace/plant.hpp"
#include "flutter/flutter_models.hpp"

using cd = std::complex<double>;
namespace fl = ase::flutter;

using ase_test::four_lags;
using ase_test::section_case;

namespace {
// Two modes given by their roots as functions of V, hidden by a fixed similarity.
Eigen::MatrixXd two_modes(cd la, cd lb) {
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
}  // namespace

TEST_CASE("sweep velocities (5.19) with V_m for q_m", "[flutter][boundary]") {
  Eigen::VectorXd major(3);
  major << 100, 200, 400;
  const Eigen::VectorXd v = fl::sweep_velocities(major, 4);
  REQUIRE(v.size() == 2 * 4 + 1);
  CHECK(v(0) == 100);
  CHECK(v(1) == 125);
  CHECK(v(4) == 200);
  CHECK(v(5) == 250);
  CHECK(v(8) == 400);
  CHECK(fl::sweep_velocities(major.head(1), 3).size() == 1);
  REQUIRE_THROWS_WITH(fl::sweep_velocities(major, 0), ASE_CONTAINS("argument 'n_dev'"));
  Eigen::VectorXd bad(2);
  bad << 2, 1;
  REQUIRE_THROWS_WITH(fl::sweep_velocities(bad, 2), ASE_CONTAINS("strictly increasing"));
  bad << -1, 1;
  REQUIRE_THROWS_WITH(fl::sweep_velocities(bad, 2), ASE_CONTAINS("positive"));
}

TEST_CASE("quadratic interpolation (5.21)-(5.24) is exact on quadratics", "[flutter][boundary]") {
  // V(z) = 2 + 3 z + 0.5 z^2, w(z) = 7 - z + 4 z^2
  const double z[3] = {-0.3, -0.1, 0.2};
  double V[3];
  cd l[3];
  for (int i = 0; i < 3; ++i) {
    V[i] = 2 + 3 * z[i] + 0.5 * z[i] * z[i];
    l[i] = cd(z[i], 7 - z[i] + 4 * z[i] * z[i]);
  }
  double Vf = 0, wf = 0;
  REQUIRE(fl::interpolate_crossing(V, l, Vf, wf));
  CHECK_THAT(Vf, ase_test::WithinAbs(2.0, 1e-14));
  CHECK_THAT(wf, ase_test::WithinAbs(7.0, 1e-14));  // the printed (5.24) denominator would not give 7
  l[1] = l[0];
  CHECK_FALSE(fl::interpolate_crossing(V, l, Vf, wf));
}

TEST_CASE("typical section: state-space flutter within 0.2 % of the exact value, divergence at 2 sqrt 2",
          "[flutter][boundary]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  auto sys = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  const fl::FlutterSweep sw = fl::flutter_sweep(sys, section_case());
  REQUIRE(sw.status == ase::Status::ok);
  const Eigen::Index i = sw.first();
  REQUIRE(i >= 0);
  const fl::Crossing& c = sw.crossings[size_t(i)];
  CHECK(c.kind == fl::CrossingKind::flutter);
  CHECK(c.loop == fl::Loop::open);
  CHECK(c.quadratic);
  CHECK(c.refine_status == ase::Status::ok);
  const ase_test::ExactFlutter ex = ase_test::exact_flutter(s, c.speed(), c.omega() / c.speed());
  REQUIRE(ex.converged);
  CHECK_THAT(ex.V, ase_test::WithinRel(2.18391496, 1e-8));  // the models' reference solver
  CHECK(std::abs(c.speed() / ex.V - 1) < 2e-3);
  CHECK(std::abs(c.omega() / ex.omega - 1) < 2e-3);
  // quadratic interpolation on a 0.05 grid is close to the refined crossing
  CHECK(std::abs(c.velocity / c.velocity_refined - 1) < 1e-4);
  CHECK(std::abs(c.frequency / c.frequency_refined - 1) < 1e-3);
  // divergence of the section: q_D = K_a / (4 pi (a + 1/2)) -> V_D = 2 sqrt 2 (C(0) = 1 exactly)
  const Eigen::Index d = sw.first(fl::CrossingKind::divergence);
  REQUIRE(d >= 0);
  CHECK_THAT(sw.crossings[size_t(d)].speed(), ase_test::WithinRel(2 * std::sqrt(2.0), 1e-9));
  CHECK(sw.crossings[size_t(d)].frequency == 0.0);
  // every flutter crossing is on a branch with Im > 0 (one report per pair)
  for (const auto& x : sw.crossings)
    if (x.kind == fl::CrossingKind::flutter) CHECK(sw.roots(x.branch, x.point).imag() > 0);
}

TEST_CASE("threaded sweep is identical to the serial one", "[flutter][boundary]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  auto sys = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  fl::SweepOptions o1, o3;
  o3.threads = 3;
  const auto a = fl::flutter_sweep(sys, section_case(4), o1);
  const auto b = fl::flutter_sweep(sys, section_case(4), o3);
  REQUIRE(a.roots.cols() == b.roots.cols());
  CHECK((a.roots - b.roots).cwiseAbs().maxCoeff() == 0.0);
  REQUIRE(a.crossings.size() == b.crossings.size());
  for (size_t i = 0; i < a.crossings.size(); ++i) {
    CHECK(a.crossings[i].velocity == b.crossings[i].velocity);
    CHECK(a.crossings[i].velocity_refined == b.crossings[i].velocity_refined);
    CHECK(a.crossings[i].branch == b.crossings[i].branch);
  }
  fl::SweepOptions bad;
  bad.threads = 0;
  REQUIRE_THROWS_WITH(fl::flutter_sweep(sys, section_case(), bad), ASE_CONTAINS("options.threads"));
}

TEST_CASE("rigid-body zero roots and uncoupled modes give no false crossings", "[flutter][boundary]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  // add a rigid-body mode (no stiffness, no aerodynamics) and an uncoupled undamped mode
  auto sys = [&](const ase::FlightCondition& c) {
    const Eigen::MatrixXd A = ase_test::section_A(s, f, c.velocity, c.density);
    const Eigen::Index nl = A.rows() - 4, n = 8 + nl;
    // old order [h a h' a' lags] -> new [h a r u h' a' r' u' lags]
    const Eigen::Index map[] = {0, 1, 4, 5};
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, n);
    auto idx = [&](Eigen::Index i) { return i < 2 ? i : (i < 4 ? i + 2 : i + 4); };
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      for (Eigen::Index j = 0; j < A.cols(); ++j) B(idx(i), idx(j)) = A(i, j);
    (void)map;
    B(2, 6) = 1;  // r' = r'
    B(3, 7) = 1;
    B(7, 3) = -0.7 * 0.7;  // uncoupled mode at 0.7 (inside the flutter range of frequencies)
    return B;
  };
  const auto sw = fl::flutter_sweep(sys, section_case());
  const auto ref = fl::flutter_sweep(
      [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); },
      section_case());
  REQUIRE(sw.crossings.size() == ref.crossings.size());
  for (size_t i = 0; i < sw.crossings.size(); ++i) {
    CHECK(sw.crossings[i].kind == ref.crossings[i].kind);
    CHECK_THAT(sw.crossings[i].speed(), ase_test::WithinRel(ref.crossings[i].speed(), 1e-8));
  }
  // the same with the neutral bands switched off shows why they are needed
  fl::SweepOptions raw;
  raw.damping_tol = 0;
  raw.zero_tol = 0;
  raw.refine = false;
  const auto noisy = fl::flutter_sweep(sys, section_case(), raw);
  CHECK(noisy.crossings.size() >= sw.crossings.size());
}

TEST_CASE("crossing branches: tracking follows them, index-based tracking mixes them",
          "[flutter][boundary]") {
  // mode A: w = 10, Re = 0.1 (V - 30.5): flutter at 30.5 exactly
  // mode B: w = 5 + 5 V / 30.5 crosses w_A at V = 30.5 too; well damped
  auto sys = [](const ase::FlightCondition& c) {
    const double V = c.velocity;
    return two_modes(cd(0.1 * (V - 30.5), 10.0), cd(-0.5, 5.0 + 5.0 * V / 30.5));
  };
  fl::SweepCase sc;
  sc.velocities.resize(2);
  sc.velocities << 20, 40;
  sc.n_dev = 20;
  sc.density = 1;
  fl::SweepOptions o;
  o.refine = false;
  const auto tracked = fl::flutter_sweep(sys, sc, o);
  REQUIRE(tracked.crossings.size() == 1);
  CHECK_THAT(tracked.crossings[0].velocity, ase_test::WithinAbs(30.5, 1e-10));
  CHECK_THAT(tracked.crossings[0].frequency, ase_test::WithinAbs(10.0, 1e-10));
  // the branch keeps its frequency through the crossing
  const Eigen::Index br = tracked.crossings[0].branch;
  CHECK((tracked.roots.row(br).imag().array() - 10.0).abs().maxCoeff() < 1e-10);
  o.track = false;
  const auto indexed = fl::flutter_sweep(sys, sc, o);
  REQUIRE(indexed.first() >= 0);
  const auto& wrong = indexed.crossings[size_t(indexed.first())];
  CHECK(std::abs(wrong.velocity - 30.5) > 0.2);  // mixed branches: wrong speed
}

TEST_CASE("hump mode: onset and recovery are both reported; closed loop is labelled",
          "[flutter][boundary]") {
  auto sys = [](const ase::FlightCondition& c) {
    const double V = c.velocity;
    return two_modes(cd(0.05 - 0.002 * (V - 50) * (V - 50), 8.0), cd(-1.0 - 0.01 * V, 3.0));
  };
  fl::SweepCase sc;
  sc.velocities.resize(3);
  sc.velocities << 20, 50, 80;
  sc.n_dev = 15;
  sc.density = 1;
  sc.loop = fl::Loop::closed;
  const auto sw = fl::flutter_sweep(sys, sc);
  REQUIRE(sw.crossings.size() == 2);
  const double r = std::sqrt(0.05 / 0.002);
  CHECK(sw.crossings[0].onset);
  CHECK_FALSE(sw.crossings[1].onset);
  CHECK_THAT(sw.crossings[0].speed(), ase_test::WithinAbs(50 - r, 1e-8));
  CHECK_THAT(sw.crossings[1].speed(), ase_test::WithinAbs(50 + r, 1e-8));
  CHECK(sw.crossings[0].loop == fl::Loop::closed);
  CHECK(std::string(fl::to_string(sw.crossings[0].loop)) == "closed");
}

TEST_CASE("matched point: density and Mach per velocity", "[flutter][boundary]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  auto sys = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  fl::SweepCase sc = section_case(5);
  sc.density_at = [](double V) { return 1.0 + 0.05 * V; };
  sc.mach_at = [](double V) { return V / 10.0; };
  const auto sw = fl::flutter_sweep(sys, sc);
  for (const auto& c : sw.conditions) {
    CHECK_THAT(c.density, ase_test::WithinAbs(1.0 + 0.05 * c.velocity, 1e-15));
    CHECK_THAT(c.mach, ase_test::WithinAbs(c.velocity / 10.0, 1e-15));
  }
  const Eigen::Index i = sw.first();
  REQUIRE(i >= 0);
  const auto& x = sw.crossings[size_t(i)];
  CHECK_THAT(x.condition.density, ase_test::WithinAbs(1.0 + 0.05 * x.speed(), 1e-15));
  // the refined point is neutral at its own matched density
  const auto r = fl::roots(sys(x.condition));
  double best = 1e9;
  for (Eigen::Index j = 0; j < r.values.size(); ++j)
    best = std::min(best, std::abs(r.values(j) - cd(0.0, x.omega())));
  CHECK(best < 1e-8);
  // a denser matched atmosphere flutters earlier than the constant rho = 1 case
  const auto base = fl::flutter_sweep(sys, section_case(5));
  CHECK(x.speed() < base.crossings[size_t(base.first())].speed());
}

TEST_CASE("sweep statuses and bad systems", "[flutter][boundary]") {
  auto stable = [](const ase::FlightCondition&) { return two_modes(cd(-1, 2), cd(-2, 5)); };
  const auto sw = fl::flutter_sweep(stable, section_case(2));
  CHECK(sw.status == ase::Status::no_crossing);
  CHECK(sw.crossings.empty());
  CHECK(sw.first() == -1);
  auto nan = [](const ase::FlightCondition& c) {
    Eigen::MatrixXd A = two_modes(cd(-1, 2), cd(-2, 5));
    if (c.velocity > 2) A(0, 0) = std::nan("");
    return A;
  };
  const auto bad = fl::flutter_sweep(nan, section_case(2));
  CHECK(bad.status == ase::Status::not_finite);
  CHECK(bad.message.find("V = ") != std::string::npos);
  auto grows = [](const ase::FlightCondition& c) {
    return Eigen::MatrixXd(Eigen::MatrixXd::Identity(c.velocity > 2 ? 3 : 2, c.velocity > 2 ? 3 : 2));
  };
  REQUIRE_THROWS_WITH(fl::flutter_sweep(grows, section_case(2)), ASE_CONTAINS("one size"));
  fl::SweepCase sc = section_case(2);
  sc.density = 0;
  REQUIRE_THROWS_WITH(fl::flutter_sweep(stable, sc), ASE_CONTAINS("density"));
}

TEST_CASE("crossing refinement (core/bracketing.hpp): exact on a linear Re λ, failures are a status",
          "[flutter][boundary]") {
  // Re λ = V - 1.5 exactly (a rotation block plus V - 1.5): the crossing is V = 1.5, ω = 2,
  // and regula falsi on a linear function lands on it in one step
  const auto sys = [](const ase::FlightCondition& fc) {
    Eigen::MatrixXd A(2, 2);
    A << fc.velocity - 1.5, 2.0, -2.0, fc.velocity - 1.5;
    return A;
  };
  fl::SweepCase c;
  c.velocities = Eigen::VectorXd::LinSpaced(3, 1.0, 2.2);
  c.n_dev = 4;
  c.density = 1.0;
  const fl::FlutterSweep s = fl::flutter_sweep(sys, c);
  REQUIRE(s.crossings.size() == 1);
  const fl::Crossing& x = s.crossings[0];
  CHECK(x.onset);
  REQUIRE(x.refine_status == ase::Status::ok);
  CHECK_THAT(x.velocity_refined, ase_test::WithinAbs(1.5, 1e-14));
  CHECK_THAT(x.frequency_refined, ase_test::WithinAbs(2.0, 1e-14));
  CHECK(x.speed() == x.velocity_refined);
  // a system that fails between the grid points: the refinement reports not_finite and
  // the crossing keeps its interpolated speed
  const Eigen::VectorXd grid = fl::sweep_velocities(c.velocities, c.n_dev);
  const auto broken = [&](const ase::FlightCondition& fc) {
    Eigen::MatrixXd A = sys(fc);
    bool on_grid = false;
    for (Eigen::Index k = 0; k < grid.size(); ++k) on_grid = on_grid || grid(k) == fc.velocity;
    if (!on_grid) A.setConstant(std::numeric_limits<double>::quiet_NaN());
    return A;
  };
  const fl::FlutterSweep b = fl::flutter_sweep(broken, c);
  REQUIRE(b.crossings.size() == 1);
  CHECK(b.crossings[0].refine_status == ase::Status::not_finite);
  CHECK(b.crossings[0].speed() == b.crossings[0].velocity);
  CHECK_THAT(b.crossings[0].velocity, ase_test::WithinAbs(1.5, 1e-12));  // (5.23) exact on a line
}

namespace test_boundary {
// Every field of two sweeps equal bit for bit (NaN-free data: == on doubles).
void require_identical(const fl::FlutterSweep& a, const fl::FlutterSweep& b) {
  REQUIRE(a.status == b.status);
  REQUIRE(a.roots.rows() == b.roots.rows());
  REQUIRE(a.roots.cols() == b.roots.cols());
  CHECK((a.roots.array() == b.roots.array()).all());
  CHECK((a.damping.array() == b.damping.array()).all());
  REQUIRE(a.vectors.size() == b.vectors.size());
  for (size_t k = 0; k < a.vectors.size(); ++k) CHECK((a.vectors[k].array() == b.vectors[k].array()).all());
  REQUIRE(a.crossings.size() == b.crossings.size());
  for (size_t i = 0; i < a.crossings.size(); ++i) {
    const fl::Crossing &x = a.crossings[i], &y = b.crossings[i];
    CHECK(x.kind == y.kind);
    CHECK(x.onset == y.onset);
    CHECK(x.branch == y.branch);
    CHECK(x.point == y.point);
    CHECK(x.velocity == y.velocity);
    CHECK(x.frequency == y.frequency);
    CHECK(x.quadratic == y.quadratic);
    CHECK(x.refine_status == y.refine_status);
    CHECK(x.velocity_refined == y.velocity_refined);
    CHECK(x.frequency_refined == y.frequency_refined);
    CHECK(x.condition.velocity == y.condition.velocity);
    CHECK(x.condition.density == y.condition.density);
  }
}
}  // namespace test_boundary

TEST_CASE("threads 1, 2, 3: roots, vectors and every crossing identical bit for bit",
          "[flutter][boundary][threads]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  auto sys = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  fl::SweepOptions o;
  o.keep_vectors = true;
  const fl::FlutterSweep ref = fl::flutter_sweep(sys, section_case(20), o);
  // the model has refined flutter and divergence crossings (checked against the exact
  // solution in the typical-section test above)
  REQUIRE(ref.first(fl::CrossingKind::flutter) >= 0);
  REQUIRE(ref.first(fl::CrossingKind::divergence) >= 0);
  for (const fl::Crossing& c : ref.crossings) CHECK(c.refine_status == ase::Status::ok);
  REQUIRE(ref.vectors.size() == size_t(ref.roots.cols()));
  for (int t : {2, 3, 7}) {
    INFO("threads = " << t);
    o.threads = t;
    test_boundary::require_identical(ref, fl::flutter_sweep(sys, section_case(20), o));
  }
  // crossing branches (tracking through a frequency coalescence) and index-based order
  auto crossing = [](const ase::FlightCondition& c) {
    const double V = c.velocity;
    return two_modes(cd(0.1 * (V - 30.5), 10.0), cd(-0.5, 5.0 + 5.0 * V / 30.5));
  };
  fl::SweepCase sc;
  sc.velocities.resize(2);
  sc.velocities << 20, 40;
  sc.n_dev = 40;
  sc.density = 1;
  for (bool track : {true, false}) {
    fl::SweepOptions p;
    p.track = track;
    const fl::FlutterSweep r1 = fl::flutter_sweep(crossing, sc, p);
    REQUIRE_FALSE(r1.crossings.empty());
    if (track) CHECK_THAT(r1.crossings[0].speed(), ase_test::WithinAbs(30.5, 1e-9));
    for (int t : {2, 3}) {
      p.threads = t;
      test_boundary::require_identical(r1, fl::flutter_sweep(crossing, sc, p));
    }
  }
}

TEST_CASE("flutter_sweeps: several cases at once equal one sweep per case", "[flutter][boundary][threads]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  auto sys = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  std::vector<fl::SweepCase> cases;
  for (double rho : {1.0, 0.8, 1.2}) {
    cases.push_back(section_case(8));
    cases.back().density = rho;
  }
  for (int t : {1, 2, 3, 4}) {
    fl::SweepOptions o;
    o.threads = t;
    const std::vector<fl::FlutterSweep> all = fl::flutter_sweeps(sys, cases, o);
    REQUIRE(all.size() == cases.size());
    for (size_t i = 0; i < cases.size(); ++i)
      test_boundary::require_identical(fl::flutter_sweep(sys, cases[i]), all[i]);
  }
  // a lower density flutters at a higher speed (q_f is fixed for a section at fixed mass ratio
  // only approximately; the ordering holds here)
  const auto all = fl::flutter_sweeps(sys, cases);
  REQUIRE(all[0].first() >= 0);
  REQUIRE(all[1].first() >= 0);
  CHECK(all[1].crossings[size_t(all[1].first())].speed() > all[0].crossings[size_t(all[0].first())].speed());
  CHECK(fl::flutter_sweeps(sys, std::vector<fl::SweepCase>{}).empty());
  fl::SweepOptions bad;
  bad.threads = 0;
  REQUIRE_THROWS_WITH(fl::flutter_sweeps(sys, cases, bad), ASE_CONTAINS("options.threads"));
}

TEST_CASE("a system that throws: the caller gets the exception of the first failing velocity",
          "[flutter][boundary][threads]") {
  auto sys = [](const ase::FlightCondition& c) -> Eigen::MatrixXd {
    ASE_THROW_UNLESS(c.velocity <= 2.0, "bad system at V = " << c.velocity);
    return two_modes(cd(-1, 2), cd(-2, 5));
  };
  std::string first;
  for (int t : {1, 2, 3}) {
    fl::SweepOptions o;
    o.threads = t;
    try {
      (void)fl::flutter_sweep(sys, section_case(4), o);
      FAIL("no exception");
    } catch (const ase::invalid_input& e) {
      if (t == 1) first = e.what();
      CHECK(std::string(e.what()) == first);
    }
  }
  const Eigen::VectorXd v = fl::sweep_velocities(section_case(4).velocities, 4);
  double v_first = 0;
  for (Eigen::Index k = 0; k < v.size() && v_first == 0; ++k)
    if (v(k) > 2.0) v_first = v(k);
  std::ostringstream os;
  os << "bad system at V = " << v_first;
  CHECK(first.find(os.str()) != std::string::npos);
}

TEST_CASE("mac_matrix equals mac() pairwise; branch_cost_mac equals branch_cost", "[flutter][boundary]") {
  std::srand(3u);
  // eigenvectors of a real matrix: real columns and conjugate pairs (the real product)
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(9, 9), B = A + 0.01 * Eigen::MatrixXd::Random(9, 9);
  Eigen::EigenSolver<Eigen::MatrixXd> ea(A), eb(B);
  const Eigen::MatrixXcd va = ea.eigenvectors(), vb = eb.eigenvectors();
  // general complex columns (the complex product), one of them zero
  Eigen::MatrixXcd ga = Eigen::MatrixXcd::Random(9, 5), gb = Eigen::MatrixXcd::Random(9, 4);
  ga.col(2).setZero();
  for (Eigen::Index rows : {Eigen::Index(0), Eigen::Index(4)}) {
    const Eigen::MatrixXd m = fl::mac_matrix(va, vb, rows), g = fl::mac_matrix(ga, gb, rows);
    REQUIRE(m.rows() == 9);
    REQUIRE(g.rows() == 5);
    REQUIRE(g.cols() == 4);
    double err = 0, errg = 0;
    for (Eigen::Index i = 0; i < 9; ++i)
      for (Eigen::Index j = 0; j < 9; ++j) err = std::max(err, std::abs(m(i, j) - fl::mac(va.col(i), vb.col(j), rows)));
    for (Eigen::Index i = 0; i < 5; ++i)
      for (Eigen::Index j = 0; j < 4; ++j) errg = std::max(errg, std::abs(g(i, j) - fl::mac(ga.col(i), gb.col(j), rows)));
    CHECK(err < 1e-14);
    CHECK(errg < 1e-14);
    CHECK(g.row(2).isZero(0.0));
  }
  REQUIRE_THROWS_WITH(fl::mac_matrix(va, ga.topRows(4)), ASE_CONTAINS("same rows"));
  const Eigen::VectorXcd la = ea.eigenvalues(), lb = eb.eigenvalues();
  const Eigen::MatrixXd c0 = fl::branch_cost(la, va, lb, vb), c1 = fl::branch_cost_mac(la, fl::mac_matrix(va, vb), lb);
  CHECK((c0 - c1).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(fl::assignment(c0) == fl::assignment(c1));
  fl::TrackingOptions no_vec;
  no_vec.vector_weight = 0;
  CHECK((fl::branch_cost(la, va, lb, vb, no_vec) - fl::branch_cost_mac(la, Eigen::MatrixXd(), lb)).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("vectors when_ambiguous: eigenvalues only where the order is clear, the crossings of every_point",
          "[flutter][boundary][threads]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  auto section = [&](const ase::FlightCondition& c) { return ase_test::section_A(s, f, c.velocity, c.density); };
  auto crossing = [](const ase::FlightCondition& c) {  // frequencies coalesce at V = 30.5
    const double V = c.velocity;
    return two_modes(cd(0.1 * (V - 30.5), 10.0), cd(-0.5, 5.0 + 5.0 * V / 30.5));
  };
  fl::SweepCase sc;
  sc.velocities.resize(2);
  sc.velocities << 20, 40;
  sc.n_dev = 40;
  sc.density = 1;
  const std::function<Eigen::MatrixXd(const ase::FlightCondition&)> systems[2] = {section, crossing};
  const fl::SweepCase cases[2] = {section_case(20), sc};
  for (int m = 0; m < 2; ++m) {
    INFO("model " << m);
    fl::SweepOptions full, lazy;
    lazy.vectors = fl::SweepVectors::when_ambiguous;
    const fl::FlutterSweep a = fl::flutter_sweep(systems[m], cases[m], full);
    const fl::FlutterSweep b = fl::flutter_sweep(systems[m], cases[m], lazy);
    CHECK(a.vector_points == a.roots.cols());
    CHECK(b.vector_points < b.roots.cols());
    REQUIRE(a.roots.cols() == b.roots.cols());
    // the same branch order: the same roots (a values-only decomposition has the same
    // Schur form), the same crossings
    CHECK((a.roots - b.roots).cwiseAbs().maxCoeff() <= 1e-12 * a.roots.cwiseAbs().maxCoeff());
    REQUIRE(a.crossings.size() == b.crossings.size());
    for (size_t i = 0; i < a.crossings.size(); ++i) {
      CHECK(a.crossings[i].kind == b.crossings[i].kind);
      CHECK(a.crossings[i].branch == b.crossings[i].branch);
      CHECK(a.crossings[i].point == b.crossings[i].point);
      CHECK(b.crossings[i].refine_status == ase::Status::ok);
      CHECK_THAT(b.crossings[i].speed(), ase_test::WithinRel(a.crossings[i].speed(), 1e-10));
      CHECK_THAT(b.crossings[i].omega(), ase_test::WithinRel(a.crossings[i].omega(), 1e-10));
    }
    for (int t : {2, 3}) {
      lazy.threads = t;
      test_boundary::require_identical(b, fl::flutter_sweep(systems[m], cases[m], lazy));
    }
  }
  // a near coalescence (equal damping, frequencies crossing on a parabola: the linear
  // prediction misses by more than the roots' distance) needs the vectors: some points
  // have them, and the constant-frequency branch is followed through
  auto close = [](const ase::FlightCondition& c) {
    const double x = c.velocity / 30.5;
    return two_modes(cd(-0.3, 10.0), cd(-0.3 + 1e-4, 5.0 + 5.0 * x * x));
  };
  fl::SweepOptions lazy;
  lazy.vectors = fl::SweepVectors::when_ambiguous;
  lazy.refine = false;
  const fl::FlutterSweep c = fl::flutter_sweep(close, sc, lazy);
  CHECK(c.vector_points > 0);
  CHECK(c.vector_points < c.roots.cols());
  Eigen::Index br = 0;
  for (Eigen::Index i = 0; i < c.roots.rows(); ++i)
    if (std::abs(c.roots(i, 0) - cd(-0.3, 10.0)) < 1e-9) br = i;
  CHECK((c.roots.row(br).array() - cd(-0.3, 10.0)).abs().maxCoeff() < 1e-9);
  fl::SweepOptions full;
  full.refine = false;
  CHECK((fl::flutter_sweep(close, sc, full).roots - c.roots).cwiseAbs().maxCoeff() < 1e-12);
  lazy.ambiguity = 1.0;
  REQUIRE_THROWS_WITH(fl::flutter_sweep(crossing, sc, lazy), ASE_CONTAINS("options.ambiguity"));
}

namespace {
// Unstable roots of A: complex pairs (Im > 0) and real roots with Re > 0, counted
// directly from the eigenvalues (no tracking): the independent reference of the sweep.
struct Unstable {
  int pairs = 0, reals = 0;
};
Unstable unstable_roots(const Eigen::MatrixXd& A) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  Unstable u;
  for (const cd l : ev) {
    if (!(l.real() > 0)) continue;
    if (l.imag() == 0) ++u.reals;
    else if (l.imag() > 0) ++u.pairs;
  }
  return u;
}
}  // namespace

TEST_CASE("exact rational models of 4 to 40 modes: every divergence and flutter crossing found",
          "[flutter][boundary][exact]") {
  // A complex pair meets the real axis between two sweep points and one of its real roots
  // crosses zero (a divergence): the crossing is found although the root was complex at the
  // last point before it.
  for (const Eigen::Index n : {4, 8, 16, 40}) {
    CAPTURE(n);
    ase::models::RationalModelOptions o;
    o.modes = n;
    o.seed = 7 + std::uint32_t(n);
    o.divergence_speeds = Eigen::Vector3d(17.3, 26.9, 41.7);
    const ase::models::RationalModel m = ase::models::rational_model(o);
    const auto sys = [&](const ase::FlightCondition& c) {
      return Eigen::MatrixXd(ase::statespace::aeroelastic_plant(m.model.structure, m.approximation, c).ss.A);
    };
    fl::SweepCase sc;
    sc.velocities = Eigen::VectorXd::LinSpaced(10, 5.0, 50.0);
    sc.n_dev = 3;
    sc.density = o.density;
    sc.semichord = o.semichord;
    const fl::FlutterSweep sw = fl::flutter_sweep(sys, sc);
    REQUIRE(sw.status == ase::Status::ok);
    // every exact divergence speed, once, as a refined divergence onset
    std::vector<const fl::Crossing*> div;
    for (const fl::Crossing& c : sw.crossings)
      if (c.kind == fl::CrossingKind::divergence) div.push_back(&c);
    for (const fl::Crossing& c : sw.crossings)
      UNSCOPED_INFO(fl::to_string(c.kind) << (c.onset ? " onset" : " recovery") << " V = " << c.speed()
                                          << " omega = " << c.omega() << " branch " << c.branch);
    REQUIRE(div.size() == 3);
    for (size_t j = 0; j < 3; ++j) {
      // onset or recovery (a real root of a pair unstable since a flutter onset may return
      // through zero): the count scan below checks the direction
      CHECK(div[j]->refine_status == ase::Status::ok);
      CHECK(div[j]->omega() == 0.0);
      CHECK_THAT(div[j]->speed(), ase_test::WithinRel(m.divergence_speeds(Eigen::Index(j)), 1e-8));
    }
    // flutter: each refined crossing has a root on the imaginary axis at its frequency
    for (const fl::Crossing& c : sw.crossings) {
      if (c.kind != fl::CrossingKind::flutter) continue;
      REQUIRE(c.refine_status == ase::Status::ok);
      const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(sys(c.condition), false).eigenvalues();
      double best = 1e300;
      for (const cd l : ev) best = std::min(best, std::abs(l - cd(0, c.omega())));
      CHECK(best <= 1e-6 * c.omega());
    }
    // an independent scan, 8 points per sweep interval, counting the roots with Re λ > 0:
    // over each scan interval the count changes by 2 per flutter onset (a pair), 1 per
    // divergence onset, minus the recoveries, of the sweep's crossings there (a pair meeting
    // the real axis on the right changes nothing)
    const Eigen::VectorXd Vf = Eigen::VectorXd::LinSpaced(8 * 27 + 1, 5.0, 50.0);
    const auto count = [&](double v) {
      const Unstable u = unstable_roots(sys(sc.condition(v)));
      return 2 * u.pairs + u.reals;
    };
    int prev = count(Vf(0));
    CHECK(prev == 0);
    int changes = 0;
    for (Eigen::Index j = 1; j < Vf.size(); ++j) {
      const int now = count(Vf(j));
      int expected = 0;
      for (const fl::Crossing& c : sw.crossings)
        if (c.speed() > Vf(j - 1) && c.speed() <= Vf(j))
          expected += (c.kind == fl::CrossingKind::flutter ? 2 : 1) * (c.onset ? 1 : -1);
      CAPTURE(Vf(j));
      CHECK(now - prev == expected);
      changes += now != prev;
      prev = now;
    }
    CHECK(changes >= 3);
  }
}
