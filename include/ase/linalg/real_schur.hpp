#pragma once
/// \file real_schur.hpp
/// \brief Real Schur decomposition \f$A = U T U^T\f$ of a small or medium dense matrix:
/// Householder reduction to Hessenberg form and the Francis implicit double-shift QR
/// iteration, unblocked, on column-major storage.
///
/// It serves the Lyapunov and Sylvester solvers (lyapunov.hpp), whose Schur form is most
/// of the cost at the orders of a gust model (4 to a few dozen states). Below some tens of
/// states LAPACK's dgees spends a large share of its time outside the arithmetic
/// (workspace queries, ilaenv, balancing, the calls between its parts), and Eigen's
/// RealSchur allocates its temporaries and runs its Hessenberg reduction and the QR sweep
/// through expression templates sized at run time; this routine does neither (the two
/// scratch vectors of length n are on the stack up to n = 128), and it is measured faster
/// than both there (docs/performance.md, "Lyapunov"). Above that LAPACK's blocked codes
/// win and Lyapunov's LAPACK backend calls dgees (lyapunov.hpp, lapack_schur_min_order).
///
/// The algorithm is the textbook one (Golub and Van Loan, Matrix Computations, 4th ed.,
/// Algorithms 7.4.2, 7.5.1 and 7.5.2): Householder reflectors reduce A to upper-Hessenberg
/// form, their product is accumulated backward into U, then double-shift QR sweeps with
/// bulges of size 3 run on the active window until every subdiagonal entry is negligible,
/// with
/// - the deflation test of Ahues and Tisseur (LAPACK Working Note 122), which also accepts
///   a subdiagonal entry that is small relative to its neighbours' differences, not only to
///   the diagonal, and a check for two consecutive small subdiagonals that starts the sweep
///   inside the window;
/// - exceptional shifts after 10 and 20 sweeps without deflation (alternating between the
///   bottom and the top of the window), which break the cycles of matrices such as the
///   cyclic permutation;
/// - an iteration limit (`max_iterations_per_eigenvalue` times max(10, n) sweeps in all):
///   reaching it returns Status::not_converged, never a hang or a silent NaN;
/// - every 2x2 diagonal block left in the standard form of LAPACK's dlanv2: equal diagonal
///   entries and off-diagonal entries of opposite sign (a complex pair); a 2x2 block with
///   real eigenvalues is split into two 1x1 blocks.
///
/// T is therefore quasi-upper-triangular of the same shape as dgees's, which the
/// quasi-triangular kernels of the Lyapunov solvers rely on.
///
/// \code
///   Eigen::MatrixXd T = A, U(n, n);
///   std::string why;
///   if (ase::linalg::real_schur(T, U, why) != ase::Status::ok) ...;  // why says what happened
///   // A = U * T * U^T to round-off
/// \endcode

#include <string>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/error.hpp"

namespace ase::linalg {

/// \brief Options of real_schur().
struct RealSchurOptions {
  /// The QR iteration stops with Status::not_converged after this many sweeps times
  /// max(10, n) in all (LAPACK's dlahqr allows 30).
  int max_iterations_per_eigenvalue = 30;
};

/// \brief Real Schur form \f$A = U T U^T\f$ in place: on entry `A` holds the matrix, on
/// exit the quasi-upper-triangular T (zeros below the first subdiagonal, standardized 2x2
/// blocks, see the file comment); `U` receives the orthogonal Schur vectors.
///
/// Column-major storage with any leading dimension (an Eigen::MatrixXd, a fixed-size
/// matrix or a block of a larger one). No heap allocation up to n = 128 (two scratch
/// vectors of length n beyond that, allocated once).
/// \param A n x n, finite
/// \param U n x n (resized by the caller), overwritten
/// \param message why, when the status is not ok (cleared otherwise)
/// \return Status::ok, or Status::not_converged when the QR iteration reached its limit
/// (`A` and `U` then hold a partial reduction, still \f$A = U T U^T\f$ with T Hessenberg).
/// Throws ase::invalid_input for a non-square A, a U of another size, or a non-finite A.
ASE_INLINE Status real_schur(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> U,
                             std::string& message, const RealSchurOptions& options = {});

}  // namespace ase::linalg

#if !ASE_COMPILED
#include "ase/linalg/real_schur-inl.hpp"
#endif
