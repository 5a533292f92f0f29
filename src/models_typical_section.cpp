// ase::compiled: the definitions of <ase/models/typical_section.hpp>, compiled once.
#include "ase/models/typical_section-inl.hpp"
