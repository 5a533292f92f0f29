// ase::compiled: the definitions of <ase/modal/hset.hpp>, compiled once.
#include "ase/modal/hset-inl.hpp"
