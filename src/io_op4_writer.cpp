// ase::compiled: the definitions of <ase/io/op4_writer.hpp>, compiled once.
#include "ase/io/op4_writer-inl.hpp"
