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
/// adjacent-row pivoting (a Hessenberg LU), so a dense sweep over thousands of
/// frequencies on an n = 200 plant costs little more than one eigen-decomposition.
/// A dual-number evaluation (`evaluate_dual`) carries the complex solve as a real
/// 2n x 2n system, because `std::complex<dual>` is not supported.

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/linalg/dual_solve.hpp"

namespace ase::margins {

namespace detail {

/// LU of (s I - H) for upper-Hessenberg H and complex shift s; pivots only
/// between adjacent rows, so the factorization and each solve are O(n^2).
template <class Defer = void>
class BasicHessenbergLU {
  // the Eigen types of the body depend on Defer (core/dependent.hpp): analysed where used
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
 public:
  using cd = std::complex<double>;
  /// Factor s I - H. `singular()` reports an exactly (or numerically) zero pivot.
  void factor(const MatrixXd& H, cd s) {
    const Eigen::Index n = H.rows();
    M_.resize(n, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        if (i > j + 1) {
          M_(i, j) = 0.0;
          continue;
        }
        M_(i, j) = -H(i, j);
      }
    for (Eigen::Index i = 0; i < n; ++i) M_(i, i) += s;
    swap_.assign(std::size_t(n), 0);
    mult_.assign(std::size_t(n), cd(0));
    double scale = std::abs(s);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i <= std::min(j + 1, n - 1); ++i) scale = std::max(scale, std::abs(H(i, j)));
    min_pivot_ = std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      if (std::abs(M_(k + 1, k)) > std::abs(M_(k, k))) {
        swap_[std::size_t(k)] = 1;
        for (Eigen::Index j = k; j < n; ++j) std::swap(M_(k, j), M_(k + 1, j));
      }
      const cd piv = M_(k, k);
      const cd m = (piv == cd(0)) ? cd(0) : M_(k + 1, k) / piv;
      mult_[std::size_t(k)] = m;
      M_(k + 1, k) = 0.0;
      if (m != cd(0))
        for (Eigen::Index j = k + 1; j < n; ++j) M_(k + 1, j) -= m * M_(k, j);
    }
    for (Eigen::Index k = 0; k < n; ++k) min_pivot_ = std::min(min_pivot_, std::abs(M_(k, k)));
    scale_ = std::max(scale, 1e-300);
  }
  /// True when a pivot is below n * eps * (the matrix scale): s is (numerically) an eigenvalue.
  bool singular() const {
    return M_.rows() > 0 &&
           min_pivot_ <= double(M_.rows()) * std::numeric_limits<double>::epsilon() * scale_;
  }
  /// x = (sI - H)^{-1} rhs.
  VectorXcd solve(const VectorXcd& rhs) const {
    const Eigen::Index n = M_.rows();
    VectorXcd x = rhs;
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      if (swap_[std::size_t(k)]) std::swap(x(k), x(k + 1));
      x(k + 1) -= mult_[std::size_t(k)] * x(k);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      cd acc = x(i);
      for (Eigen::Index j = i + 1; j < n; ++j) acc -= M_(i, j) * x(j);
      x(i) = acc / M_(i, i);
    }
    return x;
  }
  /// y = (sI - H)^{-T} rhs, i.e. y^T = rhs^T (sI - H)^{-1} (plain transpose).
  VectorXcd solve_transpose(const VectorXcd& rhs) const {
    const Eigen::Index n = M_.rows();
    VectorXcd y = rhs;
    // U^T w = rhs
    for (Eigen::Index i = 0; i < n; ++i) {
      cd acc = y(i);
      for (Eigen::Index j = 0; j < i; ++j) acc -= M_(j, i) * y(j);
      y(i) = acc / M_(i, i);
    }
    // (E_{n-2} ... E_0)^T applied in reverse: each E_k = L_k P_k
    for (Eigen::Index k = n - 2; k >= 0; --k) {
      y(k) -= mult_[std::size_t(k)] * y(k + 1);
      if (swap_[std::size_t(k)]) std::swap(y(k), y(k + 1));
    }
    return y;
  }

 private:
  MatrixXcd M_;
  std::vector<char> swap_;
  std::vector<cd> mult_;
  double min_pivot_ = 0, scale_ = 1;
};
/// The Hessenberg LU above (a class template so that its bodies are analysed only where used).
using HessenbergLU = BasicHessenbergLU<>;

/// Finite-or-not of a complex value.
inline bool finite(std::complex<double> z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); }

}  // namespace detail

