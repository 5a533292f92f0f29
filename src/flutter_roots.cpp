// ase::compiled: the definitions of <ase/flutter/roots.hpp>, compiled once.
#include "ase/flutter/roots-inl.hpp"
