// ase::compiled: the explicit instantiations listed at the end of <ase/flutter/continuation.hpp>.
// Defining ASE_INSTANTIATE_FLUTTER_CONTINUATION turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_FLUTTER_CONTINUATION 1
#include "ase/flutter/continuation.hpp"
