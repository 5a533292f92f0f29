// Tests of ase/analysis/pipeline.hpp: analyze() on a built-in model (typical section
// with a control flap, actuator, pitch-rate feedback, gust) against the pieces called by
// hand (fit -> validated_flutter, the vehicle and SISO margins, the gust loop closed
// from the formula (4.33) and the Lyapunov RMS), a bad Problem, an ill-posed closed
// loop (a status, never a sweep), and results independent of the thread count.
#include <ase/analysis/pipeline.hpp>
#include <ase/models/strip_wing.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <optional>
#include <sstream>

#include "support/catch.hpp"
#include "support/section_problem.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
namespace an = ase::analysis;
using ase::Status;

namespace test_pipeline {

/// The model of examples/models/typical-section-3dof-control.json (support/section_problem.hpp)
/// with a flutter requirement, a SISO margin, the pitch RMS in a gust and a design variable.
an::Problem section_problem() {
  an::Problem p = ase_test::control_section_problem();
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

/// A free-flying strip wing (rigid plunge and pitch after 4 elastic modes, assumed
/// coordinates) in a vertical gust, tabulated at 12 k from 0.001 to 3 (no k = 0): the
/// rigid-body zero roots of (7.23)-(7.24) as real data leave them.
an::Problem free_free_gust_problem() {
  const ase::models::ModelData md = ase::models::free_free_gust_strip_wing();
  an::Problem p;
  p.name = "free-free strip wing in a gust";
  p.structure = md.structure;
  p.table = md.table;
  p.fit.lag_count = 4;
  ase::Sensor rate, accel;
  rate.name = "pitch_rate";
  rate.kind = ase::SensorKind::velocity;
  rate.phi_y = Eigen::RowVectorXd::Unit(6, 5);
  accel.name = "tip_acceleration";
  accel.kind = ase::SensorKind::acceleration;
  accel.phi_y = Eigen::RowVectorXd::Unit(6, 0) + Eigen::RowVectorXd::Unit(6, 4);
  p.sensors = {rate, accel};
  p.velocities.resize(3);
  p.velocities << 40.0, 80.0, 120.0;
  p.density = md.density;
  an::GustRequest g;
  g.scale_length = 762.0;
  g.sigma = 2.0;
  g.velocity = 100.0;
  p.gust = g;
  an::DesignVariable dv;
  dv.name = "bending_stiffness";
  dv.value = 1.0;
  dv.dK = Eigen::MatrixXd::Zero(6, 6);
  dv.dK(0, 0) = 0.05 * md.structure.Khh(0, 0);
  p.design_variables = {dv};
  return p;
}

/// The dual-number leg of dV_f/dv: the loop matrix at the onset built from the structure
/// with the design variable seeded as a dual (K + v dK, M + v dM, B + v dB; plant,
/// actuators and the closed-loop kernel in dual arithmetic), so dA/dv is the dual part
/// (no (4.36) / (4.34)); dλ/dv by one Newton step on the eigenpair in dual arithmetic
/// (the bordered system, not the left eigenvector of (5.18)); dλ/dV from the eigenvalues
/// of the loop at V ± h (no matrix derivative). dV_f/dv = -Re(dλ/dv) / Re(dλ/dV).
struct DualLeg {
  Eigen::MatrixXd dA;  ///< dA/dv of the loop matrix at V_f
  double dvf = std::numeric_limits<double>::quiet_NaN();
};
DualLeg dual_flutter_speed_derivative(const an::Problem& p, const ase::rfa::FitResult<double>& fit,
                                      const ase::flutter::Crossing& c, bool closed, const an::DesignVariable& d) {
  using Dl = ase::dual<double, 1>;
  using MatD = Eigen::Matrix<Dl, Eigen::Dynamic, Eigen::Dynamic>;
  REQUIRE(p.control.empty());  // series_vehicle is in double; this model has none
  ase::modal::GeneralizedMatrices<Dl> g = p.structure.cast<Dl>();
  auto seed = [](MatD& m, const Eigen::MatrixXd& dm) {
    for (Eigen::Index j = 0; j < dm.cols(); ++j)
      for (Eigen::Index i = 0; i < dm.rows(); ++i) m(i, j).derivatives()(0) = dm(i, j);
  };
  seed(g.Khh, d.dK);
  seed(g.Mhh, d.dM);
  seed(g.Bhh, d.dB);
  const Eigen::Index nc = Eigen::Index(p.actuators.size());
  // the loop matrix in double (g0) or dual (g) at V
  auto loop = [&](const auto& gs, double V) {
    using S = typename std::decay_t<decltype(gs.Khh)>::Scalar;
    using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
    const ase::statespace::AeroelasticPlant<S> pl = ase::statespace::aeroelastic_plant(gs, fit.approximation, an::condition(p, V), p.sensors);
    if (!closed) return Mat(pl.ss.A);
    const ase::statespace::StateSpace<S> P = nc > 0 ? ase::statespace::StateSpace<S>(ase::statespace::augmented_plant(pl, p.actuators).ss) : pl.ss;
    const ase::statespace::ClosedLoop<S> cl =
        ase::statespace::closed_loop(P.A, Mat(P.B.leftCols(nc)), P.C, Mat(P.D.leftCols(nc)), p.gains);
    REQUIRE(cl.ok());
    return Mat(cl.A);
  };
  const double V = c.speed(), w = c.omega();
  const MatD Ad = loop(g, V);
  DualLeg out;
  out.dA.resize(Ad.rows(), Ad.cols());
  ase::detail::derivative_part(Ad, 0, out.dA);
  const Eigen::MatrixXd A0 = ase::value_of(Ad);
  auto nearest = [](const Eigen::MatrixXd& A, std::complex<double> z) {
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    Eigen::Index best = 0;
    for (Eigen::Index i = 1; i < ev.size(); ++i)
      if (std::abs(ev(i) - z) < std::abs(ev(best) - z)) best = i;
    return ev(best);
  };
  const std::complex<double> l0 = nearest(A0, {0.0, w});
  const ase::flutter::EigenPair pair = ase::flutter::eigenvectors(A0, l0, 0);
  REQUIRE(pair.status == Status::ok);
  const ase::flutter::EigenpairStep<Dl> step = ase::flutter::eigenpair_newton_step(Ad, l0, pair.right);
  REQUIRE(step.status == Status::ok);
  const double dre_dv = step.re.derivative(0);
  const ase::modal::GeneralizedMatrices<double>& g0 = p.structure;
  const double h = 1e-4 * V;
  const std::complex<double> lp = nearest(loop(g0, V + h), l0), lm = nearest(loop(g0, V - h), l0);
  const double dre_dV = (lp.real() - lm.real()) / (2 * h);
  out.dvf = -dre_dv / dre_dV;
  return out;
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
  ase::rfa::MinimumState<> ms;
  ms.options.max_iterations = 50;
  const ase::rfa::FitResult<double> fit =
      ase::rfa::Fitter<double, ase::rfa::MinimumState<>, ase::rfa::UniformWeighting,
                       ase::rfa::Constraints<ase::rfa::SteadyMatch>>(fo, ms)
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
  vo.minimum_state.max_iterations = 50;
  ase::rfa::TermConstraint steady;
  steady.steady = true;
  vo.fit.constraints.default_set = steady;
  // one model for every analysis: the "rfa" fit is the first candidate, the band of the
  // margin and gust requests is checked
  vo.candidates.push_back(fit);
  vo.band_k_max = an::detail::analysis_band(p, an::AnalysisOptions{});
  CHECK(vo.band_k_max > 0);
  const an::ValidatedFlutterResult vr = an::validated_flutter(p.structure, p.table, sc, vo);
  REQUIRE(r.flutter.has_value());
  CHECK(r.model.validated == vr.validated);
  CHECK(r.model.validated);
  CHECK((r.model.fit.approximation.E - vr.fit.approximation.E).norm() == 0.0);
  CHECK((r.model.fit.approximation.E - r.flutter->validation->fit.approximation.E).norm() == 0.0);
  // the model is the "rfa" fit exactly when it passed the validation
  CHECK((r.model.source == "rfa") == (vr.attempts.front().supplied && vr.attempts.front().accepted));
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
  // the dual-number leg: dA/dv of the loop matrix from the plant and the
  // closed-loop kernel in dual arithmetic equals loop_matrix_derivative ((4.36), (4.34)),
  // and dV_f/dv from it (Newton step in duals, dλ/dV from eigenvalues) equals the analytic
  REQUIRE(r.flutter->validation.has_value());
  REQUIRE(r.flutter->validation->first >= 0);
  const ase::rfa::FitResult<double>& ffit = r.flutter->validation->fit;  // the fit the sweeps used
  const ase::flutter::Crossing& open_onset =
      r.flutter->validation->comparison[size_t(r.flutter->validation->first)].state_space;
  const an::DesignVariable& dvar = p.design_variables[0];
  const auto check_dual_leg = [&](const ase::flutter::Crossing& onset, bool closed,
                                  const std::optional<double>& analytic) {
    INFO((closed ? "closed loop" : "open loop"));
    REQUIRE(an::flutter_speed_derivative(p, ffit, onset, closed, dvar) == analytic);
    const test_pipeline::DualLeg dual = test_pipeline::dual_flutter_speed_derivative(p, ffit, onset, closed, dvar);
    const Eigen::MatrixXd dA = an::loop_matrix_derivative(p, ffit, onset.speed(), closed, dvar);
    REQUIRE(dA.rows() == dual.dA.rows());
    CHECK((dual.dA - dA).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, dA.cwiseAbs().maxCoeff()));
    CHECK(dA.cwiseAbs().maxCoeff() > 0.0);
    CHECK(std::abs(dual.dvf / *analytic - 1.0) < 1e-6);
  };
  check_dual_leg(open_onset, false, fs.d_open_loop_analytic);
  const ase::flutter::FlutterSweep& cs = r.flutter->closed_loop->sweep;
  const Eigen::Index cf = cs.first(ase::flutter::CrossingKind::flutter);
  REQUIRE(cf >= 0);
  check_dual_leg(cs.crossings[size_t(cf)], true, fs.d_closed_loop_analytic);

  // margins: the vehicle (plant + actuator, no control elements) by hand
  const ase::FlightCondition fc = an::condition(p, 1.8);
  const ase::statespace::AugmentedPlant<double> ap =
      ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(p.structure, r.model.fit.approximation, fc, p.sensors), p.actuators);
  ase::statespace::StateSpace<double> vu;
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
  // the gust response uses the model's own "rfa" fit (docs/gust.md, "Which fit")
  CHECK(r.gust->fit == "rfa");
  const ase::statespace::AugmentedPlant<double> ap_rfa =
      ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(p.structure, fit.approximation, fc, p.sensors), p.actuators);
  const Eigen::MatrixXd B = ap_rfa.ss.B, C = ap_rfa.ss.C, D = ap_rfa.ss.D;
  const Eigen::MatrixXd Abar = ap_rfa.ss.A + B.leftCols(1) * p.gains * C;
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
    ase::statespace::StateSpace<double> v;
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
  const ase::statespace::StateSpace<double> v = vehicle(1.0);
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

