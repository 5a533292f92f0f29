#pragma once
/// \file scalar.hpp
/// \brief Scalar traits: real_t, base_t, value_of, and the traits point for constants.
///
/// Supported scalars: `double`, `float`, `std::complex<double>` (where the
/// algorithm is analytic) and `ase::dual<T, N>` (forward-mode derivatives).
/// Code branches on values through `value_of(x)` so that dual numbers keep their
/// derivative part through the arithmetic.

#include <cmath>
#include <complex>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

namespace ase {

/// \brief The real type associated with a scalar (Eigen's NumTraits::Real).
/// double -> double, complex<double> -> double, dual<double,N> -> dual<double,N>.
template <class Scalar>
using real_t = typename Eigen::NumTraits<Scalar>::Real;

/// \brief Customization point: the plain floating type under a scalar and how to
/// extract it. Specialized for complex here and for ase::dual in dual.hpp.
template <class Scalar, class Enable = void>
struct scalar_traits {
  using base = Scalar;                       ///< underlying floating-point type
  static constexpr bool is_dual = false;     ///< carries derivatives
  static constexpr bool is_complex = false;  ///< complex-valued
  static constexpr base value(const Scalar& x) noexcept { return x; }
};

template <class T>
struct scalar_traits<std::complex<T>> {
  using base = T;
  static constexpr bool is_dual = false;
  static constexpr bool is_complex = true;
  static std::complex<T> value(const std::complex<T>& x) noexcept { return x; }
};

/// \brief The plain floating type under a scalar: double for double,
/// complex<double> and dual<double,N>. Use it for tolerances and iteration control.
template <class Scalar>
using base_t = typename scalar_traits<Scalar>::base;

/// \brief True if Scalar carries derivatives (ase::dual, possibly nested).
template <class Scalar>
inline constexpr bool is_dual_v = scalar_traits<Scalar>::is_dual;

/// \brief True if Scalar is std::complex.
template <class Scalar>
inline constexpr bool is_complex_v = scalar_traits<Scalar>::is_complex;

/// \brief The value part of a scalar: x itself for double/complex, the real
/// part (recursively) for dual numbers. For branching and iteration control.
template <class Scalar, std::enable_if_t<std::is_arithmetic_v<Scalar>, int> = 0>
constexpr Scalar value_of(const Scalar& x) noexcept {
  return x;
}
template <class T>
std::complex<T> value_of(const std::complex<T>& x) noexcept {
  return x;
}

/// \brief Elementwise value_of on an Eigen expression (a plain base_t matrix).
template <class Derived>
auto value_of(const Eigen::MatrixBase<Derived>& m) {
  using S = typename Derived::Scalar;
  using B = decltype(value_of(std::declval<S>()));
  constexpr int R = Derived::RowsAtCompileTime, C = Derived::ColsAtCompileTime;
  // Eigen requires row-major storage for compile-time row vectors.
  constexpr int Options = (R == 1 && C != 1) ? Eigen::RowMajor : Eigen::ColMajor;
  using Out = Eigen::Matrix<B, R, C, Options, Derived::MaxRowsAtCompileTime,
                            Derived::MaxColsAtCompileTime>;
  Out out(m.rows(), m.cols());
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) out(i, j) = value_of(m.derived().coeff(i, j));
  return out;
}

/// \brief Constants behind a traits point (never numeric_limits<Scalar> directly).
template <class Scalar>
struct constants {
  using B = base_t<Scalar>;
  /// machine epsilon of the underlying floating type
  static constexpr B epsilon() noexcept { return std::numeric_limits<B>::epsilon(); }
  /// pi in the underlying floating type
  static constexpr B pi() noexcept { return B(3.14159265358979323846264338327950288L); }
  /// +infinity in the underlying floating type
  static constexpr B infinity() noexcept { return std::numeric_limits<B>::infinity(); }
  /// a quiet NaN (only for documented "undefined" fields next to a status)
  static constexpr B quiet_nan() noexcept { return std::numeric_limits<B>::quiet_NaN(); }
};

/// \brief The scalar type `S` converted to another scalar: used by cast<NewScalar>().
template <class NewScalar, class Scalar>
NewScalar scalar_cast(const Scalar& x) {
  if constexpr (std::is_same_v<NewScalar, Scalar>) {
    return x;
  } else {
    return NewScalar(value_of(x));
  }
}

/// \brief A matrix with every entry converted by scalar_cast<NewScalar> (same
/// compile-time shape): the one conversion behind the cast<NewScalar>() members of
/// Approximation, GeneralizedMatrices and DesignModel.
template <class NewScalar, class Derived>
Eigen::Matrix<NewScalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> matrix_cast(
    const Eigen::MatrixBase<Derived>& m) {
  Eigen::Matrix<NewScalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> r(m.rows(), m.cols());
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) r(i, j) = scalar_cast<NewScalar>(m(i, j));
  return r;
}

}  // namespace ase
