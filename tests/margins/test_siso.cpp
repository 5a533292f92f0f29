#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "ase/core/dual.hpp"
#include "ase/margins/siso.hpp"
#include "ase/margins/sweep.hpp"
#include "support/catch.hpp"
#include "margins/support/random_loop.hpp"

using ase::statespace::StateSpace;
using ase::Status;
namespace mg = ase::margins;

namespace {
const double kPi = 3.14159265358979323846;

// 1/(s+1)^3 in companion form
StateSpace<double> cubic_lag() {
  StateSpace<double> v;
  v.A.resize(3, 3);
  v.A << 0, 1, 0, 0, 0, 1, -1, -3, -3;
  v.B = Eigen::Vector3d(0, 0, 1);
  v.C = Eigen::RowVector3d(1, 0, 0);
  v.D = Eigen::MatrixXd::Zero(1, 1);
  return v;
}

// [2/2] Pade approximation of exp(-s tau), optionally followed by a lag a/(s+a)
StateSpace<double> pade2(double tau, double a = 0) {
  Eigen::Matrix2d Ap;
  Ap << 0, 1, -12 / (tau * tau), -6 / tau;
  const Eigen::Vector2d Bp(0, 1);
  const Eigen::RowVector2d Cp(0, -12 / tau);
  StateSpace<double> v;
  if (a == 0) {
    v.A = Ap;
    v.B = Bp;
    v.C = Cp;
    v.D = Eigen::MatrixXd::Ones(1, 1);
    return v;
  }
  v.A = Eigen::MatrixXd::Zero(3, 3);
  v.A.topLeftCorner(2, 2) = Ap;
  v.A.block(2, 0, 1, 2) = a * Cp;
  v.A(2, 2) = -a;
  v.B = Eigen::Vector3d(0, 1, a);
  v.C = Eigen::RowVector3d(0, 0, 1);
  v.D = Eigen::MatrixXd::Zero(1, 1);
  return v;
}

Eigen::MatrixXd scalar_gain(double g) { return Eigen::MatrixXd::Constant(1, 1, g); }

double rel(double a, double b) {
  if (std::isinf(a) && std::isinf(b) && (a > 0) == (b > 0)) return 0;
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}
}  // namespace

TEST_CASE("K/(s+1)^3: phase crossover at sqrt(3), GM = 8/K, closed-form PM") {
  const double K = 2.0;
  // positive feedback of -K is classic negative feedback of K
  const mg::SisoMargins<double> m = mg::siso_margins(cubic_lag(), scalar_gain(-K), 0, 0);
  REQUIRE(m.status == Status::ok);
  REQUIRE(m.has_gm_upper());
  CHECK_THAT(m.gm_upper, ase_test::WithinRel(8.0 / K, 1e-12));
  CHECK_THAT(m.gm_upper_db, ase_test::WithinRel(20 * std::log10(8.0 / K), 1e-12));
  CHECK_THAT(m.phase_crossovers[std::size_t(m.gm_upper_index)].omega,
             ase_test::WithinRel(std::sqrt(3.0), 1e-12));
  CHECK_FALSE(m.has_gm_lower());
  CHECK(m.gm_lower_db == -std::numeric_limits<double>::infinity());
  // T(0) = -K is the other (negative) phase crossover; d = 0 gives none at infinity
  REQUIRE(m.phase_crossovers.size() == 2);
  CHECK(m.phase_crossovers[0].at_zero);
  CHECK_THAT(m.phase_crossovers[0].value, ase_test::WithinRel(-K, 1e-14));
  // |T| = 1 at w = sqrt(K^(2/3) - 1), phase = 180 - 3 atan(w)
  const double wg = std::sqrt(std::pow(K, 2.0 / 3.0) - 1);
  const double pm = 180.0 - 3 * std::atan(wg) * 180 / kPi;
  REQUIRE(m.has_pm_upper());
  CHECK_THAT(m.pm_upper_deg, ase_test::WithinRel(pm, 1e-12));
  CHECK_THAT(m.gain_crossovers[std::size_t(m.pm_upper_index)].omega, ase_test::WithinRel(wg, 1e-12));
  CHECK_FALSE(m.has_pm_lower());
  CHECK(m.pm_lower_deg == -std::numeric_limits<double>::infinity());

  SECTION("K < 1: no gain crossover, PM = +-inf") {
    const auto m2 = mg::siso_margins(cubic_lag(), scalar_gain(-0.5), 0, 0);
    REQUIRE(m2.status == Status::ok);
    CHECK(m2.gain_crossovers.empty());
    CHECK(m2.pm_upper_deg == std::numeric_limits<double>::infinity());
    CHECK_THAT(m2.gm_upper, ase_test::WithinRel(16.0, 1e-12));
  }
  SECTION("K > 8: unstable nominal loop, margins undefined") {
    const auto m3 = mg::siso_margins(cubic_lag(), scalar_gain(-9.0), 0, 0);
    CHECK(m3.status == Status::unstable);
    CHECK(m3.phase_crossovers.empty());
    CHECK(m3.gain_crossovers.empty());
    CHECK(m3.closed_loop_abscissa > 0);
    CHECK_THAT(m3.message, ASE_CONTAINS("undefined"));
  }
  SECTION("positive gain: T(0) = K is the crossover, lower margin") {
    // T = 0.5/(s+1)^3: T(0) = 0.5 in (0,1) -> GM_u = 2 at omega = 0
    const auto m4 = mg::siso_margins(cubic_lag(), scalar_gain(0.5), 0, 0);
    REQUIRE(m4.status == Status::ok);
    REQUIRE(m4.has_gm_upper());
    CHECK(m4.phase_crossovers[std::size_t(m4.gm_upper_index)].at_zero);
    CHECK_THAT(m4.gm_upper, ase_test::WithinRel(2.0, 1e-13));
  }
}

