#pragma once
/// \file pipeline.hpp
/// \brief The whole analysis of the `ase` program as one library call: structure and
/// tabulated aerodynamics -> rational fit (ch. 3) -> plant (4.5) -> vehicle (4.28) ->
/// closed loop (4.33) -> flutter (validated against p-k, ch. 5), SISO and MIMO
/// margins (ch. 6), continuous-gust RMS (ch. 7) and design sensitivities, as typed
/// results with a Status and a message each.
///
/// \code
/// ase::analysis::Problem p = ...;                 // or ase::analysis::problem_from_model (results_json.hpp)
/// ase::analysis::AnalysisOptions o;               // which analyses, threads, limits
/// const ase::analysis::AnalysisResult r = ase::analysis::analyze(p, o);
/// if (r.flutter && r.flutter->open_loop.first_flutter_velocity)
///   std::cout << *r.flutter->open_loop.first_flutter_velocity << "\n";
/// \endcode
///
/// The library prints nothing: progress goes to an optional callback. Bad input is
/// ase::invalid_input naming the argument; numerical trouble is a Status in the result
/// (an ill-posed closed loop is status ill_posed, never swept). Results do not depend on
/// AnalysisOptions::threads (the sweeps compute every velocity by the same code).
/// Eigen-only: the io-side (model files, results JSON) is analysis/results_json.hpp.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ase/analysis/validated_flutter.hpp"
#include "ase/core/aero_table.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/flutter/eigenvectors.hpp"
#include "ase/flutter/pk.hpp"
#include "ase/flutter/sensitivity.hpp"
#include "ase/flutter/validation.hpp"
#include "ase/gust/request.hpp"
#include "ase/gust/response.hpp"
#include "ase/gust/spectrum.hpp"
#include "ase/margins/frequency_response.hpp"
#include "ase/margins/mimo.hpp"
#include "ase/margins/request.hpp"
#include "ase/margins/siso.hpp"
#include "ase/modal/design_variable.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/rfa/fitter.hpp"
#include "ase/rfa/root_optimization.hpp"
#include "ase/statespace/closed_loop.hpp"
#include "ase/statespace/control.hpp"
#include "ase/statespace/derivatives.hpp"
#include "ase/statespace/plant.hpp"

