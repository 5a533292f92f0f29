// Tests of ase/design/evaluate.hpp: every constraint kind's values and Jacobian checked
// three ways (analytic sensitivities, dual numbers through the frozen re-evaluation,
// central differences of the whole evaluation) at the baseline, at random designs and near
// active constraints; non-smooth points (a coalescence of natural frequencies, two flutter
// roots that tie, two gain crossovers of the same phase margin, two equal minima of σ over
// frequency) reported as such; bad input refused or reported with a status.
#include <ase/design.hpp>
#include <ase/testing/derivatives.hpp>

#include <algorithm>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <set>

#include "design/design_models.hpp"
#include "support/catch.hpp"

namespace ds = ase::design;
using ase::Status;

namespace test_evaluate {

struct RowErrors {
  double dual = 0.0, central = 0.0;  ///< worst relative errors over the smooth rows
  int checked = 0, skipped = 0;
  std::string report;
  /// by constraint kind: worst (dual, central) errors over the columns asked for
  std::map<std::string, std::pair<double, double>> by_kind;
  /// by_kind as text
  std::string kinds() const {
    std::ostringstream os;
    for (const auto& k : by_kind) os << " " << k.first << " " << k.second.first << " / " << k.second.second << ";";
    return os.str();
  }
};

/// The three-way check of one evaluation: per row, |analytic - dual| and |analytic - central|
/// relative to the row's largest derivative (rows that are not smooth are skipped and counted).
/// `columns`: the variables whose errors by_kind collects (the same scale).
RowErrors three_way(const ds::DesignProblem& p, const ds::Context& c, const Eigen::VectorXd& v, double step = 1e-5,
                    const std::vector<Eigen::Index>& columns = {}) {
  const ds::Evaluation at = ds::evaluate(p, c, v);
  REQUIRE(at.status != Status::singular);
  auto f = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    if constexpr (std::is_same_v<S, double>) {
      ds::EvaluateOptions o;
      o.gradients = false;
      return Eigen::VectorXd(ds::evaluate(p, c, x, o).values());
    } else {
      return ds::row_values<S>(p, c, at, x);
    }
  };
  ase::testing::DerivativeCheckOptions opt;
  opt.step = step;
  const ase::testing::DerivativeCheck chk = ase::testing::check_derivatives(f, v, at.jacobian(), opt);
  RowErrors out;
  std::ostringstream os;
  for (size_t r = 0; r < at.rows.size(); ++r) {
    const ds::Row& row = at.rows[r];
    const Eigen::Index k = Eigen::Index(r);
    if (row.smoothness != ds::Smoothness::smooth || row.status != Status::ok) {
      ++out.skipped;
      os << row.label << ": " << ds::to_string(row.smoothness) << " " << ase::to_string(row.status) << "\n";
      continue;
    }
    const double scale = std::max({chk.analytic.row(k).cwiseAbs().maxCoeff(), chk.central.row(k).cwiseAbs().maxCoeff(), 1e-10});
    const double ed = (chk.analytic.row(k) - chk.dual.row(k)).cwiseAbs().maxCoeff() / scale;
    const double ec = (chk.analytic.row(k) - chk.central.row(k)).cwiseAbs().maxCoeff() / scale;
    os << row.label << ": g " << row.value << ", analytic [" << chk.analytic.row(k) << "], dual err " << ed
       << ", central err " << ec << "\n";
    out.dual = std::max(out.dual, ed);
    out.central = std::max(out.central, ec);
    ++out.checked;
    if (!columns.empty()) {
      std::pair<double, double>& w = out.by_kind[ds::to_string(p.constraints[row.constraint].kind)];
      for (Eigen::Index j : columns) {
        w.first = std::max(w.first, std::abs(chk.analytic(k, j) - chk.dual(k, j)) / scale);
        w.second = std::max(w.second, std::abs(chk.analytic(k, j) - chk.central(k, j)) / scale);
      }
    }
  }
  out.report = os.str();
  return out;
}

ds::Context context(const ds::DesignProblem& p) { return ds::prepare(p, ds::baseline_fit(p)); }

/// The problem with each requirement set to its row's value in `e0`: every such row active.
ds::DesignProblem at_requirements(ds::DesignProblem p, const ds::Evaluation& e0) {
  for (const ds::Row& r : e0.rows) {
    if (r.status != Status::ok) continue;
    ds::Constraint& k = p.constraints[r.constraint];
    switch (k.kind) {
      case ds::ConstraintKind::flutter_damping: k.gamma_req = r.quantity; break;
      case ds::ConstraintKind::flutter_velocity: k.required_velocity = r.quantity; break;
      case ds::ConstraintKind::gain_margin:
      case ds::ConstraintKind::phase_margin:
      case ds::ConstraintKind::sigma_min: k.required = r.quantity; break;
      case ds::ConstraintKind::gust_rms: k.allowable = r.quantity; break;
      case ds::ConstraintKind::frequency: k.lower = r.quantity; k.upper = 0.0; break;
    }
  }
  return p;
}

}  // namespace test_evaluate

