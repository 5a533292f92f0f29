// ase::compiled: the definitions of <ase/flutter/sweep.hpp>, compiled once.
#include "ase/flutter/sweep-inl.hpp"
