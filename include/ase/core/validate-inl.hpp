#pragma once
/// \file validate-inl.hpp
/// \brief Definitions of <ase/core/validate.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/core/validate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace ase::validate::detail {

ASE_INLINE void spd_value(const char* where, const std::string& arg, const Eigen::MatrixXd& v) {
  Eigen::LLT<Eigen::MatrixXd> llt(v);
  ASE_THROW_UNLESS(llt.info() == Eigen::Success && (v.rows() == 0 || llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0),
                   where << ": argument '" << arg
                         << "' must be symmetric positive definite; found a matrix whose "
                            "Cholesky factorization fails");
}

ASE_INLINE void spsd_value(const char* where, const std::string& arg, const Eigen::MatrixXd& v, double rel_tol) {
  if (v.rows() == 0) return;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(v, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  const double lmax = std::max(1e-300, es.eigenvalues().cwiseAbs().maxCoeff());
  ASE_THROW_UNLESS(lmin >= -rel_tol * lmax,
                   where << ": argument '" << arg
                         << "' must be symmetric positive semi-definite; found eigenvalue "
                         << lmin);
}

}  // namespace ase::validate::detail

namespace ase::validate {

ASE_INLINE void reduced_frequencies(const char* where, const std::string& arg, const Eigen::VectorXd& k) {
  ASE_THROW_UNLESS(k.size() >= 1, where << ": argument '" << arg
                                        << "' must hold at least one reduced frequency; found none");
  finite(where, arg, k);
  strictly_increasing(where, arg, k);
  ASE_THROW_UNLESS(k(0) >= 0.0, where << ": argument '" << arg << "' must be non-negative; found " << arg
                                      << "[0] = " << k(0));
}

}  // namespace ase::validate
