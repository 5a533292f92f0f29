// ase::compiled: the definitions of <ase/rfa/constraints.hpp>, compiled once.
#include "ase/rfa/constraints-inl.hpp"
