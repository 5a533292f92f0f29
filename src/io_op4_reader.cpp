// ase::compiled: the definitions of <ase/io/op4_reader.hpp>, compiled once.
#include "ase/io/op4_reader-inl.hpp"