TEST_CASE("analyze: gust RMS of a free-free model through the rigid-body reduction (7.23)-(7.24)", "[analysis][gust]") {
  an::Problem p = test_pipeline::free_free_gust_problem();
  an::AnalysisOptions o;
  o.flutter = false;
  o.margins = false;
  SECTION("without the reduction: the nearly neutral rigid-body roots stay in the RMS, and a warning says so") {
    // the fitted plunge column (no k = 0) is not exactly zero: the two rigid-body zero
    // roots become a slow, nearly neutral pair instead of an unbounded response
    const an::AnalysisResult r = an::analyze(p, o);
    REQUIRE(r.gust.has_value());
    CHECK(r.gust->rigid_body_modes == 2);
    CHECK(r.gust->slowest_root < 0.1);
    CHECK_THAT(r.gust->message, ASE_CONTAINS("gust.rigid_body"));
    CHECK(!r.gust->reduced);
  }
  SECTION("with it: finite RMS, the library pieces by hand, analytic sensitivities vs central differences") {
    p.gust->delete_modes = {4};
    p.gust->zero_root_mode = 5;
    // the fitted table (no k = 0) leaves theta = Z'/V a small real root (2.1e-6 1/s here,
    // |lambda0| / |A| = 7e-12): within the default zero_root_tol = 1e-8
    const an::AnalysisResult r = an::analyze(p, o);
    REQUIRE(r.gust.has_value());
    INFO(r.gust->message);
    REQUIRE(r.gust->status == Status::ok);
    CHECK(r.gust->message.empty());
    CHECK(r.gust->rigid_body_modes == 2);
    CHECK(r.gust->reduced);
    CHECK(r.gust->zero_root_eliminated);
    CHECK(r.gust->states == r.gust->full_states - 2);
    REQUIRE(r.gust->rms.size() == 2);
    CHECK((r.gust->rms.array() > 0).all());
    CHECK(r.gust->rms.allFinite());
    // the same by hand: the pipeline's system (of the model's own "rfa" fit), gust::reduce, gust::analyze
    CHECK(r.gust->fit == "rfa");
    const ase::rfa::FitResult<double>& fit = r.fit.result;
    const an::detail::GustSetup u = an::detail::gust_setup(p);
    const an::detail::GustEval e = an::detail::gust_eval(p, fit, p.structure, u);
    ase::gust::Reduction red;
    red.remove_states = {4};
    red.eliminate_zero_root = true;
    red.zero_root_state = 5;
    const auto rs = ase::gust::reduce(e.sys, red);
    REQUIRE(rs.status == Status::ok);
    const auto resp = ase::gust::analyze(rs.system);
    REQUIRE(resp.status == Status::ok);
    for (Eigen::Index i = 0; i < 2; ++i) {
      CHECK_THAT(r.gust->rms(i), WithinRel(resp.rms(i), 1e-12));
      // Lyapunov vs frequency-domain integration of the reduced system's PSD
      const auto q = ase::gust::mean_square_by_integration(rs.system, i, 1.0);
      REQUIRE(q.status == Status::ok);
      // 3e-5: the acceleration's mean square is accurate to about 2e-5 (see below; 1.8e-5 measured)
      CHECK_THAT(resp.mean_square(i), WithinRel(q.value, 3e-5));
    }
    CHECK(std::abs(rs.zero_root) <= 1e-8 * e.sys.A.norm());
    CHECK(r.gust->zero_root == rs.zero_root);
    REQUIRE(r.gust->sensitivities.size() == 1);
    const an::GustSensitivityResult& gs = r.gust->sensitivities[0];
    CHECK(gs.status == Status::ok);
    REQUIRE(gs.checked);
    REQUIRE(gs.d_rms.size() == 2);
    REQUIRE(gs.d_rms[0].has_value());
    REQUIRE(gs.d_rms[1].has_value());
    // pitch rate: analytic (7.29)-(7.30) through reduce_derivative vs central differences; the
    // validated model's RMS is accurate to about 1e-5 relative, so the step is 0.01 (measured:
    // the central differences at 0.1, 0.05, 0.02, 0.01, 0.005 agree with the analytic
    // -3.3105e-4 within 4e-5, at 0.001 within 1.5e-4)
    an::Problem q = p;
    q.design_variables[0].step = 0.01;
    const an::AnalysisResult r1 = an::analyze(q, o);
    REQUIRE(r1.gust->sensitivities.size() == 1);
    CHECK_THAT(*gs.d_rms[0], WithinRel(r1.gust->sensitivities[0].d_rms_difference[0], 1e-4));
    // the tip acceleration (rigid plunge included) has an RMS accurate to about 1e-5 relative
    // (C = phi A rows of size |A| = 3e5 against slow states): its central differences are
    // noise at every step (measured on this model: -4.6e-3 .. +1.1e-2 over steps 0.001-0.1,
    // against the analytic 6.3e-4), so the pipeline's own check must say it failed, not ok
    const an::GustSensitivityResult& g1 = r1.gust->sensitivities[0];
    if (!(g1.max_relative_difference <= an::gust_check_tolerance)) CHECK(g1.check_status != Status::ok);
    // the theta state is the manual's choice, but any state where the zero root's
    // eigenvector is non-zero gives the same RMS of outputs that do not see that mode
    // (rates, accelerations: C v = 0): here the first bending mode
    an::Problem b = p;
    b.gust->zero_root_mode = 0;
    b.design_variables.clear();
    const an::AnalysisResult rb = an::analyze(b, o);
    REQUIRE(rb.gust->status == Status::ok);
    CHECK_THAT(rb.gust->rms(0), WithinRel(r.gust->rms(0), 1e-5));
    CHECK_THAT(rb.gust->rms(1), WithinRel(r.gust->rms(1), 1e-4));
  }
  SECTION("bad reduction requests name the argument") {
    p.gust->delete_modes = {6};
    CHECK_THROWS_WITH(an::analyze(p, o), ASE_CONTAINS("'p.gust.delete_modes[0]'"));
    p.gust->delete_modes = {4, 4};
    CHECK_THROWS_WITH(an::analyze(p, o), ASE_CONTAINS("must not repeat"));
    p.gust->delete_modes = {4};
    p.gust->zero_root_mode = 4;
    CHECK_THROWS_WITH(an::analyze(p, o), ASE_CONTAINS("'p.gust.zero_root_mode'"));
  }
  SECTION("no real zero root to eliminate is a status, not a number") {
    // without deleting the plunge displacement, the two rigid-body roots form a slow
    // complex pair (the fitted plunge stiffness is not exactly zero): no real zero root
    p.gust->zero_root_mode = 5;
    const an::AnalysisResult r = an::analyze(p, o);
    REQUIRE(r.gust.has_value());
    CHECK(r.gust->status == Status::degenerate);
    CHECK_THAT(r.gust->message, ASE_CONTAINS("zero root"));
  }
}

