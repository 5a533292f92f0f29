#pragma once
/// \file modes.hpp
/// \brief Normal modes of the modified structure in the baseline basis: ψ and Ω̃ of
/// Eqs. (2.17)-(2.19), the baseline ψ_b = M_b^{-1/2} (2.21), and the eigenvalue
/// sensitivities (2.20).
///
/// ψ solves K_ii ψ = M_ii ψ Ω̃ with ψᵀ M_ii ψ = I (so ψᵀ K_ii ψ = Ω̃). Eigenvalues are in
/// ascending order; each eigenvector's entry of largest magnitude (lowest index on a
/// tie) is positive. Rigid-body modes (Ω̃ = 0) are allowed. Under ase::dual the
/// eigenpairs are computed in double and their derivatives come from one Newton
/// (implicit-function) step in dual arithmetic, which is exact to first order for
/// simple eigenvalues; repeated eigenvalues are reported as Status::not_simple.

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/design_model.hpp"

namespace ase::modal {

/// \brief Options of modified_modes.
struct ModesOptions {
  /// Two eigenvalues are "repeated" when |Ω_j - Ω_l| <= repeated_tol * max(|Ω|, scale of M⁻¹K).
  double repeated_tol = 1e-8;
};

/// \brief Modes of the modified structure, Eqs. (2.17)-(2.19).
/// \tparam Scalar double or ase::dual
/// \tparam N number of modes (or Dynamic)
template <class Scalar, int N = Eigen::Dynamic>
struct Modes {
  Eigen::Matrix<Scalar, N, N> psi;     ///< ψ, columns = modes, ψᵀ M ψ = I
  Eigen::Matrix<Scalar, N, 1> omega2;  ///< Ω̃ ascending
  std::vector<bool> simple;            ///< per mode: eigenvalue is simple (derivatives defined)
  Status status = Status::ok;          ///< ok, or not_simple if any eigenvalue is repeated
  std::string message;                 ///< details when status != ok
};

namespace detail {

/// Deterministic sign: largest-magnitude entry positive (first index on a near-tie).
template <class M>
void fix_signs(M& V) {
  for (Eigen::Index j = 0; j < V.cols(); ++j) {
    double amax = 0;
    for (Eigen::Index i = 0; i < V.rows(); ++i) amax = std::max(amax, std::abs(double(value_of(V(i, j)))));
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      const double x = double(value_of(V(i, j)));
      if (std::abs(x) >= amax * (1.0 - 1e-9)) {
        if (x < 0) V.col(j) = (-V.col(j)).eval();
        break;
      }
    }
  }
}

}  // namespace detail

