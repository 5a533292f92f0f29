// ase::compiled: the Eigen decompositions listed in <ase/core/decompositions.hpp>.
// Defining ASE_INSTANTIATE_CORE_DECOMPOSITIONS turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_CORE_DECOMPOSITIONS 1
#include "ase/core/decompositions.hpp"
