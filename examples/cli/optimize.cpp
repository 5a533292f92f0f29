// `ase optimize MODEL.json`: the design loop of the model's "design" section
// (docs/model-format.md, "design"; docs/design.md): the rational approximation of the
// initial design held fixed, the constraints' analytic Jacobians, NLopt's SLSQP or MMA/CCSA.
// Writes the iteration history, the final design, its constraint rows and KKT residual, the
// check of the fixed fit against p-k at the final design and the full analysis of the final
// design (what `ase run` writes) as one JSON document, and with --plots the history as SVG.
//
// main.cpp calls optimize_main() for the command `optimize` (the rest of the program is the
// analysis commands).
#include "optimize.hpp"

#include <ase/analysis/pipeline.hpp>
#include <ase/io/model.hpp>
#include <ase/io/results_json.hpp>
#include <ase/design.hpp>
#include <ase/design/nlopt.hpp>
#include <ase/flutter/pk.hpp>
#include <ase/io/file.hpp>
#include <ase/io/model.hpp>
#include <ase/io/svg.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ase_cli {
namespace {

using json = nlohmann::ordered_json;
namespace ds = ase::design;

const char* optimize_usage =
    "usage: ase optimize MODEL.json [-o RESULTS.json] [--plots DIR] [--quiet]\n"
    "  the design loop of the model's \"design\" section (docs/model-format.md, docs/design.md)\n"
    "exit codes: 0 optimal, 2 usage, 3 invalid input, 4 not converged / infeasible / singular mass,\n"
    "            5 output not writable\n";

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw ase::invalid_input(path + ": " + what);
}

double number(const json& j, const std::string& path) {
  if (!j.is_number()) bad(path, "expected a number, found " + std::string(j.type_name()));
  const double x = j.get<double>();
  if (!std::isfinite(x)) bad(path, "expected a finite number");
  return x;
}

/// An n x k matrix as an array of rows (k = n when not given).
Eigen::MatrixXd matrix(const json& j, const std::string& path, Eigen::Index n, Eigen::Index k = -1) {
  if (k < 0) k = n;
  if (!j.is_array() || Eigen::Index(j.size()) != n) bad(path, "expected " + std::to_string(n) + " rows (arrays of rows)");
  Eigen::MatrixXd m(n, k);
  for (Eigen::Index r = 0; r < n; ++r) {
    const json& row = j[size_t(r)];
    const std::string pr = path + "[" + std::to_string(r) + "]";
    if (!row.is_array() || Eigen::Index(row.size()) != k) bad(pr, "expected " + std::to_string(k) + " entries");
    for (Eigen::Index c = 0; c < k; ++c) m(r, c) = number(row[size_t(c)], pr + "[" + std::to_string(c) + "]");
  }
  return m;
}

/// Reads an object's keys, refusing unknown ones (as the model reader does).
struct Keys {
  const json& j;
  std::string path;
  std::vector<std::string> known;
  Keys(const json& o, std::string p) : j(o), path(std::move(p)) {
    if (!j.is_object()) bad(path, "expected an object, found " + std::string(j.type_name()));
  }
  bool has(const char* k) {
    known.push_back(k);
    return j.contains(k);
  }
  const json& at(const char* k) {
    known.push_back(k);
    if (!j.contains(k)) bad(path, std::string("missing \"") + k + "\"");
    return j.at(k);
  }
  std::string sub(const char* k) const { return path + "." + k; }
  void finish() const {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
        std::string k;
        for (const std::string& s : known) k += (k.empty() ? "" : ", ") + s;
        bad(path + "." + it.key(), "unknown key (known here: " + k + ")");
      }
  }
};

std::string text(const json& j, const std::string& path, const std::vector<std::string>& choices = {}) {
  if (!j.is_string()) bad(path, "expected a string, found " + std::string(j.type_name()));
  const std::string s = j.get<std::string>();
  if (!choices.empty() && std::find(choices.begin(), choices.end(), s) == choices.end()) {
    std::string c;
    for (const std::string& x : choices) c += (c.empty() ? "" : ", ") + x;
    bad(path, "expected one of " + c + "; found \"" + s + "\"");
  }
  return s;
}

void entry(const json& j, const std::string& path, Eigen::Index& i, Eigen::Index& k) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_number_integer())
    bad(path, "expected [row, column] (integers)");
  i = j[0].get<Eigen::Index>();
  k = j[1].get<Eigen::Index>();
}

