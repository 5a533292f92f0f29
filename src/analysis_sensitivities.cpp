// ase::compiled: the definitions of <ase/analysis/sensitivities.hpp>, compiled once.
#include "ase/analysis/sensitivities-inl.hpp"
