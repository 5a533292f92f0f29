// The `ase` command-line program: runs the analyses a JSON model file asks for and
// writes a results JSON (docs/results-format.md) and SVG plots. A shell around the
// library: ase::io reads the model, ase::analysis::analyze computes everything
// (analysis/pipeline.hpp), ase::io::results_document writes the results
// (io/results_json.hpp); here are the command line, progress, plots, files and
// exit codes.
//
//   ase run MODEL.json -o RESULTS.json [--plots DIR] [--export-state-space FILE.json]
//   ase fit | flutter | margins | gust MODEL.json ...
#include <ase/analysis/pipeline.hpp>
#include <ase/io/results_json.hpp>
#include <ase/core/config.hpp>
#include <ase/flutter/boundary.hpp>
#include <ase/io/file.hpp>
#include <ase/io/model.hpp>
#include <ase/io/svg.hpp>
#include <ase/linalg/lapack.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <new>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#if ASE_CLI_OPTIMIZE
#include "optimize.hpp"
#endif

namespace ase_cli {

using json = nlohmann::ordered_json;

/// Exit codes a script can rely on (docs/results-format.md).
enum Exit : int {
  exit_ok = 0,            ///< every requested analysis ran with status ok
  exit_internal = 1,      ///< unexpected internal error (a bug: please report)
  exit_usage = 2,         ///< bad command line
  exit_invalid_input = 3, ///< the model or a file it references is invalid (message names the JSON path)
  exit_numerical = 4,     ///< an analysis returned a non-ok numerical status (results still written)
  exit_io = 5,            ///< an output file, a plot or standard output could not be written
  exit_requirement = 6    ///< flutter requirement violated (flutter onset below flutter.required_velocity,
                          ///< or unstable from the first velocity) or not verified (the sweep does not
                          ///< cover the required velocity)
};

/// A string from a model file or the command line, safe to print (io/file.hpp printable).
inline std::string shown(const std::string& s) { return ase::io::printable(s); }

/// Memory a flutter sweep may hold (the roots and eigenvectors of every point,
/// 16 n^2 bytes per point for n states); raised with --max-sweep-memory.
inline constexpr double default_max_sweep_gib = 2.0;

/// What the program is doing, for "out of memory while ..." (set by each Progress).
inline std::string& current_phase() {
  static std::string phase = "starting";
  return phase;
}

/// Progress of one phase on stderr (unless --quiet).
///
/// On a terminal: a bar (or a counter when the total is unknown) redrawn at most
/// ten times a second, kept with its time when the phase took a second or more,
/// erased otherwise. Not on a terminal (a log): one line per phase, begun when the
/// phase starts ("ase: reading model ...") and completed with its step count and
/// time when it ends, so a log shows what is running.
class Progress {
 public:
  using clock = std::chrono::steady_clock;
  Progress(bool on, std::string label, long total = 0)
      : on_(on), tty_(on && isatty(2)), label_(std::move(label)), total_(total), start_(clock::now()) {
    current_phase() = label_;
    if (!on_) return;
    if (tty_) {
      draw();
    } else {
      std::fprintf(stderr, "ase: %s ...", shown(label_).c_str());
      std::fflush(stderr);
    }
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress() {
    try {
      done();
    } catch (...) {  // out of memory while unwinding: the line stays unfinished
    }
  }
  /// One step; a non-empty `note` (e.g. a fit attempt of the validation) is shown on the
  /// line on a terminal, and printed as a line of its own off one.
  void tick(const std::string& note = "") {
    ++n_;
    if (!note.empty()) {
      note_ = note;
      if (on_ && !tty_) {
        noted_ = true;
        std::fprintf(stderr, "\nase:   %s", shown(note).c_str());
        std::fflush(stderr);
      }
    }
    if (!tty_) return;
    const clock::time_point now = clock::now();
    if (!note.empty() || now - last_ >= std::chrono::milliseconds(100)) draw();
  }
  /// Ends the phase; `summary` replaces the step count in the final line.
  void done(const std::string& summary = "") {
    if (finished_) return;
    finished_ = true;
    if (!on_) return;
    const double s = seconds();
    const std::string what = !summary.empty() ? summary
                             : n_ > 0         ? std::to_string(n_) + (total_ > 0 && n_ > total_ ? " evaluations" : " steps")
                                              : std::string("done");
    if (tty_) {
      if (s < 1.0) {
        std::fprintf(stderr, "\r\033[K");  // a phase shorter than a second leaves no line
      } else {
        draw();
        std::fprintf(stderr, "  %.1f s\n", s);
      }
    } else if (noted_) {  // notes were printed below the phase: name it again
      std::fprintf(stderr, "\nase: %s: %s, %.1f s\n", shown(label_).c_str(), shown(what).c_str(), s);
    } else {
      std::fprintf(stderr, " %s, %.1f s\n", shown(what).c_str(), s);
    }
    std::fflush(stderr);
  }

 private:
  bool on_, tty_;
  std::string label_;
  long total_, n_ = 0;
  clock::time_point start_, last_;
  bool finished_ = false;
  double seconds() const { return std::chrono::duration<double>(clock::now() - start_).count(); }
  void draw() {
    last_ = clock::now();
    if (total_ > 0) {
      const int width = 30;
      const long shown = std::min(n_, total_);
      const int filled = int(width * shown / total_);
      // evaluations beyond the sweep points are the crossing refinements
      std::fprintf(stderr, "\r%-28s [%s%s] %ld/%ld%s", ase_cli::shown(label_).c_str(), std::string(size_t(filled), '#').c_str(),
                   std::string(size_t(width - filled), ' ').c_str(), shown, total_,
                   n_ > total_ ? (" + " + std::to_string(n_ - total_) + " refinement").c_str() : "");
    } else {
      std::fprintf(stderr, "\r%-28s %ld  %.0f s", shown(label_).c_str(), n_, seconds());
    }
    if (!note_.empty()) std::fprintf(stderr, "  %.70s\033[K", shown(note_).c_str());
    std::fflush(stderr);
  }
  std::string note_;
  bool noted_ = false;
};

/// --threads default: the hardware threads, at least 1.
inline int default_threads() { return int(std::max(1u, std::thread::hardware_concurrency())); }

struct Options {
  std::string command = "run";
  std::string model_path;
  std::string results_path;      // empty: stdout
  std::string plots_dir;         // empty: no plots
  std::string export_ss_path;    // empty: no export
  double export_velocity = 0.0;  // 0: default
  bool progress = true;
  double max_sweep_gib = default_max_sweep_gib;
  ase::io::ModelLimits limits;  // --max-file-mib, --max-sweep-points
  int threads = default_threads();  // --threads: flutter sweeps (results do not depend on it)
};

namespace {

const char* usage_text =
    "usage: ase <command> MODEL.json [options]\n"
    "commands:\n"
    "  run       every analysis the model asks for (fit, flutter, margins, gust)\n"
    "  fit       rational approximation of the tabulated aerodynamics only\n"
    "  flutter   fit + open-loop (and closed-loop, with gains) flutter sweep\n"
    "  margins   fit + SISO gain/phase margins of the requested loops\n"
    "  gust      fit + continuous-gust RMS responses\n"
    "  optimize  the design loop of the model's \"design\" section (ase optimize --help)\n"
    "options:\n"
    "  -o, --output FILE            results JSON (default: standard output)\n"
    "  --plots DIR                  write SVG plots and the root loci as CSV (roots-*.csv) into DIR\n"
    "  --export-state-space FILE    write the vehicle A, B, C, D with names (JSON)\n"
    "  --velocity V                 velocity of the exported state space (with --export-state-space)\n"
    "  --max-sweep-memory GIB       memory a flutter sweep may hold (default 2)\n"
    "  --threads N                  threads of the flutter sweeps (default: the hardware threads)\n"
    "  --max-sweep-points N         sweep points allowed, (velocities - 1) n_dev + 1 (default 100000)\n"
    "  --max-file-mib N             largest model (default 256) and OUTPUT4 file (default 2048) read\n"
    "  --quiet                      no progress on standard error\n"
    "  -h, --help                   this text;  --version  the library version\n"
    "exit codes: 0 ok, 1 internal error, 2 usage, 3 invalid input (or out of memory),\n"
    "            4 numerical status not ok, 5 output not writable,\n"
    "            6 flutter requirement violated or not verified by the sweep\n";

/// The library's progress events as the program's Progress lines (one stage at a time).
class ProgressBridge {
 public:
  explicit ProgressBridge(bool on) : on_(on) {}
  void operator()(const ase::analysis::ProgressEvent& e) {
    using K = ase::analysis::ProgressEvent::Kind;
    if (e.kind == K::begin) {
      bar_ = std::make_unique<Progress>(on_, e.stage, e.total);
    } else if (e.kind == K::step) {
      if (bar_) bar_->tick(e.message);
    } else if (bar_) {
      bar_->done(e.message);
      bar_.reset();
    }
  }

