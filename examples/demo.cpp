// The ase demo — the README's first command (cmake --workflow --preset demo) runs it.
//
// Part 1: the 2-DOF typical section with the Hodges-Pierce parameters
//   (a = -1/5, x_a = 0.1, mu = 20, r_a^2 = 6/25, w_h/w_a = 2/5) and exact
//   Theodorsen aerodynamics: the exact frequency-domain flutter speed (k-method on
//   the exact Q), the p-k speed on the tabulated Q, and the state-space speed from a
//   minimum-state fit with 4 aerodynamic states, side by side.
// Part 2: the 3-DOF section (plunge, pitch, trailing-edge flap driven by a
//   third-order actuator) with a plunge-rate / pitch-rate feedback law and a Sears
//   gust column: fit, open- and closed-loop flutter, SISO margins, MIMO singular-value
//   margins, RMS response to Dryden turbulence.
// Plots (SVG) are written to ./demo-output/.
#include <ase/ase.hpp>
#include <ase/io/svg.hpp>
#include <ase/gust/response.hpp>
#include <ase/gust/spectrum.hpp>
#include <ase/margins/frequency_response.hpp>
#include <ase/margins/mimo.hpp>
#include <ase/margins/open_loop.hpp>
#include <ase/margins/siso.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

namespace {

namespace fl = ase::flutter;
namespace mg = ase::margins;
using ase::Status;

bool check(Status s, const std::string& what, const std::string& msg = {}) {
  if (s == Status::ok) return true;
  std::cerr << "demo: " << what << " returned status " << ase::to_string(s)
            << (msg.empty() ? "" : ": " + msg) << "\n";
  return false;
}

// V-g and V-f diagrams of a sweep, in U/(b w_a) and w/w_a.
void plot_vg(const fl::FlutterSweep& sw, double ref_speed, double omega_alpha,
             const std::string& path, const std::string& title) {
  ase::io::svg::Plot vg, vf;
  vg.title = title + ": V-g";
  vg.x.label = "U / (b w_a)";
  vg.y.label = "damping Re(l) / |Im(l)|";
  vg.y.min = -0.6;
  vg.y.max = 0.3;
  vf.title = title + ": V-f";
  vf.x.label = "U / (b w_a)";
  vf.y.label = "frequency w / w_a";
  vg.ref_lines.push_back({true, 0.0, "g = 0"});
  for (Eigen::Index br = 0; br < sw.roots.rows(); ++br) {
    ase::io::svg::Series sg, sf;
    sg.name = sf.name = "branch " + std::to_string(br);
    bool oscillatory = false;
    for (size_t p = 0; p < sw.conditions.size(); ++p) {
      const std::complex<double> l = sw.roots(br, Eigen::Index(p));
      if (l.imag() <= 1e-9) continue;  // one root of each complex pair; real roots skipped
      oscillatory = true;
      sg.x.push_back(sw.conditions[p].velocity / ref_speed);
      sg.y.push_back(std::max(-0.6, l.real() / l.imag()));
      sf.x.push_back(sw.conditions[p].velocity / ref_speed);
      sf.y.push_back(l.imag() / omega_alpha);
    }
    if (!oscillatory || sf.y.front() > 3.0) continue;  // structural branches only
    vg.series.push_back(sg);
    vf.series.push_back(sf);
  }
  ase::io::svg::write(path, {vg, vf});
}

}  // namespace

