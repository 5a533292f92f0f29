#pragma once
/// \file pk.hpp
/// \brief Frequency-domain p-k flutter solution on the tabulated Q(ik) (spline
/// interpolated in k) and the h-set structural matrices: an independent check
/// of the state-space flutter speed, whose difference measures the error the
/// rational approximation of chapter 3 introduces.
///
/// At velocity V and q = ρV²/2, each mode's root p = s is found by iterating
/// \f[ \left( M_{hh} s^2 + \big(B_{hh} + \tfrac{q b}{V} \tfrac{Q^I_{hh}(k)}{k}\big) s
///     + K_{hh} + q\,Q^R_{hh}(k) \right) \xi = 0, \qquad k = |\mathrm{Im}\,s|\,b / V, \f]
/// (the aerodynamic damping form of the p-k method). On the flutter boundary
/// s = iω, k = ωb/V and the equation is exactly the flutter determinant of
/// Section 3.5 with the tabulated Q(ik), so the flutter speed carries only the
/// interpolation error in k.

#include <complex>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/parallel.hpp"
#include "ase/flutter/sweep.hpp"
#include "ase/modal/generalized.hpp"

namespace ase::flutter {

/// \brief Cubic spline in k of every entry of Q_hh(ik) of an AeroTable (parabolic
/// run-out ends, so the k² added-mass terms are interpolated exactly).
///
/// Outside the tabulated range the end cubic's tangent line is used (linear
/// extrapolation); extrapolated() tells whether the last evaluation did so.
class QhhSpline {
 public:
  /// \brief Build from the h-rows and h-columns of a validated table.
  ASE_INLINE explicit QhhSpline(const AeroTable& table);

  /// Q_hh at reduced frequency k >= 0.
  Eigen::MatrixXcd value(double k) const { return eval(k, false); }
  /// dQ_hh/dk at k.
  Eigen::MatrixXcd derivative(double k) const { return eval(k, true); }
  /// True if the last evaluation was outside the tabulated range.
  bool extrapolated() const noexcept { return extrapolated_; }
  /// Largest tabulated k.
  double k_max() const noexcept { return k_(k_.size() - 1); }

