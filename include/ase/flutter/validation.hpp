#pragma once
/// \file validation.hpp
/// \brief Settings of the flutter validation: the state-space flutter answer checked
/// against p-k on the same tabulated data, the rational fit adapted until they agree
/// (analysis::validated_flutter). One type for the model-file reader
/// (io::ModelSpec::validation, "flutter.validation") and the analysis pipeline
/// (analysis::FlutterValidation).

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
  /// automatic, uniform, normalization or physical
  rfa::WeightingChoice weighting = rfa::WeightingChoice::automatic;
  double design_fraction = 0.9;       ///< physical weighting at V_d = design_fraction * V_f(p-k)
};

}  // namespace ase::flutter
