#pragma once
/// \file complex_lu-inl.hpp
/// \brief Definitions of <ase/linalg/complex_lu.hpp> (core/config.hpp, `ASE_INLINE`).

#include <limits>
#include <vector>

#include "ase/core/error.hpp"
#include "ase/linalg/complex_lu.hpp"

namespace ase::linalg {

ASE_INLINE ComplexLU::ComplexLU(Backend backend) : backend_(backend) {
  detail::require_backend("ase::linalg::ComplexLU", "argument 'backend'", backend);
}

ASE_INLINE ComplexLU& ComplexLU::compute(const Eigen::MatrixXcd& F) {
  ASE_THROW_UNLESS(F.rows() == F.cols(), "ase::linalg::ComplexLU::compute: argument 'F' must be square; found "
                                             << F.rows() << " x " << F.cols());
  n_ = F.rows();
  computed_ = true;
  finite_ = F.allFinite();
  if (!finite_ || n_ == 0) return *this;
#if defined(ASE_USE_LAPACK)
  if (backend_ == Backend::lapack) {
    using lapack::lapack_int;
    lu_ = F;
    const lapack_int n = lapack_int(n_);
    lapack_int info = 0;
    std::vector<lapack_int> piv(static_cast<std::size_t>(n_));
    ::zgetrf_(&n, &n, lu_.data(), &n, piv.data(), &info);
    ipiv_.assign(piv.begin(), piv.end());
    // info > 0: an exact zero pivot; the factors are complete and the solves divide by it,
    // as Eigen's do (info < 0 cannot happen: the arguments are checked above)
    return *this;
  }
#endif
  eigen_.compute(F);
  return *this;
}

ASE_INLINE Eigen::VectorXcd ComplexLU::solve(const Eigen::VectorXcd& b) const {
  ASE_THROW_UNLESS(computed_, "ase::linalg::ComplexLU::solve: compute(F) must be called before solve");
  ASE_THROW_UNLESS(b.size() == n_, "ase::linalg::ComplexLU::solve: argument 'b' must have " << n_
                                                                                            << " entries; found " << b.size());
  if (n_ == 0) return Eigen::VectorXcd(0);
  if (!finite_) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return Eigen::VectorXcd::Constant(n_, std::complex<double>(nan, nan));
  }
#if defined(ASE_USE_LAPACK)
  if (backend_ == Backend::lapack) {
    using lapack::lapack_int;
    Eigen::VectorXcd x = b;
    const lapack_int n = lapack_int(n_), one = 1;
    lapack_int info = 0;
    const std::vector<lapack_int> piv(ipiv_.begin(), ipiv_.end());
    ::zgetrs_("N", &n, &one, lu_.data(), &n, piv.data(), x.data(), &n, &info, 1);
    return x;
  }
#endif
  return eigen_.solve(b);
}

}  // namespace ase::linalg
