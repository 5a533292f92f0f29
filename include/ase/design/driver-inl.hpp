#pragma once
/// \file driver-inl.hpp
/// \brief Definitions of <ase/design/driver.hpp> (core/config.hpp, `ASE_INLINE`).

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "ase/design/driver.hpp"

namespace ase::design {

ASE_INLINE Eigen::VectorXd nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::Index n = A.cols();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  if (n == 0) return x;
  std::vector<bool> passive(size_t(n), false);
  const double tol = 1e-12 * std::max(1.0, A.cwiseAbs().maxCoeff() * std::max(1.0, b.cwiseAbs().maxCoeff()));
  auto solve_passive = [&]() {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < n; ++j)
      if (passive[size_t(j)]) idx.push_back(j);
    Eigen::MatrixXd Ap(A.rows(), Eigen::Index(idx.size()));
    for (size_t k = 0; k < idx.size(); ++k) Ap.col(Eigen::Index(k)) = A.col(idx[k]);
    const Eigen::VectorXd zp = Ap.completeOrthogonalDecomposition().solve(b);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    for (size_t k = 0; k < idx.size(); ++k) z(idx[k]) = zp(Eigen::Index(k));
    return z;
  };
  for (int outer = 0; outer < 3 * int(n) + 3; ++outer) {
    const Eigen::VectorXd w = A.transpose() * (b - A * x);
    Eigen::Index j = -1;
    for (Eigen::Index k = 0; k < n; ++k)
      if (!passive[size_t(k)] && w(k) > tol && (j < 0 || w(k) > w(j))) j = k;
    if (j < 0) break;
    passive[size_t(j)] = true;
    for (int inner = 0; inner < 3 * int(n) + 3; ++inner) {
      const Eigen::VectorXd z = solve_passive();
      bool positive = true;
      for (Eigen::Index k = 0; k < n; ++k)
        if (passive[size_t(k)] && z(k) <= 0) positive = false;
      if (positive) {
        x = z;
        break;
      }
      double alpha = 1.0;
      for (Eigen::Index k = 0; k < n; ++k)
        if (passive[size_t(k)] && z(k) <= 0) alpha = std::min(alpha, x(k) / (x(k) - z(k)));
      x += alpha * (z - x);
      for (Eigen::Index k = 0; k < n; ++k)
        if (passive[size_t(k)] && x(k) <= tol) {
          passive[size_t(k)] = false;
          x(k) = 0.0;
        }
    }
  }
  return x;
}

ASE_INLINE double kkt_residual(const DesignProblem& p, const Evaluation& e, double active_tol,
                               std::vector<std::string>* active, Eigen::VectorXd* multipliers) {
  const Eigen::Index nv = e.v.size();
  Eigen::VectorXd range(nv);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Variable& x = p.variables[size_t(i)];
    range(i) = std::isfinite(x.upper - x.lower) && x.upper > x.lower ? x.upper - x.lower : 1.0;
  }
  const Eigen::VectorXd gf = e.objective_gradient.cwiseProduct(range);
  std::vector<Eigen::VectorXd> cols;
  std::vector<std::string> names;
  for (const Row& r : e.rows)
    if (r.value >= -active_tol) {
      cols.push_back(r.gradient.transpose().cwiseProduct(range));
      names.push_back(r.label);
    }
  const size_t nrows = cols.size();
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Variable& x = p.variables[size_t(i)];
    if (e.v(i) - x.lower <= 1e-8 * range(i)) cols.push_back(-Eigen::VectorXd::Unit(nv, i));
    if (x.upper - e.v(i) <= 1e-8 * range(i)) cols.push_back(Eigen::VectorXd::Unit(nv, i));
  }
  Eigen::MatrixXd N(nv, Eigen::Index(cols.size()));
  for (size_t k = 0; k < cols.size(); ++k) N.col(Eigen::Index(k)) = cols[k];
  const Eigen::VectorXd y = nnls(N, -gf);
  if (active) *active = names;
  if (multipliers) *multipliers = y.head(Eigen::Index(nrows));
  const double scale = std::max(gf.cwiseAbs().maxCoeff(), 1e-300);
  return (gf + N * y).cwiseAbs().maxCoeff() / scale;
}

namespace detail {
ASE_INLINE bool positive_definite(const Eigen::MatrixXd& M) {
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success || !M.allFinite()) return false;
  const Eigen::VectorXd d = Eigen::MatrixXd(llt.matrixL()).diagonal();
  return d.minCoeff() > 1e-7 * d.maxCoeff();
}
}  // namespace detail

