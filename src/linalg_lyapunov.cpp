// ase::compiled: the explicit instantiations listed at the end of <ase/linalg/lyapunov.hpp>.
// Defining ASE_INSTANTIATE_LINALG_LYAPUNOV turns that list from extern template
// declarations into definitions, in this translation unit only.
#define ASE_INSTANTIATE_LINALG_LYAPUNOV 1
#include "ase/linalg/lyapunov.hpp"