TEST_CASE("design: every constraint kind, three ways, at the baseline and at random designs", "[design][dual]") {
  const ds::DesignProblem p = design_models::section_design();
  const ds::Context c = test_evaluate::context(p);
  std::mt19937 gen(7);
  std::vector<Eigen::VectorXd> designs = {ds::initial_design(p)};
  for (int t = 0; t < 2; ++t) {
    Eigen::VectorXd v(3);
    for (Eigen::Index i = 0; i < 3; ++i) {
      const ds::Variable& x = p.variables[size_t(i)];
      // inside the bounds, away from the ends where the closed loop may lose stability
      std::uniform_real_distribution<double> u(x.initial - 0.3 * (x.initial - x.lower), x.initial + 0.3 * (x.upper - x.initial));
      v(i) = u(gen);
    }
    designs.push_back(v);
  }
  for (const Eigen::VectorXd& v : designs) {
    const test_evaluate::RowErrors e = test_evaluate::three_way(p, c, v);
    INFO(e.report);
    WARN("three-way check at v = [" << v.transpose() << "]: " << e.checked << " rows, worst |analytic-dual| "
                                    << e.dual << ", |analytic-central| " << e.central << " (relative)");
    CHECK(e.checked >= 12);
    CHECK(e.dual < 1e-6);
    CHECK(e.central < 1e-4);
  }
}

TEST_CASE("design: three ways near active constraints (each requirement set to its value at the design)", "[design][dual]") {
  ds::DesignProblem p = design_models::section_design();
  const ds::Context c0 = test_evaluate::context(p);
  const Eigen::VectorXd v = ds::initial_design(p);
  p = test_evaluate::at_requirements(p, ds::evaluate(p, c0, v));
  const ds::Context c = ds::prepare(p, c0.fit);
  const ds::Evaluation e = ds::evaluate(p, c, v);
  int active = 0;
  for (const ds::Row& r : e.rows) active += std::abs(r.value) < 1e-9;
  CHECK(active >= 8);
  const test_evaluate::RowErrors err = test_evaluate::three_way(p, c, v);
  INFO(err.report);
  WARN("three-way check near active constraints (" << active << " rows with |g| < 1e-9): " << err.checked
                                                   << " rows, worst |analytic-dual| " << err.dual
                                                   << ", |analytic-central| " << err.central);
  CHECK(err.dual < 1e-6);
  CHECK(err.central < 1e-4);
}

TEST_CASE("design: the phase margin row three ways where the loop has a gain crossover", "[design][dual]") {
  ds::DesignProblem p = design_models::section_design();
  const ds::Context c = test_evaluate::context(p);
  size_t pm = 0;
  while (p.constraints[pm].kind != ds::ConstraintKind::phase_margin) ++pm;
  bool found = false;
  for (double gain : {-2.0, -3.0, -5.0, -8.0, 2.0, 4.0})
    for (double pitch : {0.0, 0.5, -0.5, 1.0, -1.0}) {
      if (found) break;
      p.analysis.gains(0, 0) = pitch;
      p.variables[2].initial = gain;
      p.variables[2].lower = std::min(gain, -3.0);
      p.variables[2].upper = std::max(gain, 0.0);
      const ds::Context cc = ds::prepare(p, c.fit);
      const Eigen::VectorXd v = ds::initial_design(p);
      const ds::Evaluation e = ds::evaluate(p, cc, v);
      for (const ds::Row& r : e.rows)
        if (r.constraint == pm && r.status == Status::ok && r.smoothness == ds::Smoothness::smooth) {
          found = true;
          const test_evaluate::RowErrors err = test_evaluate::three_way(p, cc, v);
          INFO(err.report);
          WARN("phase margin " << r.quantity << " deg at pitch gain " << pitch << ", pitch-rate gain " << gain
                               << ": three ways over " << err.checked << " rows, worst |analytic-dual| " << err.dual
                               << ", |analytic-central| " << err.central);
          CHECK(err.dual < 1e-6);
          CHECK(err.central < 1e-4);
        }
    }
  CHECK(found);
}

