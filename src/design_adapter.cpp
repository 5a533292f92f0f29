// ase::compiled: the definitions of <ase/design/adapter.hpp>, compiled once.
#include "ase/design/adapter-inl.hpp"
