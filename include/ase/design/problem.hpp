#pragma once
/// \file problem.hpp
/// \brief The design problem of the design loop: the analysis problem plus
/// design variables with bounds (structural: linear dK, dM, dB, dM_hc, dM_Lh per variable,
/// the modal design update of ch. 2; control: entries of the gain matrix G_v and of the
/// control elements' matrices A, B, C, D), an objective (the
/// structural mass as a linear function of the variables, or a user callable) and the
/// aeroservoelastic constraints, each written g <= 0:
///
/// | kind              | row(s) g <= 0                                  | equations      |
/// | ---               | ---                                            | ---            |
/// | flutter_damping   | (γ - γ_REQ)/GFACT per root, or KS over roots   | (5.1)-(5.2)    |
/// | flutter_velocity  | 1 - V_f / V_req                                | (5.18), (5.21) |
/// | gain_margin       | max(1 - GM_dB / GM_req, -1)                    | (6.14), (6.21) |
/// | phase_margin      | max(1 - PM_deg / PM_req, -1)                   | (6.17), (6.30) |
/// | sigma_min         | 1 - σ_min / σ_req                              | (6.36)-(6.38)  |
/// | gust_rms          | RMS / allowable - 1                            | (7.28)-(7.30)  |
/// | frequency         | 1 - ω_j/ω_L and ω_j/ω_U - 1                    | (2.20)         |
///
/// Plain data: what the model file's "design" section reads into (docs/design.md).

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/analysis/pipeline.hpp"
#include "ase/flutter/roots.hpp"
#include "ase/margins/mimo.hpp"
#include "ase/modal/design_model.hpp"

