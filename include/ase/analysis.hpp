#pragma once
/// \file analysis.hpp
/// \brief Umbrella of the analysis pipelines: validated_flutter (state space
/// checked against p-k on the same tabulated data, fit adapted until they agree).
#include "ase/analysis/validated_flutter.hpp"
