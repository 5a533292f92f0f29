// ase::compiled: the definitions of <ase/design/driver.hpp>, compiled once.
#include "ase/design/driver-inl.hpp"
