// The one instantiation of the model fixtures declared in support/models_fixture.hpp.
#include "ase/flutter/k_method.hpp"
#include "ase/models/flutter_reference.hpp"
#include "ase/models/strip_wing.hpp"

namespace ase::models {
template ModelData strip_wing<>(const StripWingParams&, const Eigen::VectorXd&);
template ModelData free_free_strip_wing<>();
}  // namespace ase::models
#if !ASE_COMPILED
namespace ase::flutter {
template KMethodResult k_method<models::ModelData>(const models::ModelData&, const KMethodOptions&);
}  // namespace ase::flutter
#endif
