// The `ase` command-line program: runs the analyses a JSON model file asks for
// and writes a results JSON (docs/results-format.md) and SVG plots.
//
//   ase run MODEL.json -o RESULTS.json [--plots DIR] [--export-state-space FILE.json]
//   ase fit | flutter | margins | gust MODEL.json ...
#include "pipeline.hpp"

#include <ase/analysis/validated_flutter.hpp>
#include <ase/core/config.hpp>
#include <ase/flutter/pk.hpp>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <type_traits>
#include <utility>
#include <set>

namespace ase_cli {

namespace {

const char* usage_text =
    "usage: ase <command> MODEL.json [options]\n"
    "commands:\n"
    "  run       every analysis the model asks for (fit, flutter, margins, gust)\n"
    "  fit       rational approximation of the tabulated aerodynamics only\n"
    "  flutter   fit + open-loop (and closed-loop, with gains) flutter sweep\n"
    "  margins   fit + SISO gain/phase margins of the requested loops\n"
    "  gust      fit + continuous-gust RMS responses\n"
    "options:\n"
    "  -o, --output FILE            results JSON (default: standard output)\n"
    "  --plots DIR                  write SVG plots into DIR\n"
    "  --export-state-space FILE    write the vehicle A, B, C, D with names (JSON)\n"
    "  --velocity V                 velocity of the exported state space (with --export-state-space)\n"
    "  --max-sweep-memory GIB       memory a flutter sweep may hold (default 2)\n"
    "  --max-sweep-points N         sweep points allowed, (velocities - 1) n_dev + 1 (default 100000)\n"
    "  --max-file-mib N             largest model (default 256) and OUTPUT4 file (default 2048) read\n"
    "  --quiet                      no progress on standard error\n"
    "  -h, --help                   this text;  --version  the library version\n"
    "exit codes: 0 ok, 1 internal error, 2 usage, 3 invalid input (or out of memory),\n"
    "            4 numerical status not ok, 5 output not writable, 6 flutter requirement violated\n";

/// Why the exit code is 4 or 6: said on standard error as well as in the results.
std::vector<std::string>& reasons() {
  static std::vector<std::string> r;
  return r;
}
void flag(int& worst, int code, const std::string& why) {
  worst = std::max(worst, code);
  reasons().push_back(why);
}

#if ASE_CLI_HAVE_RFA
/// Fit-iteration progress through FitOptions::on_iteration when this build's fitter
/// has it (a later field of the options; without it the fit is one step).
template <class O, class = void>
struct has_on_iteration : std::false_type {};
template <class O>
struct has_on_iteration<O, std::void_t<decltype(std::declval<O&>().on_iteration)>> : std::true_type {};
template <class O>
void report_iterations(O& o, Progress& bar) {
  if constexpr (has_on_iteration<O>::value) o.on_iteration = [&bar](int, double) { bar.tick(); };
}
#endif

struct Fit {
  bool available = false;
#if ASE_CLI_HAVE_RFA
  ase::rfa::FitResult<double> result;
#endif
};

Fit run_fit(const Built& b, json& out, int& worst, Progress& bar) {
  Fit f;
#if ASE_CLI_HAVE_RFA
  ase::rfa::FitOptions o;
  report_iterations(o, bar);
  o.roots = b.spec.lag_roots;
  o.lag_count = b.spec.lag_count;
  o.max_iterations = b.spec.max_iterations;
  using Steady = ase::rfa::Constraints<ase::rfa::SteadyMatch>;
  using Free = ase::rfa::Constraints<>;
  const bool roger = b.spec.rfa_method == "roger";
  if (roger)
    f.result = b.spec.steady_match ? ase::rfa::Fitter<double, ase::rfa::Roger, ase::rfa::UniformWeighting, Steady>(o).fit(b.table)
                                   : ase::rfa::Fitter<double, ase::rfa::Roger, ase::rfa::UniformWeighting, Free>(o).fit(b.table);
  else if (b.spec.optimize_roots) {
    // rfa.optimize_roots: the lag roots that minimize the fit error (rfa/root_optimization.hpp),
    // starting from lag_roots or the default roots of lag_count
    auto go = [&](const auto& fitter) {
      const Eigen::VectorXd r0 =
          b.spec.lag_roots.size() > 0
              ? b.spec.lag_roots
              : ase::rfa::default_roots(b.spec.lag_count, b.table.k.maxCoeff() > 0 ? b.table.k.maxCoeff() : 1.0);
      return ase::rfa::optimize_roots(fitter, b.table, r0).fit;
    };
    f.result = b.spec.steady_match ? go(ase::rfa::Fitter<double, ase::rfa::MinimumState<>, ase::rfa::UniformWeighting, Steady>(o))
                                   : go(ase::rfa::Fitter<double, ase::rfa::MinimumState<>, ase::rfa::UniformWeighting, Free>(o));
  } else
    f.result = b.spec.steady_match
                   ? ase::rfa::Fitter<double, ase::rfa::MinimumState<>, ase::rfa::UniformWeighting, Steady>(o).fit(b.table)
                   : ase::rfa::Fitter<double, ase::rfa::MinimumState<>, ase::rfa::UniformWeighting, Free>(o).fit(b.table);
  f.available = true;
  const ase::rfa::FitResult<double>& r = f.result;
  bar.done(std::to_string(r.iterations) + " iterations, error " + ase::io::format_number(r.relative_error));
  json roots = json::array();
  for (Eigen::Index i = 0; i < r.lag_roots.size(); ++i) roots.push_back(r.lag_roots(i));
  out = {{"method", b.spec.rfa_method},
         {"status", ase::to_string(r.status)},
         {"aero_states", r.aero_states()},
         {"lag_roots", roots},
         {"fit_error", r.relative_error},
         {"error", r.error},
         {"error_h", r.error_h},
         {"iterations", r.iterations},
         {"steady_match", b.spec.steady_match},
         {"optimized_roots", b.spec.optimize_roots}};
  if (r.steady_k > 0) out["steady_k"] = r.steady_k;
  if (!r.message.empty()) out["message"] = r.message;
  if (r.status != ase::Status::ok)
    flag(worst, exit_numerical, std::string("rfa: status ") + ase::to_string(r.status) + (r.message.empty() ? "" : ": " + r.message));
#else
  (void)b;
  out = {{"status", "not available in this build (ase/rfa/fitter.hpp missing)"}};
  flag(worst, exit_numerical, "rfa: not available in this build");
#endif
  return f;
}

#if ASE_CLI_HAVE_RFA
/// Open-loop plant at a flight condition (with sensors, gust inputs when present).
ase::AeroelasticPlant<double> plant_at(const ase::modal::GeneralizedMatrices<double>& g, const Fit& f,
                                       const ase::FlightCondition& fc, const ase::io::ModelSpec& s) {
  return ase::aeroelastic_plant(g, f.result.approximation, fc, sensors_of(s));
}

/// The vehicle (plant + actuators + control elements) at a flight condition.
ase::StateSpace<double> vehicle_at(const ase::modal::GeneralizedMatrices<double>& g, const Fit& f,
                                   const ase::FlightCondition& fc, const ase::io::ModelSpec& s) {
  const ase::AeroelasticPlant<double> p = plant_at(g, f, fc, s);
  if (s.actuators.empty()) return vehicle(p.ss, s);
  const ase::AugmentedPlant<double> a = ase::augmented_plant(p, actuators_of(s));
  return vehicle(a.ss, s);
}

/// Section-load rows (7.22) of the gain-open vehicle `v` at `fc`: P_L = C_L x + D_L [u; w_G; w_G'],
/// the rows the gust results report (gust_eval), without the gust filter: here w_G and w_G'
/// are inputs. section_load_rows() takes the x_1 of (7.20); it is given x_1 = [x; inputs]
/// with A_1 = [A B; 0 0] and the identity as "filter output" (w_G, w_G' are the input columns),
/// so that xi'' = A(xi' rows) x + B(xi' rows) [u; w; w'] carries the inputs into the rows.
/// Empty rows when the model has no section loads (a typical section with load rows).
void vehicle_load_rows(const Built& b, const Fit& f, const ase::FlightCondition& fc, const ase::StateSpace<double>& v,
                       Eigen::MatrixXd& CL, Eigen::MatrixXd& DL, std::vector<std::string>& names) {
  const ase::io::ModelSpec& s = b.spec;
  CL.resize(0, v.A.rows());
  DL.resize(0, v.B.cols());
  if (!s.typical_section || b.table.nl == 0) return;
  const ase::AeroelasticPlant<double> p = plant_at(b.structure, f, fc, s);
  const Eigen::Index n = v.A.rows(), m = v.B.cols(), nh = p.nh;
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n + m, n + m);
  Z.topLeftCorner(n, n) = v.A;
  Z.topRightCorner(n, m) = v.B;
  ase::gust::LoadLayout lay;
  lay.xi = 0;
  lay.xi_dot = nh;
  lay.xa = 2 * nh;
  lay.delta = !s.actuators.empty() && p.nc > 0 ? p.ss.states() : -1;
  lay.xg = n + m - 2 * p.ng;  // the last inputs are w_G, w_G' (ng = 1) or absent
  const Eigen::MatrixXd Cg = p.ng > 0 ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(2, 2)) : Eigen::MatrixXd();
  const Eigen::MatrixXd L = ase::gust::section_load_rows(f.result.approximation, b.structure.MLh, b.structure.MLc,
                                                         fc.dynamic_pressure(), fc.velocity, fc.semichord, lay, Z, Cg);
  CL = L.leftCols(n);
  DL = L.rightCols(m);
  for (Eigen::Index l = 0; l < b.table.nl; ++l) {
    const size_t r = size_t(b.table.nh + l);
    names.push_back(r < b.table.row_names.size() ? b.table.row_names[r] : "load" + std::to_string(l));
  }
}

