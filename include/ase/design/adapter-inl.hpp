#pragma once
/// \file adapter-inl.hpp
/// \brief Definitions of <ase/design/adapter.hpp> (core/config.hpp, `ASE_INLINE`).

#include <string>

#include "ase/design/adapter.hpp"

namespace ase::design {

ASE_INLINE bool has_control_variables(const DesignProblem& p) {
  for (const Variable& var : p.variables)
    if (var.kind == VariableKind::control) return true;
  return false;
}

namespace detail {
// the index of the control element a control variable names (check() refused unknown names)
ASE_INLINE size_t element_index(const DesignProblem& p, const Variable& var) {
  size_t k = 0;
  while (k < p.analysis.control.size() && p.analysis.control[k].name != var.element) ++k;
  ASE_THROW_UNLESS(k < p.analysis.control.size(), "ase::design: argument 'variable' ('"
                                                      << var.name << "') must name a control element; found '"
                                                      << var.element << "'");
  return k;
}
ASE_INLINE Eigen::MatrixXd& element_matrix(statespace::ControlElement& e, ElementMatrix m) {
  switch (m) {
    case ElementMatrix::A: return e.A;
    case ElementMatrix::B: return e.B;
    case ElementMatrix::C: return e.C;
    case ElementMatrix::D: break;
  }
  return e.D;
}
}  // namespace detail

ASE_INLINE std::vector<statespace::ControlElement> control_at(const DesignProblem& p, const Eigen::VectorXd& v) {
  std::vector<statespace::ControlElement> out = p.analysis.control;
  for (size_t i = 0; i < p.variables.size(); ++i) {
    const Variable& var = p.variables[i];
    if (var.kind != VariableKind::control) continue;
    detail::element_matrix(out[detail::element_index(p, var)], var.matrix)(var.row, var.col) = v(Eigen::Index(i));
  }
  return out;
}

ASE_INLINE Context context_at(const DesignProblem& p, const Context& c, const Eigen::VectorXd& v) {
  if (!has_control_variables(p)) return c;
  Context out = c;
  analysis::Problem q;
  q.sensors = p.analysis.sensors;
  q.control = control_at(p, v);
  out.wiring = analysis::control_wiring(q);
  return out;
}

ASE_INLINE statespace::StateSpaceX<double> control_slope(const DesignProblem& p, const Context& c, const Variable& var) {
  const char* where = "ase::design::control_slope";
  const statespace::StateSpaceX<double>& w = c.wiring.control;
  const size_t k = detail::element_index(p, var);
  const statespace::ControlElement& el = p.analysis.control[k];
  // the names control_wiring gives: element k's ports control#k.u<q>, .y<o>, states
  // control#k.x<i>; sensor r's splitting junction sensor#r (its input sensor#r.u is an input
  // of the control system)
  const std::string name = "control#" + std::to_string(k);
  auto find = [&](const std::vector<std::string>& names, const std::string& n) {
    const Eigen::Index i = statespace::detail::find_name(names, n);
    ASE_THROW_UNLESS(i >= 0, where << ": the assembled control system has no port or state '" << n
                                   << "' (control element '" << el.name << "')");
    return i;
  };
  auto state = [&](Eigen::Index i) { return find(w.state_names, name + ".x" + std::to_string(i)); };
  auto output = [&](Eigen::Index o) { return find(w.output_names, name + ".y" + std::to_string(o)); };
  auto input = [&](Eigen::Index q) {
    size_t r = 0;
    while (r < p.analysis.sensors.size() && p.analysis.sensors[r].name != el.inputs[size_t(q)]) ++r;
    return find(w.input_names, "sensor#" + std::to_string(r) + ".u");
  };
  statespace::StateSpaceX<double> d;
  d.A = Eigen::MatrixXd::Zero(w.A.rows(), w.A.cols());
  d.B = Eigen::MatrixXd::Zero(w.B.rows(), w.B.cols());
  d.C = Eigen::MatrixXd::Zero(w.C.rows(), w.C.cols());
  d.D = Eigen::MatrixXd::Zero(w.D.rows(), w.D.cols());
  switch (var.matrix) {
    case ElementMatrix::A: d.A(state(var.row), state(var.col)) = 1.0; break;
    case ElementMatrix::B: d.B(state(var.row), input(var.col)) = 1.0; break;
    case ElementMatrix::C: d.C(output(var.row), state(var.col)) = 1.0; break;
    case ElementMatrix::D: d.D(output(var.row), input(var.col)) = 1.0; break;
  }
  return d;
}

ASE_INLINE analysis::Problem problem_at(const DesignProblem& p, const Eigen::VectorXd& v) {
  analysis::Problem q = p.analysis;
  q.structure = structure_at<double>(p, v);
  q.gains = gains_at<double>(p, v);
  if (has_control_variables(p)) q.control = control_at(p, v);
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
                                       const Variable& var, const Eigen::MatrixXd& MLh, Eigen::MatrixXd& dA1,
                                       Eigen::MatrixXd& dC1) {
  if (var.kind == VariableKind::control) {
    const statespace::VehicleDerivative<double> vd = vehicle_control_derivative(e.vehicle, e.P, control_slope(p, c, var));
    analysis::detail::gust_system_derivative(c.fit, c.gust, e, vd, MLh, Eigen::MatrixXd(), dA1, dC1);
    return;
  }
  const Eigen::Index nh = e.plant.nh;
  const Eigen::MatrixXd dK = var.dK.size() ? var.dK : Eigen::MatrixXd::Zero(nh, nh);
  const Eigen::MatrixXd dM = var.dM.size() ? var.dM : Eigen::MatrixXd::Zero(nh, nh);
  // (4.36) with ∂M_hc, and the library's vehicle derivative (4.38), (7.8)
  const Eigen::MatrixXd dAp2 = statespace::plant_derivative(e.plant, dK, dM, var.dMhc, var.dB);
  const statespace::VehicleDerivative<double> vd = statespace::vehicle_derivative(e.vehicle, dAp2);
  analysis::detail::gust_system_derivative(c.fit, c.gust, e, vd, MLh, var.dMLh, dA1, dC1);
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
