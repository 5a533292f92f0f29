// ase::compiled: the definitions of <ase/analysis/pipeline.hpp>, compiled once.
#include "ase/analysis/pipeline-inl.hpp"