namespace test_pipeline {

// The series connection the pipeline's vehicle must equal, written out block by block
// (independent of ControlSystem / gain_open_vehicle): element e reads S_e y_p, so
// A_v = [A_p 0; B_e S_e C_p A_e], B_v = [B_p; B_e S_e D_p], C_v = [D_e S_e C_p C_e],
// D_v = [D_e S_e D_p] (block rows per element, element states after the plant's).
ase::statespace::StateSpace<double> series_by_hand(const ase::statespace::StateSpace<double>& P, const an::Problem& p, bool derivative) {
  Eigen::Index nxe = 0, nye = 0;
  for (const an::ControlElement& e : p.control) {
    nxe += e.A.rows();
    nye += e.C.rows();
  }
  const Eigen::Index nx = P.A.rows(), nu = P.B.cols();
  ase::statespace::StateSpace<double> v;
  v.A.setZero(nx + nxe, nx + nxe);
  v.B.setZero(nx + nxe, nu);
  v.C.setZero(nye, nx + nxe);
  v.D.setZero(nye, nu);
  v.A.topLeftCorner(nx, nx) = P.A;
  v.B.topRows(nx) = P.B;
  Eigen::Index xo = nx, yo = 0;
  for (const an::ControlElement& e : p.control) {
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(Eigen::Index(e.inputs.size()), P.C.rows());
    for (size_t q = 0; q < e.inputs.size(); ++q)
      for (size_t r = 0; r < p.sensors.size(); ++r)
        if (p.sensors[r].name == e.inputs[q]) S(Eigen::Index(q), Eigen::Index(r)) = 1.0;
    const Eigen::Index n = e.A.rows(), m = e.C.rows();
    v.A.block(xo, 0, n, nx) = e.B * S * P.C;
    if (!derivative) v.A.block(xo, xo, n, n) = e.A;
    v.B.middleRows(xo, n) = e.B * S * P.D;
    v.C.block(yo, 0, m, nx) = e.D * S * P.C;
    if (!derivative) v.C.block(yo, xo, m, n) = e.C;
    v.D.middleRows(yo, m) = e.D * S * P.D;
    xo += n;
    yo += m;
  }
  return v;
}

void check_close(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double rel, const char* what) {
  INFO(what);
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  const double scale = b.size() > 0 && b.cwiseAbs().maxCoeff() > 0 ? b.cwiseAbs().maxCoeff() : 1.0;
  CHECK((a - b).cwiseAbs().maxCoeff() <= rel * scale);
}

// Two control elements reading overlapping sensors: "lead" reads pitch and pitch_rate,
// "blend" reads pitch_rate, the accelerometer and pitch_rate again.
an::Problem two_element_problem() {
  an::Problem p = section_problem();
  ase::Sensor acc;
  acc.name = "plunge_accel";
  acc.kind = ase::SensorKind::acceleration;
  acc.phi_y = Eigen::RowVector2d(1.0, -0.3);
  p.sensors.push_back(acc);
  an::ControlElement lead, blend;
  lead.name = "lead";
  lead.inputs = {"pitch", "pitch_rate"};
  lead.outputs = {"u_lead"};
  lead.A = (Eigen::Matrix2d() << -3.0, 1.0, 0.0, -5.0).finished();
  lead.B = (Eigen::Matrix2d() << 1.0, 0.5, -0.25, 2.0).finished();
  lead.C = Eigen::RowVector2d(0.7, -1.1);
  lead.D = Eigen::RowVector2d(0.2, 0.3);
  blend.name = "blend";
  blend.inputs = {"pitch_rate", "plunge_accel", "pitch_rate"};
  blend.outputs = {"u_rate", "u_acc"};
  blend.A = Eigen::MatrixXd::Constant(1, 1, -8.0);
  blend.B = Eigen::RowVector3d(1.0, 0.1, -0.5);
  blend.C = Eigen::Vector2d(2.0, -1.0);
  blend.D = (Eigen::Matrix<double, 2, 3>() << 0.0, 0.01, 0.4, 0.05, -0.02, 0.0).finished();
  p.control = {lead, blend};
  p.gains = Eigen::RowVector3d(-0.5, -0.2, 0.1);
  p.margins.clear();
  p.gust->outputs.clear();
  p.design_variables[0].dM = Eigen::Matrix2d::Zero();
  p.design_variables[0].dM(0, 0) = 0.05;
  return p;
}

}  // namespace test_pipeline

