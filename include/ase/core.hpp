#pragma once
/// \file core.hpp
/// \brief Core vocabulary: scalars, sizes, errors, validation, dual numbers, and the exchange types
/// (tabulated aerodynamics, rational approximation, flight condition).
#include "ase/core/aero_table.hpp"
#include "ase/core/approximation.hpp"
#include "ase/core/bracketing.hpp"
#include "ase/core/config.hpp"
#include "ase/core/dims.hpp"
#include "ase/core/dual.hpp"
#include "ase/core/error.hpp"
#include "ase/core/flight_condition.hpp"
#include "ase/core/minimize.hpp"
#include "ase/core/parallel.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/types.hpp"
#include "ase/core/validate.hpp"