namespace ase::analysis {

// ============================================================================
// Problem: the data of one analysis, in library types
// ============================================================================

/// \brief Rational approximation method of the "rfa" fit: rfa::FitMethod (rfa/fitter.hpp).
using rfa::FitMethod;
using rfa::to_string;

/// \brief The "rfa" fit of the problem (the fit of margins, gust, the export, and of
/// flutter when validation is off).
using FitSpec = rfa::FitSettings;  ///< rfa/fitter.hpp

/// \brief A control element of the problem: ase::ControlElement (statespace/control.hpp),
/// the type io::read_model returns.
using ase::ControlElement;

/// \brief A structural design variable v (modal/design_variable.hpp).
using DesignVariable = modal::DesignVariable;


/// \brief A continuous-gust request (ch. 7): gust/request.hpp.
using GustRequest = gust::Request;

/// \brief The flutter validation (analysis::validated_flutter): the state-space answer
/// checked against p-k on the same tabulated data, the fit adapted.
using FlutterValidation = flutter::ValidationSettings;  ///< flutter/validation.hpp

/// \brief Everything one analysis needs (what the `ase` program builds from a model file).
struct Problem {
  std::string name;                                  ///< model name (results only)
  modal::GeneralizedMatrices<double> structure;      ///< Mhh, Khh, Bhh, Mhc, MLh, MLc
  AeroTable table;                                   ///< tabulated Q(ik)
  double reference_speed = 0.0;  ///< b ω_α of a typical section (plots, results), 0: none
  /// Section-load rows (7.22) in the gust results and the export: the load rows of the
  /// table with MLh, MLc (a typical section with loads).
  bool section_loads = false;
  FitSpec fit;
  std::vector<Sensor> sensors;
  std::vector<Actuator> actuators;
  std::vector<ControlElement> control;  ///< in series after the sensors, by name
  Eigen::MatrixXd gains;  ///< n_c x n_y, positive feedback u = G y (4.30); empty: open loop only
  Eigen::VectorXd velocities;  ///< major sweep velocities
  int n_dev = 4;
  double density = 0.0;
  double mach = 0.0;
  double required_flutter_velocity = 0.0;  ///< 0: no requirement
  FlutterValidation validation;
  std::vector<margins::Request> margins;
  std::optional<GustRequest> gust;
  std::vector<DesignVariable> design_variables;
};

/// \brief What analyze() computes.
struct AnalysisOptions {
  bool flutter = true;  ///< flutter sweeps, p-k, validation, requirement, sensitivities
  bool margins = true;  ///< the margin requests of the problem
  bool gust = true;     ///< the gust request of the problem
  int threads = 1;      ///< threads of the flutter sweeps (>= 1); results identical
  /// Memory a flutter sweep may hold (16 n^2 bytes per point for n states), GiB;
  /// a larger sweep is refused with ase::invalid_input before it starts.
  double max_sweep_gib = 2.0;
  /// Keep the data of the plots: the Nyquist curve of each SISO margin, the output PSDs of the gust.
  bool plot_data = false;
};

/// \brief One progress report: a stage begins (fraction 0), advances (step of total;
/// total 0: unknown) or ends (fraction 1, message: its summary).
struct ProgressEvent {
  enum class Kind { begin, step, end };
  Kind kind = Kind::begin;
  std::string stage;     ///< e.g. "flutter open loop"
  double fraction = 0.0; ///< done, in [0, 1] (0 while the total is unknown)
  std::string message;   ///< summary at the end (may be empty)
  long step = 0, total = 0;
};
/// \brief Optional progress callback; called from one thread at a time.
using ProgressCallback = std::function<void(const ProgressEvent&)>;

// ============================================================================
// Results
// ============================================================================

/// \brief Something that makes a result not ok, in the order found.
struct Finding {
  enum class Kind {
    numerical,    ///< an answer that was asked for is not trustworthy (a non-ok numerical status)
    requirement,  ///< the flutter requirement is violated
    warning       ///< worth knowing, the answers stand (e.g. the "rfa" fit that no analysis used)
  };
  Kind kind = Kind::numerical;
  Status status = Status::ok;  ///< the status found (unstable for a violated requirement)
  std::string text;  ///< e.g. "flutter.open_loop: status unstable: ..."
};

/// \brief The state-space model every analysis of analyze() uses (flutter sweeps, the closed
/// loop, margins, gust, sensitivities, the exported state space): with flutter.validation on,
/// the validated fit (the model's own "rfa" fit when it passes the validation, else the
/// adaptation's), or the best attempt when none passed (validated false, status not_converged);
/// with validation off, the "rfa" fit, unchecked.
struct ModelSummary {
  Status status = Status::ok;
  std::string message;
  bool validated = false;   ///< checked against p-k: crossings, root loci, band
  /// "validation" (a fit of the adaptation), "rfa" (the model's own fit: validation off, or
  /// it passed the validation)
  std::string source = "rfa";
  rfa::FitResult<double> fit;  ///< the approximation of the model
};

/// \brief The "rfa" fit (the model's own settings).
struct FitSummary {
  Status status = Status::ok;
  std::string message;
  FitMethod method = FitMethod::minimum_state;
  bool steady_match = true;
  bool optimized_roots = false;
  rfa::FitResult<double> result;
};

/// \brief One loop's flutter sweep (open or closed).
struct LoopFlutter {
  Status status = Status::ok;  ///< the sweep's; unstable when unstable at the first velocity
  std::string message;
  flutter::FlutterSweep sweep;
  /// The first (non-spurious) flutter onset; empty: none.
  std::optional<double> first_flutter_velocity;
  std::optional<double> first_flutter_frequency;
  flutter::InitialInstability initial;  ///< branches unstable at the first velocity
};

/// \brief p-k on the tabulated data (open loop) next to the state-space onset.
struct PkComparison {
  double velocity_state_space = 0, velocity_pk = 0, relative_difference = 0;
  double frequency_state_space = 0, frequency_pk = 0, frequency_relative_difference = 0;
};
struct PkResult {
  Status status = Status::ok;
  std::string message;
  flutter::PkSweep sweep;
  std::optional<PkComparison> comparison;  ///< empty: no onset on either side
};

/// \brief The flutter requirement V_f > required velocity.
struct RequirementResult {
  double required_velocity = 0.0;
  bool closed = false;           ///< judged on the closed loop
  std::optional<bool> met;       ///< empty: not decided (closed loop ill posed)
  std::string message;           ///< why not decided or not verified
  /// met, not_met, not_verified (the sweep does not cover the required velocity: it
  /// starts above it, or ends below it with no onset) or undecided (ill-posed loop)
  std::string status;
  /// The first and last sweep velocities (empty: no sweep).
  std::optional<std::pair<double, double>> covered_velocity_range;
  /// Unstable from the first velocity up to `second` (empty: to the end of the sweep).
  std::optional<std::pair<double, std::optional<double>>> unstable_velocity_range;
};

/// \brief dV_f/dv of one design variable (central differences, fit held fixed).
struct FlutterSensitivity {
  std::string design_variable;
  double value = 0.0, step = 0.0;
  std::string method = "central difference";
  std::optional<double> d_open_loop;    ///< empty: no onset in a perturbed or the nominal model
  bool has_closed_loop = false;
  std::optional<double> d_closed_loop;  ///< (with gains)
  /// Analytic dV_f/dv at the nominal onset (flutter_speed_derivative): empty when there is
  /// no onset or its root is not simple; the central differences above check it.
  std::optional<double> d_open_loop_analytic;
  std::optional<double> d_closed_loop_analytic;
};

/// \brief Open- and closed-loop flutter.
struct FlutterResult {
  Status status = Status::ok;  ///< the worst of the parts (open loop, closed loop, validation, p-k)
  std::string message;
  LoopFlutter open_loop;
  std::optional<LoopFlutter> closed_loop;  ///< with gains
  /// The validated answer (flutter.validation on); its fit is the one the sweeps used.
  std::optional<ValidatedFlutterResult> validation;
  FlutterValidation validation_spec;  ///< the tolerances asked for
  PkResult pk;
  double reference_speed = 0.0;  ///< b ω_α, 0: none
  std::optional<RequirementResult> requirement;
  std::vector<FlutterSensitivity> sensitivities;
};

/// \brief One margin request's result.
struct MarginResult {
  margins::Request request;
  Status status = Status::ok;
  std::string message;
  std::optional<margins::SisoMargins<double>> siso;  ///< SISO request
  std::optional<margins::MimoMargins> mimo;          ///< MIMO request
  std::optional<margins::NyquistData> nyquist;       ///< SISO, ok, AnalysisOptions::plot_data
};

/// \brief d RMS / d v of one design variable, analytic (4.36), (7.29)-(7.30), with an
/// independent central-difference check over the whole pipeline.
struct GustSensitivityResult {
  std::string design_variable;
  Status status = Status::ok;
  std::vector<std::optional<double>> d_rms;  ///< per output (empty entry: not finite)
  bool checked = false;                      ///< both perturbed evaluations ok
  double step = 0.0;
  std::vector<double> d_rms_difference;      ///< central differences
  double max_relative_difference = 0.0;
  /// ok when checked and the differences agree with the analytic values to
  /// gust_check_tolerance (relative); not_converged otherwise (a finding: exit 4)
  Status check_status = Status::ok;
  std::string check_message;
};

/// Largest relative difference between the analytic gust sensitivities and their
/// central-difference check that still counts as agreement.
inline constexpr double gust_check_tolerance = 0.1;

/// \brief The continuous-gust RMS responses.
struct GustResult {
  Status status = Status::ok;
  /// The fit of the gust system: "rfa" (the model's own fit: validation on) or the model's source.
  std::string fit = "rfa";
  std::string message;
  double velocity = 0.0;
  gust::FilterKind filter = gust::FilterKind::dryden;
  gust::GustParams params;
  bool lowpass_from_problem = false;  ///< false: 10 x the highest natural frequency
  bool closed = false;
  std::optional<double> max_real_eigenvalue;
  std::optional<double> lyapunov_residual;  ///< ok only
  Eigen::Index states = 0;
  std::vector<std::string> names;  ///< outputs: sensors, control outputs, section loads
  Eigen::VectorXd rms;             ///< ok only
  /// The rigid-body reduction (7.23)-(7.24) applied (GustRequest::delete_modes,
  /// zero_root_mode): false when none was requested.
  bool reduced = false;
  std::vector<Eigen::Index> deleted_states;  ///< states of x_1 deleted (the modes' displacements)
  bool zero_root_eliminated = false;         ///< (7.23) applied
  double zero_root = 0.0;                    ///< the eliminated root λ0 (0 up to round-off when exact)
  /// Modes of the structure without stiffness (rigid-body modes). Without a reduction
  /// their roots stay in the system: exact zeros make it `unstable`; tabulated data
  /// without k = 0 leave a slow, nearly neutral mode whose response the RMS then holds
  /// (status ok, `message` says so).
  Eigen::Index rigid_body_modes = 0;
  double slowest_root = 0.0;  ///< smallest |λ| of the analysed system (ok only)
  Eigen::Index full_states = 0;              ///< states of (7.20) before the reduction
  std::vector<GustSensitivityResult> sensitivities;
  std::optional<gust::PsdCurve> psd;  ///< AnalysisOptions::plot_data and status ok
};

/// \brief Everything analyze() computed.
struct AnalysisResult {
  Status status = Status::ok;  ///< ok when no finding is numerical or a requirement
  std::string message;
  std::string name;
  Eigen::Index nh = 0, nc = 0, ng = 0, nl = 0, k = 0;  ///< sizes of the table
  FitSummary fit;
  ModelSummary model;  ///< the state-space model of every analysis
  std::optional<FlutterResult> flutter;
  std::vector<MarginResult> margins;  ///< empty unless asked and requested
  bool has_margins = false;
  std::optional<GustResult> gust;
  std::vector<Finding> findings;      ///< why a result is not ok, in order
};

namespace detail {
/// A number for messages: the shortest of %.15g..%.17g that reads back exactly.
inline std::string number(double x) {
  char buf[40];
  for (int p = 15; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}
}  // namespace detail

// ============================================================================
// Building blocks (the pieces analyze() is made of; usable on their own)
// ============================================================================

/// \brief The flight condition at V of the problem (density, Mach, semichord of the table).
inline FlightCondition condition(const Problem& p, double V) {
  FlightCondition c;
  c.velocity = V;
  c.density = p.density;
  c.semichord = p.table.semichord;
  c.mach = p.mach;
  return c;
}

/// \brief The sweep case of the problem (open loop).
inline flutter::SweepCase sweep_case(const Problem& p) {
  flutter::SweepCase sc;
  sc.velocities = p.velocities;
  sc.n_dev = p.n_dev;
  sc.density = p.density;
  sc.mach = p.mach;
  sc.semichord = p.table.semichord;
  return sc;
}

/// \brief The structure with the design variables moved by `dv` from their nominal values.
template <class = void>
modal::GeneralizedMatrices<double> perturbed(const Problem& p, const Eigen::VectorXd& dv) {
  modal::GeneralizedMatrices<double> g = p.structure;
  for (size_t i = 0; i < p.design_variables.size(); ++i) {
    const DesignVariable& d = p.design_variables[i];
    const double h = dv(Eigen::Index(i));
    if (d.dK.size()) g.Khh += h * d.dK;
    if (d.dM.size()) g.Mhh += h * d.dM;
    if (d.dB.size()) g.Bhh += h * d.dB;
  }
  return g;
}

/// \brief The fit of the problem's FitSpec (minimum state or Roger, steady match, optional
/// root optimization). \param on_iteration called per minimum-state iteration (may be empty)
template <class Defer = void>
rfa::FitResult<double> fit_problem(const Problem& p, std::function<void(int, double)> on_iteration = {}) {
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  rfa::FitOptions o;
  o.roots = p.fit.lag_roots;
  o.lag_count = p.fit.lag_count;
  rfa::MinimumStateOptions mo;  // the minimum-state method's own options
  mo.on_iteration = std::move(on_iteration);
  mo.max_iterations = p.fit.max_iterations;
  const rfa::MinimumState<> ms(std::move(mo));
  using Steady = rfa::Constraints<rfa::SteadyMatch>;
  using Free = rfa::Constraints<>;
  const AeroTable& t = p.table;
  if (p.fit.method == FitMethod::roger)
    return p.fit.steady_match ? rfa::Fitter<double, rfa::Roger, rfa::UniformWeighting, Steady>(o).fit(t)
                              : rfa::Fitter<double, rfa::Roger, rfa::UniformWeighting, Free>(o).fit(t);
  if (p.fit.optimize_roots) {
    // lag roots that minimize the fit error, from lag_roots or the default roots of lag_count
    auto go = [&](const auto& fitter) {
      const VectorXd r0 =
          p.fit.lag_roots.size() > 0 ? p.fit.lag_roots
                                     : rfa::default_roots(p.fit.lag_count, t.k.maxCoeff() > 0 ? t.k.maxCoeff() : 1.0);
      return rfa::optimize_roots(fitter, t, r0).fit;
    };
    return p.fit.steady_match ? go(rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, Steady>(o, ms))
                              : go(rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, Free>(o, ms));
  }
  return p.fit.steady_match ? rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, Steady>(o, ms).fit(t)
                            : rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, Free>(o, ms).fit(t);
}

/// \brief The open-loop plant (4.5) at `fc` on structure `g` with the problem's sensors.
template <class = void>
AeroelasticPlant<double> plant_at(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                                  const rfa::FitResult<double>& fit, const FlightCondition& fc) {
  return aeroelastic_plant(g, fit.approximation, fc, p.sensors);
}

/// \brief The problem's control elements as the chapter-4 control system (Sec. 4.3) and
/// its fixed connections to the plant (4.27), what gain_open_vehicle() takes.
///
/// Each element is a MIMO element (4.19) of a ControlSystem; each sensor an element reads
/// drives a splitting junction (4.20) (D = a column of ones) whose outputs feed the element
/// inputs that name it, so one sensor may be read by several elements or twice by one; the
/// fixed connections join each such sensor to its junction. The gain-loop outputs y_v
/// (VehicleOptions::outputs) are the element outputs; without elements, every sensor.
/// Element and junction names inside the control system are `control#k` (problem.control[k])
/// and `sensor#r` (problem.sensors[r]): a model's element names need not be port names.
struct ControlWiring {
  StateSpaceX<double> control;      ///< ControlSystem::assemble(): states the elements' in order
  std::vector<Connection> fixed;    ///< sensor -> its splitting junction, in sensor order
  VehicleOptions options;           ///< y_v: the element outputs (unset: no elements)
};

/// \brief The ControlWiring of the problem (see there).
/// \throws ase::invalid_input naming `problem.control[k]` for inconsistent element matrices
///         or an input that names no sensor.
template <class Defer = void>
ControlWiring control_wiring(const Problem& p) {
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  constexpr const char* where = "ase::analysis::control_wiring";
  ControlWiring w;
  if (p.control.empty()) return w;
  ControlSystem cs;
  std::vector<std::vector<std::string>> readers(p.sensors.size());  // element inputs per sensor
  std::vector<std::string> outputs;
  for (size_t k = 0; k < p.control.size(); ++k) {
    const ControlElement& e = p.control[k];
    const std::string arg = "problem.control[" + std::to_string(k) + "]";
    const Eigen::Index nx = e.A.rows(), ni = Eigen::Index(e.inputs.size()), no = Eigen::Index(e.outputs.size());
    ASE_THROW_UNLESS(e.A.cols() == nx && e.B.rows() == nx && e.B.cols() == ni && e.C.rows() == no &&
                         e.C.cols() == nx && e.D.rows() == no && e.D.cols() == ni,
                     where << ": argument '" << arg << "' ('" << e.name << "') must have A n x n, B n x "
                           << ni << " (one column per input), C " << no << " x n (one row per output), D "
                           << no << " x " << ni << "; found A " << e.A.rows() << " x " << e.A.cols() << ", B "
                           << e.B.rows() << " x " << e.B.cols() << ", C " << e.C.rows() << " x " << e.C.cols()
                           << ", D " << e.D.rows() << " x " << e.D.cols());
    const std::string name = "control#" + std::to_string(k);
    StateSpaceX<double> s;
    s.A = e.A;
    s.B = e.B;
    s.C = e.C;
    s.D = e.D;
    for (Eigen::Index q = 0; q < ni; ++q) s.input_names.push_back("u" + std::to_string(q));
    for (Eigen::Index o = 0; o < no; ++o) s.output_names.push_back("y" + std::to_string(o));
    cs.add_state_space(name, s);
    for (Eigen::Index q = 0; q < ni; ++q) {
      const std::string& sensor = e.inputs[size_t(q)];
      size_t r = 0;
      while (r < p.sensors.size() && p.sensors[r].name != sensor) ++r;
      ASE_THROW_UNLESS(r < p.sensors.size(), where << ": argument '" << arg << ".inputs[" << q
                                                   << "]' must name a sensor; found '" << sensor << "'");
      readers[r].push_back(name + ".u" + std::to_string(q));
    }
    for (Eigen::Index o = 0; o < no; ++o) outputs.push_back(name + ".y" + std::to_string(o));
  }
  for (size_t r = 0; r < p.sensors.size(); ++r) {
    const size_t n = readers[r].size();
    if (n == 0) continue;
    const std::string split = "sensor#" + std::to_string(r);
    cs.add_junction(split, VectorXd::Ones(Eigen::Index(n)));
    for (size_t i = 0; i < n; ++i) cs.connect(n == 1 ? split + ".y" : split + ".y" + std::to_string(i), readers[r][i]);
    // the plant's output name of sensor r (aeroelastic_plant names an unnamed sensor y[r])
    const std::string from = p.sensors[r].name.empty() ? ase::detail::indexed("y", Eigen::Index(r)) : p.sensors[r].name;
    w.fixed.push_back({from, split + ".u"});
  }
  w.control = cs.assemble();
  w.options.outputs = outputs;
  return w;
}

namespace detail {
// the problem's names on a vehicle: element outputs as in the model, element states <name>.x1, ...
inline void name_problem_vehicle(const Problem& p, Vehicle<double>& v) {
  if (p.control.empty()) return;
  const size_t np1 = v.yp1.size(), nxp = size_t(v.nxp);
  size_t o = np1, x = nxp;
  for (const ControlElement& e : p.control) {
    for (const std::string& n : e.outputs) v.ss.output_names[o++] = n;
    for (Eigen::Index q = 0; q < e.A.rows(); ++q) v.ss.state_names[x++] = e.name + ".x" + std::to_string(q + 1);
  }
}
}  // namespace detail

/// \brief The gain-open vehicle (4.28)-(4.29), (7.8) of the problem: gain_open_vehicle()
/// with the problem's ControlWiring on its augmented plant (inputs u_v the actuator
/// commands) or, for a problem without actuators, on its aeroelastic plant (inputs u_v the
/// surface motions [δ; δ̇; δ̈], none without control surfaces). States [plant; element
/// states in element order], outputs y_v the element outputs (or the sensors when there are
/// no elements, named as the model names them); the gust columns in Bw, Cw.
/// \tparam Plant AugmentedPlant<double> or AeroelasticPlant<double>
template <class Plant>
Vehicle<double> problem_vehicle(const Problem& p, const Plant& plant) {
  const ControlWiring w = control_wiring(p);
  Vehicle<double> v = gain_open_vehicle(plant, w.control, w.fixed, w.options);
  detail::name_problem_vehicle(p, v);
  return v;
}

namespace detail {
// [A, [Bu Bw]; C, [Du Dw]] with nu command columns; an empty Bu / Du stands for zeros
// (the command columns of a derivative that does not depend on the structure)
template <class = void>
StateSpace<double> with_gust_columns(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                                     const Eigen::MatrixXd& Bw, const Eigen::MatrixXd& C,
                                     const Eigen::MatrixXd& Du, const Eigen::MatrixXd& Dw, Eigen::Index nu) {
  StateSpace<double> s;
  s.A = A;
  s.B.setZero(A.rows(), nu + Bw.cols());
  if (Bu.size() > 0) s.B.leftCols(nu) = Bu;
  if (Bw.size() > 0) s.B.rightCols(Bw.cols()) = Bw;
  s.C = C;
  s.D.setZero(C.rows(), nu + Dw.cols());
  if (Du.size() > 0) s.D.leftCols(nu) = Du;
  if (Dw.size() > 0) s.D.rightCols(Dw.cols()) = Dw;
  return s;
}
}  // namespace detail

/// \brief A vehicle as one system with its gust inputs: inputs [u_v; w_G; ẇ_G],
/// B = [B_v B_vw], D = [D_v C_Gv] (7.8).
template <class = void>
StateSpace<double> vehicle_system(const Vehicle<double>& v) {
  StateSpace<double> s = detail::with_gust_columns(v.ss.A, v.ss.B, v.Bw, v.ss.C, v.ss.D, v.Cw, v.ss.B.cols());
  s.state_names = v.ss.state_names;
  s.input_names = v.ss.input_names;
  for (const std::string& n : v.gust_input_names) s.input_names.push_back(n);
  s.output_names = v.ss.output_names;
  return s;
}

/// \brief vehicle_system() of a vehicle derivative (statespace/derivatives.hpp): ∂A_v,
/// [∂B_v ∂B_vw], ∂C_v, [∂D_v ∂C_Gv] (∂B_v = ∂D_v = 0 on the augmented plant).
template <class = void>
StateSpace<double> vehicle_system(const Vehicle<double>& v, const VehicleDerivative<double>& d) {
  return detail::with_gust_columns(d.dA, d.dB, d.dBw, d.dC, d.dD, d.dCw, v.ss.B.cols());
}

/// \brief The plant's derivative as a system with the plant's inputs [commands; w_G; ẇ_G]
/// (the plant part of vehicle_derivative(): every sensor row).
template <class = void>
StateSpace<double> plant_derivative_system(const Vehicle<double>& v, const VehicleDerivative<double>& d) {
  const PlantDerivative<double>& p = d.plant;
  return detail::with_gust_columns(p.dA, p.dB, p.dBw, p.dC, p.dD, p.dCw, v.nc);
}

/// \brief The vehicle (plant + actuators (4.14) + control elements) at `fc` on structure
/// `g` as one system with its gust inputs: vehicle_system(problem_vehicle(...)).
template <class = void>
StateSpace<double> vehicle_at(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                              const rfa::FitResult<double>& fit, const FlightCondition& fc) {
  const AeroelasticPlant<double> pl = plant_at(p, g, fit, fc);
  if (p.actuators.empty()) return vehicle_system(problem_vehicle(p, pl));
  return vehicle_system(problem_vehicle(p, augmented_plant(pl, p.actuators)));
}

/// \brief Positive-feedback closed loop (4.33) of a vehicle on its first nc inputs (the
/// actuator commands; the gust columns stay open): the library kernel ase::closed_loop,
/// status ill_posed (every matrix empty) when I - D G fails its well-posedness test.
template <class = void>
ClosedLoop<double> vehicle_closed_loop(const StateSpace<double>& v, const Eigen::MatrixXd& G, Eigen::Index nc) {
  return closed_loop(v.A, v.B.leftCols(nc), v.C, v.D.leftCols(nc), G);
}

/// \brief The closed-loop flutter sweep: the vehicle `vehicle_at(fc)` closed by `gains` on
/// its first nc inputs at every sweep velocity. An ill-posed closed loop is never swept, nor
/// the open loop in its place: status ill_posed with the (lowest) velocity where the kernel
/// said so and its message, the sweep conditions, no roots and no crossings.
/// `vehicle_at` must be safe to call from several threads when options.threads > 1.
/// \param condition flight condition of a velocity; \param tick progress, once per evaluation
template <class VehicleAt, class Condition, class Tick>
flutter::FlutterSweep closed_loop_sweep(VehicleAt&& vehicle_at, const Eigen::MatrixXd& gains, Eigen::Index nc,
                                        flutter::SweepCase sc, Condition&& condition, Tick&& tick,
                                        const flutter::SweepOptions& options = {}) {
  using VectorXd = ase::detail::dependent<VehicleAt, Eigen::VectorXd>;
  using MatrixXd = ase::detail::dependent<VehicleAt, Eigen::MatrixXd>;
  sc.loop = flutter::Loop::closed;
  const VectorXd V = flutter::sweep_velocities(sc.velocities, sc.n_dev);
  double ill_at = 0.0;  // lowest velocity where the loop is ill posed (0: none)
  std::string why;
  std::mutex mutex;
  const ClosedLoop<double> cl0 = vehicle_closed_loop(vehicle_at(condition(V(0))), gains, nc);
  flutter::FlutterSweep out;
  if (!cl0.ok()) {
    ill_at = V(0);
    why = cl0.message;
  } else {
    const Eigen::Index n = cl0.A.rows();
    out = flutter::flutter_sweep(
        [&](const FlightCondition& fc) {
          tick();
          ClosedLoop<double> cl = vehicle_closed_loop(vehicle_at(fc), gains, nc);
          if (cl.ok()) return MatrixXd(std::move(cl.A));
          {
            std::lock_guard<std::mutex> lock(mutex);
            if (ill_at == 0.0 || fc.velocity < ill_at) {
              ill_at = fc.velocity;
              why = cl.message;
            }
          }
          // not finite: the sweep marks this point and does not eigen-solve it
          return MatrixXd(MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN()));
        },
        sc, options);
  }
  if (ill_at > 0.0) {
    flutter::FlutterSweep ill;
    ill.loop = flutter::Loop::closed;
    for (Eigen::Index k = 0; k < V.size(); ++k) ill.conditions.push_back(condition(V(k)));
    ill.status = Status::ill_posed;
    ill.message = "the closed loop is ill posed at V = " + detail::number(ill_at) + ", not swept: " + why;
    return ill;
  }
  return out;
}

/// \brief One linear system with the split inputs [u (nc columns); w (2 columns)]: the
/// gain-open vehicle with the rows the gains read (Cv, Dv) and response rows (Cz, Dz).
struct GustPlantMatrices {
  Eigen::MatrixXd A, B;    ///< n x n, n x (nc + 2)
  Eigen::MatrixXd Cv, Dv;  ///< rows read by the gains (ny x n, ny x (nc + 2))
  Eigen::MatrixXd Cz, Dz;  ///< response rows (nz x n, nz x (nc + 2))
};

/// \brief The system the gust filter drives, x' = A x + Bw [w; w'], z = C x + CG [w; w']:
/// the loop u = G y closed by the kernel (4.33) with the gust columns (7.9):
/// Abar = A + Bc K Cv, Bbar_w = Bw + Bc K Dvw, C_R = Cz + Dzc K Cv, C_GR = Dzw + Dzc K Dvw
/// with K = G (I - Dc G)^-1.
struct GustLoop {
  Eigen::MatrixXd A, Bw, C, CG;  ///< empty when ill_posed
  Eigen::MatrixXd K;             ///< G (I - Dc G)^-1, empty for the open loop
  bool closed = false;
  bool ill_posed = false;        ///< I - Dc G fails the kernel's well-posedness test
  std::string message;           ///< why, when ill_posed
  ClosedLoop<double> loop;       ///< the kernel's closed loop of (A, Bc, Cv, Dc) (closed only)
};

/// \brief Closes u = G y (G empty: open loop) with the kernel; nc = number of u columns.
template <class Defer = void>
GustLoop gust_loop(const GustPlantMatrices& m, const Eigen::MatrixXd& G, Eigen::Index nc) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  GustLoop r;
  const Eigen::Index nw = m.B.cols() - nc;
  r.A = m.A;
  r.Bw = m.B.rightCols(nw);
  r.C = m.Cz;
  r.CG = m.Dz.rightCols(nw);
  if (G.size() == 0) return r;
  r.closed = true;
  r.loop = closed_loop(m.A, m.B.leftCols(nc), m.Cv, m.Dv.leftCols(nc), G);
  if (!r.loop.ok()) {  // never hand back the open loop in its place
    r.ill_posed = true;
    r.message = r.loop.message;
    r.A.resize(0, 0);
    r.Bw.resize(0, 0);
    r.C.resize(0, 0);
    r.CG.resize(0, 0);
    return r;
  }
  r.K = r.loop.K;
  const MatrixXd KC = r.K * m.Cv, KD = r.K * m.Dv.rightCols(nw);
  r.A = r.loop.A;
  r.Bw.noalias() += r.loop.BGL * m.Dv.rightCols(nw);
  r.C.noalias() += m.Dz.leftCols(nc) * KC;
  r.CG.noalias() += m.Dz.leftCols(nc) * KD;
  return r;
}

