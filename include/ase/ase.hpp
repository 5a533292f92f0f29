#pragma once
/// \file ase.hpp
/// \brief Umbrella header: every public component of ase (the optional ase/io
/// headers, which need nlohmann/json, are included separately).
#include "ase/core.hpp"
#include "ase/linalg.hpp"
#include "ase/modal.hpp"
#include "ase/models.hpp"
#include "ase/rfa.hpp"
#include "ase/statespace.hpp"
#include "ase/flutter.hpp"
#include "ase/margins.hpp"
#include "ase/gust.hpp"
#include "ase/analysis.hpp"
