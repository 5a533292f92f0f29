#pragma once
/// \file sweep-inl.hpp
/// \brief Definitions of <ase/margins/sweep.hpp> (core/config.hpp, `ASE_INLINE`).

#include <string>

#include "ase/margins/sweep.hpp"

namespace ase::margins {

ASE_INLINE SisoMargins<double> siso_margins_sweep(const OpenLoop<double>& ol,
                                       const Eigen::VectorXd& omega,
                                       const MarginSweepOptions& opt) {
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
    out.message = ol.message;
    return out;
  }
  const double d = ol.d;
  if (!statespace::scalar_loop_well_posed(d)) {  // the closed-loop kernel's test, as siso_margins
    out.status = Status::ill_posed;
    out.message = std::string(where) + ": 1 - d_oc ~ 0 (|1 - d| / (1 + |d|) <= closed_loop_rcond_tol), "
                  "the nominal loop is ill posed";
    return out;
  }
  out.closed_loop_abscissa = spectral_abscissa(Eigen::MatrixXd(ol.A + ol.b * ol.c / (1 - d)));
  if (!(out.closed_loop_abscissa < 0)) {
    out.status = Status::unstable;
    out.message = std::string(where) + ": the nominal closed loop is not asymptotically stable (spectral "
                  "abscissa " + std::to_string(out.closed_loop_abscissa) + " >= 0)";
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
  Eigen::VectorXd fp(N), fg(N);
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
