// ase::compiled: the definitions of <ase/margins/siso_sensitivity.hpp>, compiled once.
#include "ase/margins/siso_sensitivity-inl.hpp"
