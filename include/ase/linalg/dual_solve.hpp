#pragma once
/// \file dual_solve.hpp
/// \brief Linear solves with ase::dual matrices at the price of one plain factorization.
///
/// For \f$ A(\epsilon) X(\epsilon) = B(\epsilon) \f$ with dual entries
/// \f$ A = A_0 + \sum_i A_i \epsilon_i \f$, \f$ B = B_0 + \sum_i B_i \epsilon_i \f$,
/// the value part solves \f$ A_0 X_0 = B_0 \f$ and each derivative part
/// \f$ A_0 X_i = B_i - A_i X_0 \f$ (first order exact: the implicit-function
/// theorem). One LU of \f$ A_0 \f$ in the value type serves all of them, and the N
/// derivative right-hand sides are solved as one multi-column solve, instead of
/// running Eigen's PartialPivLU in dual arithmetic (every flop of which carries N
/// derivative operations).
///
/// \code
///   using D = ase::dual<double, 4>;
///   Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> A = ...;
///   Eigen::Matrix<D, Eigen::Dynamic, 1> b = ...;
///   ase::linalg::DualPartialPivLU<double, 4> lu(A);
///   if (lu.status() == ase::Status::ok) x = lu.solve(b);   // same as PartialPivLU<MatD>(A).solve(b)
/// \endcode
///
/// The result equals Eigen's dual PartialPivLU up to round-off (both are exact
/// first-order derivatives of the same solve; tests/linalg/test_dual_solve.cpp).
/// The value type may be any Eigen scalar PartialPivLU accepts (double, float);
/// the library holds complex quantities as real and imaginary parts, so there is
/// no dual<std::complex> to support. Nested duals (dual<dual<double>>) keep using
/// Eigen's PartialPivLU in dual arithmetic.

#include <limits>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/dual.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"

namespace ase::linalg {

namespace detail {
/// Value part of an entry that is a dual<T, N> or a plain T.
template <class T, int N>
const T& dual_value(const dual<T, N>& x) { return x.value(); }
template <class T>
const T& dual_value(const T& x) { return x; }

/// Derivative-vector length of an entry (0 for a plain value or a Dynamic constant).
template <class T, int N>
Eigen::Index dual_size(const dual<T, N>& x) { return x.derivatives().size(); }
template <class T>
Eigen::Index dual_size(const T&) { return 0; }

/// Derivative k of an entry (zero for a plain value or an empty Dynamic vector).
template <class T, int N>
T dual_derivative(const dual<T, N>& x, Eigen::Index k) { return x.derivative(k); }
template <class T>
T dual_derivative(const T&, Eigen::Index) { return T(0); }

/// Direction count of a matrix whose entries are dual<T, N> or T; every non-empty
/// derivative vector must have the same length (checked: `arg` names the argument).
template <class Derived>
Eigen::Index common_directions(const Eigen::MatrixBase<Derived>& m, const char* where,
                               const char* arg) {
  Eigen::Index k = 0;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const Eigen::Index s = dual_size(m.derived().coeff(i, j));
      if (s == 0) continue;
      ASE_THROW_UNLESS(k == 0 || s == k, where << ": argument '" << arg
                                               << "' must carry the same number of derivative "
                                                  "directions in every non-constant entry; found "
                                               << k << " and " << s << " at (" << i << ", " << j
                                               << ")");
      k = s;
    }
  return k;
}
}  // namespace detail

/// \brief LU of a dual matrix by one partial-pivoting LU of its value part.
///
/// `compute(A)` splits A into its value \f$ A_0 \f$ (factorized once with
/// `Eigen::PartialPivLU`) and its derivative parts \f$ A_i \f$ (stored stacked);
/// `solve(B)` returns \f$ X = A^{-1} B \f$ in dual arithmetic with
/// \f$ X_i = A_0^{-1} (B_i - A_i X_0) \f$, all directions in one multi-column solve.
/// `status()` is Status::singular when \f$ A_0 \f$ has a zero pivot or its
/// reciprocal condition estimate is below machine epsilon, Status::not_finite for a
/// NaN/Inf pivot; `solve` then throws ase::invalid_input instead of returning NaN.
/// \tparam T value type (double or float)
/// \tparam N derivative directions of dual<T, N>, or Eigen::Dynamic
/// \tparam Rows compile-time size of the square matrix, or Eigen::Dynamic
template <class T, int N = Eigen::Dynamic, int Rows = Eigen::Dynamic>
class DualPartialPivLU {
 public:
  using Scalar = dual<T, N>;                             ///< the dual scalar
  using ValueMatrix = Eigen::Matrix<T, Rows, Rows>;      ///< type of the value part
  using Stacked = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;  ///< derivative storage

