// ase::compiled: the definitions of <ase/flutter/continuation.hpp>, compiled once.
#include "ase/flutter/continuation-inl.hpp"
