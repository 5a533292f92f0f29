// ase::compiled: the definitions of <ase/flutter/sensitivity.hpp>, compiled once.
#include "ase/flutter/sensitivity-inl.hpp"
