// ase::io_compiled: the definitions of <ase/io/results_json.hpp>, compiled once.
#include "ase/io/results_json-inl.hpp"