/// \brief Derivative of gust_loop() in the direction d (same shapes as m): the kernel's
/// closed_loop_matrix_derivative for Abar and closed_loop_gain_factor_derivative for dK.
template <class Defer = void>
GustLoop gust_loop_derivative(const GustPlantMatrices& m, const GustLoop& loop, const GustPlantMatrices& d,
                              Eigen::Index nc) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  GustLoop r;
  const Eigen::Index nw = m.B.cols() - nc;
  r.A = d.A;
  r.Bw = d.B.rightCols(nw);
  r.C = d.Cz;
  r.CG = d.Dz.rightCols(nw);
  if (!loop.closed) return r;
  const MatrixXd& K = loop.K;
  const MatrixXd dDc = d.Dv.leftCols(nc);
  const MatrixXd dK = closed_loop_gain_factor_derivative(loop.loop, dDc, MatrixXd());
  const MatrixXd Cv = m.Cv, Dw = m.Dv.rightCols(nw), dCv = d.Cv, dDw = d.Dv.rightCols(nw);
  const MatrixXd KC = K * Cv, KD = K * Dw;
  const MatrixXd dKC = dK * Cv + K * dCv, dKD = dK * Dw + K * dDw;
  r.A = closed_loop_matrix_derivative(loop.loop, d.A, MatrixXd(d.B.leftCols(nc)), dCv, dDc,
                                      MatrixXd());
  r.Bw.noalias() += d.B.leftCols(nc) * KD + m.B.leftCols(nc) * dKD;
  r.C.noalias() += d.Dz.leftCols(nc) * KC + m.Dz.leftCols(nc) * dKC;
  r.CG.noalias() += d.Dz.leftCols(nc) * KD + m.Dz.leftCols(nc) * dKD;
  r.closed = true;
  return r;
}

