// ase::compiled: the explicit instantiations listed at the end of <ase/gust/response.hpp>.
// Defining ASE_INSTANTIATE_GUST_RESPONSE turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_GUST_RESPONSE 1
#include "ase/gust/response.hpp"
