#pragma once
/// \file request.hpp
/// \brief Which stability margins an analysis is asked for: one type, one name, for the
/// model-file reader and the analysis pipeline (analysis::Problem::margins, what
/// io::read_model returns); Python's `ase.MarginRequest`.

#include <Eigen/Core>

namespace ase::margins {

/// \brief A margin request at one velocity: SISO, the loop opened at gain (i, j)
/// (6.1)-(6.31), or MIMO, the singular-value margins of all loops at once (6.36)-(6.37)
/// at the plant input and output.
struct Request {
  Eigen::Index i = 0, j = 0;  ///< gain row (actuator input) and column (vehicle output); SISO only
  double velocity = 0.0;      ///< flight velocity
  bool mimo = false;          ///< model file "type": "mimo" (default "siso")
};

}  // namespace ase::margins
