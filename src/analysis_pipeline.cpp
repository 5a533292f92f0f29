// ase::compiled: the explicit instantiations listed at the end of
// <ase/analysis/pipeline.hpp> (analyze, vehicle_export). Defining
// ASE_INSTANTIATE_ANALYSIS_PIPELINE turns that list from extern template declarations
// into definitions, in this translation unit only.
#define ASE_INSTANTIATE_ANALYSIS_PIPELINE 1
#include "ase/analysis/pipeline.hpp"