TEST_CASE("Pade [2/2] delay: crossover at sqrt(12)/tau; with a lag, closed-form PM") {
  const double tau = 0.1, K = 0.5;
  const auto m = mg::siso_margins(pade2(tau), scalar_gain(-K), 0, 0);
  REQUIRE(m.status == Status::ok);
  REQUIRE(m.has_gm_upper());
  CHECK_THAT(m.gm_upper, ase_test::WithinRel(1 / K, 1e-12));
  CHECK_THAT(m.phase_crossovers[std::size_t(m.gm_upper_index)].omega,
             ase_test::WithinRel(std::sqrt(12.0) / tau, 1e-12));
  CHECK(m.phase_crossovers.back().at_infinity);  // T(j inf) = -K
  CHECK_THAT(m.phase_crossovers.back().value, ase_test::WithinRel(-K, 1e-14));
  CHECK(m.gain_crossovers.empty());  // |T| = K everywhere

  const double a = 1.0, K2 = 2.0;
  const auto m2 = mg::siso_margins(pade2(tau, a), scalar_gain(-K2), 0, 0);
  REQUIRE(m2.status == Status::ok);
  const double wg = a * std::sqrt(K2 * K2 - 1);
  const double ph = kPi - 2 * std::atan2(wg * tau / 2, 1 - wg * wg * tau * tau / 12) - std::atan(wg / a);
  REQUIRE(m2.gain_crossovers.size() == 1);
  CHECK_THAT(m2.gain_crossovers[0].omega, ase_test::WithinRel(wg, 1e-12));
  CHECK_THAT(m2.pm_upper_deg, ase_test::WithinRel(ph * 180 / kPi, 1e-12));
}

