// ase::compiled: the explicit instantiations listed at the end of <ase/core/approximation.hpp>.
#define ASE_INSTANTIATE_CORE_APPROXIMATION 1
#include "ase/core/approximation.hpp"