/// \brief Solve (2.17) for ψ, Ω̃ normalized by (2.18).
/// \param K symmetric PSD stiffness K_ii (n x n); \param M symmetric PD mass M_ii
/// \throws ase::invalid_input if the shapes differ, entries are not finite, M is not SPD or K not symmetric.
template <class DK, class DM>
Modes<typename DK::Scalar, DK::RowsAtCompileTime> modified_modes(const Eigen::MatrixBase<DK>& K,
                                                                 const Eigen::MatrixBase<DM>& M,
                                                                 const ModesOptions& opt = {}) {
  using S = typename DK::Scalar;
  constexpr int N = DK::RowsAtCompileTime;
  static_assert(std::is_same_v<S, typename DM::Scalar>, "modified_modes: K and M need the same scalar type");
  using Sq = Eigen::Matrix<S, N, N>;
  using Vec = Eigen::Matrix<S, N, 1>;
  using SqD = Eigen::Matrix<double, N, N>;
  const char* w = "ase::modal::modified_modes";
  const Eigen::Index n = K.rows();
  validate::square(w, "K", K);
  validate::shape(w, "M", M, n, n);
  validate::finite(w, "K", K);
  validate::symmetric(w, "K", K);
  validate::spd(w, "M", M);

  Modes<S, N> out;
  out.simple.assign(size_t(n), true);
  if (n == 0) {
    out.psi = Sq(0, 0);
    out.omega2 = Vec(0);
    return out;
  }
  const SqD Kv = value_of(K.derived()), Mv = value_of(M.derived());
  Eigen::GeneralizedSelfAdjointEigenSolver<SqD> es(Kv, Mv, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  ASE_ASSERT(es.info() == Eigen::Success);
  SqD V = es.eigenvectors();   // Vᵀ M V = I, ascending eigenvalues
  Eigen::Matrix<double, N, 1> lam = es.eigenvalues();
  detail::fix_signs(V);

  // Repeated eigenvalues (relative to the spectrum's scale)
  const double scale = std::max(lam.cwiseAbs().maxCoeff(), 1e-300);
  for (Eigen::Index j = 0; j + 1 < n; ++j)
    if (std::abs(lam(j + 1) - lam(j)) <= opt.repeated_tol * scale) {
      out.simple[size_t(j)] = false;
      out.simple[size_t(j + 1)] = false;
    }
  int nrep = 0;
  for (bool s : out.simple) nrep += s ? 0 : 1;
  if (nrep > 0) {
    out.status = Status::not_simple;
    out.message = std::to_string(nrep) + " eigenvalues belong to repeated clusters (relative gap <= " +
                  std::to_string(opt.repeated_tol) + "); their eigenvectors are not unique and "
                  "eigenvalue/eigenvector derivatives are undefined";
  }

  if constexpr (!is_dual_v<S>) {
    out.psi = V;
    out.omega2 = lam;
  } else {
    // One Newton step in dual arithmetic about the double solution (ψ0, Ω0):
    // ψ = ψ0 (I + C), Ω = Ω0 + ΔΩ with R = ψ0ᵀ K ψ0 - (ψ0ᵀ M ψ0) Ω0,
    // ΔΩ_j = R_jj, C_lj = R_lj / (Ω0_j - Ω0_l) (l ≠ j), C_jj = -(ψ0ᵀ M ψ0 - I)_jj / 2.
    Sq P(n, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) P(i, j) = S(V(i, j));
    const Sq Kh = (P.transpose() * K.derived() * P).eval();
    const Sq Mh = (P.transpose() * M.derived() * P).eval();
    Sq R = Kh;
    for (Eigen::Index j = 0; j < n; ++j) R.col(j) -= Mh.col(j) * lam(j);
    Sq C = Sq::Zero(n, n);
    Vec om(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      om(j) = lam(j) + R(j, j);
      C(j, j) = -0.5 * (Mh(j, j) - 1.0);
      for (Eigen::Index l = 0; l < n; ++l) {
        if (l == j) continue;
        const double gap = lam(j) - lam(l);
        if (std::abs(gap) <= opt.repeated_tol * scale) continue;  // not_simple: left undetermined (0)
        C(l, j) = R(l, j) / gap;
      }
    }
    out.psi = (P * (Sq::Identity(n, n) + C)).eval();
    out.omega2 = om;
  }
  return out;
}

/// \brief Modes of a design model at design v: (2.17) with K_ii(v), M_ii(v).
template <class S, int NI, int NC>
Modes<S, NI> modified_modes(const DesignModel<S, NI, NC>& model,
                            const typename DesignModel<S, NI, NC>::DesignVector& v,
                            const ModesOptions& opt = {}) {
  const Eigen::Matrix<S, NI, NI> K = model.Kii(v), M = model.Mii(v);
  return modified_modes(K, M, opt);
}

/// \brief Baseline ψ_b = M_b^{-1/2}, Eq. (2.21) (symmetric inverse square root; for the
/// diagonal baseline M_b it is diag(1/√m_jj), keeping the baseline mode order and signs).
template <class Derived>
Eigen::Matrix<typename Derived::Scalar, Derived::RowsAtCompileTime, Derived::RowsAtCompileTime>
baseline_psi(const Eigen::MatrixBase<Derived>& Mb) {
  using S = typename Derived::Scalar;
  constexpr int N = Derived::RowsAtCompileTime;
  using Sq = Eigen::Matrix<S, N, N>;
  const char* w = "ase::modal::baseline_psi";
  validate::spd(w, "Mb", Mb);
  const Eigen::Index n = Mb.rows();
  using std::sqrt;
  if (value_of(Mb.derived()).isDiagonal(0.0)) {
    Sq P = Sq::Zero(n, n);
    for (Eigen::Index j = 0; j < n; ++j) P(j, j) = S(1.0) / sqrt(S(Mb(j, j)));
    return P;
  }
  // General SPD: M^{-1/2} = V diag(1/√λ) Vᵀ (double values; derivatives need a diagonal M_b)
  ASE_THROW_UNLESS(!is_dual_v<S>, w << ": argument 'Mb' must be diagonal under ase::dual; found a full matrix");
  const Eigen::Matrix<double, N, N> Mv = value_of(Mb.derived());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(Mv);
  const Eigen::Matrix<double, N, N> R =
      es.eigenvectors() * es.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  Sq P(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) P(i, j) = S(R(i, j));
  return P;
}

/// \brief Eigenvalue sensitivities of (2.20).
template <class Scalar, int N = Eigen::Dynamic>
struct EigenvalueSensitivity {
  Eigen::Matrix<Scalar, N, Eigen::Dynamic> d_omega2;  ///< (j, i) = ∂Ω̃_j / ∂v_i (0 where not simple)
  std::vector<bool> simple;                           ///< per mode
  Status status = Status::ok;                         ///< not_simple if any mode is repeated
  std::string message;                                ///< details
};

/// \brief ∂Ω̃_j/∂v_i = ψ_jᵀ (DGKV_i - Ω̃_j DGMV_i) ψ_j, Eq. (2.20), at the modes of a design.
template <class S, int NI, int NC>
EigenvalueSensitivity<S, NI> eigenvalue_sensitivities(const DesignModel<S, NI, NC>& model,
                                                      const Modes<S, NI>& modes) {
  const char* w = "ase::modal::eigenvalue_sensitivities";
  const Eigen::Index n = model.ni(), d = model.ndv();
  validate::shape(w, "modes.psi", modes.psi, n, n);
  validate::size(w, "modes.omega2", modes.omega2.size(), n);
  EigenvalueSensitivity<S, NI> out;
  out.d_omega2 = Eigen::Matrix<S, NI, Eigen::Dynamic>::Zero(n, d);
  out.simple = modes.simple;
  if (out.simple.size() != size_t(n)) out.simple.assign(size_t(n), true);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!out.simple[size_t(j)]) continue;
    for (Eigen::Index i = 0; i < d; ++i) {
      const Eigen::Matrix<S, NI, 1> pj = modes.psi.col(j);
      const Eigen::Matrix<S, NI, 1> t =
          (model.DGKV[size_t(i)] * pj - modes.omega2(j) * (model.DGMV[size_t(i)] * pj)).eval();
      out.d_omega2(j, i) = pj.dot(t);
    }
  }
  if (std::find(out.simple.begin(), out.simple.end(), false) != out.simple.end()) {
    out.status = Status::not_simple;
    out.message = "repeated eigenvalues: Eq. (2.20) is undefined for the flagged modes (entries left 0)";
  }
  return out;
}

}  // namespace ase::modal