TEST_CASE("dbar = 1 - d^2 = 0: crossover at infinity reported, not divided by") {
  // T = -(s^2 + 0.5 s + 4)/(s^2 + 2 s + 1), d = -1
  StateSpace<double> v;
  v.A.resize(2, 2);
  v.A << 0, 1, -1, -2;
  v.B = Eigen::Vector2d(0, 1);
  v.C = Eigen::RowVector2d(-3, 1.5);
  v.D = Eigen::MatrixXd::Constant(1, 1, -1.0);
  const auto m = mg::siso_margins(v, scalar_gain(1.0), 0, 0);
  REQUIRE(m.status == Status::ok);
  CHECK(m.dbar_zero);
  CHECK_THAT(m.message, ASE_CONTAINS("dbar"));
  REQUIRE(!m.gain_crossovers.empty());
  CHECK(m.gain_crossovers.back().at_infinity);
  CHECK(m.gain_crossovers.back().phase_deg == 180.0);
  for (const auto& g : m.gain_crossovers) CHECK(std::isfinite(double(g.phase_deg)));
  // the finite crossovers agree with a sweep
  const auto ref = mg::siso_margins_sweep(mg::open_loop(v, scalar_gain(1.0), 0, 0),
                                          mg::log_grid(1e-3, 1e3, 4000));
  REQUIRE(ref.gain_crossovers.size() == m.gain_crossovers.size());
  for (std::size_t k = 0; k + 1 < m.gain_crossovers.size(); ++k) {
    CHECK_THAT(m.gain_crossovers[k].omega, ase_test::WithinRel(ref.gain_crossovers[k].omega, 1e-10));
    CHECK_THAT(m.gain_crossovers[k].phase_deg, ase_test::WithinRel(ref.gain_crossovers[k].phase_deg, 1e-10));
  }
  CHECK_THAT(m.pm_upper_deg, ase_test::WithinRel(ref.pm_upper_deg, 1e-10));
  CHECK_THAT(m.pm_lower_deg, ase_test::WithinRel(ref.pm_lower_deg, 1e-10));

  SECTION("pure feed-through d = -1: only the crossover at infinity, PM = +-180") {
    StateSpace<double> w;
    w.A = Eigen::MatrixXd::Constant(1, 1, -1.0);
    w.B = Eigen::MatrixXd::Ones(1, 1);
    w.C = Eigen::MatrixXd::Constant(1, 1, -1.0);
    w.D = Eigen::MatrixXd::Constant(1, 1, -1.0);  // T = -(s+2)/(s+1)
    const auto m2 = mg::siso_margins(w, scalar_gain(1.0), 0, 0);
    REQUIRE(m2.status == Status::ok);
    REQUIRE(m2.gain_crossovers.size() == 1);
    CHECK(m2.pm_upper_deg == 180.0);
    CHECK(m2.pm_lower_deg == -180.0);
  }
}

TEST_CASE("open loop (6.2)-(6.7) of a MIMO loop with feed-through") {
  const auto r = ase_test::random_loop(8, 3, 2, 11);
  const Eigen::Index i = 2, j = 1;
  const mg::OpenLoop<double> ol = mg::open_loop(r.vehicle, r.G, i, j);
  REQUIRE(ol.status == Status::ok);
  CHECK(ol.gain == r.G(i, j));
  // T = G_ij e_j^T (I - P G0)^{-1} P e_i, from the MIMO response
  Eigen::MatrixXd G0 = r.G;
  G0(i, j) = 0;
  const mg::MimoResponse P(r.vehicle.A, r.vehicle.B, r.vehicle.C, r.vehicle.D);
  const mg::SisoResponse T(ol.A, ol.b, ol.c, ol.d);
  for (double w : {0.0, 0.3, 2.0, 40.0}) {
    Eigen::MatrixXcd Pw;
    REQUIRE(P.evaluate(w, Pw));
    const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(2, 2);
    const Eigen::VectorXcd y = (I - Pw * G0.cast<std::complex<double>>()).lu().solve(Pw.col(i));
    const std::complex<double> ref = r.G(i, j) * y(j);
    CHECK(std::abs(T(w) - ref) <= 1e-12 * std::abs(ref));
  }
  // closing the SISO loop with multiplier k is the MIMO loop with G_ij -> k G_ij (4.33)
  const double k = 1.7;
  Eigen::MatrixXd Gk = r.G;
  Gk(i, j) *= k;
  const Eigen::MatrixXd Acl = ol.A + ol.b * ol.c * (k / (1 - k * ol.d));
  const auto cl = mg::closed_loop_matrix(r.vehicle, Gk);
  REQUIRE(cl.status == Status::ok);
  CHECK((Acl - cl.A).norm() <= 1e-12 * cl.A.norm());
}

