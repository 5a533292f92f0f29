// ase::compiled: the definitions of <ase/io/svg.hpp>, compiled once.
#include "ase/io/svg-inl.hpp"
