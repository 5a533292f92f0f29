#pragma once
/// \file hset.hpp
/// \brief h-set generalized matrices of a design (Eqs. (2.22)-(2.29), (2.33)-(2.36)),
/// generalized prescribed forces (2.27), prescribed section loads (2.32), and the fixed-ψ sensitivities
/// (2.30), (2.31), (2.37).

#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/design_model.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/modal/modes.hpp"

namespace ase::modal {

/// \brief h-set matrices at design v with modes ψ, Ω̃ of that design:
/// K_hh = ψᵀ(K_ii + K²)ψ (2.24), M_hh = ψᵀ(M_ii + M²)ψ (2.25),
/// B_hh = [g(ω_h)][ω_h] + ψᵀB²ψ + (g/ω3)Ω̃ (2.26), M_hc = ψᵀ(M_ic + M²_ic) (2.29),
/// M_Lh = M_Li ψ (2.36), M_Lc (2.35).
///
/// ψ may be any non-singular matrix (e.g. the ψ of a previous design for the
/// fixed-basis sensitivity analysis); Ω̃ enters only the damping terms.
template <class S, int NI, int NC>
GeneralizedMatrices<S, NI, NC> generalized_matrices(const DesignModel<S, NI, NC>& model,
                                                    const typename DesignModel<S, NI, NC>::DesignVector& v,
                                                    const Modes<S, NI>& modes) {
  const char* w = "ase::modal::generalized_matrices";
  const Eigen::Index n = model.ni();
  validate::shape(w, "modes.psi", modes.psi, n, n);
  validate::size(w, "modes.omega2", modes.omega2.size(), n);
  validate::finite(w, "modes.psi", modes.psi);
  using Sq = Eigen::Matrix<S, NI, NI>;
  const Sq& P = modes.psi;
  GeneralizedMatrices<S, NI, NC> g;
  g.Khh = (P.transpose() * (model.Kii(v) + model.K2) * P).eval();
  g.Mhh = (P.transpose() * (model.Mii(v) + model.M2) * P).eval();
  g.Bhh = (model.damping.modal_terms(modes.omega2) + P.transpose() * model.B2 * P).eval();
  g.Mhc = (P.transpose() * (model.Mic(v) + model.M2ic)).eval();
  g.MLh = (model.MLi(v) * P).eval();
  g.MLc = model.MLc(v);
  g.psi = P;
  g.omega2 = modes.omega2;
  return g;
}

/// \brief Modes (2.17)-(2.19) and h-set matrices at design v in one call.
/// The modes' status (not_simple for repeated eigenvalues) is returned through `status`.
template <class S, int NI, int NC>
GeneralizedMatrices<S, NI, NC> generalized_matrices(const DesignModel<S, NI, NC>& model,
                                                    const typename DesignModel<S, NI, NC>::DesignVector& v,
                                                    Status* status = nullptr) {
  const Modes<S, NI> modes = modified_modes(model, v);
  if (status) *status = modes.status;
  return generalized_matrices(model, v, modes);
}

/// \brief Derivatives of the h-set matrices with ψ held fixed, one entry per design variable:
/// ∂K_hh/∂v_i = ψᵀ DGKV_i ψ (2.30), ∂[M_hh M_hc]/∂v_i = ψᵀ[DGMV_i ψ, DGMVC_i] (2.31),
/// ∂[M_Lh M_Lc]/∂v_i = [DGMVLI_i ψ, DGMVLC_i] (2.37).
template <class S, int NI, int NC>
struct HsetSensitivity {
  std::vector<Eigen::Matrix<S, NI, NI>> dKhh, dMhh;            ///< (2.30), (2.31)
  std::vector<Eigen::Matrix<S, NI, NC>> dMhc;                  ///< (2.31)
  std::vector<Eigen::Matrix<S, Eigen::Dynamic, NI>> dMLh;      ///< (2.37)
  std::vector<Eigen::Matrix<S, Eigen::Dynamic, NC>> dMLc;      ///< (2.37)
};

/// \brief The fixed-ψ sensitivities (2.30), (2.31), (2.37).
template <class S, int NI, int NC, class DP>
HsetSensitivity<S, NI, NC> hset_sensitivities(const DesignModel<S, NI, NC>& model,
                                              const Eigen::MatrixBase<DP>& psi) {
  const char* w = "ase::modal::hset_sensitivities";
  const Eigen::Index n = model.ni(), c = model.nc(), l = model.nl(), d = model.ndv();
  validate::shape(w, "psi", psi, n, n);
  validate::finite(w, "psi", psi);
  const Eigen::Matrix<S, NI, NI> P = psi;
  HsetSensitivity<S, NI, NC> out;
  for (Eigen::Index i = 0; i < d; ++i) {
    out.dKhh.push_back((P.transpose() * model.DGKV[size_t(i)] * P).eval());
    out.dMhh.push_back((P.transpose() * model.DGMV[size_t(i)] * P).eval());
    out.dMhc.push_back(model.DGMVC.empty() ? Eigen::Matrix<S, NI, NC>::Zero(n, c)
                                           : (P.transpose() * model.DGMVC[size_t(i)]).eval());
    out.dMLh.push_back(model.DGMVLI.empty() ? Eigen::Matrix<S, Eigen::Dynamic, NI>::Zero(l, n)
                                            : (model.DGMVLI[size_t(i)] * P).eval());
    out.dMLc.push_back(model.DGMVLC.empty() ? Eigen::Matrix<S, Eigen::Dynamic, NC>::Zero(l, c)
                                            : model.DGMVLC[size_t(i)]);
  }
  return out;
}

/// \brief Generalized prescribed forces P_h^p = ψᵀ (φ_giᵀ F), Eq. (2.27), from the i-set
/// generalized forces f_i = φ_giᵀ F (n_i x n_t, one column per time or frequency point).
template <class DP, class DF>
Eigen::Matrix<typename DP::Scalar, DP::ColsAtCompileTime, DF::ColsAtCompileTime> prescribed_forces(
    const Eigen::MatrixBase<DP>& psi, const Eigen::MatrixBase<DF>& f_i) {
  const char* w = "ase::modal::prescribed_forces";
  validate::square(w, "psi", psi);
  validate::shape(w, "f_i", f_i, psi.rows(), -1);
  validate::finite(w, "f_i", f_i);
  return (psi.transpose() * f_i).eval();
}

/// \brief Generalized prescribed forces P_h^p = φ_ghᵀ F = ψᵀ φ_giᵀ F, Eq. (2.27), from g-set loads F
/// (n_g x n_t). The prescribed section loads (2.32) are prescribed_section_loads().
ASE_INLINE Eigen::MatrixXd prescribed_forces(const Eigen::MatrixXd& psi, const Eigen::MatrixXd& phi_gi,
                                             const Eigen::MatrixXd& F);

/// \brief Prescribed section loads P_L^p = φ_gLᵀ F, Eq. (2.32), from g-set loads F (n_g x n_t):
/// the load rows' share of the prescribed forces, with the load modes φ_gL (n_g x n_L) of
/// GsetData; no ψ enters (the loads are not in modal coordinates).
ASE_INLINE Eigen::MatrixXd prescribed_section_loads(const Eigen::MatrixXd& phi_gL, const Eigen::MatrixXd& F);

}  // namespace ase::modal

#if !ASE_COMPILED
#include "ase/modal/hset-inl.hpp"
#endif