TEST_CASE("random stable loops: eigenvalue margins agree with a dense sweep to 1e-8") {
  struct Case {
    int n;
    unsigned seed;
    int grid;
  };
  double worst_w = 0, worst_v = 0, worst_margin = 0;
  int crossings = 0;
  for (const Case& cs : {Case{4, 1, 4000}, Case{12, 2, 8000}, Case{20, 3, 8000}, Case{20, 4, 8000},
                         Case{50, 5, 12000}, Case{100, 6, 16000}}) {
    const auto r = ase_test::random_loop(cs.n, 2, 2, cs.seed);
    const auto ol = mg::open_loop(r.vehicle, r.G, 0, 1);
    REQUIRE(ol.status == Status::ok);
    const auto m = mg::siso_margins(ol);
    REQUIRE(m.status == Status::ok);
    const auto ref = mg::siso_margins_sweep(ol, mg::log_grid(1e-3, 1e4, cs.grid));
    INFO("n = " << cs.n << " seed " << cs.seed);
    REQUIRE(m.phase_crossovers.size() == ref.phase_crossovers.size());
    REQUIRE(m.gain_crossovers.size() == ref.gain_crossovers.size());
    for (std::size_t k = 0; k < m.phase_crossovers.size(); ++k) {
      CHECK(m.phase_crossovers[k].status == Status::ok);
      worst_w = std::max(worst_w, rel(m.phase_crossovers[k].omega, ref.phase_crossovers[k].omega));
      worst_v = std::max(worst_v, rel(m.phase_crossovers[k].value, ref.phase_crossovers[k].value));
    }
    for (std::size_t k = 0; k < m.gain_crossovers.size(); ++k) {
      CHECK(m.gain_crossovers[k].status == Status::ok);
      worst_w = std::max(worst_w, rel(m.gain_crossovers[k].omega, ref.gain_crossovers[k].omega));
      worst_v = std::max(worst_v, rel(m.gain_crossovers[k].phase_deg, ref.gain_crossovers[k].phase_deg));
    }
    crossings += int(m.phase_crossovers.size() + m.gain_crossovers.size());
    for (auto pr : {std::make_pair(m.gm_upper_db, ref.gm_upper_db), std::make_pair(m.gm_lower_db, ref.gm_lower_db),
                    std::make_pair(m.pm_upper_deg, ref.pm_upper_deg), std::make_pair(m.pm_lower_deg, ref.pm_lower_deg)})
      worst_margin = std::max(worst_margin, rel(pr.first, pr.second));
  }
  std::cout << "[margins] eig vs sweep over " << crossings << " crossings: max rel diff omega "
            << worst_w << ", value " << worst_v << ", margins " << worst_margin << "\n";
  CHECK(worst_w <= 1e-8);
  CHECK(worst_v <= 1e-8);
  CHECK(worst_margin <= 1e-8);
}

TEST_CASE("dual scalar: same margins, frequencies carry derivatives") {
  using D = ase::dual<double>;
  const auto r = ase_test::random_loop(6, 2, 2, 21);
  const auto m = mg::siso_margins(r.vehicle, r.G, 1, 0);
  StateSpace<D> vd;
  vd.A = r.vehicle.A.cast<D>();
  vd.B = r.vehicle.B.cast<D>();
  vd.C = r.vehicle.C.cast<D>();
  vd.D = r.vehicle.D.cast<D>();
  vd.A(0, 0) = D::variable(r.vehicle.A(0, 0), 0, 1);
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> Gd = r.G.cast<D>();
  const auto md = mg::siso_margins(vd, Gd, 1, 0);
  REQUIRE(md.status == m.status);
  REQUIRE(md.phase_crossovers.size() == m.phase_crossovers.size());
  REQUIRE(md.gain_crossovers.size() == m.gain_crossovers.size());
  for (std::size_t k = 0; k < m.phase_crossovers.size(); ++k)
    CHECK_THAT(md.phase_crossovers[k].value.value(), ase_test::WithinRel(m.phase_crossovers[k].value, 1e-12));
  for (std::size_t k = 0; k < m.gain_crossovers.size(); ++k)
    CHECK_THAT(md.gain_crossovers[k].phase_deg.value(), ase_test::WithinRel(m.gain_crossovers[k].phase_deg, 1e-12));
}

TEST_CASE("size 0 vehicle: a pure gain loop") {
  StateSpace<double> v;
  v.A.resize(0, 0);
  v.B.resize(0, 1);
  v.C.resize(1, 0);
  v.D = Eigen::MatrixXd::Constant(1, 1, 0.5);
  const auto m = mg::siso_margins(v, scalar_gain(1.0), 0, 0);
  REQUIRE(m.status == Status::ok);
  REQUIRE(m.phase_crossovers.size() == 1);
  CHECK(m.phase_crossovers[0].at_infinity);
  CHECK_THAT(m.gm_upper, ase_test::WithinRel(2.0, 1e-15));
}

