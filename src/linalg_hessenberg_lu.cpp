// ase::compiled: the definitions of <ase/linalg/hessenberg_lu.hpp>, compiled once.
#include "ase/linalg/hessenberg_lu-inl.hpp"