  /// Empty; call compute() before solve().
  DualPartialPivLU() = default;
  /// Factorize A (entries dual<T, N> or T).
  template <class Derived>
  explicit DualPartialPivLU(const Eigen::MatrixBase<Derived>& A) { compute(A); }

  /// \brief Factorize the value part of A and keep its derivative parts.
  /// \param A square matrix of dual<T, N> (or of T: then every derivative is zero)
  template <class Derived>
  DualPartialPivLU& compute(const Eigen::MatrixBase<Derived>& A) {
    const char* where = "ase::linalg::DualPartialPivLU::compute";
    ASE_THROW_UNLESS(A.rows() == A.cols(), where << ": argument 'A' must be square; found "
                                                 << A.rows() << " x " << A.cols());
    const Eigen::Index n = A.rows();
    k_ = N == Eigen::Dynamic ? detail::common_directions(A, where, "A") : Eigen::Index(N);
    ValueMatrix A0(n, n);
    dA_.resize(k_ * n, n);  // rows [i n, (i+1) n) hold A_i
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const auto& a = A.derived().coeff(i, j);
        A0(i, j) = detail::dual_value(a);
        if (detail::dual_size(a) == 0) {
          for (Eigen::Index d = 0; d < k_; ++d) dA_(d * n + i, j) = T(0);
        } else {
          for (Eigen::Index d = 0; d < k_; ++d) dA_(d * n + i, j) = detail::dual_derivative(a, d);
        }
      }
    lu_.compute(A0);
    n_ = n;
    status_ = Status::ok;
    rcond_ = T(1);
    if (n > 0) {
      using std::abs;
      using std::isfinite;
      T pmin = std::numeric_limits<T>::infinity();
      bool finite = true;
      for (Eigen::Index i = 0; i < n; ++i) {
        const T p = abs(lu_.matrixLU()(i, i));
        finite = finite && isfinite(p);
        pmin = p < pmin ? p : pmin;
      }
      if (!finite) {
        status_ = Status::not_finite;
        rcond_ = T(0);
      } else if (!(pmin > T(0))) {
        status_ = Status::singular;
        rcond_ = T(0);
      } else {
        rcond_ = lu_.rcond();
        if (!(rcond_ > std::numeric_limits<T>::epsilon())) status_ = Status::singular;
      }
    }
    return *this;
  }

  /// ok, singular (value part numerically singular) or not_finite.
  Status status() const noexcept { return status_; }
  /// Reciprocal 1-norm condition estimate of the value part (0 when singular).
  T rcond() const noexcept { return rcond_; }
  /// Number of derivative directions of the factorized matrix.
  Eigen::Index directions() const noexcept { return k_; }
  /// Size of the factorized matrix.
  Eigen::Index rows() const noexcept { return n_; }
  /// The LU of the value part (for further plain solves).
  const Eigen::PartialPivLU<ValueMatrix>& value_lu() const noexcept { return lu_; }

  /// \brief \f$ X = A^{-1} B \f$ with exact first derivatives.
  /// \param B right-hand sides, n x m, entries dual<T, N> or T
  /// \return n x m matrix of dual<T, N>; for N = Dynamic its derivative vectors have
  /// the direction count of A and B (empty when neither carries any)
  template <class DB>
  Eigen::Matrix<Scalar, Rows, DB::ColsAtCompileTime> solve(const Eigen::MatrixBase<DB>& B) const {
    const char* where = "ase::linalg::DualPartialPivLU::solve";
    ASE_THROW_UNLESS(B.rows() == n_, where << ": argument 'B' must have " << n_
                                           << " rows (the factorized size); found " << B.rows());
    ASE_THROW_UNLESS(status_ == Status::ok,
                     where << ": the value part of the factorized matrix must be regular; found status "
                           << to_string(status_) << " (rcond " << rcond_ << ")");
    const Eigen::Index n = n_, m = B.cols();
    Eigen::Index k = k_;
    if constexpr (N == Eigen::Dynamic) {
      const Eigen::Index kb = detail::common_directions(B, where, "B");
      ASE_THROW_UNLESS(k == 0 || kb == 0 || k == kb,
                       where << ": argument 'B' must carry the factorized matrix's " << k
                             << " derivative directions; found " << kb);
      if (k == 0) k = kb;
    }
    Stacked B0(n, m);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < n; ++i) B0(i, j) = detail::dual_value(B.derived().coeff(i, j));
    const Stacked X0 = lu_.solve(B0);
    Eigen::Matrix<Scalar, Rows, DB::ColsAtCompileTime> X(n, m);
    if (k == 0) {
      for (Eigen::Index j = 0; j < m; ++j)
        for (Eigen::Index i = 0; i < n; ++i) X(i, j) = Scalar(X0(i, j));
      return X;
    }
    // right-hand sides of all directions side by side: column block d is B_d - A_d X0
    Stacked R(n, k * m);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const auto& bij = B.derived().coeff(i, j);
        if (detail::dual_size(bij) == 0) {
          for (Eigen::Index d = 0; d < k; ++d) R(i, d * m + j) = T(0);
        } else {
          for (Eigen::Index d = 0; d < k; ++d) R(i, d * m + j) = detail::dual_derivative(bij, d);
        }
      }
    if (k_ > 0) {
      const Stacked P = dA_ * X0;  // all A_d X0 in one product, stacked by rows
      for (Eigen::Index d = 0; d < k; ++d) R.middleCols(d * m, m) -= P.middleRows(d * n, n);
    }
    const Stacked Xd = lu_.solve(R);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        Scalar& x = X(i, j);
        x.value() = X0(i, j);
        if constexpr (N == Eigen::Dynamic) x.derivatives().resize(k);
        for (Eigen::Index d = 0; d < k; ++d) x.derivatives()(d) = Xd(i, d * m + j);
      }
    return X;
  }

 private:
  Eigen::PartialPivLU<ValueMatrix> lu_;
  Stacked dA_;
  Eigen::Index k_ = 0;
  Eigen::Index n_ = 0;
  Status status_ = Status::ok;
  T rcond_ = T(0);
};

