// ase::io_compiled: the definitions of <ase/io/model.hpp>, compiled once.
#include "ase/io/model-inl.hpp"