TEST_CASE("design: control-element entries and M_hc, M_Lh under a structural variable, three ways", "[design][dual]") {
  // the compensated section: variable 0 moves K, M_hc and M_Lh; 3..6 are entries of the
  // compensator's A, B, C, D
  ds::DesignProblem p = design_models::compensated_design();
  const ds::Context c0 = test_evaluate::context(p);
  const std::vector<Eigen::Index> columns = {0, 3, 4, 5, 6};
  std::mt19937 gen(11);
  Eigen::VectorXd random = ds::initial_design(p);
  for (Eigen::Index i = 0; i < random.size(); ++i) {
    const ds::Variable& x = p.variables[size_t(i)];
    std::uniform_real_distribution<double> u(x.initial - 0.3 * (x.initial - x.lower), x.initial + 0.3 * (x.upper - x.initial));
    random(i) = u(gen);
  }
  // the baseline, a random design, and a pitch gain -0.5 with pitch-rate gain -2, where the
  // loop has a gain crossover (a phase margin row with a derivative)
  ds::DesignProblem q = p;
  q.analysis.gains(0, 0) = -0.5;
  q.variables[2].initial = -2.0;
  const ds::Context cq = ds::prepare(q, c0.fit);
  std::set<std::string> kinds;
  for (int t = 0; t < 3; ++t) {
    const ds::DesignProblem& pt = t < 2 ? p : q;
    const Eigen::VectorXd v = t == 0 ? ds::initial_design(p) : t == 1 ? random : ds::initial_design(q);
    const test_evaluate::RowErrors e = test_evaluate::three_way(pt, t < 2 ? c0 : cq, v, 1e-5, columns);
    INFO(e.report);
    WARN("control-element variables, three ways at v = [" << v.transpose() << "]" << (t == 2 ? ", pitch gain -0.5" : "")
                                                         << ": " << e.checked << " rows, worst |analytic-dual| "
                                                         << e.dual << ", |analytic-central| " << e.central
                                                         << "; by kind (dual / central) over variables 0, 3-6:"
                                                         << e.kinds());
    CHECK(e.checked >= 13);
    CHECK(e.dual < 1e-6);
    CHECK(e.central < 1e-4);
    for (const auto& k : e.by_kind) kinds.insert(k.first);
  }
  CHECK(kinds.size() == 7);  // every constraint kind had a smooth row
  // near active constraints
  const Eigen::VectorXd v = ds::initial_design(p);
  p = test_evaluate::at_requirements(p, ds::evaluate(p, c0, v));
  const ds::Context c = ds::prepare(p, c0.fit);
  int active = 0;
  for (const ds::Row& r : ds::evaluate(p, c, v).rows) active += std::abs(r.value) < 1e-9;
  CHECK(active >= 8);
  const test_evaluate::RowErrors e = test_evaluate::three_way(p, c, v, 1e-5, columns);
  INFO(e.report);
  WARN("control-element variables, three ways near active constraints (" << active << " rows active): worst "
                                                                         << e.dual << " / " << e.central
                                                                         << "; by kind:" << e.kinds());
  CHECK(e.dual < 1e-6);
  CHECK(e.central < 1e-4);
}

TEST_CASE("design: the vehicle is affine in a control element's entry, and its slope is exact", "[design]") {
  const ds::DesignProblem p = design_models::compensated_design();
  const ds::Context c = test_evaluate::context(p);
  const Eigen::VectorXd v0 = ds::initial_design(p);
  const ase::statespace::AeroelasticPlant<double> pl = ds::plant_at(p, c, ds::structure_at<double>(p, v0), 1.8);
  const ase::statespace::AugmentedPlant<double> aug = ase::statespace::augmented_plant(pl, p.analysis.actuators);
  const ase::statespace::Vehicle<double> veh0 = ds::vehicle_of(p, c, pl);
  auto diff = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return a.size() == 0 && b.size() == 0 ? 0.0 : (a - b).cwiseAbs().maxCoeff();
  };
  for (size_t i = 0; i < p.variables.size(); ++i) {
    const ds::Variable& var = p.variables[i];
    if (var.kind != ds::VariableKind::control) continue;
    const ase::statespace::VehicleDerivative<double> d =
        ds::vehicle_control_derivative(veh0, aug.ss, ds::control_slope(p, c, var));
    CHECK(d.dA.cwiseAbs().maxCoeff() + d.dC.cwiseAbs().maxCoeff() + d.dBw.cwiseAbs().maxCoeff() > 0.0);
    for (double step : {1.0, -3.5}) {
      Eigen::VectorXd v1 = v0;
      v1(Eigen::Index(i)) += step;
      // the control system assembled anew (4.22)-(4.25) at v1, and the analysis' own vehicle there
      const ase::statespace::Vehicle<double> veh1 = ds::vehicle_of(p, ds::context_at(p, c, v1), pl);
      const ase::statespace::Vehicle<double> ref = ase::analysis::problem_vehicle(ds::problem_at(p, v1), aug);
      CHECK(diff(veh1.ss.A, ref.ss.A) == 0.0);
      CHECK(diff(veh1.ss.C, ref.ss.C) == 0.0);
      const double tol = 1e-13 * std::max({veh0.ss.A.cwiseAbs().maxCoeff(), veh0.ss.C.cwiseAbs().maxCoeff(), 1.0});
      CHECK(diff(veh1.ss.A - veh0.ss.A, step * d.dA) <= tol);
      CHECK(diff(veh1.ss.B - veh0.ss.B, step * d.dB) <= tol);
      CHECK(diff(veh1.ss.C - veh0.ss.C, step * d.dC) <= tol);
      CHECK(diff(veh1.ss.D - veh0.ss.D, step * d.dD) <= tol);
      CHECK(diff(veh1.Bw - veh0.Bw, step * d.dBw) <= tol);
      CHECK(diff(veh1.Cw - veh0.Cw, step * d.dCw) <= tol);
    }
  }
}

