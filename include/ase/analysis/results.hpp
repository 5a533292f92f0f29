#pragma once
/// \file results.hpp
/// \brief What analyze() returns: the fit, the validated model, flutter (open and closed loop,
/// p-k, requirement, dV_f/dv), margins and gust results, each with a Status and a message,
/// and the findings that make the whole result not ok.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/analysis/problem.hpp"
#include "ase/analysis/validated_flutter.hpp"
#include "ase/core/types.hpp"
#include "ase/flutter/pk.hpp"
#include "ase/gust/response.hpp"
#include "ase/margins/frequency_response.hpp"
#include "ase/margins/mimo.hpp"
#include "ase/margins/siso.hpp"

namespace ase::analysis {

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
  std::string method = "minimum_state";  ///< the method's name (rfa::AnyMethod::name)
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
  /// the sweep's; unstable when modes are unstable at the first velocity (see `initial`)
  Status status = Status::ok;
  std::string message;
  flutter::PkSweep sweep;
  flutter::InitialInstability initial;  ///< modes unstable at the first velocity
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

}  // namespace ase::analysis
