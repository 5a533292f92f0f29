// ase::compiled: the definitions of <ase/rfa/fitter.hpp>, compiled once.
#include "ase/rfa/fitter-inl.hpp"
