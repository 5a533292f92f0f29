#pragma once
/// \file flutter.hpp
/// \brief Module umbrella for ase/flutter/ : chapter 5, flutter — roots and
/// damping constraints (5.1), eigenvectors and sensitivities (5.2)-(5.18),
/// the flutter boundary (5.19)-(5.24) with robust branch tracking (all
/// branches, or selected ones by continuation), the
/// frequency-domain p-k cross-check and the exact k-method reference.
#include "ase/core.hpp"
#include "ase/flutter/roots.hpp"
#include "ase/flutter/eigenvectors.hpp"
#include "ase/flutter/sensitivity.hpp"
#include "ase/flutter/tracking.hpp"
#include "ase/flutter/sweep.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/flutter/continuation.hpp"
#include "ase/flutter/validation.hpp"
#include "ase/flutter/pk.hpp"
#include "ase/flutter/k_method.hpp"
