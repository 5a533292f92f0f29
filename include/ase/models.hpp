#pragma once
/// \file models.hpp
/// \brief Module umbrella for ase/models/ : canonical models (typical section, strip wing, synthetic,
/// exact rational models, the typical section in the Laplace domain).
#include "ase/core.hpp"
#include "ase/models/typical_section.hpp"
#include "ase/models/strip_wing.hpp"
#include "ase/models/rational_model.hpp"
#include "ase/models/theodorsen_laplace.hpp"
#if __has_include("ase/models/synthetic.hpp")
#include "ase/models/synthetic.hpp"
#endif
