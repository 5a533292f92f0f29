#pragma once
/// \file statespace.hpp
/// \brief Chapter 4: state-space ASE model (module umbrella).
#include "ase/statespace/state_space.hpp"
#include "ase/statespace/plant.hpp"
#include "ase/statespace/operations.hpp"
#include "ase/statespace/control.hpp"
#include "ase/statespace/closed_loop.hpp"
#include "ase/statespace/derivatives.hpp"
