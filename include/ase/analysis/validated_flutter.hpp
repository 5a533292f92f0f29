#pragma once
/// \file validated_flutter.hpp
/// \brief Flutter from tabulated aerodynamics with proof of accuracy: the
/// state-space answer (rational fit (3.2) -> plant (4.5) -> boundary sweep (5.19))
/// checked crossing by crossing against a p-k solution on the same tabulated
/// Q(ik), and the fit adapted until the first flutter speed and frequency agree.
///
/// \code
/// ase::flutter::SweepCase sweep;            // velocities, n_dev, density, semichord
/// ase::analysis::ValidatedFlutterOptions o; // defaults: 0.1 % speed, 0.5 % frequency
/// const auto r = ase::analysis::validated_flutter(structure, table, sweep, o);
/// if (r.status != ase::Status::ok) std::cerr << r.message << "\n";
/// std::cout << r.flutter_speed << " vs p-k " << r.pk_flutter_speed << " with "
///           << r.aero_states() << " aerodynamic states\n";
/// \endcode
///
/// Why it works: at a flutter point the state-space root is s = iω, and the
/// state-space equation reduces to \f$[-\omega^2 M + i\omega B + K + q\tilde Q(ik_f)]\xi = 0\f$,
/// the flutter determinant of (3.31) with the fitted Q~. A fit that reproduces the
/// tabulated Q_hh exactly at the p-k flutter reduced frequency k_f (the same
/// spline-interpolated Q_hh(ik_f) p-k uses; the point is added to the table when
/// it is not tabulated) makes the p-k flutter point an exact state-space flutter
/// point. The fit is constrained there by the real- and imaginary-part matches
/// (3.18), (3.20) of section 3.4 on every Q_hh term. What remains to be checked is
/// that the state-space model has no other, spurious, instability below it; the
/// adaptation (lag count, weighting, root optimization) looks for the fewest
/// aerodynamic states for which that holds and the tolerances are met.

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/aero_table.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/flutter/pk.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/rfa/fitter.hpp"
#include "ase/rfa/root_optimization.hpp"
#include "ase/rfa/weighting.hpp"
#include "ase/statespace/plant.hpp"

