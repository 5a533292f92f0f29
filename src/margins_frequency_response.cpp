// ase::compiled: the definitions of <ase/margins/frequency_response.hpp>, compiled once.
#include "ase/margins/frequency_response-inl.hpp"
