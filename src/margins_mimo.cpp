// ase::compiled: the explicit instantiations listed at the end of <ase/margins/mimo.hpp>.
// Defining ASE_INSTANTIATE_MARGINS_MIMO turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_MARGINS_MIMO 1
#include "ase/margins/mimo.hpp"
