// ase::compiled: the definitions of <ase/rfa/minimum_state.hpp>, compiled once.
#include "ase/rfa/minimum_state-inl.hpp"