namespace ase::analysis {

struct FitAttempt;

/// \brief Options of validated_flutter().
struct ValidatedFlutterOptions {
  /// false: one fit with `fit` (its lag_count / roots) and `weighting`, one
  /// state-space sweep, no p-k and no adaptation (the result is not validated).
  bool validate = true;
  double speed_tolerance = 1e-3;      ///< |V_ss - V_pk| / V_pk of the first flutter onset
  double frequency_tolerance = 5e-3;  ///< |ω_ss - ω_pk| / ω_pk of the first flutter onset
  /// Lag counts tried, fewest first: min_lags..max_lags minimum-state lags (= aerodynamic
  /// states). max_lags is the documented limit of the adaptation.
  int min_lags = 2;
  int max_lags = 8;
  /// Constrain every Q_hh term to the tabulated (spline) value at the p-k flutter k,
  /// Eqs. (3.18) and (3.20). Off: plain least squares (for studies).
  bool match_at_flutter = true;
  /// Also try optimize_roots() at a lag count whose plain fits fail (costs ~20 fits).
  bool optimize_roots = true;
  /// The weighting of the fits (section 3.5, a run-time policy value). Empty (automatic):
  /// uniform, then `physical` when the table allows it. A PhysicalWeighting (held here or
  /// `physical`) gets the structure analysed as its `structure`, and as its `flight` the
  /// design condition when flight.velocity is 0: V_d = design_fraction * V_f(p-k) (the open
  /// loop is stable there and (3.32) peaks near k_f), or the middle of the sweep when p-k
  /// finds no flutter (or validate is false). Tables with control or gust columns need its
  /// actuator and sensor data: without them the automatic choice skips it, and a
  /// PhysicalWeighting held here is refused (ase::invalid_input).
  std::optional<rfa::AnyWeighting> weighting;
  /// The physical weighting of the automatic choice (g, actuator, sensors, gust data, n_wd,
  /// W_cut), completed as described for `weighting`.
  rfa::PhysicalWeighting physical;
  double design_fraction = 0.9;  ///< V_d / V_f of the default design velocity
  /// Base fit options: constraints for the columns that are not Q_hh, fit_loads. With
  /// validate = false also lag_count / roots.
  rfa::FitOptions fit;
  /// Options of the minimum-state method of every fit: iteration limit, tolerance, ...
  rfa::MinimumStateOptions minimum_state;
  flutter::SweepOptions sweep;  ///< state-space sweep options
  flutter::PkOptions pk;        ///< p-k options
  /// A state-space crossing is the counterpart of a p-k crossing of the same kind and
  /// direction when their speeds differ by at most match_speed relative (and, for
  /// flutter, their frequencies by match_frequency); the rest are spurious.
  double match_speed = 0.05;
  double match_frequency = 0.10;
  /// Root-locus validation (docs/flutter.md, "Root loci"): at every major sweep velocity
  /// every p-k root (one per mode, rigid-body and real roots included) is assigned a
  /// distinct state-space root (minimum total error, Hungarian method), the error measured
  /// as e = |λ_ss - λ_pk| / max(|λ_pk|, root_floor V/b); the state space may have no
  /// unstable root that p-k does not have. Off: only the crossings are compared.
  bool validate_roots = true;
  /// The root-locus comparison decides whether a fit is accepted (true), or is computed and
  /// reported only (false). A fit is refused when a p-k root has no state-space counterpart
  /// within its rule or the state space has an unstable root p-k does not have. A complex
  /// root outside its plain tolerance is judged by what the fit changes: p-k solved again on
  /// the fit's own Q~(ik) (whose exact Laplace-domain roots the state space is) measures p-k's
  /// own error off the imaginary axis exactly, so a root p-k misplaces (a damped, coupled
  /// mode) does not refuse a fit that reproduces it, and a fit whose Q~ moves the p-k root
  /// beyond the tolerance is refused (docs/flutter.md, "Root loci").
  bool roots_decide = true;
  /// An attempt whose state space already fails at the first velocity (branches unstable
  /// there that p-k has stable, or with roots_decide a root there outside its tolerance) is
  /// rejected without its sweep (FitAttempt::swept false), and swept only when no attempt is
  /// accepted. The answer is the same either way; false sweeps every attempt (studies of the
  /// rejected fits' crossings).
  bool screen_first_velocity = true;
  /// Lightly damped roots (damping ratio |ζ| = |Re λ| / |λ| <= damped_ratio) must have
  /// e <= root_tolerance + damping_growth ζ² (the plain rule; a root outside it is judged by
  /// the fit's p-k, RootMatch::by_fit): p-k is exact on the imaginary axis and its
  /// aerodynamic-damping form is first-order exact in Re λ, so its own error off the axis
  /// grows like ζ² (measured against the exact Laplace-domain typical section: p-k 0.2 % off
  /// at ζ = 0.05, 3.4 % at ζ = 0.25, 12.5 % at ζ = 0.35, where the validated state space is
  /// 0.06 %, 1.3 % and 2.8 % off; 0.02 + 2 ζ² covers p-k's own error up to ζ = 0.3).
  double root_tolerance = 0.02;
  double damping_growth = 2.0;
  /// The floor of the error's denominator, as a reduced frequency: roots with
  /// |λ| b / V below it (rigid-body and slow real roots) are judged on an absolute error of
  /// tolerance * root_floor * V / b.
  double root_floor = 0.05;
  /// Heavily damped roots (|ζ| > damped_ratio: a short period, a real root away from zero),
  /// where p-k is an approximation its variants disagree on: the state-space root must have
  /// the same stability (unless both lie within the lightly-damped tolerance of the axis)
  /// and e <= damped_tolerance (a qualitative match). damped_tolerance also bounds p-k's own
  /// error e_pk of a root judged by the fit's p-k (a wrong pairing, not a fit defect).
  double damped_ratio = 0.3;
  double damped_tolerance = 1.0;
  /// Roots whose reduced frequency |Im λ| b / V lies beyond the table's largest k (p-k
  /// extrapolates the spline linearly, the fit its rational terms): reported as
  /// extrapolated and judged by max(their rule's tolerance, extrapolated_tolerance).
  double extrapolated_tolerance = 0.15;
  /// The root loci are compared from the first sweep velocity up to root_velocity_limit times
  /// the first p-k flutter speed (0, or no p-k flutter: the whole sweep): far above the onset
  /// neither the fit, constrained at the flutter k, nor p-k, off the imaginary axis there, is
  /// a reference, and a flutter-suppression design needs the model up to some margin above it.
  double root_velocity_limit = 1.5;
  /// The band of the control and gust analyses, as the largest reduced frequency they need
  /// (0: no band check): a fit is accepted only when it reproduces every tabulated Q(ik) with
  /// k <= band_k_max, per column group (h, control, gust), to band_tolerance relative to the
  /// group's largest tabulated norm there (analysis::analyze sets it from the margin and gust
  /// requests).
  double band_k_max = 0.0;
  double band_tolerance = 0.05;
  /// With a band, the adaptation goes on this many lag counts past the first validated one
  /// and returns the validated fit with the smallest band error.
  int band_extra_lags = 2;
  /// Fits made by the caller (e.g. with the model's own "rfa" settings), tried first, each
  /// judged by the same rules as the adaptation's; the first accepted one is returned.
  std::vector<rfa::FitResult<double>> candidates;
  /// Called after each attempt with its record (progress reporting); empty: not called.
  std::function<void(const FitAttempt&)> on_attempt;
};

/// \brief How a p-k root is judged (ValidatedFlutterOptions, root-locus validation).
enum class RootRule {
  normal,        ///< inside the table, lightly damped: root_tolerance + damping_growth ζ²
  damped,        ///< a pair with |ζ| above damped_ratio: the same stability and damped_tolerance
  real,          ///< a real root: the same stability (p-k sees it through Q(0) and its slope only)
  extrapolated   ///< reduced frequency beyond the table: at least extrapolated_tolerance
};

/// \brief Short name of a RootRule.
inline const char* to_string(RootRule r) noexcept {
  switch (r) {
    case RootRule::damped: return "damped";
    case RootRule::real: return "real";
    case RootRule::extrapolated: return "extrapolated";
    default: return "normal";
  }
}

/// \brief One p-k root against its state-space counterpart at one major sweep velocity.
///
/// A complex root outside its plain tolerance (error > tolerance, or the stability differs)
/// is judged by the fit's p-k: p-k solved on the fit's Q~(ik), tabulated at the table's k and
/// splined like the table, from the p-k root (pk_fit). fit_error = |pk_fit - pk| / den is what
/// the fit's error moves the p-k root (the same spline and p-k approximation on both sides),
/// pk_error = |state_space - pk_fit| / den is p-k's own error off the imaginary axis (the state
/// space holds the fit's exact Laplace-domain roots). The root is within when fit_error <=
/// tolerance, state_space has the stability of pk_fit (outside root_tolerance den of the axis)
/// and pk_error <= damped_tolerance.
struct RootMatch {
  Eigen::Index mode = 0;    ///< p-k mode (row of PkSweep::roots)
  /// the mode's second real root (PkSweep::second_roots), not its root in PkSweep::roots
  bool second = false;
  Eigen::Index point = 0;   ///< sweep point (column of both sweeps' roots)
  double velocity = 0.0;    ///< V of the point
  std::complex<double> pk;  ///< the p-k root (Im >= 0)
  std::complex<double> state_space;  ///< its state-space counterpart (Im >= 0)
  Eigen::Index branch = -1;  ///< row of FlutterSweep::roots holding the counterpart
  double error = 0.0;        ///< |λ_ss - λ_pk| / max(|λ_pk|, root_floor V / b), the plain error
  RootRule rule = RootRule::normal;  ///< the rule it is judged by
  double tolerance = 0.0;    ///< the tolerance of that rule
  /// one root stable where its reference (pk; pk_fit when by_fit) is not: checked for the
  /// heavily damped and real rules, and for every root judged by the fit's p-k
  bool stability_differs = false;
  bool reference_converged = true; ///< the p-k iteration of the root converged (else not judged)
  /// p-k on the fit's Q~(ik) from pk (NaN: not computed, the plain rule held or the root is real)
  std::complex<double> pk_fit{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double fit_error = std::numeric_limits<double>::quiet_NaN();  ///< |pk_fit - pk| / den (the fit's error)
  double pk_error = std::numeric_limits<double>::quiet_NaN();   ///< |state_space - pk_fit| / den (p-k's own)
  bool by_fit = false;       ///< judged by the fit's p-k (pk_fit converged)
  /// p-k on the fit was solved and did not converge: the root is judged by the plain rule
  bool pk_fit_failed = false;
  bool within = true;        ///< plain: error <= tolerance and the stability agrees; by_fit: see above
};

/// \brief The worst root error of one p-k mode over the major sweep velocities.
struct ModeRootError {
  Eigen::Index mode = 0;
  double worst_error = 0.0;   ///< the largest error
  /// the largest judged error / tolerance (fit_error / tolerance where by_fit, or pk_error /
  /// damped_tolerance when larger; > 1: outside; 10 at least where the stability differs)
  double worst_excess = 0.0;
  double velocity = 0.0;      ///< where the excess is largest
  std::complex<double> pk, state_space;  ///< the roots there
  RootRule rule = RootRule::normal;      ///< the rule there
  double error = 0.0;         ///< the plain error there
  double tolerance = 0.0;     ///< the rule's tolerance there
  bool by_fit = false;        ///< judged by the fit's p-k there (RootMatch::by_fit)
  std::complex<double> pk_fit{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double fit_error = std::numeric_limits<double>::quiet_NaN();  ///< RootMatch::fit_error there
  double pk_error = std::numeric_limits<double>::quiet_NaN();   ///< RootMatch::pk_error there
  bool within = true;         ///< every point within its rule's tolerance
  bool extrapolated = false;  ///< some point of the mode is extrapolated
};

/// \brief An unstable state-space root at a major sweep velocity that no p-k root accounts for.
struct SpuriousRoot {
  Eigen::Index point = 0;
  double velocity = 0.0;
  Eigen::Index branch = -1;    ///< row of FlutterSweep::roots
  std::complex<double> root;   ///< the root (Im >= 0)
};

/// \brief The root-locus comparison of one fit: every p-k root against the state space.
struct RootLocusComparison {
  bool compared = false;               ///< the comparison was made
  bool within = true;                  ///< every root within its tolerance, no spurious unstable root
  std::vector<Eigen::Index> points;    ///< the sweep points compared (the major velocities)
  std::vector<RootMatch> matches;      ///< per point, per mode
  std::vector<ModeRootError> modes;    ///< per p-k mode
  std::vector<SpuriousRoot> spurious;  ///< unstable state-space roots p-k does not have
  double worst_excess = 0.0;           ///< max over the modes of worst_excess
  /// roots solved by p-k on the fit's Q~(ik) (those outside their plain rule; RootMatch::by_fit)
  Eigen::Index fit_pk_roots = 0;
  std::string note;                    ///< the worst finding, in words (empty when within)
};

/// \brief One state-space crossing against its p-k counterpart.
struct CrossingComparison {
  flutter::Crossing state_space;  ///< the state-space crossing
  bool matched = false;           ///< a p-k crossing corresponds to it
  bool spurious = false;          ///< an onset without a p-k counterpart (never the first flutter speed)
  Eigen::Index pk_index = -1;     ///< index into ValidatedFlutterResult::pk.crossings, or -1
  double pk_speed = 0.0;          ///< V of the p-k counterpart
  double pk_frequency = 0.0;      ///< ω of the p-k counterpart (rad/s)
  double speed_difference = 0.0;  ///< (V_ss - V_pk) / V_pk
  double frequency_difference = 0.0;  ///< (ω_ss - ω_pk) / ω_pk (0 for divergence)
};

/// \brief One fit tried by the adaptation.
struct FitAttempt {
  bool supplied = false;                 ///< a fit of ValidatedFlutterOptions::candidates
  Eigen::Index lags = 0;                 ///< minimum-state lags (aerodynamic states)
  std::string weighting = "uniform";     ///< name of the weighting used (rfa::AnyWeighting::name)
  bool optimized_roots = false;          ///< roots from optimize_roots()
  bool matched_at_flutter = false;       ///< constrained at k_f
  Eigen::VectorXd roots;                 ///< lag roots used
  Status fit_status = Status::ok;        ///< status of the fit
  double fit_error = 0.0;                ///< relative error (3.7) of the fit
  double speed_difference = std::numeric_limits<double>::quiet_NaN();      ///< first onset vs p-k
  double frequency_difference = std::numeric_limits<double>::quiet_NaN();  ///< first onset vs p-k
  int spurious = 0;                      ///< spurious state-space onsets
  /// State-space branches unstable already at the first sweep velocity beyond those
  /// p-k has unstable there (spurious roots of the approximation no crossing reports).
  int unstable_at_start = 0;
  /// Root-locus comparison (ValidatedFlutterOptions::validate_roots): the largest error of
  /// a root over its tolerance, the modes outside and the spurious unstable roots.
  double root_excess = std::numeric_limits<double>::quiet_NaN();
  int modes_outside = 0;
  int spurious_roots = 0;
  /// Largest relative error of Q(ik) in the band of the control and gust analyses
  /// (ValidatedFlutterOptions::band_k_max), NaN when not checked.
  double band_error = std::numeric_limits<double>::quiet_NaN();
  /// false: rejected at the first velocity, where its state space already fails (unstable
  /// branches p-k does not have, or roots outside the root loci with roots_decide; see note),
  /// so not swept: the crossing fields are not computed, the root fields are those of the
  /// first velocity. Swept after all (true) when no attempt is accepted.
  bool swept = true;
  bool accepted = false;                 ///< met the tolerances
  std::string note;                      ///< why it was rejected
};

/// \brief Result of validated_flutter().
struct ValidatedFlutterResult {
  /// ok: validated (or validation off and an onset found); not_converged: tolerance not
  /// met within the limit (the best attempt is returned, see message); no_crossing: no
  /// flutter onset in the sweep (p-k and state space agree on that when validated).
  Status status = Status::ok;
  std::string message;                 ///< what was done, what failed
  bool validated = false;              ///< the first flutter onset agrees with p-k within the tolerances
  rfa::FitResult<double> fit;          ///< the fit of the returned state-space model
  AeroTable table;                     ///< the table fitted (with the k_f point added when needed)
  flutter::FlutterSweep state_space;   ///< the state-space sweep
  flutter::PkSweep pk;                 ///< the p-k sweep on the tabulated data (empty if validate = false)
  std::vector<CrossingComparison> comparison;  ///< per state-space crossing, by speed
  std::vector<Eigen::Index> pk_missed;  ///< p-k crossings with no state-space counterpart
  RootLocusComparison roots;            ///< the returned fit's root loci against p-k
  std::vector<FitAttempt> attempts;     ///< every fit tried, in order
  /// The attempt whose fit is returned (index into attempts; -1: none, e.g. validation off).
  /// With a band it is the validated fit nearest the band, not necessarily the last accepted one.
  Eigen::Index attempt = -1;
  double flutter_speed = 0.0;           ///< first non-spurious state-space flutter onset V_f
  double flutter_frequency = 0.0;       ///< its ω_f (rad/s)
  Eigen::Index first = -1;              ///< its index into comparison, or -1
  double pk_flutter_speed = 0.0;        ///< first p-k flutter onset
  double pk_flutter_frequency = 0.0;    ///< its ω_f (rad/s)
  double pk_flutter_k = 0.0;            ///< its reduced frequency ω_f b / V_f
  double speed_difference = std::numeric_limits<double>::quiet_NaN();      ///< (V_f - V_pk) / V_pk
  double frequency_difference = std::numeric_limits<double>::quiet_NaN();  ///< (ω_f - ω_pk) / ω_pk
  double design_velocity = 0.0;         ///< V of the physical weighting (0 if not used)
  /// The fit reproduces Q(ik) within band_tolerance up to band_k_max (true when not asked):
  /// false when validated fits were found but none met the band (the nearest is returned).
  bool band_met = true;

