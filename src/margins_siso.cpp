// ase::compiled: the explicit instantiations listed at the end of <ase/margins/siso.hpp>.
// Defining ASE_INSTANTIATE_MARGINS_SISO turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_MARGINS_SISO 1
#include "ase/margins/siso.hpp"