ase::FlightCondition condition(const Built& b, double V) {
  ase::FlightCondition c;
  c.velocity = V;
  c.density = b.spec.density;
  c.semichord = b.table.semichord;
  c.mach = b.spec.mach;
  return c;
}

struct SweepPair {
  ase::flutter::FlutterSweep open, closed;
  bool has_closed = false;
};

ase::flutter::SweepCase sweep_case(const Built& b) {
  ase::flutter::SweepCase sc;
  sc.velocities = b.spec.velocities;
  sc.n_dev = b.spec.n_dev;
  sc.density = b.spec.density;
  sc.mach = b.spec.mach;
  sc.semichord = b.table.semichord;
  return sc;
}

/// Refuses a sweep whose roots and eigenvectors (16 n^2 bytes per point for n
/// states) would exceed --max-sweep-memory, before it starts.
void check_sweep_memory(long points, Eigen::Index states, const Options& opt, const char* what) {
  const double bytes = 16.0 * double(states) * double(states) * double(points);
  if (bytes > opt.max_sweep_gib * 1073741824.0) {
    char b[400];
    std::snprintf(b, sizeof b,
                  "model.flight: the %s sweep of %ld points with %ld states would hold %.3g GiB of roots and "
                  "eigenvectors (16 n^2 bytes per point); the limit is %g GiB (--max-sweep-memory): use fewer "
                  "velocities or a smaller n_dev, or fewer aerodynamic states",
                  what, points, long(states), bytes / 1073741824.0, opt.max_sweep_gib);
    throw ase::invalid_input(b);
  }
}

/// The open-loop (unless `closed_only`) and, with gains, the closed-loop flutter sweeps of fit `f`.
SweepPair sweeps(const Built& b, const Fit& f, const ase::modal::GeneralizedMatrices<double>& g, const Options& opt,
                 const std::string& tag, bool closed_only = false) {
  SweepPair out;
  ase::flutter::SweepCase sc = sweep_case(b);
  const long points = long(ase::flutter::sweep_velocities(sc.velocities, sc.n_dev).size());
  const ase::FlightCondition c0 = condition(b, sc.velocities(0));
  if (!closed_only) {
    check_sweep_memory(points, plant_at(g, f, c0, b.spec).ss.A.rows(), opt, "open-loop");
    Progress bar(opt.progress, "flutter open loop" + tag, points);
    sc.loop = ase::flutter::Loop::open;
    out.open = ase::flutter::flutter_sweep(
        [&](const ase::FlightCondition& fc) {
          bar.tick();
          return Eigen::MatrixXd(plant_at(g, f, fc, b.spec).ss.A);
        },
        sc);
  }
  if (b.spec.gains.size() > 0) {
    const Eigen::Index nc = Eigen::Index(b.spec.actuators.size());
    check_sweep_memory(points, vehicle_at(g, f, c0, b.spec).A.rows(), opt, "closed-loop");
    Progress bar(opt.progress, "flutter closed loop" + tag, points);
    // the kernel's status: an ill-posed closed loop is status ill_posed, never swept (pipeline.hpp)
    out.closed = closed_loop_sweep([&](const ase::FlightCondition& fc) { return vehicle_at(g, f, fc, b.spec); },
                                   b.spec.gains, nc, sc, [&](double V) { return condition(b, V); },
                                   [&] { bar.tick(); });
    out.has_closed = true;
  }
  return out;
}

/// A loop that is unstable at the first sweep velocity (ase::flutter::initial_instability).
using ase::flutter::InitialInstability;
using ase::flutter::initial_instability;

/// unstable_at_first_velocity.branches: `{branch, real_part, frequency, stable_from}`.
json branches_json(const InitialInstability& u) {
  json a = json::array();
  for (size_t i = 0; i < u.branches.size(); ++i)
    a.push_back({{"branch", u.branches[i]}, {"real_part", u.roots[i].real()}, {"frequency", std::abs(u.roots[i].imag())},
                 {"stable_from", u.stable_from[i] > 0 ? json(u.stable_from[i]) : json(nullptr)}});
  return a;
}

double first_speed(const ase::flutter::FlutterSweep& s) {
  const Eigen::Index i = s.first(ase::flutter::CrossingKind::flutter);
  return i < 0 ? std::numeric_limits<double>::quiet_NaN() : s.crossings[size_t(i)].speed();
}

/// The crossings of a sweep; with `cmp` (the validation's comparison, one per crossing)
/// each is marked spurious or not.
json crossings_json(const ase::flutter::FlutterSweep& s,
                    const std::vector<ase::analysis::CrossingComparison>* cmp = nullptr) {
  json a = json::array();
  for (size_t i = 0; i < s.crossings.size(); ++i) {
    const ase::flutter::Crossing& c = s.crossings[i];
    a.push_back({{"velocity", c.speed()},
                 {"frequency", c.omega()},
                 {"branch", c.branch},
                 {"kind", ase::flutter::to_string(c.kind)},
                 {"onset", c.onset},
                 {"loop", ase::flutter::to_string(c.loop)},
                 {"refined", c.refine_status == ase::Status::ok},
                 {"velocity_interpolated", c.velocity},
                 {"frequency_interpolated", c.frequency}});
    if (cmp && i < cmp->size()) a.back()["spurious"] = (*cmp)[i].spurious;
  }
  return a;
}

void plot_vg(const ase::flutter::FlutterSweep& s, const std::string& path, const std::string& what, double vref) {
  namespace svg = ase::io::svg;
  svg::Plot g, f;
  g.title = "V-g and V-f diagrams, " + what;
  const std::string vl = vref > 0 ? "velocity U/(b omega_alpha)" : "velocity";
  g.x.label = f.x.label = vl;
  g.y.label = "damping Re(lambda)/|Im(lambda)|";
  f.y.label = vref > 0 ? "frequency Im(lambda)/omega_alpha" : "frequency Im(lambda) (rad/s)";
  const double vs = vref > 0 ? vref : 1.0;
  const double ws = vref > 0 && !s.conditions.empty() ? vref / s.conditions[0].semichord : 1.0;
  double gmin = 0, gmax = 0;
  int shown = 0;
  for (Eigen::Index r = 0; r < s.roots.rows() && shown < 10; ++r) {
    if (!(s.roots(r, 0).imag() > 1e-9)) continue;  // one of each conjugate pair; skip real roots
    svg::Series a, c;
    a.name = c.name = "branch " + std::to_string(r);
    for (Eigen::Index k = 0; k < s.roots.cols(); ++k) {
      const double V = s.conditions[size_t(k)].velocity / vs;
      a.x.push_back(V);
      c.x.push_back(V);
      const double d = s.damping(r, k);
      a.y.push_back(std::isfinite(d) ? d : std::numeric_limits<double>::quiet_NaN());
      c.y.push_back(s.roots(r, k).imag() / ws);
      if (std::isfinite(d)) { gmin = std::min(gmin, d); gmax = std::max(gmax, d); }
    }
    g.series.push_back(a);
    f.series.push_back(c);
    ++shown;
  }
  // keep the diagram readable when a branch runs far into the unstable region
  g.y.min = std::max(gmin, -1.0);
  g.y.max = std::min(std::max(gmax, 0.05), 0.5);
  g.ref_lines.push_back({true, 0.0, "neutral stability"});
  for (const ase::flutter::Crossing& c : s.crossings)
    if (c.onset) g.ref_lines.push_back({false, c.speed() / vs, std::string(ase::flutter::to_string(c.kind))});
  svg::write(path, {g, f});
}

