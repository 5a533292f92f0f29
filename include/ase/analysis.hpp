#pragma once
/// \file analysis.hpp
/// \brief Umbrella of the analysis pipelines: validated_flutter (state space
/// checked against p-k on the same tabulated data, fit adapted until they agree) and
/// analyze (the whole analysis of the `ase` program: fit, flutter, margins, gust,
/// sensitivities). Model files and the results JSON are ase/io.hpp (nlohmann/json,
/// target ase::io).
#include "ase/analysis/pipeline.hpp"
#include "ase/analysis/validated_flutter.hpp"