namespace ase::design {

/// \brief What a design variable moves.
enum class VariableKind {
  structural,  ///< K_hh, M_hh, B_hh, M_hc, M_Lh linear in v: K_hh(v) = K_hh + (v - baseline) dK (2.10)-(2.11)
  gain,        ///< one entry of the gain matrix: G_v(row, col) = v (4.30)
  control      ///< one entry of a control element's matrix (4.19): X(row, col) = v, X = A, B, C or D
};

/// \brief "structural", "gain" or "control" (model files, messages).
inline const char* to_string(VariableKind k) noexcept {
  switch (k) {
    case VariableKind::structural: return "structural";
    case VariableKind::gain: return "gain";
    case VariableKind::control: return "control";
  }
  return "?";
}

/// \brief The matrix of a control element (4.19) that a control variable sets an entry of.
enum class ElementMatrix { A, B, C, D };

/// \brief "A", "B", "C" or "D".
inline const char* to_string(ElementMatrix m) noexcept {
  switch (m) {
    case ElementMatrix::A: return "A";
    case ElementMatrix::B: return "B";
    case ElementMatrix::C: return "C";
    case ElementMatrix::D: return "D";
  }
  return "?";
}

/// \brief One design variable with its bounds.
struct Variable {
  std::string name;
  VariableKind kind = VariableKind::structural;
  double initial = 0.0;   ///< the starting design
  double lower = -std::numeric_limits<double>::infinity();  ///< bound (finite for the optimizer)
  double upper = std::numeric_limits<double>::infinity();   ///< bound (finite for the optimizer)
  /// Structural: the value at which Problem::structure holds (v_b of (2.10)).
  double baseline = 0.0;
  Eigen::MatrixXd dK, dM, dB;  ///< structural: n_h x n_h per unit of v (empty = zero)
  Eigen::MatrixXd dMhc;        ///< structural: n_h x n_c per unit of v, the surface coupling M_hc (empty = zero)
  Eigen::MatrixXd dMLh;        ///< structural: n_L x n_h per unit of v, the load inertia M_Lh (empty = zero)
  Eigen::Index row = 0, col = 0;  ///< gain: the entry G_v(row, col); control: the entry of the element's matrix
  std::string element;            ///< control: the name of the element (analysis::Problem::control)
  ElementMatrix matrix = ElementMatrix::A;  ///< control: which matrix of the element
  /// Objective "mass": dm/dv (mass = Objective::mass0 + Σ mass_i (v_i - baseline_i)).
  double mass = 0.0;
};

/// \brief The objective: the structural mass, linear in the variables, or a user callable.
struct Objective {
  double mass0 = 0.0;  ///< the mass at the baseline values
  /// User objective: value at v, its gradient written into `gradient` (size n). Empty: the mass.
  std::function<double(const Eigen::VectorXd& v, Eigen::VectorXd& gradient)> custom;
};

/// \brief Kinds of constraints (the table of the file comment).
enum class ConstraintKind { flutter_damping, flutter_velocity, gain_margin, phase_margin, sigma_min, gust_rms, frequency };

/// \brief A short lowercase name of a constraint kind (model files, messages).
inline const char* to_string(ConstraintKind k) noexcept {
  switch (k) {
    case ConstraintKind::flutter_damping: return "flutter_damping";
    case ConstraintKind::flutter_velocity: return "flutter_velocity";
    case ConstraintKind::gain_margin: return "gain_margin";
    case ConstraintKind::phase_margin: return "phase_margin";
    case ConstraintKind::sigma_min: return "sigma_min";
    case ConstraintKind::gust_rms: return "gust_rms";
    case ConstraintKind::frequency: return "frequency";
  }
  return "?";
}

/// \brief One constraint; the members that its kind reads are listed with it.
struct Constraint {
  ConstraintKind kind = ConstraintKind::flutter_damping;
  std::string name;  ///< label of its rows (empty: the kind)
  /// flutter_damping, flutter_velocity: the closed loop (needs gains) or the open-loop plant
  bool closed = true;
  // ---- flutter_damping (5.1)-(5.2): at each user velocity of the problem's Mach-density pair
  std::vector<double> velocities;
  double gamma_req = 0.0;  ///< γ_REQ (e.g. -0.03: 3 % damping required)
  double gfact = 1.0;      ///< GFACT
  /// Roots per velocity: n >= 1 gives one row per velocity for each of the n most critical
  /// roots (largest g); 0 gives one row per velocity, the Kreisselmeier-Steinhauser aggregate
  /// KS = g_max + ln Σ exp(ρ (g_k - g_max)) / ρ over every root with Im λ > 0.
  int roots = 1;
  double ks_rho = 50.0;  ///< ρ of the KS aggregate
  // ---- flutter_velocity: the first onset of the sweep of Problem::velocities
  double required_velocity = 0.0;
  // ---- gain_margin, phase_margin, sigma_min: at one velocity, loop (input, output)
  double velocity = 0.0;
  Eigen::Index input = 0, output = 0;  ///< SISO: the loop opened at G_v(input, output)
  /// Required margin: GM [dB] (the smaller of GM_upper and -GM_lower), PM [deg] (the smaller
  /// of PM_upper and -PM_lower), σ_min of (6.36)/(6.37)
  double required = 0.0;
  margins::LoopPoint point = margins::LoopPoint::input;                ///< sigma_min
  margins::ReturnMatrix matrix = margins::ReturnMatrix::return_difference;  ///< sigma_min
  // ---- gust_rms (7.28): the output of the gust request (a sensor, control output or section load)
  std::string gust_output;
  double allowable = 0.0;
  // ---- frequency (2.20): mode (ascending natural frequencies, 0-based), bounds in rad/s (0: none)
  Eigen::Index mode = 0;
  double lower = 0.0, upper = 0.0;
};

/// \brief The design problem: the analysis problem at the baseline plus variables,
/// objective and constraints.
struct DesignProblem {
  analysis::Problem analysis;  ///< structure at the baselines, gains (the gain variables overwrite entries)
  std::vector<Variable> variables;
  Objective objective;
  std::vector<Constraint> constraints;
};

/// \brief Structural variables from the baseline modal design model of ch. 2 with ψ held
/// fixed: dK_i = ψᵀ DGKV_i ψ (2.30), dM_i = ψᵀ DGMV_i ψ, dM_hc,i = ψᵀ DGMVC_i (2.31),
/// dM_Lh,i = DGMVLI_i ψ (2.37) (zero where the model has none); baseline v_b, bounds open.
/// \param names one name per design variable (empty: "v0", "v1", ...)
ASE_INLINE std::vector<Variable> structural_variables(const modal::DesignModel<double>& model,
                                                      const Eigen::MatrixXd& psi,
                                                      const std::vector<std::string>& names = {});

/// \brief Throws ase::invalid_input naming the argument for a bad design problem (sizes of
/// dK/dM/dB/dM_hc/dM_Lh, gain entries outside G_v or without gains, control variables naming
/// no element or an entry outside its matrix, bounds, constraint data).
ASE_INLINE void check(const DesignProblem& p);

/// \brief The design vector of the variables' initial values.
ASE_INLINE Eigen::VectorXd initial_design(const DesignProblem& p);

}  // namespace ase::design

#if !ASE_COMPILED
#include "ase/design/problem-inl.hpp"
#endif
