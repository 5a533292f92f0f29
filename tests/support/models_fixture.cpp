// The one instantiation of the model fixtures declared in support/models_fixture.hpp.
#include "ase/models/flutter_reference.hpp"
#include "ase/models/strip_wing.hpp"

namespace ase::models {
template ModelData strip_wing<>(const StripWingParams&, const Eigen::VectorXd&);
template ModelData free_free_strip_wing<>();
#if !ASE_COMPILED
template FlutterReferenceResult flutter_reference<>(
    const Eigen::MatrixXd&, const Eigen::MatrixXd&, const Eigen::MatrixXd&,
    const std::function<Eigen::MatrixXcd(double)>&, double, double, const FlutterReferenceOptions&);
template FlutterReferenceResult flutter_reference<>(const ModelData&, const FlutterReferenceOptions&);
#endif
}  // namespace ase::models
