#pragma once
/// \file sweep.hpp
/// \brief Reference SISO margins from a frequency sweep with bracketed root
/// refinement: the independent check of siso_margins (Eqs. (6.10)-(6.20)) and the
/// baseline of bench_margins.
///
/// A sign change of \f$ \mathrm{Im}\,T/|T| \f$ (phase crossover) or of \f$ \log|T| \f$
/// (gain crossover) between neighbouring grid frequencies brackets a crossing, which
/// the Illinois variant of regula falsi (ase::illinois_root, core/bracketing.hpp)
/// refines to the bracket width `rel_tol * omega`. It uses no eigenvalues and no derivatives, but it finds
/// only the crossings the grid resolves: two crossings closer than one grid step are missed.

#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/Core>

#include "ase/core/bracketing.hpp"
#include "ase/core/config.hpp"
#include "ase/margins/siso.hpp"

namespace ase::margins {

/// \brief Options of siso_margins_sweep (the margin sweep; not ase::flutter::SweepOptions,
/// the options of the flutter sweep).
struct MarginSweepOptions {
  double rel_tol = 1e-15;  ///< bracket width at which refinement stops, relative to omega
  int max_iter = 200;      ///< refinement iterations per bracket
  double zero_tol = 1e-10; ///< phase crossovers with |T| <= zero_tol * gain_scale() are not reported
};

namespace detail {
/// The bracketed root of f on [a, b] (core/bracketing.hpp) with the sweep's tolerances;
/// the last iterate if max_iter is reached (the reference sweep reports no status).
template <class F>
double sweep_root(const F& f, double a, double b, double fa, double fb, const MarginSweepOptions& opt) {
  BracketOptions bo;
  bo.rel_tol = opt.rel_tol;
  bo.max_iter = opt.max_iter;
  return illinois_root(f, a, b, fa, fb, bo).x;
}
}  // namespace detail

/// \brief SISO margins of an open loop from a frequency sweep on `omega` (positive,
/// strictly increasing) plus the crossings at omega = 0 and infinity; same
/// definitions and result type as siso_margins (double only).
ASE_INLINE SisoMargins<double> siso_margins_sweep(const OpenLoop<double>& ol,
                                       const Eigen::VectorXd& omega,
                                       const MarginSweepOptions& opt = {});

}  // namespace ase::margins


#if !ASE_COMPILED
#include "ase/margins/sweep-inl.hpp"
#endif
