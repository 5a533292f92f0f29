// ase::compiled: the definitions of <ase/io/op4.hpp>, compiled once.
#include "ase/io/op4-inl.hpp"
