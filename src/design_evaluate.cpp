// ase::compiled: the definitions of <ase/design/evaluate.hpp>, compiled once.
#include "ase/design/evaluate-inl.hpp"
