#pragma once
/// \file generalized.hpp
/// \brief ase::modal::GeneralizedMatrices: the h-set structural matrices of
/// Eqs. (2.23)-(2.29) and (2.33)-(2.36) that chapter 4 builds the plant from.

#include <Eigen/Core>

#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"

namespace ase::modal {

/// \brief h-set generalized matrices of one design.
/// \tparam Scalar double or ase::dual
/// \tparam NH number of modes (or Dynamic)
/// \tparam NC number of control surfaces (or Dynamic)
template <class Scalar, int NH = Eigen::Dynamic, int NC = Eigen::Dynamic>
struct GeneralizedMatrices {
  using Square = Eigen::Matrix<Scalar, NH, NH>;
  using Coupling = Eigen::Matrix<Scalar, NH, NC>;
  using LoadModal = Eigen::Matrix<Scalar, Eigen::Dynamic, NH>;
  using LoadControl = Eigen::Matrix<Scalar, Eigen::Dynamic, NC>;

  Square Khh;       ///< generalized stiffness (2.24)
  Square Mhh;       ///< generalized mass (2.25)
  Square Bhh;       ///< generalized damping (2.26)
  Coupling Mhc;     ///< mode/control-surface mass coupling (2.29)
  LoadModal MLh;    ///< section-load inertia on modes (2.36), nL x nh (may be empty)
  LoadControl MLc;  ///< section-load inertia on control modes (2.35), nL x nc (may be empty)
  Square psi;       ///< modal transformation ψ of (2.16)-(2.21) (identity if not used)
  Eigen::Matrix<Scalar, NH, 1> omega2;  ///< modified eigenvalues Ω̃ (2.17)

  Eigen::Index nh() const noexcept { return Khh.rows(); }
  Eigen::Index nc() const noexcept { return Mhc.cols(); }
  Eigen::Index nl() const noexcept { return MLh.rows(); }

  /// \brief The same matrices in another scalar type (e.g. double -> dual).
  template <class NewScalar>
  GeneralizedMatrices<NewScalar, NH, NC> cast() const {
    GeneralizedMatrices<NewScalar, NH, NC> out;
    auto cv = [](const auto& m) { return matrix_cast<NewScalar>(m); };
    out.Khh = cv(Khh); out.Mhh = cv(Mhh); out.Bhh = cv(Bhh); out.Mhc = cv(Mhc);
    out.MLh = cv(MLh); out.MLc = cv(MLc); out.psi = cv(psi); out.omega2 = cv(omega2);
    return out;
  }
};

}  // namespace ase::modal
