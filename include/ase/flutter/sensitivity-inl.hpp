#pragma once
/// \file sensitivity-inl.hpp
/// \brief Definitions of <ase/flutter/sensitivity.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/flutter/sensitivity.hpp"

namespace ase::flutter {

ASE_INLINE EigenvalueSensitivity eigenvalue_sensitivity(const EigenPair& pair,
                                             const std::vector<Eigen::MatrixXd>& dA) {
  const char* where = "ase::flutter::eigenvalue_sensitivity";
  const Eigen::Index n = pair.right.size();
  EigenvalueSensitivity out;
  for (size_t i = 0; i < dA.size(); ++i) {
    const std::string name = "dA[" + std::to_string(i) + "]";
    validate::shape(where, name, dA[i], n, n);
    validate::finite(where, name, dA[i]);
  }
  out.status = pair.status;
  out.message = pair.message;
  if (pair.status != Status::ok) return out;
  out.dlambda.resize(Eigen::Index(dA.size()));
  const std::complex<double> den = pair.yx;
  for (size_t i = 0; i < dA.size(); ++i) {
    const Eigen::VectorXcd ax = dA[i] * pair.right;
    out.dlambda(Eigen::Index(i)) = (pair.left.transpose() * ax).value() / den;
  }
  return out;
}

ASE_INLINE GainSensitivity eigenvalue_gain_sensitivity(const EigenPair& pair,
                                            const Eigen::MatrixXd& Bv,
                                            const Eigen::MatrixXd& Cv,
                                            const Eigen::MatrixXd& Dv,
                                            const Eigen::MatrixXd& G) {
  const char* where = "ase::flutter::eigenvalue_gain_sensitivity";
  const Eigen::Index n = pair.right.size(), nu = Bv.cols(), ny = Cv.rows();
  validate::shape(where, "Bv", Bv, n, -1);
  validate::shape(where, "Cv", Cv, -1, n);
  validate::shape(where, "Dv", Dv, ny, nu);
  validate::shape(where, "G", G, nu, ny);
  GainSensitivity out;
  out.status = pair.status;
  if (pair.status != Status::ok) return out;
  // ∂Ā/∂G_ij = B̄.col(i) C̄.row(j) of the kernel (closed_loop_gain_derivative)
  const ase::statespace::ClosedLoop<double> cl = ase::statespace::closed_loop(Eigen::MatrixXd::Zero(n, n), Bv, Cv, Dv, G);
  if (!cl.ok()) {
    out.status = Status::ill_posed;
    out.message = cl.message;
    return out;
  }
  using C = std::complex<double>;
  const Eigen::VectorXcd w = cl.Ct.cast<C>() * pair.right;
  const Eigen::VectorXcd u = cl.Bt.transpose().cast<C>() * pair.left;
  out.dlambda = (u * w.transpose()) / pair.yx;
  return out;
}

}  // namespace ase::flutter

namespace ase::flutter {

ASE_INLINE Eigen::VectorXd damping_sensitivity(std::complex<double> lambda,
                                               const Eigen::VectorXcd& dlambda) {
  ASE_THROW_UNLESS(lambda.imag() != 0.0,
                   "ase::flutter::damping_sensitivity: argument 'lambda' must have Im != 0 (γ is "
                   "defined for complex roots only); found "
                       << lambda);
  const double gamma = lambda.real() / lambda.imag();
  return (dlambda.real() - gamma * dlambda.imag()) / lambda.imag();
}

ASE_INLINE Eigen::VectorXd constraint_sensitivity(std::complex<double> lambda,
                                                  const Eigen::VectorXcd& dlambda, double gfact) {
  validate::positive("ase::flutter::constraint_sensitivity", "gfact", gfact);
  return damping_sensitivity(lambda, dlambda) / gfact;
}

}  // namespace ase::flutter
