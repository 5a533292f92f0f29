// ase::compiled: the explicit instantiations listed at the end of <ase/flutter/k_method.hpp>.
// Defining ASE_INSTANTIATE_FLUTTER_K_METHOD turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_FLUTTER_K_METHOD 1
#include "ase/flutter/k_method.hpp"
