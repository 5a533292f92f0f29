#pragma once
/// \file driver.hpp
/// \brief The design loop: the design problem handed to an Optimizer (values and the
/// analytic Jacobian of evaluate(), the rational approximation held fixed), with the
/// history of every evaluation (objective, largest violation, active rows), the final
/// design and its evaluation, the KKT residual with the Lagrange multipliers, and a clear
/// status for a design that cannot be analysed (a mass matrix that is not positive definite
/// inside the bounds), an optimizer that stops early, or no feasible design.
///
/// The optimizer sees the variables scaled to [0, 1] by their bounds (x = (v - lower) /
/// (upper - lower)) and the objective divided by |f(v_0)| (when not 0): SLSQP and MMA
/// converge on the scale of the problem they are given.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/design/evaluate.hpp"
#include "ase/design/optimizer.hpp"

namespace ase::design {

/// \brief One evaluation of the loop, in the order the optimizer asked for them.
struct IterationRecord {
  int evaluation = 0;           ///< 1, 2, ...
  double objective = 0.0;
  double max_violation = 0.0;   ///< max(0, max g)
  std::vector<std::string> active;  ///< rows with g >= -active_tol
  Eigen::VectorXd v;            ///< the design
};

/// \brief Options of optimize().
struct DriverOptions {
  OptimizerOptions optimizer;      ///< algorithm, limits, tolerances of the back end
  double active_tol = 1e-4;        ///< a row is active when g >= -active_tol
  double feasibility_tol = 1e-6;   ///< the final design is feasible when max g <= feasibility_tol
  /// The back end is restarted from its last point, at most `restarts` times, while that point
  /// is feasible with a KKT residual above `kkt_tol` (NLopt's MMA and CCSA stop at a feasible
  /// point short of the optimum when they start infeasible; from there they converge).
  int restarts = 3;
  double kkt_tol = 1e-6;  ///< see restarts
  std::function<void(const IterationRecord&)> on_evaluation;  ///< progress (may be empty)
};

/// \brief What optimize() returns.
struct DesignResult {
  Status status = Status::ok;  ///< ok: converged to a feasible design; singular / not_converged otherwise
  /// optimal, max_evaluations, infeasible, singular_mass, failed
  std::string outcome;
  std::string message;
  std::string optimizer;       ///< e.g. "nlopt slsqp"
  Eigen::VectorXd v;           ///< the final design
  Evaluation final;            ///< its evaluation (values, Jacobian, smoothness per row)
  std::vector<IterationRecord> history;
  /// ‖∇f + Σ μ_k ∇g_k + bound terms‖_∞ / ‖∇f‖_∞ in the scaled variables, with μ >= 0 by
  /// non-negative least squares over the active rows and bounds (0 at a KKT point)
  double kkt_residual = 0.0;
  std::vector<std::string> active;  ///< the active rows of the final design
  /// μ of `active`, of the objective itself: tightening active row k by Δg (g_k + Δg <= 0)
  /// raises the optimal objective by μ_k Δg to first order
  Eigen::VectorXd multipliers;
  int evaluations = 0;
};

/// \brief Minimizes the objective subject to every constraint row and the bounds.
/// \throws ase::invalid_input for a bad problem or a variable without finite bounds
ASE_INLINE DesignResult optimize(const DesignProblem& p, const Context& c, Optimizer& optimizer,
                                 const DriverOptions& options = {});

/// \brief The KKT residual of an evaluation (see DesignResult::kkt_residual).
ASE_INLINE double kkt_residual(const DesignProblem& p, const Evaluation& e, double active_tol,
                               std::vector<std::string>* active = nullptr, Eigen::VectorXd* multipliers = nullptr);

/// \brief Non-negative least squares min ‖A y - b‖, y >= 0 (Lawson-Hanson active set).
ASE_INLINE Eigen::VectorXd nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

}  // namespace ase::design

#if !ASE_COMPILED
#include "ase/design/driver-inl.hpp"
#endif
