// Tests of ase/analysis/pipeline.hpp: analyze() on a built-in model (typical section
// with a control flap, actuator, pitch-rate feedback, gust) against the pieces called by
// hand (fit -> validated_flutter, the vehicle and SISO margins, the gust loop closed
// from the formula (4.33) and the Lyapunov RMS), a bad Problem, an ill-posed closed
// loop (a status, never a sweep), and results independent of the thread count.
#include <ase/analysis/pipeline.hpp>
#include <ase/models/typical_section.hpp>

#include <Eigen/Eigenvalues>

#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
namespace an = ase::analysis;
using ase::Status;

namespace test_pipeline {

/// The model of examples/models/typical-section-3dof-control.json, built in C++.
an::Problem section_problem() {
  ase::models::TypicalSectionParams tp;
  tp.flap = ase::models::FlapKind::control;
  tp.gust = true;
  Eigen::VectorXd k(13);
  k << 0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2, 1.5;
  const ase::models::ModelData md = ase::models::typical_section(tp, k);
  an::Problem p;
  p.name = "typical section, control flap";
  p.structure = md.structure;
  p.table = md.table;
  p.reference_speed = md.reference_speed;
  p.fit.lag_count = 4;
  p.actuators = {{30.0, 400.0, 2000.0, "flap"}};
  ase::Sensor pitch, rate;
  pitch.name = "pitch";
  pitch.phi_y = Eigen::RowVector2d(0.0, 1.0);
  rate = pitch;
  rate.name = "pitch_rate";
  rate.kind = ase::SensorKind::velocity;
  p.sensors = {pitch, rate};
  p.gains = Eigen::RowVector2d(0.0, -1.0);
  p.velocities.resize(7);
  p.velocities << 0.2, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5;
  p.density = 1.0;
  p.n_dev = 6;
  p.required_flutter_velocity = 2.0;
  p.margins = {{0, 1, 1.8, false}};
  an::GustRequest g;
  g.scale_length = 100.0;
  g.sigma = 0.05;
  g.velocity = 1.8;
  g.outputs = {"pitch"};
  p.gust = g;
  an::DesignVariable dv;
  dv.name = "pitch_stiffness";
  dv.value = 1.0;
  dv.dK = Eigen::Matrix2d::Zero();
  dv.dK(1, 1) = 0.1;
  p.design_variables = {dv};
  return p;
}

}  // namespace test_pipeline

