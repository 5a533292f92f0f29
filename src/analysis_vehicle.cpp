// ase::compiled: the definitions of <ase/analysis/vehicle.hpp>, compiled once.
#include "ase/analysis/vehicle-inl.hpp"
