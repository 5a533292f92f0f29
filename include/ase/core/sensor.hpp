#pragma once
/// \file sensor.hpp
/// \brief A perfect sensor of the aeroelastic plant, Eqs. (4.6)-(4.8): what it measures
/// and its modal row. In core because the plant (statespace) and the model reader (io)
/// share it.

#include <string>

#include <Eigen/Core>

namespace ase {

/// \brief What a sensor measures, Eqs. (4.6)-(4.8).
enum class SensorKind {
  displacement = 0,  ///< y = φ_y ξ, Eq. (4.6)
  velocity = 1,      ///< y = φ_y ξ̇, Eq. (4.7)
  acceleration = 2   ///< y = φ_y ξ̈, Eq. (4.8) (feed-through from δ, δ̇, δ̈ and the gust)
};

/// \brief Lowercase name of a sensor kind.
inline const char* to_string(SensorKind k) noexcept {
  switch (k) {
    case SensorKind::displacement: return "displacement";
    case SensorKind::velocity: return "velocity";
    case SensorKind::acceleration: return "acceleration";
  }
  return "unknown";
}

/// \brief A perfect sensor: a linear combination φ_y of the modal coordinates
/// (the modal displacement or rotation at the sensor location), Eqs. (4.6)-(4.8).
struct Sensor {
  SensorKind kind = SensorKind::displacement;  ///< measured quantity
  Eigen::RowVectorXd phi_y;                    ///< 1 x n_h modal row vector
  std::string name;                            ///< output name (connect by name)
};

}  // namespace ase
