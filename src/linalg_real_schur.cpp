// ase::compiled: the definitions of <ase/linalg/real_schur.hpp>, compiled once.
#include "ase/linalg/real_schur-inl.hpp"
