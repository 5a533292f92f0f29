// ase::compiled: the definitions of <ase/flutter/pk.hpp> and the explicit instantiations
// listed at its end. Defining ASE_INSTANTIATE_FLUTTER_PK turns that list from extern
// template declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_FLUTTER_PK 1
#include "ase/flutter/pk.hpp"
#include "ase/flutter/pk-inl.hpp"
