// ase::compiled: the explicit instantiations listed at the end of <ase/statespace/plant.hpp>.
// Defining ASE_INSTANTIATE_STATESPACE_PLANT turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_STATESPACE_PLANT 1
#include "ase/statespace/plant.hpp"