ASE_INLINE DesignResult optimize(const DesignProblem& p, const Context& c, Optimizer& optimizer, const DriverOptions& o) {
  const char* where = "ase::design::optimize";
  check(p);
  const Eigen::Index nv = Eigen::Index(p.variables.size());
  Eigen::VectorXd lo(nv), range(nv);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Variable& x = p.variables[size_t(i)];
    ASE_THROW_UNLESS(std::isfinite(x.lower) && std::isfinite(x.upper) && x.upper > x.lower,
                     where << ": argument 'problem.variables[" << i << "]' ('" << x.name
                           << "') must have finite bounds lower < upper for the optimizer; found [" << x.lower << ", "
                           << x.upper << "]");
    lo(i) = x.lower;
    range(i) = x.upper - x.lower;
  }
  DesignResult out;
  out.optimizer = optimizer.name(o.optimizer);
  const Eigen::VectorXd v0 = initial_design(p);
  // M_hh(v) is affine in v and the positive definite matrices are a convex cone: M_hh is
  // positive definite on the whole box exactly when it is at every vertex of the variables
  // that move it (at their ends, one at a time, beyond 12 of them)
  {
    std::vector<Eigen::Index> moving;
    for (Eigen::Index i = 0; i < nv; ++i)
      if (p.variables[size_t(i)].kind == VariableKind::structural && p.variables[size_t(i)].dM.size() &&
          p.variables[size_t(i)].dM.cwiseAbs().maxCoeff() > 0)
        moving.push_back(i);
    const bool all = moving.size() <= 12;
    const long corners = all ? (1L << moving.size()) : long(2 * moving.size());
    for (long q = 0; q < corners; ++q) {
      Eigen::VectorXd v = v0;
      std::ostringstream at;
      for (size_t k = 0; k < moving.size(); ++k) {
        const Eigen::Index i = moving[k];
        const Variable& x = p.variables[size_t(i)];
        bool set = false, upper = false;
        if (all) {
          set = true;
          upper = (q >> k) & 1L;
        } else if (size_t(q / 2) == k) {
          set = true;
          upper = q % 2;
        }
        if (!set) continue;
        v(i) = upper ? x.upper : x.lower;
        at << (at.tellp() > 0 ? ", " : "") << "'" << x.name << "' at its " << (upper ? "upper" : "lower") << " bound "
           << v(i);
      }
      if (!detail::positive_definite(structure_at<double>(p, v).Mhh)) {
        out.status = Status::singular;
        out.outcome = "singular_mass";
        out.message = std::string(where) + ": the mass matrix M_hh is not positive definite within the bounds (" +
                      at.str() + "): no design there can be analysed; tighten the bounds of the mass variables";
        out.v = v0;
        out.final = evaluate(p, c, v0);
        return out;
      }
    }
  }
  const Evaluation e0 = evaluate(p, c, v0);
  if (e0.status == Status::singular) {
    out.status = Status::singular;
    out.outcome = "singular_mass";
    out.message = e0.message;
    out.v = v0;
    out.final = e0;
    return out;
  }
  const double fscale = std::abs(e0.objective) > 0 ? std::abs(e0.objective) : 1.0;
  const Eigen::Index m = Eigen::Index(e0.rows.size());
  NlpFunctions nlp;
  nlp.n = nv;
  nlp.m = m;
  nlp.lower = Eigen::VectorXd::Zero(nv);
  nlp.upper = Eigen::VectorXd::Ones(nv);
  std::string failure;
  nlp.evaluate = [&](const Eigen::VectorXd& x, double& f, Eigen::VectorXd& df, Eigen::VectorXd& g, Eigen::MatrixXd& dg) {
    const Eigen::VectorXd v = lo + range.cwiseProduct(x);
    const Evaluation e = evaluate(p, c, v);
    if (e.status == Status::singular || Eigen::Index(e.rows.size()) != m) {
      failure = e.message.empty() ? "the evaluation changed its number of rows" : e.message;
      return false;
    }
    f = e.objective / fscale;
    df = e.objective_gradient.cwiseProduct(range) / fscale;
    g = e.values();
    dg = e.jacobian() * range.asDiagonal();
    IterationRecord rec;
    rec.evaluation = int(out.history.size()) + 1;
    rec.objective = e.objective;
    rec.max_violation = e.max_violation();
    for (const Row& r : e.rows)
      if (r.value >= -o.active_tol) rec.active.push_back(r.label);
    rec.v = v;
    if (o.on_evaluation) o.on_evaluation(rec);
    out.history.push_back(std::move(rec));
    return bool(g.allFinite() && dg.allFinite() && std::isfinite(f));
  };
  Eigen::VectorXd x0 = (v0 - lo).cwiseQuotient(range);
  OptimizerResult r;
  for (int run = 0;; ++run) {
    OptimizerOptions oo = o.optimizer;
    oo.max_evaluations = std::max(1, o.optimizer.max_evaluations - out.evaluations);
    r = optimizer.minimize(nlp, x0, oo);
    out.evaluations += r.evaluations;
    out.v = lo + range.cwiseProduct(r.x);
    out.final = evaluate(p, c, out.v);
    out.kkt_residual = kkt_residual(p, out.final, o.active_tol, &out.active, &out.multipliers);
    const bool stalled = failure.empty() && r.status == Status::ok && out.final.max_violation() <= o.feasibility_tol &&
                         out.kkt_residual > o.kkt_tol && (r.x - x0).cwiseAbs().maxCoeff() > 0;
    if (!stalled || run >= o.restarts || out.evaluations >= o.optimizer.max_evaluations) break;
    x0 = r.x;
  }
  const double viol = out.final.max_violation();
  std::string worst;
  double wv = -std::numeric_limits<double>::infinity();
  for (const Row& row : out.final.rows)
    if (row.value > wv) {
      wv = row.value;
      worst = row.label;
    }
  std::ostringstream os;
  if (!failure.empty()) {
    out.status = Status::not_converged;
    out.outcome = "failed";
    os << "the optimizer stopped: " << failure;
  } else if (viol > o.feasibility_tol) {
    out.status = Status::not_converged;
    out.outcome = "infeasible";
    os << "no feasible design found (" << r.message << "): the row '" << worst << "' stays violated by " << viol
       << " (g <= " << o.feasibility_tol << " required); the requirement may be unmeetable within the bounds";
  } else if (r.status != Status::ok) {
    out.status = Status::not_converged;
    out.outcome = "max_evaluations";
    os << r.message << " (feasible, KKT residual " << out.kkt_residual << ")";
  } else {
    out.status = Status::ok;
    out.outcome = "optimal";
    os << r.message << ": KKT residual " << out.kkt_residual << ", " << out.active.size() << " active row(s)";
  }
  out.message = os.str();
  return out;
}

}  // namespace ase::design
