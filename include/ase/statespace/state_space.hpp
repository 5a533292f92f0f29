#pragma once
/// \file state_space.hpp
/// \brief ase::statespace::StateSpace<Scalar, NX, NU, NY>: x' = A x + B u, y = C x + D u.
///
/// The plain data type every stage of chapters 4-7 exchanges. Operations
/// (append, series, parallel, frequency response, poles, DC gain, connections)
/// live in the statespace/ headers next to this one.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/scalar.hpp"

namespace ase::statespace {

/// \brief Continuous-time linear system in state-space form.
/// \tparam Scalar double, ase::dual (or complex where analytic)
/// \tparam NX states, NU inputs, NY outputs (fixed or Eigen::Dynamic)
template <class Scalar, int NX = Eigen::Dynamic, int NU = Eigen::Dynamic,
          int NY = Eigen::Dynamic>
struct StateSpace {
  using scalar_type = Scalar;
  static constexpr int states_at_compile_time = NX;
  static constexpr int inputs_at_compile_time = NU;
  static constexpr int outputs_at_compile_time = NY;

  Eigen::Matrix<Scalar, NX, NX> A;  ///< system matrix
  Eigen::Matrix<Scalar, NX, NU> B;  ///< input matrix
  Eigen::Matrix<Scalar, NY, NX> C;  ///< output matrix
  Eigen::Matrix<Scalar, NY, NU> D;  ///< feed-through matrix
  std::vector<std::string> state_names;   ///< optional, one per state
  std::vector<std::string> input_names;   ///< optional, one per input
  std::vector<std::string> output_names;  ///< optional, one per output

  Eigen::Index states() const noexcept { return A.rows(); }
  Eigen::Index inputs() const noexcept { return B.cols(); }
  Eigen::Index outputs() const noexcept { return C.rows(); }
};

}  // namespace ase::statespace