void plot_rfa(const Built& b, const Fit& f, const std::string& path) {
  namespace svg = ase::io::svg;
  const ase::AeroTable& t = b.table;
  std::vector<std::pair<Eigen::Index, Eigen::Index>> terms;
  for (Eigen::Index i = 0; i < std::min<Eigen::Index>(t.nh, 2); ++i) terms.push_back({i, i});
  if (t.nh >= 2) terms.push_back({0, 1});
  if (t.nc > 0) terms.push_back({1 < t.nh ? 1 : 0, t.nh});
  if (t.ng > 0) terms.push_back({1 < t.nh ? 1 : 0, t.nh + t.nc});
  const double kmax = t.k.maxCoeff() > 0 ? t.k.maxCoeff() : 1.0;
  std::vector<svg::Plot> plots;
  for (const auto& ij : terms) {
    svg::Plot p;
    const std::string cn = Eigen::Index(t.column_names.size()) > ij.second ? t.column_names[size_t(ij.second)]
                                                                           : std::to_string(ij.second);
    const std::string rn = Eigen::Index(t.row_names.size()) > ij.first ? t.row_names[size_t(ij.first)]
                                                                       : std::to_string(ij.first);
    p.title = "Q(" + std::to_string(ij.first) + "," + std::to_string(ij.second) + ")  row " + rn + ", column " + cn;
    p.x.label = "Re Q";
    p.y.label = "Im Q";
    p.height = 360;
    svg::Series data, fit;
    data.name = "tabulated data";
    data.line = false;
    data.markers = true;
    fit.name = "rational approximation (" + b.spec.rfa_method + ")";
    for (Eigen::Index l = 0; l < t.size(); ++l) {
      data.x.push_back(t.Q[size_t(l)](ij.first, ij.second).real());
      data.y.push_back(t.Q[size_t(l)](ij.first, ij.second).imag());
    }
    for (int s = 0; s <= 200; ++s) {
      const double k = kmax * s / 200.0;
      const Eigen::MatrixXcd q = f.result.evaluate(std::complex<double>(0.0, k));
      fit.x.push_back(q(ij.first, ij.second).real());
      fit.y.push_back(q(ij.first, ij.second).imag());
    }
    p.series = {fit, data};
    plots.push_back(p);
  }
  svg::write(path, plots);
}
#endif

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

void write_text(const std::string& path, const std::string& text);
void write_json(const std::string& path, const json& j) { write_text(path, j.dump(2) + "\n"); }

#if ASE_CLI_HAVE_RFA
// ---- gust (ch. 7) -------------------------------------------------------------------

/// What one gust evaluation needs besides the structure (fixed over the design
/// perturbations: the filter, and with it the low-pass, is not a design quantity).
struct GustSetup {
  ase::gust::FilterKind kind = ase::gust::FilterKind::dryden;
  ase::gust::GustParams params;
  ase::StateSpace<double, Eigen::Dynamic, 1, 2> filter;
  std::vector<Eigen::Index> sensor_rows;   // selected sensors (rows of the plant)
  std::vector<Eigen::Index> control_rows;  // selected control outputs (rows of the vehicle)
  std::vector<std::string> names;          // sensors, control outputs, then section loads
  bool loads = false;                      // typical section with L rows: append (7.22)
};

/// The highest natural frequency sqrt(max eig(Mhh^-1 Khh)) of the structure (0 if none).
double highest_natural_frequency(const ase::modal::GeneralizedMatrices<double>& g) {
  if (g.Mhh.rows() == 0) return 0.0;
  const Eigen::MatrixXd MK = g.Mhh.partialPivLu().solve(g.Khh);
  const Eigen::VectorXcd ev = MK.eigenvalues();
  double m = 0.0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) m = std::max(m, ev(i).real());
  return std::sqrt(m);
}

GustSetup gust_setup(const Built& b) {
  const ase::io::GustSpec& gs = *b.spec.gust;
  const ase::io::ModelSpec& s = b.spec;
  ASE_THROW_UNLESS(b.table.ng == 1, "model.gust: the gust analysis needs exactly one gust column in the "
                                    "aerodynamics (aero.ng = 1, or typical_section.gust = true); found ng = "
                                        << b.table.ng);
  GustSetup u;
  u.kind = gs.model == "von_karman" ? ase::gust::FilterKind::von_karman_4 : ase::gust::FilterKind::dryden;
  u.params.sigma = gs.rms;
  u.params.scale_length = gs.scale_length;
  u.params.velocity = gs.velocity;
  u.params.lowpass = gs.lowpass;
  if (!(u.params.lowpass > 0)) {
    const double w = highest_natural_frequency(b.structure);
    // no elastic mode: fall back on the reduced frequency k = 10 at this speed
    u.params.lowpass = 10.0 * (w > 0 ? w : gs.velocity / b.table.semichord);
  }
  u.filter = ase::gust::gust_filter(u.kind, u.params);
  auto pick = [&](const std::string& n) {
    for (size_t r = 0; r < s.sensors.size(); ++r)
      if (s.sensors[r].name == n) {
        u.sensor_rows.push_back(Eigen::Index(r));
        return;
      }
    Eigen::Index j = 0;
    for (const ase::io::ControlElementSpec& e : s.control)
      for (const std::string& o : e.outputs) {
        if (o == n) {
          u.control_rows.push_back(j);
          return;
        }
        ++j;
      }
  };
  if (gs.outputs.empty()) {
    for (const ase::io::SensorSpec& sp : s.sensors) pick(sp.name);
    for (const ase::io::ControlElementSpec& e : s.control)
      for (const std::string& o : e.outputs) pick(o);
  } else {
    for (const std::string& n : gs.outputs) pick(n);
  }
  for (Eigen::Index r : u.sensor_rows) u.names.push_back(s.sensors[size_t(r)].name);
  {
    std::vector<std::string> cn;
    for (const ase::io::ControlElementSpec& e : s.control)
      for (const std::string& o : e.outputs) cn.push_back(o);
    for (Eigen::Index j : u.control_rows) u.names.push_back(cn[size_t(j)]);
  }
  u.loads = s.typical_section.has_value() && b.table.nl > 0;
  if (u.loads)
    for (Eigen::Index l = 0; l < b.table.nl; ++l) {
      const size_t r = size_t(b.table.nh + l);
      u.names.push_back(r < b.table.row_names.size() ? b.table.row_names[r] : "load" + std::to_string(l));
    }
  return u;
}

/// Response rows [sensors; control outputs] of the system P (plant or augmented
/// plant) and its vehicle v: sensors see the plant states (zero on control states).
void response_rows(const GustSetup& u, const ase::StateSpace<double>& P, const ase::StateSpace<double>& v,
                   Eigen::MatrixXd& Cz, Eigen::MatrixXd& Dz) {
  const Eigen::Index nz = Eigen::Index(u.sensor_rows.size() + u.control_rows.size());
  Cz.setZero(nz, v.A.rows());
  Dz.setZero(nz, v.B.cols());
  Eigen::Index k = 0;
  for (Eigen::Index r : u.sensor_rows) {
    Cz.row(k).head(P.A.rows()) = P.C.row(r);
    Dz.row(k++) = P.D.row(r);
  }
  for (Eigen::Index j : u.control_rows) {
    Cz.row(k) = v.C.row(j);
    Dz.row(k++) = v.D.row(j);
  }
}

/// One evaluation of the gust pipeline on a structure: plant (with actuators),
/// vehicle, closed loop with the gust input, augmented system (7.20)-(7.22), (7.26)-(7.28).
struct GustEval {
  ase::AeroelasticPlant<double> plant;
  bool augmented = false;
  ase::StateSpace<double> P, v;  // plant or augmented plant; gain-open vehicle
  GustPlantMatrices m;
  GustLoop loop;
  Eigen::Index ncu = 0;          // columns of u (inputs before the gust columns)
  ase::gust::GustSystem<double> sys;
  ase::gust::GustResponse<double> resp;
  ase::FlightCondition fc;
  ase::Status status = ase::Status::ok;
  std::string message;
};

GustEval gust_eval(const Built& b, const Fit& f, const ase::modal::GeneralizedMatrices<double>& g,
                   const GustSetup& u) {
  const ase::io::ModelSpec& s = b.spec;
  GustEval e;
  e.fc = condition(b, s.gust->velocity);
  e.plant = plant_at(g, f, e.fc, s);
  e.augmented = !s.actuators.empty();
  e.P = e.augmented ? ase::augmented_plant(e.plant, actuators_of(s)).ss : e.plant.ss;
  e.v = vehicle(e.P, s);
  e.ncu = e.v.B.cols() - 2;  // the last two inputs are w_G and its derivative
  e.m.A = e.v.A;
  e.m.B = e.v.B;
  e.m.Cv = e.v.C;
  e.m.Dv = e.v.D;
  response_rows(u, e.P, e.v, e.m.Cz, e.m.Dz);
  e.loop = gust_loop(e.m, s.gains, e.ncu);
  if (e.loop.ill_posed) {
    e.status = ase::Status::ill_posed;
    e.message = "the closed loop is ill posed: " + e.loop.message;
    return e;
  }
  e.sys = ase::gust::augment(e.loop.A, e.loop.Bw, e.loop.C, e.loop.CG, u.filter);
  if (u.loads) {
    ase::gust::LoadLayout lay;
    const Eigen::Index nh = e.plant.nh;
    lay.xi = 0;
    lay.xi_dot = nh;
    lay.xa = 2 * nh;
    lay.delta = e.augmented && e.plant.nc > 0 ? e.plant.ss.states() : -1;
    lay.xg = e.v.A.rows();
    const Eigen::MatrixXd L =
        ase::gust::section_load_rows(f.result.approximation, g.MLh, g.MLc, e.fc.dynamic_pressure(), e.fc.velocity,
                                     e.fc.semichord, lay, e.sys.A, u.filter.C);
    Eigen::MatrixXd C(e.sys.C.rows() + L.rows(), e.sys.states());
    C << e.sys.C, L;
    e.sys.C = C;
  }
  e.sys.output_names = u.names;
  e.resp = ase::gust::analyze(e.sys);
  e.status = e.resp.status;
  e.message = e.resp.message;
  if (e.status == ase::Status::unstable)
    e.message += " (the program does not remove rigid-body zero roots, Eqs. 7.23-7.24: a model with "
                 "rigid-body modes, or a closed loop unstable at this speed, has no finite RMS)";
  return e;
}

