#pragma once
/// \file frequency_response.hpp
/// \brief Frequency response of state-space loops on an upper-Hessenberg form:
/// \f$ T(j\omega) = c (j\omega I - A)^{-1} b + d \f$ in \f$ O(n^2) \f$ per frequency
/// (Eqs. (6.7), (6.39)), its frequency derivative, the eigenvector pair of the
/// rank-one closed loop used by Eqs. (6.26)-(6.27) and (6.31)-(6.32), and the
/// Nyquist data of a SISO loop.
///
/// The state matrix is reduced once, \f$ H = Q^T A Q \f$, and every frequency
/// solves \f$ (j\omega I - H) z = Q^T b \f$ by Gaussian elimination with
/// adjacent-row pivoting (linalg::HessenbergLU), so a dense sweep over thousands of
/// frequencies on an n = 200 plant costs little more than one eigen-decomposition.
/// A dual-number evaluation (`evaluate_dual`) carries the complex solve as a real
/// 2n x 2n system, because `std::complex<dual>` is not supported.

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "ase/core/decompositions.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/linalg/dual_solve.hpp"
#include "ase/linalg/hessenberg_lu.hpp"

namespace ase::margins {

namespace detail {

/// Finite-or-not of a complex value.
inline bool finite(std::complex<double> z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); }

}  // namespace detail

/// \brief Frequency response of a SISO loop \f$ T(s) = c (sI - A)^{-1} b + d \f$
/// (Eq. (6.7)) on a Hessenberg form of A, reduced once at construction.
///
/// All members are plain double: this is the work horse of the crossing search.
class SisoResponse {
 public:
  using cd = std::complex<double>;
  SisoResponse() = default;
  /// \brief Reduce A to Hessenberg form. Shapes: A n x n, b n x 1, c 1 x n.
  ASE_INLINE SisoResponse(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::RowVectorXd& c,
                          double d);
  /// Number of states.
  Eigen::Index states() const { return H_.rows(); }
  /// Feed-through d = T(j infinity).
  double feedthrough() const { return d_; }

  /// \brief Value and frequency derivative at s = j omega:
  /// \f$ T \f$ and \f$ dT/d\omega = -j\, c (j\omega I - A)^{-2} b \f$.
  /// Returns false (and leaves outputs untouched) when j omega is a pole.
  ASE_INLINE bool evaluate(double omega, cd& T, cd* dT_domega = nullptr) const;
  /// \brief Round-off scale of T(j omega): \f$ \|c\|\,\|(j\omega I - A)^{-1} b\| + |d| \f$
  /// (0 at a pole). A computed |T| below a small multiple of it is zero to working
  /// precision; with rate or acceleration sensors T(0) vanishes exactly and its
  /// computed value is round-off of this size.
  ASE_INLINE double magnitude_scale(double omega) const;
  /// \brief Scale of the loop's gain: the largest of \f$ \|c\|\,\|A^{-1} b\| \f$ (the
  /// round-off scale of T(0)), \f$ \|c\|\,\|b\| / \|A\| \f$ and |d|. A crossing where
  /// |T| is below `zero_tol` times this (200 dB down for 1e-10) is not a crossing: it
  /// is round-off (T(0) of a loop closed through rate sensors) or the asymptote of a
  /// strictly proper loop far above its bandwidth, where arg T tends to a multiple of
  /// 90 degrees and a pencil eigenvalue can land on the axis.
  ASE_INLINE double gain_scale() const;
  /// \brief T(j omega) (NaN+NaN j if j omega is a pole of the loop; check with evaluate()).
  ASE_INLINE cd operator()(double omega) const;

 private:
  Eigen::MatrixXd H_;
  Eigen::VectorXd bt_;
  Eigen::RowVectorXd ct_;
  double d_ = 0;
};

/// \brief Right and left closed-loop eigenvectors at j omega of
/// \f$ A + \kappa b c \f$ (any \f$ \kappa \f$ with \f$ \kappa (T - d) = 1 \f$):
/// \f$ X = (j\omega I - A)^{-1} b \f$ and \f$ Y = (j\omega I - A)^{-T} c^T \f$.
/// Dense complex LU (used once per crossing by the sensitivity formulas).
/// Returns false when j omega is an eigenvalue of A.
ASE_INLINE bool loop_eigenvectors(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                  const Eigen::RowVectorXd& c, double omega, Eigen::VectorXcd& X,
                                  Eigen::VectorXcd& Y);

/// \brief MIMO frequency response \f$ P(j\omega) = C (j\omega I - A)^{-1} B + D \f$
/// (the gain-open vehicle of Eq. (6.36)) on a Hessenberg form of A.
class MimoResponse {
 public:
  using cd = std::complex<double>;
  MimoResponse() = default;
  /// \brief Reduce A once. Shapes: A n x n, B n x m, C p x n, D p x m.
  ASE_INLINE MimoResponse(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                          const Eigen::MatrixXd& D);
  /// \brief P(j omega); false when j omega is a pole.
  ASE_INLINE bool evaluate(double omega, Eigen::MatrixXcd& P) const;

 private:
  Eigen::MatrixXd H_, Bt_, Ct_, D_;
};

/// \brief \f$ T(j\omega) \f$ in any scalar (double or ase::dual), as real and
/// imaginary parts: solves the real 2n x 2n system
/// \f$ \begin{bmatrix} -A & -\omega I \\ \omega I & -A \end{bmatrix}
/// \begin{Bmatrix} x_r \\ x_i \end{Bmatrix} = \begin{Bmatrix} b \\ 0 \end{Bmatrix} \f$,
/// so that derivatives with respect to A, b, c, d and omega travel through the solve.
/// \tparam S scalar (double or ase::dual)
template <class S>
void evaluate_real_imag(const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& A,
                        const Eigen::Matrix<S, Eigen::Dynamic, 1>& b,
                        const Eigen::Matrix<S, 1, Eigen::Dynamic>& c, const S& d, const S& omega,
                        S& re, S& im) {
  const Eigen::Index n = A.rows();
  if (n == 0) {
    re = d;
    im = S(0);
    return;
  }
  using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using V = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  M K(2 * n, 2 * n);
  K.setZero();
  K.topLeftCorner(n, n) = -A;
  K.bottomRightCorner(n, n) = -A;
  for (Eigen::Index i = 0; i < n; ++i) {
    K(i, n + i) = -omega;
    K(n + i, i) = omega;
  }
  V rhs = V::Zero(2 * n);
  rhs.head(n) = b;
  const V x = linalg::lu_solve(K, rhs);  // dual: one double LU (linalg/dual_solve.hpp)
  re = (c * x.head(n))(0) + d;
  im = (c * x.tail(n))(0);
}

/// \brief Nyquist data of a SISO loop: T(j omega) on the given frequencies.
struct NyquistData {
  Eigen::VectorXd omega;  ///< frequencies [rad/s]
  Eigen::VectorXd re;     ///< Re T(j omega) (NaN at a pole on the axis)
  Eigen::VectorXd im;     ///< Im T(j omega)
};

/// \brief T(j omega) over `omega` for a Nyquist plot (Eq. (6.7)); for a plotter
/// such as an SVG writer: one polyline (re, im), mirrored for negative omega.
ASE_INLINE NyquistData nyquist(const SisoResponse& loop, const Eigen::VectorXd& omega);

/// \brief A logarithmic frequency grid of `points` values from w_min to w_max.
ASE_INLINE Eigen::VectorXd log_grid(double w_min, double w_max, Eigen::Index points);

}  // namespace ase::margins

#if !ASE_COMPILED
#include "ase/margins/frequency_response-inl.hpp"
#endif