TEST_CASE("bad input and ill-posed loops") {
  const StateSpace<double> v = cubic_lag();
  REQUIRE_THROWS_AS(mg::siso_margins(v, Eigen::MatrixXd::Ones(2, 1), 0, 0), ase::invalid_input);
  REQUIRE_THROWS_WITH(mg::siso_margins(v, Eigen::MatrixXd::Ones(2, 1), 0, 0), ASE_CONTAINS("argument 'Gv'"));
  REQUIRE_THROWS_WITH(mg::siso_margins(v, scalar_gain(1.0), 1, 0), ASE_CONTAINS("argument 'i'"));
  REQUIRE_THROWS_WITH(mg::siso_margins(v, scalar_gain(1.0), 0, -1), ASE_CONTAINS("argument 'j'"));
  REQUIRE_THROWS_WITH(mg::siso_margins(v, scalar_gain(std::nan("")), 0, 0), ASE_CONTAINS("finite"));
  StateSpace<double> bad = v;
  bad.C = Eigen::RowVector2d(1, 0);
  REQUIRE_THROWS_WITH(mg::siso_margins(bad, scalar_gain(1.0), 0, 0), ASE_CONTAINS("argument 'vehicle.C'"));
  mg::SisoOptions o;
  o.imag_tol = 0;
  REQUIRE_THROWS_WITH(mg::siso_margins(v, scalar_gain(1.0), 0, 0, o), ASE_CONTAINS("imag_tol"));
  // d_oc = 1: nominal loop ill posed
  StateSpace<double> w = v;
  w.D(0, 0) = 1.0;
  CHECK(mg::siso_margins(w, scalar_gain(1.0), 0, 0).status == Status::ill_posed);
  // d_oc near 1: the SISO paths decide as the closed-loop kernel does (one test,
  // rho = |1 - d| / (1 + |d|) <= closed_loop_rcond_tol), on both sides of the threshold
  for (const double gap : {0.0, 1e-14, 1e-13, 1e-12, 3e-12, 1e-11, 1e-9, 1e-6}) {
    for (const double sgn : {-1.0, 1.0}) {
      StateSpace<double> wn = v;
      wn.D(0, 0) = 1.0 + sgn * gap;
      const bool kernel_ill = ase::statespace::closed_loop(wn.A, wn.B, wn.C, wn.D, scalar_gain(1.0)).status ==
                              Status::ill_posed;
      INFO("d = 1 " << (sgn < 0 ? "- " : "+ ") << gap);
      CHECK(kernel_ill == !ase::statespace::scalar_loop_well_posed(wn.D(0, 0)));
      CHECK(kernel_ill == (gap <= 2e-12));  // rho = gap / (2 +- gap)
      const auto ol1 = mg::open_loop(wn, scalar_gain(1.0), 0, 0);
      const auto m1 = mg::siso_margins(ol1);
      const auto s1 = mg::siso_margins_sweep(ol1, mg::log_grid(1e-2, 1e2, 50));
      CHECK((m1.status == Status::ill_posed) == kernel_ill);
      CHECK((s1.status == Status::ill_posed) == kernel_ill);
    }
  }
  // I - D G^{(i,j)=0} singular in a 2x2 loop
  StateSpace<double> z;
  z.A = -Eigen::MatrixXd::Identity(2, 2);
  z.B = Eigen::MatrixXd::Identity(2, 2);
  z.C = Eigen::MatrixXd::Identity(2, 2);
  z.D = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2);
  const auto ol = mg::open_loop(z, G, 0, 1);
  CHECK(ol.status == Status::ill_posed);
  CHECK(mg::siso_margins(z, G, 0, 1).status == Status::ill_posed);
}

namespace test_siso_squared {
// c projected orthogonal to b, A b, ..., A^{r-2} b: a loop of relative degree >= r (d kept)
mg::OpenLoop<double> with_relative_degree(mg::OpenLoop<double> ol, int r) {
  const Eigen::Index n = ol.A.rows();
  Eigen::MatrixXd K(n, r - 1);
  K.col(0) = ol.b;
  for (int q = 1; q < r - 1; ++q) K.col(q) = ol.A * K.col(q - 1);
  const Eigen::MatrixXd Qk =
      Eigen::HouseholderQR<Eigen::MatrixXd>(K).householderQ() * Eigen::MatrixXd::Identity(n, r - 1);
  ol.c = (ol.c - (ol.c * Qk) * Qk.transpose()).eval();
  return ol;
}
}  // namespace test_siso_squared

