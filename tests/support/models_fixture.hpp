#pragma once
// The strip-wing model and the exact k-method reference as fixtures of the modules that
// only use them as input (flutter, analysis, rfa): explicit instantiation declarations
// here, the one definition in tests/support/models_fixture.cpp (library
// ase_test_models), instead of an instantiation in every module (together about a third
// of test_flutter's compile; issue 14). The functions themselves are tested in
// tests/models, which does not include this header. Calls are unchanged
// (ase::models::strip_wing(...)); include this header before the first call.
#include <Eigen/Core>

#include "ase/models/flutter_reference.hpp"
#include "ase/models/strip_wing.hpp"

namespace ase::models {
extern template ModelData strip_wing<>(const StripWingParams&, const Eigen::VectorXd&);
extern template ModelData free_free_strip_wing<>();
#if !ASE_COMPILED  // in compiled mode ase::compiled declares and defines these
extern template FlutterReferenceResult flutter_reference<>(
    const Eigen::MatrixXd&, const Eigen::MatrixXd&, const Eigen::MatrixXd&,
    const std::function<Eigen::MatrixXcd(double)>&, double, double, const FlutterReferenceOptions&);
extern template FlutterReferenceResult flutter_reference<>(const ModelData&, const FlutterReferenceOptions&);
#endif
}  // namespace ase::models