TEST_CASE("design: a coalescence of natural frequencies is reported, and its derivative jumps there", "[design]") {
  ds::DesignProblem p = design_models::section_design();
  const ds::Context c = test_evaluate::context(p);
  // uncoupled unit modes, K(1,1) = v: the frequencies 1 and sqrt(v) coincide at v = 1
  p.analysis.structure.Mhh = Eigen::Matrix2d::Identity();
  p.analysis.structure.Khh = Eigen::Matrix2d::Identity();
  const ds::Variable k = design_models::diagonal_variable("k", 1.0, 0.5, 2.0, 1, 1.0, 0.0, 0.0);
  p.variables = {k};
  ds::Constraint f;
  f.kind = ds::ConstraintKind::frequency;
  f.mode = 0;
  f.lower = 0.9;
  p.constraints = {f};
  const ds::Context cf = ds::prepare(p, c.fit);
  const ds::Evaluation e = ds::evaluate(p, cf, Eigen::VectorXd::Constant(1, 1.0));
  REQUIRE(e.rows.size() == 1);
  CHECK(e.rows[0].smoothness == ds::Smoothness::coalescence);
  CHECK_THAT(e.rows[0].message, ASE_CONTAINS("repeated natural frequency"));
  // ω_0 = min(1, sqrt(v)): the one-sided derivatives of g = 1 - ω_0/0.9 are 0 and -0.5/0.9
  const double h = 1e-6;
  auto g = [&](double x) { return ds::evaluate(p, cf, Eigen::VectorXd::Constant(1, x)).rows[0].value; };
  const double right = (g(1 + h) - g(1)) / h, left = (g(1) - g(1 - h)) / h;
  CHECK(std::abs(right) < 1e-6);
  CHECK_THAT(left, ase_test::WithinAbs(-0.5 / 0.9, 1e-5));
  // away from it the row is smooth
  CHECK(ds::evaluate(p, cf, Eigen::VectorXd::Constant(1, 1.2)).rows[0].smoothness == ds::Smoothness::smooth);
}