/// \brief The vehicle at V with the section-load rows (7.22) the gust results report
/// appended to its outputs (w_G, w_G' are inputs here): what the program exports.
struct VehicleExport {
  StateSpace<double> vehicle;            ///< C, D: the rows the gains read, then the load rows
  std::vector<std::string> output_names;  ///< feedback outputs, then the loads
  Eigen::Index feedback_outputs = 0;
  Eigen::Index load_outputs = 0;
};

namespace detail {

inline std::string status_text(const char* what, Status s, const std::string& msg) {
  return std::string(what) + ": status " + to_string(s) + (msg.empty() ? "" : ": " + msg);
}

/// Serializes the progress callback (the sweeps may tick from several threads).
class Stage {
 public:
  Stage(const ProgressCallback& cb, std::string name, long total = 0) : cb_(cb), name_(std::move(name)), total_(total) {
    emit(ProgressEvent::Kind::begin, "");
  }
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;
  ~Stage() { done(); }
  void tick(const std::string& message = "") {
    if (!cb_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    ++n_;
    emit(ProgressEvent::Kind::step, message);
  }
  void done(const std::string& summary = "") {
    if (finished_) return;
    finished_ = true;
    emit(ProgressEvent::Kind::end, summary);
  }

 private:
  const ProgressCallback& cb_;
  std::string name_;
  long total_, n_ = 0;
  bool finished_ = false;
  std::mutex mutex_;
  void emit(ProgressEvent::Kind k, const std::string& msg) {
    if (!cb_) return;
    ProgressEvent e;
    e.kind = k;
    e.stage = name_;
    e.step = n_;
    e.total = total_;
    e.fraction = k == ProgressEvent::Kind::end ? 1.0 : total_ > 0 ? std::min(1.0, double(n_) / double(total_)) : 0.0;
    e.message = msg;
    cb_(e);
  }
};

/// Refuses a sweep whose roots and eigenvectors would exceed the memory limit.
inline void check_sweep_memory(long points, Eigen::Index states, double max_gib, const char* what) {
  const double bytes = 16.0 * double(states) * double(states) * double(points);
  if (bytes > max_gib * 1073741824.0) {
    char b[480];
    std::snprintf(b, sizeof b,
                  "model.flight: the %s sweep of %ld points with %ld states would hold %.3g GiB of roots and "
                  "eigenvectors (16 n^2 bytes per point); the limit is %g GiB (--max-sweep-memory): use fewer "
                  "velocities or a smaller n_dev, or fewer aerodynamic states",
                  what, points, long(states), bytes / 1073741824.0, max_gib);
    throw invalid_input(b);
  }
}

inline std::optional<double> first_speed(const flutter::FlutterSweep& s) {
  const Eigen::Index i = s.first(flutter::CrossingKind::flutter);
  if (i < 0) return std::nullopt;
  return s.crossings[size_t(i)].speed();
}
inline std::optional<double> first_frequency(const flutter::FlutterSweep& s) {
  const Eigen::Index i = s.first(flutter::CrossingKind::flutter);
  if (i < 0) return std::nullopt;
  return s.crossings[size_t(i)].omega();
}
inline double or_nan(const std::optional<double>& x) {
  return x ? *x : std::numeric_limits<double>::quiet_NaN();
}
inline std::optional<double> finite_or_empty(double x) {
  return std::isfinite(x) ? std::optional<double>(x) : std::nullopt;
}

struct SweepPair {
  flutter::FlutterSweep open, closed;
  bool has_closed = false;
};

/// The open-loop (unless closed_only) and, with gains, the closed-loop sweeps of `fit` on `g`.
template <class Defer = void>
SweepPair sweeps(const Problem& p, const rfa::FitResult<double>& fit, const modal::GeneralizedMatrices<double>& g,
                 const AnalysisOptions& opt, const ProgressCallback& progress, const std::string& tag,
                 bool closed_only = false) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  SweepPair out;
  flutter::SweepCase sc = sweep_case(p);
  flutter::SweepOptions so;
  so.threads = opt.threads;
  const long points = long(flutter::sweep_velocities(sc.velocities, sc.n_dev).size());
  const FlightCondition c0 = condition(p, sc.velocities(0));
  if (!closed_only) {
    check_sweep_memory(points, plant_at(p, g, fit, c0).ss.A.rows(), opt.max_sweep_gib, "open-loop");
    Stage bar(progress, "flutter open loop" + tag, points);
    sc.loop = flutter::Loop::open;
    out.open = flutter::flutter_sweep(
        [&](const FlightCondition& fc) {
          bar.tick();
          return MatrixXd(plant_at(p, g, fit, fc).ss.A);
        },
        sc, so);
  }
  if (p.gains.size() > 0) {
    const Eigen::Index nc = Eigen::Index(p.actuators.size());
    check_sweep_memory(points, vehicle_at(p, g, fit, c0).A.rows(), opt.max_sweep_gib, "closed-loop");
    Stage bar(progress, "flutter closed loop" + tag, points);
    out.closed = closed_loop_sweep([&](const FlightCondition& fc) { return vehicle_at(p, g, fit, fc); }, p.gains, nc,
                                   sc, [&](double V) { return condition(p, V); }, [&] { bar.tick(); }, so);
    out.has_closed = true;
  }
  return out;
}

/// Options of validated_flutter() from the problem.
inline ValidatedFlutterOptions validation_options(const Problem& p, int threads) {
  const FlutterValidation& v = p.validation;
  ValidatedFlutterOptions o;
  o.speed_tolerance = v.speed_tolerance;
  o.frequency_tolerance = v.frequency_tolerance;
  o.min_lags = v.min_lags;
  o.max_lags = v.max_lags;
  o.optimize_roots = v.optimize_roots;
  o.match_at_flutter = v.match_at_flutter;
  o.design_fraction = v.design_fraction;
  o.weighting = v.weighting;
  o.minimum_state.max_iterations = p.fit.max_iterations;
  o.sweep.threads = threads;
  // the model's steady match (3.17) holds for every column (Q_hh ones also match at k_f)
  if (p.fit.steady_match) {
    rfa::TermConstraint c;
    c.steady = true;
    o.fit.constraints.default_set = c;
  }
  return o;
}

/// The loop's status, first onset and instability from the first velocity.
inline LoopFlutter loop_result(flutter::FlutterSweep s, const char* name, std::vector<Finding>& findings,
                               const std::optional<double>& first, const std::optional<double>& first_frequency) {
  LoopFlutter r;
  r.initial = flutter::initial_instability(s);
  const flutter::InitialInstability& u = r.initial;
  r.status = s.status;
  r.message = s.message;
  if (u.unstable && (r.status == Status::ok || r.status == Status::no_crossing)) {
    r.status = Status::unstable;
    const std::string range = "unstable from the first velocity " + number(u.velocity) +
                              (u.to_end ? std::string(" to the end of the sweep") : " up to " + number(u.until)) +
                              " (" + std::to_string(u.branches.size()) + " unstable branch" +
                              (u.branches.size() == 1 ? "" : "es") + ")";
    r.message = range + (r.message.empty() ? "" : "; " + r.message);
  }
  r.first_flutter_velocity = first;
  r.first_flutter_frequency = first_frequency;
  r.sweep = std::move(s);
  if (r.status != Status::ok && r.status != Status::no_crossing)
    findings.push_back({Finding::Kind::numerical, r.status,
                        status_text((std::string("flutter.") + name).c_str(), r.status, r.message)});
  return r;
}

/// The flutter onset of `s` nearest to (V0, w0), relative distance in speed plus frequency.
inline double nearest_onset_speed(const flutter::FlutterSweep& s, double V0, double w0) {
  double best = std::numeric_limits<double>::quiet_NaN(), d = std::numeric_limits<double>::infinity();
  for (const flutter::Crossing& c : s.crossings) {
    if (c.kind != flutter::CrossingKind::flutter || !c.onset) continue;
    const double e = std::abs(c.speed() - V0) / V0 + (w0 > 0 ? std::abs(c.omega() - w0) / w0 : 0.0);
    if (e < d) {
      d = e;
      best = c.speed();
    }
  }
  return best;
}

/// The eigenvalues of Mhh^-1 Khh (the natural frequencies squared; empty without modes).
template <class Defer = void>
Eigen::VectorXcd natural_frequency_squares(const modal::GeneralizedMatrices<double>& g) {
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  if (g.Mhh.rows() == 0) return VectorXcd();
  return MatrixXd(g.Mhh.partialPivLu().solve(g.Khh)).eigenvalues();
}

/// The highest natural frequency sqrt(max eig(Mhh^-1 Khh)) of the structure (0 if none).
template <class Defer = void>
double highest_natural_frequency(const modal::GeneralizedMatrices<double>& g) {
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  const VectorXcd ev = natural_frequency_squares(g);
  double m = 0.0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) m = std::max(m, ev(i).real());
  return std::sqrt(m);
}

/// Modes without stiffness (rigid-body modes): eigenvalues of Mhh^-1 Khh at most 1e-8
/// of the largest (all of them when the largest is 0).
template <class Defer = void>
Eigen::Index rigid_body_mode_count(const modal::GeneralizedMatrices<double>& g) {
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  const VectorXcd ev = natural_frequency_squares(g);
  double top = 0.0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) top = std::max(top, std::abs(ev(i)));
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) n += std::abs(ev(i)) <= 1e-8 * top;
  return n;
}

/// What one gust evaluation needs besides the structure.
struct GustSetup {
  gust::FilterKind kind = gust::FilterKind::dryden;
  gust::GustParams params;
  StateSpace<double, Eigen::Dynamic, 1, 2> filter;
  std::vector<Eigen::Index> sensor_rows;   // selected sensors (rows of the plant)
  std::vector<Eigen::Index> control_rows;  // selected control outputs (rows of the vehicle)
  std::vector<std::string> names;          // sensors, control outputs, then section loads
  bool loads = false;
};