int main() {
  std::cout << "ase " << ase::version() << " -- aeroservoelastic modeling and analysis\n";
  std::filesystem::create_directories("demo-output");
  std::cout << std::fixed << std::setprecision(5);
  bool ok = true;

  // ======================= Part 1: 2-DOF flutter, three ways =======================
  std::cout << "\n== 2-DOF typical section (Hodges-Pierce: a=-0.2, x_a=0.1, mu=20, r_a^2=0.24, "
               "w_h/w_a=0.4), exact Theodorsen ==\n";
  const ase::models::TypicalSectionParams hp;  // the defaults are the Hodges-Pierce section
  const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(41, 0.0, 2.0);
  const ase::models::ModelData sec = ase::models::typical_section(hp, k);
  const auto exact = ase::flutter::k_method(sec);
  ok &= check(exact.status, "k_method", exact.message);

  Eigen::VectorXd roots(4);
  roots << -0.04, -0.15, -0.45, -1.3;
  const auto fit = ase::rfa::fit_minimum_state(sec.table, roots);
  ok &= check(fit.status, "fit_minimum_state", fit.message);
  std::cout << "minimum-state fit: " << fit.aero_states() << " aerodynamic states, relative error "
            << std::scientific << std::setprecision(3) << fit.relative_error << std::fixed
            << std::setprecision(5) << ", " << fit.iterations << " D-E iterations\n";

  fl::SweepCase sweep;
  sweep.velocities = Eigen::VectorXd::LinSpaced(11, 0.5, 3.0) * sec.reference_speed;
  sweep.n_dev = 8;
  sweep.density = sec.density;
  sweep.semichord = sec.semichord;
  auto plant_matrix = [&](const ase::FlightCondition& fc) {
    return Eigen::MatrixXd(ase::statespace::aeroelastic_plant(sec.structure, fit.approximation, fc).ss.A);
  };
  const fl::FlutterSweep ss = fl::flutter_sweep(plant_matrix, sweep);
  const fl::PkSweep pk = fl::pk_sweep(sec.structure, sec.table, sweep);
  const fl::FlutterComparison cmp = fl::compare_flutter(ss, pk);
  ok &= check(cmp.status, "compare_flutter");
  const double Ur = sec.reference_speed, wa = hp.omega_alpha;
  std::cout << "flutter speed U/(b w_a)  [frequency w/w_a]\n"
            << "  exact frequency domain (k-method, exact Q) : " << exact.speed / Ur << "  ["
            << exact.frequency / wa << "]\n"
            << "  p-k on the tabulated Q(ik)                 : " << cmp.velocity_pk / Ur << "  ["
            << cmp.frequency_pk / wa << "]\n"
            << "  state space (MS fit, 4 aero states)        : " << cmp.velocity_state_space / Ur
            << "  [" << cmp.frequency_state_space / wa << "]\n"
            << "  state space vs exact: " << std::showpos
            << 100.0 * (cmp.velocity_state_space / exact.speed - 1.0) << " %" << std::noshowpos
            << "  (the error the rational approximation introduces)\n";
  const Eigen::Index div = ss.first(fl::CrossingKind::divergence);
  if (div >= 0)
    std::cout << "  divergence (real root through 0)           : "
              << ss.crossings[size_t(div)].speed() / Ur << "\n";
  plot_vg(ss, Ur, wa, "demo-output/typical-section-2dof-vg.svg", "2-DOF typical section");

  // ============ Part 2: 3-DOF section with flap actuator, control law and gust ============
  std::cout << "\n== 3-DOF typical section: flap on a third-order actuator, Sears gust column, "
               "section loads ==\n";
  ase::models::TypicalSectionParams p3;
  p3.flap = ase::models::FlapKind::control;
  p3.gust = true;
  p3.loads = true;
  p3.structural_damping_g = 0.02;
  const Eigen::VectorXd k3 = Eigen::VectorXd::LinSpaced(16, 0.0, 1.5);
  const ase::models::ModelData sec3 = ase::models::typical_section(p3, k3);
  ase::rfa::FitOptions fo;
  fo.lag_count = 4;
  const auto fit3 = ase::rfa::Fitter<double>(fo).fit(sec3.table);
  ok &= check(fit3.status, "Fitter::fit (3-DOF)", fit3.message);
  std::cout << "minimum-state fit of [Q_hh Q_hc Q_hG; Q_Lh Q_Lc Q_LG]: " << fit3.aero_states()
            << " aerodynamic states, relative error " << std::scientific << std::setprecision(3)
            << fit3.relative_error << std::fixed << std::setprecision(5) << "\n";

  const std::vector<ase::Sensor> sensors{
      {ase::SensorKind::velocity, (Eigen::RowVectorXd(2) << 1.0, 0.0).finished(), "plunge rate"},
      {ase::SensorKind::velocity, (Eigen::RowVectorXd(2) << 0.0, 1.0).finished(), "pitch rate"}};
  const ase::Actuator actuator{60.0, 1200.0, 8000.0, "flap"};
  // gain-open vehicle: actuator command in, the two rates out (4.26)-(4.29)
  auto vehicle_at = [&](const ase::FlightCondition& fc) {
    const auto plant = ase::statespace::aeroelastic_plant(sec3.structure, fit3.approximation, fc, sensors);
    const auto aug = ase::statespace::augmented_plant(plant, {actuator});
    ase::statespace::StateSpace<double> v;
    v.A = aug.ss.A;
    v.B = aug.ss.B.leftCols(1);
    v.C = aug.ss.C;
    v.D = aug.ss.D.leftCols(1);
    return v;
  };
  fl::SweepCase sweep3 = sweep;
  sweep3.velocities = Eigen::VectorXd::LinSpaced(11, 0.5, 4.0) * sec3.reference_speed;
  sweep3.density = sec3.density;
  sweep3.semichord = sec3.semichord;
  sweep3.loop = fl::Loop::open;
  const fl::FlutterSweep open3 = fl::flutter_sweep(
      [&](const ase::FlightCondition& fc) { return Eigen::MatrixXd(vehicle_at(fc).A); }, sweep3);
  sweep3.loop = fl::Loop::closed;
  auto closed_sweep = [&](const Eigen::MatrixXd& Gv) {
    return fl::flutter_sweep(
        [&](const ase::FlightCondition& fc) {
          return Eigen::MatrixXd(mg::closed_loop_matrix(vehicle_at(fc), Gv).A);
        },
        sweep3);
  };
  auto first_flutter = [](const fl::FlutterSweep& s) {
    const Eigen::Index i = s.first(fl::CrossingKind::flutter);
    return i < 0 ? std::numeric_limits<double>::infinity() : s.crossings[size_t(i)].speed();
  };
  // control law u_flap = G [plunge rate; pitch rate], positive feedback (4.30):
  // a coarse search for the gains that raise the closed-loop flutter speed most
  Eigen::MatrixXd G(1, 2);
  double best = -1.0;
  for (double gh : {-0.3, -0.1, 0.0, 0.1, 0.3})
    for (double ga : {-1.0, -0.3, -0.1, 0.1, 0.3, 1.0}) {
      Eigen::MatrixXd Gt(1, 2);
      Gt << gh, ga;
      const fl::FlutterSweep s = closed_sweep(Gt);
      if (s.status != Status::ok && s.status != Status::no_crossing) continue;
      // must be stable at the low end of the sweep
      if (s.damping.col(0).maxCoeff() > 0) continue;
      const double vf = std::min(first_flutter(s), sweep3.velocities(sweep3.velocities.size() - 1));
      if (vf > best) {
        best = vf;
        G = Gt;
      }
    }
  const fl::FlutterSweep closed3 = closed_sweep(G);
  std::cout << "control law (coarse search over plunge-rate and pitch-rate gains): G = [" << G(0, 0)
            << ", " << G(0, 1) << "]\n";
  auto report = [&](const fl::FlutterSweep& s, const char* label) {
    std::cout << label << ": ";
    if (s.crossings.empty()) std::cout << "no crossing up to U/(b w_a) = 4";
    for (const fl::Crossing& c : s.crossings)
      std::cout << (c.kind == fl::CrossingKind::flutter ? "flutter" : "divergence")
                << (c.onset ? " onset" : " recovery") << " at U/(b w_a) = " << c.speed() / Ur
                << (c.kind == fl::CrossingKind::flutter ? " (w/w_a = " + std::to_string(c.omega() / wa) + ")" : std::string())
                << ", branch " << c.branch << "; ";
    std::cout << "\n";
  };
  report(open3, "open loop  ");
  report(closed3, "closed loop");
  plot_vg(closed3, Ur, wa, "demo-output/typical-section-3dof-closed-vg.svg",
          "3-DOF section, closed loop");

  // ---- margins at U/(b w_a) = 1.5 --------------------------------------------------
  const ase::FlightCondition fc{1.5 * sec3.reference_speed, sec3.density, sec3.semichord};
  const ase::statespace::StateSpace<double> v = vehicle_at(fc);
  std::cout << "\nstability margins at U/(b w_a) = 1.5 (every crossing refined; positive feedback, Eq. 4.30)\n";
  for (Eigen::Index j = 0; j < 2; ++j) {
    const auto m = mg::siso_margins(v, G, 0, j);
    if (!check(m.status, "siso_margins", m.message)) {
      ok = false;
      continue;
    }
    std::cout << "  loop opened at G(0," << j << ") [" << sensors[size_t(j)].name << "]: GM +"
              << m.gm_upper_db << " / " << m.gm_lower_db << " dB, PM +" << m.pm_upper_deg << " / "
              << m.pm_lower_deg << " deg (" << m.phase_crossovers.size() << " phase and "
              << m.gain_crossovers.size() << " gain crossings)\n";
  }
  {  // Nyquist plot of the loop opened at the pitch-rate gain
    const auto ol = mg::open_loop(v, G, 0, 1);
    const mg::SisoResponse resp(ol.A, ol.b, ol.c, ol.d);
    const auto ny = mg::nyquist(resp, mg::log_grid(1e-2 * wa, 1e2 * wa, 2000));
    ase::io::svg::Plot np;
    np.title = "Nyquist, loop opened at the pitch-rate gain, U/(b w_a) = 1.5";
    np.x.label = "Re T(iw)";
    np.y.label = "Im T(iw)";
    np.equal_aspect = true;
    np.series = ase::io::svg::nyquist_series(ny.re, ny.im, "w > 0", "w < 0");
    ase::io::svg::write("demo-output/typical-section-3dof-nyquist.svg", {np});
  }
  const auto mm = mg::mimo_margins(v, G);
  if (check(mm.status, "mimo_margins", mm.message))
    std::cout << "  MIMO: min sigma(I - G P) at the plant input = "
              << mm.input.return_difference.sigma << " at w/w_a = "
              << mm.input.return_difference.omega / wa << "\n";
  else
    ok = false;

  // ---- Dryden gust response, open loop (flap held) ----------------------------------
  const auto plant3 = ase::statespace::aeroelastic_plant(sec3.structure, fit3.approximation, fc);
  const Eigen::Index nh = plant3.nh, nx = plant3.ss.A.rows();
  ase::gust::GustParams gp;
  gp.sigma = 0.01 * fc.velocity;  // sigma_w / V = 0.01
  gp.scale_length = 50.0 * fc.semichord;
  gp.velocity = fc.velocity;
  gp.lowpass = 30.0 * wa;
  const auto filt = ase::gust::gust_filter(ase::gust::FilterKind::dryden, gp);
  Eigen::MatrixXd CR = Eigen::MatrixXd::Zero(2 * nh, nx);
  CR.leftCols(2 * nh).setIdentity();
  auto gsys = ase::gust::augment(plant3.ss.A, Eigen::MatrixXd(plant3.ss.B.rightCols(2)), CR,
                                 Eigen::MatrixXd::Zero(2 * nh, 2), filt);
  ase::gust::LoadLayout lay;
  lay.xi = 0;
  lay.xi_dot = nh;
  lay.xa = 2 * nh;
  lay.xg = nx;
  const Eigen::MatrixXd L =
      ase::gust::section_load_rows(fit3.approximation, sec3.structure.MLh, sec3.structure.MLc,
                                   fc.dynamic_pressure(), fc.velocity, fc.semichord, lay, gsys.A, filt.C);
  Eigen::MatrixXd C(gsys.C.rows() + L.rows(), gsys.states());
  C << gsys.C, L;
  gsys.C = C;
  const auto gr = ase::gust::analyze(gsys);
  if (check(gr.status, "gust::analyze", gr.message)) {
    const char* names[] = {"plunge h/b", "pitch alpha", "plunge rate", "pitch rate", "section lift",
                           "pitching moment"};
    std::cout << "\nDryden turbulence (sigma_w/V = 0.01, L_g = 50 b) at U/(b w_a) = 1.5, flap held "
                 "(RMS by Lyapunov, Eq. 7.26):\n";
    std::cout << std::scientific << std::setprecision(4);
    for (Eigen::Index i = 0; i < gr.rms.size() && i < 6; ++i)
      std::cout << "  RMS " << std::left << std::setw(16) << names[i] << std::right << gr.rms(i) << "\n";
    std::cout << "  Lyapunov residual " << gr.residual << "\n" << std::fixed;
    const auto curve = ase::gust::psd_curve(gsys, 1e-2 * wa, 1e2 * wa, 400);
    ase::io::svg::Plot pp;
    pp.title = "Output PSDs, Dryden turbulence (two-sided, 7.12), U/(b w_a) = 1.5";
    pp.x.label = "w / w_a";
    pp.y.label = "PSD";
    pp.x.log = pp.y.log = true;
    for (Eigen::Index i : {Eigen::Index(0), Eigen::Index(1), Eigen::Index(4), Eigen::Index(5)}) {
      ase::io::svg::Series se;
      se.name = names[i];
      for (Eigen::Index j = 0; j < curve.omega.size(); ++j) {
        se.x.push_back(curve.omega(j) / wa);
        se.y.push_back(curve.psd(i, j));
      }
      pp.series.push_back(se);
    }
    ase::io::svg::write("demo-output/typical-section-3dof-gust-psd.svg", {pp});
  } else {
    ok = false;
  }

  std::cout << "\nplots written to " << std::filesystem::absolute("demo-output").string() << "/\n";
  return ok ? 0 : 1;
}
