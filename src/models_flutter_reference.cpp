// ase::compiled: the explicit instantiations listed at the end of <ase/models/flutter_reference.hpp>.
// Defining ASE_INSTANTIATE_MODELS_FLUTTER_REFERENCE turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_MODELS_FLUTTER_REFERENCE 1
#include "ase/models/flutter_reference.hpp"