TEST_CASE("the pipeline's vehicle is the chapter-4 ControlSystem + gain_open_vehicle: equal to the series "
          "connection by hand, its derivative to central differences", "[analysis][vehicle]") {
  using namespace test_pipeline;
  an::Problem p = two_element_problem();
  const ase::rfa::FitResult<double> fit = an::fit_problem(p);
  const ase::FlightCondition fc = an::condition(p, 1.8);
  const bool actuators = GENERATE(true, false);
  if (!actuators) {  // the aeroelastic plant: inputs [delta; delta'; delta''; w; w'], D from the accelerometer
    p.actuators.clear();
    p.gains.resize(0, 0);
  }
  INFO("actuators: " << actuators);
  const ase::statespace::AeroelasticPlant<double> pl = an::plant_at(p, p.structure, fit, fc);
  const ase::statespace::StateSpace<double> P = actuators ? ase::statespace::augmented_plant(pl, p.actuators).ss : pl.ss;
  const ase::statespace::StateSpace<double> v = an::vehicle_at(p, p.structure, fit, fc);
  const ase::statespace::StateSpace<double> h = series_by_hand(P, p, false);
  CHECK(v.A.rows() == P.A.rows() + 3);
  CHECK(v.B.cols() == P.B.cols());
  check_close(v.A, h.A, 1e-14, "A_v");
  check_close(v.B, h.B, 1e-14, "B_v");
  check_close(v.C, h.C, 1e-14, "C_v");
  check_close(v.D, h.D, 1e-14, "D_v");
  if (!actuators) CHECK(h.D.leftCols(3).cwiseAbs().maxCoeff() > 0);  // the accelerometer's feed-through from delta''
  CHECK(v.output_names == std::vector<std::string>{"u_lead", "u_rate", "u_acc"});
  CHECK(v.state_names[size_t(P.A.rows())] == "lead.x1");
  CHECK(v.state_names.back() == "blend.x1");
  CHECK(v.input_names == P.input_names);

  // the derivative for the design variable (dK and dM: the plant is nonlinear in it)
  const an::DesignVariable& d = p.design_variables[0];
  const Eigen::MatrixXd dAp2 = ase::statespace::plant_derivative(pl, d.dK, d.dM, Eigen::MatrixXd(), d.dB);
  const ase::statespace::Vehicle<double> veh =
      actuators ? an::problem_vehicle(p, ase::statespace::augmented_plant(pl, p.actuators)) : an::problem_vehicle(p, pl);
  const ase::statespace::StateSpace<double> dv = an::vehicle_system(veh, ase::statespace::vehicle_derivative(veh, dAp2));
  const double step = 1e-4;
  Eigen::VectorXd dvp(1), dvm(1);
  dvp << step;
  dvm << -step;
  const ase::statespace::StateSpace<double> vp = an::vehicle_at(p, an::perturbed(p, dvp), fit, fc);
  const ase::statespace::StateSpace<double> vm = an::vehicle_at(p, an::perturbed(p, dvm), fit, fc);
  check_close(dv.A, (vp.A - vm.A) / (2 * step), 1e-6, "dA_v");
  check_close(dv.B, (vp.B - vm.B) / (2 * step), 1e-6, "dB_v");
  check_close(dv.C, (vp.C - vm.C) / (2 * step), 1e-6, "dC_v");
  check_close(dv.D, (vp.D - vm.D) / (2 * step), 1e-6, "dD_v");
  CHECK(dv.A.cwiseAbs().maxCoeff() > 1e-3);
  CHECK(dv.C.cwiseAbs().maxCoeff() > 1e-6);  // through the accelerometer read by "blend"
  // and the hand-built series connection of the plant derivative (linear in the plant)
  const ase::statespace::StateSpace<double> dh = series_by_hand(an::plant_derivative_system(veh, ase::statespace::vehicle_derivative(veh, dAp2)), p, true);
  check_close(dv.A, dh.A, 1e-14, "dA_v by hand");
  check_close(dv.D, dh.D, 1e-14, "dD_v by hand");
  if (actuators) {
    // the closed loop (4.33) and its derivative (4.34) against central differences
    const Eigen::MatrixXd dA = an::loop_matrix_derivative(p, fit, 1.8, true, d);
    const Eigen::MatrixXd Ap = an::detail::loop_matrix(p, an::perturbed(p, dvp), fit, 1.8, true);
    const Eigen::MatrixXd Am = an::detail::loop_matrix(p, an::perturbed(p, dvm), fit, 1.8, true);
    REQUIRE(Ap.size() > 0);
    check_close(dA, (Ap - Am) / (2 * step), 1e-6, "dA closed loop");
    // the whole analysis runs on it
    an::AnalysisOptions o;
    o.margins = false;
    const an::AnalysisResult r = an::analyze(p, o);
    REQUIRE(r.flutter.has_value());
    CHECK(r.flutter->closed_loop.has_value());
    REQUIRE(r.gust.has_value());
    CHECK(r.gust->names == std::vector<std::string>{"pitch", "pitch_rate", "plunge_accel", "u_lead", "u_rate", "u_acc"});
  }
}

