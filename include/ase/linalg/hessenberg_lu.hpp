#pragma once
/// \file hessenberg_lu.hpp
/// \brief LU factorization of a shifted upper-Hessenberg matrix \f$ H - \sigma I \f$
/// (real H, complex shift σ) with pivoting between adjacent rows only: \f$ O(n^2) \f$
/// per factorization and per solve instead of the \f$ O(n^3) \f$ of a dense LU.
///
/// It serves the frequency responses of margins/frequency_response.hpp (one shift
/// \f$ \sigma = j\omega \f$ per frequency, Eqs. (6.7), (6.39)) and the inverse
/// iteration of flutter/continuation.hpp (σ the predicted root).
///
/// **Zero pivots.** An exactly zero pivot is replaced by \f$ \varepsilon\,s \f$, with s
/// the scale of the matrix (the largest of |σ| and the moduli of the Hessenberg part of
/// H), and the smallest pivot *before* that replacement is kept. So:
/// - every solve returns finite numbers. Inverse iteration needs this: at a shift that is
///   an eigenvalue to working precision the solve returns a large multiple of the
///   eigenvector, which is what the iteration normalizes (LAPACK's xLAEIN and xHSEIN
///   perturb a zero pivot the same way);
/// - singular() still tells a caller that needs \f$ (H - \sigma I)^{-1} \f$ itself (a
///   transfer function at a pole) that the shift is an eigenvalue to working precision:
///   such a caller checks it before solving, as the frequency responses do.
///
/// A pivot that is small but not zero is kept as it is: the factorization is that of
/// \f$ H - \sigma I \f$ exactly as Gaussian elimination with this pivoting computes it.

#include <complex>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"

namespace ase::linalg {

/// \brief \f$ P_{n-2} L_{n-2} \cdots P_0 L_0 (H - \sigma I) = U \f$ for upper-Hessenberg H:
/// \f$ P_k \f$ swaps rows k and k+1 or nothing, \f$ L_k \f$ subtracts a multiple of
/// row k from row k+1 (see the file comment for the zero-pivot policy).
class HessenbergLU {
 public:
  using Scalar = std::complex<double>;  ///< scalar of the factors and of the solves

  HessenbergLU() = default;
  /// \brief Factor H - σI (see factor()).
  template <class Derived>
  HessenbergLU(const Eigen::MatrixBase<Derived>& H, Scalar sigma) { factor(H, sigma); }

  /// \brief Factor H - σI. Only the upper-Hessenberg part of H (i <= j + 1) is read.
  /// \tparam Derived a real square Eigen matrix expression (any storage order)
  template <class Derived>
  void factor(const Eigen::MatrixBase<Derived>& H, Scalar sigma) {
    const Eigen::Index n = H.rows();
    ASE_ASSERT(H.cols() == n);
    U_.resize(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j + 1 < i; ++j) U_(i, j) = 0.0;
      for (Eigen::Index j = i == 0 ? 0 : i - 1; j < n; ++j) U_(i, j) = H(i, j);
    }
    eliminate(sigma);
  }

  /// \brief Order n of the factored matrix.
  Eigen::Index rows() const { return U_.rows(); }
  /// \brief Smallest pivot modulus before the zero-pivot replacement (+inf for n = 0).
  double min_pivot() const { return min_pivot_; }
  /// \brief The scale s of the factored matrix: max(|σ|, max |h_ij| on the Hessenberg part).
  double scale() const { return scale_; }
  /// \brief True when a pivot is at most n ε s: σ is an eigenvalue of H to working precision.
  ASE_INLINE bool singular() const;

  /// \brief y ← (H - σI)^{-1} y.
  ASE_INLINE void solve_in_place(Eigen::VectorXcd& y) const;
  /// \brief (H - σI)^{-1} rhs.
  ASE_INLINE Eigen::VectorXcd solve(const Eigen::VectorXcd& rhs) const;

  /// \brief The upper-triangular factor U (row-major; zero below the diagonal).
  const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& matrixU() const { return U_; }

 private:
  /// Subtract σ from the diagonal of U_ (holding H) and eliminate its subdiagonal.
  ASE_INLINE void eliminate(Scalar sigma);

  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> U_;
  Eigen::VectorXcd multipliers_;   // l_k of L_k
  std::vector<char> swapped_;      // P_k swaps rows k and k+1
  double min_pivot_ = 0, scale_ = 0;
};

}  // namespace ase::linalg

#if !ASE_COMPILED
#include "ase/linalg/hessenberg_lu-inl.hpp"
#endif