TEST_CASE("design: two flutter roots that tie for the most critical are reported as a switch", "[design]") {
  ds::DesignProblem p = design_models::section_design();
  const ds::Context c = test_evaluate::context(p);
  p.variables.resize(1);  // the pitch stiffness
  p.variables[0].lower = 0.2;
  p.variables[0].upper = 4.0;
  // γ of the complex roots of the loop at V in order of frequency (the branches), as the stiffness moves
  auto gammas = [&](double x, double V, bool closed) {
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(1, x);
    const Eigen::MatrixXd A = ds::loop_matrix<double>(p, c, ds::structure_at<double>(p, v), ds::gains_at<double>(p, v), V, closed);
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    std::vector<std::complex<double>> r;
    for (Eigen::Index i = 0; i < ev.size(); ++i)
      if (ev(i).imag() > 1e-8) r.push_back(ev(i));
    std::sort(r.begin(), r.end(), [](auto a, auto b) { return a.imag() < b.imag(); });
    std::vector<double> g;
    for (const auto& l : r) g.push_back(l.real() / l.imag());
    return g;
  };
  // a tie of two branches that are the two most critical roots there
  double vstar = -1, Vstar = 0;
  bool closed_star = false;
  size_t rank = 0;  // 0-based rank of the upper of the two tied roots by g
  for (bool closed : {false, true})
    for (double V : {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5})
      for (size_t i = 0; i < 5 && vstar < 0; ++i)
        for (size_t j = i + 1; j < 6 && vstar < 0; ++j) {
          auto gap = [&](double x) {
            const std::vector<double> g = gammas(x, V, closed);
            return j < g.size() ? g[i] - g[j] : std::numeric_limits<double>::quiet_NaN();
          };
          double a = 0.2, ga = gap(a);
          for (int s = 1; s <= 40 && vstar < 0; ++s) {
            const double b = 0.2 + 3.8 * s / 40.0, gb = gap(b);
            if (ga * gb < 0) {
              double lo = a, hi = b, glo = ga;
              for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
                const double m = 0.5 * (lo + hi), gm = gap(m);
                if ((gm < 0) == (glo < 0)) {
                  lo = m;
                  glo = gm;
                } else {
                  hi = m;
                }
              }
              const double x = 0.5 * (lo + hi);
              std::vector<double> g = gammas(x, V, closed);
              const double gi = g[i];
              std::sort(g.begin(), g.end(), std::greater<double>());
              const size_t r = size_t(std::find(g.begin(), g.end(), gi) - g.begin());
              if (r < 3 && std::abs(gap(x)) < 1e-9) {  // the tied pair holds ranks r, r + 1 (or r - 1, r)
                const size_t top = r > 0 && std::abs(g[r - 1] - gi) < 1e-9 ? r - 1 : r;
                vstar = x;
                Vstar = V;
                closed_star = closed;
                rank = top;
              }
            }
            a = b;
            ga = gb;
          }
        }
  REQUIRE(vstar > 0);
  ds::Constraint d;
  d.kind = ds::ConstraintKind::flutter_damping;
  d.velocities = {Vstar};
  d.closed = closed_star;
  d.roots = int(rank) + 1;
  p.constraints = {d};
  const ds::Context cd = ds::prepare(p, c.fit);
  const ds::Evaluation e = ds::evaluate(p, cd, Eigen::VectorXd::Constant(1, vstar));
  REQUIRE(e.rows.size() == rank + 1);
  WARN("roots of ranks " << rank + 1 << " and " << rank + 2 << " tie at V = " << Vstar
                         << (closed_star ? " (closed loop)" : " (open loop)") << ", pitch stiffness " << vstar << ": "
                         << e.rows[rank].message);
  CHECK(e.rows[rank].smoothness == ds::Smoothness::switching);
  // the row is the larger of the two: its one-sided derivatives differ
  const double h = 1e-5;
  auto g = [&](double x) { return ds::evaluate(p, cd, Eigen::VectorXd::Constant(1, x)).rows[rank].value; };
  const double right = (g(vstar + h) - g(vstar)) / h, left = (g(vstar) - g(vstar - h)) / h;
  WARN("one-sided derivatives " << left << ", " << right);
  CHECK(std::abs(right - left) > 1e-3 * std::max(std::abs(right), std::abs(left)));
  // the KS aggregate over every root has no switch (a tie of the most critical pair is smooth for it)
  p.constraints[0].roots = 0;
  const ds::Context ck = ds::prepare(p, c.fit);
  CHECK(ds::evaluate(p, ck, Eigen::VectorXd::Constant(1, vstar)).rows[0].smoothness == ds::Smoothness::smooth);
}

namespace test_evaluate {

/// The x in [lo, hi] (scanned at n points, then bisected to 1e-13) where `freq(x)` jumps:
/// the frequency at which a margin row is set moves there from one crossover or minimum to
/// another (NaN: the row is undefined at x); with first_only, the first one.
std::vector<double> switch_points(const std::function<double(double)>& freq, double lo, double hi, int n = 60,
                                  bool first_only = false) {
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-3 * std::max(std::abs(a), std::abs(b)); };
  std::vector<double> out;
  double a = lo, fa = freq(a);
  for (int s = 1; s <= n; ++s) {
    const double b = lo + (hi - lo) * s / n, fb = freq(b);
    if (std::isfinite(fa) && std::isfinite(fb) && !same(fa, fb)) {
      // bisect on which end's frequency the row is set at; an undefined row (an unstable
      // loop, no crossover) between them is not a switch: that interval is left
      double x0 = a, x1 = b, f0 = fa, f1 = fb;
      bool defined = true;
      for (int it = 0; it < 200 && x1 - x0 > 1e-13 && defined; ++it) {
        const double m = 0.5 * (x0 + x1), fm = freq(m);
        defined = std::isfinite(fm);
        if (!defined) break;
        if (std::abs(fm - f0) <= std::abs(fm - f1)) {
          x0 = m;
          f0 = fm;
        } else {
          x1 = m;
          f1 = fm;
        }
      }
      if (defined && !same(f0, f1)) {
        out.push_back(0.5 * (x0 + x1));
        if (first_only) return out;
      }
    }
    a = b;
    fa = fb;
  }
  return out;
}

/// The first switch_points() of `freq` in [lo, hi] (NaN: none).
double switch_point(const std::function<double(double)>& freq, double lo, double hi, int n = 60) {
  const std::vector<double> x = switch_points(freq, lo, hi, n, true);
  return x.empty() ? std::numeric_limits<double>::quiet_NaN() : x.front();
}

std::pair<double, double> one_sided(const ds::DesignProblem& p, const ds::Context& c, double x, double h) {
  auto g = [&](double y) { return ds::evaluate(p, c, Eigen::VectorXd::Constant(1, y)).rows[0].value; };
  return {(g(x) - g(x - h)) / h, (g(x + h) - g(x)) / h};
}

