#pragma once
// The typical section with a control flap as an analysis::Problem (the model of
// examples/models/typical-section-3dof-control.json, built in C++): the structure and the
// tabulated aerodynamics at 13 k, a 4-lag fit, the flap actuator, pitch and pitch-rate
// sensors, the pitch-rate feedback G_v = [0, -1], the sweep 0.2..3.5 at density 1 with
// n_dev 6. The tests add their own requests (flutter requirement, margins, gust, design).
// Used by tests/analysis/test_pipeline.cpp, tests/design and bench/bench_design.cpp.
#include <Eigen/Core>

#include "ase/analysis/problem.hpp"
#include "ase/models/typical_section.hpp"

namespace ase_test {

/// The section with a control flap, its gust columns and its control loop (no requests
/// beyond the sweep). `loads`: with the section lift and moment rows (M_Lh, the table's load
/// rows) and section_loads on.
inline ase::analysis::Problem control_section_problem(bool loads = false) {
  ase::models::TypicalSectionParams tp;
  tp.flap = ase::models::FlapKind::control;
  tp.gust = true;
  tp.loads = loads;
  Eigen::VectorXd k(13);
  k << 0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2, 1.5;
  const ase::models::ModelData md = ase::models::typical_section(tp, k);
  ase::analysis::Problem p;
  p.name = "typical section, control flap";
  p.structure = md.structure;
  p.table = md.table;
  p.reference_speed = md.reference_speed;
  p.fit.lag_count = 4;
  p.actuators = {{30.0, 400.0, 2000.0, "flap"}};
  ase::Sensor pitch, rate;
  pitch.name = "pitch";
  pitch.phi_y = Eigen::RowVector2d(0.0, 1.0);
  rate = pitch;
  rate.name = "pitch_rate";
  rate.kind = ase::SensorKind::velocity;
  p.sensors = {pitch, rate};
  p.gains = Eigen::RowVector2d(0.0, -1.0);
  p.velocities.resize(7);
  p.velocities << 0.2, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5;
  p.density = 1.0;
  p.n_dev = 6;
  p.section_loads = loads;
  return p;
}

/// control_section_problem() with a compensator between the sensors and the gains: one
/// control element "comp" reading pitch and pitch rate, a lag 20/(s+20) on pitch and
/// 0.8 * 15/(s+15) + 0.2 on pitch rate (unit gain at low frequency), outputs pitch_c, rate_c
/// (the gain-loop outputs y_v).
inline ase::analysis::Problem compensated_section_problem(bool loads = false) {
  ase::analysis::Problem p = control_section_problem(loads);
  ase::statespace::ControlElement e;
  e.name = "comp";
  e.A = Eigen::Vector2d(-20.0, -15.0).asDiagonal();
  e.B = Eigen::Vector2d(20.0, 15.0).asDiagonal();
  e.C = Eigen::Vector2d(1.0, 0.8).asDiagonal();
  e.D = Eigen::Matrix2d::Zero();
  e.D(1, 1) = 0.2;
  e.inputs = {"pitch", "pitch_rate"};
  e.outputs = {"pitch_c", "rate_c"};
  p.control = {e};
  return p;
}

}  // namespace ase_test
