#pragma once
// The minimum-state fit as a fixture of the modules that only need a fitted
// approximation as input (margins, statespace, flutter, gust): compiled once, in
// tests/support/rfa_fit.cpp, also when the suite is built header-only
// (ASE_BUILD_COMPILED=OFF). The fit itself is tested in tests/rfa, which calls ase::rfa directly.
#include <Eigen/Core>

#include "ase/rfa/fitter.hpp"

namespace ase_test {

/// ase::rfa::fit_minimum_state(table, lag_count, o, ms), compiled in rfa_fit.cpp.
ase::rfa::FitResult<double> fit_minimum_state(const ase::AeroTable& table, Eigen::Index lag_count,
                                              ase::rfa::FitOptions o = {}, ase::rfa::MinimumStateOptions ms = {});
/// ase::rfa::fit_minimum_state(table, roots, o, ms), compiled in rfa_fit.cpp.
ase::rfa::FitResult<double> fit_minimum_state(const ase::AeroTable& table, const Eigen::VectorXd& roots,
                                              ase::rfa::FitOptions o = {}, ase::rfa::MinimumStateOptions ms = {});

}  // namespace ase_test
