#pragma once
/// \file hessenberg_lu-inl.hpp
/// \brief Definitions of <ase/linalg/hessenberg_lu.hpp> (core/config.hpp, `ASE_INLINE`).

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "ase/linalg/hessenberg_lu.hpp"

namespace ase::linalg {

ASE_INLINE void HessenbergLU::eliminate(Scalar sigma) {
  const Eigen::Index n = U_.rows();
  double scale = std::abs(sigma);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i == 0 ? 0 : i - 1; j < n; ++j) scale = std::max(scale, std::abs(U_(i, j).real()));
  scale_ = scale;
  const double tiny = std::max(scale, 1e-300) * std::numeric_limits<double>::epsilon();
  for (Eigen::Index i = 0; i < n; ++i) U_(i, i) -= sigma;
  multipliers_.setZero(n);
  swapped_.assign(std::size_t(n), 0);
  min_pivot_ = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k + 1 < n && std::abs(U_(k + 1, k)) > std::abs(U_(k, k))) {
      U_.row(k).tail(n - k).swap(U_.row(k + 1).tail(n - k));
      swapped_[std::size_t(k)] = 1;
    }
    const double pivot = std::abs(U_(k, k));
    min_pivot_ = std::min(min_pivot_, pivot);
    // a zero pivot after the row choice means a zero subdiagonal entry below it too: the
    // multiplier is zero, and the replacement only keeps the solves finite
    if (pivot == 0.0) U_(k, k) = tiny;
    if (k + 1 == n) break;
    const Scalar m = U_(k + 1, k) / U_(k, k);
    multipliers_(k) = m;
    U_(k + 1, k) = 0.0;
    const Eigen::Index len = n - k - 1;
    if (m != Scalar(0)) U_.row(k + 1).tail(len) -= m * U_.row(k).tail(len);
  }
}

ASE_INLINE bool HessenbergLU::singular() const {
  const Eigen::Index n = U_.rows();
  return n > 0 && min_pivot_ <= double(n) * std::numeric_limits<double>::epsilon() * scale_;
}

ASE_INLINE void HessenbergLU::solve_in_place(Eigen::VectorXcd& y) const {
  const Eigen::Index n = U_.rows();
  ASE_ASSERT(y.size() == n);
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (swapped_[std::size_t(k)]) std::swap(y(k), y(k + 1));
    y(k + 1) -= multipliers_(k) * y(k);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    Scalar s = y(i);
    const Eigen::Index len = n - i - 1;
    if (len > 0) s -= (U_.row(i).tail(len) * y.tail(len)).value();
    y(i) = s / U_(i, i);
  }
}

ASE_INLINE Eigen::VectorXcd HessenbergLU::solve(const Eigen::VectorXcd& rhs) const {
  Eigen::VectorXcd y = rhs;
  solve_in_place(y);
  return y;
}

}  // namespace ase::linalg
