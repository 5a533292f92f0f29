// ase::compiled: the definitions of <ase/core/parallel.hpp>, compiled once.
#include "ase/core/parallel-inl.hpp"
