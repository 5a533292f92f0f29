// ase::compiled: the definitions of <ase/linalg/eigen_solver.hpp>, compiled once.
#include "ase/linalg/eigen_solver-inl.hpp"
