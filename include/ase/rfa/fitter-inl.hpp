#pragma once
/// \file fitter-inl.hpp
/// \brief Definitions of <ase/rfa/fitter.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/rfa/fitter.hpp"

namespace ase::rfa {
namespace detail {

ASE_INLINE void validate_request(const char* where, const AeroTable& t, const std::vector<Eigen::MatrixXd>& W) {
  t.validate(where);
  ASE_THROW_UNLESS(t.nh >= 1, where << ": argument 'table.nh' must be >= 1; found " << t.nh);
  validate::size(where, "weights (number of matrices)", Eigen::Index(W.size()), t.size());
  for (std::size_t l = 0; l < W.size(); ++l) {
    const std::string name = "weights[" + std::to_string(l) + "]";
    validate::shape(where, name, W[l], t.rows(), t.cols());
    validate::finite(where, name, W[l]);
    ASE_THROW_UNLESS(W[l].minCoeff() >= 0, where << ": argument '" << name << "' must be non-negative; found "
                                                 << W[l].minCoeff());
  }
}

ASE_INLINE void finish_result(const ConstraintGrid& g, double& steady_k, Status& status, std::string& message,
                              double relative_error) {
  steady_k = g.steady_k;
  if (g.steady_k > 0) {
    std::ostringstream os;
    os << "steady match (3.17) at the lowest tabulated k = " << g.steady_k << " (no k = 0 in the table)";
    message += (message.empty() ? "" : "; ") + os.str();
  }
  if (status == Status::ok && !(relative_error < 0.999)) {
    std::ostringstream os;
    os << "the fit reproduces none of the weighted data (relative error (3.7) " << relative_error
       << "): the weights single out terms the approximation cannot follow";
    status = Status::degenerate;
    message += (message.empty() ? "" : "; ") + os.str();
  }
}

}  // namespace detail

ASE_INLINE FitResult<double> fit_roger(const AeroTable& table, const Eigen::VectorXd& roots, FitOptions o) {
  o.roots = roots;
  return Fitter<double, Roger>(std::move(o)).fit(table);
}

ASE_INLINE FitResult<double> fit_minimum_state(const AeroTable& table, const Eigen::VectorXd& roots, FitOptions o,
                                               MinimumStateOptions ms) {
  o.roots = roots;
  return Fitter<double, MinimumState<>>(std::move(o), MinimumState<>(std::move(ms))).fit(table);
}

ASE_INLINE FitResult<double> fit_minimum_state(const AeroTable& table, Eigen::Index lag_count, FitOptions o,
                                               MinimumStateOptions ms) {
  o.roots.resize(0);
  o.lag_count = lag_count;
  return Fitter<double, MinimumState<>>(std::move(o), MinimumState<>(std::move(ms))).fit(table);
}

}  // namespace ase::rfa
