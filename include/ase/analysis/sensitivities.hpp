#pragma once
/// \file sensitivities.hpp
/// \brief Design sensitivities of the problem's loops: ∂A/∂v of the open or closed loop
/// (4.36), (4.34) and the analytic dV_f/dv of a flutter onset (5.18).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/analysis/vehicle.hpp"
#include "ase/flutter/eigenvectors.hpp"
#include "ase/flutter/sensitivity.hpp"

namespace ase::analysis {

namespace detail {

/// The system matrix of a loop at V on structure g: the plant's A (4.5) (open) or the
/// closed loop (4.33) of the vehicle (empty when ill posed).
ASE_INLINE Eigen::MatrixXd loop_matrix(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                            const rfa::FitResult<double>& fit, double V, bool closed);

}  // namespace detail

/// \brief ∂A/∂v of the open-loop plant matrix (4.36) or of the closed loop (through the
/// vehicle and the kernel's derivative (4.34)) for a structural design variable, at V.
ASE_INLINE Eigen::MatrixXd loop_matrix_derivative(const Problem& p, const rfa::FitResult<double>& fit, double V, bool closed,
                                       const DesignVariable& d);

/// \brief Analytic dV_f/dv of a flutter onset: on the branch, Re λ(V_f(v), v) = 0, so
/// dV_f/dv = -Re(∂λ/∂v) / Re(∂λ/∂V), both by Eq. (5.18) on the root λ ≈ iω_f of the loop
/// matrix at V_f, with ∂A/∂v analytic (loop_matrix_derivative, (4.36)/(4.34)) and ∂A/∂V by
/// a central difference of the system matrix (step 1e-6 V_f). Empty when the root is not
/// simple or the loop is ill posed. The fit is held fixed (as in the central differences).
ASE_INLINE std::optional<double> flutter_speed_derivative(const Problem& p, const rfa::FitResult<double>& fit,
                                               const flutter::Crossing& c, bool closed, const DesignVariable& d);

}  // namespace ase::analysis

#if !ASE_COMPILED
#include "ase/analysis/sensitivities-inl.hpp"
#endif
