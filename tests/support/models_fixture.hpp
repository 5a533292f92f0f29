#pragma once
// The strip-wing model and the exact k-method reference as fixtures of the modules that
// only use them as input (flutter, analysis, rfa): explicit instantiation declarations
// here, the one definition in tests/support/models_fixture.cpp (library
// ase_test_models), instead of an instantiation in every module (together about a third
// of test_flutter's compile; issue 14). strip_wing is tested in tests/models, which
// does not include this header; the k-method in tests/flutter/test_k_method.cpp. Calls
// are unchanged (ase::models::strip_wing(...), ase::flutter::k_method(model)); include
// this header before the first call.
#include <Eigen/Core>

#include "ase/flutter/k_method.hpp"
#include "ase/models/flutter_reference.hpp"
#include "ase/models/strip_wing.hpp"

namespace ase::models {
extern template ModelData strip_wing<>(const StripWingParams&, const Eigen::VectorXd&);
extern template ModelData free_free_strip_wing<>();
}  // namespace ase::models
#if !ASE_COMPILED  // in compiled mode ase::compiled declares and defines these
namespace ase::flutter {
extern template KMethodResult k_method<models::ModelData>(const models::ModelData&, const KMethodOptions&);
}  // namespace ase::flutter
#endif
