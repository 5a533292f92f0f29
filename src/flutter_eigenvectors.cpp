// ase::compiled: the definitions of <ase/flutter/eigenvectors.hpp>, compiled once.
#include "ase/flutter/eigenvectors-inl.hpp"
