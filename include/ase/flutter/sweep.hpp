#pragma once
/// \file sweep.hpp
/// \brief The vocabulary of a flutter sweep, Section 5.3: the case (SweepCase and its
/// velocities, Eq. (5.19)), the options (SweepOptions), a crossing of the imaginary axis
/// (Crossing), the result (FlutterSweep) and the branches unstable from its first velocity
/// (initial_instability). The state-space sweep is flutter/boundary.hpp and
/// flutter/continuation.hpp; the p-k sweep (flutter/pk.hpp) reports the same crossings.

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/flight_condition.hpp"
#include "ase/flutter/roots.hpp"
#include "ase/flutter/tracking.hpp"

namespace ase::flutter {

/// \brief One Mach-density case of a flutter-boundary sweep.
struct SweepCase {
  Eigen::VectorXd velocities;  ///< n_vel major velocities V_m, strictly increasing, > 0
  int n_dev = 1;               ///< equal intervals between consecutive major velocities (5.19)
  double density = 0.0;        ///< ρ of the case (unless density_at is set)
  double mach = 0.0;           ///< Mach number of the case (unless mach_at is set)
  double semichord = 1.0;      ///< reference semichord b, copied into each FlightCondition
  /// Matched-point option: ρ(V) per velocity (e.g. a standard atmosphere at fixed Mach).
  std::function<double(double)> density_at;
  /// Matched-point option: Mach(V) per velocity (e.g. at fixed altitude).
  std::function<double(double)> mach_at;
  Loop loop = Loop::open;      ///< recorded in every crossing

  /// \brief The flight condition at velocity V (density and Mach matched if requested).
  FlightCondition condition(double V) const {
    FlightCondition c;
    c.velocity = V;
    c.density = density_at ? density_at(V) : density;
    c.mach = mach_at ? mach_at(V) : mach;
    c.semichord = semichord;
    return c;
  }
};

/// \brief The velocities of the sweep, Eq. (5.19) with V_m for q_m (a known
/// typo): \f$ V = V_m + (V_{m+1} - V_m)(k-1)/n_{dev} \f$, k = 1..n_dev, plus the last V.
ASE_INLINE Eigen::VectorXd sweep_velocities(const Eigen::VectorXd& major, int n_dev);

/// \brief Kind of a crossing of the imaginary axis.
enum class CrossingKind {
  flutter,    ///< a complex pair crosses (oscillatory instability)
  divergence  ///< a real root crosses zero (static instability)
};

/// \brief Short name of a CrossingKind.
inline const char* to_string(CrossingKind k) noexcept {
  return k == CrossingKind::flutter ? "flutter" : "divergence";
}

/// \brief One crossing of the imaginary axis by a tracked branch.
struct Crossing {
  CrossingKind kind = CrossingKind::flutter;  ///< flutter or divergence
  bool onset = true;          ///< true: stable -> unstable; false: the branch re-stabilizes
  Loop loop = Loop::open;     ///< open-loop plant or closed loop
  Eigen::Index branch = 0;    ///< branch index (row of FlutterSweep::roots)
  Eigen::Index point = 0;     ///< first sweep point beyond the crossing (k of (5.20))
  double velocity = 0.0;      ///< V_f by quadratic interpolation (5.21)/(5.23)
  double frequency = 0.0;     ///< ω_f (rad/s) by (5.22)/(5.24) with the denominator of (5.23); 0 for divergence
  bool quadratic = true;      ///< false: linear interpolation was used (fewer than 3 points, or
                              ///< the quadratic left the bracketing interval)
  double velocity_refined = 0.0;   ///< V_f from the bracketed secant on the branch (if refined)
  double frequency_refined = 0.0;  ///< ω_f there
  /// ok if refined; no_crossing if not requested; not_converged (refine_iterations
  /// reached) or not_finite (an eigen-solve failed) if refinement failed
  Status refine_status = Status::no_crossing;
  FlightCondition condition;  ///< the flight condition at the (refined if available) V_f

