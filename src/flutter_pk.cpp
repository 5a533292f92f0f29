// ase::compiled: the explicit instantiations listed at the end of <ase/flutter/pk.hpp>.
// Defining ASE_INSTANTIATE_FLUTTER_PK turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_FLUTTER_PK 1
#include "ase/flutter/pk.hpp"
