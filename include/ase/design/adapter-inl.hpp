#pragma once
/// \file adapter-inl.hpp
/// \brief Definitions of <ase/design/adapter.hpp> (core/config.hpp, `ASE_INLINE`).

#include <string>

#include "ase/design/adapter.hpp"

namespace ase::design {

ASE_INLINE analysis::Problem problem_at(const DesignProblem& p, const Eigen::VectorXd& v) {
  analysis::Problem q = p.analysis;
  q.structure = structure_at<double>(p, v);
  q.gains = gains_at<double>(p, v);
  q.design_variables.clear();
  return q;
}

ASE_INLINE flutter::SweepCase sweep_case(const DesignProblem& p) { return analysis::sweep_case(p.analysis); }

ASE_INLINE std::string number(double x) { return analysis::detail::number(x); }

ASE_INLINE GustEvaluation gust_evaluation(const DesignProblem& p, const Context& c, const Eigen::VectorXd& v) {
  const analysis::Problem q = problem_at(p, v);
  return analysis::detail::gust_eval(q, c.fit, q.structure, c.gust);
}

ASE_INLINE void gust_system_derivative(const DesignProblem& p, const Context& c, const GustEvaluation& e,
                                       const Variable& var, Eigen::MatrixXd& dA1, Eigen::MatrixXd& dC1) {
  modal::DesignVariable d;
  d.name = var.name;
  d.dK = var.dK;
  d.dM = var.dM;
  d.dB = var.dB;
  // the analysis reads only M_Lh of the problem here, which no design variable moves: the
  // baseline problem stands for the problem at the design (no copy of it per variable)
  analysis::detail::gust_system_derivative(p.analysis, c.fit, c.gust, e, d, dA1, dC1);
}

ASE_INLINE rfa::FitResult<double> baseline_fit(const DesignProblem& p, std::string* source) {
  const analysis::Problem q = problem_at(p, initial_design(p));
  if (!q.validation.enabled) {
    if (source) *source = "rfa";
    return analysis::fit_problem(q);
  }
  analysis::AnalysisOptions o;
  o.margins = false;
  o.gust = false;
  const analysis::AnalysisResult r = analysis::analyze(q, o);
  if (source) *source = r.model.validated ? "validated" : "rfa (validation failed: " + r.model.message + ")";
  return r.model.fit;
}

ASE_INLINE Context prepare(const DesignProblem& p, const rfa::FitResult<double>& fit, const std::string& source) {
  check(p);
  Context c;
  c.fit = fit;
  c.fit_source = source;
  ASE_THROW_UNLESS(fit.approximation.A0.size() > 0,
                   "ase::design::prepare: argument 'fit' must hold a rational approximation; found an empty one (status "
                       << to_string(fit.status) << (fit.message.empty() ? "" : ": " + fit.message) << ")");
  c.wiring = analysis::control_wiring(p.analysis);
  if (p.analysis.gust) {
    c.has_gust = true;
    c.gust = analysis::detail::gust_setup(p.analysis);
  }
  for (size_t k = 0; k < p.constraints.size(); ++k) {
    const Constraint& con = p.constraints[k];
    if (con.kind != ConstraintKind::gust_rms) continue;
    bool found = false;
    std::string names;
    for (const std::string& n : c.gust.names) {
      found = found || n == con.gust_output;
      names += (names.empty() ? "'" : ", '") + n + "'";
    }
    ASE_THROW_UNLESS(found, "ase::design::prepare: argument 'problem.constraints[" << k << "].gust_output' must name an "
                                                                                     "output of the gust request ("
                                                                                  << names << "); found '"
                                                                                  << con.gust_output << "'");
  }
  return c;
}

}  // namespace ase::design