TEST_CASE("control_wiring: a control input naming no sensor is ase::invalid_input", "[analysis][vehicle]") {
  an::Problem p = test_pipeline::two_element_problem();
  p.control[1].inputs[1] = "nope";
  CHECK_THROWS_WITH(an::control_wiring(p), ASE_CONTAINS("'problem.control[1].inputs[1]' must name a sensor; found 'nope'"));
  p = test_pipeline::two_element_problem();
  p.control[0].D.resize(1, 3);
  CHECK_THROWS_WITH(an::control_wiring(p), ASE_CONTAINS("'problem.control[0]' ('lead') must have"));
}

TEST_CASE("analyze: one validated model for every analysis, also when flutter is not asked for", "[analysis][model]") {
  const an::Problem p = test_pipeline::section_problem();
  an::AnalysisOptions all;
  const an::AnalysisResult r = an::analyze(p, all);
  REQUIRE(r.flutter.has_value());
  REQUIRE(r.flutter->validation.has_value());
  CHECK(r.model.validated);
  CHECK(r.model.status == Status::ok);
  // margins and gust only: the validation still makes the model, and it is the same one
  an::AnalysisOptions no_flutter;
  no_flutter.flutter = false;
  const an::AnalysisResult m = an::analyze(p, no_flutter);
  CHECK(!m.flutter.has_value());
  CHECK(m.model.validated);
  CHECK((m.model.fit.approximation.E - r.model.fit.approximation.E).norm() == 0.0);
  REQUIRE(m.margins.size() == 1);
  REQUIRE(m.margins[0].siso.has_value());
  CHECK(m.margins[0].siso->gm_upper_db == r.margins[0].siso->gm_upper_db);
  REQUIRE(m.gust.has_value());
  CHECK(m.gust->rms(0) == r.gust->rms(0));
  // the exported state space is the model's
  const an::VehicleExport e = an::vehicle_export(p, r.model.fit, 1.8);
  const ase::statespace::StateSpace<double> v = an::vehicle_at(p, p.structure, r.model.fit, an::condition(p, 1.8));
  REQUIRE(e.vehicle.A.rows() == v.A.rows());
  CHECK((e.vehicle.A - v.A).norm() == 0.0);
  // validation off: the "rfa" fit is the model, unchecked
  an::Problem off = p;
  off.validation.enabled = false;
  const an::AnalysisResult o = an::analyze(off, no_flutter);
  CHECK(!o.model.validated);
  CHECK(o.model.source == "rfa");
  CHECK((o.model.fit.approximation.E - o.fit.result.approximation.E).norm() == 0.0);
  // warnings never make the status: a result whose only findings are warnings is ok
  bool only_warnings = true;
  for (const an::Finding& f : r.findings) only_warnings = only_warnings && f.kind == an::Finding::Kind::warning;
  if (only_warnings) CHECK(r.status == Status::ok);
}
