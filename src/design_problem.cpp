// ase::compiled: the definitions of <ase/design/problem.hpp>, compiled once.
#include "ase/design/problem-inl.hpp"
