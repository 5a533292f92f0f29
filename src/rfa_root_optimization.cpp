// ase::compiled: the definitions of <ase/rfa/root_optimization.hpp>, compiled once.
#include "ase/rfa/root_optimization-inl.hpp"
