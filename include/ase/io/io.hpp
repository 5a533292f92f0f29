#pragma once
/// \file io.hpp
/// \brief Umbrella of the optional ase::io target (links nlohmann/json):
/// NASTRAN OUTPUT4 matrices, the JSON model file, SVG plots.
#include "ase/io/file.hpp"
#include "ase/io/model.hpp"
#include "ase/io/op4.hpp"
#include "ase/io/svg.hpp"
