#include "support/rfa_fit.hpp"

namespace ase_test {

ase::rfa::FitResult<double> fit_minimum_state(const ase::AeroTable& table, Eigen::Index lag_count,
                                              ase::rfa::FitOptions o, ase::rfa::MinimumStateOptions ms) {
  return ase::rfa::fit_minimum_state(table, lag_count, std::move(o), std::move(ms));
}

ase::rfa::FitResult<double> fit_minimum_state(const ase::AeroTable& table, const Eigen::VectorXd& roots,
                                              ase::rfa::FitOptions o, ase::rfa::MinimumStateOptions ms) {
  return ase::rfa::fit_minimum_state(table, roots, std::move(o), std::move(ms));
}

}  // namespace ase_test
