// ase::compiled: the definitions of <ase/flutter/k_method.hpp>, compiled once.
#include "ase/flutter/k_method-inl.hpp"
