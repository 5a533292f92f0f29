// ase::compiled: the definitions of <ase/rfa/term_solver.hpp>, compiled once.
#include "ase/rfa/term_solver-inl.hpp"
