#pragma once
/// \file boundary.hpp
/// \brief Flutter boundary, Section 5.3: a sweep of major velocities with n_dev
/// subdivisions (5.19), robust branch tracking (tracking.hpp), detection of
/// every crossing of the imaginary axis (flutter: complex pair; divergence:
/// real root) and the quadratic interpolation (5.20)-(5.24) of each crossing,
/// optionally refined by a bracketed secant iteration on the tracked branch.
/// The roots of all velocities, the eigenvector correlations of consecutive points
/// and the crossing refinements are computed in parallel (std::thread); the branch
/// order, an O(n²) step per point, advances as points complete. The result does not
/// depend on the thread count. SweepVectors::when_ambiguous decomposes with
/// eigenvalues only and computes eigenvectors only where the order is in doubt.

#include <algorithm>
#include <complex>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "ase/core/bracketing.hpp"
#include "ase/core/config.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/core/flight_condition.hpp"
#include "ase/core/parallel.hpp"
#include "ase/flutter/roots.hpp"
#include "ase/flutter/sweep.hpp"
#include "ase/flutter/tracking.hpp"
#include "ase/linalg/eigen_solver.hpp"

namespace ase::flutter {

namespace detail {

/// Roots with unit-norm vectors of one system matrix (status not_finite / not_converged).
ASE_INLINE void roots_of(const Eigen::MatrixXd& A, linalg::RealEigenSolver& es, Roots& r,
              bool vectors = true);

/// Roots with vectors at every condition, in parallel (ase::parallel_for). Each
/// worker owns its eigen-solver (its workspace is reused from one velocity to the
/// next); every velocity is computed by the same code on its own matrix, so the
/// result does not depend on the thread count.
template <class System>
std::vector<Roots> roots_at(System& system, const std::vector<FlightCondition>& cond,
                            int threads) {
  const Eigen::Index np = Eigen::Index(cond.size());
  std::vector<Roots> out(cond.size());
  std::vector<linalg::RealEigenSolver> es(size_t(std::max(1, threads)));
  parallel_for(np, threads, [&](Eigen::Index k, int w) {
    roots_of(system(cond[size_t(k)]), es[size_t(w)], out[size_t(k)]);
  });
  return out;
}

/// -1 stable, +1 unstable, 0 neutral (round-off damping, rigid-body zero root).
/// The zero band |λ| <= zero_tol rmax applies only when `rigid`: to a branch that has
/// stayed within it from the first sweep point on (a rigid-body root, zero at V -> 0),
/// never to a root that merely passes near zero (a divergence).
ASE_INLINE int root_sign(std::complex<double> l, double rmax, const SweepOptions& o, bool& is_real,
                     bool rigid = true);
/// The termination rules of the crossing refinement (bracket width refine_tol * V).
ASE_INLINE BracketOptions refine_options(const SweepOptions& o);
/// V_f (or ω_f) of (5.23): the quadratic through (z_i, y_i), i = 0, 1, 2, at z = 0.
/// Returns false if two z coincide.
ASE_INLINE bool quadratic_at_zero(const double z[3], const double y[3], double& out);

}  // namespace detail

/// \brief Quadratic interpolation of a crossing, Eqs. (5.20)-(5.24).
///
/// Given three same-branch roots z + iω at velocities V, returns V_f and ω_f at
/// z = 0. The denominator of ω_f is that of (5.23) (the printed (5.24) has a typo).
/// \return false if two real parts coincide (the Vandermonde matrix of (5.21) is singular)
ASE_INLINE bool interpolate_crossing(const double V[3], const std::complex<double> lambda[3],
                                 double& Vf, double& wf);

namespace detail {
/// The eigenvectors of A in the order of `values` (A's eigenvalues from a values-only
/// decomposition: the same Schur form, so normally the same values in the same order;
/// otherwise the columns are matched to the nearest values). False if the solve fails.
ASE_INLINE bool vectors_in_order(const Eigen::MatrixXd& A,
                      const Eigen::VectorXcd& values,
                      linalg::RealEigenSolver& es, Eigen::MatrixXcd& vectors);

/// Refines crossing `c` of the branch whose vector at V = va is xa, bracketed by the
/// roots la at va and lb at vb (core/bracketing.hpp), with its own eigen-solver.
ASE_INLINE void refine_crossing(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                     const SweepCase& sweep, const SweepOptions& options,
                     const Eigen::VectorXcd& xa,
                     double va, double vb, std::complex<double> la, std::complex<double> lb,
                     bool divergence, Crossing& c);

/// A crossing found by find_crossings() before its refinement: the last point with a
/// definite sign before it, and whether it is a divergence (a real root through zero).
struct PendingCrossing {
  Eigen::Index last_k;
  bool divergence;
};

/// Every crossing of the imaginary axis along the rows (branches) of `roots` (n x n_points,
/// at the velocities V): a change of the last definite sign of Re λ (root_sign with the
/// scale rmax[k] of point k), interpolated by (5.20)-(5.24) (linearly where the quadratic
/// fails). Appends to `crossings` and, in the same order, to `pending`.
///
/// Neutral samples: round-off damping of a complex root (damping_tol), and the zero band
/// (zero_tol) only on a branch that has stayed in it from the first point on (a rigid-body
/// root); a root that passes near zero keeps its sign (docs/flutter.md, "Every crossing").
///
/// Kind and reports, with `lo`, `hi` the definite samples around the change:
/// - real at both: divergence, reported on its branch;
/// - complex at both: flutter, one report per conjugate pair (the branch with Im λ > 0 at hi);
/// - real at one end and complex at the other (a pair coalesced on the real axis between
///   the samples, or split from it): the conjugate partner is the branch nearest the
///   conjugate at the complex end. If the partner changes sign over the same samples the
///   pair crossed while complex: flutter, reported once (the branch with Im λ > 0 at the
///   complex end). Otherwise only this root crossed, on the real axis: divergence.
ASE_INLINE void find_crossings(const Eigen::MatrixXcd& roots, const Eigen::VectorXd& V, const std::vector<double>& rmax,
                    const SweepCase& sweep, const SweepOptions& options, std::vector<Crossing>& crossings,
                    std::vector<PendingCrossing>& pending);

/// The start vector of a crossing's refinement: the vector `x` of branch c.branch at the
/// sweep point last_k before the crossing; false when it cannot be had.
using SweepStart = std::function<bool(const Crossing& c, Eigen::Index last_k, Eigen::VectorXcd& x)>;

/// The end of a state-space flutter sweep, shared by flutter_sweep() and
/// flutter_sweep_branches(), once `out.roots` holds the branches (rows) at the
/// velocities V: the damping of every root, the crossings (find_crossings() with the
/// scales rmax), each refined on up to `threads` threads (options.refine) from its
/// `start` vector (a crossing without one: refine_status not_converged), sorted by speed;
/// status no_crossing, with a message naming `where`, when there is none.
ASE_INLINE void finish_sweep(const char* where,
                             const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                             const SweepCase& sweep, const SweepOptions& options, const Eigen::VectorXd& V,
                             const std::vector<double>& rmax, int threads, const SweepStart& start,
                             FlutterSweep& out);

/// flutter_sweep() behind a type-erased system: one instantiation serves every callable
/// (and ase::compiled holds it), the call costs one indirect call per condition.
///
/// Threads: the workers take the sweep points in increasing order; a worker computes
/// the system matrix and its eigen-decomposition, and whichever of the two workers of
/// consecutive points k-1, k finishes last computes their eigenvector correlations
/// (mac_matrix()). The branch order (each point uses the previous two) is then an O(n²)
/// cost plus an assignment, advanced in point order by whichever worker finds the next
/// point ready (the calling thread finishes it after the join). Crossing refinements
/// run in parallel, one per crossing. Every value is computed by the same code on the
/// same data whatever the thread count, so the result is identical bit for bit.
ASE_INLINE FlutterSweep flutter_sweep_erased(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                                  const SweepCase& sweep, const SweepOptions& options);
}  // namespace detail

/// \brief Flutter-boundary sweep of one Mach-density case, Section 5.3.
///
/// \param system callable `FlightCondition -> Eigen::MatrixXd` returning the system
///        matrix (A_ae of (4.5) or Ā_v of (4.33)) there; it must be safe to call
///        from several threads at once when options.threads > 1
/// \param sweep the case: major velocities, n_dev, density/Mach (or matched functions)
/// \param options threads, tracking and neutral tolerances, refinement
template <class System>
FlutterSweep flutter_sweep(System&& system, const SweepCase& sweep,
                           const SweepOptions& options = {}) {
  const std::function<Eigen::MatrixXd(const FlightCondition&)> erased =
      [&system](const FlightCondition& fc) -> Eigen::MatrixXd { return system(fc); };
  return detail::flutter_sweep_erased(erased, sweep, options);
}

/// \brief Flutter-boundary sweeps of several Mach-density cases at once: element i
/// equals flutter_sweep(system, cases[i], options) bit for bit. With at least as many
/// cases as options.threads the cases run in parallel, one thread each; otherwise one
/// after the other, each with options.threads. `system` must be safe to call from
/// several threads at once when options.threads > 1.
template <class System>
std::vector<FlutterSweep> flutter_sweeps(System&& system, const std::vector<SweepCase>& cases,
                                         const SweepOptions& options = {}) {
  ASE_THROW_UNLESS(options.threads >= 1, "ase::flutter::flutter_sweeps: argument 'options.threads' "
                                         "must be >= 1; found "
                                             << options.threads);
  const std::function<Eigen::MatrixXd(const FlightCondition&)> erased =
      [&system](const FlightCondition& fc) -> Eigen::MatrixXd { return system(fc); };
  const Eigen::Index nc = Eigen::Index(cases.size());
  const bool by_case = nc >= options.threads;
  SweepOptions inner = options;
  if (by_case) inner.threads = 1;
  std::vector<FlutterSweep> out(cases.size());
  parallel_for(nc, by_case ? options.threads : 1, [&](Eigen::Index i, int) {
    out[size_t(i)] = detail::flutter_sweep_erased(erased, cases[size_t(i)], inner);
  });
  return out;
}

}  // namespace ase::flutter

#if !ASE_COMPILED
#include "ase/flutter/boundary-inl.hpp"
#endif