/// The "design" section: variables, objective, constraints, optimizer.
ds::DesignProblem read_design(const json& d, const ase::analysis::Problem& analysis, ds::DriverOptions& driver) {
  ds::DesignProblem p;
  p.analysis = analysis;
  const Eigen::Index nh = analysis.structure.Mhh.rows();
  Keys o(d, "model.design");
  const json& vars = o.at("variables");
  if (!vars.is_array() || vars.empty()) bad(o.sub("variables"), "expected a non-empty array of design variables");
  for (size_t i = 0; i < vars.size(); ++i) {
    const std::string path = o.sub("variables") + "[" + std::to_string(i) + "]";
    Keys v(vars[i], path);
    ds::Variable x;
    x.name = text(v.at("name"), v.sub("name"));
    const std::string kind =
        v.has("kind") ? text(v.at("kind"), v.sub("kind"), {"structural", "gain", "control"}) : "structural";
    x.kind = kind == "gain"      ? ds::VariableKind::gain
             : kind == "control" ? ds::VariableKind::control
                                 : ds::VariableKind::structural;
    x.initial = number(v.at("initial"), v.sub("initial"));
    x.lower = number(v.at("lower"), v.sub("lower"));
    x.upper = number(v.at("upper"), v.sub("upper"));
    if (x.kind == ds::VariableKind::structural) {
      x.baseline = v.has("baseline") ? number(v.at("baseline"), v.sub("baseline")) : x.initial;
      if (v.has("dK")) x.dK = matrix(v.at("dK"), v.sub("dK"), nh);
      if (v.has("dM")) x.dM = matrix(v.at("dM"), v.sub("dM"), nh);
      if (v.has("dB")) x.dB = matrix(v.at("dB"), v.sub("dB"), nh);
      if (v.has("dMhc")) x.dMhc = matrix(v.at("dMhc"), v.sub("dMhc"), nh, analysis.structure.Mhc.cols());
      if (v.has("dMLh")) {
        const Eigen::Index nl = analysis.structure.MLh.rows();
        if (nl == 0) bad(v.sub("dMLh"), "the model has no section-load rows (structure.MLh), so no M_Lh to move");
        x.dMLh = matrix(v.at("dMLh"), v.sub("dMLh"), nl, nh);
      }
      if (v.has("mass")) x.mass = number(v.at("mass"), v.sub("mass"));
    } else if (x.kind == ds::VariableKind::control) {
      x.element = text(v.at("element"), v.sub("element"));
      const ase::statespace::ControlElement* el = nullptr;
      std::string names;
      for (const ase::statespace::ControlElement& e : analysis.control) {
        if (e.name == x.element) el = &e;
        names += (names.empty() ? "\"" : ", \"") + e.name + "\"";
      }
      if (!el)
        bad(v.sub("element"), "expected the name of a control element (" +
                                  (names.empty() ? std::string("the model has none") : names) + "); found \"" +
                                  x.element + "\"");
      const std::string m = text(v.at("matrix"), v.sub("matrix"), {"A", "B", "C", "D"});
      x.matrix = m == "A" ? ds::ElementMatrix::A : m == "B" ? ds::ElementMatrix::B : m == "C" ? ds::ElementMatrix::C
                                                                                             : ds::ElementMatrix::D;
      const Eigen::MatrixXd& X = m == "A" ? el->A : m == "B" ? el->B : m == "C" ? el->C : el->D;
      entry(v.at("entry"), v.sub("entry"), x.row, x.col);
      if (x.row < 0 || x.row >= X.rows() || x.col < 0 || x.col >= X.cols())
        bad(v.sub("entry"), "expected an entry of the " + std::to_string(X.rows()) + " x " + std::to_string(X.cols()) +
                                " matrix " + m + " of control element \"" + x.element + "\"; found [" +
                                std::to_string(x.row) + ", " + std::to_string(x.col) + "]");
    } else {
      entry(v.at("gain"), v.sub("gain"), x.row, x.col);
    }
    v.finish();
    p.variables.push_back(std::move(x));
  }
  if (o.has("objective")) {
    Keys b(o.at("objective"), o.sub("objective"));
    if (b.has("mass0")) p.objective.mass0 = number(b.at("mass0"), b.sub("mass0"));
    b.finish();
  }
  const json& cons = o.at("constraints");
  if (!cons.is_array()) bad(o.sub("constraints"), "expected an array");
  for (size_t i = 0; i < cons.size(); ++i) {
    const std::string path = o.sub("constraints") + "[" + std::to_string(i) + "]";
    Keys k(cons[i], path);
    ds::Constraint c;
    const std::string kind = text(k.at("kind"), k.sub("kind"),
                                  {"flutter_damping", "flutter_velocity", "gain_margin", "phase_margin", "sigma_min",
                                   "gust_rms", "frequency"});
    if (k.has("name")) c.name = text(k.at("name"), k.sub("name"));
    auto loop = [&] {
      c.closed = analysis.gains.size() > 0;
      if (k.has("loop")) c.closed = text(k.at("loop"), k.sub("loop"), {"open", "closed"}) == "closed";
    };
    if (kind == "flutter_damping") {
      c.kind = ds::ConstraintKind::flutter_damping;
      loop();
      const json& vs = k.at("velocities");
      if (!vs.is_array() || vs.empty()) bad(k.sub("velocities"), "expected a non-empty array of velocities");
      for (size_t q = 0; q < vs.size(); ++q) c.velocities.push_back(number(vs[q], k.sub("velocities") + "[" + std::to_string(q) + "]"));
      if (k.has("gamma_req")) c.gamma_req = number(k.at("gamma_req"), k.sub("gamma_req"));
      if (k.has("gfact")) c.gfact = number(k.at("gfact"), k.sub("gfact"));
      if (k.has("roots")) {
        const json& r = k.at("roots");
        if (r.is_string() && r.get<std::string>() == "ks") c.roots = 0;
        else if (r.is_number_integer() && r.get<int>() >= 1) c.roots = r.get<int>();
        else bad(k.sub("roots"), "expected a number of roots (>= 1) or \"ks\"");
      }
      if (k.has("ks_rho")) c.ks_rho = number(k.at("ks_rho"), k.sub("ks_rho"));
    } else if (kind == "flutter_velocity") {
      c.kind = ds::ConstraintKind::flutter_velocity;
      loop();
      c.required_velocity = number(k.at("required"), k.sub("required"));
    } else if (kind == "gain_margin" || kind == "phase_margin" || kind == "sigma_min") {
      c.kind = kind == "gain_margin"    ? ds::ConstraintKind::gain_margin
               : kind == "phase_margin" ? ds::ConstraintKind::phase_margin
                                        : ds::ConstraintKind::sigma_min;
      c.velocity = number(k.at("velocity"), k.sub("velocity"));
      c.required = number(k.at("required"), k.sub("required"));
      if (kind == "sigma_min") {
        if (k.has("point"))
          c.point = text(k.at("point"), k.sub("point"), {"input", "output"}) == "input" ? ase::margins::LoopPoint::input
                                                                                          : ase::margins::LoopPoint::output;
        if (k.has("matrix"))
          c.matrix = text(k.at("matrix"), k.sub("matrix"), {"return_difference", "inverse_return_difference"}) ==
                             "return_difference"
                         ? ase::margins::ReturnMatrix::return_difference
                         : ase::margins::ReturnMatrix::inverse_return_difference;
      } else {
        entry(k.at("gain"), k.sub("gain"), c.input, c.output);
      }
    } else if (kind == "gust_rms") {
      c.kind = ds::ConstraintKind::gust_rms;
      c.gust_output = text(k.at("output"), k.sub("output"));
      c.allowable = number(k.at("allowable"), k.sub("allowable"));
    } else {
      c.kind = ds::ConstraintKind::frequency;
      const json& m = k.at("mode");
      if (!m.is_number_integer()) bad(k.sub("mode"), "expected a mode index (integer)");
      c.mode = m.get<Eigen::Index>();
      if (k.has("lower")) c.lower = number(k.at("lower"), k.sub("lower"));
      if (k.has("upper")) c.upper = number(k.at("upper"), k.sub("upper"));
    }
    k.finish();
    p.constraints.push_back(std::move(c));
  }
  if (o.has("optimizer")) {
    Keys q(o.at("optimizer"), o.sub("optimizer"));
    if (q.has("algorithm")) driver.optimizer.algorithm = text(q.at("algorithm"), q.sub("algorithm"), {"slsqp", "mma", "ccsa"});
    if (q.has("max_evaluations")) {
      const json& m = q.at("max_evaluations");
      if (!m.is_number_integer() || m.get<long>() < 1) bad(q.sub("max_evaluations"), "expected a positive integer");
      driver.optimizer.max_evaluations = m.get<int>();
    }
    if (q.has("xtol_rel")) driver.optimizer.xtol_rel = number(q.at("xtol_rel"), q.sub("xtol_rel"));
    if (q.has("feasibility_tol")) driver.feasibility_tol = number(q.at("feasibility_tol"), q.sub("feasibility_tol"));
    q.finish();
  }
  o.finish();
  return p;
}

json vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

/// The fixed fit against p-k at the final design: the first open-loop onset of each.
json fit_check(const ds::DesignProblem& p, const ds::Context& c, const Eigen::VectorXd& v) {
  json j;
  const ase::analysis::Problem q = ds::problem_at(p, v);
  ase::flutter::SweepCase sc = ase::analysis::sweep_case(q);
  sc.loop = ase::flutter::Loop::open;
  const ase::modal::GeneralizedMatrices<double> g = ds::structure_at<double>(p, v);
  const Eigen::MatrixXd G0;
  const ase::flutter::FlutterSweep ss = ase::flutter::flutter_sweep(
      [&](const ase::FlightCondition& fc) { return Eigen::MatrixXd(ds::loop_matrix<double>(p, c, g, G0, fc.velocity, false)); },
      sc);
  const ase::flutter::PkSweep pk = ase::flutter::pk_sweep(q.structure, q.table, sc);
  const Eigen::Index a = ss.first(ase::flutter::CrossingKind::flutter), b = pk.first(ase::flutter::CrossingKind::flutter);
  j["fit"] = c.fit_source;
  j["state_space_flutter_velocity"] = a >= 0 ? json(ss.crossings[size_t(a)].speed()) : json(nullptr);
  j["pk_flutter_velocity"] = b >= 0 ? json(pk.crossings[size_t(b)].speed()) : json(nullptr);
  if (a >= 0 && b >= 0) {
    const double vs = ss.crossings[size_t(a)].speed(), vp = pk.crossings[size_t(b)].speed();
    j["relative_difference"] = (vs - vp) / vp;
    j["tolerance"] = q.validation.speed_tolerance;
    j["holds"] = std::abs(vs - vp) <= q.validation.speed_tolerance * vp;
  } else {
    j["holds"] = (a < 0) == (b < 0);
    j["relative_difference"] = nullptr;
  }
  return j;
}

