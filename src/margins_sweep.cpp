// ase::compiled: the explicit instantiations listed at the end of <ase/margins/sweep.hpp>.
// Defining ASE_INSTANTIATE_MARGINS_SWEEP turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_MARGINS_SWEEP 1
#include "ase/margins/sweep.hpp"
