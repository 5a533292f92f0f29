#pragma once
/// \file hset-inl.hpp
/// \brief Definitions of <ase/modal/hset.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/modal/hset.hpp"

namespace ase::modal {

ASE_INLINE Eigen::MatrixXd prescribed_forces(const Eigen::MatrixXd& psi, const Eigen::MatrixXd& phi_gi,
                                             const Eigen::MatrixXd& F) {
  const char* w = "ase::modal::prescribed_forces";
  validate::square(w, "psi", psi);
  validate::shape(w, "phi_gi", phi_gi, -1, psi.rows());
  validate::shape(w, "F", F, phi_gi.rows(), -1);
  validate::finite(w, "F", F);
  validate::finite(w, "phi_gi", phi_gi);
  return (psi.transpose() * (phi_gi.transpose() * F)).eval();
}

ASE_INLINE Eigen::MatrixXd prescribed_section_loads(const Eigen::MatrixXd& phi_gL, const Eigen::MatrixXd& F) {
  const char* w = "ase::modal::prescribed_section_loads";
  validate::shape(w, "F", F, phi_gL.rows(), -1);
  validate::finite(w, "phi_gL", phi_gL);
  validate::finite(w, "F", F);
  return (phi_gL.transpose() * F).eval();
}

}  // namespace ase::modal
