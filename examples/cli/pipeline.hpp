#pragma once
// The analysis pipeline behind the `ase` program: model file -> structure and
// tabulated aerodynamics -> rational approximation -> plant -> flutter,
// margins, gust -> results JSON and SVG plots. The fit and margins headers are
// optional (reported as "not available in this build" when absent); the gust
// analysis (ch. 7) is always present.
#include <ase/flutter/boundary.hpp>
#include <ase/gust/response.hpp>
#include <ase/gust/spectrum.hpp>
#include <ase/io/model.hpp>
#include <ase/io/svg.hpp>
#include <ase/models/typical_section.hpp>
#include <ase/statespace/derivatives.hpp>
#include <ase/statespace/plant.hpp>

#include "gust_loop.hpp"

#if __has_include(<ase/rfa/fitter.hpp>)
#include <ase/rfa/fitter.hpp>
#define ASE_CLI_HAVE_RFA 1
#else
#define ASE_CLI_HAVE_RFA 0
#endif
#if __has_include(<ase/margins/siso.hpp>)
#include <ase/margins/mimo.hpp>
#include <ase/margins/siso.hpp>
#define ASE_CLI_HAVE_MARGINS 1
#else
#define ASE_CLI_HAVE_MARGINS 0
#endif

#include "section_params.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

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
                          ///< or unstable from the first velocity)
};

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
      std::fprintf(stderr, "ase: %s ...", label_.c_str());
      std::fflush(stderr);
    }
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress() { done(); }
  void tick() {
    ++n_;
    if (!tty_) return;
    const clock::time_point now = clock::now();
    if (now - last_ >= std::chrono::milliseconds(100)) draw();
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
    } else {
      std::fprintf(stderr, " %s, %.1f s\n", what.c_str(), s);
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
      std::fprintf(stderr, "\r%-28s [%s%s] %ld/%ld%s", label_.c_str(), std::string(size_t(filled), '#').c_str(),
                   std::string(size_t(width - filled), ' ').c_str(), shown, total_,
                   n_ > total_ ? (" + " + std::to_string(n_ - total_) + " refinement").c_str() : "");
    } else {
      std::fprintf(stderr, "\r%-28s %ld  %.0f s", label_.c_str(), n_, seconds());
    }
    std::fflush(stderr);
  }
};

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
};

/// Everything built from the model file before the analyses.
struct Built {
  ase::io::ModelSpec spec;
  ase::modal::GeneralizedMatrices<double> structure;
  ase::AeroTable table;
  std::function<Eigen::MatrixXcd(double)> exact;  // typical section only
  double reference_speed = 0.0;                   // b omega_alpha (typical section) or 0
};

inline ase::modal::GeneralizedMatrices<double> structure_from(const ase::io::ModelSpec& s) {
  ase::modal::GeneralizedMatrices<double> g;
  g.Mhh = s.Mhh;
  g.Khh = s.Khh;
  g.Bhh = s.Bhh;
  g.Mhc = s.Mhc;
  const Eigen::Index nh = s.Mhh.rows();
  g.MLh.resize(s.table.nl, nh);
  g.MLh.setZero();
  g.MLc.resize(s.table.nl, s.Mhc.cols());
  g.MLc.setZero();
  g.psi.setIdentity(nh, nh);
  g.omega2.resize(0);
  return g;
}

inline Built build(const ase::io::ModelSpec& spec) {
  Built b;
  b.spec = spec;
  if (spec.typical_section) {
    const ase::io::TypicalSectionSpec& t = *spec.typical_section;
    const ase::models::TypicalSectionParams p = section_params(t);
    const ase::models::ModelData md = ase::models::typical_section(p, spec.k);
    b.structure = md.structure;
    b.table = md.table;
    b.exact = md.exact;
    b.reference_speed = md.reference_speed;
  } else {
    b.table = spec.table;
    b.structure = structure_from(spec);
  }
  return b;
}

/// Structure with the design variables moved by `dv` from their nominal values.
inline ase::modal::GeneralizedMatrices<double> perturbed(const Built& b, const Eigen::VectorXd& dv) {
  ase::modal::GeneralizedMatrices<double> g = b.structure;
  for (size_t i = 0; i < b.spec.design_variables.size(); ++i) {
    const ase::io::DesignVariableSpec& d = b.spec.design_variables[i];
    const double h = dv(Eigen::Index(i));
    if (d.dK.size()) g.Khh += h * d.dK;
    if (d.dM.size()) g.Mhh += h * d.dM;
    if (d.dB.size()) g.Bhh += h * d.dB;
  }
  return g;
}

inline std::vector<ase::Sensor> sensors_of(const ase::io::ModelSpec& s) {
  std::vector<ase::Sensor> out;
  for (const ase::io::SensorSpec& sp : s.sensors) {
    ase::Sensor x;
    x.name = sp.name;
    x.phi_y = sp.phi;
    x.kind = sp.kind == "velocity"       ? ase::SensorKind::velocity
             : sp.kind == "acceleration" ? ase::SensorKind::acceleration
                                         : ase::SensorKind::displacement;
    out.push_back(x);
  }
  return out;
}

inline std::vector<ase::Actuator> actuators_of(const ase::io::ModelSpec& s) {
  std::vector<ase::Actuator> out;
  for (const ase::io::ActuatorSpec& a : s.actuators) out.push_back({a.a1, a.a2, a.a3, a.name});
  return out;
}

