#pragma once
/// \file design_variable.hpp
/// \brief A structural design variable with its coefficient matrices, the linear design
/// model of chapter 2 in the generalized coordinates: one type for the model-file reader
/// and the analysis pipeline (analysis::Problem::design_variables, what io::read_model returns).

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

namespace ase::modal {

/// \brief A structural design variable v: K_hh(v) = K_hh + (v - v0) dK, likewise M_hh
/// (dM) and B_hh (dB).
struct DesignVariable {
  std::string name;
  double value = 0.0;  ///< nominal v0
  double step = 0.0;   ///< central-difference step for sensitivity checks (0: 1e-3 max(1, |v0|))
  Eigen::MatrixXd dK, dM, dB;  ///< nh x nh (empty = zero)
  /// The central-difference step used.
  double difference_step() const { return step > 0 ? step : 1e-3 * std::max(1.0, std::abs(value)); }
};

}  // namespace ase::modal
