// ase::compiled: the explicit instantiations listed at the end of <ase/flutter/boundary.hpp>.
// Defining ASE_INSTANTIATE_FLUTTER_BOUNDARY turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_FLUTTER_BOUNDARY 1
#include "ase/flutter/boundary.hpp"
