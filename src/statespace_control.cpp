// ase::compiled: the definitions of <ase/statespace/control.hpp>, compiled once.
#include "ase/statespace/control-inl.hpp"
