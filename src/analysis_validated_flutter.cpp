// ase::compiled: the explicit instantiations listed at the end of
// <ase/analysis/validated_flutter.hpp>. Defining ASE_INSTANTIATE_ANALYSIS_VALIDATED_FLUTTER
// turns that list from extern template declarations into definitions, in this
// translation unit only.
#define ASE_INSTANTIATE_ANALYSIS_VALIDATED_FLUTTER 1
#include "ase/analysis/validated_flutter.hpp"
