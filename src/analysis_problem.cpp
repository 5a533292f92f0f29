// ase::compiled: the definitions of <ase/analysis/problem.hpp>, compiled once.
#include "ase/analysis/problem-inl.hpp"