  /// The best available flutter/divergence speed (refined if refinement succeeded).
  double speed() const noexcept { return refine_status == Status::ok ? velocity_refined : velocity; }
  /// The best available frequency, rad/s.
  double omega() const noexcept {
    return refine_status == Status::ok ? frequency_refined : frequency;
  }
};

/// \brief Where flutter_sweep() computes eigenvectors for the branch tracking.
enum class SweepVectors {
  every_point,    ///< at every point (the reference: the cost always has the MAC term)
  when_ambiguous  ///< eigenvalues only, vectors only at the points (and their predecessors)
                  ///< where the eigenvalue-only assignment is in doubt (see ambiguity)
};

/// \brief Options of flutter_sweep().
struct SweepOptions {
  int threads = 1;                 ///< threads for the root computations (>= 1); results identical
  bool track = true;               ///< false: index-based branches (roots sorted by Im, Re) for comparison
  TrackingOptions tracking;        ///< branch-cost options
  /// A complex root is neutral (no sign) while |Re λ| <= damping_tol |Im λ|: uncoupled
  /// modes with round-off damping never produce a crossing.
  double damping_tol = 1e-8;
  /// A root is neutral while |λ| <= zero_tol * max|λ| on a branch that has stayed in
  /// this band from the first sweep point on (rigid-body zero roots, whose double roots
  /// split to ~sqrt(eps) real or complex pairs under round-off); a root that only passes
  /// near zero keeps its sign (a divergence is never hidden).
  double zero_tol = 1e-7;
  /// A root is real when |Im λ| <= real_tol * max(|λ|, scale).
  double real_tol = 1e-10;
  bool refine = true;              ///< refine each crossing on the branch with the system callable
  int refine_iterations = 60;      ///< maximum secant/bisection steps
  double refine_tol = 1e-11;       ///< relative velocity tolerance of the refinement
  bool keep_vectors = false;       ///< keep the eigenvectors of every point in the result
  /// every_point, or when_ambiguous: a point is decomposed with eigenvectors (and the
  /// MAC term enters its cost, as every_point's) only where some branch's eigenvalue
  /// cost to its assigned root exceeds `ambiguity` times its cost to the next-nearest
  /// root, or some root's cost to its branch exceeds `ambiguity` times the next-nearest
  /// branch's. The roots are those of every_point whenever the eigenvalue-only and the
  /// full assignments agree at the unambiguous points; keep_vectors forces every_point.
  SweepVectors vectors = SweepVectors::every_point;
  double ambiguity = 0.25;         ///< see vectors (0 < ambiguity < 1)
};

/// \brief Result of a flutter-boundary sweep.
struct FlutterSweep {
  Loop loop = Loop::open;                   ///< open or closed loop (from the case)
  std::vector<FlightCondition> conditions;  ///< one per sweep point
  Eigen::MatrixXcd roots;      ///< n x n_points: row = branch, column = sweep point
  Eigen::MatrixXd damping;     ///< γ = Re λ / |Im λ| per branch and point (±inf for real roots)
  std::vector<Eigen::MatrixXcd> vectors;  ///< per point, columns in branch order (if kept)
  std::vector<Crossing> crossings;        ///< every crossing, sorted by velocity
  Status status = Status::ok;  ///< no_crossing if none; not_converged/not_finite if an eigen-solve failed
  std::string message;         ///< what failed, where
  Eigen::Index vector_points = 0;  ///< points decomposed with eigenvectors for the tracking

  /// Index into crossings of the lowest-speed onset of the given kind, or -1.
  Eigen::Index first(CrossingKind kind = CrossingKind::flutter) const {
    Eigen::Index best = -1;
    for (size_t i = 0; i < crossings.size(); ++i)
      if (crossings[i].kind == kind && crossings[i].onset &&
          (best < 0 || crossings[i].speed() < crossings[size_t(best)].speed()))
        best = Eigen::Index(i);
    return best;
  }
  /// Frequencies Im λ per branch and point (rad/s).
  Eigen::MatrixXd frequency() const { return roots.imag(); }
};

/// \brief Branches of a sweep that are unstable at its first velocity, where no
/// crossing can report them (negative stiffness, an unstable compensator, or a
/// spurious unstable root of a rational approximation).
struct InitialInstability {
  bool unstable = false;               ///< some branch is unstable at the first velocity
  double velocity = 0.0;               ///< the first sweep velocity
  std::vector<Eigen::Index> branches;  ///< the unstable branches (one of each conjugate pair)
  std::vector<std::complex<double>> roots;  ///< their roots at the first velocity
  std::vector<double> stable_from;     ///< per branch: velocity of its first stabilizing crossing, 0: none
  double until = 0.0;                  ///< the highest stable_from; 0 when none re-stabilizes
  bool to_end = false;                 ///< some branch stays unstable over the whole sweep
};

/// \brief The branches of `s` unstable at its first velocity, with the neutral bands
/// of `o` (rigid-body zero roots and round-off damping of uncoupled modes do not count).
ASE_INLINE InitialInstability initial_instability(const FlutterSweep& s, const SweepOptions& o = {});

namespace detail {
/// The body of initial_instability() for a state-space sweep (FlutterSweep: one of each
/// conjugate pair counts) and a p-k sweep (PkSweep, flutter/pk.hpp: one root per mode, Im >= 0):
/// both hold `roots` (branch x point), `conditions` and `crossings` (branch = mode for p-k).
template <class Sweep>
InitialInstability initial_instability_of(const Sweep& s, const SweepOptions& o) {
  InitialInstability r;
  if (s.roots.cols() == 0 || s.conditions.empty()) return r;
  r.velocity = s.conditions[0].velocity;
  double scale = 0;
  for (Eigen::Index i = 0; i < s.roots.rows(); ++i) scale = std::max(scale, std::abs(s.roots(i, 0)));
  for (Eigen::Index i = 0; i < s.roots.rows(); ++i) {
    const std::complex<double> l = s.roots(i, 0);
    // one of each conjugate pair; real roots (|Im| at round-off) all count
    if (l.imag() < -o.real_tol * std::max(std::abs(l), 1.0)) continue;
    if (!(std::abs(l) > o.zero_tol * scale) || !(l.real() > o.damping_tol * std::abs(l.imag()))) continue;
    double from = 0.0;
    for (const Crossing& c : s.crossings)
      if (c.branch == i && !c.onset) {
        from = c.speed();
        break;
      }
    r.unstable = true;
    r.branches.push_back(i);
    r.roots.push_back(l);
    r.stable_from.push_back(from);
    if (from > 0) r.until = std::max(r.until, from);
    else r.to_end = true;
  }
  return r;
}
}  // namespace detail

}  // namespace ase::flutter

#if !ASE_COMPILED
#include "ase/flutter/sweep-inl.hpp"
#endif