template <class = void>
GustSetup gust_setup(const Problem& p) {
  const GustRequest& gs = *p.gust;
  ASE_THROW_UNLESS(p.table.ng == 1, "model.gust: the gust analysis needs exactly one gust column in the "
                                    "aerodynamics (aero.ng = 1, or typical_section.gust = true); found ng = "
                                        << p.table.ng);
  {
    const char* where = "ase::analysis::analyze";
    const Eigen::Index nh = p.table.nh;
    std::vector<bool> seen(std::size_t(std::max<Eigen::Index>(nh, 0)), false);
    for (std::size_t i = 0; i < gs.delete_modes.size(); ++i) {
      const Eigen::Index m = gs.delete_modes[i];
      ASE_THROW_UNLESS(m >= 0 && m < nh, where << ": argument 'p.gust.delete_modes[" << i
                                               << "]' must be a mode index in [0, " << nh << "); found " << m);
      ASE_THROW_UNLESS(!seen[std::size_t(m)], where << ": argument 'p.gust.delete_modes[" << i << "]' = " << m
                                                    << " must not repeat an earlier entry");
      seen[std::size_t(m)] = true;
      // (7.23)-(7.24) delete the displacement of a mode that nothing depends on: no
      // structural stiffness and no aerodynamic stiffness (Re Q at the lowest tabulated k)
      const Eigen::MatrixXd& K = p.structure.Khh;
      const double ks = K.size() ? K.cwiseAbs().maxCoeff() : 0.0;
      if (K.rows() == nh && K.cols() == nh && ks > 0) {
        const double km = std::max(K.col(m).cwiseAbs().maxCoeff(), K.row(m).cwiseAbs().maxCoeff());
        ASE_THROW_UNLESS(km <= 1e-8 * ks, "model.gust.rigid_body.delete_modes[" << i << "] (" << where
                                              << ": argument 'p.gust.delete_modes[" << i << "]') = " << m
                                              << ": mode " << m << " has structural stiffness (largest |Khh| entry of "
                                                 "its row and column "
                                              << km << ", " << km / ks
                                              << " of the largest; at most 1e-8 for a rigid-body mode): only modes "
                                                 "without stiffness may be deleted (Eqs. 7.23-7.24)");
      }
      if (!p.table.Q.empty() && p.table.Q[0].rows() >= nh && p.table.Q[0].cols() >= nh) {
        const Eigen::MatrixXd q0 = p.table.Q[0].topLeftCorner(nh, nh).real();
        const double qs = q0.cwiseAbs().maxCoeff(), qm = q0.col(m).cwiseAbs().maxCoeff();
        ASE_THROW_UNLESS(!(qm > 1e-3 * qs), "model.gust.rigid_body.delete_modes[" << i << "] (" << where
                                                << ": argument 'p.gust.delete_modes[" << i << "]') = " << m
                                                << ": mode " << m << " has aerodynamic stiffness (largest |Re Q| of "
                                                   "its column at k = "
                                                << p.table.k(0) << ": " << qm << ", " << qm / qs
                                                << " of the largest; at most 1e-3 for a deleted mode): only modes "
                                                   "without stiffness may be deleted (Eqs. 7.23-7.24)");
      }
    }
    ASE_THROW_UNLESS(gs.zero_root_mode >= -1 && gs.zero_root_mode < nh,
                     where << ": argument 'p.gust.zero_root_mode' must be -1 (none) or a mode index in [0, " << nh
                           << "); found " << gs.zero_root_mode);
    ASE_THROW_UNLESS(gs.zero_root_mode < 0 || !seen[std::size_t(gs.zero_root_mode)],
                     where << ": argument 'p.gust.zero_root_mode' = " << gs.zero_root_mode
                           << " must not be one of p.gust.delete_modes (its displacement is the theta state kept)");
    ASE_THROW_UNLESS(std::isfinite(gs.zero_root_tol) && gs.zero_root_tol > 0,
                     where << ": argument 'p.gust.zero_root_tol' must be positive; found " << gs.zero_root_tol);
  }
  GustSetup u;
  u.kind = gs.filter;
  u.params.sigma = gs.sigma;
  u.params.scale_length = gs.scale_length;
  u.params.velocity = gs.velocity;
  u.params.lowpass = gs.lowpass;
  if (!(u.params.lowpass > 0)) {
    const double w = highest_natural_frequency(p.structure);
    // no elastic mode: fall back on the reduced frequency k = 10 at this speed
    u.params.lowpass = 10.0 * (w > 0 ? w : gs.velocity / p.table.semichord);
  }
  u.filter = gust::gust_filter(u.kind, u.params);
  auto pick = [&](const std::string& n) {
    for (size_t r = 0; r < p.sensors.size(); ++r)
      if (p.sensors[r].name == n) {
        u.sensor_rows.push_back(Eigen::Index(r));
        return;
      }
    Eigen::Index j = 0;
    for (const ControlElement& e : p.control)
      for (const std::string& o : e.outputs) {
        if (o == n) {
          u.control_rows.push_back(j);
          return;
        }
        ++j;
      }
  };
  if (gs.outputs.empty()) {
    for (const Sensor& s : p.sensors) pick(s.name);
    for (const ControlElement& e : p.control)
      for (const std::string& o : e.outputs) pick(o);
  } else {
    for (const std::string& n : gs.outputs) pick(n);
  }
  for (Eigen::Index r : u.sensor_rows) u.names.push_back(p.sensors[size_t(r)].name);
  {
    std::vector<std::string> cn;
    for (const ControlElement& e : p.control)
      for (const std::string& o : e.outputs) cn.push_back(o);
    for (Eigen::Index j : u.control_rows) u.names.push_back(cn[size_t(j)]);
  }
  u.loads = p.section_loads && p.table.nl > 0;
  if (u.loads)
    for (Eigen::Index l = 0; l < p.table.nl; ++l) {
      const size_t r = size_t(p.table.nh + l);
      u.names.push_back(r < p.table.row_names.size() ? p.table.row_names[r] : "load" + std::to_string(l));
    }
  return u;
}

/// Response rows [sensors; control outputs] of P (plant or augmented plant) and its vehicle v.
template <class = void>
void response_rows(const GustSetup& u, const StateSpace<double>& P, const StateSpace<double>& v, Eigen::MatrixXd& Cz,
                   Eigen::MatrixXd& Dz) {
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

/// The reduction (7.23)-(7.24) of a request: mode i's displacement is state i of x_1.
inline gust::Reduction rigid_body_reduction(const GustRequest& g) {
  gust::Reduction r;
  r.remove_states = g.delete_modes;
  r.eliminate_zero_root = g.zero_root_mode >= 0;
  r.zero_root_state = g.zero_root_mode;
  r.zero_root_tol = g.zero_root_tol;
  return r;
}

/// One evaluation of the gust pipeline on a structure (7.20)-(7.22), (7.26)-(7.28).
struct GustEval {
  AeroelasticPlant<double> plant;
  bool augmented = false;
  StateSpace<double> P, v;  // plant or augmented plant; gain-open vehicle with its gust columns
  Vehicle<double> vehicle;  // the gain-open vehicle (4.28)-(4.29), (7.8)
  GustPlantMatrices m;
  GustLoop loop;
  Eigen::Index ncu = 0;  // columns of u
  gust::GustSystem<double> sys;      // (7.20)-(7.22)
  gust::ReducedSystem<double> red;   // (7.24) when p.gust->reduces()
  bool reduced = false;
  gust::GustResponse<double> resp;   // of the analysed system (analysed())
  FlightCondition fc;
  /// The system whose covariance is computed: (7.24) if reduced, else (7.20)-(7.22).
  const gust::GustSystem<double>& analysed() const noexcept { return reduced ? red.system : sys; }
  Status status = Status::ok;
  std::string message;
};

template <class Defer = void>
GustEval gust_eval(const Problem& p, const rfa::FitResult<double>& f, const modal::GeneralizedMatrices<double>& g,
                   const GustSetup& u) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  GustEval e;
  e.fc = condition(p, p.gust->velocity);
  e.plant = plant_at(p, g, f, e.fc);
  e.augmented = !p.actuators.empty();
  if (e.augmented) {
    const AugmentedPlant<double> a = augmented_plant(e.plant, p.actuators);
    e.P = a.ss;
    e.vehicle = problem_vehicle(p, a);
  } else {
    e.P = e.plant.ss;
    e.vehicle = problem_vehicle(p, e.plant);
  }
  e.v = vehicle_system(e.vehicle);
  e.ncu = e.v.B.cols() - 2;  // the last two inputs are w_G and its derivative
  e.m.A = e.v.A;
  e.m.B = e.v.B;
  e.m.Cv = e.v.C;
  e.m.Dv = e.v.D;
  response_rows(u, e.P, e.v, e.m.Cz, e.m.Dz);
  e.loop = gust_loop(e.m, p.gains, e.ncu);
  if (e.loop.ill_posed) {
    e.status = Status::ill_posed;
    e.message = "the closed loop is ill posed: " + e.loop.message;
    return e;
  }
  e.sys = gust::augment(e.loop.A, e.loop.Bw, e.loop.C, e.loop.CG, u.filter);
  if (u.loads) {
    gust::LoadLayout lay;
    const Eigen::Index nh = e.plant.nh;
    lay.xi = 0;
    lay.xi_dot = nh;
    lay.xa = 2 * nh;
    lay.delta = e.augmented && e.plant.nc > 0 ? e.plant.ss.states() : -1;
    lay.xg = e.v.A.rows();
    const MatrixXd L = gust::section_load_rows(f.approximation, g.MLh, g.MLc, e.fc.dynamic_pressure(),
                                                      e.fc.velocity, e.fc.semichord, lay, e.sys.A, u.filter.C);
    MatrixXd C(e.sys.C.rows() + L.rows(), e.sys.states());
    C << e.sys.C, L;
    e.sys.C = C;
  }
  e.sys.output_names = u.names;
  if (p.gust->reduces()) {
    e.red = gust::reduce(e.sys, rigid_body_reduction(*p.gust));
    e.reduced = true;
    if (e.red.status != Status::ok) {
      e.status = e.red.status;
      e.message = "the rigid-body reduction (7.23)-(7.24): " + e.red.message;
      return e;
    }
  }
  e.resp = gust::analyze(e.analysed());
  e.status = e.resp.status;
  e.message = e.resp.message;
  if (e.status == Status::unstable)
    e.message += p.gust->reduces()
                     ? " (after the rigid-body reduction 7.23-7.24: a closed loop unstable at this speed, or a "
                       "rigid-body zero root not removed, has no finite RMS)"
                     : " (no rigid-body reduction was requested, Eqs. 7.23-7.24: a model with rigid-body modes "
                       "needs gust.rigid_body, or the closed loop is unstable at this speed; no finite RMS)";
  return e;
}

/// d[A_1] and d[C_1] of (7.20)-(7.22) for a structural design variable: d A_p^(2) (4.36)
/// expanded into the plant rows, through the vehicle and the closed loop, the gust filter
/// (constant) and the load rows.
template <class Defer = void>
void gust_system_derivative(const Problem& p, const rfa::FitResult<double>& f, const GustSetup& u, const GustEval& e,
                            const DesignVariable& d, Eigen::MatrixXd& dA1, Eigen::MatrixXd& dC1) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  const Eigen::Index nh = e.plant.nh;
  const MatrixXd dK = d.dK.size() ? d.dK : MatrixXd::Zero(nh, nh);
  const MatrixXd dM = d.dM.size() ? d.dM : MatrixXd::Zero(nh, nh);
  const MatrixXd dAp2 = plant_derivative(e.plant, dK, dM, MatrixXd(), d.dB);
  // the library's vehicle derivative (4.36)-(4.38), (7.8), with the plant's (sensor rows)
  const VehicleDerivative<double> vd = vehicle_derivative(e.vehicle, dAp2);
  const StateSpace<double> dP = plant_derivative_system(e.vehicle, vd);
  const StateSpace<double> dv = vehicle_system(e.vehicle, vd);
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
    const MatrixXd W = q * bb * bb / (V * V) * f.approximation.ALh(2) + p.structure.MLh;
    dC1.bottomRows(e.sys.outputs() - nz) = -W * dA1.middleRows(nh, nh);
  }
}

}  // namespace detail

