#pragma once
/// \file complex_lu.hpp
/// \brief LU factorization with partial pivoting of a complex square matrix and its
/// solves, on LAPACK (zgetrf, zgetrs) when ase is built with `ASE_USE_LAPACK`, on Eigen's
/// PartialPivLU otherwise.
///
/// p-k's Newton iteration (flutter/pk.hpp) factors the n_h x n_h flutter matrix
/// F(s) = M s^2 + D s + K + q Q^R(k) at every fresh step, and that factorization was 40 % of
/// p-k at 100 modes. LAPACK's blocked zgetrf on the BLAS's complex matrix product takes a
/// fifth of the time of Eigen's PartialPivLU at n = 100-150 (docs/performance.md, "p-k").
/// Both are Gaussian elimination with row pivoting on the largest modulus (LAPACK: |Re| +
/// |Im|, Eigen: the modulus), backward stable; their solutions agree to rounding.
///
/// \code
///   ase::linalg::ComplexLU lu;            // the default backend
///   lu.compute(F);
///   const Eigen::VectorXcd x = lu.solve(b);  // F x = b
/// \endcode
///
/// A singular F gives non-finite solutions (an exact zero pivot: division by zero), as
/// Eigen's PartialPivLU does; a non-finite F is not passed to LAPACK, and its solves are
/// NaN. The caller checks the solution (p-k does: a non-finite step is "not converged").
/// One object keeps its storage from one compute() to the next.

#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/config.hpp"
#include "ase/linalg/lapack.hpp"

namespace ase::linalg {

/// \brief F = P L U of a complex square matrix and the solves F x = b (see the file comment).
class ComplexLU {
 public:
  /// A factorization on `backend` (Backend::lapack needs ASE_USE_LAPACK: without it the
  /// request throws ase::invalid_input naming the argument).
  ASE_INLINE explicit ComplexLU(Backend backend = default_backend);

  /// Factors F (square; throws ase::invalid_input naming 'F' otherwise).
  ASE_INLINE ComplexLU& compute(const Eigen::MatrixXcd& F);

  /// The solution of F x = b for the last F factored (b of its order; throws otherwise, and
  /// before the first compute()).
  ASE_INLINE Eigen::VectorXcd solve(const Eigen::VectorXcd& b) const;

  /// The order of the last F factored (0 before the first compute()).
  Eigen::Index rows() const noexcept { return n_; }
  /// The backend the factorization runs on.
  Backend backend() const noexcept { return backend_; }

 private:
  Backend backend_;
  Eigen::PartialPivLU<Eigen::MatrixXcd> eigen_;  // the Eigen backend
  Eigen::MatrixXcd lu_;                          // LAPACK: the factors, overwritten F
  std::vector<long long> ipiv_;  // LAPACK: the row interchanges (the same type whatever ASE_LAPACK_INT)
  Eigen::Index n_ = 0;
  bool computed_ = false;
  bool finite_ = true;  // F was finite (else the solves are NaN)
};

}  // namespace ase::linalg

#if !ASE_COMPILED
#include "ase/linalg/complex_lu-inl.hpp"
#endif
