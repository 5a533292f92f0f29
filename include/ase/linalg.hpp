#pragma once
/// \file linalg.hpp
/// \brief Module umbrella for ase/linalg/ : Lyapunov and Sylvester solvers, and
/// their optional LAPACK kernels (active with ASE_USE_LAPACK), the real eigen-solver
/// of the flutter sweeps (RealEigenSolver: LAPACK dgeev or Eigen), the complex LU of p-k's
/// Newton steps (ComplexLU: LAPACK zgetrf or Eigen), the LU of a shifted
/// Hessenberg matrix (HessenbergLU), and dual-number linear
/// solves by one plain factorization (DualPartialPivLU).
#include "ase/core.hpp"
#include "ase/linalg/dual_solve.hpp"
#include "ase/linalg/complex_lu.hpp"
#include "ase/linalg/eigen_solver.hpp"
#include "ase/linalg/lapack.hpp"
#include "ase/linalg/hessenberg_lu.hpp"
#include "ase/linalg/lyapunov.hpp"