/// d[A_1] and d[C_1] of (7.20)-(7.22) for a structural design variable: d A_p^(2)
/// (4.36) expanded into the plant rows, through the vehicle and the closed loop
/// (gust_loop_derivative), the gust filter (constant) and the load rows.
void gust_system_derivative(const Built& b, const Fit& f, const GustSetup& u, const GustEval& e,
                            const ase::io::DesignVariableSpec& d, Eigen::MatrixXd& dA1, Eigen::MatrixXd& dC1) {
  const Eigen::Index nh = e.plant.nh, nxp = e.P.A.rows(), nup = e.P.B.cols();
  const Eigen::MatrixXd dK = d.dK.size() ? d.dK : Eigen::MatrixXd::Zero(nh, nh);
  const Eigen::MatrixXd dM = d.dM.size() ? d.dM : Eigen::MatrixXd::Zero(nh, nh);
  const Eigen::MatrixXd dAp2 = ase::plant_derivative(e.plant, dK, dM, Eigen::MatrixXd(), d.dB);
  // the second row partition over [states of P, inputs of P]; the actuator commands
  // of the augmented plant do not enter it (the delta columns are states there)
  Eigen::MatrixXd row = Eigen::MatrixXd::Zero(nh, nxp + nup);
  row.leftCols(nxp) = dAp2.leftCols(nxp);
  row.rightCols(2) = dAp2.rightCols(2);
  if (!e.augmented) row = dAp2;
  ase::StateSpace<double> dP;
  dP.A.setZero(nxp, nxp);
  dP.B.setZero(nxp, nup);
  dP.C.setZero(e.P.C.rows(), nxp);
  dP.D.setZero(e.P.C.rows(), nup);
  dP.A.middleRows(nh, nh) = row.leftCols(nxp);
  dP.B.middleRows(nh, nh) = row.rightCols(nup);
  for (Eigen::Index i = 0; i < e.P.C.rows(); ++i)
    if (e.plant.is_acceleration(i)) {
      dP.C.row(i) = e.plant.phi.row(i) * row.leftCols(nxp);
      dP.D.row(i) = e.plant.phi.row(i) * row.rightCols(nup);
    }
  const ase::StateSpace<double> dv = vehicle(dP, b.spec, true);
  GustPlantMatrices dm;
  dm.A = dv.A;
  dm.B = dv.B;
  dm.Cv = dv.C;
  dm.Dv = dv.D;
  response_rows(u, dP, dv, dm.Cz, dm.Dz);
  const GustLoop dl = gust_loop_derivative(e.m, e.loop, dm, e.ncu);
  const Eigen::Index n = e.v.A.rows(), n1 = e.sys.states(), nz = dl.C.rows();
  dA1.setZero(n1, n1);
  dA1.topLeftCorner(n, n) = dl.A;
  dA1.topRightCorner(n, n1 - n) = dl.Bw * u.filter.C;
  dC1.setZero(e.sys.outputs(), n1);
  dC1.topLeftCorner(nz, n) = dl.C;
  dC1.topRightCorner(nz, n1 - n) = dl.CG * u.filter.C;
  if (u.loads) {
    // (7.22): the load rows depend on the design only through xi'' = A_1(xi' rows) x_1
    const double q = e.fc.dynamic_pressure(), V = e.fc.velocity, bb = e.fc.semichord;
    const Eigen::MatrixXd W = q * bb * bb / (V * V) * f.result.approximation.ALh(2) + b.structure.MLh;
    dC1.bottomRows(e.sys.outputs() - nz) = -W * dA1.middleRows(nh, nh);
  }
}

void plot_gust_psd(const GustEval& e, const GustSetup& u, const std::string& model, const std::string& path) {
  namespace svg = ase::io::svg;
  const double tau = u.params.tau();
  const double wmin = 0.1 * std::min(1.0 / tau, u.params.lowpass / 10.0), wmax = 10.0 * u.params.lowpass;
  const ase::gust::PsdCurve c = ase::gust::psd_curve(e.sys, wmin, wmax, 400);
  svg::Plot p;
  p.title = "Output PSDs: " + model + " gust, sigma_w = " + fmt(u.params.sigma) + ", L_g = " +
            fmt(u.params.scale_length) + ", V = " + fmt(u.params.velocity);
  p.x.label = "frequency omega (rad/s)";
  p.y.label = "PSD, two-sided (Eq. 7.12)";
  p.x.log = p.y.log = true;
  double ymax = 0;
  for (Eigen::Index i = 0; i < c.psd.rows() && i < 10; ++i) {
    svg::Series se;
    se.name = i < Eigen::Index(c.names.size()) ? c.names[size_t(i)] : "output " + std::to_string(i);
    if (e.resp.status == ase::Status::ok) se.name += " (RMS " + fmt(e.resp.rms(i)) + ")";
    for (Eigen::Index j = 0; j < c.omega.size(); ++j) {
      se.x.push_back(c.omega(j));
      se.y.push_back(c.psd(i, j));
      ymax = std::max(ymax, c.psd(i, j));
    }
    p.series.push_back(se);
  }
  // show ten decades below the highest peak: the low-pass tail goes down much further
  if (ymax > 0) {
    p.y.max = 3 * ymax;
    p.y.min = 1e-10 * ymax;
  }
  p.ref_lines.push_back({false, 1.0 / tau, "V / L_g"});
  p.ref_lines.push_back({false, u.params.lowpass, "low-pass"});
  svg::write(path, {p});
}

void run_gust(const Built& b, const Fit& f, const Options& opt, json& out, json& plots, int& worst) {
  const ase::io::ModelSpec& s = b.spec;
  const GustSetup u = gust_setup(b);
  const bool closed = s.gains.size() > 0;
  out = json::object();
  out["status"] = "ok";  // first key; set below
  out["velocity"] = s.gust->velocity;
  out["model"] = s.gust->model;
  out["filter"] = u.kind == ase::gust::FilterKind::dryden ? "dryden (Eq. 7.17, 3 states)"
                                                          : "von_karman_4 (Eq. 7.19, 5 states)";
  out["sigma"] = u.params.sigma;
  out["scale_length"] = u.params.scale_length;
  out["lowpass"] = u.params.lowpass;
  out["lowpass_source"] = s.gust->lowpass > 0 ? "model" : "default: 10 x highest natural frequency";
  out["loop"] = closed ? "closed" : "open";
  const GustEval e = gust_eval(b, f, b.structure, u);
  out["status"] = ase::to_string(e.status);
  if (!e.message.empty()) out["message"] = e.message;
  out["max_real_eigenvalue"] = num_or_null(e.resp.max_real_eigenvalue);
  if (e.status != ase::Status::ok) {
    out["lyapunov_residual"] = nullptr;
    out["outputs"] = json::array();
    flag(worst, exit_numerical, std::string("gust: status ") + ase::to_string(e.status) + (e.message.empty() ? "" : ": " + e.message));
    return;
  }
  out["lyapunov_residual"] = e.resp.residual;
  out["states"] = e.sys.states();
  json outs = json::array();
  for (Eigen::Index i = 0; i < e.resp.rms.size(); ++i) outs.push_back({{"name", u.names[size_t(i)]}, {"rms", e.resp.rms(i)}});
  out["outputs"] = outs;
  if (!s.design_variables.empty()) {
    const Eigen::Index nv = Eigen::Index(s.design_variables.size());
    std::vector<Eigen::MatrixXd> dA(static_cast<size_t>(nv)), dC(static_cast<size_t>(nv));
    for (Eigen::Index i = 0; i < nv; ++i)
      gust_system_derivative(b, f, u, e, s.design_variables[size_t(i)], dA[size_t(i)], dC[size_t(i)]);
    const ase::gust::GustSensitivity sg = ase::gust::sensitivity(e.resp, e.sys, dA, dC);
    json sens = json::array();
    for (Eigen::Index i = 0; i < nv; ++i) {
      const ase::io::DesignVariableSpec& d = s.design_variables[size_t(i)];
      json one = {{"design_variable", d.name}, {"method", "analytic (Eqs. 4.36, 7.29-7.30)"},
                  {"status", ase::to_string(sg.status)}};
      json an = json::array();
      for (Eigen::Index k = 0; k < sg.d_rms.rows(); ++k) an.push_back(num_or_null(sg.d_rms(k, i)));
      one["d_rms"] = an;
      // independent check: central differences over the whole pipeline (plant to RMS)
      const double h = d.step > 0 ? d.step : 1e-3 * std::max(1.0, std::abs(d.value));
      Eigen::VectorXd dv = Eigen::VectorXd::Zero(nv);
      dv(i) = h;
      const GustEval ep = gust_eval(b, f, perturbed(b, dv), u), em = gust_eval(b, f, perturbed(b, -dv), u);
      if (ep.status == ase::Status::ok && em.status == ase::Status::ok) {
        json cd = json::array();
        double worst_rel = 0.0;
        for (Eigen::Index k = 0; k < e.resp.rms.size(); ++k) {
          const double c = (ep.resp.rms(k) - em.resp.rms(k)) / (2 * h);
          cd.push_back(c);
          const double scale = std::max({std::abs(c), std::abs(sg.d_rms(k, i)), 1e-12 * e.resp.rms(k)});
          worst_rel = std::max(worst_rel, std::abs(c - sg.d_rms(k, i)) / scale);
        }
        one["check"] = {{"method", "central difference over the pipeline"}, {"step", h},
                        {"d_rms", cd}, {"max_relative_difference", worst_rel}};
      }
      if (sg.status != ase::Status::ok)
        flag(worst, exit_numerical, "gust.sensitivities[" + d.name + "]: status " + ase::to_string(sg.status));
      sens.push_back(one);
    }
    out["sensitivities"] = sens;
  }
  if (!opt.plots_dir.empty()) {
    const std::string p = opt.plots_dir + "/gust-psd.svg";
    plot_gust_psd(e, u, s.gust->model == "von_karman" ? "von Karman" : "Dryden", p);
    plots.push_back(p);
  }
}
#endif

