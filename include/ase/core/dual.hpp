#pragma once
/// \file dual.hpp
/// \brief ase::dual<T, N>: forward-mode dual numbers usable as an Eigen scalar.
///
/// A dual number carries a value and N directional derivatives,
/// \f$ x = v + \sum_i d_i \epsilon_i \f$ with \f$ \epsilon_i \epsilon_j = 0 \f$.
/// N may be Eigen::Dynamic; then a constant (a dual built from a plain value)
/// has an empty derivative vector that stands for zero, so constants mix freely
/// with variables of any direction count.
///
/// Math functions are found by ADL (`using std::sqrt; sqrt(x)`), and the
/// Eigen NumTraits / ScalarBinaryOpTraits specializations make
/// `Eigen::Matrix<ase::dual<double,N>, ...>` work with Eigen's dense
/// decompositions (PartialPivLU, FullPivLU, HouseholderQR, LLT, LDLT).
/// `std::complex<dual>` is not supported (the standard leaves it unspecified).

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <type_traits>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/scalar.hpp"

namespace ase {

/// \brief Forward-mode dual number with N derivative directions.
/// \tparam T value type (double, float, or a dual for nested derivatives)
/// \tparam N number of directions, or Eigen::Dynamic
template <class T, int N = Eigen::Dynamic>
class dual {
 public:
  using value_type = T;                                ///< type of the value part
  using derivative_type = Eigen::Matrix<T, N, 1>;      ///< type of the derivative part
  static constexpr int directions = N;                 ///< compile-time direction count

  /// Zero value, zero derivatives.
  dual() : v_(0), d_(zero_derivative()) {}
  /// A constant: the given value, zero derivatives (implicit, like a double).
  dual(const T& v) : v_(v), d_(zero_derivative()) {}  // NOLINT(google-explicit-constructor)
  /// A constant from any arithmetic type (int, float, ...).
  template <class A, std::enable_if_t<std::is_arithmetic_v<A> && !std::is_same_v<A, T>, int> = 0>
  dual(A v) : v_(T(v)), d_(zero_derivative()) {}  // NOLINT(google-explicit-constructor)
  /// Value and derivative vector.
  template <class Derived>
  dual(const T& v, const Eigen::MatrixBase<Derived>& d) : v_(v), d_(d) {}

  /// \brief The independent variable number i of n: value v, derivative e_i.
  static dual variable(const T& v, Eigen::Index i, Eigen::Index n = (N == Eigen::Dynamic ? 1 : N)) {
    ASE_ASSERT(N == Eigen::Dynamic || n == N);
    ASE_ASSERT(i >= 0 && i < n);
    dual x;
    x.v_ = v;
    x.d_ = derivative_type::Zero(n);
    x.d_(i) = T(1);
    return x;
  }

  /// The value part.
  const T& value() const noexcept { return v_; }
  /// The value part (mutable).
  T& value() noexcept { return v_; }
  /// The derivative part: N directional derivatives (empty means zero if N is Dynamic).
  const derivative_type& derivatives() const noexcept { return d_; }
  /// The derivative part (mutable).
  derivative_type& derivatives() noexcept { return d_; }
  /// Derivative in direction i (zero for an empty Dynamic derivative vector).
  T derivative(Eigen::Index i) const { return d_.size() == 0 ? T(0) : d_(i); }

  // ---- arithmetic ----------------------------------------------------------
  dual& operator+=(const dual& b) { v_ += b.v_; add_to(d_, T(1), b.d_); return *this; }
  dual& operator-=(const dual& b) { v_ -= b.v_; add_to(d_, T(-1), b.d_); return *this; }
  dual& operator*=(const dual& b) {
    d_ = lin(b.v_, d_, v_, b.d_);
    v_ *= b.v_;
    return *this;
  }
  dual& operator/=(const dual& b) {
    const T inv = T(1) / b.v_;
    const T q = v_ * inv;
    d_ = lin(inv, d_, -q * inv, b.d_);
    v_ = q;
    return *this;
  }
  dual& operator+=(const T& b) { v_ += b; return *this; }
  dual& operator-=(const T& b) { v_ -= b; return *this; }
  dual& operator*=(const T& b) { v_ *= b; d_ *= b; return *this; }
  dual& operator/=(const T& b) { v_ /= b; d_ /= b; return *this; }

