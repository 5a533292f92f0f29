// ase::compiled: the definitions of <ase/rfa/weighting.hpp>, compiled once.
#include "ase/rfa/weighting-inl.hpp"