/// Writes `text` to `path`, checking the open, every write and the close.
void write_text(const std::string& path, const std::string& text) {
  errno = 0;
  std::ofstream f(path, std::ios::binary);
  if (!f) throw ase::io::write_error("cannot open '" + path + "' for writing: " + std::strerror(errno));
  f << text;
  f.close();
  if (f.fail()) throw ase::io::write_error("writing '" + path + "' failed: " + std::strerror(errno ? errno : EIO));
}

/// The p-k sweep on the tabulated data (open loop).
ase::flutter::PkSweep pk_of(const Built& b, const Options& opt) {
  ase::flutter::SweepCase sc = sweep_case(b);
  sc.loop = ase::flutter::Loop::open;
  Progress bar(opt.progress, "p-k open loop");
  return ase::flutter::pk_sweep(b.structure, b.table, sc);
}

/// flutter.pk: the p-k crossings on the tabulated data (open loop), next to the
/// state-space first flutter onset (vss, wss; NaN: none).
json pk_json(const ase::flutter::PkSweep& pk, double vss, double wss, int& worst) {
  json out = {{"method", "p-k on the tabulated Q_hh(ik), cubic spline in k (flutter/pk.hpp)"},
              {"loop", "open"},
              {"status", ase::to_string(pk.status)}};
  if (!pk.message.empty()) out["message"] = pk.message;
  json cr = json::array();
  for (const ase::flutter::Crossing& c : pk.crossings)
    cr.push_back({{"velocity", c.speed()}, {"frequency", c.omega()}, {"mode", c.branch},
                  {"kind", ase::flutter::to_string(c.kind)}, {"onset", c.onset},
                  {"refined", c.refine_status == ase::Status::ok}});
  out["crossings"] = cr;
  const Eigen::Index j = pk.first(ase::flutter::CrossingKind::flutter);
  out["first_flutter_velocity"] = j < 0 ? json(nullptr) : json(pk.crossings[size_t(j)].speed());
  out["first_flutter_frequency"] = j < 0 ? json(nullptr) : json(pk.crossings[size_t(j)].omega());
  out["extrapolated"] = pk.extrapolated;
  if (j >= 0 && std::isfinite(vss)) {
    const double vp = pk.crossings[size_t(j)].speed(), wp = pk.crossings[size_t(j)].omega();
    out["comparison"] = {{"velocity_state_space", vss}, {"velocity_pk", vp}, {"relative_difference", (vss - vp) / vp},
                         {"frequency_state_space", wss}, {"frequency_pk", wp},
                         {"frequency_relative_difference", wp != 0 ? (wss - wp) / wp : 0.0}};
  } else {
    out["comparison"] = nullptr;
  }
  if (pk.status != ase::Status::ok && pk.status != ase::Status::no_crossing)
    flag(worst, exit_numerical, std::string("flutter.pk: status ") + ase::to_string(pk.status) +
                                    (pk.message.empty() ? "" : ": " + pk.message));
  return out;
}

/// Options of the validated flutter analysis from the model (flutter.validation, rfa).
ase::analysis::ValidatedFlutterOptions validation_options(const Built& b) {
  const ase::io::FlutterValidationSpec& v = b.spec.validation;
  ase::analysis::ValidatedFlutterOptions o;
  o.speed_tolerance = v.speed_tolerance;
  o.frequency_tolerance = v.frequency_tolerance;
  o.min_lags = v.min_lags;
  o.max_lags = v.max_lags;
  o.optimize_roots = v.optimize_roots;
  o.match_at_flutter = v.match_at_flutter;
  o.design_fraction = v.design_fraction;
  using W = ase::analysis::WeightingChoice;
  o.weighting = v.weighting == "uniform"         ? W::uniform
                : v.weighting == "normalization" ? W::normalization
                : v.weighting == "physical"      ? W::physical
                                                 : W::automatic;
  o.fit.max_iterations = b.spec.max_iterations;
  // the model's steady match (3.17) holds for every column (Q_hh ones also match at k_f)
  if (b.spec.steady_match) {
    ase::rfa::TermConstraint c;
    c.steady = true;
    o.fit.constraints.default_set = c;
  }
  return o;
}

/// flutter.validation: the state-space flutter onsets against p-k, the fit used, every attempt.
json validation_json(const ase::analysis::ValidatedFlutterResult& r, const ase::io::FlutterValidationSpec& v,
                     int& worst) {
  const ase::rfa::FitResult<double>& fr = r.fit;
  json roots = json::array();
  for (Eigen::Index i = 0; i < fr.lag_roots.size(); ++i) roots.push_back(fr.lag_roots(i));
  json j = {{"method", "state space checked against p-k on the same tabulated data, fit adapted "
                       "(analysis/validated_flutter.hpp)"},
            {"status", ase::to_string(r.status)},
            {"validated", r.validated},
            {"message", r.message},
            {"speed_tolerance", v.speed_tolerance},
            {"frequency_tolerance", v.frequency_tolerance},
            {"lag_range", {v.min_lags, v.max_lags}},
            {"first_flutter_velocity", r.first >= 0 ? json(r.flutter_speed) : json(nullptr)},
            {"first_flutter_frequency", r.first >= 0 ? json(r.flutter_frequency) : json(nullptr)},
            {"pk_first_flutter_velocity", r.pk_flutter_speed > 0 ? json(r.pk_flutter_speed) : json(nullptr)},
            {"pk_first_flutter_frequency", r.pk_flutter_speed > 0 ? json(r.pk_flutter_frequency) : json(nullptr)},
            {"pk_flutter_k", r.pk_flutter_k > 0 ? json(r.pk_flutter_k) : json(nullptr)},
            {"speed_difference", num_or_null(r.speed_difference)},
            {"frequency_difference", num_or_null(r.frequency_difference)}};
  const ase::analysis::FitAttempt* used = nullptr;
  for (const ase::analysis::FitAttempt& a : r.attempts)
    if (a.accepted) used = &a;
  j["fit"] = {{"method", "minimum_state"},
              {"status", ase::to_string(fr.status)},
              {"aero_states", fr.aero_states()},
              {"lag_roots", roots},
              {"fit_error", fr.relative_error},
              {"weighting", used ? ase::analysis::to_string(used->weighting) : "best attempt"},
              {"optimized_roots", used ? used->optimized_roots : false},
              {"matched_at_flutter_k", v.match_at_flutter && r.pk_flutter_k > 0},
              {"design_velocity", r.design_velocity > 0 ? json(r.design_velocity) : json(nullptr)}};
  json cmp = json::array();
  for (const ase::analysis::CrossingComparison& x : r.comparison) {
    json c = {{"velocity", x.state_space.speed()},
              {"frequency", x.state_space.omega()},
              {"kind", ase::flutter::to_string(x.state_space.kind)},
              {"onset", x.state_space.onset},
              {"branch", x.state_space.branch},
              {"matched", x.matched},
              {"spurious", x.spurious}};
    if (x.matched) {
      c["pk_velocity"] = x.pk_speed;
      c["pk_frequency"] = x.pk_frequency;
      c["speed_difference"] = x.speed_difference;
      c["frequency_difference"] = x.frequency_difference;
    }
    cmp.push_back(c);
  }
  j["crossings"] = cmp;
  json missed = json::array();
  for (Eigen::Index i : r.pk_missed) {
    const ase::flutter::Crossing& c = r.pk.crossings[size_t(i)];
    missed.push_back({{"velocity", c.speed()}, {"frequency", c.omega()}, {"kind", ase::flutter::to_string(c.kind)},
                      {"onset", c.onset}});
  }
  j["pk_without_state_space_counterpart"] = missed;
  json at = json::array();
  for (const ase::analysis::FitAttempt& a : r.attempts) {
    json x = {{"lags", a.lags},
              {"weighting", ase::analysis::to_string(a.weighting)},
              {"optimized_roots", a.optimized_roots},
              {"fit_status", ase::to_string(a.fit_status)},
              {"fit_error", a.fit_error},
              {"speed_difference", num_or_null(a.speed_difference)},
              {"frequency_difference", num_or_null(a.frequency_difference)},
              {"spurious_onsets", a.spurious},
              {"unstable_at_start", a.unstable_at_start},
              {"accepted", a.accepted}};
    if (!a.note.empty()) x["note"] = a.note;
    at.push_back(x);
  }
  j["attempts"] = at;
  if (r.status == ase::Status::not_converged || (r.status != ase::Status::ok && r.status != ase::Status::no_crossing))
    flag(worst, exit_numerical, std::string("flutter.validation: status ") + ase::to_string(r.status) + ": " + r.message);
  return j;
}

