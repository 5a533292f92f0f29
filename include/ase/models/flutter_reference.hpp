#pragma once
/// \file flutter_reference.hpp
/// \brief Deprecated: the exact k-method flutter solution moved to flutter/k_method.hpp
/// (`ase::flutter::k_method`, `KMethodOptions`, `KMethodResult`, `KMethodCrossing`).
///
/// The old names stay here for one release as deprecated forwards. One change is not
/// source compatible: a crossing is now a flutter::Crossing, whose speed is the
/// accessor `speed()` (FlutterCrossing had a field `speed`; its `frequency` field is
/// the interpolated frequency, `omega()` the best one, equal here).

#include <functional>

#include <Eigen/Core>

#include "ase/flutter/k_method.hpp"
#include "ase/models/typical_section.hpp"

namespace ase::models {

/// \brief Deprecated name of flutter::KMethodOptions.
using FlutterReferenceOptions [[deprecated("use ase::flutter::KMethodOptions (ase/flutter/k_method.hpp)")]] =
    flutter::KMethodOptions;
/// \brief Deprecated name of flutter::KMethodCrossing (its speed is now `speed()`).
using FlutterCrossing [[deprecated("use ase::flutter::KMethodCrossing (ase/flutter/k_method.hpp)")]] =
    flutter::KMethodCrossing;
/// \brief Deprecated name of flutter::KMethodResult.
using FlutterReferenceResult [[deprecated("use ase::flutter::KMethodResult (ase/flutter/k_method.hpp)")]] =
    flutter::KMethodResult;

/// \brief Deprecated: flutter::k_method for generalized matrices and an exact Q(ik).
template <class = void>
[[deprecated("use ase::flutter::k_method (ase/flutter/k_method.hpp)")]] flutter::KMethodResult
flutter_reference(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K, const Eigen::MatrixXd& B,
                  const std::function<Eigen::MatrixXcd(double)>& Q, double density, double semichord,
                  const flutter::KMethodOptions& opt = {}) {
  return flutter::k_method(M, K, B, Q, density, semichord, opt);
}

/// \brief Deprecated: flutter::k_method of a model (structure and ModelData::exact).
template <class = void>
[[deprecated("use ase::flutter::k_method (ase/flutter/k_method.hpp)")]] flutter::KMethodResult
flutter_reference(const ModelData& model, const flutter::KMethodOptions& opt = {}) {
  return flutter::k_method(model, opt);
}

}  // namespace ase::models

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
// flutter::k_method of a ModelData (the matrix overload is listed in flutter/k_method.hpp)
#if ASE_INSTANTIATE_MODELS_FLUTTER_REFERENCE
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::flutter {
ASE_INST_ KMethodResult k_method<models::ModelData>(const models::ModelData&, const KMethodOptions&);
}  // namespace ase::flutter
#undef ASE_INST_
#endif
