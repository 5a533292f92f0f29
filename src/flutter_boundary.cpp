// ase::compiled: the definitions of <ase/flutter/boundary.hpp>, compiled once.
#include "ase/flutter/boundary-inl.hpp"