/// What a switch at x shows: one-sided derivatives (step h) that differ, and a smooth row at
/// `away`. Returns the derivatives (left, right).
std::pair<double, double> check_jump(const ds::DesignProblem& p, const ds::Context& c, double x, double h, double away) {
  const std::pair<double, double> d = one_sided(p, c, x, h);
  WARN("one-sided derivatives " << d.first << ", " << d.second);
  CHECK(std::abs(d.second - d.first) > 1e-3 * std::max(std::abs(d.first), std::abs(d.second)));
  CHECK(ds::evaluate(p, c, Eigen::VectorXd::Constant(1, away)).rows[0].smoothness == ds::Smoothness::smooth);
  return d;
}

}  // namespace test_evaluate

TEST_CASE("design: two gain crossovers of the same phase margin are reported as a switch", "[design]") {
  ds::DesignProblem p = design_models::section_design();
  const ds::Context c = test_evaluate::context(p);
  ds::Constraint pm;
  pm.kind = ds::ConstraintKind::phase_margin;
  pm.velocity = 1.8;
  pm.input = 0;
  pm.output = 1;
  pm.required = 45.0;
  p.constraints = {pm};
  // the frequency of the gain crossover that sets PM = min(PM_upper, -PM_lower), as the
  // pitch-rate gain moves (NaN without one, or an unstable loop)
  auto crossover = [&](const ds::DesignProblem& q, const ds::Context& cq, double x) {
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(1, x);
    const ase::statespace::Vehicle<double> veh = ds::vehicle_of(q, cq, ds::plant_at(q, cq, ds::structure_at<double>(q, v), 1.8));
    const ase::margins::SisoMargins<double> m = ase::margins::siso_margins(veh.ss, ds::gains_at<double>(q, v), 0, 1);
    if (m.status != Status::ok) return std::numeric_limits<double>::quiet_NaN();
    const int up = m.pm_upper_index, low = m.pm_lower_index;
    if (up < 0 && low < 0) return std::numeric_limits<double>::quiet_NaN();
    const bool upper = low < 0 || (up >= 0 && m.pm_upper_deg <= -m.pm_lower_deg);
    return m.gain_crossovers[size_t(upper ? up : low)].omega;
  };
  double xstar = std::numeric_limits<double>::quiet_NaN(), pitch = 0;
  ds::Context cs;
  for (double pg : {-0.5, 0.0, 0.5, -1.0, 1.0}) {
    p.analysis.gains(0, 0) = pg;
    p.variables = {design_models::gain_variable("pitch_rate_gain", 0, 1, -2.0, -12.0, 12.0)};
    cs = ds::prepare(p, c.fit);
    xstar = test_evaluate::switch_point([&](double x) { return crossover(p, cs, x); }, -12.0, 12.0, 120);
    if (std::isfinite(xstar)) {
      pitch = pg;
      break;
    }
  }
  REQUIRE(std::isfinite(xstar));
  p.variables[0].initial = xstar;
  const ds::Evaluation e0 = ds::evaluate(p, cs, Eigen::VectorXd::Constant(1, xstar));
  REQUIRE(e0.rows.size() == 1);
  p.constraints[0].required = e0.rows[0].quantity;  // active there, not floored
  const ds::Context cr = ds::prepare(p, c.fit);
  const ds::Evaluation e = ds::evaluate(p, cr, Eigen::VectorXd::Constant(1, xstar));
  INFO(e.rows[0].label << ": " << e.rows[0].message);
  WARN("PM " << e.rows[0].quantity << " deg at pitch gain " << pitch << ", pitch-rate gain " << xstar << ": "
             << e.rows[0].message);
  CHECK(e.rows[0].smoothness == ds::Smoothness::switching);
  // two crossovers on the same side, or the upper and the lower margin
  CHECK_THAT(e.rows[0].message, ASE_CONTAINS("the row switches"));
  // away from the switch the row is smooth
  test_evaluate::check_jump(p, cr, xstar, 1e-5, xstar + (xstar > -6.0 ? -0.05 : 0.05));
}

