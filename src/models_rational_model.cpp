// ase::compiled: the definitions of <ase/models/rational_model.hpp>, compiled once.
#include "ase/models/rational_model-inl.hpp"
