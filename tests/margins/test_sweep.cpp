// Tests of ase/margins/sweep.hpp (the frequency-sweep reference) and, through it,
// of siso_margins on the ASE loop the issue asks for: the 3-DOF typical section with
// a flap on a third-order actuator and a plunge-rate / pitch-rate feedback law.
#include <cmath>
#include <complex>
#include <iostream>

#include <Eigen/Eigenvalues>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "ase/margins/siso.hpp"
#include "ase/margins/sweep.hpp"
#include "ase/models/typical_section.hpp"
#include "support/rfa_fit.hpp"
#include "ase/statespace/plant.hpp"
#include "support/catch.hpp"

using ase::statespace::StateSpace;
using ase::Status;
namespace mg = ase::margins;

namespace test_sweep {

double rel(double a, double b) {
  if (std::isinf(a) && std::isinf(b) && (a > 0) == (b > 0)) return 0;
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// The 3-DOF section (plunge, pitch, flap) with exact Theodorsen aerodynamics, a
// minimum-state fit with 4 lags, the flap on a third-order actuator, and plunge-rate
// and pitch-rate sensors: the gain-open vehicle (4.28) with one input (the actuator
// command) and two outputs.
struct Section3 {
  ase::models::ModelData model;
  ase::rfa::FitResult<double> fit;
  std::vector<ase::Sensor> sensors;
  ase::Actuator actuator{60.0, 1200.0, 8000.0, "flap"};

  Section3() {
    ase::models::TypicalSectionParams p;
    p.flap = ase::models::FlapKind::control;
    p.structural_damping_g = 0.02;
    model = ase::models::typical_section(p, Eigen::VectorXd::LinSpaced(16, 0.0, 1.5));
    fit = ase_test::fit_minimum_state(model.table, 4);  // = Fitter<double>(lag_count 4).fit
    sensors = {{ase::SensorKind::velocity, (Eigen::RowVectorXd(2) << 1.0, 0.0).finished(), "plunge rate"},
               {ase::SensorKind::velocity, (Eigen::RowVectorXd(2) << 0.0, 1.0).finished(), "pitch rate"}};
  }
  StateSpace<double> vehicle(double speed_ratio) const {
    const ase::FlightCondition fc{speed_ratio * model.reference_speed, model.density, model.semichord};
    const auto plant = ase::statespace::aeroelastic_plant(model.structure, fit.approximation, fc, sensors);
    const auto aug = ase::statespace::augmented_plant(plant, {actuator});
    StateSpace<double> v;
    v.A = aug.ss.A;
    v.B = aug.ss.B.leftCols(1);
    v.C = aug.ss.C;
    v.D = aug.ss.D.leftCols(1);
    return v;
  }
};

const Section3& section3() {
  static const Section3 s;
  return s;
}

std::string list(const mg::SisoMargins<double>& m) {
  std::ostringstream os;
  os.precision(10);
  for (const auto& p : m.phase_crossovers) os << " phase(w=" << p.omega << ", T=" << p.value << ")";
  for (const auto& g : m.gain_crossovers) os << " gain(w=" << g.omega << ", ph=" << g.phase_deg << ")";
  return os.str();
}

void compare(const mg::SisoMargins<double>& m, const mg::SisoMargins<double>& ref, double& worst) {
  INFO("eigenvalue method:" << list(m) << "\nsweep:" << list(ref));
  REQUIRE(m.phase_crossovers.size() == ref.phase_crossovers.size());
  REQUIRE(m.gain_crossovers.size() == ref.gain_crossovers.size());
  for (std::size_t k = 0; k < m.phase_crossovers.size(); ++k) {
    CHECK(m.phase_crossovers[k].status == Status::ok);
    worst = std::max(worst, rel(m.phase_crossovers[k].omega, ref.phase_crossovers[k].omega));
    worst = std::max(worst, rel(m.phase_crossovers[k].value, ref.phase_crossovers[k].value));
  }
  for (std::size_t k = 0; k < m.gain_crossovers.size(); ++k) {
    CHECK(m.gain_crossovers[k].status == Status::ok);
    worst = std::max(worst, rel(m.gain_crossovers[k].omega, ref.gain_crossovers[k].omega));
    worst = std::max(worst, rel(m.gain_crossovers[k].phase_deg, ref.gain_crossovers[k].phase_deg));
  }
  for (auto pr : {std::make_pair(m.gm_upper_db, ref.gm_upper_db), std::make_pair(m.gm_lower_db, ref.gm_lower_db),
                  std::make_pair(m.pm_upper_deg, ref.pm_upper_deg),
                  std::make_pair(m.pm_lower_deg, ref.pm_lower_deg)})
    worst = std::max(worst, rel(pr.first, pr.second));
}

/// The open loop of a first-order lag 1/(s+1) at gain 1/2 (loop opened at gain (0, 0)).
mg::OpenLoop<double> half_gain_lag() {
  StateSpace<double> v;
  v.A = -Eigen::MatrixXd::Identity(1, 1);
  v.B = Eigen::MatrixXd::Ones(1, 1);
  v.C = Eigen::MatrixXd::Ones(1, 1);
  v.D = Eigen::MatrixXd::Zero(1, 1);
  return mg::open_loop(v, Eigen::MatrixXd::Constant(1, 1, 0.5), 0, 0);
}

}  // namespace test_sweep

using test_sweep::compare;
using test_sweep::section3;
using test_sweep::Section3;

TEST_CASE("3-DOF typical section with flap actuator and rate feedback: eigenvalue margins = sweep") {
  const Section3& s = section3();
  REQUIRE(s.fit.status == Status::ok);
  double worst = 0;
  int crossings = 0, finite_margins = 0;
  // gains of increasing authority, all stabilizing at U/(b w_a) = 1.5 (checked by the
  // status); the larger ones make the gain and phase margins finite
  for (const double scale : {0.3, 1.0, 3.0, 10.0}) {
    Eigen::MatrixXd G(1, 2);
    G << 0.3 * scale, 1.0 * scale;
    const StateSpace<double> v = s.vehicle(1.5);
    for (Eigen::Index j = 0; j < 2; ++j) {
      INFO("G = [" << G(0, 0) << ", " << G(0, 1) << "], loop opened at G(0," << j << ")");
      const auto ol = mg::open_loop(v, G, 0, j);
      REQUIRE(ol.status == Status::ok);
      const auto m = mg::siso_margins(ol);
      if (m.status == Status::unstable) continue;  // margins undefined; checked below
      REQUIRE(m.status == Status::ok);
      const auto ref = mg::siso_margins_sweep(ol, mg::log_grid(1e-3, 1e10, 30000));
      REQUIRE(ref.status == Status::ok);
      compare(m, ref, worst);
      crossings += int(m.phase_crossovers.size() + m.gain_crossovers.size());
      for (double x : {m.gm_upper_db, m.gm_lower_db, m.pm_upper_deg, m.pm_lower_deg})
        finite_margins += std::isfinite(x) ? 1 : 0;
      // rate sensors: T(0) = 0 exactly; its round-off must not be reported as a
      // phase crossover at omega = 0 (with a gain margin of some hundreds of dB)
      for (const auto& p : m.phase_crossovers) CHECK_FALSE(p.at_zero);
      for (const auto& p : ref.phase_crossovers) CHECK_FALSE(p.at_zero);
    }
  }
  std::cout << "[margins] 3-DOF section, rate feedback: eig vs sweep over " << crossings
            << " crossings, max rel diff " << worst << ", " << finite_margins << " finite margins\n";
  CHECK(crossings > 0);
  CHECK(finite_margins > 0);
  CHECK(worst <= 1e-8);
}

TEST_CASE("3-DOF section: at k = 1/T(j w_p) the closed loop has a root at j w_p; beyond GM it is unstable") {
  // Every phase crossover is checked against the closed loop itself: scaling the
  // opened gain by k = 1 / T(j w_p) puts a closed-loop root on the imaginary axis at
  // j w_p (Eq. (6.8)); beyond the upper gain margin the margins report unstable.
  const Section3& s = section3();
  const StateSpace<double> v = s.vehicle(1.5);
  int checked = 0, beyond = 0;
  for (const double scale : {1.0, 3.0, 10.0}) {
    Eigen::MatrixXd G(1, 2);
    G << 0.3 * scale, 1.0 * scale;
    for (Eigen::Index j = 0; j < 2; ++j) {
      const auto m = mg::siso_margins(mg::open_loop(v, G, 0, j));
      if (m.status != Status::ok) continue;
      for (const auto& p : m.phase_crossovers) {
        if (p.at_infinity) continue;
        Eigen::MatrixXd Gk = G;
        Gk(0, j) /= p.value;
        const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(mg::closed_loop_matrix(v, Gk).A).eigenvalues();
        const double dist = (ev.array() - std::complex<double>(0.0, p.omega)).abs().minCoeff();
        INFO("G = [" << G(0, 0) << ", " << G(0, 1) << "], j = " << j << ", w_p = " << p.omega << ", T = " << p.value);
        CHECK(dist <= 1e-7 * std::max(1.0, p.omega));
        ++checked;
      }
      if (std::isfinite(m.gm_upper_db)) {
        const double kmax = std::pow(10.0, m.gm_upper_db / 20.0);
        Eigen::MatrixXd Gu = G;
        Gu(0, j) *= 1.05 * kmax;
        const auto mu = mg::siso_margins(v, Gu, 0, j);
        CHECK(mu.status == Status::unstable);
        CHECK(mu.phase_crossovers.empty());
        CHECK(mu.message.find("undefined") != std::string::npos);
        CHECK(mg::siso_margins_sweep(mg::open_loop(v, Gu, 0, j), mg::log_grid(1e-2, 1e4, 100)).status ==
              Status::unstable);
        ++beyond;
      }
    }
  }
  std::cout << "[margins] 3-DOF section: " << checked << " phase crossovers put a closed-loop root on the axis, "
            << beyond << " loops driven unstable beyond their gain margin\n";
  CHECK(checked >= 6);
}

TEST_CASE("T(0) zero to round-off is no crossing; a genuine small T(0) is") {
  // T(s) = eps * s / (s + 1)^2 + delta: T(0) = delta
  StateSpace<double> v;
  v.A.resize(2, 2);
  v.A << 0, 1, -1, -2;
  v.B = Eigen::Vector2d(0, 1);
  v.C = Eigen::RowVector2d(0, 0.5);  // rate output: T(0) = 0 exactly
  v.D = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::MatrixXd G = Eigen::MatrixXd::Ones(1, 1);
  const auto ol = mg::open_loop(v, G, 0, 0);
  REQUIRE(ol.status == Status::ok);
  const mg::SisoResponse r(ol.A, ol.b, ol.c, ol.d);
  CHECK(std::abs(r(0.0)) <= 1e-15);
  CHECK(r.magnitude_scale(0.0) > 0.1);
  CHECK(r.gain_scale() >= r.magnitude_scale(0.0));
  const auto m = mg::siso_margins(ol);
  REQUIRE(m.status == Status::ok);
  for (const auto& p : m.phase_crossovers) CHECK_FALSE(p.at_zero);
  // a genuine static gain is a crossing at omega = 0, down to 1e-8 of the scale
  mg::OpenLoop<double> ol2 = ol;
  ol2.d = 1e-8;
  const auto m2 = mg::siso_margins(ol2);
  REQUIRE(m2.status == Status::ok);
  REQUIRE_FALSE(m2.phase_crossovers.empty());
  CHECK(m2.phase_crossovers.front().at_zero);
  CHECK_THAT(m2.phase_crossovers.front().value, ase_test::WithinRel(1e-8, 1e-12));
  const auto s2 = mg::siso_margins_sweep(ol2, mg::log_grid(1e-3, 1e3, 2000));
  REQUIRE_FALSE(s2.phase_crossovers.empty());
  CHECK(s2.phase_crossovers.front().at_zero);
}

TEST_CASE("siso_margins_sweep: bad grids and options are rejected with the argument named") {
  const auto ol = test_sweep::half_gain_lag();
  REQUIRE(ol.status == Status::ok);
  CHECK_THROWS_WITH(mg::siso_margins_sweep(ol, Eigen::VectorXd::Constant(1, 1.0)),
                    ASE_CONTAINS("'omega'"));
  CHECK_THROWS_WITH(mg::siso_margins_sweep(ol, (Eigen::VectorXd(3) << 0.0, 1.0, 2.0).finished()),
                    ASE_CONTAINS("positive"));
  CHECK_THROWS_WITH(mg::siso_margins_sweep(ol, (Eigen::VectorXd(3) << 1.0, 3.0, 2.0).finished()),
                    ASE_CONTAINS("'omega'"));
  CHECK_THROWS_WITH(mg::siso_margins_sweep(ol, (Eigen::VectorXd(2) << 1.0, NAN).finished()),
                    ASE_CONTAINS("'omega'"));
  mg::SisoOptions bad;
  bad.zero_tol = -1;
  CHECK_THROWS_WITH(mg::siso_margins(ol, bad), ASE_CONTAINS("opt.zero_tol"));
  // a first-order lag at gain 1/2: the only crossing is T(0) = 1/2, so the loop
  // tolerates a gain factor of 2 (+6.02 dB) and has no gain crossover
  const auto m = mg::siso_margins_sweep(ol, mg::log_grid(1e-3, 1e3, 100));
  REQUIRE(m.status == Status::ok);
  CHECK_THAT(m.gm_upper_db, ase_test::WithinRel(20 * std::log10(2.0), 1e-12));
  CHECK(m.gain_crossovers.empty());
  CHECK(m.pm_upper_deg == std::numeric_limits<double>::infinity());
}