TEST_CASE("design: two gain crossovers on the same side of the phase margin are reported as a switch", "[design]") {
  // the compensated section (support/section_problem.hpp): the compensator's rate pole is the
  // control variable; the pitch gain and the pitch-rate gain are the knobs of the scan
  ds::DesignProblem p;
  p.analysis = design_models::with_gust(ase_test::compensated_section_problem());
  ds::Constraint pm;
  pm.kind = ds::ConstraintKind::phase_margin;
  pm.velocity = 1.8;
  pm.input = 0;
  pm.output = 1;
  pm.required = 170.0;  // the row is floored at twice this: never, so no tie is hidden by the floor
  p.constraints = {pm};
  p.variables = {design_models::element_variable("rate_pole", "comp", ds::ElementMatrix::A, 1, 1, -15.0, -40.0, -0.5)};
  const ds::Context c = test_evaluate::context(p);
  // the side (+1 upper, -1 lower) and frequency of the crossover that sets the row
  auto crossover = [&](double x, int& side) {
    const ds::Evaluation e = ds::evaluate(p, c, Eigen::VectorXd::Constant(1, x), ds::EvaluateOptions{false});
    side = 0;
    if (e.rows.size() != 1 || e.rows[0].status != Status::ok || e.rows[0].smoothness == ds::Smoothness::undefined)
      return std::numeric_limits<double>::quiet_NaN();
    const ase::statespace::Vehicle<double> veh =
        ds::vehicle_of(p, ds::context_at(p, c, Eigen::VectorXd::Constant(1, x)),
                       ds::plant_at(p, c, p.analysis.structure, 1.8));
    const ase::margins::SisoMargins<double> m = ase::margins::siso_margins(veh.ss, p.analysis.gains, 0, 1);
    const int up = m.pm_upper_index, low = m.pm_lower_index;
    const bool upper = e.rows[0].frozen.pick == 0;
    side = upper ? 1 : -1;
    const int idx = upper ? up : low;
    return idx < 0 ? std::numeric_limits<double>::quiet_NaN() : m.gain_crossovers[size_t(idx)].omega;
  };
  double xstar = std::numeric_limits<double>::quiet_NaN(), pitch = 0, rate = 0;
  std::string message;
  for (double pg : {-0.5, 0.0, 0.5, -1.0, 1.0}) {
    for (double rg : {-2.0, -5.0, 2.0, 5.0, -8.0, 8.0}) {
      p.analysis.gains(0, 0) = pg;
      p.analysis.gains(0, 1) = rg;
      for (double x : test_evaluate::switch_points(
               [&](double y) {
                 int side = 0;
                 return crossover(y, side);
               },
               -40.0, -0.5, 80)) {
        int left = 0, right = 0;
        crossover(x - 1e-9, left);
        crossover(x + 1e-9, right);
        if (left == 0 || left != right) continue;  // a switch between the upper and the lower margin
        p.variables[0].initial = x;
        const ds::Evaluation e = ds::evaluate(p, c, Eigen::VectorXd::Constant(1, x));
        if (e.rows[0].smoothness != ds::Smoothness::switching) continue;
        xstar = x;
        pitch = pg;
        rate = rg;
        message = e.rows[0].message;
        break;
      }
      if (std::isfinite(xstar)) break;
    }
    if (std::isfinite(xstar)) break;
  }
  REQUIRE(std::isfinite(xstar));
  const ds::Evaluation e0 = ds::evaluate(p, c, Eigen::VectorXd::Constant(1, xstar));
  p.constraints[0].required = e0.rows[0].quantity;  // active there, not floored
  const ds::Context cr = ds::prepare(p, c.fit);
  const ds::Evaluation e = ds::evaluate(p, cr, Eigen::VectorXd::Constant(1, xstar));
  INFO(e.rows[0].label << ": " << e.rows[0].message);
  WARN("same-side PM tie: PM " << e.rows[0].quantity << " deg at pitch gain " << pitch << ", pitch-rate gain " << rate
                               << ", rate pole " << xstar << ": " << e.rows[0].message);
  CHECK(e.rows[0].smoothness == ds::Smoothness::switching);
  CHECK_THAT(e.rows[0].message, ASE_CONTAINS("two gain crossovers give the same phase margin"));
  test_evaluate::check_jump(p, cr, xstar, 1e-6, xstar + (xstar > -20.0 ? -0.2 : 0.2));
}

