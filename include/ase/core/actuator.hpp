#pragma once
/// \file actuator.hpp
/// \brief ase::Actuator: the third-order actuator of Eq. (4.10),
/// \f$\delta/u = a_3 / (s^3 + a_1 s^2 + a_2 s + a_3)\f$.
///
/// One type for one concept (issue 15 item 5): the augmented plant (statespace,
/// Eqs. (4.11)-(4.15)) and the physical weights of the control columns (rfa,
/// Eq. (3.34)) both take it, so it lives in core (no module includes a later one,
/// ctest `layering`). The coefficient order is the manual's Eq. (4.10): `a1` is the
/// coefficient of s², `a2` of s, `a3` the constant term.

#include <cmath>
#include <complex>
#include <string>
#include <utility>

#include "ase/core/error.hpp"
#include "ase/core/types.hpp"
#include "ase/core/validate.hpp"

namespace ase {

/// \brief Third-order actuator δ/u = a3 / (s³ + a1 s² + a2 s + a3), Eq. (4.10).
struct Actuator {
  double a1 = 0.0;   ///< coefficient of s²
  double a2 = 0.0;   ///< coefficient of s
  double a3 = 0.0;   ///< constant term (> 0: unit DC gain)
  std::string name;  ///< input name of the augmented plant (connect by name)

  /// \brief From a real pole p and a second-order pair (omega, zeta):
  /// \f$T(s) = p\,\omega^2 / ((s + p)(s^2 + 2\zeta\omega s + \omega^2))\f$.
  static Actuator from_poles(double p, double omega, double zeta, std::string name = {}) {
    const char* where = "ase::Actuator::from_poles";
    validate::positive(where, "p", p);
    validate::positive(where, "omega", omega);
    validate::positive(where, "zeta", zeta);
    Actuator a;
    a.a1 = p + 2 * zeta * omega;
    a.a2 = 2 * zeta * omega * p + omega * omega;
    a.a3 = p * omega * omega;
    a.name = std::move(name);
    return a;
  }

  /// \brief Throws ase::invalid_input unless a1, a2 are finite and a3 is positive and
  /// finite (unit DC gain of Eq. (4.10)); `index` names the actuator in a list.
  void validate(const char* where, Eigen::Index index) const {
    validate::finite_scalar(where, "actuators.a1", a1);
    validate::finite_scalar(where, "actuators.a2", a2);
    ASE_THROW_UNLESS(std::isfinite(a3) && a3 > 0,
                     where << ": argument 'actuators[" << index << "].a3' (" << name
                           << ") must be positive (unit DC gain of Eq. 4.10); found " << a3);
  }

  /// \brief The transfer function (4.10) at a complex s.
  std::complex<double> operator()(std::complex<double> s) const {
    return a3 / (s * s * s + a1 * s * s + a2 * s + a3);
  }
};

}  // namespace ase
