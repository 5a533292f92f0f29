// ase::compiled: the definitions of <ase/analysis/gust_setup.hpp>, compiled once.
#include "ase/analysis/gust_setup-inl.hpp"
