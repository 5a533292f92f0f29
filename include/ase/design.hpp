#pragma once
/// \file design.hpp
/// \brief The design loop: design problem, constraint values and Jacobians,
/// the optimizer interface and the driver. The NLopt back end is the opt-in header
/// ase/design/nlopt.hpp (links NLopt).
#include "ase/design/adapter.hpp"
#include "ase/design/evaluate.hpp"
#include "ase/design/problem.hpp"
#include "ase/design/driver.hpp"
#include "ase/design/optimizer.hpp"