/// The flutter onset of `s` nearest to (V0, w0), relative distance in speed plus
/// frequency: the counterpart, in a slightly perturbed model, of the validated onset.
double nearest_onset_speed(const ase::flutter::FlutterSweep& s, double V0, double w0) {
  double best = std::numeric_limits<double>::quiet_NaN(), d = std::numeric_limits<double>::infinity();
  for (const ase::flutter::Crossing& c : s.crossings) {
    if (c.kind != ase::flutter::CrossingKind::flutter || !c.onset) continue;
    const double e = std::abs(c.speed() - V0) / V0 + (w0 > 0 ? std::abs(c.omega() - w0) / w0 : 0.0);
    if (e < d) {
      d = e;
      best = c.speed();
    }
  }
  return best;
}

/// flutter.open_loop / closed_loop: status, first flutter speed, instability from the first velocity.
/// `first`: the first flutter onset when it is not the sweep's first (a spurious one
/// below it, flutter.validation); NaN: none.
json loop_json(const ase::flutter::FlutterSweep& s, const char* name, int& worst,
               std::optional<double> first = std::nullopt) {
  const InitialInstability u = initial_instability(s);
  ase::Status st = s.status;
  std::string msg = s.message;
  if (u.unstable && (st == ase::Status::ok || st == ase::Status::no_crossing)) {
    st = ase::Status::unstable;
    const std::string range = "unstable from the first velocity " + ase::io::format_number(u.velocity) +
                              (u.to_end ? std::string(" to the end of the sweep")
                                        : " up to " + ase::io::format_number(u.until)) +
                              " (" + std::to_string(u.branches.size()) + " unstable branch" +
                              (u.branches.size() == 1 ? "" : "es") + ")";
    msg = range + (msg.empty() ? "" : "; " + msg);
  }
  json j = {{"status", ase::to_string(st)}, {"first_flutter_velocity", num_or_null(first ? *first : first_speed(s))},
            {"points", s.conditions.size()}};
  if (!msg.empty()) j["message"] = msg;
  if (u.unstable)
    j["unstable_at_first_velocity"] = {{"velocity", u.velocity},
                                       {"until", u.to_end ? json(nullptr) : json(u.until)},
                                       {"branches", branches_json(u)}};
  if (st != ase::Status::ok && st != ase::Status::no_crossing)
    flag(worst, exit_numerical, std::string("flutter.") + name + ": status " + ase::to_string(st) + (msg.empty() ? "" : ": " + msg));
  return j;
}

