#pragma once
/// \file io.hpp
/// \brief Umbrella of the files of ase (target ase::io; needs nlohmann/json): the JSON model
/// file (io::read_model -> analysis::Problem), the results JSON, NASTRAN OUTPUT4 matrices
/// (reader, writer, the split of tabulated aerodynamics into an AeroTable), SVG plots and the
/// file helpers (regular files only, written whole or not at all). Not in <ase/ase.hpp>,
/// which stays Eigen-only.
#include "ase/io/file.hpp"
#include "ase/io/model.hpp"
#include "ase/io/nastran_aero.hpp"
#include "ase/io/op4.hpp"
#include "ase/io/op4_reader.hpp"
#include "ase/io/op4_writer.hpp"
#include "ase/io/results_json.hpp"
#include "ase/io/svg.hpp"