void plot_history(const ds::DesignResult& r, const std::string& path) {
  namespace svg = ase::io::svg;
  svg::Plot f, g;
  f.title = "design history: objective";
  f.x.label = "evaluation";
  f.y.label = "objective";
  g.title = "design history: largest constraint violation";
  g.x.label = "evaluation";
  g.y.label = "max(0, max g)";
  svg::Series so, sv;
  so.name = "objective";
  so.markers = true;
  sv.name = "max violation";
  sv.markers = true;
  for (const ds::IterationRecord& h : r.history) {
    so.x.push_back(h.evaluation);
    so.y.push_back(h.objective);
    sv.x.push_back(h.evaluation);
    sv.y.push_back(h.max_violation);
  }
  f.series = {so};
  g.series = {sv};
  g.ref_lines = {{true, 0.0, ""}};
  svg::write(path, {f, g});
}

}  // namespace

int optimize_main(const std::vector<std::string>& args) {
  std::string model, out, plots;
  bool quiet = false;
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "ase: option %s needs a value\n%s", a.c_str(), optimize_usage);
        std::exit(2);
      }
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      std::fputs(optimize_usage, stdout);
      return 0;
    }
    if (a == "-o" || a == "--output") out = value();
    else if (a == "--plots") plots = value();
    else if (a == "--quiet") quiet = true;
    else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "ase: unknown option '%s'\n%s", a.c_str(), optimize_usage);
      return 2;
    } else if (model.empty()) model = a;
    else {
      std::fprintf(stderr, "ase: unexpected argument '%s'\n%s", a.c_str(), optimize_usage);
      return 2;
    }
  }
  if (model.empty()) {
    std::fprintf(stderr, "ase: missing MODEL.json\n%s", optimize_usage);
    return 2;
  }
  try {
    // the model without its "design" section goes to the model reader; the section is read here
    std::ifstream in(model, std::ios::binary);
    if (!in) throw ase::invalid_input("model: cannot read '" + model + "'");
    std::ostringstream ss;
    ss << in.rdbuf();
    json root;
    try {
      root = json::parse(ss.str());
    } catch (const json::exception& e) {
      throw ase::invalid_input("model: invalid JSON: " + std::string(e.what()));
    }
    if (!root.is_object() || !root.contains("design"))
      throw ase::invalid_input("model: 'ase optimize' needs a \"design\" section (docs/model-format.md, \"design\"); found none");
    const json design = root["design"];
    root.erase("design");
    const std::size_t slash = model.find_last_of('/');
    const ase::analysis::Problem analysis =
        ase::io::parse_model(root.dump(), slash == std::string::npos ? std::string(".") : model.substr(0, slash), model);
    const ase::analysis::Problem& spec = analysis;
    ds::DriverOptions driver;
    const ds::DesignProblem p = read_design(design, analysis, driver);
    if (!quiet) std::fprintf(stderr, "ase optimize: fitting the aerodynamics of the initial design (held fixed)\n");
    std::string source;
    const ase::rfa::FitResult<double> fit = ds::baseline_fit(p, &source);
    const ds::Context c = ds::prepare(p, fit, source);
    if (!quiet)
      driver.on_evaluation = [](const ds::IterationRecord& h) {
        std::fprintf(stderr, "evaluation %3d: objective %.10g, max violation %.3g, %zu active\n", h.evaluation,
                     h.objective, h.max_violation, h.active.size());
      };
    ds::NloptOptimizer nlopt;
    const ds::DesignResult r = ds::optimize(p, c, nlopt, driver);
    if (!quiet) std::fprintf(stderr, "ase optimize: %s: %s\n", r.outcome.c_str(), r.message.c_str());
    // ---- the document ---------------------------------------------------------------
    json doc;
    doc["format"] = "ase-design-1";
    doc["model"] = spec.name.empty() ? model : spec.name;
    json& dj = doc["design"];
    dj["status"] = ase::to_string(r.status);
    dj["outcome"] = r.outcome;
    dj["message"] = r.message;
    dj["optimizer"] = r.optimizer;
    dj["evaluations"] = r.evaluations;
    dj["fixed_fit"] = c.fit_source;
    json vars = json::array();
    for (size_t i = 0; i < p.variables.size(); ++i) {
      const ds::Variable& x = p.variables[i];
      vars.push_back({{"name", x.name},
                      {"kind", ds::to_string(x.kind)},
                      {"initial", x.initial},
                      {"final", r.v(Eigen::Index(i))},
                      {"lower", x.lower},
                      {"upper", x.upper}});
    }
    dj["variables"] = vars;
    dj["objective"] = {{"initial", r.history.empty() ? r.final.objective : r.history.front().objective},
                       {"final", r.final.objective}};
    json rows = json::array();
    for (const ds::Row& row : r.final.rows)
      rows.push_back({{"label", row.label},
                      {"g", row.value},
                      {"quantity", number_or_null(row.quantity)},
                      {"smoothness", ase::design::to_string(row.smoothness)},
                      {"status", ase::to_string(row.status)},
                      {"message", row.message},
                      {"gradient", vec(row.gradient.transpose())}});
    dj["constraints"] = rows;
    dj["kkt_residual"] = r.kkt_residual;
    json mult = json::array();
    for (size_t k = 0; k < r.active.size(); ++k) mult.push_back({{"row", r.active[k]}, {"multiplier", r.multipliers(Eigen::Index(k))}});
    dj["active"] = mult;
    json hist = json::array();
    for (const ds::IterationRecord& h : r.history)
      hist.push_back({{"evaluation", h.evaluation},
                      {"objective", h.objective},
                      {"max_violation", h.max_violation},
                      {"active", h.active},
                      {"v", vec(h.v)}});
    dj["history"] = hist;
    if (r.status != ase::Status::singular) {
      if (!quiet) std::fprintf(stderr, "ase optimize: the fixed fit against p-k and the full analysis of the final design\n");
      dj["fit_check"] = fit_check(p, c, r.v);
      const ase::analysis::AnalysisResult a = ase::analysis::analyze(ds::problem_at(p, r.v), ase::analysis::AnalysisOptions{});
      ase::io::RunInfo info;
      info.model = doc["model"].get<std::string>();
      info.command = "optimize";
      info.warnings = spec.warnings;
      doc["final_analysis"] = ase::io::results_document(a, info);
    }
    if (!plots.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(plots, ec);
      const std::string path = plots + "/design-history.svg";
      plot_history(r, path);
      dj["plots"] = {path};
    }
    const std::string textout = doc.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
    if (out.empty()) std::fputs(textout.c_str(), stdout);
    else ase::io::write_file("ase", out, textout);
    return r.status == ase::Status::ok ? 0 : 4;
  } catch (const ase::invalid_input& e) {
    std::fprintf(stderr, "ase: invalid input: %s\n", e.what());
    return 3;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "ase: %s\n", e.what());
    return 5;
  }
}

}  // namespace ase_cli