int run(const Options& opt) {
  ase::io::ModelSpec spec;
  {
    Progress bar(opt.progress, "reading model");
    spec = ase::io::read_model(opt.model_path, opt.limits);
  }
  for (const std::string& w : spec.warnings) std::fprintf(stderr, "ase: warning: %s\n", w.c_str());
  const std::string cmd = opt.command;
  if (cmd == "gust" && !spec.gust)
    throw ase::invalid_input("model: 'ase gust' needs a \"gust\" section in the model; found none");
  if (cmd == "margins" && spec.margins.empty())
    throw ase::invalid_input("model: 'ase margins' needs margin requests (\"margins\": [{\"gain\": [i, j], "
                             "\"velocity\": V}]) in the model; found none");
  Built b;
  {
    Progress bar(opt.progress, "building the structure and aerodynamics");
    b = build(spec);
  }
  auto wanted = [&](const char* a) {
    if (cmd != "run") return cmd == a;
    return spec.analyses.empty() || spec.analyses.count(a) > 0;
  };
  int worst = exit_ok;
  json results;
  results["format"] = "ase-results-1";
  results["ase_version"] = ase::version();
  results["model"] = spec.name.empty() ? opt.model_path : spec.name;
  results["command"] = cmd;
  results["sizes"] = {{"nh", b.table.nh}, {"nc", b.table.nc}, {"ng", b.table.ng}, {"nl", b.table.nl},
                      {"k", b.table.size()}};
  if (!spec.warnings.empty()) results["warnings"] = spec.warnings;
  json plots = json::array();
  if (!opt.plots_dir.empty()) {
    // no shell: the name is passed to the operating system as it is
    std::error_code ec;
    std::filesystem::create_directories(opt.plots_dir, ec);
    if (ec || !std::filesystem::is_directory(opt.plots_dir))
      throw ase::io::write_error("cannot create the plot directory '" + opt.plots_dir + "': " +
                                 (ec ? ec.message() : std::string("a file of that name exists")));
  }
  json rfa;
  Fit f;
  {
    Progress bar(opt.progress, "fitting the aerodynamics (" + spec.rfa_method + ")");
    f = run_fit(b, rfa, worst, bar);
  }
  results["rfa"] = rfa;
#if ASE_CLI_HAVE_RFA
  if (!opt.plots_dir.empty()) {
    const std::string p = opt.plots_dir + "/rfa-fit.svg";
    plot_rfa(b, f, p);
    plots.push_back(p);
  }
  // ---- flutter ----------------------------------------------------------------
  // Default (flutter.validation): the open-loop flutter answer is the state space of a
  // fit validated against p-k on the same tabulated data (analysis::validated_flutter);
  // the closed loop is swept with that fit. Validation off: both with the "rfa" fit.
  const bool validate = spec.validation.enabled;
  if (wanted("flutter") && (validate || f.result.status != ase::Status::not_finite)) {
    std::optional<ase::analysis::ValidatedFlutterResult> vr;
    Fit ff = f;  // the fit the flutter sweeps use
    SweepPair s;
    json fl;
    if (validate) {
      const ase::flutter::SweepCase sc = sweep_case(b);
      check_sweep_memory(long(ase::flutter::sweep_velocities(sc.velocities, sc.n_dev).size()),
                         2 * b.table.nh + spec.validation.max_lags, opt, "open-loop");
      Progress bar(opt.progress, "flutter: p-k and validated state space");
      vr = ase::analysis::validated_flutter(b.structure, b.table, sc, validation_options(b));
      bar.done(vr->validated ? "validated, " + std::to_string(vr->aero_states()) + " aerodynamic states"
                             : "not validated (" + std::string(ase::to_string(vr->status)) + ")");
      ff.available = true;
      ff.result = vr->fit;
      s = sweeps(b, ff, b.structure, opt, "", /*closed_only=*/true);
      s.open = vr->state_space;
    } else {
      s = sweeps(b, f, b.structure, opt, "");
    }
    json all = crossings_json(s.open, vr ? &vr->comparison : nullptr);
    if (s.has_closed)
      for (const json& c : crossings_json(s.closed)) all.push_back(c);
    fl["crossings"] = all;
    // the first flutter onset of the open loop: never a spurious one (validation)
    std::optional<double> vf_open;
    double wf_open = std::numeric_limits<double>::quiet_NaN();
    if (vr) {
      vf_open = vr->first >= 0 ? vr->flutter_speed : std::numeric_limits<double>::quiet_NaN();
      if (vr->first >= 0) wf_open = vr->flutter_frequency;
    } else {
      const Eigen::Index i = s.open.first(ase::flutter::CrossingKind::flutter);
      if (i >= 0) wf_open = s.open.crossings[size_t(i)].omega();
    }
    fl["open_loop"] = loop_json(s.open, "open_loop", worst, vf_open);
    if (s.has_closed) fl["closed_loop"] = loop_json(s.closed, "closed_loop", worst);
    if (vr) {
      fl["validation"] = validation_json(*vr, spec.validation, worst);
      fl["pk"] = pk_json(vr->pk, *vf_open, wf_open, worst);
    } else {
      fl["validation"] = {{"status", "off"}, {"validated", false},
                          {"message", "flutter.validation is off: the state-space answer is not checked against p-k"}};
      fl["pk"] = pk_json(pk_of(b, opt), first_speed(s.open), wf_open, worst);
    }
    if (b.reference_speed > 0) fl["reference_speed"] = b.reference_speed;
    if (spec.required_flutter_velocity > 0) {
      const ase::flutter::FlutterSweep& sw = s.has_closed ? s.closed : s.open;
      const double vf = s.has_closed || !vf_open ? first_speed(sw) : *vf_open;
      const InitialInstability u = initial_instability(sw);
      // unstable from the first velocity is a violated requirement, whatever the first onset
      const bool unstable_start = u.unstable && u.velocity <= spec.required_flutter_velocity;
      const bool met = !(vf <= spec.required_flutter_velocity) && !unstable_start;
      // an ill-posed closed loop was not swept: the requirement is undecided (null), not met
      const bool undecided = sw.status == ase::Status::ill_posed;
      fl["requirement"] = {{"required_velocity", spec.required_flutter_velocity},
                           {"loop", s.has_closed ? "closed" : "open"},
                           {"met", undecided ? json(nullptr) : json(met)}};
      if (undecided) fl["requirement"]["message"] = "not decided: the closed loop is ill posed";
      if (unstable_start)
        fl["requirement"]["unstable_velocity_range"] = {u.velocity, u.to_end ? json(nullptr) : json(u.until)};
      if (!met && !undecided)
        flag(worst, exit_requirement,
             std::string("flutter.requirement: not met (") + (s.has_closed ? "closed" : "open") + " loop): " +
                 (unstable_start ? "unstable from the first velocity " + ase::io::format_number(u.velocity)
                                 : "flutter onset at " + ase::io::format_number(vf)) +
                 ", required " + ase::io::format_number(spec.required_flutter_velocity));
    }
    // sensitivities of the first flutter speed to the design variables: central
    // differences over the sweeps with the fit held fixed (with validation: the onset of
    // the perturbed model nearest to the validated one, so a spurious onset is never used)
    if (!spec.design_variables.empty()) {
      json sens = json::array();
      const Eigen::Index nv = Eigen::Index(spec.design_variables.size());
      double wf_closed = std::numeric_limits<double>::quiet_NaN();
      if (s.has_closed) {
        const Eigen::Index i = s.closed.first(ase::flutter::CrossingKind::flutter);
        if (i >= 0) wf_closed = s.closed.crossings[size_t(i)].omega();
      }
      auto onset = [&](const ase::flutter::FlutterSweep& sw, const ase::flutter::FlutterSweep& nominal, double w0) {
        const double v0 = &nominal == &s.open && vf_open ? *vf_open : first_speed(nominal);
        if (!std::isfinite(v0)) return std::numeric_limits<double>::quiet_NaN();
        return vr ? nearest_onset_speed(sw, v0, w0) : first_speed(sw);
      };
      for (Eigen::Index i = 0; i < nv; ++i) {
        const ase::io::DesignVariableSpec& d = spec.design_variables[size_t(i)];
        const double h = d.step > 0 ? d.step : 1e-3 * std::max(1.0, std::abs(d.value));
        Eigen::VectorXd e = Eigen::VectorXd::Zero(nv);
        e(i) = h;
        const SweepPair p = sweeps(b, ff, perturbed(b, e), opt, " +" + d.name);
        const SweepPair m = sweeps(b, ff, perturbed(b, -e), opt, " -" + d.name);
        json one = {{"design_variable", d.name}, {"value", d.value}, {"step", h}, {"method", "central difference"}};
        one["d_open_loop_flutter_velocity"] =
            num_or_null((onset(p.open, s.open, wf_open) - onset(m.open, s.open, wf_open)) / (2 * h));
        if (s.has_closed)
          one["d_closed_loop_flutter_velocity"] =
              num_or_null((onset(p.closed, s.closed, wf_closed) - onset(m.closed, s.closed, wf_closed)) / (2 * h));
        sens.push_back(one);
      }
      fl["sensitivities"] = sens;
    }
    results["flutter"] = fl;
    if (!opt.plots_dir.empty()) {
      std::string p = opt.plots_dir + "/vg-open-loop.svg";
      plot_vg(s.open, p, "open loop", b.reference_speed);
      plots.push_back(p);
      if (s.has_closed && s.closed.status != ase::Status::ill_posed) {  // not swept: nothing to plot
        p = opt.plots_dir + "/vg-closed-loop.svg";
        plot_vg(s.closed, p, "closed loop", b.reference_speed);
        plots.push_back(p);
      }
    }
  }
  // ---- margins ----------------------------------------------------------------
  if (wanted("margins") && !spec.margins.empty()) {
    json ms = json::array();
#if ASE_CLI_HAVE_MARGINS
    Progress bar(opt.progress, "margins", long(spec.margins.size()));
    int idx = 0;
    for (const ase::io::MarginRequest& r : spec.margins) {
      const ase::StateSpace<double> v = vehicle_at(b.structure, f, condition(b, r.velocity), spec);
      const Eigen::Index nc = Eigen::Index(spec.actuators.size());
      ase::StateSpace<double> vu;
      vu.A = v.A;
      vu.B = v.B.leftCols(nc);
      vu.C = v.C;
      vu.D = v.D.leftCols(nc);
      if (r.mimo) {
        // singular-value margins (6.36)-(6.37): every loop perturbed at once, at the plant
        // input (L = G_v P_v) and output (L = P_v G_v); guaranteed, hence conservative
        const ase::margins::MimoMargins mm = ase::margins::mimo_margins(vu, spec.gains);
        auto sigma_json = [](const ase::margins::SigmaMinimum& x) {
          json o = {{"sigma_min", num_or_null(x.sigma)}, {"omega", num_or_null(x.omega)}};
          if (std::isinf(x.omega)) o["at_infinity"] = true;
          if (x.status != ase::Status::ok) o["status"] = ase::to_string(x.status);
          return o;
        };
        auto guaranteed_json = [](const ase::margins::GuaranteedMargins& g) {
          return json{{"gain_margin_db", {{"upper", num_or_null(g.gm_upper_db)}, {"lower", num_or_null(g.gm_lower_db)}}},
                      {"phase_margin_deg", num_or_null(g.pm_deg)}};
        };
        auto point_json = [&](const ase::margins::MimoPointMargins& p) {
          return json{{"return_difference", sigma_json(p.return_difference)},
                      {"inverse_return_difference", sigma_json(p.inverse_return_difference)},
                      {"guaranteed", guaranteed_json(p.combined)},
                      {"guaranteed_from_return_difference", guaranteed_json(p.from_return_difference)},
                      {"guaranteed_from_inverse_return_difference", guaranteed_json(p.from_inverse_return_difference)}};
        };
        json one = {{"type", "mimo"}, {"velocity", r.velocity}, {"status", ase::to_string(mm.status)},
                    {"method", "singular values of I - L and I - L^-1 (Eqs. 6.36-6.37, margins/mimo.hpp)"},
                    {"closed_loop_abscissa", mm.closed_loop_abscissa}};
        if (mm.status == ase::Status::ok) {
          one["input"] = point_json(mm.input);
          one["output"] = point_json(mm.output);
        }
        if (!mm.message.empty()) one["message"] = mm.message;
        if (mm.status != ase::Status::ok)
          flag(worst, exit_numerical, "margins[" + std::to_string(idx) + "]: status " + ase::to_string(mm.status) +
                                          (mm.message.empty() ? "" : ": " + mm.message));
        ms.push_back(one);
        ++idx;
        bar.tick();
        continue;
      }
      const ase::margins::SisoMargins<double> m = ase::margins::siso_margins(vu, spec.gains, r.i, r.j);
      json cr = json::array();
      // a phase crossover is a gain margin only where T > 0 (positive feedback, critical
      // point +1, Eq. 6.10); where T < 0 no real gain factor reaches +1, so no dB value
      for (const auto& pc : m.phase_crossovers) {
        json one = {{"type", "phase"}, {"omega", num_or_null(pc.omega)}, {"value", pc.value},
                    {"margin", pc.positive()},
                    {"gain_margin_db", pc.positive() ? num_or_null(pc.gain_margin_db) : json(nullptr)}};
        if (pc.at_zero) one["at_zero"] = true;
        if (pc.at_infinity) one["at_infinity"] = true;
        if (pc.status != ase::Status::ok) one["status"] = ase::to_string(pc.status);
        cr.push_back(one);
      }
      for (const auto& gc : m.gain_crossovers) {
        json one = {{"type", "gain"}, {"omega", num_or_null(gc.omega)}, {"phase_deg", num_or_null(gc.phase_deg)}};
        if (gc.at_zero) one["at_zero"] = true;
        if (gc.at_infinity) one["at_infinity"] = true;
        if (gc.status != ase::Status::ok) one["status"] = ase::to_string(gc.status);
        cr.push_back(one);
      }
      json one = {{"type", "siso"},
                  {"gain", {r.i, r.j}},
                  {"velocity", r.velocity},
                  {"status", ase::to_string(m.status)},
                  {"gain_margin_db", {{"upper", num_or_null(m.gm_upper_db)}, {"lower", num_or_null(m.gm_lower_db)},
                                      {"upper_crossing", m.gm_upper_index < 0 ? json(nullptr) : json(m.gm_upper_index)},
                                      {"lower_crossing", m.gm_lower_index < 0 ? json(nullptr) : json(m.gm_lower_index)}}},
                  {"phase_margin_deg", {{"upper", num_or_null(m.pm_upper_deg)}, {"lower", num_or_null(m.pm_lower_deg)}}},
                  {"closed_loop_abscissa", m.closed_loop_abscissa},
                  {"crossings", cr}};
      if (!m.message.empty()) one["message"] = m.message;
      if (m.status != ase::Status::ok)
        flag(worst, exit_numerical, "margins[" + std::to_string(idx) + "]: status " + ase::to_string(m.status) +
                                        (m.message.empty() ? "" : ": " + m.message));
      ms.push_back(one);
      if (!opt.plots_dir.empty() && m.status == ase::Status::ok) {
        const ase::margins::OpenLoop<double> ol = ase::margins::open_loop(vu, spec.gains, r.i, r.j);
        const ase::margins::SisoResponse resp(ol.A, ol.b, ol.c, double(ol.d));
        const ase::margins::NyquistData nd = ase::margins::nyquist(resp, ase::margins::log_grid(1e-3, 1e3, 3000));
        namespace svg = ase::io::svg;
        svg::Plot p;
        p.title = "Nyquist plot, loop opened at gain (" + std::to_string(r.i) + "," + std::to_string(r.j) +
                  "), V = " + fmt(r.velocity);
        p.x.label = "Re T(i omega)";
        p.y.label = "Im T(i omega)";
        p.equal_aspect = true;
        svg::Series pos, neg, crit;
        pos.name = "omega > 0";
        neg.name = "omega < 0";
        neg.dashed = true;
        for (Eigen::Index k = 0; k < nd.omega.size(); ++k) {
          pos.x.push_back(nd.re(k));
          pos.y.push_back(nd.im(k));
          neg.x.push_back(nd.re(k));
          neg.y.push_back(-nd.im(k));
        }
        crit.name = "critical point +1 (positive feedback)";
        crit.x = {1.0};
        crit.y = {0.0};
        crit.line = false;
        crit.markers = true;
        crit.color = "#000000";
        p.series = {pos, neg, crit};
        p.ref_lines = {{true, 0.0, ""}, {false, 0.0, ""}};
        const std::string path = opt.plots_dir + "/nyquist-" + std::to_string(idx) + ".svg";
        svg::write(path, {p});
        plots.push_back(path);
      }
      ++idx;
      bar.tick();
    }
    bar.done();
#else
    ms.push_back({{"status", "not available in this build (ase/margins/siso.hpp missing)"}});
    flag(worst, exit_numerical, "margins: not available in this build");
#endif
    results["margins"] = ms;
  }
  // ---- gust -------------------------------------------------------------------
  if (wanted("gust") && spec.gust && f.result.status != ase::Status::not_finite) {
    json g;
    Progress bar(opt.progress, "gust response");
    run_gust(b, f, opt, g, plots, worst);
    results["gust"] = g;
  }
  // ---- state-space export -------------------------------------------------------
  if (!opt.export_ss_path.empty()) {
    double V = opt.export_velocity;
    if (!(V > 0) && cmd == "gust" && spec.gust) V = spec.gust->velocity;
    if (!(V > 0)) V = !spec.margins.empty() ? spec.margins[0].velocity : spec.gust ? spec.gust->velocity : spec.velocities(0);
    const ase::FlightCondition fc = condition(b, V);
    const ase::StateSpace<double> v = vehicle_at(b.structure, f, fc, spec);
    // outputs: the rows the gains read, then the section loads (7.22) the gust results report
    Eigen::MatrixXd CL, DL;
    std::vector<std::string> names = v.output_names;
    vehicle_load_rows(b, f, fc, v, CL, DL, names);
    Eigen::MatrixXd C(v.C.rows() + CL.rows(), v.A.rows()), D(v.C.rows() + CL.rows(), v.B.cols());
    C << v.C, CL;
    D << v.D, DL;
    json ss = {{"format", "ase-state-space-1"}, {"velocity", V}, {"density", spec.density},
               {"semichord", b.table.semichord}, {"A", matrix_json(v.A)}, {"B", matrix_json(v.B)},
               {"C", matrix_json(C)}, {"D", matrix_json(D)}, {"state_names", v.state_names},
               {"input_names", v.input_names}, {"output_names", names},
               {"feedback_outputs", v.C.rows()}, {"load_outputs", CL.rows()}};
    write_json(opt.export_ss_path, ss);
    results["state_space"] = {{"file", opt.export_ss_path}, {"velocity", V}, {"states", v.A.rows()},
                              {"outputs", C.rows()}, {"load_outputs", CL.rows()}};
  }
#endif
  results["plots"] = plots;
  results["exit_code"] = worst;
  if (!reasons().empty()) results["exit_reasons"] = reasons();
  current_phase() = "writing the results";
  if (opt.results_path.empty()) {
    errno = 0;
    std::cout << results.dump(2) << "\n";
    std::cout.flush();
    // a full or closed standard output shows only when the buffer is flushed
    if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout))
      throw ase::io::write_error(std::string("writing the results to standard output failed: ") +
                                 std::strerror(errno ? errno : EIO));
  } else {
    write_json(opt.results_path, results);
  }
  for (const std::string& r : reasons()) std::fprintf(stderr, "ase: %s\n", r.c_str());
  if (opt.progress && !opt.plots_dir.empty())
    std::fprintf(stderr, "plots written to %s/\n", opt.plots_dir.c_str());
  return worst;
}

}  // namespace
}  // namespace ase_cli

