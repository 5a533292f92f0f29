#pragma once
/// \file rfa.hpp
/// \brief Chapter 3: rational aerodynamic approximation (module umbrella).
#include "ase/rfa/approximation.hpp"
#include "ase/rfa/constraints.hpp"
#include "ase/rfa/weighting.hpp"
#include "ase/rfa/options.hpp"
#include "ase/rfa/term_solver.hpp"
#include "ase/rfa/roger.hpp"
#include "ase/rfa/minimum_state.hpp"
#include "ase/rfa/fitter.hpp"
#include "ase/rfa/root_optimization.hpp"
