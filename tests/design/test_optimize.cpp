// Tests of ase/design/driver.hpp with the NLopt back end (ase/design/nlopt.hpp): optima
// whose answer a scan of the analysis (analysis::analyze, not the design evaluation) locates
// independently, one and two variables, SLSQP and MMA/CCSA; the combined case (mass and a
// feedback gain against flutter, a gain margin and a gust load) where tightening the flutter
// requirement moves the optimum as the multiplier says; bad design input ending with a clear
// status (a singular mass at a bound, an infeasible start, an unmeetable requirement).
#include <ase/design.hpp>

#include <functional>

#include "design/design_models.hpp"
#include "support/catch.hpp"

#if ASE_TEST_NLOPT
#include <ase/design/nlopt.hpp>

namespace ds = ase::design;
namespace an = ase::analysis;
using ase::Status;

namespace test_optimize {

/// A spar thickness t: pitch stiffness + 20 % K_αα and pitch inertia + 2 % M_αα per unit,
/// mass 1 per unit; the second variable (two_variables) a plunge spring, mass 0.5 per unit.
ds::DesignProblem spar_problem(double v_req, bool two_variables) {
  ds::DesignProblem d;
  d.analysis = design_models::section_analysis();
  const an::Problem& a = d.analysis;
  d.variables = {design_models::diagonal_variable("spar", 1.0, 0.3, 3.0, 1, 0.2 * a.structure.Khh(1, 1),
                                                  0.02 * a.structure.Mhh(1, 1), 1.0)};
  if (two_variables)
    d.variables.push_back(design_models::diagonal_variable("plunge_spring", 1.0, 0.3, 3.0, 0, 0.3 * a.structure.Khh(0, 0), 0.0, 0.5));
  d.objective.mass0 = 10.0;
  ds::Constraint vf;
  vf.kind = ds::ConstraintKind::flutter_velocity;
  vf.closed = false;
  vf.required_velocity = v_req;
  d.constraints = {vf};
  return d;
}

/// The open-loop flutter speed of the analysis (analysis::analyze, flutter only) at design v.
double analysis_flutter_speed(const ds::DesignProblem& d, const Eigen::VectorXd& v) {
  an::Problem q = ds::problem_at(d, v);
  q.gains.resize(0, 0);  // the open loop only
  an::AnalysisOptions o;
  o.margins = false;
  o.gust = false;
  const an::AnalysisResult r = an::analyze(q, o);
  REQUIRE(r.flutter.has_value());
  REQUIRE(r.flutter->open_loop.first_flutter_velocity.has_value());
  return *r.flutter->open_loop.first_flutter_velocity;
}

/// The root of f on [a, b] (f(a), f(b) of opposite signs) by bisection to |b - a| <= tol.
double bisect(const std::function<double(double)>& f, double a, double b, double tol) {
  double fa = f(a);
  REQUIRE(fa * f(b) < 0);
  while (b - a > tol) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

ds::DriverOptions options(const std::string& algorithm) {
  ds::DriverOptions o;
  o.optimizer.algorithm = algorithm;
  o.optimizer.max_evaluations = 100;
  return o;
}

}  // namespace test_optimize

TEST_CASE("optimize: one variable, the optimum a scan of the analysis locates (SLSQP, MMA, CCSA)", "[design][nlopt]") {
  const double v_req = 2.3;
  const ds::DesignProblem d = test_optimize::spar_problem(v_req, false);
  const ds::Context c = ds::prepare(d, ds::baseline_fit(d));
  // the scan: V_f of the analysis equals the requirement at the lightest spar
  const double t_star = test_optimize::bisect(
      [&](double t) { return test_optimize::analysis_flutter_speed(d, Eigen::VectorXd::Constant(1, t)) - v_req; }, 0.3,
      3.0, 1e-9);
  ds::NloptOptimizer nlopt;
  for (const std::string alg : {"slsqp", "mma", "ccsa"}) {
    const ds::DesignResult r = ds::optimize(d, c, nlopt, test_optimize::options(alg));
    INFO(alg << ": " << r.message);
    WARN(alg << ": t = " << r.v(0) << " (scan " << t_star << ", relative " << (r.v(0) - t_star) / t_star << "), g = "
             << r.final.rows[0].value << ", KKT residual " << r.kkt_residual << ", " << r.evaluations << " evaluations");
    CHECK(r.status == Status::ok);
    CHECK(r.outcome == "optimal");
    CHECK(std::abs(r.v(0) - t_star) <= 1e-4 * t_star);
    CHECK(std::abs(r.final.rows[0].value) <= 1e-6);
    CHECK(r.kkt_residual < 1e-3);
    REQUIRE(r.active.size() == 1);
    CHECK(r.multipliers(0) > 0);
    CHECK(!r.history.empty());
  }
}

TEST_CASE("optimize: two variables, flutter speed and a frequency bound active, located by a scan", "[design][nlopt]") {
  const double v_req = 2.3;
  ds::DesignProblem d = test_optimize::spar_problem(v_req, true);
  const ds::Context c0 = ds::prepare(d, ds::baseline_fit(d));
  // the plunge frequency bound: 10 % above the baseline's
  const ds::Evaluation e0 = ds::evaluate(d, c0, ds::initial_design(d));
  (void)e0;
  Eigen::VectorXd w2;
  Eigen::MatrixXd modes;
  REQUIRE(ds::detail::natural_modes(d.analysis.structure.Khh, d.analysis.structure.Mhh, w2, modes));
  ds::Constraint f;
  f.kind = ds::ConstraintKind::frequency;
  f.mode = 0;
  f.lower = 1.1 * std::sqrt(w2(0));
  d.constraints.push_back(f);
  const ds::Context c = ds::prepare(d, c0.fit);
  // the scan: for a spar t, the plunge spring s(t) that puts mode 0 on its bound (eigenvalues
  // of (K, M)), then t with V_f(t, s(t)) = V_req (the analysis)
  auto spring_for = [&](double t) {
    return test_optimize::bisect(
        [&](double s) {
          const ase::modal::GeneralizedMatrices<double> g = ds::structure_at<double>(d, Eigen::Vector2d(t, s));
          Eigen::VectorXd l;
          Eigen::MatrixXd m;
          REQUIRE(ds::detail::natural_modes(g.Khh, g.Mhh, l, m));
          return std::sqrt(l(0)) - f.lower;
        },
        0.3, 3.0, 1e-12);
  };
  const double t_star = test_optimize::bisect(
      [&](double t) { return test_optimize::analysis_flutter_speed(d, Eigen::Vector2d(t, spring_for(t))) - v_req; }, 0.3,
      3.0, 1e-9);
  const double s_star = spring_for(t_star);
  ds::NloptOptimizer nlopt;
  for (const std::string alg : {"slsqp", "ccsa"}) {
    const ds::DesignResult r = ds::optimize(d, c, nlopt, test_optimize::options(alg));
    INFO(alg << ": " << r.message);
    WARN(alg << ": v = [" << r.v.transpose() << "] (scan " << t_star << ", " << s_star << "), g = [" << r.final.values().transpose()
             << "], KKT residual " << r.kkt_residual << ", " << r.evaluations << " evaluations");
    CHECK(r.status == Status::ok);
    CHECK(std::abs(r.v(0) - t_star) <= 1e-4 * t_star);
    CHECK(std::abs(r.v(1) - s_star) <= 1e-4 * s_star);
    CHECK(r.final.rows.size() == 2);
    for (const ds::Row& row : r.final.rows) CHECK(std::abs(row.value) <= 1e-6);
    CHECK(r.kkt_residual < 1e-3);
    REQUIRE(r.multipliers.size() == 2);
    CHECK(r.multipliers.minCoeff() > 0);
  }
}

TEST_CASE("optimize: mass and a feedback gain against flutter, a gain margin and a gust load, a tighter flutter "
          "requirement moves the optimum as its multiplier says",
          "[design][nlopt]") {
  auto problem = [](double v_req) {
    ds::DesignProblem d = test_optimize::spar_problem(v_req, false);
    d.variables.push_back(design_models::gain_variable("pitch_rate_gain", 0, 1, -0.5, -3.0, 0.0));
    d.constraints[0].closed = true;
    ds::Constraint gm;
    gm.kind = ds::ConstraintKind::gain_margin;
    gm.velocity = 1.8;
    gm.input = 0;
    gm.output = 1;
    gm.required = 8.0;  // limits the feedback gain
    d.constraints.push_back(gm);
    ds::Constraint gr;
    gr.kind = ds::ConstraintKind::gust_rms;
    gr.gust_output = "pitch";
    gr.allowable = 0.0125;  // asks for feedback (the RMS is 0.0117 at gain -1)
    d.constraints.push_back(gr);
    return d;
  };
  const double vr = 2.6;
  const ds::DesignProblem d1 = problem(vr);
  const ds::Context c = ds::prepare(d1, ds::baseline_fit(d1));
  ds::NloptOptimizer nlopt;
  const ds::DesignResult r1 = ds::optimize(d1, c, nlopt, test_optimize::options("slsqp"));
  INFO(r1.message);
  REQUIRE(r1.status == Status::ok);
  std::ostringstream act;
  for (const std::string& a : r1.active) act << a << "; ";
  WARN("combined: v = [" << r1.v.transpose() << "], mass " << r1.final.objective << ", g = [" << r1.final.values().transpose()
                         << "], active " << act.str() << " multipliers [" << r1.multipliers.transpose() << "], KKT "
                         << r1.kkt_residual);
  CHECK(r1.kkt_residual < 1e-3);
  CHECK(r1.final.max_violation() <= 1e-6);
  // a tighter requirement: the mass grows by μ_Vf Δg, Δg = V_f ΔV_req / V_req² at the active row
  const double dv = 0.01;
  const ds::DesignProblem d2 = problem(vr + dv);
  const ds::DesignResult r2 = ds::optimize(d2, ds::prepare(d2, c.fit), nlopt, test_optimize::options("slsqp"));
  REQUIRE(r2.status == Status::ok);
  size_t kv = r1.active.size();
  for (size_t k = 0; k < r1.active.size(); ++k)
    if (r1.active[k].rfind("flutter_velocity", 0) == 0) kv = k;
  REQUIRE(kv < r1.active.size());
  {
    const ds::Row& row = r1.final.rows[0];
    Eigen::VectorXd vp = r1.v;
    vp(0) += 0.02;
    const ds::Evaluation ep = ds::evaluate(d1, c, vp);
    WARN("combined: V_f " << row.quantity << ", dg/dv [" << row.gradient << "] (" << ds::to_string(row.smoothness)
                          << "), at spar + 0.02: V_f " << ep.rows[0].quantity << ", g " << ep.rows[0].value);
  }
  const double predicted = r1.multipliers(Eigen::Index(kv)) * (r1.final.rows[0].quantity / (vr * vr)) * dv;
  const double moved = r2.final.objective - r1.final.objective;
  WARN("combined: V_req " << vr << " -> " << vr + dv << " moves the mass by " << moved << ", the multiplier predicts " << predicted);
  CHECK(moved > 0);
  CHECK(std::abs(moved - predicted) <= 0.1 * std::abs(predicted));
}

TEST_CASE("optimize: bad design input ends with a clear status", "[design][nlopt]") {
  ds::NloptOptimizer nlopt;
  SECTION("a mass matrix that is singular at a bound") {
    ds::DesignProblem d = test_optimize::spar_problem(2.3, false);
    // M_hh(0,0) (1 - (v - 1) / 2) is zero at v = 3, the upper bound
    d.variables.push_back(design_models::diagonal_variable("plunge_mass", 1.0, 0.5, 3.0, 0, 0.0,
                                                           -0.5 * d.analysis.structure.Mhh(0, 0), 0.0));
    const ds::Context c = ds::prepare(d, ds::baseline_fit(d));
    const ds::DesignResult r = ds::optimize(d, c, nlopt, test_optimize::options("slsqp"));
    INFO(r.message);
    CHECK(r.status == Status::singular);
    CHECK(r.outcome == "singular_mass");
    CHECK_THAT(r.message, ASE_CONTAINS("'plunge_mass' at its upper bound 3"));
    CHECK(r.history.empty());
  }
  SECTION("an infeasible start reaches the optimum of a feasible start") {
    ds::DesignProblem d = test_optimize::spar_problem(2.3, false);
    const ds::Context c = ds::prepare(d, ds::baseline_fit(d));
    d.variables[0].initial = 0.35;
    const ds::Evaluation e0 = ds::evaluate(d, c, ds::initial_design(d));
    REQUIRE(e0.max_violation() > 0.01);
    const ds::DesignResult r = ds::optimize(d, c, nlopt, test_optimize::options("slsqp"));
    d.variables[0].initial = 2.5;
    const ds::DesignResult rf = ds::optimize(d, c, nlopt, test_optimize::options("slsqp"));
    INFO(r.message);
    CHECK(r.status == Status::ok);
    CHECK(r.history.front().max_violation > 0.01);
    CHECK(std::abs(r.v(0) - rf.v(0)) <= 1e-6 * rf.v(0));
  }
  SECTION("a requirement no design within the bounds can meet") {
    const ds::DesignProblem d = test_optimize::spar_problem(50.0, false);
    const ds::Context c = ds::prepare(d, ds::baseline_fit(d));
    const ds::DesignResult r = ds::optimize(d, c, nlopt, test_optimize::options("slsqp"));
    INFO(r.message);
    CHECK(r.status == Status::not_converged);
    CHECK(r.outcome == "infeasible");
    CHECK_THAT(r.message, ASE_CONTAINS("flutter_velocity"));
  }
  SECTION("a variable without finite bounds is refused") {
    ds::DesignProblem d = test_optimize::spar_problem(2.3, false);
    d.variables[0].upper = std::numeric_limits<double>::infinity();
    const ds::Context c = ds::prepare(d, ds::baseline_fit(d));
    CHECK_THROWS_AS(ds::optimize(d, c, nlopt, test_optimize::options("slsqp")), ase::invalid_input);
  }
}
#endif
