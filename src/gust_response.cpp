// ase::compiled: the definitions of <ase/gust/response.hpp> and the explicit instantiations
// listed at its end. Defining ASE_INSTANTIATE_GUST_RESPONSE turns that list from extern
// template declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_GUST_RESPONSE 1
#include "ase/gust/response.hpp"
#include "ase/gust/response-inl.hpp"
