// ase::compiled: the definitions of <ase/gust/spectrum.hpp>, compiled once.
#include "ase/gust/spectrum-inl.hpp"