  friend dual operator+(const dual& a) { return a; }
  friend dual operator-(const dual& a) { return dual(-a.v_, (-a.d_).eval()); }

  friend dual operator+(dual a, const dual& b) { return a += b; }
  friend dual operator-(dual a, const dual& b) { return a -= b; }
  friend dual operator*(const dual& a, const dual& b) {
    return dual(a.v_ * b.v_, lin(b.v_, a.d_, a.v_, b.d_));
  }
  friend dual operator/(const dual& a, const dual& b) {
    const T inv = T(1) / b.v_;
    const T q = a.v_ * inv;
    return dual(q, lin(inv, a.d_, -q * inv, b.d_));
  }
  friend dual operator+(dual a, const T& b) { return a += b; }
  friend dual operator+(const T& a, dual b) { return b += a; }
  friend dual operator-(dual a, const T& b) { return a -= b; }
  friend dual operator-(const T& a, const dual& b) { return dual(a - b.v_, (-b.d_).eval()); }
  friend dual operator*(dual a, const T& b) { return a *= b; }
  friend dual operator*(const T& a, dual b) { return b *= a; }
  friend dual operator/(dual a, const T& b) { return a /= b; }
  friend dual operator/(const T& a, const dual& b) {
    const T inv = T(1) / b.v_;
    return dual(a * inv, (b.d_ * (-a * inv * inv)).eval());
  }

  // ---- comparisons act on the value ---------------------------------------
  friend bool operator==(const dual& a, const dual& b) { return a.v_ == b.v_; }
  friend bool operator!=(const dual& a, const dual& b) { return a.v_ != b.v_; }
  friend bool operator<(const dual& a, const dual& b) { return a.v_ < b.v_; }
  friend bool operator<=(const dual& a, const dual& b) { return a.v_ <= b.v_; }
  friend bool operator>(const dual& a, const dual& b) { return a.v_ > b.v_; }
  friend bool operator>=(const dual& a, const dual& b) { return a.v_ >= b.v_; }
  friend bool operator==(const dual& a, const T& b) { return a.v_ == b; }
  friend bool operator!=(const dual& a, const T& b) { return a.v_ != b; }
  friend bool operator<(const dual& a, const T& b) { return a.v_ < b; }
  friend bool operator<=(const dual& a, const T& b) { return a.v_ <= b; }
  friend bool operator>(const dual& a, const T& b) { return a.v_ > b; }
  friend bool operator>=(const dual& a, const T& b) { return a.v_ >= b; }
  friend bool operator==(const T& a, const dual& b) { return a == b.v_; }
  friend bool operator!=(const T& a, const dual& b) { return a != b.v_; }
  friend bool operator<(const T& a, const dual& b) { return a < b.v_; }
  friend bool operator<=(const T& a, const dual& b) { return a <= b.v_; }
  friend bool operator>(const T& a, const dual& b) { return a > b.v_; }
  friend bool operator>=(const T& a, const dual& b) { return a >= b.v_; }

  friend std::ostream& operator<<(std::ostream& os, const dual& a) {
    os << a.v_;
    if (a.d_.size() > 0) {
      os << " [";
      for (Eigen::Index i = 0; i < a.d_.size(); ++i) os << (i ? ", " : "") << a.d_(i);
      os << ']';
    }
    return os;
  }

  /// \brief Chain rule: f(x) with f(v) = fv and f'(v) = dfv.
  dual chain(const T& fv, const T& dfv) const { return dual(fv, (d_ * dfv).eval()); }

