// ase::compiled: the definitions of <ase/io/nastran_aero.hpp>, compiled once.
#include "ase/io/nastran_aero-inl.hpp"