TEST_CASE("squared eigenproblems: same crossings and margins as the full (2n+1) pencil and 2n Hamiltonian") {
  namespace t = test_siso_squared;
  struct Case {
    int n;
    unsigned seed;
    int rel_degree;  // 1: as generated
  };
  mg::SisoOptions full;
  full.eigenproblem = mg::CrossingEigenproblem::full;
  double worst = 0;
  int crossings = 0, loops = 0;
  for (const Case& cs : {Case{2, 205, 1}, Case{3, 7, 1}, Case{4, 1, 1}, Case{4, 2, 2}, Case{8, 3, 1},
                         Case{8, 4, 3}, Case{12, 5, 2}, Case{20, 6, 1}, Case{20, 7, 2}, Case{50, 8, 1},
                         Case{50, 9, 3}, Case{200, 10, 1}}) {
    const auto r = ase_test::random_loop(cs.n, 2, 2, cs.seed, cs.seed % 2 == 1);
    for (int io = 0; io < 4; ++io) {
      if (cs.n == 200 && io > 0) break;  // one loop at n_v = 200 (the full path's QZ of that order dominates the test)
      auto ol = mg::open_loop(r.vehicle, r.G, io / 2, io % 2);
      REQUIRE(ol.status == Status::ok);
      if (cs.rel_degree > 1) ol = t::with_relative_degree(ol, cs.rel_degree);
      const auto a = mg::siso_margins(ol);  // squared (default)
      const auto b = mg::siso_margins(ol, full);
      INFO("n = " << cs.n << " seed " << cs.seed << " relative degree " << cs.rel_degree << " loop " << io);
      REQUIRE(a.status == b.status);
      if (a.status != Status::ok) continue;  // the projection can destabilize the nominal loop
      ++loops;
      REQUIRE(a.phase_crossovers.size() == b.phase_crossovers.size());
      REQUIRE(a.gain_crossovers.size() == b.gain_crossovers.size());
      for (std::size_t k = 0; k < a.phase_crossovers.size(); ++k) {
        CHECK(a.phase_crossovers[k].status == b.phase_crossovers[k].status);
        if (!std::isinf(b.phase_crossovers[k].omega))
          worst = std::max(worst, rel(a.phase_crossovers[k].omega, b.phase_crossovers[k].omega));
        worst = std::max(worst, rel(a.phase_crossovers[k].value, b.phase_crossovers[k].value));
      }
      for (std::size_t k = 0; k < a.gain_crossovers.size(); ++k) {
        if (!std::isinf(b.gain_crossovers[k].omega))
          worst = std::max(worst, rel(a.gain_crossovers[k].omega, b.gain_crossovers[k].omega));
        worst = std::max(worst, rel(a.gain_crossovers[k].phase_deg, b.gain_crossovers[k].phase_deg));
      }
      for (auto pr : {std::make_pair(a.gm_upper_db, b.gm_upper_db), std::make_pair(a.gm_lower_db, b.gm_lower_db),
                      std::make_pair(a.pm_upper_deg, b.pm_upper_deg), std::make_pair(a.pm_lower_deg, b.pm_lower_deg)})
        worst = std::max(worst, rel(pr.first, pr.second));
      crossings += int(a.phase_crossovers.size() + a.gain_crossovers.size());
    }
  }
  std::cout << "[margins] squared vs full eigenproblems over " << loops << " loops, " << crossings
            << " crossings: max rel diff " << worst << "\n";
  CHECK(loops >= 30);
  CHECK(worst <= 1e-10);
}

TEST_CASE("squared eigenproblems: closed-form crossings of K/(s+1)^3 (relative degree 3)") {
  // T = -K/(s+1)^3 in positive feedback: phase crossover at sqrt(3), |T| = K/8 there
  const double K = 4.0;
  const auto m = mg::siso_margins(cubic_lag(), scalar_gain(-K), 0, 0);
  REQUIRE(m.status == Status::ok);
  const auto ol = mg::open_loop(cubic_lag(), scalar_gain(-K), 0, 0);
  const std::vector<double> pc = mg::squared_phase_crossover_candidates(ol.A, ol.b, ol.c);
  REQUIRE(pc.size() == 1);
  CHECK_THAT(pc[0], ase_test::WithinRel(std::sqrt(3.0), 1e-10));
  // gain crossover: K^2 = (1 + w^2)^3
  const double wg = std::sqrt(std::cbrt(K * K) - 1);
  REQUIRE(m.gain_crossovers.size() == 1);
  CHECK_THAT(m.gain_crossovers[0].omega, ase_test::WithinRel(wg, 1e-12));
}