TEST_CASE("analyze: a typical section gives the numbers of the pieces called by hand", "[analysis]") {
  const an::Problem p = test_pipeline::section_problem();
  std::vector<std::string> stages;
  const an::AnalysisResult r = an::analyze(p, an::AnalysisOptions{}, [&](const an::ProgressEvent& e) {
    if (e.kind == an::ProgressEvent::Kind::begin) stages.push_back(e.stage);
  });
  CHECK(r.nh == 2);
  CHECK(r.nc == 1);
  CHECK(r.ng == 1);
  REQUIRE(stages.size() >= 4);
  CHECK(stages.front() == "fitting the aerodynamics (minimum_state)");

  // the "rfa" fit: minimum state, 4 lags, steady match
  ase::rfa::FitOptions fo;
  fo.lag_count = 4;
  fo.max_iterations = 50;
  const ase::rfa::FitResult<double> fit =
      ase::rfa::Fitter<double, ase::rfa::MinimumState<>, ase::rfa::UniformWeighting,
                       ase::rfa::Constraints<ase::rfa::SteadyMatch>>(fo)
          .fit(p.table);
  CHECK(r.fit.status == fit.status);
  CHECK_THAT(r.fit.result.relative_error, WithinRel(fit.relative_error, 1e-12));
  CHECK(r.fit.result.aero_states() == fit.aero_states());

  // open-loop flutter: validated_flutter on the same structure and table
  ase::flutter::SweepCase sc;
  sc.velocities = p.velocities;
  sc.n_dev = p.n_dev;
  sc.density = p.density;
  sc.semichord = p.table.semichord;
  an::ValidatedFlutterOptions vo;
  vo.fit.max_iterations = 50;
  ase::rfa::TermConstraint steady;
  steady.steady = true;
  vo.fit.constraints.default_set = steady;
  const an::ValidatedFlutterResult vr = an::validated_flutter(p.structure, p.table, sc, vo);
  REQUIRE(r.flutter.has_value());
  REQUIRE(vr.first >= 0);
  REQUIRE(r.flutter->open_loop.first_flutter_velocity.has_value());
  CHECK_THAT(*r.flutter->open_loop.first_flutter_velocity, WithinRel(vr.flutter_speed, 1e-12));
  CHECK(r.flutter->validation->validated == vr.validated);
  // and the exact flutter speed of this section (k-method, Theodorsen) is near: p-k within 0.1 %
  REQUIRE(r.flutter->pk.comparison.has_value());
  CHECK(std::abs(r.flutter->pk.comparison->relative_difference) < 1e-3);
  REQUIRE(r.flutter->closed_loop.has_value());
  CHECK(r.flutter->closed_loop->sweep.conditions.size() == size_t((p.velocities.size() - 1) * p.n_dev + 1));
  REQUIRE(r.flutter->requirement.has_value());
  CHECK(r.flutter->requirement->met.has_value());
  // dV_f/dv: analytic (5.18 with 4.36 / 4.34) against the central differences over the sweeps
  REQUIRE(r.flutter->sensitivities.size() == 1);
  const an::FlutterSensitivity& fs = r.flutter->sensitivities[0];
  REQUIRE(fs.d_open_loop.has_value());
  REQUIRE(fs.d_open_loop_analytic.has_value());
  CHECK_THAT(*fs.d_open_loop_analytic, WithinRel(*fs.d_open_loop, 1e-4));
  REQUIRE(fs.d_closed_loop.has_value());
  REQUIRE(fs.d_closed_loop_analytic.has_value());
  CHECK_THAT(*fs.d_closed_loop_analytic, WithinRel(*fs.d_closed_loop, 1e-4));

  // margins: the vehicle (plant + actuator, no control elements) by hand
  const ase::FlightCondition fc = an::condition(p, 1.8);
  const ase::AugmentedPlant<double> ap =
      ase::augmented_plant(ase::aeroelastic_plant(p.structure, fit.approximation, fc, p.sensors), p.actuators);
  ase::StateSpace<double> vu;
  vu.A = ap.ss.A;
  vu.B = ap.ss.B.leftCols(1);
  vu.C = ap.ss.C;
  vu.D = ap.ss.D.leftCols(1);
  const ase::margins::SisoMargins<double> m = ase::margins::siso_margins(vu, p.gains, 0, 1);
  REQUIRE(r.margins.size() == 1);
  REQUIRE(r.margins[0].siso.has_value());
  CHECK(r.margins[0].status == m.status);
  CHECK_THAT(r.margins[0].siso->gm_upper_db, WithinRel(m.gm_upper_db, 1e-12));
  CHECK_THAT(r.margins[0].siso->closed_loop_abscissa, WithinRel(m.closed_loop_abscissa, 1e-12));
  // the closed-loop abscissa against the eigenvalues of A + B G C (no feed-through here)
  REQUIRE(vu.D.cwiseAbs().maxCoeff() == 0.0);
  const Eigen::MatrixXd Acl = vu.A + vu.B * p.gains * vu.C;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(Acl).eigenvalues();
  CHECK_THAT(r.margins[0].siso->closed_loop_abscissa, WithinAbs(ev.real().maxCoeff(), 1e-10));

  // gust: the loop closed from the formula, the Dryden filter with the default low-pass
  // 10 sqrt(max eig(M^-1 K)) from a symmetric generalized eigensolver, the Lyapunov RMS
  REQUIRE(r.gust.has_value());
  REQUIRE(r.gust->status == Status::ok);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ge(p.structure.Khh, p.structure.Mhh);
  const double lowpass = 10.0 * std::sqrt(ge.eigenvalues().maxCoeff());
  CHECK_THAT(r.gust->params.lowpass, WithinRel(lowpass, 1e-12));
  ase::gust::GustParams gp;
  gp.sigma = 0.05;
  gp.scale_length = 100.0;
  gp.velocity = 1.8;
  gp.lowpass = lowpass;
  const auto filter = ase::gust::gust_filter(ase::gust::FilterKind::dryden, gp);
  const Eigen::MatrixXd B = ap.ss.B, C = ap.ss.C, D = ap.ss.D;
  const Eigen::MatrixXd Abar = ap.ss.A + B.leftCols(1) * p.gains * C;
  const Eigen::MatrixXd Bw = B.rightCols(2) + B.leftCols(1) * p.gains * D.rightCols(2);
  const ase::gust::GustSystem<double> sys =
      ase::gust::augment(Abar, Bw, Eigen::MatrixXd(C.topRows(1)), Eigen::MatrixXd(D.topRows(1).rightCols(2)), filter);
  const ase::gust::GustResponse<double> resp = ase::gust::analyze(sys);
  REQUIRE(resp.status == Status::ok);
  REQUIRE(r.gust->rms.size() == 1);
  CHECK(r.gust->names[0] == "pitch");
  CHECK_THAT(r.gust->rms(0), WithinRel(resp.rms(0), 1e-9));
  // the analytic sensitivity agrees with the pipeline's own central difference
  REQUIRE(r.gust->sensitivities.size() == 1);
  CHECK(r.gust->sensitivities[0].checked);
  CHECK(r.gust->sensitivities[0].max_relative_difference < 1e-4);
}

