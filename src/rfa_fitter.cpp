// ase::compiled: the explicit instantiations listed at the end of <ase/rfa/fitter.hpp>.
// Defining ASE_INSTANTIATE_RFA_FITTER turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_RFA_FITTER 1
#include "ase/rfa/fitter.hpp"
