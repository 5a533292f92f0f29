// ase::compiled: the definitions of <ase/models/strip_wing.hpp>, compiled once.
#include "ase/models/strip_wing-inl.hpp"