 private:
  bool on_;
  std::unique_ptr<Progress> bar_;
};

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

/// Writes `text` to `path` whole or not at all (io/file.hpp write_file).
void write_text(const std::string& path, const std::string& text) { ase::io::write_file("ase", path, text); }

void plot_vg(const ase::flutter::FlutterSweep& s, const std::string& path, const std::string& what, double vref,
             const ase::flutter::PkSweep* pk, const std::vector<ase::analysis::CrossingComparison>* cmp) {
  namespace svg = ase::io::svg;
  svg::Plot g, f;
  g.title = "V-g and V-f diagrams, " + what + (pk ? " (lines: state space; circles: p-k)" : "");
  const std::string vl = vref > 0 ? "velocity U/(b omega_alpha)" : "velocity";
  g.x.label = f.x.label = vl;
  g.y.label = "damping Re(lambda)/|Im(lambda)|";
  f.y.label = vref > 0 ? "frequency Im(lambda)/omega_alpha" : "frequency Im(lambda) (rad/s)";
  const double vs = vref > 0 ? vref : 1.0;
  const double ws = vref > 0 && !s.conditions.empty() ? vref / s.conditions[0].semichord : 1.0;
  // every oscillatory branch (one of each conjugate pair); the damping axis spans the data
  // up to |g| = 2, and a branch beyond it is drawn at the edge and named "off scale"
  const double g_lo = -2.0, g_hi = 2.0;
  double gmin = 0, gmax = 0;
  std::vector<svg::Series> gs, fs;
  for (Eigen::Index r = 0; r < s.roots.rows(); ++r) {
    bool oscillatory = false;
    for (Eigen::Index k = 0; k < s.roots.cols(); ++k) oscillatory = oscillatory || s.roots(r, k).imag() > 1e-9;
    if (!oscillatory) continue;
    svg::Series a, c;
    a.name = c.name = "branch " + std::to_string(r);
    bool off = false;
    for (Eigen::Index k = 0; k < s.roots.cols(); ++k) {
      const double V = s.conditions[size_t(k)].velocity / vs;
      const bool up = s.roots(r, k).imag() > 1e-9;
      a.x.push_back(V);
      c.x.push_back(V);
      double d = up ? s.damping(r, k) : std::numeric_limits<double>::quiet_NaN();
      if (std::isfinite(d) && (d < g_lo || d > g_hi)) {
        off = true;
        d = std::clamp(d, g_lo, g_hi);
      }
      a.y.push_back(std::isfinite(d) ? d : std::numeric_limits<double>::quiet_NaN());
      c.y.push_back(up ? s.roots(r, k).imag() / ws : std::numeric_limits<double>::quiet_NaN());
      if (std::isfinite(d)) { gmin = std::min(gmin, d); gmax = std::max(gmax, d); }
    }
    if (off) a.name += " (off scale, clipped)";
    gs.push_back(a);
    fs.push_back(c);
  }
  const size_t legend_max = 12;  // more branches than this: unnamed in the legend
  for (size_t i = 0; i < gs.size(); ++i) {
    if (gs.size() > legend_max && gs[i].name.find("off scale") == std::string::npos) gs[i].name.clear();
    if (fs.size() > legend_max) fs[i].name.clear();
    g.series.push_back(gs[i]);
    f.series.push_back(fs[i]);
  }
  if (pk) {  // the p-k roots of every mode, as markers
    svg::Series pg, pf;
    pg.name = pf.name = "p-k roots";
    pg.line = pf.line = false;
    pg.markers = pf.markers = true;
    pg.color = pf.color = "#000000";
    for (Eigen::Index j = 0; j < pk->roots.rows(); ++j)
      for (Eigen::Index k = 0; k < pk->roots.cols(); ++k) {
        const std::complex<double> l = pk->roots(j, k);
        if (!(l.imag() > 0)) continue;
        const double V = pk->conditions[size_t(k)].velocity / vs;
        pg.x.push_back(V);
        pg.y.push_back(std::clamp(pk->damping(j, k), g_lo, g_hi));
        pf.x.push_back(V);
        pf.y.push_back(l.imag() / ws);
      }
    g.series.push_back(pg);
    f.series.push_back(pf);
  }
  g.y.min = std::max(gmin, g_lo);
  g.y.max = std::min(std::max(gmax, 0.05), g_hi);
  g.ref_lines.push_back({true, 0.0, "neutral stability"});
  for (size_t i = 0; i < s.crossings.size(); ++i) {
    const ase::flutter::Crossing& c = s.crossings[i];
    if (!c.onset) continue;
    const bool spurious = cmp && i < cmp->size() && (*cmp)[i].spurious;
    g.ref_lines.push_back({false, c.speed() / vs,
                           std::string(spurious ? "spurious " : "") + ase::flutter::to_string(c.kind)});
  }
  svg::write(path, {g, f});
}

/// Root loci as CSV for spreadsheets: one row per root and sweep point.
void write_root_loci_csv(const ase::analysis::AnalysisResult& r, const std::string& dir, std::vector<std::string>& files) {
  if (!r.flutter) return;
  auto number = [](double x) {
    char b[40];
    std::snprintf(b, sizeof b, "%.10g", x);
    return std::string(b);
  };
  auto loop_csv = [&](const ase::flutter::FlutterSweep& s, const std::string& name) {
    std::string t = "velocity,branch,real,imag,damping,frequency_rad_s\n";
    for (Eigen::Index k = 0; k < s.roots.cols(); ++k)
      for (Eigen::Index i = 0; i < s.roots.rows(); ++i) {
        const std::complex<double> l = s.roots(i, k);
        t += number(s.conditions[size_t(k)].velocity) + "," + std::to_string(i) + "," + number(l.real()) + "," +
             number(l.imag()) + "," + (std::isfinite(s.damping(i, k)) ? number(s.damping(i, k)) : std::string()) + "," +
             number(std::abs(l.imag())) + "\n";
      }
    const std::string p = dir + "/" + name;
    write_text(p, t);
    files.push_back(p);
  };
  loop_csv(r.flutter->open_loop.sweep, "roots-open-loop.csv");
  if (r.flutter->closed_loop && r.flutter->closed_loop->sweep.status != ase::Status::ill_posed)
    loop_csv(r.flutter->closed_loop->sweep, "roots-closed-loop.csv");
  const ase::flutter::PkSweep& pk = r.flutter->pk.sweep;
  // NASTRAN's FLUTTER SUMMARY columns: k, V, g = 2 Re / |Im|, f (Hz), the root; a second
  // row (second = 1) for the second real root of a mode's pair split on the real axis; the
  // p-k root on the fit's Q~(ik) and its errors where the root was judged by it (by_fit = 1)
  std::string t =
      "mode,velocity,k,g,frequency_hz,real,imag,state_space_real,state_space_imag,error,tolerance,rule,within,second,"
      "pk_fit_real,pk_fit_imag,fit_error,pk_error,by_fit\n";
  const size_t cells = size_t(pk.roots.rows() * pk.roots.cols());
  std::vector<const ase::analysis::RootMatch*> match(2 * cells, nullptr);
  if (r.flutter->validation)
    for (const ase::analysis::RootMatch& m : r.flutter->validation->roots.matches)
      match[(m.second ? cells : 0) + size_t(m.point * pk.roots.rows() + m.mode)] = &m;
  for (Eigen::Index j = 0; j < pk.roots.rows(); ++j)
    for (Eigen::Index k = 0; k < pk.roots.cols(); ++k)
      for (int second = 0; second < 2; ++second) {
        if (second && !std::isfinite(pk.second_root(j, k))) continue;
        const std::complex<double> l = second ? std::complex<double>(pk.second_root(j, k), 0.0) : pk.roots(j, k);
        t += std::to_string(j) + "," + number(pk.conditions[size_t(k)].velocity) + "," +
             number(second ? 0.0 : pk.k(j, k)) + "," +
             (l.imag() != 0.0 ? number(2 * l.real() / std::abs(l.imag())) : std::string()) + "," +
             number(std::abs(l.imag()) / (2 * 3.14159265358979323846)) + "," + number(l.real()) + "," + number(l.imag());
        const ase::analysis::RootMatch* m = match[(second ? cells : 0) + size_t(k * pk.roots.rows() + j)];
        if (m)
          t += "," + number(m->state_space.real()) + "," + number(m->state_space.imag()) + "," + number(m->error) +
               "," + number(m->tolerance) + "," + ase::analysis::to_string(m->rule) + "," + (m->within ? "1" : "0");
        else
          t += ",,,,,,";
        t += std::string(",") + (second ? "1" : "0");
        if (m && m->by_fit)
          t += "," + number(m->pk_fit.real()) + "," + number(m->pk_fit.imag()) + "," + number(m->fit_error) + "," +
               number(m->pk_error) + ",1\n";
        else
          t += std::string(",,,,,") + (m ? "0" : "") + "\n";
      }
  const std::string p = dir + "/roots-pk.csv";
  write_text(p, t);
  files.push_back(p);
}

void plot_rfa(const ase::analysis::Problem& b, const ase::rfa::FitResult<double>& fr, const std::string& path) {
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
    fit.name = std::string("rational approximation (") + b.fit.method.name() + ")";
    for (Eigen::Index l = 0; l < t.size(); ++l) {
      data.x.push_back(t.Q[size_t(l)](ij.first, ij.second).real());
      data.y.push_back(t.Q[size_t(l)](ij.first, ij.second).imag());
    }
    for (int s = 0; s <= 200; ++s) {
      const double k = kmax * s / 200.0;
      const Eigen::MatrixXcd q = fr.evaluate(std::complex<double>(0.0, k));
      fit.x.push_back(q(ij.first, ij.second).real());
      fit.y.push_back(q(ij.first, ij.second).imag());
    }
    p.series = {fit, data};
    plots.push_back(p);
  }
  svg::write(path, plots);
}
void plot_gust_psd(const ase::analysis::GustResult& g, const std::string& model, const std::string& path) {
  namespace svg = ase::io::svg;
  const ase::gust::GustParams& params = g.params;
  const double tau = params.tau();
  const ase::gust::PsdCurve& c = *g.psd;
  svg::Plot p;
  p.title = "Output PSDs: " + model + " gust, sigma_w = " + fmt(params.sigma) + ", L_g = " +
            fmt(params.scale_length) + ", V = " + fmt(params.velocity);
  p.x.label = "frequency omega (rad/s)";
  p.y.label = "PSD, two-sided (Eq. 7.12)";
  p.x.log = p.y.log = true;
  double ymax = 0;
  for (Eigen::Index i = 0; i < c.psd.rows() && i < 10; ++i) {
    svg::Series se;
    se.name = i < Eigen::Index(c.names.size()) ? c.names[size_t(i)] : "output " + std::to_string(i);
    if (g.status == ase::Status::ok) se.name += " (RMS " + fmt(g.rms(i)) + ")";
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
  p.ref_lines.push_back({false, params.lowpass, "low-pass"});
  svg::write(path, {p});
}

std::string plot_nyquist(const ase::margins::NyquistData& nd, const ase::margins::Request& r,
                         const std::string& path) {
  namespace svg = ase::io::svg;
  svg::Plot p;
  p.title = "Nyquist plot, loop opened at gain (" + std::to_string(r.i) + "," + std::to_string(r.j) +
            "), V = " + fmt(r.velocity);
  p.x.label = "Re T(i omega)";
  p.y.label = "Im T(i omega)";
  p.equal_aspect = true;
  p.series = svg::nyquist_series(nd.re, nd.im);
  p.ref_lines = {{true, 0.0, ""}, {false, 0.0, ""}};
  svg::write(path, {p});
  return path;
}

/// JSON text; a string that is not UTF-8 (an OUTPUT4 matrix name) gets U+FFFD, never an exception.
std::string dump(const json& j) { return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n"; }

/// Writes `j` to `path` whole or not at all (io/file.hpp write_file: a temporary file renamed).
void write_json(const std::string& path, const json& j) { ase::io::write_file("ase", path, dump(j)); }

int run(const Options& opt) {
  ase::analysis::Problem problem;
  {
    Progress bar(opt.progress, "reading model");
    problem = ase::io::read_model(opt.model_path, opt.limits);
  }
  for (const std::string& w : problem.warnings) std::fprintf(stderr, "ase: warning: %s\n", shown(w).c_str());
  const std::string cmd = opt.command;
  if (cmd == "gust" && !problem.gust)
    throw ase::invalid_input("model: 'ase gust' needs a \"gust\" section in the model; found none");
  if (cmd == "margins" && problem.margins.empty())
    throw ase::invalid_input("model: 'ase margins' needs margin requests (\"margins\": [{\"gain\": [i, j], "
                             "\"velocity\": V}]) in the model; found none");
  auto wanted = [&](const char* a) {
    if (cmd != "run") return cmd == a;
    return problem.analyses.empty() || problem.analyses.count(a) > 0;
  };
  if (!opt.plots_dir.empty()) {
    // no shell: the name is passed to the operating system as it is
    std::error_code ec;
    std::filesystem::create_directories(opt.plots_dir, ec);
    if (ec || !std::filesystem::is_directory(opt.plots_dir))
      throw ase::io::write_error("cannot create the plot directory '" + opt.plots_dir + "': " +
                                 (ec ? ec.message() : std::string("a file of that name exists")));
  }
  ase::analysis::AnalysisOptions ao;
  ao.flutter = wanted("flutter");
  ao.margins = wanted("margins");
  ao.gust = wanted("gust");
  ao.threads = opt.threads;
  ao.max_sweep_gib = opt.max_sweep_gib;
  ao.plot_data = !opt.plots_dir.empty();
  ProgressBridge bridge(opt.progress);
  const ase::analysis::AnalysisResult r =
      ase::analysis::analyze(problem, ao, [&bridge](const ase::analysis::ProgressEvent& e) { bridge(e); });
  // ---- exit code and its reasons ------------------------------------------------
  ase::io::RunInfo info;
  info.model = problem.name.empty() ? opt.model_path : problem.name;
  info.command = cmd;
  info.warnings = problem.warnings;
  if (r.gust && r.gust->status == ase::Status::ok && r.gust->message.rfind("warning: ", 0) == 0) {
    std::fprintf(stderr, "ase: gust: %s\n", shown(r.gust->message).c_str());
    info.warnings.push_back("gust: " + r.gust->message.substr(9));
  }
  if (ase::thread_shortfall().load() > 0) {
    const int asked = ase::thread_shortfall_asked().load();
    const std::string w = "--threads: " + std::to_string(asked - ase::thread_shortfall().load()) +
                          " of the " + std::to_string(asked) +
                          " threads asked for could be created (memory or process limits); the results do not "
                          "depend on it";
    std::fprintf(stderr, "ase: warning: %s\n", w.c_str());
    info.warnings.push_back(w);
  }
  int worst = exit_ok;
  for (const ase::analysis::Finding& x : r.findings) {
    if (x.kind == ase::analysis::Finding::Kind::warning) {  // the answers stand: not an exit code
      std::fprintf(stderr, "ase: warning: %s\n", shown(x.text).c_str());  // results "warnings" (results_document)
      continue;
    }
    worst = std::max(worst, int(x.kind == ase::analysis::Finding::Kind::requirement ? exit_requirement : exit_numerical));
    info.exit_reasons.push_back(x.text);
  }
  // ---- plots ------------------------------------------------------------------------
  if (!opt.plots_dir.empty()) {
    current_phase() = "writing the plots";
    std::string p = opt.plots_dir + "/rfa-fit.svg";
    plot_rfa(problem, r.model.fit, p);  // the model of every analysis
    info.plots.push_back(p);
    if (r.flutter) {
      p = opt.plots_dir + "/vg-open-loop.svg";
      plot_vg(r.flutter->open_loop.sweep, p, "open loop", problem.reference_speed, &r.flutter->pk.sweep,
              r.flutter->validation ? &r.flutter->validation->comparison : nullptr);
      info.plots.push_back(p);
      if (r.flutter->closed_loop && r.flutter->closed_loop->sweep.status != ase::Status::ill_posed) {
        p = opt.plots_dir + "/vg-closed-loop.svg";  // an ill-posed loop was not swept: nothing to plot
        plot_vg(r.flutter->closed_loop->sweep, p, "closed loop", problem.reference_speed, nullptr, nullptr);
        info.plots.push_back(p);
      }
    }
    for (size_t idx = 0; idx < r.margins.size(); ++idx) {
      if (!r.margins[idx].nyquist) continue;
      const ase::margins::Request& rq = r.margins[idx].request;
      info.plots.push_back(plot_nyquist(*r.margins[idx].nyquist, rq, opt.plots_dir + "/nyquist-" + std::to_string(idx) + ".svg"));
    }
    write_root_loci_csv(r, opt.plots_dir, info.plots);
    if (r.gust && r.gust->psd) {
      p = opt.plots_dir + "/gust-psd.svg";
      plot_gust_psd(*r.gust, r.gust->filter == ase::gust::FilterKind::dryden ? "Dryden" : "von Karman", p);
      info.plots.push_back(p);
    }
  }
  // ---- state-space export -------------------------------------------------------
  if (!opt.export_ss_path.empty()) {
    double V = opt.export_velocity;
    if (!(V > 0) && cmd == "gust" && problem.gust) V = problem.gust->velocity;
    if (!(V > 0)) V = !problem.margins.empty() ? problem.margins[0].velocity : problem.gust ? problem.gust->velocity : problem.velocities(0);
    current_phase() = "exporting the state space";
    // outputs: the rows the gains read, then the section loads (7.22) the gust results report
    // the state space of what the command computed: the validated model, or with `ase gust` the
    // gust analysis's own fit (docs/gust.md, "Which fit"), so an RMS from the export is the program's
    const bool gust_fit = cmd == "gust" && r.gust && r.gust->fit == "rfa";
    const ase::rfa::FitResult<double>& efit = gust_fit ? r.fit.result : r.model.fit;
    const ase::analysis::VehicleExport e = ase::analysis::vehicle_export(problem, efit, V);
    write_json(opt.export_ss_path, ase::io::state_space_json(e, V, problem.density, problem.table.semichord));
    info.state_space = {{"file", opt.export_ss_path}, {"velocity", V}, {"states", e.vehicle.A.rows()},
                        {"outputs", e.vehicle.C.rows()}, {"load_outputs", e.load_outputs}};
  }
  info.exit_code = worst;
  const json results = ase::io::results_document(r, info);
  current_phase() = "writing the results";
  if (opt.results_path.empty()) {
    errno = 0;
    std::cout << dump(results);
    std::cout.flush();
    // a full or closed standard output shows only when the buffer is flushed
    if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout))
      throw ase::io::write_error(std::string("writing the results to standard output failed: ") +
                                 std::strerror(errno ? errno : EIO));
  } else {
    write_json(opt.results_path, results);
  }
  for (const std::string& x : info.exit_reasons) std::fprintf(stderr, "ase: %s\n", shown(x).c_str());
  if (opt.progress && !opt.plots_dir.empty())
    std::fprintf(stderr, "plots written to %s/\n", shown(opt.plots_dir).c_str());
  return worst;
}

/// Memory held back for running out of it: destructors that run while a std::bad_alloc
/// unwinds (nlohmann/json frees a document with a small work list) allocate too, and an
/// exception from a destructor ends the program (std::terminate, exit 134). The first
/// allocation that fails frees this reserve: outside of unwinding it then throws
/// std::bad_alloc (exit 3, "out of memory while ..."), during unwinding it lets the
/// allocation be retried. Untouched, the reserve costs address space, not memory.
char* oom_reserve = nullptr;
constexpr std::size_t oom_reserve_bytes = std::size_t(32) << 20;

void on_out_of_memory() {
  if (!oom_reserve) {
    std::set_new_handler(nullptr);  // nothing left to free: operator new throws std::bad_alloc
    return;
  }
  std::free(oom_reserve);
  oom_reserve = nullptr;
  if (std::uncaught_exceptions() > 0) return;  // in a destructor: retry with the reserve freed
  throw std::bad_alloc();
}

/// A decimal number as a user writes it (digits, sign, point, exponent): no hexadecimal,
/// no inf or nan, nothing after it; false otherwise.
bool decimal(const std::string& v, double& x) {
  if (v.empty() || v.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  char* end = nullptr;
  errno = 0;
  x = std::strtod(v.c_str(), &end);
  return end == v.c_str() + v.size() && std::isfinite(x) && errno != ERANGE;
}

/// Refuses one file for two outputs (or an output over the model): the second would
/// silently replace the first. Compared after resolving "..", "." and symbolic links.
std::string output_clash(const Options& o) {
  namespace fs = std::filesystem;
  const auto key = [](const std::string& p) {
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
    return ec ? fs::path(p).lexically_normal().string() : c.string();
  };
  std::vector<std::pair<std::string, std::string>> outs;
  if (!o.results_path.empty()) outs.push_back({"-o", o.results_path});
  if (!o.export_ss_path.empty()) outs.push_back({"--export-state-space", o.export_ss_path});
  if (!o.plots_dir.empty())
    for (const char* f : {"rfa-fit.svg", "vg-open-loop.svg", "vg-closed-loop.svg", "gust-psd.svg", "nyquist-0.svg"})
      outs.push_back({"--plots", o.plots_dir + "/" + f});
  const std::string model = key(o.model_path);
  for (size_t a = 0; a < outs.size(); ++a) {
    const std::string ka = key(outs[a].second);
    if (ka == model) return outs[a].first + " '" + outs[a].second + "' is the model file: it would be overwritten";
    for (size_t b = a + 1; b < outs.size(); ++b)
      if (ka == key(outs[b].second))
        return outs[a].first + " '" + outs[a].second + "' and " + outs[b].first + " '" + outs[b].second +
               "' are one file: one output would replace the other";
  }
  return "";
}

}  // namespace
}  // namespace ase_cli

int main(int argc, char** argv) {
  // a closed pipe is a write error (EPIPE, exit 5), not a signal; so is a file size limit (EFBIG)
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);
  using namespace ase_cli;
  oom_reserve = static_cast<char*>(std::malloc(oom_reserve_bytes));
  std::set_new_handler(on_out_of_memory);
  // the program's threads are its own (--threads); the BLAS under LAPACK runs in each of them
  ase::linalg::set_blas_threads(1);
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
#if ASE_CLI_OPTIMIZE
  if (args[0] == "optimize") return flushed(optimize_main(args));  // optimize.cpp
#endif
  if (!commands.count(args[0])) {
    std::fprintf(stderr, "ase: unknown command '%s'\n%s", shown(args[0]).c_str(), usage_text);
    return exit_usage;
  }
  opt.command = args[i++];
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "ase: option %s needs %s\n", shown(a).c_str(), what);
        std::exit(exit_usage);
      }
      return args[++i];
    };
    // an output option given twice: which one was meant is not known
    auto once = [&](std::string& slot, const char* what) {
      const std::string v = value(what);
      if (!slot.empty()) {
        std::fprintf(stderr, "ase: option %s given twice ('%s', then '%s')\n", shown(a).c_str(), shown(slot).c_str(),
                     shown(v).c_str());
        std::exit(exit_usage);
      }
      if (v.empty()) {
        std::fprintf(stderr, "ase: option %s needs %s; found an empty one\n", shown(a).c_str(), what);
        std::exit(exit_usage);
      }
      slot = v;
    };
    if (a == "-h" || a == "--help") {
      std::fputs(usage_text, stdout);
      return flushed(exit_ok);
    }
    if (a == "-o" || a == "--output") once(opt.results_path, "a file name");
    else if (a == "--plots") once(opt.plots_dir, "a directory");
    else if (a == "--export-state-space") once(opt.export_ss_path, "a file name");
    else if (a == "--velocity") {
      const std::string v = value("a velocity");
      if (!decimal(v, opt.export_velocity) || !(opt.export_velocity >= 1e-30 && opt.export_velocity <= 1e30)) {
        std::fprintf(stderr, "ase: --velocity expects a decimal number between 1e-30 and 1e30, found '%s'\n",
                     shown(v).c_str());
        return exit_usage;
      }
    } else if (a == "--max-sweep-memory") {
      const std::string v = value("a size in GiB");
      if (!decimal(v, opt.max_sweep_gib) || !(opt.max_sweep_gib > 0) || !(opt.max_sweep_gib < 1e6)) {
        std::fprintf(stderr, "ase: --max-sweep-memory expects a positive number of GiB, found '%s'\n", shown(v).c_str());
        return exit_usage;
      }
    } else if (a == "--max-sweep-points" || a == "--max-file-mib") {
      const std::string v = value("a positive integer");
      char* end = nullptr;
      const long long n = std::strtoll(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || n < 1 || n > (1LL << 40)) {
        std::fprintf(stderr, "ase: %s expects a positive integer, found '%s'\n", shown(a).c_str(), shown(v).c_str());
        return exit_usage;
      }
      if (a == "--max-sweep-points") {
        opt.limits.max_sweep_points = Eigen::Index(n);
      } else {
        opt.limits.max_file_bytes = std::uintmax_t(n) << 20;
        opt.limits.op4.max_file_bytes = std::uintmax_t(n) << 20;
      }
    } else if (a == "--threads") {
      const std::string v = value("a number of threads");
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || n < 1 || n > 4096) {
        std::fprintf(stderr, "ase: --threads expects a positive integer, found '%s'\n", shown(v).c_str());
        return exit_usage;
      }
      opt.threads = int(n);
    } else if (a == "--quiet") opt.progress = false;
    else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "ase: unknown option '%s'\n%s", shown(a).c_str(), usage_text);
      return exit_usage;
    } else if (opt.model_path.empty()) opt.model_path = a;
    else {
      std::fprintf(stderr, "ase: unexpected argument '%s'\n", shown(a).c_str());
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
  const std::string clash = output_clash(opt);
  if (!clash.empty()) {
    std::fprintf(stderr, "ase: %s\n", shown(clash).c_str());
    return exit_usage;
  }
  // a progress line may be open on stderr: messages start on a line of their own
  const char* nl = opt.progress ? "\n" : "";
  try {
    return run(opt);
  } catch (const ase::invalid_input& e) {
    std::fprintf(stderr, "%sase: invalid input: %s\n", nl, shown(e.what()).c_str());
    return exit_invalid_input;
  } catch (const std::bad_alloc&) {
    std::free(oom_reserve);  // (if an Eigen allocation failed first, the reserve is still held)
    oom_reserve = nullptr;
    std::fprintf(stderr, "%sase: out of memory while %s (the model is too large for this machine; "
                 "docs/model-format.md, \"Limits\")\n", nl, current_phase().c_str());  // no allocation here
    return exit_invalid_input;
  } catch (const std::runtime_error& e) {  // ase::io::write_error and other environment failures
    std::fprintf(stderr, "%sase: %s\n", nl, shown(e.what()).c_str());
    return exit_io;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%sase: internal error: %s\n", nl, shown(e.what()).c_str());
    return exit_internal;
  }
}