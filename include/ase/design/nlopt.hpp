#pragma once
/// \file nlopt.hpp
/// \brief The NLopt back end of ase::design::Optimizer (opt-in: include this header and
/// link NLopt, CMake `find_package(NLopt)` and target `NLopt::nlopt`; Debian
/// libnlopt-cxx-dev). Algorithms: "slsqp" (NLOPT_LD_SLSQP, sequential quadratic
/// programming), "mma" (NLOPT_LD_MMA, the method of moving asymptotes) and "ccsa"
/// (NLOPT_LD_CCSAQ, conservative convex separable quadratic approximations).
///
/// NLopt asks for the objective and the constraints in separate calls at the same point;
/// one evaluation of the program serves both (the last point is cached).

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "ase/design/optimizer.hpp"

namespace ase::design {

/// \brief Optimizer on NLopt's gradient-based local algorithms.
class NloptOptimizer : public Optimizer {
 public:
  std::string name(const OptimizerOptions& o) const override { return "nlopt " + o.algorithm; }

  OptimizerResult minimize(const NlpFunctions& p, const Eigen::VectorXd& x0, const OptimizerOptions& o) override {
    const char* where = "ase::design::NloptOptimizer::minimize";
    ASE_THROW_UNLESS(p.n >= 1 && x0.size() == p.n && p.lower.size() == p.n && p.upper.size() == p.n,
                     where << ": arguments 'x0', 'problem.lower', 'problem.upper' must hold problem.n = " << p.n
                           << " entries; found " << x0.size() << ", " << p.lower.size() << ", " << p.upper.size());
    ASE_THROW_UNLESS(bool(p.evaluate), where << ": argument 'problem.evaluate' must be set");
    nlopt::algorithm alg;
    if (o.algorithm == "slsqp") alg = nlopt::LD_SLSQP;
    else if (o.algorithm == "mma") alg = nlopt::LD_MMA;
    else if (o.algorithm == "ccsa") alg = nlopt::LD_CCSAQ;
    else
      ASE_THROW_UNLESS(false, where << ": argument 'options.algorithm' must be slsqp, mma or ccsa; found '" << o.algorithm
                                    << "'");
    State s{&p, {}, 0.0, {}, {}, {}, false, false, 0, {}, std::numeric_limits<double>::infinity(), false};
    nlopt::opt opt(alg, unsigned(p.n));
    opt.set_lower_bounds(std::vector<double>(p.lower.data(), p.lower.data() + p.n));
    opt.set_upper_bounds(std::vector<double>(p.upper.data(), p.upper.data() + p.n));
    opt.set_min_objective(&NloptOptimizer::objective, &s);
    if (p.m > 0)
      opt.add_inequality_mconstraint(&NloptOptimizer::constraints, &s, std::vector<double>(size_t(p.m), o.constraint_tol));
    opt.set_maxeval(o.max_evaluations);
    opt.set_xtol_rel(o.xtol_rel);
    opt.set_ftol_rel(o.ftol_rel);
    std::vector<double> x(x0.data(), x0.data() + p.n);
    double f = 0.0;
    OptimizerResult r;
    nlopt::result res = nlopt::FAILURE;
    try {
      res = opt.optimize(x, f);
      r.message = text(res);
    } catch (const nlopt::roundoff_limited&) {
      res = nlopt::ROUNDOFF_LIMITED;
      r.message = "stopped by round-off (no further progress possible)";
    } catch (const nlopt::forced_stop&) {
      res = nlopt::FORCED_STOP;
      r.message = "stopped: an evaluation failed";
    } catch (const std::exception& e) {
      res = nlopt::FAILURE;
      r.message = std::string("NLopt failed: ") + e.what();
    }
    r.x = Eigen::Map<const Eigen::VectorXd>(x.data(), p.n);
    r.f = f;
    if (res == nlopt::FORCED_STOP || res == nlopt::FAILURE || res == nlopt::ROUNDOFF_LIMITED) {
      // the best feasible point NLopt saw is not returned on an exception: the last evaluated one is
      if (s.have_best) r.x = s.best_x;
    }
    r.evaluations = s.evaluations;
    r.status = (res == nlopt::SUCCESS || res == nlopt::FTOL_REACHED || res == nlopt::XTOL_REACHED ||
                res == nlopt::STOPVAL_REACHED || res == nlopt::ROUNDOFF_LIMITED)
                   ? Status::ok
                   : Status::not_converged;
    return r;
  }

 private:
  struct State {
    const NlpFunctions* p;
    Eigen::VectorXd x;
    double f;
    Eigen::VectorXd df, g;
    Eigen::MatrixXd dg;
    bool have = false;
    bool failed = false;
    int evaluations = 0;
    Eigen::VectorXd best_x;  ///< the feasible point of lowest f evaluated
    double best_f;
    bool have_best;
  };
  static void at(State& s, const double* x) {
    const Eigen::Map<const Eigen::VectorXd> xv(x, s.p->n);
    if (s.have && s.x == xv) return;
    s.x = xv;
    s.df.setZero(s.p->n);
    s.g.setZero(s.p->m);
    s.dg.setZero(s.p->m, s.p->n);
    ++s.evaluations;
    s.failed = !s.p->evaluate(s.x, s.f, s.df, s.g, s.dg);
    s.have = true;
    if (s.failed) throw nlopt::forced_stop();
    if ((s.p->m == 0 || s.g.maxCoeff() <= 0) && s.f < s.best_f) {
      s.best_f = s.f;
      s.best_x = s.x;
      s.have_best = true;
    }
  }
  static double objective(unsigned n, const double* x, double* grad, void* data) {
    State& s = *static_cast<State*>(data);
    at(s, x);
    if (grad)
      for (unsigned i = 0; i < n; ++i) grad[i] = s.df(Eigen::Index(i));
    return s.f;
  }
  static void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
    State& s = *static_cast<State*>(data);
    at(s, x);
    for (unsigned k = 0; k < m; ++k) {
      result[k] = s.g(Eigen::Index(k));
      if (grad)
        for (unsigned i = 0; i < n; ++i) grad[k * n + i] = s.dg(Eigen::Index(k), Eigen::Index(i));
    }
  }
  static std::string text(nlopt::result r) {
    switch (r) {
      case nlopt::SUCCESS: return "converged";
      case nlopt::STOPVAL_REACHED: return "stop value reached";
      case nlopt::FTOL_REACHED: return "converged: the objective changed by less than ftol_rel";
      case nlopt::XTOL_REACHED: return "converged: the design changed by less than xtol_rel";
      case nlopt::MAXEVAL_REACHED: return "stopped: max_evaluations reached";
      case nlopt::MAXTIME_REACHED: return "stopped: time limit reached";
      default: return "NLopt returned " + std::to_string(int(r));
    }
  }
};

}  // namespace ase::design
