#pragma once
/// \file continuation.hpp
/// \brief Flutter sweep of selected branches only: each tracked root
/// is continued from one velocity to the next by shifted inverse iteration on the
/// Hessenberg form of A(V), with a full eigen-decomposition only where the
/// continuation is in doubt.
///
/// Per velocity: one real Hessenberg reduction A = Q H Qᵀ (Householder, Q kept implicit
/// and applied to the tracked vectors only); per tracked branch a shift σ extrapolated
/// from the branch's previous roots (linearly from two points, quadratically from
/// three), an O(n²) complex LU of the Hessenberg H - σI with pivoting between adjacent
/// rows only, and Rayleigh-quotient iteration from the branch's previous eigenvector
/// (mapped by Qᵀ) until the residual test ‖H x - λ x‖ <= residual_tol ‖H‖_F ‖x‖ holds,
/// then `polish` solves with the same factors (the Rayleigh quotient of a non-normal H
/// is first-order in the vector's error: without them the strip wing's roots were 300x
/// less accurate than the Schur form's). That costs one Hessenberg reduction plus
/// O(m n²) instead of a real Schur decomposition of the whole spectrum (at 410 states,
/// 200 velocities: 0.19-0.24x Eigen's eigenvalue-only EigenSolver, docs/architecture.md).
/// A point is in doubt, and is decomposed fully (below), when some branch does not
/// converge within max_iterations, two
/// branches converge to one eigenvalue, a branch's eigenvector correlates with its
/// previous one below mac_min, or its root lands farther from the prediction than
/// step_tol times the step the branch took before.
///
/// A full point (the first velocity, and each point in doubt) reuses the Hessenberg
/// matrix: its real Schur form without vectors (the eigenvalues Eigen::EigenSolver
/// computes: A is scaled by max |a_ij| as there), then per tracked branch the
/// `candidates` roots nearest its prediction get eigenvectors by inverse iteration from
/// the branch's previous vector (at a double root: the eigenvector nearest the branch's
/// own), and the branches are assigned by the cost of tracking.hpp (eigenvalue distance
/// plus w (1 - MAC)); linalg::RealEigenSolver with vectors if that fails.

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/flutter/roots.hpp"
#include "ase/flutter/tracking.hpp"
#include "ase/linalg/hessenberg_lu.hpp"

