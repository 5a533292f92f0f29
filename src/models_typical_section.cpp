// ase::compiled: the explicit instantiations listed at the end of <ase/models/typical_section.hpp>.
// Defining ASE_INSTANTIATE_MODELS_TYPICAL_SECTION turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_MODELS_TYPICAL_SECTION 1
#include "ase/models/typical_section.hpp"