TEST_CASE("design: two near-equal minima of the singular value over frequency are reported as a switch", "[design]") {
  ds::DesignProblem p = design_models::section_design();
  const ds::Context c = test_evaluate::context(p);
  ds::Constraint sc;
  sc.kind = ds::ConstraintKind::sigma_min;
  sc.velocity = 1.8;
  sc.required = 0.5;
  p.constraints = {sc};
  // the frequency of the minimum of σ(I - L) at the plant input as a variable moves
  auto minimum = [&](const ds::DesignProblem& q, const ds::Context& cq, double x) {
    const ds::Evaluation e = ds::evaluate(q, cq, Eigen::VectorXd::Constant(1, x), ds::EvaluateOptions{false});
    if (e.rows.size() != 1 || e.rows[0].status != Status::ok) return std::numeric_limits<double>::quiet_NaN();
    return e.rows[0].frozen.sigma.omega;
  };
  double xstar = std::numeric_limits<double>::quiet_NaN();
  ds::Context cs;
  std::string which;
  // (gains away from zero: at G = 0, σ(I - L) = 1 at every frequency)
  const std::vector<ds::Variable> candidates = {
      design_models::gain_variable("pitch_rate_gain", 0, 1, -1.0, -12.0, -0.5),
      design_models::gain_variable("pitch_rate_gain", 0, 1, 1.0, 0.5, 12.0),
      design_models::diagonal_variable("pitch_stiffness", 1.0, 0.2, 4.0, 1, 0.1 * p.analysis.structure.Khh(1, 1), 0.0, 0.0)};
  for (const ds::Variable& var : candidates) {
    p.variables = {var};
    cs = ds::prepare(p, c.fit);
    xstar = test_evaluate::switch_point([&](double x) { return minimum(p, cs, x); }, var.lower, var.upper, 120);
    if (std::isfinite(xstar)) {
      which = var.name;
      break;
    }
  }
  REQUIRE(std::isfinite(xstar));
  p.variables[0].initial = xstar;
  const ds::Evaluation e0 = ds::evaluate(p, cs, Eigen::VectorXd::Constant(1, xstar));
  REQUIRE(e0.rows.size() == 1);
  p.constraints[0].required = e0.rows[0].quantity;
  const ds::Context cr = ds::prepare(p, c.fit);
  const ds::Evaluation e = ds::evaluate(p, cr, Eigen::VectorXd::Constant(1, xstar));
  const ase::margins::SigmaMinimum& m = e.rows[0].frozen.sigma;
  INFO(e.rows[0].label << ": " << e.rows[0].message);
  WARN("sigma minima " << m.sigma << " at omega " << m.omega << " and " << m.runner_up << " at " << m.runner_up_omega
                       << " (" << which << " " << xstar << ")");
  CHECK(e.rows[0].smoothness == ds::Smoothness::switching);
  CHECK_THAT(e.rows[0].message, ASE_CONTAINS("two local minima over frequency tie"));
  CHECK(std::abs(m.runner_up - m.sigma) < 1e-6 * m.sigma);
  CHECK(std::abs(m.runner_up_omega - m.omega) > 0.1 * std::min(m.omega, m.runner_up_omega));  // two minima
  const double span = p.variables[0].upper - p.variables[0].lower;
  test_evaluate::check_jump(p, cr, xstar, 1e-5, xstar + (xstar - p.variables[0].lower > 0.5 * span ? -0.02 : 0.02) * span);
}

TEST_CASE("design: bad input is refused naming the argument, a singular mass is a status", "[design]") {
  ds::DesignProblem p = design_models::section_design();
  const ds::Context c = test_evaluate::context(p);
  // a design with a mass matrix that is not positive definite
  const Eigen::VectorXd v = Eigen::Vector3d(1.0, 1.0 - 1.0 / 0.05 - 1.0, -1.0);  // plunge mass below zero
  const ds::Evaluation e = ds::evaluate(p, c, v);
  CHECK(e.status == Status::singular);
  CHECK_THAT(e.message, ASE_CONTAINS("not positive definite"));
  CHECK(e.rows.empty());
  CHECK_THROWS_AS(ds::evaluate(p, c, Eigen::Vector2d(1.0, 1.0)), ase::invalid_input);
  ds::DesignProblem q = p;
  q.analysis.gains.resize(0, 0);
  q.constraints.clear();
  CHECK_THROWS_WITH(ds::check(q), ASE_CONTAINS("is a gain variable"));
  ds::DesignProblem r = p;
  r.constraints.back().kind = ds::ConstraintKind::gust_rms;
  r.constraints.back().gust_output = "no_such_output";
  r.constraints.back().allowable = 1.0;
  CHECK_THROWS_WITH(ds::prepare(r, c.fit), ASE_CONTAINS("gust_output"));
  ds::DesignProblem s = p;
  s.variables[0].initial = 5.0;  // outside [0.5, 2]
  CHECK_THROWS_WITH(ds::check(s), ASE_CONTAINS("within its bounds"));
  // control-element variables and the M_hc / M_Lh derivatives
  const ds::DesignProblem k = design_models::compensated_design();
  ds::DesignProblem t = k;
  t.variables[3].element = "no_such_element";
  CHECK_THROWS_WITH(ds::check(t), ASE_CONTAINS("'problem.variables[3] ('rate_pole').element' must name a control element ('comp'); found 'no_such_element'"));
  t = k;
  t.variables[4].row = 2;
  CHECK_THROWS_WITH(ds::check(t), ASE_CONTAINS("must name an entry of the 2 x 2 matrix B of control element 'comp'; found (2, 1)"));
  t = k;
  t.analysis.control.clear();
  CHECK_THROWS_WITH(ds::check(t), ASE_CONTAINS("the problem has none"));
  t = k;
  t.variables[0].dMhc = Eigen::MatrixXd::Zero(2, 2);
  CHECK_THROWS_WITH(ds::check(t), ASE_CONTAINS("dMhc' must be n_h x n_c (2 x 1"));
  t = k;
  t.variables[0].dMLh = Eigen::MatrixXd::Zero(1, 2);
  CHECK_THROWS_WITH(ds::check(t), ASE_CONTAINS("dMLh' must be n_L x n_h (2 x 2"));
}
