// The library ase_test_models of the modules that include support/models_fixture.hpp.
#include "support/models_fixture.hpp"