/// The gain-open vehicle (4.28): plant with actuators, followed by the control
/// elements (series connection by sensor name). Inputs [u_ac; w_G; w_G'],
/// outputs: the control-element outputs, or the sensors when there are none.
/// With `derivative`, `plant` holds the derivatives of the plant matrices and the
/// result the derivatives of the vehicle's (the control elements are constant:
/// the map is linear in the plant matrices, so only their A and C blocks drop out).
inline ase::StateSpace<double> vehicle(const ase::StateSpace<double>& plant, const ase::io::ModelSpec& s,
                                       bool derivative = false) {
  if (s.control.empty()) return plant;
  const Eigen::Index nx = plant.A.rows(), nu = plant.B.cols();
  Eigen::Index nxe = 0, nye = 0;
  for (const ase::io::ControlElementSpec& e : s.control) {
    nxe += e.A.rows();
    nye += e.C.rows();
  }
  ase::StateSpace<double> v;
  v.A.setZero(nx + nxe, nx + nxe);
  v.B.setZero(nx + nxe, nu);
  v.C.setZero(nye, nx + nxe);
  v.D.setZero(nye, nu);
  v.A.topLeftCorner(nx, nx) = plant.A;
  v.B.topRows(nx) = plant.B;
  v.state_names = plant.state_names;
  v.input_names = plant.input_names;
  Eigen::Index xo = nx, yo = 0;
  for (const ase::io::ControlElementSpec& e : s.control) {
    const Eigen::Index ni = Eigen::Index(e.inputs.size()), nxi = e.A.rows(), no = e.C.rows();
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(ni, plant.C.rows());  // selects the element's sensors
    for (Eigen::Index q = 0; q < ni; ++q)
      for (size_t r = 0; r < s.sensors.size(); ++r)
        if (s.sensors[r].name == e.inputs[size_t(q)]) S(q, Eigen::Index(r)) = 1.0;
    const Eigen::MatrixXd SC = S * plant.C, SD = S * plant.D;
    v.A.block(xo, 0, nxi, nx) = e.B * SC;
    if (!derivative) v.A.block(xo, xo, nxi, nxi) = e.A;
    v.B.middleRows(xo, nxi) = e.B * SD;
    v.C.block(yo, 0, no, nx) = e.D * SC;
    if (!derivative) v.C.block(yo, xo, no, nxi) = e.C;
    v.D.middleRows(yo, no) = e.D * SD;
    for (Eigen::Index q = 0; q < nxi; ++q) v.state_names.push_back(e.name + ".x" + std::to_string(q + 1));
    for (const std::string& o : e.outputs) v.output_names.push_back(o);
    xo += nxi;
    yo += no;
  }
  return v;
}

/// Positive-feedback closed loop (4.33) of the vehicle on its actuator inputs (the first
/// nc columns; the gust columns stay open): the library kernel ase::closed_loop, whose
/// status is ill_posed (and every matrix empty) when I - D G fails its well-posedness test.
inline ase::ClosedLoop<double> vehicle_closed_loop(const ase::StateSpace<double>& v, const Eigen::MatrixXd& G,
                                                   Eigen::Index nc) {
  return ase::closed_loop(v.A, v.B.leftCols(nc), v.C, v.D.leftCols(nc), G);
}

/// The closed-loop flutter sweep of the program: the vehicle `vehicle_at(fc)` closed by
/// `gains` on its first nc inputs at every sweep velocity (vehicle_closed_loop). An
/// ill-posed closed loop is never swept, nor the open loop in its place: when the kernel
/// reports ill_posed at the first velocity nothing is swept, and when it does at a later one
/// that point is not eigen-solved (a non-finite matrix) and the sweep is discarded; either
/// way the result is status ill_posed with the velocity and the kernel's message, the sweep
/// conditions, and no roots and no crossings (the program exits 4, numerical status not ok).
/// \param condition the flight condition of a velocity; \param tick progress, once per point
template <class VehicleAt, class Condition, class Tick>
ase::flutter::FlutterSweep closed_loop_sweep(VehicleAt&& vehicle_at, const Eigen::MatrixXd& gains, Eigen::Index nc,
                                             ase::flutter::SweepCase sc, Condition&& condition, Tick&& tick) {
  sc.loop = ase::flutter::Loop::closed;
  const Eigen::VectorXd V = ase::flutter::sweep_velocities(sc.velocities, sc.n_dev);
  double ill_at = 0.0;  // first velocity where the loop is ill posed (0: none)
  std::string why;
  const ase::ClosedLoop<double> cl0 = vehicle_closed_loop(vehicle_at(condition(V(0))), gains, nc);
  ase::flutter::FlutterSweep out;
  if (!cl0.ok()) {
    ill_at = V(0);
    why = cl0.message;
  } else {
    const Eigen::Index n = cl0.A.rows();
    out = ase::flutter::flutter_sweep(
        [&](const ase::FlightCondition& fc) {
          tick();
          ase::ClosedLoop<double> cl = vehicle_closed_loop(vehicle_at(fc), gains, nc);
          if (cl.ok()) return Eigen::MatrixXd(std::move(cl.A));
          if (ill_at == 0.0) {
            ill_at = fc.velocity;
            why = cl.message;
          }
          // not finite: the sweep marks this point and does not eigen-solve it
          return Eigen::MatrixXd(Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN()));
        },
        sc);
  }
  if (ill_at > 0.0) {
    ase::flutter::FlutterSweep ill;
    ill.loop = ase::flutter::Loop::closed;
    for (Eigen::Index k = 0; k < V.size(); ++k) ill.conditions.push_back(condition(V(k)));
    ill.status = ase::Status::ill_posed;
    ill.message = "the closed loop is ill posed at V = " + ase::io::format_number(ill_at) + ", not swept: " + why;
    return ill;
  }
  return out;
}

inline json matrix_json(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    a.push_back(r);
  }
  return a;
}

/// Finite-or-null for JSON (JSON has no infinities): margins that do not exist are null.
inline json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

}  // namespace ase_cli
