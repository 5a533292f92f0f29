// ase::compiled: the definitions of <ase/models/synthetic.hpp>, compiled once.
#include "ase/models/synthetic-inl.hpp"
