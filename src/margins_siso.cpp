// ase::compiled: the definitions of <ase/margins/siso.hpp> and the explicit instantiations
// listed at its end. Defining ASE_INSTANTIATE_MARGINS_SISO turns that list from extern
// template declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_MARGINS_SISO 1
#include "ase/margins/siso.hpp"
#include "ase/margins/siso-inl.hpp"