 private:
  static derivative_type zero_derivative() {
    if constexpr (N == Eigen::Dynamic) {
      return derivative_type();
    } else {
      return derivative_type::Zero();
    }
  }
  // ca*da + cb*db, where an empty Dynamic vector means zero.
  static derivative_type lin(const T& ca, const derivative_type& da, const T& cb,
                             const derivative_type& db) {
    if constexpr (N == Eigen::Dynamic) {
      if (da.size() == 0) return (db * cb).eval();
      if (db.size() == 0) return (da * ca).eval();
      ASE_ASSERT(da.size() == db.size());
    }
    return (da * ca + db * cb).eval();
  }
  static void add_to(derivative_type& d, const T& c, const derivative_type& b) {
    if constexpr (N == Eigen::Dynamic) {
      if (b.size() == 0) return;
      if (d.size() == 0) { d = b * c; return; }
      ASE_ASSERT(d.size() == b.size());
    }
    d += c * b;
  }

  T v_;
  derivative_type d_;
};

/// \brief A vector of n independent dual variables seeded with values x.
template <int N = Eigen::Dynamic, class Derived>
Eigen::Matrix<dual<typename Derived::Scalar, N>, Eigen::Dynamic, 1> make_dual_variables(
    const Eigen::MatrixBase<Derived>& x) {
  using D = dual<typename Derived::Scalar, N>;
  Eigen::Matrix<D, Eigen::Dynamic, 1> out(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) out(i) = D::variable(x(i), i, x.size());
  return out;
}

namespace detail {
/// Number of derivative directions in a matrix of duals (the most over its entries;
/// a constant's empty Dynamic derivative vector counts 0).
template <class Derived>
Eigen::Index dual_directions(const Eigen::MatrixBase<Derived>& m) {
  Eigen::Index k = 0;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      k = std::max<Eigen::Index>(k, m.derived().coeff(i, j).derivatives().size());
  return k;
}

/// Derivative number k of every entry of a matrix of duals, into `out` (a matrix of the
/// value type, already sized); zero where an entry carries no derivatives. Used to build
/// the right-hand sides of dual Newton steps one direction at a time in plain arithmetic.
template <class Derived, class Out>
void derivative_part(const Eigen::MatrixBase<Derived>& m, Eigen::Index k, Out& out) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) out(i, j) = m.derived().coeff(i, j).derivative(k);
}
}  // namespace detail

template <class T, int N>
struct scalar_traits<dual<T, N>> {
  using base = base_t<T>;
  static constexpr bool is_dual = true;
  static constexpr bool is_complex = false;
  static base value(const dual<T, N>& x) { return scalar_traits<T>::value(x.value()); }
};

/// \brief The value of a dual number (recursively for nested duals).
template <class T, int N>
base_t<T> value_of(const dual<T, N>& x) {
  return scalar_traits<dual<T, N>>::value(x);
}

// ---- math functions, found by ADL --------------------------------------------
// Each returns the function value with the derivative part scaled by f'(v).

