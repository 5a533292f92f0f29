#pragma once
/// \file pipeline.hpp
/// \brief The whole analysis of the `ase` program as one library call: structure and
/// tabulated aerodynamics -> rational fit (ch. 3) -> plant (4.5) -> vehicle (4.28) ->
/// closed loop (4.33) -> flutter (validated against p-k, ch. 5), SISO and MIMO
/// margins (ch. 6), continuous-gust RMS (ch. 7) and design sensitivities, as typed
/// results with a Status and a message each.
///
/// \code
/// ase::analysis::Problem p = ...;                 // or ase::io::read_model("model.json") (io/model.hpp)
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
/// Eigen-only: model files and the results JSON are in io/ (ase/io.hpp, target ase::io).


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

#include "ase/analysis/gust_setup.hpp"
#include "ase/analysis/problem.hpp"
#include "ase/analysis/results.hpp"
#include "ase/analysis/sensitivities.hpp"
#include "ase/analysis/validated_flutter.hpp"
#include "ase/analysis/vehicle.hpp"
#include "ase/core/config.hpp"
#include "ase/flutter/pk.hpp"

namespace ase::analysis {

namespace detail {

/// Checks the problem's data before anything is computed (names the argument).
ASE_INLINE void check_problem(const Problem& p, const AnalysisOptions& o);

/// The band of the margin and gust analyses as a reduced frequency: 1.5 times the highest
/// natural frequency at the lowest velocity of those requests (0 without them).
ASE_INLINE double analysis_band(const Problem& p, const AnalysisOptions& opt);

ASE_INLINE std::string status_text(const char* what, Status s, const std::string& msg);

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
ASE_INLINE void check_sweep_memory(long points, Eigen::Index states, double max_gib, const char* what);

ASE_INLINE std::optional<double> first_speed(const flutter::FlutterSweep& s);
ASE_INLINE std::optional<double> first_frequency(const flutter::FlutterSweep& s);

}  // namespace detail

namespace detail {

struct SweepPair {
  flutter::FlutterSweep open, closed;
  bool has_closed = false;
};

/// The open-loop (unless closed_only) and, with gains, the closed-loop sweeps of `fit` on `g`.
ASE_INLINE SweepPair sweeps(const Problem& p, const rfa::FitResult<double>& fit, const modal::GeneralizedMatrices<double>& g,
                 const AnalysisOptions& opt, const ProgressCallback& progress, const std::string& tag,
                 bool closed_only = false);

/// Options of validated_flutter() from the problem.
ASE_INLINE ValidatedFlutterOptions validation_options(const Problem& p, int threads);

/// "unstable from the first velocity V ... (n unstable <what>s)": the message of a sweep
/// (state space: what = "branch"; p-k: "mode") with branches unstable at its first velocity.
ASE_INLINE std::string unstable_range_text(const flutter::InitialInstability& u, const char* what);

/// The loop's status, first onset and instability from the first velocity.
ASE_INLINE LoopFlutter loop_result(flutter::FlutterSweep s, const char* name, std::vector<Finding>& findings,
                                   const std::optional<double>& first, const std::optional<double>& first_frequency);

/// The flutter onset of `s` nearest to (V0, w0), relative distance in speed plus frequency.
ASE_INLINE double nearest_onset_speed(const flutter::FlutterSweep& s, double V0, double w0);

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
ASE_INLINE AnalysisResult analyze(const Problem& p, const AnalysisOptions& opt, const ProgressCallback& progress = {});

/// \brief The state-space model analyze() would use for every analysis (its `model`), without
/// the analyses: the "rfa" fit, validated against p-k when problem.validation.enabled (the
/// adaptation's fit when the "rfa" fit does not pass), checked in the band of the margin and
/// gust requests of `options`. What a user exports or closes loops on.
/// \throws ase::invalid_input for a bad problem (naming the argument)
ASE_INLINE ModelSummary state_space_model(const Problem& p, const AnalysisOptions& options = {},
                                          const ProgressCallback& progress = {});

namespace detail {

// The stages of analyze(), in the order it runs them; each appends what makes its part not
// ok to `findings` (or res.findings).

/// Whether any analysis asked for needs the state-space model (flutter, margins, gust).
ASE_INLINE bool wants_model(const Problem& p, const AnalysisOptions& opt);
/// The "rfa" fit of the problem (ch. 3), on the progress line.
ASE_INLINE FitSummary fit_stage(const Problem& p, const ProgressCallback& progress);
/// res.model: with flutter.validation on (and an analysis that needs it) the state space
/// validated against p-k, the "rfa" fit its first candidate; else the "rfa" fit. Returns the
/// validation (the flutter result holds it).
ASE_INLINE std::optional<ValidatedFlutterResult> model_stage(const Problem& p, const AnalysisOptions& opt,
                                                           const ProgressCallback& progress, AnalysisResult& res);
/// Flutter of the open loop (the validation's when it ran) and of the closed loop, p-k, the
/// requirement and dV_f/dv on the model `fit`.
ASE_INLINE FlutterResult flutter_stage(const Problem& p, const AnalysisOptions& opt, const ProgressCallback& progress,
                                     const rfa::FitResult<double>& fit, std::optional<ValidatedFlutterResult> validation,
                                     std::vector<Finding>& findings);
/// The SISO / MIMO margins of each request (ch. 6) on the model `fit`.
ASE_INLINE std::vector<MarginResult> margin_stage(const Problem& p, const AnalysisOptions& opt,
                                                 const ProgressCallback& progress, const rfa::FitResult<double>& fit,
                                                 std::vector<Finding>& findings);
/// The gust RMS (ch. 7), its analytic sensitivities and their central-difference check, on
/// `gfit` (`gust_on_rfa`: the "rfa" fit, not the validated model; `source` names it).
ASE_INLINE GustResult gust_stage(const Problem& p, const AnalysisOptions& opt, const ProgressCallback& progress,
                               const rfa::FitResult<double>& gfit, bool gust_on_rfa, const std::string& source,
                               std::vector<Finding>& findings);

}  // namespace detail

}  // namespace ase::analysis

#if !ASE_COMPILED
#include "ase/analysis/pipeline-inl.hpp"
#endif