TEST_CASE("analyze: results do not depend on the thread count", "[analysis]") {
  an::Problem p = test_pipeline::section_problem();
  p.design_variables.clear();
  p.gust.reset();
  an::AnalysisOptions o1, o2;
  o1.margins = o2.margins = false;
  o2.threads = 3;
  const an::AnalysisResult a = an::analyze(p, o1), b = an::analyze(p, o2);
  REQUIRE(a.flutter.has_value());
  REQUIRE(b.flutter.has_value());
  const auto same = [](const ase::flutter::FlutterSweep& x, const ase::flutter::FlutterSweep& y) {
    if (x.crossings.size() != y.crossings.size() || x.roots.rows() != y.roots.rows() ||
        x.roots.cols() != y.roots.cols())
      return false;
    for (size_t i = 0; i < x.crossings.size(); ++i)
      if (x.crossings[i].speed() != y.crossings[i].speed() || x.crossings[i].omega() != y.crossings[i].omega())
        return false;
    return x.roots == y.roots;
  };
  CHECK(same(a.flutter->open_loop.sweep, b.flutter->open_loop.sweep));
  CHECK(same(a.flutter->closed_loop->sweep, b.flutter->closed_loop->sweep));
}

TEST_CASE("analyze: a bad problem is ase::invalid_input naming the argument", "[analysis]") {
  const an::Problem good = test_pipeline::section_problem();
  an::Problem p = good;
  p.velocities.resize(0);
  CHECK_THROWS_AS(an::analyze(p, {}), ase::invalid_input);
  CHECK_THROWS_WITH(an::analyze(p, {}), ASE_CONTAINS("'problem.velocities'"));
  p = good;
  p.gains = Eigen::MatrixXd::Zero(2, 2);
  CHECK_THROWS_WITH(an::analyze(p, {}), ASE_CONTAINS("'problem.gains'"));
  p = good;
  p.density = 0.0;
  CHECK_THROWS_WITH(an::analyze(p, {}), ASE_CONTAINS("'problem.density'"));
  p = good;
  p.design_variables[0].dK = Eigen::MatrixXd::Zero(3, 3);
  CHECK_THROWS_WITH(an::analyze(p, {}), ASE_CONTAINS("'problem.design_variables[0]'"));
  an::AnalysisOptions o;
  o.threads = 0;
  CHECK_THROWS_WITH(an::analyze(good, o), ASE_CONTAINS("'options.threads'"));
  o = {};
  o.max_sweep_gib = 1e-9;  // the limit is checked before the sweep starts
  CHECK_THROWS_WITH(an::analyze(good, o), ASE_CONTAINS("--max-sweep-memory"));
}

