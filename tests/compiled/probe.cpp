// Compiled-mode probe: the same computations built twice, once header-only
// (ase::header_only) and once against the compiled library (ase::ase: extern template
// declarations, instantiations from the library). compare.cmake runs both and requires identical output: every number is
// printed exactly (hexadecimal floating point), so "identical" means bit for bit.
#include <ase/flutter/boundary.hpp>
#include <ase/flutter/pk.hpp>
#include <ase/gust/response.hpp>
#include <ase/gust/spectrum.hpp>
#include <ase/margins/mimo.hpp>
#include <ase/margins/open_loop.hpp>
#include <ase/margins/siso.hpp>
#include <ase/margins/sweep.hpp>
#include <ase/linalg/lyapunov.hpp>
#include <ase/flutter/k_method.hpp>
#include <ase/models/typical_section.hpp>
#include <ase/rfa/fitter.hpp>
#include <ase/statespace/plant.hpp>

#include <cstdio>
#include <vector>

namespace {
void out(const char* what, double v) { std::printf("%s %a\n", what, v); }
void out(const char* what, const Eigen::MatrixXd& m) {
  std::printf("%s %td x %td\n", what, m.rows(), m.cols());
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) std::printf(" %a", m(i, j));
  std::printf("\n");
}
}  // namespace

int main() {
  namespace fl = ase::flutter;
  namespace mg = ase::margins;
  // 2-DOF section: exact reference, minimum-state fit, state-space sweep, p-k
  const ase::models::TypicalSectionParams p;
  const auto sec = ase::models::typical_section(p, Eigen::VectorXd::LinSpaced(21, 0.0, 2.0));
  const auto exact = ase::flutter::k_method(sec);
  out("reference speed", exact.speed);
  out("reference frequency", exact.frequency);
  Eigen::VectorXd roots(4);
  roots << -0.04, -0.15, -0.45, -1.3;
  const auto fit = ase::rfa::fit_minimum_state(sec.table, roots);
  out("fit error", fit.relative_error);
  out("fit D", fit.approximation.D);
  fl::SweepCase sweep;
  sweep.velocities = Eigen::VectorXd::LinSpaced(6, 0.5, 3.0) * sec.reference_speed;
  sweep.n_dev = 4;
  sweep.density = sec.density;
  sweep.semichord = sec.semichord;
  const auto ss = fl::flutter_sweep(
      [&](const ase::FlightCondition& fc) {
        return Eigen::MatrixXd(ase::statespace::aeroelastic_plant(sec.structure, fit.approximation, fc).ss.A);
      },
      sweep);
  out("sweep damping", ss.damping);
  for (const auto& c : ss.crossings) out("crossing speed", c.speed());
  const auto pk = fl::pk_sweep(sec.structure, sec.table, sweep);
  for (const auto& c : pk.crossings) out("p-k crossing speed", c.speed());

  // 3-DOF section with flap: fit by the Fitter class, vehicle, margins, gust
  ase::models::TypicalSectionParams p3;
  p3.flap = ase::models::FlapKind::control;
  p3.gust = true;
  p3.loads = true;
  const auto sec3 = ase::models::typical_section(p3, Eigen::VectorXd::LinSpaced(12, 0.0, 1.5));
  ase::rfa::FitOptions fo;
  fo.lag_count = 3;
  const auto fit3 = ase::rfa::Fitter<double>(fo).fit(sec3.table);
  out("fit3 error", fit3.relative_error);
  const ase::FlightCondition fc{1.5 * sec3.reference_speed, sec3.density, sec3.semichord};
  const std::vector<ase::Sensor> sensors{
      {ase::SensorKind::velocity, (Eigen::RowVectorXd(2) << 0.0, 1.0).finished(), "pitch rate"}};
  const auto plant = ase::statespace::aeroelastic_plant(sec3.structure, fit3.approximation, fc, sensors);
  const auto aug = ase::statespace::augmented_plant(plant, {ase::Actuator{60.0, 1200.0, 8000.0, "flap"}});
  ase::statespace::StateSpace<double> v;
  v.A = aug.ss.A;
  v.B = aug.ss.B.leftCols(1);
  v.C = aug.ss.C;
  v.D = aug.ss.D.leftCols(1);
  Eigen::MatrixXd G(1, 1);
  G << 0.1;
  const auto m = mg::siso_margins(v, G, 0, 0);
  out("gm upper", m.gm_upper_db);
  out("pm upper", m.pm_upper_deg);
  const auto mm = mg::mimo_margins(v, G);
  out("mimo sigma", mm.input.return_difference.sigma);
  const auto plant3 = ase::statespace::aeroelastic_plant(sec3.structure, fit3.approximation, fc);
  const Eigen::Index nh = plant3.nh, nx = plant3.ss.A.rows();
  ase::gust::GustParams gp;
  gp.sigma = 0.01 * fc.velocity;
  gp.scale_length = 50.0 * fc.semichord;
  gp.velocity = fc.velocity;
  gp.lowpass = 30.0 * p3.omega_alpha;  // the filter's low-pass break (gust_filter requires one)
  const auto filt = ase::gust::gust_filter(ase::gust::FilterKind::dryden, gp);
  Eigen::MatrixXd CR = Eigen::MatrixXd::Zero(2 * nh, nx);
  CR.leftCols(2 * nh).setIdentity();
  const auto gsys = ase::gust::augment(plant3.ss.A, Eigen::MatrixXd(plant3.ss.B.rightCols(2)), CR,
                                       Eigen::MatrixXd::Zero(2 * nh, 2), filt);
  const auto gr = ase::gust::analyze(gsys);
  out("gust rms", Eigen::MatrixXd(gr.rms));
  // the Lyapunov solvers directly (compiled: linalg/lyapunov.hpp's list) and the margin sweep
  const Eigen::MatrixXd Aw = gsys.A, Qw = gsys.Bw * gsys.Bw.transpose();
  out("lyapunov X", ase::linalg::Lyapunov<>(Aw).solve(Qw).X);
  out("lyapunov X^T", ase::linalg::Lyapunov<>(Aw).solve_transposed(Qw).X);
  out("sylvester X", ase::linalg::Sylvester<>(Aw, Eigen::MatrixXd(Aw.transpose())).solve(Qw).X);
  const auto ms = mg::siso_margins_sweep(mg::open_loop(v, G, 0, 0), mg::log_grid(1e-2, 1e3, 2000));
  out("sweep gm upper", ms.gm_upper_db);
  out("sweep pm upper", ms.pm_upper_deg);
  return exact.status == ase::Status::ok && fit.status == ase::Status::ok ? 0 : 1;
}