TEST_CASE("dual scalar: crossing derivatives equal central differences (one-LU dual solves)") {
  using D = ase::dual<double>;
  const auto r = ase_test::random_loop(8, 2, 2, 31);
  const auto margins_at = [&](double h) {
    StateSpace<double> v = r.vehicle;
    v.A(0, 1) += h;
    v.B(2, 1) += 0.5 * h;
    return mg::siso_margins(v, r.G, 1, 0);
  };
  const auto m = margins_at(0);
  REQUIRE(m.status == Status::ok);
  StateSpace<D> vd;
  vd.A = r.vehicle.A.cast<D>();
  vd.B = r.vehicle.B.cast<D>();
  vd.C = r.vehicle.C.cast<D>();
  vd.D = r.vehicle.D.cast<D>();
  vd.A(0, 1) = D::variable(r.vehicle.A(0, 1), 0, 1);
  vd.B(2, 1) = D(r.vehicle.B(2, 1), Eigen::VectorXd::Constant(1, 0.5));
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> Gd = r.G.cast<D>();
  const auto md = mg::siso_margins(vd, Gd, 1, 0);
  const double h = 1e-6;
  const auto mp = margins_at(h), mm = margins_at(-h);
  REQUIRE(md.phase_crossovers.size() == m.phase_crossovers.size());
  REQUIRE(mp.phase_crossovers.size() == m.phase_crossovers.size());
  REQUIRE(mm.phase_crossovers.size() == m.phase_crossovers.size());
  REQUIRE(mp.gain_crossovers.size() == m.gain_crossovers.size());
  REQUIRE(mm.gain_crossovers.size() == m.gain_crossovers.size());
  int checked = 0;
  for (std::size_t k = 0; k < m.phase_crossovers.size(); ++k) {
    if (m.phase_crossovers[k].at_zero || m.phase_crossovers[k].at_infinity) continue;
    const double fd = (mp.phase_crossovers[k].omega - mm.phase_crossovers[k].omega) / (2 * h);
    const double fv = (mp.phase_crossovers[k].value - mm.phase_crossovers[k].value) / (2 * h);
    CHECK(std::abs(md.phase_crossovers[k].omega.derivative(0) - fd) <= 1e-6 * std::max(1.0, std::abs(fd)));
    CHECK(std::abs(md.phase_crossovers[k].value.derivative(0) - fv) <= 1e-6 * std::max(1.0, std::abs(fv)));
    ++checked;
  }
  for (std::size_t k = 0; k < m.gain_crossovers.size(); ++k) {
    if (m.gain_crossovers[k].at_zero || m.gain_crossovers[k].at_infinity) continue;
    const double fd = (mp.gain_crossovers[k].omega - mm.gain_crossovers[k].omega) / (2 * h);
    const double fp = (mp.gain_crossovers[k].phase_deg - mm.gain_crossovers[k].phase_deg) / (2 * h);
    CHECK(std::abs(md.gain_crossovers[k].omega.derivative(0) - fd) <= 1e-6 * std::max(1.0, std::abs(fd)));
    CHECK(std::abs(md.gain_crossovers[k].phase_deg.derivative(0) - fp) <= 1e-6 * std::max(1.0, std::abs(fp)));
    ++checked;
  }
  CHECK(checked >= 2);
}