template <class T, int N> dual<T, N> sqrt(const dual<T, N>& x) {
  using std::sqrt;
  const T s = sqrt(x.value());
  return x.chain(s, T(0.5) / s);
}
template <class T, int N> dual<T, N> cbrt(const dual<T, N>& x) {
  using std::cbrt;
  const T s = cbrt(x.value());
  return x.chain(s, T(1) / (T(3) * s * s));
}
template <class T, int N> dual<T, N> exp(const dual<T, N>& x) {
  using std::exp;
  const T e = exp(x.value());
  return x.chain(e, e);
}
template <class T, int N> dual<T, N> log(const dual<T, N>& x) {
  using std::log;
  return x.chain(log(x.value()), T(1) / x.value());
}
template <class T, int N> dual<T, N> log10(const dual<T, N>& x) {
  using std::log;
  using std::log10;
  return x.chain(log10(x.value()), T(1) / (x.value() * log(T(10))));
}
template <class T, int N> dual<T, N> sin(const dual<T, N>& x) {
  using std::cos;
  using std::sin;
  return x.chain(sin(x.value()), cos(x.value()));
}
template <class T, int N> dual<T, N> cos(const dual<T, N>& x) {
  using std::cos;
  using std::sin;
  return x.chain(cos(x.value()), -sin(x.value()));
}
template <class T, int N> dual<T, N> tan(const dual<T, N>& x) {
  using std::tan;
  const T t = tan(x.value());
  return x.chain(t, T(1) + t * t);
}
template <class T, int N> dual<T, N> asin(const dual<T, N>& x) {
  using std::asin;
  using std::sqrt;
  return x.chain(asin(x.value()), T(1) / sqrt(T(1) - x.value() * x.value()));
}
template <class T, int N> dual<T, N> acos(const dual<T, N>& x) {
  using std::acos;
  using std::sqrt;
  return x.chain(acos(x.value()), T(-1) / sqrt(T(1) - x.value() * x.value()));
}
template <class T, int N> dual<T, N> atan(const dual<T, N>& x) {
  using std::atan;
  return x.chain(atan(x.value()), T(1) / (T(1) + x.value() * x.value()));
}
template <class T, int N> dual<T, N> sinh(const dual<T, N>& x) {
  using std::cosh;
  using std::sinh;
  return x.chain(sinh(x.value()), cosh(x.value()));
}
template <class T, int N> dual<T, N> cosh(const dual<T, N>& x) {
  using std::cosh;
  using std::sinh;
  return x.chain(cosh(x.value()), sinh(x.value()));
}
template <class T, int N> dual<T, N> tanh(const dual<T, N>& x) {
  using std::tanh;
  const T t = tanh(x.value());
  return x.chain(t, T(1) - t * t);
}
/// |x|; the derivative at 0 is taken as 0 (the subgradient midpoint).
template <class T, int N> dual<T, N> abs(const dual<T, N>& x) {
  if (x.value() > T(0)) return x;
  if (x.value() < T(0)) return -x;
  return x.chain(T(0), T(0));
}
template <class T, int N> dual<T, N> fabs(const dual<T, N>& x) { return abs(x); }
template <class T, int N> dual<T, N> abs2(const dual<T, N>& x) { return x * x; }
template <class T, int N> const dual<T, N>& conj(const dual<T, N>& x) { return x; }
template <class T, int N> const dual<T, N>& real(const dual<T, N>& x) { return x; }
template <class T, int N> dual<T, N> imag(const dual<T, N>&) { return dual<T, N>(T(0)); }
template <class T, int N> dual<T, N> atan2(const dual<T, N>& y, const dual<T, N>& x) {
  using std::atan2;
  const T r2 = x.value() * x.value() + y.value() * y.value();
  // d atan2(y,x) = (x dy - y dx) / r2
  dual<T, N> out = y * (x.value() / r2) - x * (y.value() / r2);
  out.value() = atan2(y.value(), x.value());
  return out;
}
template <class T, int N> dual<T, N> atan2(const dual<T, N>& y, const T& x) {
  return atan2(y, dual<T, N>(x));
}
template <class T, int N> dual<T, N> atan2(const T& y, const dual<T, N>& x) {
  return atan2(dual<T, N>(y), x);
}
template <class T, int N> dual<T, N> hypot(const dual<T, N>& x, const dual<T, N>& y) {
  using std::hypot;
  const T h = hypot(x.value(), y.value());
  if (h == T(0)) return dual<T, N>(T(0));
  dual<T, N> out = x * (x.value() / h) + y * (y.value() / h);
  out.value() = h;
  return out;
}
template <class T, int N> dual<T, N> pow(const dual<T, N>& x, const T& a) {
  using std::pow;
  if (a == T(0)) return dual<T, N>(T(1));
  return x.chain(pow(x.value(), a), a * pow(x.value(), a - T(1)));
}
template <class T, int N> dual<T, N> pow(const dual<T, N>& x, int a) { return pow(x, T(a)); }
template <class T, int N> dual<T, N> pow(const T& a, const dual<T, N>& x) {
  using std::log;
  using std::pow;
  const T p = pow(a, x.value());
  return x.chain(p, a > T(0) ? p * log(a) : T(0));
}
template <class T, int N> dual<T, N> pow(const dual<T, N>& x, const dual<T, N>& y) {
  // x^y = exp(y log x) for x > 0; y constant-valued exponent handled by value.
  using std::log;
  using std::pow;
  const T p = pow(x.value(), y.value());
  dual<T, N> out = x * (y.value() * pow(x.value(), y.value() - T(1)));
  if (x.value() > T(0)) out += y * (p * log(x.value()));
  out.value() = p;
  return out;
}
template <class T, int N> dual<T, N> floor(const dual<T, N>& x) {
  using std::floor;
  return x.chain(floor(x.value()), T(0));
}
template <class T, int N> dual<T, N> ceil(const dual<T, N>& x) {
  using std::ceil;
  return x.chain(ceil(x.value()), T(0));
}
template <class T, int N> dual<T, N> fmax(const dual<T, N>& a, const dual<T, N>& b) {
  return a < b ? b : a;
}
template <class T, int N> dual<T, N> fmin(const dual<T, N>& a, const dual<T, N>& b) {
  return b < a ? b : a;
}
template <class T, int N> bool isfinite(const dual<T, N>& x) {
  using std::isfinite;
  if (!isfinite(x.value())) return false;
  for (Eigen::Index i = 0; i < x.derivatives().size(); ++i)
    if (!isfinite(x.derivatives()(i))) return false;
  return true;
}
template <class T, int N> bool isnan(const dual<T, N>& x) {
  using std::isnan;
  if (isnan(x.value())) return true;
  for (Eigen::Index i = 0; i < x.derivatives().size(); ++i)
    if (isnan(x.derivatives()(i))) return true;
  return false;
}
template <class T, int N> bool isinf(const dual<T, N>& x) {
  using std::isinf;
  return isinf(x.value());
}

}  // namespace ase

