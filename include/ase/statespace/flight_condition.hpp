#pragma once
/// \file flight_condition.hpp
/// \brief ase::FlightCondition (velocity, density, reference semichord).
///
/// The type is defined in ase/core/flight_condition.hpp: rfa (physical weighting),
/// statespace and flutter all take it, and exchange types live in core so that no
/// module includes a later one (docs/architecture.md, "Layers"; ctest `layering`).
/// Kept as an include for existing code.
#include "ase/core/flight_condition.hpp"
