#pragma once
// The design problems of the design tests: the typical section with a control flap, its
// actuator, pitch and pitch-rate sensors and a pitch-rate feedback (the fixture of
// tests/support/section_problem.hpp, shared with tests/analysis/test_pipeline.cpp), with a pitch-stiffness and a plunge-mass variable and
// the pitch-rate gain as a control variable, and every kind of constraint.
// (Included by bench/bench_design.cpp too, hence the relative include.)
#include <ase/design.hpp>

#include "../support/section_problem.hpp"

namespace design_models {

/// The problem without the flutter validation, with the pitch and pitch-rate RMS in a gust at
/// V = 1.8.
inline ase::analysis::Problem with_gust(ase::analysis::Problem p) {
  p.validation.enabled = false;
  ase::analysis::GustRequest g;
  g.scale_length = 100.0;
  g.sigma = 0.05;
  g.velocity = 1.8;
  g.outputs = {"pitch", "pitch_rate"};
  p.gust = g;
  return p;
}

/// The section of support/section_problem.hpp without the flutter validation, with the pitch
/// and pitch-rate RMS in a gust at V = 1.8.
inline ase::analysis::Problem section_analysis() { return with_gust(ase_test::control_section_problem()); }

/// A structural variable moving the diagonal entry (i, i) of K_hh by dk and of M_hh by dm per
/// unit (baseline = initial), with its mass per unit.
inline ase::design::Variable diagonal_variable(const std::string& name, double initial, double lower, double upper,
                                               Eigen::Index i, double dk, double dm, double mass) {
  ase::design::Variable v;
  v.name = name;
  v.baseline = v.initial = initial;
  v.lower = lower;
  v.upper = upper;
  v.dK = Eigen::Matrix2d::Zero();
  v.dK(i, i) = dk;
  v.dM = Eigen::Matrix2d::Zero();
  v.dM(i, i) = dm;
  v.mass = mass;
  return v;
}

/// A gain variable: the entry G_v(row, col).
inline ase::design::Variable gain_variable(const std::string& name, Eigen::Index row, Eigen::Index col, double initial,
                                           double lower, double upper) {
  ase::design::Variable v;
  v.name = name;
  v.kind = ase::design::VariableKind::gain;
  v.row = row;
  v.col = col;
  v.initial = initial;
  v.lower = lower;
  v.upper = upper;
  return v;
}

/// The pitch stiffness (10 % of K_αα per unit), the plunge mass (5 % of M_hh per unit, the
/// objective's mass) and the pitch-rate gain G(0, 1).
inline std::vector<ase::design::Variable> section_variables(const ase::analysis::Problem& p) {
  const double m = 0.05 * p.structure.Mhh(0, 0);
  return {diagonal_variable("pitch_stiffness", 1.0, 0.5, 2.0, 1, 0.1 * p.structure.Khh(1, 1), 0.0, 0.0),
          diagonal_variable("plunge_mass", 1.0, 0.2, 3.0, 0, 0.0, m, m),
          gain_variable("pitch_rate_gain", 0, 1, -1.0, -3.0, 0.0)};
}

/// One constraint of every kind (and both forms of the damping constraint).
inline std::vector<ase::design::Constraint> section_constraints() {
  using ase::design::Constraint;
  using ase::design::ConstraintKind;
  std::vector<Constraint> out;
  Constraint d;
  d.kind = ConstraintKind::flutter_damping;
  d.velocities = {1.5, 2.5};
  d.gamma_req = -0.02;
  d.gfact = 0.1;
  d.roots = 2;
  out.push_back(d);
  d.roots = 0;
  d.name = "flutter_damping_ks";
  out.push_back(d);
  Constraint vf;
  vf.kind = ConstraintKind::flutter_velocity;
  vf.closed = false;
  vf.required_velocity = 2.0;
  out.push_back(vf);
  vf.closed = true;
  vf.name = "flutter_velocity_closed";
  out.push_back(vf);
  Constraint gm;
  gm.kind = ConstraintKind::gain_margin;
  gm.velocity = 1.8;
  gm.input = 0;
  gm.output = 1;
  gm.required = 6.0;
  out.push_back(gm);
  Constraint pm = gm;
  pm.kind = ConstraintKind::phase_margin;
  pm.required = 45.0;
  out.push_back(pm);
  Constraint s;
  s.kind = ConstraintKind::sigma_min;
  s.velocity = 1.8;
  s.required = 0.5;
  out.push_back(s);
  s.name = "sigma_min_output_inverse";
  s.point = ase::margins::LoopPoint::output;
  s.matrix = ase::margins::ReturnMatrix::inverse_return_difference;
  out.push_back(s);
  Constraint gr;
  gr.kind = ConstraintKind::gust_rms;
  gr.gust_output = "pitch";
  gr.allowable = 0.02;
  out.push_back(gr);
  Constraint f;
  f.kind = ConstraintKind::frequency;
  f.mode = 1;
  f.lower = 0.5;
  f.upper = 2.0;
  out.push_back(f);
  return out;
}

/// A control-element variable: the entry (row, col) of matrix m of element `element`.
inline ase::design::Variable element_variable(const std::string& name, const std::string& element,
                                              ase::design::ElementMatrix m, Eigen::Index row, Eigen::Index col,
                                              double initial, double lower, double upper) {
  ase::design::Variable v = gain_variable(name, row, col, initial, lower, upper);
  v.kind = ase::design::VariableKind::control;
  v.element = element;
  v.matrix = m;
  return v;
}

/// The compensated section with load rows (support/section_problem.hpp), every constraint kind
/// plus the RMS of the section lift, and the variables of section_design() with the pitch
/// stiffness also moving M_hc (10 % per unit) and M_Lh (10 % per unit), and one entry of each
/// of the compensator's A, B, C, D on the pitch-rate channel.
inline ase::design::DesignProblem compensated_design() {
  using ase::design::ElementMatrix;
  ase::design::DesignProblem d;
  d.analysis = with_gust(ase_test::compensated_section_problem(true));
  d.variables = section_variables(d.analysis);
  d.variables[0].dMhc = 0.1 * d.analysis.structure.Mhc;
  d.variables[0].dMLh = 0.1 * d.analysis.structure.MLh;
  d.variables.push_back(element_variable("rate_pole", "comp", ElementMatrix::A, 1, 1, -15.0, -30.0, -5.0));
  d.variables.push_back(element_variable("rate_input", "comp", ElementMatrix::B, 1, 1, 15.0, 5.0, 30.0));
  d.variables.push_back(element_variable("rate_lag_gain", "comp", ElementMatrix::C, 1, 1, 0.8, 0.2, 2.0));
  d.variables.push_back(element_variable("rate_feedthrough", "comp", ElementMatrix::D, 1, 1, 0.2, 0.0, 1.0));
  d.objective.mass0 = d.analysis.structure.Mhh(0, 0);
  d.constraints = section_constraints();
  ase::design::Constraint lift;
  lift.kind = ase::design::ConstraintKind::gust_rms;
  lift.name = "lift_rms";
  lift.gust_output = "lift";
  lift.allowable = 0.05;
  d.constraints.push_back(lift);
  return d;
}

inline ase::design::DesignProblem section_design() {
  ase::design::DesignProblem d;
  d.analysis = section_analysis();
  d.variables = section_variables(d.analysis);
  d.objective.mass0 = d.analysis.structure.Mhh(0, 0);
  d.constraints = section_constraints();
  return d;
}

}  // namespace design_models
