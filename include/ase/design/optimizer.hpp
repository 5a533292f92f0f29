#pragma once
/// \file optimizer.hpp
/// \brief The optimizer interface of the design loop: a smooth nonlinear program
/// (values and gradients) handed to any gradient-based optimizer. NLopt's SLSQP and
/// MMA/CCSA implement it in the opt-in header ase/design/nlopt.hpp; IPOPT or a commercial
/// optimizer plugs in by deriving from Optimizer the same way.
///
/// The program: minimize f(x) subject to g(x) <= 0 and lower <= x <= upper.

#include <functional>
#include <string>

#include <Eigen/Core>

#include "ase/core/error.hpp"

namespace ase::design {

/// \brief A smooth nonlinear program by its values and gradients.
struct NlpFunctions {
  Eigen::Index n = 0;  ///< variables
  Eigen::Index m = 0;  ///< inequality constraints g(x) <= 0
  Eigen::VectorXd lower, upper;  ///< bounds (finite)
  /// f, ∇f (n), g (m) and its Jacobian (m x n) at x; false stops the optimizer (the
  /// evaluation failed, e.g. no analysis exists at x).
  std::function<bool(const Eigen::VectorXd& x, double& f, Eigen::VectorXd& df, Eigen::VectorXd& g, Eigen::MatrixXd& dg)>
      evaluate;
};

/// \brief Options every optimizer understands.
struct OptimizerOptions {
  std::string algorithm = "slsqp";  ///< the back end's algorithm name (NLopt: slsqp, mma, ccsa)
  int max_evaluations = 200;        ///< evaluations of NlpFunctions::evaluate
  double xtol_rel = 1e-10;          ///< stop when a step changes every x_i by less than this (relative)
  double ftol_rel = 1e-12;          ///< stop when a step changes f by less than this (relative)
  double constraint_tol = 1e-10;    ///< feasibility tolerance of the back end
};

/// \brief What an optimizer returns.
struct OptimizerResult {
  Status status = Status::ok;  ///< ok: a convergence test met; not_converged: limit reached or stopped
  std::string message;         ///< the back end's stop reason
  Eigen::VectorXd x;           ///< the last best point
  double f = 0.0;
  int evaluations = 0;
};

/// \brief A gradient-based optimizer of an NlpFunctions program.
class Optimizer {
 public:
  virtual ~Optimizer() = default;
  /// The back end and algorithm, e.g. "nlopt slsqp".
  virtual std::string name(const OptimizerOptions& options) const = 0;
  /// Minimizes from x0 (within the bounds).
  virtual OptimizerResult minimize(const NlpFunctions& problem, const Eigen::VectorXd& x0,
                                   const OptimizerOptions& options) = 0;
};

}  // namespace ase::design
