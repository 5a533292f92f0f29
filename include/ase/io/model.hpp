#pragma once
/// \file model.hpp
/// \brief The JSON model file of the `ase` program (docs/model-format.md):
/// parsing into the analysis::Problem it describes, with errors that name the JSON path, e.g.
/// `model.flight.velocities[3]: expected a positive number, found -1`.
///
/// Every object is checked for unknown keys; matrices are arrays of rows and
/// their shapes are checked against the model's sizes. Matrices may be given
/// inline or taken from a NASTRAN OUTPUT4 file (`{"op4": FILE, "name": NAME}`),
/// resolved relative to the model file's directory.
///
/// The reader returns library types where the library has one: ase::models::TypicalSectionParams
/// (flap a models::FlapKind), ase::Sensor (kind a SensorKind), ase::Actuator,
/// ase::statespace::ControlElement, the fit's method and the validation's weighting as run-time policy
/// values (rfa::AnyMethod, rfa::AnyWeighting), gust::FilterKind. Each
/// string of the file is parsed once, here, with the message that names its JSON path.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "ase/analysis/problem.hpp"
#include "ase/core/config.hpp"
#include "ase/io/op4.hpp"

namespace ase::io {

/// \brief Limits of the model reader (docs/model-format.md, "Limits"). A model
/// beyond one is refused with a message that names the limit.
struct ModelLimits {
  /// Largest model file read_model() reads, in bytes (256 MiB).
  std::uintmax_t max_file_bytes = std::uintmax_t(1) << 28;
  /// Deepest nesting of JSON arrays and objects (a model needs 5).
  int max_depth = 64;
  /// Largest number of flutter sweep points, (velocities - 1) * n_dev + 1. Each
  /// point holds every root of the system, so memory grows with points x states.
  Eigen::Index max_sweep_points = 100000;
  /// Most structural modes nh (the state space has 2 nh + lag states, dense).
  Eigen::Index max_modes = 5000;
  /// The OUTPUT4 files the model references are read with these limits.
  Op4ReadOptions op4;
};

/// \brief Parses a model from JSON text. `directory` resolves relative OP4 paths.
/// \throws ase::invalid_input with the JSON path of the offending value.
ASE_INLINE analysis::Problem parse_model(const std::string& text, const std::string& directory = "",
                                         const std::string& source = "model", const ModelLimits& limits = {});

/// \brief Reads a model file; relative OP4 paths are resolved from its directory.
/// Only regular files are read (read_regular_file()), up to ModelLimits::max_file_bytes.
ASE_INLINE analysis::Problem read_model(const std::string& path, const ModelLimits& limits = {});

}  // namespace ase::io

#if !ASE_COMPILED
#include "ase/io/model-inl.hpp"
#endif
