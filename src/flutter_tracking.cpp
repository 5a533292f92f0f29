// ase::compiled: the definitions of <ase/flutter/tracking.hpp>, compiled once.
#include "ase/flutter/tracking-inl.hpp"
