// ase::compiled: the definitions of <ase/analysis/validated_flutter.hpp> and its list of
// explicit instantiations, compiled once.
#define ASE_INSTANTIATE_ANALYSIS_VALIDATED_FLUTTER 1
#include "ase/analysis/validated_flutter-inl.hpp"
