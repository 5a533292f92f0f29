#pragma once
/// \file sensitivity.hpp
/// \brief Eigenvalue sensitivity (5.18) and flutter-constraint sensitivity (5.2)
/// with respect to structural design variables (given ∂Ā/∂v_i) and to the
/// control gains G_v of the closed loop (4.33).

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/flutter/eigenvectors.hpp"
#include "ase/flutter/roots.hpp"
#include "ase/statespace/closed_loop.hpp"

namespace ase::flutter {

/// \brief ∂λ/∂v_i of Eq. (5.18) for each design variable, and the status of the pair.
struct EigenvalueSensitivity {
  Eigen::VectorXcd dlambda;   ///< DRRV_i + i DIRV_i, one per design variable
  Status status = Status::ok; ///< not_simple (then dlambda is empty), or the pair's status
  std::string message;        ///< why, when status != ok (the pair's message)
};

/// \brief Eq. (5.18): \f$ \partial\lambda/\partial v_i = \bar X^T (\partial \bar A/\partial v_i) X / (\bar X^T X) \f$.
/// \param pair eigenpair from eigenvectors()
/// \param dA one real n x n matrix ∂Ā_v/∂v_i per design variable (e.g. Eq. (4.34))
ASE_INLINE EigenvalueSensitivity eigenvalue_sensitivity(const EigenPair& pair,
                                             const std::vector<Eigen::MatrixXd>& dA);

/// \brief Derivatives of γ = Re λ / Im λ from ∂λ/∂v, the numerator of Eq. (5.2)
/// times 1/Im λ: \f$ \partial\gamma/\partial v = (\mathrm{DRRV} - \gamma\,\mathrm{DIRV}) / \mathrm{Im}\,\lambda \f$.
ASE_INLINE Eigen::VectorXd damping_sensitivity(std::complex<double> lambda,
                                               const Eigen::VectorXcd& dlambda);

/// \brief Flutter-constraint sensitivity, Eq. (5.2): ∂g/∂v_i = ∂γ/∂v_i / GFACT.
ASE_INLINE Eigen::VectorXd constraint_sensitivity(std::complex<double> lambda,
                                                  const Eigen::VectorXcd& dlambda, double gfact);

/// \brief Ā_v = A_v + B_v G_v (I - D_v G_v)^{-1} C_v, Eq. (4.33): the library's
/// closed-loop kernel ase::statespace::closed_loop (statespace/closed_loop.hpp) under its chapter-5 name.
/// \return status ill_posed (every matrix empty, `message` says why) when I - D_v G_v
/// fails the well-posedness test (ase::statespace::closed_loop_rcond_tol); never the open loop.
template <class DA, class DB, class DC, class DD, class DG>
ase::statespace::ClosedLoop<ase::statespace::detail::loop_scalar_t<typename DA::Scalar, typename DG::Scalar>>
closed_loop_matrix(const Eigen::MatrixBase<DA>& Av, const Eigen::MatrixBase<DB>& Bv,
                   const Eigen::MatrixBase<DC>& Cv, const Eigen::MatrixBase<DD>& Dv,
                   const Eigen::MatrixBase<DG>& G) {
  const char* where = "ase::flutter::closed_loop_matrix";
  validate::square(where, "Av", Av);
  const Eigen::Index n = Av.rows(), nu = Bv.cols(), ny = Cv.rows();
  validate::shape(where, "Bv", Bv, n, -1);
  validate::shape(where, "Cv", Cv, -1, n);
  validate::shape(where, "Dv", Dv, ny, nu);
  validate::shape(where, "G", G, nu, ny);
  return ase::statespace::closed_loop(Av, Bv, Cv, Dv, G);
}

/// \brief ∂λ/∂G_ij for every gain of the loop (4.33), an nu x ny complex matrix.
///
/// From (4.33), with H = G (I - D G)^{-1} = (I - G D)^{-1} G,
/// \f$ \partial H/\partial G_{ij} = (I - G D)^{-1} e_i e_j^T (I - D G)^{-1} \f$, so
/// \f$ \partial\bar A/\partial G_{ij} = [B_v (I - G D)^{-1}]_{:,i}\,[(I - D G)^{-1} C_v]_{j,:} \f$
/// and by (5.18)
/// \f$ \partial\lambda/\partial G_{ij} = u_i w_j / (\bar X^T X) \f$ with
/// \f$ u = (I-GD)^{-T} B_v^T \bar X \f$, \f$ w = (I-DG)^{-1} C_v X \f$.
struct GainSensitivity {
  Eigen::MatrixXcd dlambda;   ///< nu x ny: ∂λ/∂G_ij
  Status status = Status::ok; ///< pair status or ill_posed
  std::string message;        ///< why, when ill_posed (the kernel's message)
};

/// \brief Eigenvalue sensitivity to the gains G_v, see GainSensitivity.
/// \param pair eigenpair of Ā_v (from eigenvectors())
/// \param Bv,Cv,Dv gain-open vehicle matrices of (4.29); \param G the gains G_v
/// \return the gradient; status not_simple or ill_posed when undefined
ASE_INLINE GainSensitivity eigenvalue_gain_sensitivity(const EigenPair& pair,
                                            const Eigen::MatrixXd& Bv,
                                            const Eigen::MatrixXd& Cv,
                                            const Eigen::MatrixXd& Dv,
                                            const Eigen::MatrixXd& G);

}  // namespace ase::flutter

#if !ASE_COMPILED
#include "ase/flutter/sensitivity-inl.hpp"
#endif