TEST_CASE("margins: a D G = I loop is ill_posed in the closed-loop matrix, the open-closed loop "
          "and the SISO margins, never a matrix",
          "[margins][closed_loop]") {
  // two loops on a unit feed-through plant: the loop opened at (0,0) leaves gain (1,1) = 1
  // on D(1,1) = 1 closed, so I - D G^{(0,0)=0} is singular (Eq. 6.5)
  StateSpace<double> v;
  v.A = -Eigen::MatrixXd::Identity(3, 3);
  v.A(0, 1) = 0.5;
  v.B = Eigen::MatrixXd::Ones(3, 2);
  v.C = Eigen::MatrixXd::Ones(2, 3);
  v.D = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2);
  const auto cl = mg::closed_loop_matrix(v, G);
  CHECK(cl.status == Status::ill_posed);
  CHECK(cl.A.size() == 0);
  CHECK_THAT(cl.message, ASE_CONTAINS("ill posed"));
  const auto clc = mg::closed_loop_matrix(v, Eigen::MatrixXcd(G.cast<std::complex<double>>()));
  CHECK(clc.status == Status::ill_posed);
  CHECK(clc.A.size() == 0);
  const auto ol = mg::open_loop(v, G, 0, 0);
  CHECK(ol.status == Status::ill_posed);
  CHECK(ol.A.size() == 0);
  CHECK_THAT(ol.message, ASE_CONTAINS("Eq. (6.5)"));
  const auto m = mg::siso_margins(v, G, 0, 0);
  CHECK(m.status == Status::ill_posed);
  CHECK_FALSE(m.message.empty());
  // dual vehicle: the same status (decided on the value part)
  using D1 = ase::dual<double, 1>;
  StateSpace<D1> vd;
  vd.A = v.A.cast<D1>();
  vd.B = v.B.cast<D1>();
  vd.C = v.C.cast<D1>();
  vd.D = v.D.cast<D1>();
  vd.D(1, 1).derivatives()(0) = 1.0;
  CHECK(mg::open_loop(vd, G, 0, 0).status == Status::ill_posed);
  CHECK(mg::closed_loop_matrix(vd, G).status == Status::ill_posed);
  // gains 0.5 instead: well posed, and the closed loop is the formula (4.33)
  G(0, 0) = G(1, 1) = 0.5;
  const auto ok = mg::closed_loop_matrix(v, G);
  REQUIRE(ok.status == Status::ok);
  const Eigen::MatrixXd ref = v.A + v.B * G * (Eigen::MatrixXd::Identity(2, 2) - v.D * G).inverse() * v.C;
  CHECK((ok.A - ref).cwiseAbs().maxCoeff() < 1e-13);
}

TEST_CASE("siso: phase- and gain-crossover candidates from RealQZ's blocks equal Eigen's GeneralizedEigenSolver") {
  // detail::qz_eigenvalues reads alpha/beta from the 1 x 1 and 2 x 2 blocks of the real QZ
  // form; the reference is Eigen's generalized eigensolver on the same pencils (6.8) and
  // the d-bar = 0 gain pencil, over random stable loops with and without feed-through
  int candidates = 0;
  double worst = 0;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    const int n = 1 + int(seed % 12);
    const ase_test::RandomLoop r = ase_test::random_loop(n, 1, 1, 1000 + seed);
    const auto ol = mg::open_loop(r.vehicle, r.G, 0, 0);
    for (int pencil = 0; pencil < 2; ++pencil) {
      Eigen::MatrixXd L, N;  // pencil 1: the gain pencil at |d| = 1 (d-bar = 0)
      if (pencil == 0)
        mg::detail::phase_pencil(ol.A, ol.b, ol.c, L, N);
      else
        mg::detail::gain_pencil(ol.A, ol.b, ol.c, 1.0, L, N);
      const double scale = std::max({ol.A.norm(), ol.b.norm() * ol.c.norm(), 1e-300});
      std::vector<double> w = mg::detail::pencil_candidates(L, N, scale, 1e-6, mg::PencilMethod::qz);
      Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges;
      ges.compute(L, N, false);
      REQUIRE(ges.info() == Eigen::Success);
      std::vector<double> ref = mg::detail::imaginary_candidates(ges.alphas(), ges.betas(), scale, 1e-6);
      std::sort(w.begin(), w.end());
      std::sort(ref.begin(), ref.end());
      INFO("seed " << seed << ", n = " << n << ", pencil " << pencil);
      REQUIRE(w.size() == ref.size());
      for (size_t k = 0; k < w.size(); ++k) worst = std::max(worst, std::abs(w[k] - ref[k]) / ref[k]);
      candidates += int(w.size());
    }
  }
  INFO(candidates << " candidates, worst relative difference " << worst);
  CHECK(candidates > 20);
  CHECK(worst <= 1e-13);
}
