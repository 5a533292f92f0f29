// ase::compiled: the definitions of <ase/margins/sweep.hpp>, compiled once.
#include "ase/margins/sweep-inl.hpp"
