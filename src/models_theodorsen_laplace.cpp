// ase::compiled: the definitions of <ase/models/theodorsen_laplace.hpp>, compiled once.
#include "ase/models/theodorsen_laplace-inl.hpp"