int main(int argc, char** argv) {
  using namespace ase_cli;
  Options opt;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(usage_text, stderr);
    return exit_usage;
  }
  const std::set<std::string> commands = {"run", "fit", "flutter", "margins", "gust"};
  size_t i = 0;
  // standard output is checked after every use: a full disk or a closed pipe is exit 5
  const auto flushed = [](int rc) {
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      std::fprintf(stderr, "ase: writing to standard output failed: %s\n", std::strerror(errno ? errno : EIO));
      return int(exit_io);
    }
    return rc;
  };
  if (args[0] == "-h" || args[0] == "--help") {
    std::fputs(usage_text, stdout);
    return flushed(exit_ok);
  }
  if (args[0] == "--version") {
    std::printf("ase %s\n", ase::version());
    return flushed(exit_ok);
  }
  if (!commands.count(args[0])) {
    std::fprintf(stderr, "ase: unknown command '%s'\n%s", args[0].c_str(), usage_text);
    return exit_usage;
  }
  opt.command = args[i++];
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "ase: option %s needs %s\n", a.c_str(), what);
        std::exit(exit_usage);
      }
      return args[++i];
    };
    if (a == "-o" || a == "--output") opt.results_path = value("a file name");
    else if (a == "--plots") opt.plots_dir = value("a directory");
    else if (a == "--export-state-space") opt.export_ss_path = value("a file name");
    else if (a == "--velocity") {
      const std::string v = value("a velocity");
      char* end = nullptr;
      opt.export_velocity = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(opt.export_velocity > 0)) {
        std::fprintf(stderr, "ase: --velocity expects a positive number, found '%s'\n", v.c_str());
        return exit_usage;
      }
    } else if (a == "--max-sweep-memory") {
      const std::string v = value("a size in GiB");
      char* end = nullptr;
      opt.max_sweep_gib = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(opt.max_sweep_gib > 0) || !(opt.max_sweep_gib < 1e6)) {
        std::fprintf(stderr, "ase: --max-sweep-memory expects a positive number of GiB, found '%s'\n", v.c_str());
        return exit_usage;
      }
    } else if (a == "--max-sweep-points" || a == "--max-file-mib") {
      const std::string v = value("a positive integer");
      char* end = nullptr;
      const long long n = std::strtoll(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || n < 1 || n > (1LL << 40)) {
        std::fprintf(stderr, "ase: %s expects a positive integer, found '%s'\n", a.c_str(), v.c_str());
        return exit_usage;
      }
      if (a == "--max-sweep-points") {
        opt.limits.max_sweep_points = Eigen::Index(n);
      } else {
        opt.limits.max_file_bytes = std::uintmax_t(n) << 20;
        opt.limits.op4.max_file_bytes = std::uintmax_t(n) << 20;
      }
    } else if (a == "--quiet") opt.progress = false;
    else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "ase: unknown option '%s'\n%s", a.c_str(), usage_text);
      return exit_usage;
    } else if (opt.model_path.empty()) opt.model_path = a;
    else {
      std::fprintf(stderr, "ase: unexpected argument '%s'\n", a.c_str());
      return exit_usage;
    }
  }
  if (opt.model_path.empty()) {
    std::fprintf(stderr, "ase: missing MODEL.json\n%s", usage_text);
    return exit_usage;
  }
  if (opt.export_velocity > 0 && opt.export_ss_path.empty()) {
    std::fprintf(stderr, "ase: --velocity sets the velocity of --export-state-space, which is missing\n");
    return exit_usage;
  }
  // a progress line may be open on stderr: messages start on a line of their own
  const char* nl = opt.progress ? "\n" : "";
  try {
    return run(opt);
  } catch (const ase::invalid_input& e) {
    std::fprintf(stderr, "%sase: invalid input: %s\n", nl, e.what());
    return exit_invalid_input;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%sase: out of memory while %s (the model is too large for this machine; "
                 "docs/model-format.md, \"Limits\")\n", nl, current_phase().c_str());
    return exit_invalid_input;
  } catch (const std::runtime_error& e) {  // ase::io::write_error and other environment failures
    std::fprintf(stderr, "%sase: %s\n", nl, e.what());
    return exit_io;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%sase: internal error: %s\n", nl, e.what());
    return exit_internal;
  }
}