  /// Aerodynamic states of the returned model.
  Eigen::Index aero_states() const noexcept { return fit.aero_states(); }
};

/// \brief Lag roots spread geometrically over the reduced frequencies [k_lo, k_hi]:
/// \f$r_n = -k_{lo} (k_{hi}/k_{lo})^{(n-1)/(N-1)}\f$ (one root: \f$-\sqrt{k_{lo} k_{hi}}\f$).
ASE_INLINE Eigen::VectorXd flutter_roots(Eigen::Index count, double k_lo, double k_hi);

/// \brief The flutter-relevant k range of the default roots: [k_f / 6, 5 k_f] clipped
/// to the tabulated positive k (k_f: the p-k flutter reduced frequency). Without a
/// flutter point: [k_1, k_max] of the table.
ASE_INLINE void flutter_k_range(const AeroTable& t, double k_f, double& k_lo, double& k_hi);

/// \brief The table with the point k inserted (if not tabulated): every entry
/// interpolated by the cubic spline of flutter::QhhSpline, so the Q_hh block is
/// exactly what pk_sweep() evaluates at k.
ASE_INLINE AeroTable with_point(const AeroTable& t, double k);

namespace detail {

/// Match state-space crossings to p-k crossings (greedy by relative speed distance).
ASE_INLINE void compare_crossings(const flutter::FlutterSweep& ss, const flutter::PkSweep& pk,
                       const ValidatedFlutterOptions& o, std::vector<CrossingComparison>& cmp,
                       std::vector<Eigen::Index>& missed);

/// Largest relative error of the approximation against the tabulated Q(ik) with
/// k <= k_band, per column group (h, control, gust; all rows): max_k ||Q~ - Q||_F over
/// max_k ||Q||_F of the group.
ASE_INLINE double band_error(const rfa::Approximation<double>& ap, const AeroTable& t, double k_band);

/// The rule a p-k root `l` is judged by, and its tolerance (floor: root_floor V / b).
ASE_INLINE RootRule root_rule(std::complex<double> l, double V, double b, double k_max,
                              const ValidatedFlutterOptions& o, double& tolerance);

/// What compare_root_loci() needs to solve p-k on a fit's Q~(ik): the h-set structure p-k ran
/// on (M, B, K), the table it ran on (its k and semichord; not the fitted table with k_f added)
/// and the fit's approximation. fit == nullptr: every root is judged by its plain rule.
struct PkOnFit {
  Eigen::MatrixXd M, B, K;
  const AeroTable* table = nullptr;
  const rfa::Approximation<double>* fit = nullptr;
};

/// Root-locus comparison of a state-space sweep with the p-k sweep of the same case
/// (same velocities): at every major velocity each p-k root gets a distinct state-space
/// root (Hungarian assignment on the relative error), and the unstable state-space roots
/// left over are spurious. The p-k roots are every mode's root and, where a mode's pair
/// has split on the real axis, its second real root (PkSweep::second_roots, judged by the
/// real-root rule like the first). k_max: the table's largest reduced frequency. With
/// `fit`, a complex root outside its plain rule is judged by p-k on the fit's Q~(ik)
/// (RootMatch::by_fit; the spline of Q~ is built at the first such root, once).
/// first_point_only: `ss` holds the first sweep velocity alone (a one-point sweep), and the
/// comparison is that of the full sweep at its first point (each point is judged alone).
ASE_INLINE RootLocusComparison compare_root_loci(const flutter::FlutterSweep& ss, const flutter::PkSweep& pk,
                                                 const flutter::SweepCase& sweep, double k_max,
                                                 const ValidatedFlutterOptions& o, double v_limit = 0.0,
                                                 const PkOnFit& fit = {}, bool first_point_only = false);

}  // namespace detail

/// \brief Flutter of the state-space model of a tabulated table, validated against
/// p-k on the same data and adapted until the first flutter onset agrees.
///
/// Steps (validate = true):
/// 1. pk_sweep() on the table (cubic spline in k, as NASTRAN's PK); its first flutter
///    onset (V_pk, ω_pk, k_f = ω_pk b / V_pk) is the reference.
/// 2. For n_l = min_lags..max_lags (fewest states first) and each weighting of the
///    choice (automatic: uniform, then physical at V_d = design_fraction V_pk): a
///    minimum-state fit with roots flutter_roots(n_l, k range of flutter_k_range()),
///    constrained to Q_hh(ik_f) (match_at_flutter), the plant (4.5), flutter_sweep(),
///    and the per-crossing comparison. With optimize_roots, a lag count whose plain
///    fits fail is tried once more at optimized roots.
/// 3. The first attempt whose first non-spurious onset is the counterpart of the first
///    p-k onset within speed_tolerance and frequency_tolerance, with no spurious onset
///    below it and no branch unstable at the first velocity beyond those p-k has
///    unstable there (a spurious unstable root of the approximation that no crossing
///    reports), and (roots_decide, the default) whose root loci agree with p-k
///    (detail::compare_root_loci; a root outside its plain rule judged by p-k on the fit's
///    own Q~(ik)), is returned (status ok, validated). Otherwise the attempt with the
///    smallest speed difference is returned with status not_converged and a message.
///
/// A state-space onset with no p-k counterpart is marked spurious and is never the
/// reported flutter_speed. Sizes: the table must be in the h-set modes of `structure`
/// (no ψ update) and share its semichord with `sweep`.
/// \tparam NH, NC sizes of the structure (fixed or Dynamic)
template <int NH, int NC>
ValidatedFlutterResult validated_flutter(const modal::GeneralizedMatrices<double, NH, NC>& structure,
                                         const AeroTable& table, const flutter::SweepCase& sweep,
                                         const ValidatedFlutterOptions& options = {}) {
  const char* where = "ase::analysis::validated_flutter";
  table.validate(where);
  ASE_THROW_UNLESS(table.nh == structure.nh(), where << ": argument 'table' must have nh = "
                                                     << structure.nh() << " (the structure's modes); found "
                                                     << table.nh);
  ASE_THROW_UNLESS(options.min_lags >= 1 && options.max_lags >= options.min_lags,
                   where << ": options 'min_lags', 'max_lags' must satisfy 1 <= min_lags <= max_lags; found "
                         << options.min_lags << ", " << options.max_lags);
  validate::positive(where, "speed_tolerance", options.speed_tolerance);
  validate::positive(where, "frequency_tolerance", options.frequency_tolerance);
  ASE_THROW_UNLESS(options.design_fraction > 0 && options.design_fraction < 1,
                   where << ": option 'design_fraction' must be in (0, 1); found " << options.design_fraction);
  ASE_THROW_UNLESS(std::abs(sweep.semichord - table.semichord) <= 1e-12 * table.semichord,
                   where << ": argument 'sweep.semichord' must equal the table's semichord "
                         << table.semichord << "; found " << sweep.semichord);
  using Matrix = Eigen::MatrixXd;
  const modal::GeneralizedMatrices<double, NH, NC>& st = structure;
  // the plant uses the table's modes as they are (the p-k solution does the same)
  statespace::PlantOptions plant_options;
  plant_options.names = false;
  plant_options.apply_psi = false;

  const rfa::MinimumState<> ms(options.minimum_state);  // the minimum-state method with its options
  const rfa::FitOptions& shared = options.fit;
  ValidatedFlutterResult res;
  res.table = table;
  auto sweep_of = [&](const rfa::FitResult<double>& fit, const flutter::SweepCase& sc) {
    const rfa::Approximation<double>& ap = fit.approximation;
    return flutter::flutter_sweep(
        [&](const FlightCondition& fc) {
          return Matrix(statespace::aeroelastic_plant(st, ap, fc, {}, plant_options).ss.A);
        },
        sc, options.sweep);
  };
  auto first_onset = [](const std::vector<CrossingComparison>& cmp) {
    Eigen::Index best = -1;
    for (std::size_t i = 0; i < cmp.size(); ++i) {
      const CrossingComparison& x = cmp[i];
      if (x.state_space.kind != flutter::CrossingKind::flutter || !x.state_space.onset || x.spurious) continue;
      if (best < 0 || x.state_space.speed() < cmp[std::size_t(best)].state_space.speed()) best = Eigen::Index(i);
    }
    return best;
  };

  // a physical weighting gets the structure analysed and, when it has no flight condition of
  // its own, the design condition: V_d = design_fraction * V_f(p-k) (pk_speed > 0), or the
  // middle of the sweep
  auto completed = [&](rfa::PhysicalWeighting p, double pk_speed) {
    p.structure = st;
    if (!(p.flight.velocity > 0)) {
      const Eigen::VectorXd V = flutter::sweep_velocities(sweep.velocities, sweep.n_dev);
      p.flight = sweep.condition(pk_speed > 0 ? options.design_fraction * pk_speed : 0.5 * (V(0) + V(V.size() - 1)));
    }
    res.design_velocity = p.flight.velocity;
    return p;
  };

  if (!options.validate) {
    rfa::AnyWeighting weighting = options.weighting.value_or(rfa::AnyWeighting{});  // automatic: uniform
    if (const rfa::PhysicalWeighting* p = std::get_if<rfa::PhysicalWeighting>(&weighting.value()))
      weighting = completed(*p, 0.0);
    const rfa::FitResult<double> fit = rfa::Fitter<double, rfa::MinimumState<>, rfa::AnyWeighting>(shared, ms, weighting).fit(table);
    res.fit = fit;
    if (fit.status != Status::ok && fit.status != Status::not_converged) {
      res.status = fit.status;
      res.message = "fit: " + fit.message;
      return res;
    }
    res.state_space = sweep_of(fit, sweep);
    for (const flutter::Crossing& c : res.state_space.crossings) {
      CrossingComparison x;
      x.state_space = c;
      res.comparison.push_back(x);
    }
    res.first = first_onset(res.comparison);
    if (res.first >= 0) {
      res.flutter_speed = res.comparison[std::size_t(res.first)].state_space.speed();
      res.flutter_frequency = res.comparison[std::size_t(res.first)].state_space.omega();
    }
    res.status = res.state_space.status == Status::no_crossing || res.first < 0 ? Status::no_crossing
                                                                                : res.state_space.status;
    res.message = "validation off: state-space answer not checked against p-k";
    return res;
  }

  const double k_table_max = table.k(table.size() - 1);
  // ---- 1. p-k on the tabulated data
  res.pk = flutter::pk_sweep(st, table, sweep, options.pk);
  // p-k on each fit's Q~(ik) for the roots outside their plain rule: the structure and the
  // table p-k ran on
  detail::PkOnFit pk_on_fit;
  pk_on_fit.M = st.Mhh;
  pk_on_fit.B = st.Bhh;
  pk_on_fit.K = st.Khh;
  pk_on_fit.table = &table;
  const int pk_unstable_at_start = int(flutter::initial_instability(res.pk, options.sweep).branches.size());
  const Eigen::Index jp = res.pk.first(flutter::CrossingKind::flutter);
  double k_f = 0.0;
  std::string pk_note;
  if (res.pk.status == Status::not_converged) pk_note = "p-k: " + res.pk.message + "; ";
  if (jp >= 0) {
    const flutter::Crossing& c = res.pk.crossings[std::size_t(jp)];
    res.pk_flutter_speed = c.speed();
    res.pk_flutter_frequency = c.omega();
    k_f = c.omega() * table.semichord / c.speed();
    res.pk_flutter_k = k_f;
  }
  // ---- 2. the fitted table: k_f added so the fit can be matched there
  const bool match = options.match_at_flutter && k_f > 0;
  AeroTable tf = match ? with_point(table, k_f) : table;
  double k_lo = 0, k_hi = 0;
  flutter_k_range(tf, k_f, k_lo, k_hi);
  rfa::FitOptions fo = shared;
  fo.roots.resize(0);
  if (match)
    for (Eigen::Index j = 0; j < tf.nh; ++j) {
      rfa::TermConstraint c = fo.constraints.default_set.value_or(rfa::TermConstraint{});
      c.imag = rfa::ImagRule::match;
      c.kg = k_f;
      c.real = rfa::RealRule::match;
      c.kf = k_f;
      if (c.steady && !(tf.k(0) == 0.0 || tf.k(0) <= fo.constraints.steady_k_max)) c.steady = false;
      fo.constraints.columns[j] = c;
    }
  // the weightings tried at each lag count, in order; physical at a design condition below
  // the p-k flutter speed
  auto physical_possible = [&](const rfa::PhysicalWeighting& p) {
    return (tf.nc == 0 || (p.actuator.a3 > 0 && p.phi_sh.rows() == tf.nc)) && (tf.ng == 0 || p.phi_zh.rows() == tf.ng);
  };
  const double pk_speed = jp >= 0 ? res.pk_flutter_speed : 0.0;
  std::vector<rfa::AnyWeighting> weightings;
  if (!options.weighting) {
    weightings.push_back(rfa::UniformWeighting{});
    if (physical_possible(options.physical)) weightings.push_back(completed(options.physical, pk_speed));
  } else if (const rfa::PhysicalWeighting* p = std::get_if<rfa::PhysicalWeighting>(&options.weighting->value())) {
    ASE_THROW_UNLESS(physical_possible(*p), where << ": option 'weighting' (physical) needs 'actuator' and "
                                                     "'phi_sh' for the control columns and 'phi_zh' for the gust "
                                                     "columns; found them missing");
    weightings.push_back(completed(*p, pk_speed));
  } else {
    weightings.push_back(*options.weighting);
  }

  // ---- 3. adaptation
  struct Candidate {
    rfa::FitResult<double> fit;
    flutter::FlutterSweep ss;
    std::vector<CrossingComparison> cmp;
    std::vector<Eigen::Index> missed;
    Eigen::Index first = -1;
    RootLocusComparison roots;
    double score = std::numeric_limits<double>::infinity();
    std::size_t attempt = 0;
  };
  std::optional<Candidate> best;
  auto run_fit = [&](const rfa::AnyWeighting& w, const Eigen::VectorXd& roots, bool optimize,
                     FitAttempt& at) -> rfa::FitResult<double> {
    rfa::FitOptions o = fo;
    o.roots = roots;
    // one Fitter: the weighting is a run-time policy value
    const rfa::Fitter<double, rfa::MinimumState<>, rfa::AnyWeighting> fitter(o, ms, w);
    if (!optimize) return fitter.fit(tf);
    rfa::RootOptimizationResult ro = rfa::optimize_roots(fitter, tf, roots);
    at.roots = ro.roots_after;
    return ro.fit;
  };
  bool accepted = false;
  std::optional<Candidate> best_validated;  // the validated fit nearest the band (when none meets it)
  int stop_after_lags = -1;                     // the last lag count tried once one is validated
  // one fit against p-k: the crossings, the root loci, the band; true when accepted
  auto record = [&](const FitAttempt& at) {
    res.attempts.push_back(at);
    if (options.on_attempt) options.on_attempt(at);
  };
  const double v_roots = jp >= 0 ? options.root_velocity_limit * res.pk_flutter_speed : 0.0;
  // the sweep's first velocity alone (a one-point sweep: the roots the full sweep has there)
  flutter::SweepCase first_velocity = sweep;
  first_velocity.velocities = Eigen::VectorXd::Constant(1, flutter::sweep_velocities(sweep.velocities, sweep.n_dev)(0));
  first_velocity.n_dev = 1;
  // What no sweep can mend, seen at the first velocity: state-space branches unstable there
  // where p-k's are not, or (roots_decide) a root there outside its tolerance or unstable and
  // spurious. Either rejects the attempt whatever the rest of the sweep holds (each point of
  // the root loci is judged alone), so such an attempt is not swept. True: rejected, `at`
  // says why.
  auto rejected_at_first_velocity = [&](const rfa::FitResult<double>& fit, FitAttempt& at) {
    if (!options.screen_first_velocity) return false;
    const flutter::FlutterSweep s0 = sweep_of(fit, first_velocity);
    if (s0.roots.cols() != 1) return false;  // the eigen-solution failed: the full sweep reports it
    const int unstable =
        std::max(0, int(flutter::initial_instability(s0, options.sweep).branches.size()) - pk_unstable_at_start);
    RootLocusComparison r0;
    if (options.validate_roots && options.roots_decide) {
      pk_on_fit.fit = &fit.approximation;
      r0 = detail::compare_root_loci(s0, res.pk, sweep, k_table_max, options, v_roots, pk_on_fit, true);
    }
    const bool roots_outside = r0.compared && !r0.within;
    if (unstable == 0 && !roots_outside) return false;
    at.swept = false;
    at.unstable_at_start = unstable;
    std::string note;
    if (unstable > 0)
      note = std::to_string(unstable) + " state-space branch(es) unstable from the first velocity where p-k is stable";
    if (roots_outside) {
      at.root_excess = r0.worst_excess;
      for (const ModeRootError& me : r0.modes) at.modes_outside += me.within ? 0 : 1;
      at.spurious_roots = int(r0.spurious.size());
      note += (note.empty() ? "root loci: " : "; root loci: ") + r0.note;
    }
    at.note = note + " (seen at the first velocity; not swept)";
    return true;
  };
  // the attempts rejected at the first velocity (their fits and indices into res.attempts):
  // swept only when no attempt is accepted, for the score that picks the one returned
  std::vector<std::pair<rfa::FitResult<double>, std::size_t>> unswept;
  // the sweep of a fit and its comparison with p-k (crossings, root loci): true when its
  // first onset is validated and its root loci are within (roots_decide)
  auto assess = [&](const rfa::FitResult<double>& fit, FitAttempt& at, Candidate& cand) {
    cand.fit = fit;
    cand.ss = sweep_of(fit, sweep);
    detail::compare_crossings(cand.ss, res.pk, options, cand.cmp, cand.missed);
    cand.first = first_onset(cand.cmp);
    double first_speed = std::numeric_limits<double>::infinity();
    if (cand.first >= 0) first_speed = cand.cmp[std::size_t(cand.first)].state_space.speed();
    for (const CrossingComparison& x : cand.cmp)
      if (x.spurious) ++at.spurious;
    int spurious_below = 0;
    for (const CrossingComparison& x : cand.cmp)
      if (x.spurious && x.state_space.speed() <= first_speed) ++spurious_below;
    // unstable roots at the first velocity that p-k does not have: spurious, and no
    // crossing reports them
    at.unstable_at_start = std::max(
        0, int(flutter::initial_instability(cand.ss, options.sweep).branches.size()) - pk_unstable_at_start);
    spurious_below += at.unstable_at_start;
    bool ok_first = false;
    if (jp < 0) {
      ok_first = cand.first < 0 && at.spurious == 0 && at.unstable_at_start == 0;
      cand.score = at.spurious + at.unstable_at_start;
      if (at.unstable_at_start > 0)
        at.note = std::to_string(at.unstable_at_start) +
                  " state-space branch(es) unstable from the first velocity where p-k is stable";
      else if (!ok_first) at.note = "p-k finds no flutter onset but the state space has one";
    } else if (cand.first < 0) {
      at.note = "no state-space counterpart of the first p-k flutter onset";
    } else {
      const CrossingComparison& x = cand.cmp[std::size_t(cand.first)];
      at.speed_difference = x.speed_difference;
      at.frequency_difference = x.frequency_difference;
      const bool same = x.pk_index == jp;
      ok_first = same && std::abs(x.speed_difference) <= options.speed_tolerance &&
                 std::abs(x.frequency_difference) <= options.frequency_tolerance && spurious_below == 0;
      cand.score = std::abs(x.speed_difference) + std::abs(x.frequency_difference) + (same ? 0.0 : 1.0) +
                   spurious_below;
      if (!same) at.note = "the first state-space onset is the counterpart of a later p-k onset";
      else if (at.unstable_at_start > 0)
        at.note = std::to_string(at.unstable_at_start) +
                  " state-space branch(es) unstable from the first velocity where p-k is stable";
      else if (spurious_below > 0) at.note = std::to_string(spurious_below) + " spurious onset(s) below the first flutter speed";
      else if (!ok_first) at.note = "outside the tolerances";
    }
    // every p-k root has its state-space counterpart, and no unstable root is spurious
    if (options.validate_roots) {
      pk_on_fit.fit = &fit.approximation;
      cand.roots = detail::compare_root_loci(cand.ss, res.pk, sweep, k_table_max, options, v_roots, pk_on_fit);
      at.root_excess = cand.roots.worst_excess;
      for (const ModeRootError& me : cand.roots.modes) at.modes_outside += me.within ? 0 : 1;
      at.spurious_roots = int(cand.roots.spurious.size());
      if (options.roots_decide && cand.roots.compared && !cand.roots.within) {
        if (ok_first || at.note.empty()) at.note = "root loci: " + cand.roots.note;
        else at.note += "; root loci: " + cand.roots.note;
        ok_first = false;
        cand.score += 1.0 + 0.01 * std::min(cand.roots.worst_excess, 100.0) + 0.01 * at.spurious_roots;
      }
    }
    return ok_first;
  };
  auto evaluate = [&](const rfa::FitResult<double>& fit, FitAttempt& at) {
    // once a fit is validated, the band error alone decides between validated fits: a fit
    // that reproduces Q(ik) in the band no better than the best validated one cannot be the
    // answer, so it is not swept (the answer is the same as with the sweep)
    if (best_validated) {
      const double be = detail::band_error(fit.approximation, table, options.band_k_max);
      const FitAttempt& bv = res.attempts[best_validated->attempt];
      if (!(be < bv.band_error)) {
        at.band_error = be;
        std::ostringstream os;
        os << "not swept: Q(ik) reproduced to " << be << " up to k = " << options.band_k_max
           << ", no better than the validated fit with " << bv.lags << " lags (" << bv.band_error
           << "), so it cannot be the answer";
        at.note = os.str();
        record(at);
        return false;
      }
    }
    if (rejected_at_first_velocity(fit, at)) {
      record(at);
      unswept.emplace_back(fit, res.attempts.size() - 1);
      return false;
    }
    Candidate cand;
    const bool ok_first = assess(fit, at, cand);
    // the band of the margin and gust analyses: a validated fit that misses it is kept (the
    // one nearest the band wins) while the adaptation looks band_extra_lags lag counts further
    bool band_met = true;
    if (ok_first && options.band_k_max > 0) {
      at.band_error = detail::band_error(fit.approximation, table, options.band_k_max);
      band_met = at.band_error <= options.band_tolerance;
      if (!band_met)
        at.note = "validated, but Q(ik) reproduced only to " + std::to_string(at.band_error) +
                  " (relative) up to k = " + std::to_string(options.band_k_max) +
                  ", the band of the margin and gust analyses (tolerance " + std::to_string(options.band_tolerance) + ")";
    }
    at.accepted = ok_first;
    cand.attempt = res.attempts.size();
    record(at);
    if (ok_first && options.band_k_max > 0) {
      // with a band: the validated fit that reproduces Q(ik) best there, over the first
      // validated lag count and band_extra_lags more
      if (!best_validated || at.band_error < res.attempts[best_validated->attempt].band_error)
        best_validated = std::move(cand);
      if (stop_after_lags < 0) stop_after_lags = int(at.lags) + options.band_extra_lags;
      return false;
    }
    if (ok_first || !best || cand.score < best->score) best = std::move(cand);
    if (ok_first) accepted = true;
    return ok_first;
  };
  // the caller's fits first (the model's own "rfa" settings): one attempt each
  for (const rfa::FitResult<double>& fit : options.candidates) {
    if (accepted) break;
    FitAttempt at;
    at.supplied = true;
    at.lags = fit.approximation.aero_states();
    at.roots = fit.approximation.R;
    at.fit_status = fit.status;
    at.fit_error = fit.relative_error;
    if (fit.status != Status::ok && fit.status != Status::not_converged) {
      at.note = "supplied fit not usable: status " + std::string(to_string(fit.status));
      record(at);
      continue;
    }
    evaluate(fit, at);
  }
  for (int nl = options.min_lags; nl <= options.max_lags && !accepted && (stop_after_lags < 0 || nl <= stop_after_lags);
       ++nl) {
    const Eigen::VectorXd roots = flutter_roots(nl, k_lo, k_hi);
    for (int pass = 0; pass < (options.optimize_roots ? 2 : 1) && !accepted; ++pass) {
      for (const rfa::AnyWeighting& w : weightings) {
        FitAttempt at;
        at.lags = nl;
        at.weighting = w.name();
        at.optimized_roots = pass == 1;
        at.matched_at_flutter = match;
        at.roots = roots;
        rfa::FitResult<double> fit;
        try {
          fit = run_fit(w, roots, pass == 1, at);
        } catch (const invalid_input& e) {
          at.fit_status = Status::degenerate;
          at.note = std::string("fit not possible: ") + e.what();
          record(at);
          continue;
        }
        at.fit_status = fit.status;
        at.fit_error = fit.relative_error;
        if (fit.status != Status::ok && fit.status != Status::not_converged) {
          at.note = "fit failed: " + fit.message;
          record(at);
          continue;
        }
        if (evaluate(fit, at)) break;
      }
    }
  }
  // nothing accepted: the attempts rejected at the first velocity are swept, and the best
  // score of all (the first attempt among equal scores) picks the one returned, as if each
  // had been swept in its turn
  if (!accepted && !best_validated)
    for (auto& [fit, index] : unswept) {
      FitAttempt& at = res.attempts[index];
      at.swept = true;
      at.note.clear();
      at.unstable_at_start = at.modes_outside = at.spurious_roots = 0;
      at.root_excess = std::numeric_limits<double>::quiet_NaN();
      Candidate cand;
      assess(fit, at, cand);
      cand.attempt = index;
      if (!best || cand.score < best->score || (cand.score == best->score && cand.attempt < best->attempt))
        best = std::move(cand);
    }
  // no fit met the band: the validated one nearest to it is the answer (a warning of the
  // analyses that need the band, ValidatedFlutterResult::band_met)
  if (!accepted && best_validated) {
    res.band_met = res.attempts[best_validated->attempt].band_error <= options.band_tolerance;
    best = std::move(best_validated);
    accepted = true;
  }
  if (!best) {
    res.status = Status::not_converged;
    res.message = pk_note + "no fit could be made (" + std::to_string(res.attempts.size()) + " attempts); last: " +
                  (res.attempts.empty() ? std::string("none") : res.attempts.back().note);
    return res;
  }
  res.table = tf;
  res.attempt = Eigen::Index(best->attempt);
  res.fit = best->fit;
  res.state_space = best->ss;
  res.comparison = best->cmp;
  res.pk_missed = best->missed;
  res.roots = best->roots;
  res.first = best->first;
  if (res.first >= 0) {
    const CrossingComparison& x = res.comparison[std::size_t(res.first)];
    res.flutter_speed = x.state_space.speed();
    res.flutter_frequency = x.state_space.omega();
    if (x.matched) {
      res.speed_difference = (x.state_space.speed() - res.pk_flutter_speed) / res.pk_flutter_speed;
      res.frequency_difference =
          (x.state_space.omega() - res.pk_flutter_frequency) / res.pk_flutter_frequency;
    }
  }
  res.validated = accepted;
  std::ostringstream os;
  os << pk_note;
  if (accepted) {
    if (jp < 0) {
      res.status = Status::no_crossing;
      os << "no flutter onset in the sweep (p-k and state space agree)";
    } else {
      res.status = Status::ok;
      os << "validated against p-k: first flutter onset within " << options.speed_tolerance * 100
         << " % speed / " << options.frequency_tolerance * 100 << " % frequency with "
         << res.aero_states() << " aerodynamic states";
    }
  } else {
    res.status = Status::not_converged;
    os << "not validated: no fit with " << options.min_lags << ".." << options.max_lags
       << " lags met the tolerances against p-k (" << res.attempts.size()
       << " attempts); best attempt returned (" << res.attempts[best->attempt].lags << " lags, "
       << res.attempts[best->attempt].weighting << " weights"
       << (res.attempts[best->attempt].optimized_roots ? ", optimized roots" : "")
       << "): " << res.attempts[best->attempt].note;
  }
  if (!res.band_met)
    os << "; in the band of the margin and gust analyses (k <= " << options.band_k_max
       << ") the fit reproduces Q(ik) only to " << res.attempts[best->attempt].band_error << " (tolerance "
       << options.band_tolerance << "), the nearest of the validated fits";
  if (res.fit.steady_k > 0) os << "; " << res.fit.message;
  res.message = os.str();
  return res;
}

}  // namespace ase::analysis


#if !ASE_COMPILED
#include "ase/analysis/validated_flutter-inl.hpp"
#endif

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#define ASE_INSTANTIATION_UNIT ASE_INSTANTIATE_ANALYSIS_VALIDATED_FLUTTER
#include "ase/core/instantiation.hpp"
#ifdef ASE_INST_
namespace ase::analysis {
ASE_INST_ ValidatedFlutterResult validated_flutter<Eigen::Dynamic, Eigen::Dynamic>(
    const modal::GeneralizedMatrices<double, Eigen::Dynamic, Eigen::Dynamic>&, const AeroTable&,
    const flutter::SweepCase&, const ValidatedFlutterOptions&);
}  // namespace ase::analysis
#undef ASE_INST_
#endif