namespace ase::flutter {

/// \brief Which branches flutter_sweep_branches() tracks, chosen at the first velocity.
struct BranchSelection {
  /// The `lowest` oscillatory roots (Im λ > 0, one of each conjugate pair; not the
  /// neutral rigid-body zero roots of SweepOptions::zero_tol) of lowest frequency.
  Eigen::Index lowest = 0;
  /// And the root nearest each seed (any root with Im λ >= 0, also a real one), in this
  /// order after the lowest ones; each must pick a root not picked before.
  std::vector<std::complex<double>> seeds;
};

/// \brief Options of the continuation (flutter_sweep_branches()).
struct ContinuationOptions {
  int max_iterations = 6;      ///< Rayleigh-quotient steps per branch and point before doubt
  double residual_tol = 1e-13; ///< converged when ‖Hx - λx‖ <= residual_tol ‖H‖_F ‖x‖
  double mac_min = 0.9;        ///< doubt below this MAC of a branch's vector with its previous one
  /// Doubt when |λ - λ̂| > step_tol (s + 1e-8 |λ|), λ̂ the prediction, s the branch's
  /// last step scaled to the current interval (from the third point on).
  double step_tol = 0.5;
  /// Doubt when two tracked roots are within coalescence_tol max(|λ_i|, |λ_j|).
  double coalescence_tol = 1e-6;
  /// At a full point, each branch is assigned among its `candidates` roots nearest its
  /// prediction (their eigenvectors computed by inverse iteration from its previous one).
  Eigen::Index candidates = 4;
  /// Solves with the converged factors after the residual test holds (each kept while
  /// the residual does not grow): the Rayleigh quotient's error is first-order in the
  /// vector's for a non-normal H, so this buys accuracy for about half an iteration each.
  int polish = 1;
};

/// \brief Why a point was decomposed fully.
enum class DoubtReason {
  first_point,    ///< the first velocity (the branches are selected there)
  not_converged,  ///< a branch's residual test failed after max_iterations
  not_finite,     ///< a branch's iteration produced a non-finite value
  coalescence,    ///< two tracked branches converged to (nearly) one eigenvalue
  low_mac,        ///< a branch's eigenvector correlated below mac_min with its previous one
  large_step      ///< a branch's root is far from its prediction (step_tol)
};

/// \brief Short name of a DoubtReason.
inline const char* to_string(DoubtReason r) noexcept {
  switch (r) {
    case DoubtReason::first_point: return "first_point";
    case DoubtReason::not_converged: return "not_converged";
    case DoubtReason::not_finite: return "not_finite";
    case DoubtReason::coalescence: return "coalescence";
    case DoubtReason::low_mac: return "low_mac";
    case DoubtReason::large_step: return "large_step";
  }
  return "unknown";
}

/// \brief One point decomposed fully, with the first doubtful branch and the reason.
struct ContinuationDoubt {
  Eigen::Index point = 0;   ///< sweep point
  Eigen::Index branch = 0;  ///< the first branch found in doubt (row of roots)
  DoubtReason reason = DoubtReason::first_point;
};

/// \brief Result of flutter_sweep_branches(): a FlutterSweep whose rows are the tracked
/// branches only, plus the record of the continuation.
struct BranchSweep : FlutterSweep {
  Eigen::Index full_points = 0;          ///< points decomposed fully (the first included)
  std::vector<ContinuationDoubt> doubts; ///< one per fully decomposed point, in point order
  Eigen::Index factorizations = 0;       ///< Hessenberg LU factorizations of the continuation
};

namespace detail {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Rayleigh-quotient iteration on H from the shift sigma and the start vector y (any
/// norm): on success (residual test) lambda and the unit vector y, the LU count in lus.
ASE_INLINE Status continue_root(const RowMatrixXd& H, double normH, std::complex<double> sigma, Eigen::VectorXcd& y,
                     std::complex<double>& lambda, const ContinuationOptions& o, linalg::HessenbergLU& lu,
                     Eigen::Index& lus);

/// flutter_sweep_branches() behind a type-erased system (one instantiation for every callable).
ASE_INLINE BranchSweep flutter_sweep_branches_erased(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                                          const SweepCase& sweep, const BranchSelection& selection,
                                          const SweepOptions& options, const ContinuationOptions& co);

}  // namespace detail

/// \brief Flutter-boundary sweep of selected branches only (the flutter-relevant ones,
/// e.g. the m lowest frequencies), by continuation (see the file comment).
///
/// What is reported: roots (m x n_points, row i = tracked branch i: first the
/// selection.lowest roots of lowest frequency at the first velocity in increasing
/// frequency, then one per seed), damping, the crossings of these branches found and
/// refined exactly as flutter_sweep() does (Crossing::branch is the row here), the
/// vectors of the tracked branches (A basis, unit norm) with keep_vectors, and how the
/// sweep went: full_points (full eigen-decompositions, the first velocity included),
/// doubts (the point, the first doubtful branch and the reason for each), factorizations.
///
/// What is not: the untracked branches are not watched. A crossing of a root that was
/// not selected at the first velocity is not found, and a tracked branch is followed
/// only as long as it stays itself (a branch that hands its identity to an untracked
/// one at a coalescence is assigned by the tracking cost at a full decomposition, as in
/// flutter_sweep()). The neutral band zero_tol uses, at continued points, the larger
/// of the tracked |λ| and the spectral radius of the last full decomposition instead of
/// the spectral radius. options.threads runs the refinements in parallel; the
/// continuation itself is serial (each point starts from the previous one).
///
/// \param system callable `FlightCondition -> Eigen::MatrixXd` (A_ae of (4.5) or Ā_v of (4.33));
///        safe to call from several threads at once when options.threads > 1 (refinements)
/// \param sweep the case (velocities, n_dev, density/Mach)
/// \param selection the branches (at least one; lowest <= the oscillatory roots at V_0)
/// \param options the sweep options of flutter_sweep() (tracking cost, neutral bands,
///        refinement; `vectors`, `ambiguity` and `track` do not apply)
/// \param continuation the iteration and doubt thresholds
/// \return status not_finite (a non-finite system matrix) or not_converged (a full
///         decomposition failed) with roots empty and a message naming V; no_crossing if none
template <class System>
BranchSweep flutter_sweep_branches(System&& system, const SweepCase& sweep, const BranchSelection& selection,
                                   const SweepOptions& options = {}, const ContinuationOptions& continuation = {}) {
  const std::function<Eigen::MatrixXd(const FlightCondition&)> erased =
      [&system](const FlightCondition& fc) -> Eigen::MatrixXd { return system(fc); };
  return detail::flutter_sweep_branches_erased(erased, sweep, selection, options, continuation);
}

}  // namespace ase::flutter

#if !ASE_COMPILED
#include "ase/flutter/continuation-inl.hpp"
#endif