/// \brief Frequency response of a SISO loop \f$ T(s) = c (sI - A)^{-1} b + d \f$
/// (Eq. (6.7)) on a Hessenberg form of A, reduced once at construction.
///
/// All members are plain double: this is the work horse of the crossing search.
/// Used by its alias `SisoResponse`; the template parameter only defers the
/// instantiation of the Eigen kernels to the translation units that use the class.
/// \tparam Unused always void
template <class Unused = void>
class BasicSisoResponse {
  // the Eigen types of the body depend on Unused (core/dependent.hpp): analysed where used
  using MatrixXd = ase::detail::dependent<Unused, Eigen::MatrixXd>;
  using VectorXd = ase::detail::dependent<Unused, Eigen::VectorXd>;
  using RowVectorXd = ase::detail::dependent<Unused, Eigen::RowVectorXd>;
  using VectorXcd = ase::detail::dependent<Unused, Eigen::VectorXcd>;
 public:
  using cd = std::complex<double>;
  BasicSisoResponse() = default;
  /// \brief Reduce A to Hessenberg form. Shapes: A n x n, b n x 1, c 1 x n.
  BasicSisoResponse(const MatrixXd& A, const VectorXd& b, const RowVectorXd& c,
                    double d)
      : d_(d) {
    const char* where = "ase::margins::SisoResponse";
    validate::square(where, "A", A);
    validate::shape(where, "b", b, A.rows(), 1);
    validate::shape(where, "c", c, 1, A.rows());
    validate::finite(where, "A", A);
    validate::finite(where, "b", b);
    validate::finite(where, "c", c);
    validate::finite_scalar(where, "d", d);
    if (A.rows() > 0) {
      Eigen::HessenbergDecomposition<MatrixXd> hd(A);
      H_ = hd.matrixH();
      const MatrixXd Q = hd.matrixQ();
      bt_ = Q.transpose() * b;
      ct_ = c * Q;
    } else {
      H_.resize(0, 0);
      bt_.resize(0);
      ct_.resize(1, 0);
    }
  }
  /// Number of states.
  Eigen::Index states() const { return H_.rows(); }
  /// Feed-through d = T(j infinity).
  double feedthrough() const { return d_; }

  /// \brief Value and frequency derivative at s = j omega:
  /// \f$ T \f$ and \f$ dT/d\omega = -j\, c (j\omega I - A)^{-2} b \f$.
  /// Returns false (and leaves outputs untouched) when j omega is a pole.
  bool evaluate(double omega, cd& T, cd* dT_domega = nullptr) const {
    if (states() == 0) {
      T = d_;
      if (dT_domega) *dT_domega = 0;
      return true;
    }
    detail::HessenbergLU lu;
    lu.factor(H_, cd(0, omega));
    if (lu.singular()) return false;
    const VectorXcd x = lu.solve(bt_.template cast<cd>());
    const cd Tv = (ct_.template cast<cd>() * x)(0) + d_;
    if (!detail::finite(Tv)) return false;
    T = Tv;
    if (dT_domega) {
      const VectorXcd z = lu.solve(x);
      *dT_domega = cd(0, -1) * (ct_.template cast<cd>() * z)(0);
    }
    return true;
  }
  /// \brief Round-off scale of T(j omega): \f$ \|c\|\,\|(j\omega I - A)^{-1} b\| + |d| \f$
  /// (0 at a pole). A computed |T| below a small multiple of it is zero to working
  /// precision; with rate or acceleration sensors T(0) vanishes exactly and its
  /// computed value is round-off of this size.
  double magnitude_scale(double omega) const {
    if (states() == 0) return std::abs(d_);
    detail::HessenbergLU lu;
    lu.factor(H_, cd(0, omega));
    if (lu.singular()) return 0;
    const VectorXcd x = lu.solve(bt_.template cast<cd>());
    const double s = ct_.norm() * x.norm() + std::abs(d_);
    return std::isfinite(s) ? s : 0;
  }
  /// \brief Scale of the loop's gain: the largest of \f$ \|c\|\,\|A^{-1} b\| \f$ (the
  /// round-off scale of T(0)), \f$ \|c\|\,\|b\| / \|A\| \f$ and |d|. A crossing where
  /// |T| is below `zero_tol` times this (200 dB down for 1e-10) is not a crossing: it
  /// is round-off (T(0) of a loop closed through rate sensors) or the asymptote of a
  /// strictly proper loop far above its bandwidth, where arg T tends to a multiple of
  /// 90 degrees and a pencil eigenvalue can land on the axis.
  double gain_scale() const {
    double s = std::abs(d_);
    if (states() == 0) return s;
    s = std::max(s, magnitude_scale(0.0));
    const double hn = H_.norm();
    if (hn > 0) s = std::max(s, ct_.norm() * bt_.norm() / hn);
    return s;
  }
  /// \brief T(j omega) (NaN+NaN j if j omega is a pole of the loop; check with evaluate()).
  cd operator()(double omega) const {
    cd T(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN());
    evaluate(omega, T);
    return T;
  }

 private:
  MatrixXd H_;
  VectorXd bt_;
  RowVectorXd ct_;
  double d_ = 0;
};

/// \brief The SISO frequency response (see BasicSisoResponse).
using SisoResponse = BasicSisoResponse<>;