/// \brief \f$ A^{-1} B \f$ for dual (or mixed dual/plain) A and B by one LU of the
/// value part of A (see DualPartialPivLU); throws ase::invalid_input when that value
/// part is singular. Scalar type of the result: dual<T, N> of A's entries.
/// \tparam T value type; \tparam N directions; \tparam R, C, O, MR, MC A's matrix parameters
template <class T, int N, int R, int C, int O, int MR, int MC, class DB>
Eigen::Matrix<dual<T, N>, R, DB::ColsAtCompileTime> dual_solve(
    const Eigen::Matrix<dual<T, N>, R, C, O, MR, MC>& A, const Eigen::MatrixBase<DB>& B) {
  return DualPartialPivLU<T, N, R>(A).solve(B);
}

namespace detail {
/// A first-order dual of a plain floating-point value (dual<double, N>, dual<float, N>).
template <class S>
struct is_plain_dual : std::false_type {};
template <class T, int N>
struct is_plain_dual<dual<T, N>> : std::is_floating_point<T> {};
}  // namespace detail

/// \brief \f$ A^{-1} B \f$ for the library's scalar-generic code: for a first-order
/// dual scalar through DualPartialPivLU (one plain LU), for every other scalar (double,
/// complex, nested duals) through Eigen's PartialPivLU exactly as before. A value part
/// that DualPartialPivLU reports singular falls back to Eigen's dual LU, so callers see
/// the same inf/NaN they saw before instead of an exception.
/// \tparam DA, DB matrix expressions with the same scalar
template <class DA, class DB>
Eigen::Matrix<typename DA::Scalar, DA::RowsAtCompileTime, DB::ColsAtCompileTime> lu_solve(
    const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  using S = typename DA::Scalar;
  using Square = Eigen::Matrix<S, DA::RowsAtCompileTime, DA::RowsAtCompileTime>;
  if constexpr (DA::RowsAtCompileTime == Eigen::Dynamic || DB::ColsAtCompileTime == Eigen::Dynamic) {
    // an empty system or right-hand side (a pure-gain loop has C with no columns):
    // Eigen's triangular solve would bind a reference to the empty matrix's null data
    // (undefined behaviour, found by UBSan); the answer is the empty matrix
    if (A.rows() == 0 || B.cols() == 0) {
      Eigen::Matrix<S, DA::RowsAtCompileTime, DB::ColsAtCompileTime> empty;
      empty.resize(A.cols(), B.cols());
      return empty;
    }
  }
  if constexpr (detail::is_plain_dual<S>::value) {
    using T = typename S::value_type;
    const DualPartialPivLU<T, S::directions, DA::RowsAtCompileTime> lu(A);
    if (lu.status() == Status::ok) return lu.solve(B);
  }
  return Eigen::PartialPivLU<Square>(A).solve(B);
}

}  // namespace ase::linalg
