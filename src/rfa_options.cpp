// ase::compiled: the definitions of <ase/rfa/options.hpp>, compiled once.
#include "ase/rfa/options-inl.hpp"
