#pragma once
/// \file validation.hpp
/// \brief Settings of the flutter validation: the state-space flutter answer checked
/// against p-k on the same tabulated data, the rational fit adapted until they agree
/// (analysis::validated_flutter): analysis::Problem::validation, what io::read_model
/// returns for a model file's "flutter.validation" (analysis::FlutterValidation).

#include <optional>

#include "ase/rfa/weighting.hpp"

namespace ase::flutter {

/// \brief The tolerances and search limits of the validated flutter answer.
struct ValidationSettings {
  bool enabled = true;                ///< false: the flutter sweep uses the "rfa" fit unchecked
  double speed_tolerance = 1e-3;      ///< relative, first flutter onset
  double frequency_tolerance = 5e-3;  ///< relative, first flutter onset
  int min_lags = 2;                   ///< fewest aerodynamic lags tried
  int max_lags = 8;                   ///< most aerodynamic lags tried (the documented limit)
  bool optimize_roots = true;         ///< also try optimized lag roots where plain fits fail
  bool match_at_flutter = true;       ///< constrain Q_hh at the p-k flutter k, (3.18)/(3.20)
  /// The weighting of the fits (section 3.5); empty ("automatic"): uniform, then physical
  /// at the design velocity when the data allow it. A PhysicalWeighting held here gets the
  /// structure analysed and, when its flight.velocity is 0, the design condition.
  std::optional<rfa::AnyWeighting> weighting;
  double design_fraction = 0.9;       ///< physical weighting at V_d = design_fraction * V_f(p-k)
  /// Minimum-state iteration limit of the validation fits (a model file's "rfa.max_iterations"
  /// sets it and that of the "rfa" fit's method).
  int max_iterations = 50;
};

}  // namespace ase::flutter