 private:
  ASE_INLINE Eigen::MatrixXcd eval(double k, bool deriv) const;
  ASE_INLINE Eigen::MatrixXcd eval_in(double k, bool deriv) const;
  Eigen::VectorXd k_;
  std::vector<Eigen::MatrixXcd> y_, m_;
  mutable bool extrapolated_ = false;
};

/// \brief How pk_sweep() solves the p-k equation of each mode at each velocity.
enum class PkSolver {
  /// Newton on the n_h x n_h flutter matrix (one complex LU per step) with a predictor
  /// in V; the full eigen-solution (eigen) only at the first velocity and at doubtful
  /// points (no convergence, a root claimed twice, a jump towards another root,
  /// a root near the real axis).
  newton,
  /// The reference: the fixed point k <- |Im s| b / V, every iteration one full
  /// eigen-solution of the 2 n_h first-order system (the NASTRAN-style PK).
  eigen
};

/// \brief Options of pk_sweep().
struct PkOptions {
  PkSolver solver = PkSolver::newton;  ///< Newton with a predictor (default) or the eigen reference
  int max_iterations = 100;   ///< eigen solver: p-k iterations per mode and velocity
  double k_tol = 1e-12;       ///< eigen solver: convergence |Δk| <= k_tol * max(k, k_floor)
  /// absolute floor of the k tolerance (real roots have k = 0); also the real-root
  /// tolerance: a root with |Im s| b / V <= k_floor is real (a divergence when it crosses)
  double k_floor = 1e-6;
  int newton_iterations = 25;  ///< Newton: steps per mode and velocity before the eigen fallback
  /// Newton: converged when the step |Δs| <= newton_tol * max(|s|, k_floor V / b), or when
  /// the quadratic estimate of the remaining error, |Δs|³ / |Δs_prev|², is below a tenth of that
  double newton_tol = 1e-11;
  double damping_tol = 1e-8;  ///< neutral band of Re s, as SweepOptions::damping_tol
  bool refine = true;         ///< refine crossings in V (Illinois regula falsi, core/bracketing.hpp)
  int refine_iterations = 80; ///< maximum refinement steps
  double refine_tol = 1e-11;  ///< relative velocity tolerance
  /// Threads (>= 1) for the modes of each velocity (each mode's iteration is independent;
  /// the continuation from one velocity to the next is serial) and for the crossing
  /// refinements; the result is identical bit for bit for any thread count.
  int threads = 1;
  /// Progress: called with (velocities done, velocities in the sweep) after each sweep
  /// velocity, one call at a time: pk_sweep() calls it from the calling thread, pk_sweeps()
  /// counts the velocities of all its cases and, with the cases in parallel, calls it from
  /// their threads under a lock; empty: no calls.
  std::function<void(long done, long total)> on_progress;
};

/// \brief Why Newton left roots doubtful (PkSweep), one count per root and test: the first
/// test a root failed.
struct PkDoubtCounts {
  Eigen::Index not_converged = 0;  ///< Newton did not converge (or reached the real axis)
  /// moved from its start by more than half the distance to another mode's prediction or
  /// to its conjugate (shared path: converged to another eigenvalue's root)
  Eigen::Index moved_far = 0;
  Eigen::Index switching = 0;      ///< another mode's new root lies nearer to its previous root
  Eigen::Index claimed_twice = 0;  ///< another mode converged to the same root
  Eigen::Index total() const noexcept { return not_converged + moved_far + switching + claimed_twice; }
};

/// \brief Result of a p-k sweep.
///
/// Row j of every nh x n_points array is mode j, continued from its in-vacuo root
/// (modes by increasing in-vacuo frequency; real in-vacuo pairs, e.g. rigid-body
/// modes, one start per pair, last).
struct PkSweep {
  std::vector<FlightCondition> conditions;  ///< one per sweep point
  Eigen::MatrixXcd roots;      ///< nh x n_points: the root s of each mode (Im s >= 0; 0 for real roots)
  Eigen::MatrixXd k;           ///< reduced frequency |Im s| b / V of each root
  Eigen::MatrixXd damping;     ///< γ = Re s / |Im s| (±inf for real roots)
  /// nh x n_points: the iteration of the root converged
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> converged;
  /// nh x n_points: the root's k lies beyond the table (k > k_max, or below the first
  /// tabulated k by more than the table's first step): Q there is extrapolated
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> extrapolated;
  /// nh x n_points: the second real root of mode j's pair. A mode that starts as an
  /// oscillating pair and coalesces on the real axis has two real roots there; roots(j, ·)
  /// follows one, second_roots(j, ·) the other (converged, real, k = 0), from the split
  /// of the pair until it rejoins. NaN where the mode's root is complex, where the mode
  /// started real (rigid-body and overdamped pairs: the separation gives those roots to
  /// their modes), and where no real root of the system is left unclaimed by the modes.
  Eigen::MatrixXd second_roots;
  /// human-readable warnings (extrapolated roots, per mode; iterations that did not
  /// converge on an extrapolated k); they do not change status
  std::vector<std::string> warnings;
  std::vector<Crossing> crossings;  ///< flutter/divergence crossings (branch = mode), by velocity
  /// not_converged if the iteration of a root inside the table failed (see message),
  /// no_crossing if there is no crossing, ok otherwise
  Status status = Status::ok;
  std::string message;         ///< where an iteration failed
  Eigen::Index newton_roots = 0;  ///< roots solved by Newton (PkSolver::newton)
  /// roots Newton left doubtful after its starts at the prediction and at the previous root;
  /// each is solved by Newton from an eigenvalue of a shared eigen-solution, and only where
  /// that is still doubtful by the full eigen iteration
  Eigen::Index doubtful_roots = 0;
  Eigen::Index eigen_solutions = 0;  ///< eigen-solutions of the 2 n_h system shared by doubtful roots
  Eigen::Index eigen_roots = 0;   ///< roots solved by the full eigen iteration (start, doubtful points)
  /// two modes on one root: eigen-solutions taken to give the later mode another root,
  /// and the reference iterations among its restarts (where Newton from the unclaimed
  /// eigenvalue did not settle it)
  Eigen::Index separate_solutions = 0;
  Eigen::Index separate_iterations = 0;
  PkDoubtCounts doubt_prediction;  ///< roots doubtful after Newton from the prediction, by reason
  PkDoubtCounts doubt_previous;    ///< of those, still doubtful after Newton from the previous root
  /// of those, after Newton from a shared eigenvalue: not_converged and moved_far take the
  /// reference iteration; claimed_twice stand and go to the separation of modes on one root
  PkDoubtCounts doubt_shared;
  /// second real roots: solved by Newton from their predictor, and taken from an
  /// eigen-solution of the real system at k = 0 (a split, or Newton doubtful)
  Eigen::Index second_newton = 0;
  Eigen::Index second_solutions = 0;
  /// True if some root is extrapolated.
  bool any_extrapolated() const { return extrapolated.size() > 0 && extrapolated.any(); }
  /// The second real root of mode j at point kpt (NaN: none; see second_roots).
  double second_root(Eigen::Index j, Eigen::Index kpt) const {
    return second_roots.size() > 0 ? second_roots(j, kpt) : std::numeric_limits<double>::quiet_NaN();
  }
  /// Index into crossings of the lowest-speed onset of the given kind, or -1.
  Eigen::Index first(CrossingKind kind = CrossingKind::flutter) const {
    Eigen::Index best = -1;
    for (size_t i = 0; i < crossings.size(); ++i)
      if (crossings[i].kind == kind && crossings[i].onset &&
          (best < 0 || crossings[i].speed() < crossings[size_t(best)].speed()))
        best = Eigen::Index(i);
    return best;
  }
};
namespace detail {

/// One p-k solution of one mode at one condition, starting at s0.
struct PkRoot {
  std::complex<double> s;
  double k = 0;
  bool converged = false;
  bool extrapolated = false;
  bool duplicate = false;  ///< shares its root with another mode and no other root was found
};

/// Newton on the p-k equation F(s) ξ = 0 of one mode at one condition, bordered by
/// c^H ξ = 1, in the real unknowns (Re s, Im s, ξ):
///   F(s) = M s² + (B + (q b / V) Q^I(k) / k) s + K + q Q^R(k),  k = |Im s| b / V,
///   ∂F/∂(Re s) = 2 M s + B + (q b / V) Q^I/k,
///   ∂F/∂(Im s) = i ∂F/∂(Re s) + (b / V) ((q b / V) d(Q^I/k)/dk s + q dQ^R/dk)
/// (F is not analytic in s: k depends on |Im s|). One complex LU of F per step: with
/// u = F⁻¹ ∂F/∂(Re s) ξ, v = F⁻¹ ∂F/∂(Im s) ξ the step (δx, δy) solves the 2 x 2 real
/// system c^H (δx u + δy v) = -1 and ξ <- -(δx u + δy v). The first step's LU also
/// gives the start vector by one inverse iteration, ξ0 = F(s0)⁻¹ xi. A real start
/// (Im s0 == 0) stays real: k = 0, F is a real quadratic matrix polynomial with the
/// slope Q^I/k -> dQ^I/dk(0), and the same step is taken with one real LU. A complex
/// iterate that reaches the real axis (k <= k_floor) stops unconverged (the caller
/// falls back to the eigen iteration, which decides between the real roots and the
/// pair). On return xi holds the converged vector.
ASE_INLINE PkRoot pk_newton(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K, const Eigen::MatrixXd& B,
                            const QhhSpline& Q, double V, double rho, double b, std::complex<double> s0,
                            Eigen::VectorXcd& xi, const PkOptions& o);

/// The p-k sweep of pk_sweep() on the h-set matrices M, B, K (double).
ASE_INLINE PkSweep pk_sweep_hh(const Eigen::MatrixXd& M, const Eigen::MatrixXd& B, const Eigen::MatrixXd& K,
                               const AeroTable& table, const SweepCase& sweep, const PkOptions& options);
}  // namespace detail

/// \brief p-k flutter sweep of one Mach-density case.
///
/// Starts each mode at its in-vacuo root and continues it from velocity to velocity.
/// PkSolver::eigen (the reference): the converged root of one velocity starts the
/// fixed-point iteration of the next, one full eigen-solution per iteration.
/// PkSolver::newton (default): per mode a predictor (the in-vacuo root at the first
/// velocity, then a Lagrange polynomial in V through the last three roots of the same
/// kind) and Newton on the n_h x n_h flutter matrix (detail::pk_newton; its LU kept for
/// chord steps while each step shrinks the last by 10x or more); real in-vacuo
/// starts (rigid-body pairs) take the reference iteration at the first velocity. A root
/// is doubtful when Newton does not converge, when the root moved from its start by more
/// than half the distance of the start to another mode's prediction or to its own
/// conjugate, when another mode's new root lies nearer to the mode's previous root (mode
/// switching), or when two modes converged to one root. A doubtful root is solved by
/// Newton again from the previous root; if still doubtful, by Newton from the eigenvalue
/// nearest the previous root of the 2 n_h first-order system near the previous root's k
/// (one eigen-solution per group of doubtful roots whose k agree to 30 %, at the group's
/// middle k, shared by the group); that root stands also where another mode holds it
/// (two modes crossing in frequency: the separation gives the later mode the unclaimed
/// root nearest its previous root); only if it is doubtful otherwise, by the reference
/// iteration from the previous root. Crossings of Re s through zero are found like
/// flutter_sweep()'s (ase::sign_changes), refined by the Illinois variant of regula falsi
/// on the velocity (ase::illinois_root), and classified by the root at the crossing
/// (the refined one; unrefined: the end root nearer the axis): real (k <= k_floor) is
/// divergence, complex is flutter. Where a mode's pair has split on the real axis, the
/// other real root is followed too (PkSweep::second_roots, detail::pk_second_roots); its
/// crossings through zero are divergences of that mode (branch = mode) at the exact q_D.
/// \param structure h-set matrices Mhh, Bhh, Khh (double)
/// \param table tabulated Q(ik); only its hh block is used
/// \param sweep velocities, n_dev, density/Mach; its semichord must equal the table's
template <int NH, int NC>
PkSweep pk_sweep(const modal::GeneralizedMatrices<double, NH, NC>& structure,
                 const AeroTable& table, const SweepCase& sweep, const PkOptions& options = {}) {
  return detail::pk_sweep_hh(structure.Mhh, structure.Bhh, structure.Khh, table, sweep, options);
}

/// \brief p-k sweeps of several Mach-density cases at once: element i equals
/// pk_sweep(structure, table, cases[i], options) bit for bit. With at least as many cases
/// as options.threads the cases run in parallel, one thread each; otherwise one after
/// the other, each with options.threads.
template <int NH, int NC>
std::vector<PkSweep> pk_sweeps(const modal::GeneralizedMatrices<double, NH, NC>& structure,
                               const AeroTable& table, const std::vector<SweepCase>& cases,
                               const PkOptions& options = {}) {
  ASE_THROW_UNLESS(options.threads >= 1, "ase::flutter::pk_sweeps: argument 'options.threads' must be "
                                         ">= 1; found "
                                             << options.threads);
  const Eigen::Index nc = Eigen::Index(cases.size());
  const bool by_case = nc >= options.threads;
  PkOptions inner = options;
  if (by_case) inner.threads = 1;
  // progress over all cases: the velocities done so far, one call at a time
  long total = 0, done = 0;
  std::mutex progress;
  if (options.on_progress) {
    for (const SweepCase& c : cases) total += long(sweep_velocities(c.velocities, c.n_dev).size());
    inner.on_progress = [&](long, long) {
      const std::lock_guard<std::mutex> lock(progress);
      options.on_progress(++done, total);
    };
  }
  std::vector<PkSweep> out(cases.size());
  parallel_for(nc, by_case ? options.threads : 1, [&](Eigen::Index i, int) {
    out[size_t(i)] = pk_sweep(structure, table, cases[size_t(i)], inner);
  });
  return out;
}

/// \brief State-space against p-k flutter speed and frequency (lowest flutter onsets).
struct FlutterComparison {
  double velocity_state_space = 0.0;  ///< V_f from flutter_sweep
  double velocity_pk = 0.0;           ///< V_f from pk_sweep
  double frequency_state_space = 0.0; ///< ω_f, rad/s
  double frequency_pk = 0.0;          ///< ω_f, rad/s
  double velocity_difference = 0.0;   ///< V_ss - V_pk
  double relative_difference = 0.0;   ///< (V_ss - V_pk) / V_pk: the rational-approximation error
  double frequency_relative_difference = 0.0;  ///< (ω_ss - ω_pk) / ω_pk
  Status status = Status::ok;         ///< no_crossing if either sweep found no flutter onset
  std::string message;                ///< which, when status != ok
};

/// \brief The modes of a p-k sweep unstable at its first velocity, by the rule (and the
/// neutral bands of `o`) of the state-space sweep's initial_instability(): a first flutter
/// velocity read from the crossings alone says nothing of modes already unstable there.
/// `branches` are mode indices; `stable_from` the velocity of a mode's stabilizing crossing.
ASE_INLINE InitialInstability initial_instability(const PkSweep& s, const SweepOptions& o = {});

/// \brief Compare the lowest flutter onsets of a state-space and a p-k sweep.
ASE_INLINE FlutterComparison compare_flutter(const FlutterSweep& ss, const PkSweep& pk,
                                             CrossingKind kind = CrossingKind::flutter);

}  // namespace ase::flutter

#if !ASE_COMPILED
#include "ase/flutter/pk-inl.hpp"
#endif

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#define ASE_INSTANTIATION_UNIT ASE_INSTANTIATE_FLUTTER_PK
#include "ase/core/instantiation.hpp"
#ifdef ASE_INST_
namespace ase::flutter {
ASE_INST_ PkSweep pk_sweep<Eigen::Dynamic, Eigen::Dynamic>(const modal::GeneralizedMatrices<double, Eigen::Dynamic, Eigen::Dynamic>&, const AeroTable&, const SweepCase&, const PkOptions&);
}  // namespace ase::flutter
#undef ASE_INST_
#endif
