#pragma once
/// \file modal.hpp
/// \brief Chapter 2: generalized matrices under design changes (module umbrella).
#include "ase/modal/damping.hpp"
#include "ase/modal/design_model.hpp"
#include "ase/modal/design_variable.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/modal/hset.hpp"
#include "ase/modal/modes.hpp"
#include "ase/modal/transform.hpp"
