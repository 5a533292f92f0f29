// ase::compiled: the definitions of <ase/margins/mimo.hpp>, compiled once.
#include "ase/margins/mimo-inl.hpp"
