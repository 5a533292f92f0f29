#pragma once
/// \file validate.hpp
/// \brief Input-validation helpers. Each throws ase::invalid_input whose message
/// reads `<where>: argument '<arg>' <expected>; found <what>`.
///
/// `where` is the public function or type doing the check (e.g.
/// "ase::rfa::fit"), `arg` the user-facing argument name (e.g. "k" or
/// "Q[3]"). Checks run on value_of() of each entry, so dual inputs are checked
/// on their values.
///
/// An Eigen expression argument (e.g. `dA * X + X * dA.transpose()`) is evaluated once,
/// up front: reading a product expression coefficient by coefficient re-evaluates the
/// whole product for every coefficient (O(n^5) for an n x n right-hand side). A plain
/// matrix is not copied (`eval()` of a plain object is a reference to it).
///
/// The definiteness checks factor the value of their argument in double precision: that
/// part is double-only and compiled once (validate-inl.hpp).

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"

namespace ase::validate {

namespace detail {
template <class S>
bool finite(const S& x) {
  using std::isfinite;
  if constexpr (is_complex_v<S>) {
    return isfinite(x.real()) && isfinite(x.imag());
  } else {
    return isfinite(double(value_of(x)));
  }
}

/// The double-precision part of spd(): Cholesky of the value `v`.
ASE_INLINE void spd_value(const char* where, const std::string& arg, const Eigen::MatrixXd& v);

/// The double-precision part of spsd(): the extreme eigenvalues of the value `v`.
ASE_INLINE void spsd_value(const char* where, const std::string& arg, const Eigen::MatrixXd& v, double rel_tol);
}  // namespace detail

/// \brief Every entry of `m` is finite (no NaN, no Inf).
template <class Derived>
void finite(const char* where, const std::string& arg, const Eigen::MatrixBase<Derived>& mx) {
  const auto& m = mx.derived().eval();
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!detail::finite(m.coeff(i, j))) {
        std::ostringstream os;
        os << m.coeff(i, j);
        ASE_THROW_UNLESS(false, where << ": argument '" << arg
                                      << "' must have finite entries; found " << os.str()
                                      << " at (" << i << ", " << j << ")");
      }
}

/// \brief A finite scalar.
template <class S>
void finite_scalar(const char* where, const std::string& arg, const S& x) {
  ASE_THROW_UNLESS(detail::finite(x),
                   where << ": argument '" << arg << "' must be finite; found " << x);
}

/// \brief `m` is rows x cols (pass -1 to leave a dimension unchecked).
template <class Derived>
void shape(const char* where, const std::string& arg, const Eigen::MatrixBase<Derived>& m,
           Eigen::Index rows, Eigen::Index cols) {
  ASE_THROW_UNLESS((rows < 0 || m.rows() == rows) && (cols < 0 || m.cols() == cols),
                   where << ": argument '" << arg << "' must be "
                         << (rows < 0 ? std::string("any") : std::to_string(rows)) << " x "
                         << (cols < 0 ? std::string("any") : std::to_string(cols))
                         << "; found " << m.rows() << " x " << m.cols());
}

/// \brief `m` is square.
template <class Derived>
void square(const char* where, const std::string& arg, const Eigen::MatrixBase<Derived>& m) {
  ASE_THROW_UNLESS(m.rows() == m.cols(), where << ": argument '" << arg
                                               << "' must be square; found " << m.rows()
                                               << " x " << m.cols());
}

/// \brief `m` is square and symmetric to a relative tolerance on max |m_ij|.
template <class Derived>
void symmetric(const char* where, const std::string& arg, const Eigen::MatrixBase<Derived>& mx,
               double rel_tol = 1e-10) {
  square(where, arg, mx);
  const auto& m = mx.derived().eval();
  using std::abs;
  double scale = 0.0;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      scale = std::max(scale, double(abs(value_of(m.coeff(i, j)))));
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) {
      const double d =
          abs(double(value_of(m.coeff(i, j))) - double(value_of(m.coeff(j, i))));
      ASE_THROW_UNLESS(d <= rel_tol * scale,
                       where << ": argument '" << arg << "' must be symmetric; found |m(" << i
                             << "," << j << ") - m(" << j << "," << i << ")| = " << d
                             << " (scale " << scale << ")");
    }
}

/// \brief `m` is symmetric positive definite (Cholesky succeeds on its value).
template <class Derived>
void spd(const char* where, const std::string& arg, const Eigen::MatrixBase<Derived>& mx) {
  const auto& m = mx.derived().eval();
  symmetric(where, arg, m);
  finite(where, arg, m);
  detail::spd_value(where, arg, value_of(m).template cast<double>());
}

/// \brief Symmetric positive semi-definite: smallest eigenvalue >= -tol * largest.
template <class Derived>
void spsd(const char* where, const std::string& arg, const Eigen::MatrixBase<Derived>& m,
          double rel_tol = 1e-10);

/// \brief Entries of vector `v` strictly increase.
template <class Derived>
void strictly_increasing(const char* where, const std::string& arg,
                         const Eigen::MatrixBase<Derived>& vx) {
  const auto& v = vx.derived().eval();
  for (Eigen::Index i = 1; i < v.size(); ++i)
    ASE_THROW_UNLESS(value_of(v.coeff(i)) > value_of(v.coeff(i - 1)),
                     where << ": argument '" << arg << "' must be strictly increasing; found "
                           << arg << "[" << i - 1 << "] = " << value_of(v.coeff(i - 1))
                           << " followed by " << arg << "[" << i
                           << "] = " << value_of(v.coeff(i)));
}

/// \brief A list of reduced frequencies: at least one entry, finite, strictly increasing,
/// the first non-negative.
ASE_INLINE void reduced_frequencies(const char* where, const std::string& arg, const Eigen::VectorXd& k);

/// \brief x > 0.
template <class S>
void positive(const char* where, const std::string& arg, const S& x) {
  finite_scalar(where, arg, x);
  ASE_THROW_UNLESS(value_of(x) > 0, where << ": argument '" << arg
                                          << "' must be positive; found " << value_of(x));
}

/// \brief x >= 0.
template <class S>
void nonnegative(const char* where, const std::string& arg, const S& x) {
  finite_scalar(where, arg, x);
  ASE_THROW_UNLESS(value_of(x) >= 0, where << ": argument '" << arg
                                           << "' must be non-negative; found " << value_of(x));
}

/// \brief A size/count equals its expected value.
inline void size(const char* where, const std::string& arg, Eigen::Index found,
                 Eigen::Index expected) {
  ASE_THROW_UNLESS(found == expected, where << ": argument '" << arg << "' must have size "
                                            << expected << "; found " << found);
}

/// \brief An index lies in [0, n).
inline void index(const char* where, const std::string& arg, Eigen::Index i, Eigen::Index n) {
  ASE_THROW_UNLESS(i >= 0 && i < n, where << ": argument '" << arg << "' must be in [0, " << n
                                          << "); found " << i);
}

template <class Derived>
void spsd(const char* where, const std::string& arg, const Eigen::MatrixBase<Derived>& mx,
          double rel_tol) {
  const auto& m = mx.derived().eval();
  symmetric(where, arg, m);
  finite(where, arg, m);
  detail::spsd_value(where, arg, value_of(m).template cast<double>(), rel_tol);
}

}  // namespace ase::validate

#if !ASE_COMPILED
#include "ase/core/validate-inl.hpp"
#endif