/// \brief The vehicle of the problem at velocity V with the section-load rows (7.22) the
/// gust results report (w_G, w_G' are inputs: x_1 = [x; inputs], A_1 = [A B; 0 0]).
template <class Defer = void>
VehicleExport vehicle_export(const Problem& p, const rfa::FitResult<double>& fit, double V) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  ASE_THROW_UNLESS(std::isfinite(V) && V > 0,
                   "ase::analysis::vehicle_export: argument 'V' must be a positive velocity; found " << V);
  const FlightCondition fc = condition(p, V);
  const StateSpace<double> v = vehicle_at(p, p.structure, fit, fc);
  VehicleExport out;
  out.output_names = v.output_names;
  MatrixXd CL(0, v.A.rows()), DL(0, v.B.cols());
  if (p.section_loads && p.table.nl > 0) {
    const AeroelasticPlant<double> pl = plant_at(p, p.structure, fit, fc);
    const Eigen::Index n = v.A.rows(), m = v.B.cols(), nh = pl.nh;
    MatrixXd Z = MatrixXd::Zero(n + m, n + m);
    Z.topLeftCorner(n, n) = v.A;
    Z.topRightCorner(n, m) = v.B;
    gust::LoadLayout lay;
    lay.xi = 0;
    lay.xi_dot = nh;
    lay.xa = 2 * nh;
    lay.delta = !p.actuators.empty() && pl.nc > 0 ? pl.ss.states() : -1;
    lay.xg = n + m - 2 * pl.ng;  // the last inputs are w_G, w_G' (ng = 1) or absent
    const MatrixXd Cg = pl.ng > 0 ? MatrixXd(MatrixXd::Identity(2, 2)) : MatrixXd();
    const MatrixXd L = gust::section_load_rows(fit.approximation, p.structure.MLh, p.structure.MLc,
                                                      fc.dynamic_pressure(), fc.velocity, fc.semichord, lay, Z, Cg);
    CL = L.leftCols(n);
    DL = L.rightCols(m);
    for (Eigen::Index l = 0; l < p.table.nl; ++l) {
      const size_t r = size_t(p.table.nh + l);
      out.output_names.push_back(r < p.table.row_names.size() ? p.table.row_names[r] : "load" + std::to_string(l));
    }
  }
  out.feedback_outputs = v.C.rows();
  out.load_outputs = CL.rows();
  out.vehicle = v;
  out.vehicle.C.resize(v.C.rows() + CL.rows(), v.A.rows());
  out.vehicle.D.resize(v.C.rows() + CL.rows(), v.B.cols());
  out.vehicle.C << v.C, CL;
  out.vehicle.D << v.D, DL;
  out.vehicle.output_names = out.output_names;
  return out;
}

namespace detail {

/// The system matrix of a loop at V on structure g: the plant's A (4.5) (open) or the
/// closed loop (4.33) of the vehicle (empty when ill posed).
template <class Defer = void>
Eigen::MatrixXd loop_matrix(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                            const rfa::FitResult<double>& fit, double V, bool closed) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  const FlightCondition fc = condition(p, V);
  if (!closed) return plant_at(p, g, fit, fc).ss.A;
  ClosedLoop<double> cl = vehicle_closed_loop(vehicle_at(p, g, fit, fc), p.gains, Eigen::Index(p.actuators.size()));
  return cl.ok() ? MatrixXd(std::move(cl.A)) : MatrixXd();
}

}  // namespace detail

/// \brief ∂A/∂v of the open-loop plant matrix (4.36) or of the closed loop (through the
/// vehicle and the kernel's derivative (4.34)) for a structural design variable, at V.
template <class Defer = void>
Eigen::MatrixXd loop_matrix_derivative(const Problem& p, const rfa::FitResult<double>& fit, double V, bool closed,
                                       const DesignVariable& d) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  const FlightCondition fc = condition(p, V);
  const AeroelasticPlant<double> pl = plant_at(p, p.structure, fit, fc);
  const Eigen::Index nh = pl.nh;
  const MatrixXd dK = d.dK.size() ? d.dK : MatrixXd::Zero(nh, nh);
  const MatrixXd dM = d.dM.size() ? d.dM : MatrixXd::Zero(nh, nh);
  const MatrixXd dAp2 = plant_derivative(pl, dK, dM, MatrixXd(), d.dB);
  if (!closed) {
    const Eigen::Index nx = pl.ss.A.rows();
    MatrixXd dA = MatrixXd::Zero(nx, nx);
    dA.middleRows(nh, nh) = dAp2.leftCols(nx);
    return dA;
  }
  // closed: the library's vehicle (on the augmented plant: gains need actuators), its
  // derivative (4.38) and the kernel's closed-loop derivative (4.34)
  ASE_THROW_UNLESS(p.gains.size() > 0 && !p.actuators.empty(),
                   "ase::analysis::loop_matrix_derivative: the closed loop needs 'problem.gains' and actuators; found "
                       << p.gains.rows() << " x " << p.gains.cols() << " gains, " << p.actuators.size() << " actuators");
  const Vehicle<double> v = problem_vehicle(p, augmented_plant(pl, p.actuators));
  const ClosedLoop<double> cl = closed_loop(v, p.gains);
  if (!cl.ok()) return MatrixXd();
  return closed_loop_derivative(cl, vehicle_derivative(v, dAp2)).dA;
}

/// \brief Analytic dV_f/dv of a flutter onset: on the branch, Re λ(V_f(v), v) = 0, so
/// dV_f/dv = -Re(∂λ/∂v) / Re(∂λ/∂V), both by Eq. (5.18) on the root λ ≈ iω_f of the loop
/// matrix at V_f, with ∂A/∂v analytic (loop_matrix_derivative, (4.36)/(4.34)) and ∂A/∂V by
/// a central difference of the system matrix (step 1e-6 V_f). Empty when the root is not
/// simple or the loop is ill posed. The fit is held fixed (as in the central differences).
template <class Defer = void>
std::optional<double> flutter_speed_derivative(const Problem& p, const rfa::FitResult<double>& fit,
                                               const flutter::Crossing& c, bool closed, const DesignVariable& d) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  const double V = c.speed(), w = c.omega();
  if (!(V > 0) || !(w > 0)) return std::nullopt;
  const MatrixXd A = detail::loop_matrix(p, p.structure, fit, V, closed);
  if (A.size() == 0 || !A.allFinite()) return std::nullopt;
  const Eigen::EigenSolver<MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) return std::nullopt;
  const VectorXcd ev = es.eigenvalues();
  Eigen::Index best = -1;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (ev(i).imag() > 0 && (best < 0 || std::abs(ev(i) - std::complex<double>(0.0, w)) <
                                             std::abs(ev(best) - std::complex<double>(0.0, w))))
      best = i;
  if (best < 0) return std::nullopt;
  const flutter::EigenPair pair = flutter::eigenvectors(A, ev(best), 0);
  if (pair.status != Status::ok) return std::nullopt;
  const double h = 1e-6 * V;
  const MatrixXd Ap = detail::loop_matrix(p, p.structure, fit, V + h, closed);
  const MatrixXd Am = detail::loop_matrix(p, p.structure, fit, V - h, closed);
  const MatrixXd dAv = loop_matrix_derivative(p, fit, V, closed, d);
  if (Ap.size() == 0 || Am.size() == 0 || dAv.size() == 0) return std::nullopt;
  const MatrixXd dAV = (Ap - Am) / (2.0 * h);
  const flutter::EigenvalueSensitivity s = flutter::eigenvalue_sensitivity(pair, {dAV, dAv});
  if (s.status != Status::ok || s.dlambda.size() != 2) return std::nullopt;
  const double den = s.dlambda(0).real();
  if (!(std::abs(den) > 0)) return std::nullopt;
  return detail::finite_or_empty(-s.dlambda(1).real() / den);
}

namespace detail {

/// Checks the problem's data before anything is computed (names the argument).
template <class Defer = void>
void check_problem(const Problem& p, const AnalysisOptions& o) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  constexpr const char* where = "ase::analysis::analyze";
  ASE_THROW_UNLESS(o.threads >= 1, where << ": argument 'options.threads' must be >= 1; found " << o.threads);
  ASE_THROW_UNLESS(o.max_sweep_gib > 0, where << ": argument 'options.max_sweep_gib' must be positive; found "
                                              << o.max_sweep_gib);
  const Eigen::Index nh = p.structure.Mhh.rows();
  ASE_THROW_UNLESS(nh > 0, where << ": argument 'problem.structure.Mhh' must be a non-empty square matrix; found "
                                 << p.structure.Mhh.rows() << " x " << p.structure.Mhh.cols());
  ASE_THROW_UNLESS(p.table.size() > 0 && p.table.nh == nh,
                   where << ": argument 'problem.table' must hold Q(ik) for the " << nh
                         << " structural modes; found " << p.table.size() << " reduced frequencies, nh = "
                         << p.table.nh);
  ASE_THROW_UNLESS(p.velocities.size() >= 1,
                   where << ": argument 'problem.velocities' must hold at least one velocity; found none");
  ASE_THROW_UNLESS(p.density > 0, where << ": argument 'problem.density' must be positive; found " << p.density);
  ASE_THROW_UNLESS(p.n_dev >= 1, where << ": argument 'problem.n_dev' must be >= 1; found " << p.n_dev);
  if (p.gains.size() > 0) {
    ASE_THROW_UNLESS(p.gains.rows() == Eigen::Index(p.actuators.size()),
                     where << ": argument 'problem.gains' must have one row per actuator (" << p.actuators.size()
                           << "); found " << p.gains.rows());
  }
  (void)control_wiring(p);  // the control elements: shapes, the sensors they read
  for (size_t i = 0; i < p.design_variables.size(); ++i) {
    const DesignVariable& d = p.design_variables[i];
    for (const MatrixXd* m : {&d.dK, &d.dM, &d.dB})
      ASE_THROW_UNLESS(m->size() == 0 || (m->rows() == nh && m->cols() == nh),
                       where << ": argument 'problem.design_variables[" << i << "]' ('" << d.name
                             << "') must have nh x nh (" << nh << " x " << nh << ") matrices; found "
                             << m->rows() << " x " << m->cols());
    // the central-difference step: the perturbation h max|dX| / max|X| it makes in the
    // structure must lie in [1e-10, 0.25] (below, the differences are round-off; above,
    // they are not derivatives)
    const double h = d.difference_step();
    ASE_THROW_UNLESS(std::isfinite(h) && h > 0, where << ": argument 'problem.design_variables[" << i << "].step' ('"
                                                      << d.name << "') must be positive and finite; found " << h);
    const double ks = p.structure.Khh.size() ? p.structure.Khh.cwiseAbs().maxCoeff() : 0.0;
    const double ms = p.structure.Mhh.size() ? p.structure.Mhh.cwiseAbs().maxCoeff() : 0.0;
    const double bs = std::max(p.structure.Bhh.size() ? p.structure.Bhh.cwiseAbs().maxCoeff() : 0.0, std::sqrt(ks * ms));
    double rel = -1.0;
    const std::pair<const MatrixXd*, double> parts[] = {{&d.dK, ks}, {&d.dM, ms}, {&d.dB, bs}};
    for (const auto& part : parts)
      if (part.first->size() && part.second > 0 && part.first->cwiseAbs().maxCoeff() > 0)
        rel = std::max(rel, h * part.first->cwiseAbs().maxCoeff() / part.second);
    ASE_THROW_UNLESS(rel < 0 || (rel >= 1e-10 && rel <= 0.25),
                     where << ": argument 'problem.design_variables[" << i << "].step' ('" << d.name << "') = "
                           << h << (d.step > 0 ? "" : " (the default 1e-3 max(1, |value|))")
                           << " perturbs the structure by " << rel
                           << " (h max|dX| / max|X|); expected between 1e-10 and 0.25, where central differences "
                              "are derivatives");
  }
}

/// The band of the margin and gust analyses as a reduced frequency: 1.5 times the highest
/// natural frequency at the lowest velocity of those requests (0 without them).
inline double analysis_band(const Problem& p, const AnalysisOptions& opt) {
  const double w = 1.5 * highest_natural_frequency(p.structure), b = p.table.semichord;
  double k = 0.0;
  if (opt.margins)
    for (const margins::Request& r : p.margins)
      if (r.velocity > 0) k = std::max(k, w * b / r.velocity);
  if (opt.gust && p.gust && p.gust->velocity > 0) k = std::max(k, w * b / p.gust->velocity);
  return k;
}

}  // namespace detail

// ============================================================================
// analyze
// ============================================================================