namespace Eigen {

/// Eigen scalar traits of ase::dual.
template <class T, int N>
struct NumTraits<ase::dual<T, N>> : NumTraits<T> {
  using Real = ase::dual<T, N>;
  using NonInteger = ase::dual<T, N>;
  using Nested = ase::dual<T, N>;
  using Literal = ase::dual<T, N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = (N == Eigen::Dynamic ? 8 : N + 1) * NumTraits<T>::ReadCost,
    AddCost = (N == Eigen::Dynamic ? 8 : N + 1) * NumTraits<T>::AddCost,
    MulCost = (N == Eigen::Dynamic ? 8 : 2 * N + 1) * NumTraits<T>::MulCost
  };
  static inline Real epsilon() { return Real(NumTraits<T>::epsilon()); }
  static inline Real dummy_precision() { return Real(NumTraits<T>::dummy_precision()); }
  static inline Real highest() { return Real(NumTraits<T>::highest()); }
  static inline Real lowest() { return Real(NumTraits<T>::lowest()); }
  static inline Real infinity() { return Real(NumTraits<T>::infinity()); }
  static inline Real quiet_NaN() { return Real(NumTraits<T>::quiet_NaN()); }
  static inline int digits10() { return NumTraits<T>::digits10(); }
};

/// Mixed dual/value expressions (dual matrix times double, ...) return dual.
template <class T, int N, class BinaryOp>
struct ScalarBinaryOpTraits<ase::dual<T, N>, T, BinaryOp> {
  using ReturnType = ase::dual<T, N>;
};
template <class T, int N, class BinaryOp>
struct ScalarBinaryOpTraits<T, ase::dual<T, N>, BinaryOp> {
  using ReturnType = ase::dual<T, N>;
};

}  // namespace Eigen
