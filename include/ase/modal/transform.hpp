#pragma once
/// \file transform.hpp
/// \brief Update of aerodynamic data from the baseline modes to the modes of a
/// design: tabulated Q(ik) by Eq. (2.42) and the rational-approximation
/// coefficients by Eq. (4.2) (with the gust and load terms of the text after (7.2)).
///
/// With ψ (n_i x n_i) and the merged partition [h c G | h L]:
///   Q_hh = ψᵀ Q_ii ψ, Q_hc = ψᵀ Q_ic, Q_hG = ψᵀ Q_iG, Q_Lh = Q_Li ψ, Q_Lc, Q_LG unchanged;
///   A_n = blockdiag(ψᵀ, I_L) A_n blockdiag(ψ, I_c, I_G), D_h = ψᵀ D_i, E_h = E_i ψ,
///   D_L, E_c, E_G, R unchanged.

#include <complex>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/core/approximation.hpp"

namespace ase::modal {

/// \brief Eq. (2.42): the tabulated AFC matrices in the modes φ_ai ψ.
/// \param table baseline-mode data (validated); \param psi real n_h x n_h
template <class Derived>
AeroTable transform(const AeroTable& table, const Eigen::MatrixBase<Derived>& psi) {
  static_assert(!is_dual_v<typename Derived::Scalar>,
                "ase::modal::transform(AeroTable, psi): AeroTable is complex double; pass value_of(psi)");
  const char* w = "ase::modal::transform(AeroTable)";
  table.validate(w);
  validate::shape(w, "psi", psi, table.nh, table.nh);
  validate::finite(w, "psi", psi);
  using cd = std::complex<double>;
  const Eigen::MatrixXcd P = psi.derived().template cast<double>().template cast<cd>();
  const Eigen::Index nh = table.nh, nl = table.nl, nr = table.cols() - nh;
  AeroTable out = table;
  for (size_t l = 0; l < table.Q.size(); ++l) {
    const Eigen::MatrixXcd& Q = table.Q[l];
    Eigen::MatrixXcd R(Q.rows(), Q.cols());
    R.topLeftCorner(nh, nh) = P.transpose() * Q.topLeftCorner(nh, nh) * P;
    R.topRightCorner(nh, nr) = P.transpose() * Q.topRightCorner(nh, nr);
    R.bottomLeftCorner(nl, nh) = Q.bottomLeftCorner(nl, nh) * P;
    R.bottomRightCorner(nl, nr) = Q.bottomRightCorner(nl, nr);
    out.Q[l] = R;
  }
  return out;
}

/// \brief Eq. (4.2): the rational-approximation coefficients in the modes φ_ai ψ.
/// \tparam S scalar of the approximation (double or ase::dual); ψ's entries are converted to S
template <class S, class Derived>
rfa::Approximation<S> transform(const rfa::Approximation<S>& a, const Eigen::MatrixBase<Derived>& psi) {
  const char* w = "ase::modal::transform(Approximation)";
  const Eigen::Index nh = a.nh, nl = a.nl, nr = a.nc + a.ng, na = a.aero_states();
  ASE_THROW_UNLESS(nh >= 0 && nl >= 0 && nr >= 0,
                   w << ": argument 'approximation' must have non-negative partition sizes");
  validate::shape(w, "psi", psi, nh, nh);
  validate::finite(w, "psi", psi);
  for (int n = 0; n < 3; ++n) validate::shape(w, "approximation.A" + std::to_string(n), a.A(n), nh + nl, nh + nr);
  validate::shape(w, "approximation.D", a.D, nh + nl, na);
  validate::shape(w, "approximation.E", a.E, na, nh + nr);
  using Mat = typename rfa::Approximation<S>::Mat;
  Mat P(nh, nh);
  for (Eigen::Index j = 0; j < nh; ++j)
    for (Eigen::Index i = 0; i < nh; ++i) {
      if constexpr (std::is_same_v<typename Derived::Scalar, S>) P(i, j) = psi(i, j);
      else P(i, j) = S(psi(i, j));
    }
  auto term = [&](const Mat& A) {
    Mat R(A.rows(), A.cols());
    R.topLeftCorner(nh, nh) = P.transpose() * A.topLeftCorner(nh, nh) * P;
    R.topRightCorner(nh, nr) = P.transpose() * A.topRightCorner(nh, nr);
    R.bottomLeftCorner(nl, nh) = A.bottomLeftCorner(nl, nh) * P;
    R.bottomRightCorner(nl, nr) = A.bottomRightCorner(nl, nr);
    return R;
  };
  rfa::Approximation<S> out = a;
  out.A0 = term(a.A0);
  out.A1 = term(a.A1);
  out.A2 = term(a.A2);
  out.D.topRows(nh) = P.transpose() * a.D.topRows(nh);
  out.E.leftCols(nh) = a.E.leftCols(nh) * P;
  return out;
}

}  // namespace ase::modal
