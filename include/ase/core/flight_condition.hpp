#pragma once
/// \file flight_condition.hpp
/// \brief ase::FlightCondition: velocity, density and reference semichord at
/// which the plant (4.5) is built; q = ρ V² / 2.

#include "ase/core/validate.hpp"

namespace ase {

/// \brief A flight condition. Units are the user's, consistent with the
/// structural matrices (e.g. in, s, lbf·s²/in⁴ for density).
struct FlightCondition {
  double velocity = 0.0;   ///< true air speed V > 0
  double density = 0.0;    ///< air density ρ > 0
  double semichord = 1.0;  ///< reference semichord b > 0 (k = ω b / V)
  double mach = 0.0;       ///< Mach number (selects the aerodynamic data set; informative here)

  /// Dynamic pressure q = ρ V² / 2.
  double dynamic_pressure() const noexcept { return 0.5 * density * velocity * velocity; }

  /// \brief Throws ase::invalid_input unless V, ρ, b are positive and finite.
  void validate(const char* where = "ase::FlightCondition") const {
    ase::validate::positive(where, "velocity", velocity);
    ase::validate::positive(where, "density", density);
    ase::validate::positive(where, "semichord", semichord);
    ase::validate::nonnegative(where, "mach", mach);
  }
};

}  // namespace ase
