// ase::compiled: the definitions of <ase/io/file.hpp>, compiled once.
#include "ase/io/file-inl.hpp"
