#pragma once
/// \file eigen_solver-inl.hpp
/// \brief Definitions of <ase/linalg/eigen_solver.hpp> (core/config.hpp, `ASE_INLINE`).

#include <algorithm>

#include "ase/core/error.hpp"
#include "ase/linalg/eigen_solver.hpp"

namespace ase::linalg {

ASE_INLINE RealEigenSolver::RealEigenSolver(Backend backend) : backend_(backend) {
  detail::require_backend("ase::linalg::RealEigenSolver", "argument 'backend'", backend);
}

ASE_INLINE RealEigenSolver& RealEigenSolver::compute(const Eigen::MatrixXd& A, bool vectors) {
  values_.resize(0);
  vectors_.resize(0, 0);
  if (A.rows() != A.cols() || !A.allFinite()) {
    info_ = Eigen::InvalidInput;
    return *this;
  }
  info_ = Eigen::Success;
  if (A.rows() == 0) return *this;  // (Eigen's solvers assert on an empty matrix)
  if (backend_ == Backend::lapack) {
    compute_lapack(A, vectors);
    return *this;
  }
  eigen_.compute(A, vectors);
  info_ = eigen_.info();
  if (info_ != Eigen::Success) return *this;
  values_ = eigen_.eigenvalues();
  if (vectors) vectors_ = eigen_.eigenvectors();
  return *this;
}

#if defined(ASE_USE_LAPACK)
ASE_INLINE void RealEigenSolver::compute_lapack(const Eigen::MatrixXd& A, bool vectors) {
  using lapack::lapack_int;
  const Eigen::Index n = A.rows();
  a_ = A;
  wr_.resize(n);
  wi_.resize(n);
  if (vectors) vr_.resize(n, n);
  const lapack_int nn = lapack_int(n), lda = nn, ldvl = 1, ldvr = vectors ? nn : 1;
  const char* jobvr = vectors ? "V" : "N";
  double unused = 0;
  double* vr = vectors ? vr_.data() : &unused;
  lapack_int info = 0, lwork = -1;
  if (work_n_ != n || work_vectors_ != vectors) {
    double query = 0;
    ::dgeev_("N", jobvr, &nn, a_.data(), &lda, wr_.data(), wi_.data(), &unused, &ldvl, vr, &ldvr, &query,
                   &lwork, &info, 1, 1);
    if (info != 0) {
      info_ = Eigen::NumericalIssue;
      return;
    }
    work_.resize(std::size_t(std::max<lapack_int>(lapack_int(query), vectors ? 4 * nn : 3 * nn)));
    work_n_ = n;
    work_vectors_ = vectors;
  }
  lwork = lapack_int(work_.size());
  ::dgeev_("N", jobvr, &nn, a_.data(), &lda, wr_.data(), wi_.data(), &unused, &ldvl, vr, &ldvr, work_.data(),
                 &lwork, &info, 1, 1);
  if (info != 0) {
    info_ = info > 0 ? Eigen::NoConvergence : Eigen::InvalidInput;
    return;
  }
  values_.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) values_(j) = std::complex<double>(wr_(j), wi_(j));
  if (!vectors) return;
  // a conjugate pair (wi_j > 0, wi_{j+1} < 0) stores Re v in column j, Im v in column j+1
  vectors_.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (wi_(j) > 0 && j + 1 < n) {
      vectors_.col(j).real() = vr_.col(j);
      vectors_.col(j).imag() = vr_.col(j + 1);
      vectors_.col(j + 1) = vectors_.col(j).conjugate();
      ++j;
    } else {
      vectors_.col(j).real() = vr_.col(j);
      vectors_.col(j).imag().setZero();
    }
  }
}
#else
ASE_INLINE void RealEigenSolver::compute_lapack(const Eigen::MatrixXd&, bool) { info_ = Eigen::InvalidInput; }
#endif

}  // namespace ase::linalg