TEST_CASE("closed_loop_sweep, gust_loop: an ill-posed closed loop is a status, never a sweep", "[analysis]") {
  // two states, inputs [u; w_G; w_G'], one output with feed-through `feed` from u
  const auto vehicle = [](double feed) {
    ase::StateSpace<double> v;
    v.A.resize(2, 2);
    v.A << -0.2, 2.0, -2.0, -0.3;
    v.B.resize(2, 3);
    v.B << 1.0, 0.3, 0.0, 0.5, -0.2, 0.1;
    v.C.resize(1, 2);
    v.C << 0.7, -0.4;
    v.D.resize(1, 3);
    v.D << feed, 0.2, 0.0;
    return v;
  };
  const Eigen::MatrixXd G = Eigen::MatrixXd::Constant(1, 1, 1.0);  // D G = 1: I - D G singular
  ase::flutter::SweepCase sc;
  sc.velocities = Eigen::Vector3d(1.0, 2.0, 3.0);
  sc.n_dev = 2;
  sc.density = 1.0;
  const auto cond = [](double V) {
    ase::FlightCondition c;
    c.velocity = V;
    c.density = 1.0;
    return c;
  };
  long evaluations = 0;
  const ase::flutter::FlutterSweep ill = an::closed_loop_sweep(
      [&](const ase::FlightCondition& fc) { return vehicle(fc.velocity >= 2.5 ? 1.0 : 0.2); }, G, 1, sc, cond,
      [&] { ++evaluations; });
  CHECK(ill.status == Status::ill_posed);
  CHECK(ill.roots.size() == 0);
  CHECK(ill.crossings.empty());
  CHECK(ill.conditions.size() == 5);
  CHECK_THAT(ill.message, ASE_CONTAINS("ill posed at V = 2.5"));
  // ill posed at the first velocity: nothing is evaluated beyond it
  evaluations = 0;
  const ase::flutter::FlutterSweep ill0 = an::closed_loop_sweep(
      [&](const ase::FlightCondition&) { return vehicle(1.0); }, G, 1, sc, cond, [&] { ++evaluations; });
  CHECK(ill0.status == Status::ill_posed);
  CHECK(evaluations == 0);
  CHECK_THAT(ill0.message, ASE_CONTAINS("ill posed at V = 1"));
  // the gust loop: ill posed is a status with empty matrices, never the open loop
  an::GustPlantMatrices m;
  const ase::StateSpace<double> v = vehicle(1.0);
  m.A = v.A;
  m.B = v.B;
  m.Cv = m.Cz = v.C;
  m.Dv = m.Dz = v.D;
  const an::GustLoop gl = an::gust_loop(m, G, 1);
  CHECK(gl.ill_posed);
  CHECK(gl.A.size() == 0);
  m.Dv(0, 0) = m.Dz(0, 0) = 0.2;
  const an::GustLoop ok = an::gust_loop(m, G, 1);
  REQUIRE_FALSE(ok.ill_posed);
  const Eigen::MatrixXd Acl = m.A + m.B.leftCols(1) * (1.0 / (1.0 - 0.2)) * m.Cv;
  CHECK((ok.A - Acl).cwiseAbs().maxCoeff() < 1e-14);
}
