#pragma once
/// \file problem.hpp
/// \brief analysis::Problem, everything one analysis needs (what io::read_model returns), the
/// options of analyze(), and the building blocks that read the problem alone: its flight
/// condition, sweep case, perturbed structure, its "rfa" fit and the checks of its data.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ase/core/actuator.hpp"
#include "ase/core/aero_table.hpp"
#include "ase/core/sensor.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/types.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/flutter/validation.hpp"
#include "ase/gust/request.hpp"
#include "ase/margins/request.hpp"
#include "ase/modal/design_variable.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/models/typical_section.hpp"
#include "ase/rfa/fitter.hpp"
#include "ase/rfa/root_optimization.hpp"
#include "ase/statespace/control.hpp"
#include "ase/core/flight_condition.hpp"

namespace ase::analysis {

// ============================================================================
// Problem: the data of one analysis, in library types
// ============================================================================

/// \brief A control element of the problem: ase::statespace::ControlElement (statespace/control.hpp),
/// the type io::read_model returns.
using ase::statespace::ControlElement;

/// \brief A structural design variable v (modal/design_variable.hpp).
using DesignVariable = modal::DesignVariable;

/// \brief A continuous-gust request (ch. 7): gust/request.hpp.
using GustRequest = gust::Request;

/// \brief The flutter validation (analysis::validated_flutter): the state-space answer
/// checked against p-k on the same tabulated data, the fit adapted.
using FlutterValidation = flutter::ValidationSettings;  ///< flutter/validation.hpp

/// \brief Everything one analysis needs: what io::read_model returns for a model file.
struct Problem {
  std::string name;                                  ///< model name (results only)
  modal::GeneralizedMatrices<double> structure;      ///< Mhh, Khh, Bhh, Mhc, MLh, MLc
  AeroTable table;                                   ///< tabulated Q(ik)
  double reference_speed = 0.0;  ///< b ω_α of a typical section (plots, results), 0: none
  /// Section-load rows (7.22) in the gust results and the export: the load rows of the
  /// table with MLh, MLc (a typical section with loads).
  bool section_loads = false;
  /// The "rfa" fit (of margins, gust, the export, and of flutter when validation is off):
  /// method and its options, lag roots, steady match, root optimization (rfa/fitter.hpp).
  rfa::FitSettings fit;
  std::vector<Sensor> sensors;
  std::vector<Actuator> actuators;
  std::vector<statespace::ControlElement> control;  ///< in series after the sensors, by name
  Eigen::MatrixXd gains;  ///< n_c x n_y, positive feedback u = G y (4.30); empty: open loop only
  Eigen::VectorXd velocities;  ///< major sweep velocities
  int n_dev = 4;
  double density = 0.0;
  double mach = 0.0;
  double required_flutter_velocity = 0.0;  ///< 0: no requirement
  FlutterValidation validation;
  std::vector<margins::Request> margins;
  std::optional<GustRequest> gust;
  std::vector<DesignVariable> design_variables;
  // ---- what the model file says besides the analysis data (io::read_model) ----
  /// The typical section the structure and the table were built from (models::typical_section).
  std::optional<models::TypicalSectionParams> typical_section;
  /// The analyses the model file names ("analyses": fit, flutter, margins, gust); empty: all that apply.
  std::set<std::string> analyses;
  /// Input that is allowed but probably not meant (e.g. negative stiffness), each naming its JSON path.
  std::vector<std::string> warnings;
};

/// \brief What analyze() computes.
struct AnalysisOptions {
  bool flutter = true;  ///< flutter sweeps, p-k, validation, requirement, sensitivities
  bool margins = true;  ///< the margin requests of the problem
  bool gust = true;     ///< the gust request of the problem
  int threads = 1;      ///< threads of the flutter sweeps (>= 1); results identical
  /// Memory a flutter sweep may hold (16 n^2 bytes per point for n states), GiB;
  /// a larger sweep is refused with ase::invalid_input before it starts.
  double max_sweep_gib = 2.0;
  /// Keep the data of the plots: the Nyquist curve of each SISO margin, the output PSDs of the gust.
  bool plot_data = false;
};

/// \brief One progress report: a stage begins (fraction 0), advances (step of total;
/// total 0: unknown) or ends (fraction 1, message: its summary).
struct ProgressEvent {
  enum class Kind { begin, step, end };
  Kind kind = Kind::begin;
  std::string stage;     ///< e.g. "flutter open loop"
  double fraction = 0.0; ///< done, in [0, 1] (0 while the total is unknown)
  std::string message;   ///< summary at the end (may be empty)
  long step = 0, total = 0;
};
/// \brief Optional progress callback; called from one thread at a time.
using ProgressCallback = std::function<void(const ProgressEvent&)>;

namespace detail {
/// A number for messages: the shortest of %.15g..%.17g that reads back exactly.
inline std::string number(double x) {
  char buf[40];
  for (int p = 15; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}
}  // namespace detail

namespace detail {

inline double or_nan(const std::optional<double>& x) {
  return x ? *x : std::numeric_limits<double>::quiet_NaN();
}
inline std::optional<double> finite_or_empty(double x) {
  return std::isfinite(x) ? std::optional<double>(x) : std::nullopt;
}

}  // namespace detail

// ============================================================================
// Building blocks (the pieces analyze() is made of; usable on their own)
// ============================================================================

/// \brief The flight condition at V of the problem (density, Mach, semichord of the table).
inline FlightCondition condition(const Problem& p, double V) {
  FlightCondition c;
  c.velocity = V;
  c.density = p.density;
  c.semichord = p.table.semichord;
  c.mach = p.mach;
  return c;
}

/// \brief The sweep case of the problem (open loop).
inline flutter::SweepCase sweep_case(const Problem& p) {
  flutter::SweepCase sc;
  sc.velocities = p.velocities;
  sc.n_dev = p.n_dev;
  sc.density = p.density;
  sc.mach = p.mach;
  sc.semichord = p.table.semichord;
  return sc;
}

/// \brief The structure with the design variables moved by `dv` from their nominal values.
ASE_INLINE modal::GeneralizedMatrices<double> perturbed(const Problem& p, const Eigen::VectorXd& dv);

/// \brief The fit of the problem's rfa::FitSettings (its method, steady match, optional
/// root optimization). \param on_iteration called per minimum-state iteration (may be empty)
ASE_INLINE rfa::FitResult<double> fit_problem(const Problem& p, std::function<void(int, double)> on_iteration = {});

/// \brief The model file's "rfa.max_iterations": the iteration limit of the problem's own
/// fit (when its method is minimum state) and of the validation's fits.
ASE_INLINE void set_max_iterations(Problem& p, int n);

namespace detail {

/// The eigenvalues of Mhh^-1 Khh (the natural frequencies squared; empty without modes).
ASE_INLINE Eigen::VectorXcd natural_frequency_squares(const modal::GeneralizedMatrices<double>& g);

/// The highest natural frequency sqrt(max eig(Mhh^-1 Khh)) of the structure (0 if none).
ASE_INLINE double highest_natural_frequency(const modal::GeneralizedMatrices<double>& g);

/// Modes without stiffness (rigid-body modes): eigenvalues of Mhh^-1 Khh at most 1e-8
/// of the largest (all of them when the largest is 0).
ASE_INLINE Eigen::Index rigid_body_mode_count(const modal::GeneralizedMatrices<double>& g);

}  // namespace detail

namespace detail {



}  // namespace detail

}  // namespace ase::analysis

#if !ASE_COMPILED
#include "ase/analysis/problem-inl.hpp"
#endif
