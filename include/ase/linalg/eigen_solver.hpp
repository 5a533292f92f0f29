#pragma once
/// \file eigen_solver.hpp
/// \brief Eigenvalues and right eigenvectors of a general real matrix, on LAPACK (dgeev)
/// when ase is built with `ASE_USE_LAPACK`, on Eigen's EigenSolver otherwise.
///
/// The flutter sweeps (flutter/boundary.hpp: every sweep point and every step of a
/// crossing refinement) and p-k (its eigen-solutions of the 2 n_h first-order system)
/// spend most of their time in the real Schur form of a dense matrix of a few hundred
/// states. LAPACK's multishift QR with aggressive early deflation (dhseqr, called by
/// dgeev) does that 2-3x faster than Eigen's double-shift RealSchur at 100-200 states
/// (docs/performance.md, "Flutter sweep"). Both backends return the same eigenvalues to
/// rounding (a backward-stable QR algorithm each) in Schur order, conjugate pairs
/// adjacent with the positive imaginary part first, and eigenvectors of unit 2-norm;
/// the order of the eigenvalues may differ between them (the sweeps track branches by
/// assignment, not by position).
///
/// \code
///   ase::linalg::RealEigenSolver es;            // the default backend
///   es.compute(A, /*vectors=*/true);
///   if (es.info() == Eigen::Success) use(es.eigenvalues(), es.eigenvectors());
/// \endcode
///
/// One solver keeps its workspace from one compute() to the next (a sweep reuses one per
/// thread). A non-finite or non-square A is not passed to either library: info() is then
/// Eigen::InvalidInput.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "ase/core/config.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/linalg/lapack.hpp"

namespace ase::linalg {

/// \brief Eigen-decomposition A V = V diag(λ) of a real square matrix (see the file comment).
class RealEigenSolver {
 public:
  /// A solver on `backend` (Backend::lapack needs ASE_USE_LAPACK: without it the request
  /// throws ase::invalid_input naming the argument).
  ASE_INLINE explicit RealEigenSolver(Backend backend = default_backend);

  /// Eigenvalues of A and, when `vectors`, its right eigenvectors (unit 2-norm columns).
  ASE_INLINE RealEigenSolver& compute(const Eigen::MatrixXd& A, bool vectors = true);

  /// Eigen::Success, Eigen::NoConvergence (the QR algorithm failed) or Eigen::InvalidInput
  /// (A non-square or not finite; also before the first compute()).
  Eigen::ComputationInfo info() const noexcept { return info_; }
  /// The eigenvalues (valid when info() is Eigen::Success).
  const Eigen::VectorXcd& eigenvalues() const noexcept { return values_; }
  /// The eigenvectors, column j for eigenvalue j (empty when computed without vectors).
  const Eigen::MatrixXcd& eigenvectors() const noexcept { return vectors_; }
  /// The backend the solver runs on.
  Backend backend() const noexcept { return backend_; }

 private:
  ASE_INLINE void compute_lapack(const Eigen::MatrixXd& A, bool vectors);

  Backend backend_;
  Eigen::EigenSolver<Eigen::MatrixXd> eigen_;  // the Eigen backend
  Eigen::MatrixXd a_, vr_;                     // LAPACK: the overwritten copy of A, real vectors
  Eigen::VectorXd wr_, wi_;
  std::vector<double> work_;
  Eigen::Index work_n_ = -1;  // the size and job the workspace was queried for
  bool work_vectors_ = false;
  Eigen::VectorXcd values_;
  Eigen::MatrixXcd vectors_;
  Eigen::ComputationInfo info_ = Eigen::InvalidInput;
};

}  // namespace ase::linalg

#if !ASE_COMPILED
#include "ase/linalg/eigen_solver-inl.hpp"
#endif
