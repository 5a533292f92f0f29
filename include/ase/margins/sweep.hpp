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
#include "ase/core/dependent.hpp"
#include "ase/margins/siso.hpp"

namespace ase::margins {

/// \brief Options of siso_margins_sweep (the margin sweep; not ase::flutter::SweepOptions,
/// the options of the flutter sweep).
struct MarginSweepOptions {
  double rel_tol = 1e-15;  ///< bracket width at which refinement stops, relative to omega
  int max_iter = 200;      ///< refinement iterations per bracket
  double zero_tol = 1e-10; ///< phase crossovers with |T| <= zero_tol * gain_scale() are not reported
};

/// The old name, kept one release (issue 15 item 5: one name per concept).
using SweepOptions [[deprecated("use ase::margins::MarginSweepOptions (margins/sweep.hpp)")]] =
    MarginSweepOptions;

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
template <class Defer = void>
SisoMargins<double> siso_margins_sweep(const OpenLoop<double>& ol,
                                       const Eigen::VectorXd& omega,
                                       const MarginSweepOptions& opt = {}) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  const char* where = "ase::margins::siso_margins_sweep";
  validate::finite(where, "omega", omega);
  validate::strictly_increasing(where, "omega", omega);
  ASE_THROW_UNLESS(omega.size() >= 2 && omega(0) > 0,
                   where << ": argument 'omega' must hold >= 2 positive frequencies; found "
                         << omega.size() << " starting at " << (omega.size() ? omega(0) : 0.0));
  SisoMargins<double> out;
  out.input = ol.input;
  out.output = ol.output;
  if (ol.status != Status::ok) {
    out.status = ol.status;
    return out;
  }
  const double d = ol.d;
  if (!scalar_loop_well_posed(d)) {  // the closed-loop kernel's test, as siso_margins
    out.status = Status::ill_posed;
    return out;
  }
  out.closed_loop_abscissa = spectral_abscissa(MatrixXd(ol.A + ol.b * ol.c / (1 - d)));
  if (!(out.closed_loop_abscissa < 0)) {
    out.status = Status::unstable;
    return out;
  }
  out.dbar = 1 - d * d;
  out.dbar_zero = std::abs(out.dbar) <= 1e-12;
  const SisoResponse r(ol.A, ol.b, ol.c, d);
  const auto fphase = [&](double w) {
    const std::complex<double> T = r(w);
    return T.imag() / std::abs(T);
  };
  const auto fgain = [&](double w) { return std::log(std::abs(r(w))); };
  const Index N = omega.size();
  VectorXd fp(N), fg(N);
  for (Index k = 0; k < N; ++k) {
    const std::complex<double> T = r(omega(k));
    fp(k) = T.imag() / std::abs(T);
    fg(k) = std::log(std::abs(T));
  }
  const std::complex<double> T0 = r(0.0);
  const double negligible = opt.zero_tol * r.gain_scale();
  if (ol.A.rows() > 0 && detail::finite(T0) && std::abs(T0.real()) > negligible) {
    PhaseCrossover<double> p;
    p.at_zero = true;
    p.value = T0.real();
    out.phase_crossovers.push_back(p);
  }
  if (ol.A.rows() > 0 && detail::finite(T0) && std::abs(std::abs(T0) - 1) <= 1e-10) {
    GainCrossover<double> g;
    g.at_zero = true;
    g.phase_deg = T0.real() < 0 ? 180.0 : 0.0;
    out.gain_crossovers.push_back(g);
  }
  const double rad2deg = 180.0 / constants<double>::pi();
  // sign changes between definite samples; an exact zero at a grid point is bridged
  // (crossing through it: one bracket; touching zero: none); NaN/inf samples break the scan
  for (const SignChange& ch : sign_changes(fp).changes) {
    const double w =
        detail::sweep_root(fphase, omega(ch.lo), omega(ch.hi), fp(ch.lo), fp(ch.hi), opt);
    if (!(std::abs(r(w)) > negligible)) continue;
    PhaseCrossover<double> p;
    p.omega = w;
    p.value = r(w).real();
    out.phase_crossovers.push_back(p);
  }
  for (const SignChange& ch : sign_changes(fg).changes) {
    const double w =
        detail::sweep_root(fgain, omega(ch.lo), omega(ch.hi), fg(ch.lo), fg(ch.hi), opt);
    const std::complex<double> T = r(w);
    GainCrossover<double> g;
    g.omega = w;
    g.phase_deg = std::atan2(T.imag(), T.real()) * rad2deg;
    out.gain_crossovers.push_back(g);
  }
  if (d != 0) {
    PhaseCrossover<double> p;
    p.at_infinity = true;
    p.omega = std::numeric_limits<double>::infinity();
    p.value = d;
    out.phase_crossovers.push_back(p);
  }
  if (out.dbar_zero) {
    GainCrossover<double> g;
    g.at_infinity = true;
    g.omega = std::numeric_limits<double>::infinity();
    g.phase_deg = d < 0 ? 180.0 : 0.0;
    out.gain_crossovers.push_back(g);
  }
  for (PhaseCrossover<double>& p : out.phase_crossovers) {
    p.gain_margin = 1 / p.value;
    p.gain_margin_db = -20 * std::log10(std::abs(p.value));
  }
  detail::select_margins(out);
  return out;
}

}  // namespace ase::margins

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#if ASE_INSTANTIATE_MARGINS_SWEEP
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::margins {
ASE_INST_ SisoMargins<double> siso_margins_sweep<void>(const OpenLoop<double>&, const Eigen::VectorXd&, const MarginSweepOptions&);
}  // namespace ase::margins
#undef ASE_INST_
#endif
