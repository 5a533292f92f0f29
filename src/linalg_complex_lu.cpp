// ase::compiled: the definitions of <ase/linalg/complex_lu.hpp>, compiled once.
#include "ase/linalg/complex_lu-inl.hpp"
