// ase::compiled: the definitions of <ase/core/validate.hpp>, compiled once.
#include "ase/core/validate-inl.hpp"