/// \brief Right and left closed-loop eigenvectors at j omega of
/// \f$ A + \kappa b c \f$ (any \f$ \kappa \f$ with \f$ \kappa (T - d) = 1 \f$):
/// \f$ X = (j\omega I - A)^{-1} b \f$ and \f$ Y = (j\omega I - A)^{-T} c^T \f$.
/// Dense complex LU (used once per crossing by the sensitivity formulas).
/// Returns false when j omega is an eigenvalue of A.
template <class Defer = void>
bool loop_eigenvectors(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                       const Eigen::RowVectorXd& c, double omega, Eigen::VectorXcd& X,
                       Eigen::VectorXcd& Y) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using cd = std::complex<double>;
  const Eigen::Index n = A.rows();
  MatrixXcd M = -A.template cast<cd>();
  M.diagonal().array() += cd(0, omega);
  Eigen::PartialPivLU<MatrixXcd> lu(M);
  if (n > 0 && !(lu.rcond() > 10 * std::numeric_limits<double>::epsilon())) return false;
  X = lu.solve(b.template cast<cd>());
  Y = lu.transpose().solve(c.transpose().template cast<cd>());
  return detail::finite(X.sum()) && detail::finite(Y.sum());
}

/// \brief MIMO frequency response \f$ P(j\omega) = C (j\omega I - A)^{-1} B + D \f$
/// (the gain-open vehicle of Eq. (6.36)) on a Hessenberg form of A.
/// Used by its alias `MimoResponse` (the parameter defers instantiation, as for SisoResponse).
/// \tparam Unused always void
template <class Unused = void>
class BasicMimoResponse {
  // the Eigen types of the body depend on Unused (core/dependent.hpp): analysed where used
  using MatrixXd = ase::detail::dependent<Unused, Eigen::MatrixXd>;
  using MatrixXcd = ase::detail::dependent<Unused, Eigen::MatrixXcd>;
  using VectorXcd = ase::detail::dependent<Unused, Eigen::VectorXcd>;
 public:
  using cd = std::complex<double>;
  BasicMimoResponse() = default;
  /// \brief Reduce A once. Shapes: A n x n, B n x m, C p x n, D p x m.
  BasicMimoResponse(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C,
                    const MatrixXd& D)
      : D_(D) {
    const char* where = "ase::margins::MimoResponse";
    validate::square(where, "A", A);
    validate::shape(where, "B", B, A.rows(), -1);
    validate::shape(where, "C", C, -1, A.rows());
    validate::shape(where, "D", D, C.rows(), B.cols());
    validate::finite(where, "A", A);
    validate::finite(where, "B", B);
    validate::finite(where, "C", C);
    validate::finite(where, "D", D);
    if (A.rows() > 0) {
      Eigen::HessenbergDecomposition<MatrixXd> hd(A);
      H_ = hd.matrixH();
      const MatrixXd Q = hd.matrixQ();
      Bt_ = Q.transpose() * B;
      Ct_ = C * Q;
    } else {
      H_.resize(0, 0);
      Bt_.resize(0, B.cols());
      Ct_.resize(C.rows(), 0);
    }
  }
  /// \brief P(j omega); false when j omega is a pole.
  bool evaluate(double omega, MatrixXcd& P) const {
    P = D_.template cast<cd>();
    if (H_.rows() == 0) return true;
    detail::HessenbergLU lu;
    lu.factor(H_, cd(0, omega));
    if (lu.singular()) return false;
    for (Eigen::Index k = 0; k < Bt_.cols(); ++k) {
      const VectorXcd x = lu.solve(Bt_.col(k).template cast<cd>());
      P.col(k) += Ct_.template cast<cd>() * x;
    }
    return detail::finite(P.sum());
  }

 private:
  MatrixXd H_, Bt_, Ct_, D_;
};

/// \brief The MIMO frequency response (see BasicMimoResponse).
using MimoResponse = BasicMimoResponse<>;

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
template <class = void>
NyquistData nyquist(const SisoResponse& loop, const Eigen::VectorXd& omega) {
  validate::finite("ase::margins::nyquist", "omega", omega);
  NyquistData out;
  out.omega = omega;
  out.re.resize(omega.size());
  out.im.resize(omega.size());
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    const std::complex<double> T = loop(omega(k));
    out.re(k) = T.real();
    out.im(k) = T.imag();
  }
  return out;
}

/// \brief A logarithmic frequency grid of `points` values from w_min to w_max.
inline Eigen::VectorXd log_grid(double w_min, double w_max, Eigen::Index points) {
  const char* where = "ase::margins::log_grid";
  validate::positive(where, "w_min", w_min);
  validate::positive(where, "w_max", w_max);
  ASE_THROW_UNLESS(w_max > w_min, where << ": argument 'w_max' must exceed w_min = " << w_min
                                        << "; found " << w_max);
  ASE_THROW_UNLESS(points >= 2, where << ": argument 'points' must be >= 2; found " << points);
  Eigen::VectorXd w(points);
  const double a = std::log(w_min), b = std::log(w_max);
  for (Eigen::Index k = 0; k < points; ++k)
    w(k) = std::exp(a + (b - a) * double(k) / double(points - 1));
  return w;
}

}  // namespace ase::margins
