// ase::compiled: the explicit instantiations listed at the end of <ase/gust/spectrum.hpp>.
// Defining ASE_INSTANTIATE_GUST_SPECTRUM turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_GUST_SPECTRUM 1
#include "ase/gust/spectrum.hpp"
