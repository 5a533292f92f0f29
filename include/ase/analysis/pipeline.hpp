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
inline double analysis_band(const Problem& p, const AnalysisOptions& opt) {
  const double w = 1.5 * highest_natural_frequency(p.structure), b = p.table.semichord;
  double k = 0.0;
  if (opt.margins)
    for (const margins::Request& r : p.margins)
      if (r.velocity > 0) k = std::max(k, w * b / r.velocity);
  if (opt.gust && p.gust && p.gust->velocity > 0) k = std::max(k, w * b / p.gust->velocity);
  return k;
}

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
  o.minimum_state.max_iterations = v.max_iterations;
  o.sweep.threads = threads;
  o.pk.threads = threads;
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
inline bool wants_model(const Problem& p, const AnalysisOptions& opt) {
  return opt.flutter || (opt.margins && !p.margins.empty()) || (opt.gust && p.gust);
}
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