/// \brief The whole analysis: the "rfa" fit; with options.flutter the open-loop flutter
/// answer (validated against p-k when problem.validation.enabled, else the "rfa" fit
/// swept unchecked, with p-k next to it), the closed loop with gains (an ill-posed one is
/// status ill_posed, never swept), the requirement and the dV_f/dv sensitivities (central
/// differences, fit held fixed); the SISO / MIMO margins requested; the gust RMS with its
/// analytic sensitivities and their central-difference check.
/// \throws ase::invalid_input for a bad problem (naming the argument) or a sweep above
///         options.max_sweep_gib
template <class Defer = void>
AnalysisResult analyze(const Problem& p, const AnalysisOptions& opt, const ProgressCallback& progress = {}) {
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  detail::check_problem(p, opt);
  AnalysisResult res;
  res.name = p.name;
  res.nh = p.table.nh;
  res.nc = p.table.nc;
  res.ng = p.table.ng;
  res.nl = p.table.nl;
  res.k = p.table.size();
  std::vector<Finding>& findings = res.findings;
  // ---- fit ----------------------------------------------------------------------
  {
    detail::Stage bar(progress, std::string("fitting the aerodynamics (") + to_string(p.fit.method) + ")");
    FitSummary& f = res.fit;
    f.method = p.fit.method;
    f.steady_match = p.fit.steady_match;
    f.optimized_roots = p.fit.optimize_roots;
    f.result = fit_problem(p, [&bar](int, double) { bar.tick(); });
    f.status = f.result.status;
    f.message = f.result.message;
    bar.done(std::to_string(f.result.iterations) + " iterations, error " + detail::number(f.result.relative_error));
  }
  // ---- the model: one validated state space for every analysis --------------------
  const bool validate = p.validation.enabled;
  const bool wants_model = opt.flutter || (opt.margins && !p.margins.empty()) || (opt.gust && p.gust);
  std::optional<ValidatedFlutterResult> validation;
  const bool validation_ran = validate && wants_model;
  if (validate && wants_model) {
    // the "rfa" fit is the first candidate; its status is then only a warning: the model is
    // the fit that passes the validation
    if (res.fit.status != Status::ok)
      findings.push_back({Finding::Kind::warning, res.fit.status,
                          detail::status_text("rfa", res.fit.status, res.fit.message) +
                              " (the model is the validated fit, see model)"});
    const flutter::SweepCase sc = sweep_case(p);
    detail::check_sweep_memory(long(flutter::sweep_velocities(sc.velocities, sc.n_dev).size()),
                               2 * p.table.nh + std::max<Eigen::Index>(p.validation.max_lags, res.fit.result.aero_states()),
                               opt.max_sweep_gib, "open-loop");
    detail::Stage bar(progress, "model: p-k and the validated state space");
    ValidatedFlutterOptions vo = detail::validation_options(p, opt.threads);
    if (res.fit.status == Status::ok || res.fit.status == Status::not_converged) vo.candidates.push_back(res.fit.result);
    vo.band_k_max = detail::analysis_band(p, opt);
    vo.on_attempt = [&bar](const FitAttempt& a) {  // each attempt on the progress line
      std::ostringstream os;
      os << "attempt: " << (a.supplied ? "the model's rfa fit, " : "") << a.lags << " lags, "
         << to_string(a.weighting) << (a.optimized_roots ? ", optimized roots" : "") << ": "
         << (a.accepted ? "accepted" : a.note.empty() ? std::string("rejected") : a.note);
      bar.tick(os.str());
    };
    validation = validated_flutter(p.structure, p.table, sc, vo);
    ModelSummary& m = res.model;
    // no attempt could be fitted at all: the "rfa" fit stays the model, not validated
    m.fit = validation->attempts.empty() || validation->fit.approximation.A0.size() == 0 ? res.fit.result
                                                                                        : validation->fit;
    m.validated = validation->validated;
    m.status = validation->validated ? Status::ok : Status::not_converged;
    m.source = "validation";
    for (const FitAttempt& a : validation->attempts)
      if (a.accepted && a.supplied) m.source = "rfa";
    m.message = validation->message;
    bar.done(validation->validated ? "validated, " + std::to_string(validation->aero_states()) + " aerodynamic states"
                                   : "not validated (" + std::string(to_string(validation->status)) + ")");
    if (m.validated && !validation->band_met)
      findings.push_back({Finding::Kind::warning, Status::ok,
                          "model: validated against p-k, but in the band of the margin and gust analyses "
                          "it reproduces Q(ik) less well than flutter.validation asks (see flutter.validation)"});
    if (!m.validated)
      findings.push_back({Finding::Kind::numerical, validation->status,
                          std::string("flutter.validation: status ") + to_string(validation->status) + ": " +
                              validation->message + " (this best attempt is the model of every analysis)"});
  } else {
    res.model.fit = res.fit.result;
    res.model.status = res.fit.status;
    res.model.message = validate ? "no analysis needs the model" : "flutter.validation is off: the \"rfa\" fit, not checked against p-k";
    if (res.fit.status != Status::ok)
      findings.push_back({Finding::Kind::numerical, res.fit.status, detail::status_text("rfa", res.fit.status, res.fit.message)});
  }
  const rfa::FitResult<double>& fit = res.model.fit;
  // ---- flutter ----------------------------------------------------------------
  if (opt.flutter && (validate || fit.status != Status::not_finite)) {
    FlutterResult fl;
    fl.validation_spec = p.validation;
    fl.reference_speed = p.reference_speed;
    const rfa::FitResult<double>* ff = &fit;  // the fit the sweeps use: the model's
    detail::SweepPair s;
    if (validation) {
      fl.validation = std::move(*validation);
      s = detail::sweeps(p, *ff, p.structure, opt, progress, "", /*closed_only=*/true);
      s.open = fl.validation->state_space;
    } else {
      s = detail::sweeps(p, fit, p.structure, opt, progress, "");
    }
    // the first flutter onset of the open loop: never a spurious one (validation)
    std::optional<double> vf_open;
    std::optional<double> wf_open;
    if (fl.validation) {
      const ValidatedFlutterResult& vr = *fl.validation;
      if (vr.first >= 0) {
        vf_open = vr.flutter_speed;
        wf_open = vr.flutter_frequency;
      }
    } else {
      vf_open = detail::first_speed(s.open);
      wf_open = detail::first_frequency(s.open);
    }
    fl.open_loop = detail::loop_result(s.open, "open_loop", findings, vf_open, wf_open);
    if (s.has_closed)
      fl.closed_loop = detail::loop_result(s.closed, "closed_loop", findings, detail::first_speed(s.closed),
                                           detail::first_frequency(s.closed));
    if (fl.validation) {
      fl.pk.sweep = fl.validation->pk;  // (a validation that failed is a finding of the model above)
    } else {
      flutter::SweepCase sc = sweep_case(p);
      sc.loop = flutter::Loop::open;
      detail::Stage bar(progress, "p-k open loop");
      fl.pk.sweep = flutter::pk_sweep(p.structure, p.table, sc);
    }
    {
      PkResult& pk = fl.pk;
      pk.status = pk.sweep.status;
      pk.message = pk.sweep.message;
      // roots beyond the table (extrapolated) are worth knowing; the answers stand
      for (const std::string& w : pk.sweep.warnings) findings.push_back({Finding::Kind::warning, Status::ok, "flutter.pk: " + w});
      const Eigen::Index j = pk.sweep.first(flutter::CrossingKind::flutter);
      if (j >= 0 && vf_open) {
        const double vss = *vf_open, wss = detail::or_nan(wf_open);
        const double vp = pk.sweep.crossings[size_t(j)].speed(), wp = pk.sweep.crossings[size_t(j)].omega();
        pk.comparison = PkComparison{vss, vp, (vss - vp) / vp, wss, wp, wp != 0 ? (wss - wp) / wp : 0.0};
      }
      if (pk.status != Status::ok && pk.status != Status::no_crossing)
        findings.push_back({Finding::Kind::numerical, pk.status, detail::status_text("flutter.pk", pk.status, pk.message)});
    }
    if (p.required_flutter_velocity > 0) {
      const flutter::FlutterSweep& sw = s.has_closed ? s.closed : s.open;
      const double vf = s.has_closed ? detail::or_nan(detail::first_speed(sw)) : detail::or_nan(vf_open);
      const flutter::InitialInstability u = flutter::initial_instability(sw);
      const double vr = p.required_flutter_velocity;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const double v_lo = sw.conditions.empty() ? nan : sw.conditions.front().velocity;
      const double v_hi = sw.conditions.empty() ? nan : sw.conditions.back().velocity;
      // met only when the sweep covers it: stable from a first velocity at or below the
      // required one, and either an onset above it or stable up to a velocity at or above it
      const bool unstable_start = u.unstable && u.velocity <= vr;
      const bool onset_below = !unstable_start && !u.unstable && vf <= vr;
      const bool violated = unstable_start || onset_below;
      const bool covered = v_lo <= vr && !u.unstable && (vf > vr || v_hi >= vr);
      // an ill-posed closed loop was not swept: the requirement is undecided, not met
      const bool undecided = sw.status == Status::ill_posed;
      RequirementResult rq;
      rq.required_velocity = vr;
      rq.closed = s.has_closed;
      if (!sw.conditions.empty()) rq.covered_velocity_range = std::make_pair(v_lo, v_hi);
      const std::string loop = std::string(" (") + (s.has_closed ? "closed" : "open") + " loop)";
      std::string why;  // why not verified
      if (undecided) {
        rq.status = "undecided";
        rq.message = "not decided: the closed loop is ill posed";
      } else if (violated) {
        rq.status = "not_met";
        rq.met = false;
      } else if (covered) {
        rq.status = "met";
        rq.met = true;
      } else {
        rq.status = "not_verified";
        why = "the sweep covers " + detail::number(v_lo) + " to " + detail::number(v_hi) +
                     (u.unstable ? ", unstable from its first velocity " + detail::number(u.velocity) +
                                       " (above the required velocity; below it nothing was computed)"
                      : v_lo > vr ? ", stable from its first velocity " + detail::number(v_lo) +
                                        " (above the required velocity; below it nothing was computed)"
                                  : ", stable throughout without reaching the required velocity") +
                     "; required " + detail::number(vr) + ": extend flight.velocities";
        rq.message = "not verified: " + why;
      }
      if (unstable_start)
        rq.unstable_velocity_range = std::make_pair(u.velocity, u.to_end ? std::nullopt : std::optional<double>(u.until));
      if (violated && !undecided)
        findings.push_back({Finding::Kind::requirement, Status::unstable,
                            "flutter.requirement: not met" + loop + ": " +
                                (unstable_start ? "unstable from the first velocity " + detail::number(u.velocity)
                                                : "flutter onset at " + detail::number(vf)) +
                                ", required " + detail::number(vr)});
      else if (rq.status == "not_verified")
        findings.push_back({Finding::Kind::requirement, Status::no_crossing, "flutter.requirement: not verified" + loop + ": " + why});
      fl.requirement = rq;
    }
    // sensitivities of the first flutter speed: central differences over the sweeps with the
    // fit held fixed (with validation: the onset of the perturbed model nearest to the
    // validated one, so a spurious onset is never used)
    if (!p.design_variables.empty()) {
      const Eigen::Index nv = Eigen::Index(p.design_variables.size());
      const double wf_closed = s.has_closed ? detail::or_nan(detail::first_frequency(s.closed))
                                            : std::numeric_limits<double>::quiet_NaN();
      const double wfo = detail::or_nan(wf_open);
      auto onset = [&](const flutter::FlutterSweep& sw, bool open, double w0) {
        const double v0 = open ? detail::or_nan(vf_open) : detail::or_nan(detail::first_speed(s.closed));
        if (!std::isfinite(v0)) return std::numeric_limits<double>::quiet_NaN();
        return fl.validation ? detail::nearest_onset_speed(sw, v0, w0) : detail::or_nan(detail::first_speed(sw));
      };
      // the nominal onsets (validated: the first non-spurious one) for the analytic derivative
      const flutter::Crossing* open_onset = nullptr;
      const flutter::Crossing* closed_onset = nullptr;
      if (fl.validation) {
        if (fl.validation->first >= 0) open_onset = &fl.validation->comparison[size_t(fl.validation->first)].state_space;
      } else if (s.open.first(flutter::CrossingKind::flutter) >= 0) {
        open_onset = &s.open.crossings[size_t(s.open.first(flutter::CrossingKind::flutter))];
      }
      if (s.has_closed && s.closed.first(flutter::CrossingKind::flutter) >= 0)
        closed_onset = &s.closed.crossings[size_t(s.closed.first(flutter::CrossingKind::flutter))];
      for (Eigen::Index i = 0; i < nv; ++i) {
        const DesignVariable& d = p.design_variables[size_t(i)];
        const double h = d.difference_step();
        VectorXd e = VectorXd::Zero(nv);
        e(i) = h;
        const detail::SweepPair sp = detail::sweeps(p, *ff, perturbed(p, e), opt, progress, " +" + d.name);
        const detail::SweepPair sm = detail::sweeps(p, *ff, perturbed(p, -e), opt, progress, " -" + d.name);
        FlutterSensitivity one;
        one.design_variable = d.name;
        one.value = d.value;
        one.step = h;
        one.d_open_loop = detail::finite_or_empty((onset(sp.open, true, wfo) - onset(sm.open, true, wfo)) / (2 * h));
        one.has_closed_loop = s.has_closed;
        if (s.has_closed)
          one.d_closed_loop =
              detail::finite_or_empty((onset(sp.closed, false, wf_closed) - onset(sm.closed, false, wf_closed)) / (2 * h));
        if (open_onset) one.d_open_loop_analytic = flutter_speed_derivative(p, *ff, *open_onset, false, d);
        if (closed_onset) one.d_closed_loop_analytic = flutter_speed_derivative(p, *ff, *closed_onset, true, d);
        fl.sensitivities.push_back(one);
      }
    }
    // the status of the flutter result: the first non-ok part (open loop, closed loop, validation, p-k)
    fl.status = Status::ok;
    for (const Finding& x : findings)
      if (x.kind == Finding::Kind::numerical && x.text.rfind("flutter.", 0) == 0) {
        fl.status = x.status;
        fl.message = x.text;
        break;
      }
    res.flutter = std::move(fl);
  }
  // ---- margins ----------------------------------------------------------------
  if (opt.margins && !p.margins.empty()) {
    res.has_margins = true;
    detail::Stage bar(progress, "margins", long(p.margins.size()));
    int idx = 0;
    for (const margins::Request& r : p.margins) {
      const StateSpace<double> v = vehicle_at(p, p.structure, fit, condition(p, r.velocity));
      const Eigen::Index nc = Eigen::Index(p.actuators.size());
      StateSpace<double> vu;
      vu.A = v.A;
      vu.B = v.B.leftCols(nc);
      vu.C = v.C;
      vu.D = v.D.leftCols(nc);
      MarginResult mr;
      mr.request = r;
      if (r.mimo) {
        // singular-value margins (6.36)-(6.37) at the plant input and output
        mr.mimo = margins::mimo_margins(vu, p.gains);
        mr.status = mr.mimo->status;
        mr.message = mr.mimo->message;
      } else {
        mr.siso = margins::siso_margins(vu, p.gains, r.i, r.j);
        mr.status = mr.siso->status;
        mr.message = mr.siso->message;
        if (opt.plot_data && mr.status == Status::ok) {
          const margins::OpenLoop<double> ol = margins::open_loop(vu, p.gains, r.i, r.j);
          const margins::SisoResponse resp(ol.A, ol.b, ol.c, double(ol.d));
          mr.nyquist = margins::nyquist(resp, margins::log_grid(1e-3, 1e3, 3000));
        }
      }
      if (mr.status != Status::ok)
        findings.push_back({Finding::Kind::numerical, mr.status,
                            detail::status_text(("margins[" + std::to_string(idx) + "]").c_str(), mr.status, mr.message)});
      res.margins.push_back(std::move(mr));
      ++idx;
      bar.tick();
    }
    bar.done();
  }
  // ---- gust -------------------------------------------------------------------
  // The gust response uses the model's own "rfa" fit when there is one, not the validated
  // model: the RMS of accelerations is set by Q(ik) up to the gust low-pass (10 times the
  // highest natural frequency, beyond most tables), where the validation checks nothing;
  // measured on the typical section with exact aerodynamics, the validated flutter fits put
  // the plunge-acceleration RMS 20-370 % off the exact frequency-domain answer, the "rfa" fit
  // within 6 % (docs/gust.md, "Which fit")
  const bool gust_on_rfa = validation_ran && (res.fit.status == Status::ok || res.fit.status == Status::not_converged);
  const rfa::FitResult<double>& gfit = gust_on_rfa ? res.fit.result : fit;
  if (opt.gust && p.gust && gfit.status != Status::not_finite) {
    detail::Stage bar(progress, "gust response");
    const detail::GustSetup u = detail::gust_setup(p);
    GustResult g;
    g.velocity = p.gust->velocity;
    g.filter = u.kind;
    g.params = u.params;
    g.lowpass_from_problem = p.gust->lowpass > 0;
    g.closed = p.gains.size() > 0;
    g.rigid_body_modes = detail::rigid_body_mode_count(p.structure);
    g.fit = gust_on_rfa ? "rfa" : res.model.source;
    if (gust_on_rfa)
      findings.push_back({Finding::Kind::warning, Status::ok,
                          "gust: computed with the model's own rfa fit, not the validated state-space model (the "
                          "gust band reaches beyond what the validation checks; docs/gust.md, \"Which fit\")"});
    const detail::GustEval e = detail::gust_eval(p, gfit, p.structure, u);
    g.status = e.status;
    g.message = e.message;
    g.max_real_eigenvalue = detail::finite_or_empty(e.resp.max_real_eigenvalue);
    g.names = u.names;
    if (e.status != Status::ok) {
      findings.push_back({Finding::Kind::numerical, e.status, detail::status_text("gust", e.status, e.message)});
    } else {
      g.lyapunov_residual = e.resp.residual;
      {
        const VectorXcd& ev = e.resp.lyapunov.eigenvalues();
        double slow = std::numeric_limits<double>::infinity();
        for (Eigen::Index i = 0; i < ev.size(); ++i) slow = std::min(slow, std::abs(ev(i)));
        g.slowest_root = ev.size() ? slow : 0.0;
      }
      if (g.rigid_body_modes > 0 && !e.reduced) {
        std::ostringstream os;
        os << "warning: the structure has " << g.rigid_body_modes
           << " rigid-body mode(s) and no rigid-body reduction was requested (gust.rigid_body, Eqs. 7.23-7.24): "
           << "the RMS holds the response of their nearly neutral roots (slowest |lambda| = " << g.slowest_root
           << " 1/s), which the reduction would remove";
        g.message = os.str();
      }
      g.states = e.analysed().states();
      g.full_states = e.sys.states();
      g.reduced = e.reduced;
      if (e.reduced) {
        g.deleted_states = p.gust->delete_modes;
        g.zero_root_eliminated = p.gust->zero_root_mode >= 0;
        g.zero_root = e.red.zero_root;
      }
      g.rms = e.resp.rms;
      if (!p.design_variables.empty()) {
        const Eigen::Index nv = Eigen::Index(p.design_variables.size());
        std::vector<MatrixXd> dA(static_cast<size_t>(nv)), dC(static_cast<size_t>(nv));
        std::vector<VectorXd> dB;
        for (Eigen::Index i = 0; i < nv; ++i)
          detail::gust_system_derivative(p, gfit, u, e, p.design_variables[size_t(i)], dA[size_t(i)], dC[size_t(i)]);
        if (e.reduced) {  // (7.24) varies with the zero-root eigenvector v (gust::reduce_derivative)
          dB.resize(static_cast<size_t>(nv));
          for (size_t i = 0; i < size_t(nv); ++i) {
            MatrixXd a, c;
            gust::reduce_derivative(e.red, e.sys, dA[i], dC[i], a, dB[i], c);
            dA[i] = std::move(a);
            dC[i] = std::move(c);
          }
        }
        const gust::GustSensitivity sg = gust::sensitivity(e.resp, e.analysed(), dA, dC, dB);
        for (Eigen::Index i = 0; i < nv; ++i) {
          const DesignVariable& d = p.design_variables[size_t(i)];
          GustSensitivityResult one;
          one.design_variable = d.name;
          one.status = sg.status;
          for (Eigen::Index k = 0; k < sg.d_rms.rows(); ++k) one.d_rms.push_back(detail::finite_or_empty(sg.d_rms(k, i)));
          // independent check: central differences over the whole pipeline (plant to RMS)
          const double h = d.difference_step();
          VectorXd dv = VectorXd::Zero(nv);
          dv(i) = h;
          const detail::GustEval ep = detail::gust_eval(p, gfit, perturbed(p, dv), u);
          const detail::GustEval em = detail::gust_eval(p, gfit, perturbed(p, -dv), u);
          if (ep.status == Status::ok && em.status == Status::ok) {
            one.checked = true;
            one.step = h;
            double worst_rel = 0.0;
            for (Eigen::Index k = 0; k < e.resp.rms.size(); ++k) {
              const double c = (ep.resp.rms(k) - em.resp.rms(k)) / (2 * h);
              one.d_rms_difference.push_back(c);
              const double scale = std::max({std::abs(c), std::abs(sg.d_rms(k, i)), 1e-12 * e.resp.rms(k)});
              worst_rel = std::max(worst_rel, std::abs(c - sg.d_rms(k, i)) / scale);
            }
            one.max_relative_difference = worst_rel;
            if (!(worst_rel <= gust_check_tolerance)) {
              one.check_status = Status::not_converged;
              one.check_message = "the central differences (step " + detail::number(h) +
                                  ") differ from the analytic derivatives by " + detail::number(worst_rel) +
                                  " (relative; agreement is at most " + detail::number(gust_check_tolerance) +
                                  "): check the design variable's step";
              findings.push_back({Finding::Kind::numerical, Status::not_converged,
                                  "gust.sensitivities[" + d.name + "].check: status not_converged: " + one.check_message});
            }
          }
          if (sg.status != Status::ok)
            findings.push_back({Finding::Kind::numerical, sg.status,
                                "gust.sensitivities[" + d.name + "]: status " + to_string(sg.status)});
          g.sensitivities.push_back(one);
        }
      }
      if (opt.plot_data) {
        const double tau = u.params.tau();
        const double wmin = 0.1 * std::min(1.0 / tau, u.params.lowpass / 10.0), wmax = 10.0 * u.params.lowpass;
        g.psd = gust::psd_curve(e.analysed(), wmin, wmax, 400);
      }
    }
    res.gust = std::move(g);
  }
  // the first finding: a numerical status, or unstable for a violated flutter requirement
  for (const Finding& x : res.findings)
    if (x.kind != Finding::Kind::warning) {
      res.status = x.status;
      res.message = x.text;
      break;
    }
  return res;
}

}  // namespace ase::analysis

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#if ASE_INSTANTIATE_ANALYSIS_PIPELINE
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::analysis {
ASE_INST_ AnalysisResult analyze<>(const Problem&, const AnalysisOptions&, const ProgressCallback&);
ASE_INST_ VehicleExport vehicle_export<>(const Problem&, const rfa::FitResult<double>&, double);
}  // namespace ase::analysis
#undef ASE_INST_
#endif
