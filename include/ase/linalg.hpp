#pragma once
/// \file linalg.hpp
/// \brief Module umbrella for ase/linalg/ : Lyapunov and Sylvester solvers, and
/// their optional LAPACK kernels (active with ASE_USE_LAPACK).
#include "ase/core.hpp"
#include "ase/linalg/lapack.hpp"
#include "ase/linalg/lyapunov.hpp"
