#pragma once
/// \file rational_model-inl.hpp
/// \brief Definitions of <ase/models/rational_model.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/models/rational_model.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "ase/core/aero_table.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/generalized.hpp"

namespace ase::models {

namespace detail {
/// Uniform in [-1, 1) from the raw 32-bit outputs of mt19937 (the same on every
/// standard library, unlike std::uniform_real_distribution).
ASE_INLINE double rational_uniform(std::mt19937& g) {
  return (double(g()) + 0.5) / 2147483648.0 - 1.0;
}
}  // namespace detail


ASE_INLINE RationalModel rational_model(const RationalModelOptions& o) {
  const char* w = "ase::models::rational_model";
  const Eigen::Index n = o.modes;
  ASE_THROW_UNLESS(n >= 1 && n <= 400, w << ": argument 'modes' must be in [1, 400]; found " << n);
  validate::finite_scalar(w, "omega_min", o.omega_min);
  validate::finite_scalar(w, "omega_max", o.omega_max);
  validate::positive(w, "omega_min", o.omega_min);
  ASE_THROW_UNLESS(o.omega_max >= o.omega_min, w << ": argument 'omega_max' must be >= omega_min = "
                                                 << o.omega_min << "; found " << o.omega_max);
  validate::finite_scalar(w, "density", o.density);
  validate::positive(w, "density", o.density);
  validate::finite_scalar(w, "semichord", o.semichord);
  validate::positive(w, "semichord", o.semichord);
  validate::finite_scalar(w, "damping_scale", o.damping_scale);
  validate::finite_scalar(w, "mass_scale", o.mass_scale);
  validate::finite_scalar(w, "lag_scale", o.lag_scale);
  ASE_THROW_UNLESS(o.lag_roots.size() >= 1 && o.lag_roots.size() <= 32,
                   w << ": argument 'lag_roots' must hold 1 to 32 roots; found " << o.lag_roots.size());
  for (Eigen::Index j = 0; j < o.lag_roots.size(); ++j) {
    ASE_THROW_UNLESS(std::isfinite(o.lag_roots(j)) && o.lag_roots(j) < 0,
                     w << ": argument 'lag_roots' must be finite and negative; found lag_roots[" << j
                       << "] = " << o.lag_roots(j));
    for (Eigen::Index i = 0; i < j; ++i)
      ASE_THROW_UNLESS(o.lag_roots(i) != o.lag_roots(j),
                       w << ": argument 'lag_roots' must be distinct; found lag_roots[" << i
                         << "] = lag_roots[" << j << "] = " << o.lag_roots(j));
  }
  const Eigen::Index nd = o.divergence_speeds.size();
  ASE_THROW_UNLESS(nd <= n, w << ": argument 'divergence_speeds' must hold at most 'modes' = " << n
                              << " speeds; found " << nd);
  validate::finite(w, "divergence_speeds", o.divergence_speeds);
  if (nd > 0) {
    validate::strictly_increasing(w, "divergence_speeds", o.divergence_speeds);
    validate::positive(w, "divergence_speeds", o.divergence_speeds(0));
  }
  ASE_THROW_UNLESS(o.k_count >= 1 && o.k_count <= 10000,
                   w << ": argument 'k_count' must be in [1, 10000]; found " << o.k_count);
  validate::finite_scalar(w, "k_min", o.k_min);
  validate::finite_scalar(w, "k_max", o.k_max);
  validate::positive(w, "k_min", o.k_min);
  ASE_THROW_UNLESS(o.k_max > o.k_min || (o.k_count == 1 && o.k_max == o.k_min),
                   w << ": argument 'k_max' must be > k_min = " << o.k_min << "; found " << o.k_max);

  std::mt19937 gen(o.seed);
  const auto rnd = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) m(i, j) = detail::rational_uniform(gen);
    return m;
  };
  const double sn = std::sqrt(double(n));
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  RationalModel out;
  // structure
  const Eigen::MatrixXd L = I + (0.3 / sn) * Eigen::MatrixXd(rnd(n, n).triangularView<Eigen::StrictlyLower>());
  const Eigen::MatrixXd Mm = L * L.transpose();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(rnd(n, n));
  const Eigen::MatrixXd U = qr.householderQ();
  const Eigen::MatrixXd Phi = L.transpose().triangularView<Eigen::Upper>().solve(U);
  out.frequencies.resize(n);
  for (Eigen::Index i = 0; i < n; ++i)
    out.frequencies(i) = n == 1 ? o.omega_min
                                : o.omega_min * std::pow(o.omega_max / o.omega_min, double(i) / double(n - 1));
  const Eigen::MatrixXd MPhi = Mm * Phi;
  Eigen::MatrixXd Km = MPhi * out.frequencies.array().square().matrix().asDiagonal() * MPhi.transpose();
  Km = 0.5 * (Km + Km.transpose()).eval();
  // divergence pressures and A0
  Eigen::VectorXd q(n);
  double qmax = 0;
  for (Eigen::Index j = 0; j < nd; ++j) {
    q(j) = 0.5 * o.density * o.divergence_speeds(j) * o.divergence_speeds(j);
    qmax = std::max(qmax, q(j));
  }
  if (qmax == 0) qmax = 0.5 * o.density * 400.0;  // no divergence asked: stiffening on the scale V = 20
  for (Eigen::Index j = nd; j < n; ++j) q(j) = -qmax * (1.0 + 0.5 * double(j - nd));
  const Eigen::MatrixXd T = I + (0.3 / sn) * rnd(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXd> Tlu(T);
  const Eigen::MatrixXd Z = T * q.cwiseInverse().asDiagonal() * Tlu.inverse();
  rfa::Approximation<double>& a = out.approximation;
  a.nh = n;
  a.nc = a.ng = a.nl = 0;
  a.A0 = -Km * Z;
  const Eigen::MatrixXd S1 = rnd(n, n), S2 = rnd(n, n);
  a.A1 = o.damping_scale * (S1 * S1.transpose() / double(n) + 0.5 * I) + (0.2 * o.damping_scale) * rnd(n, n);
  a.A2 = o.mass_scale * (S2 * S2.transpose() / double(n) + 0.5 * I);
  const Eigen::Index nlag = o.lag_roots.size();
  a.D = o.lag_scale * rnd(n, nlag);
  a.E = o.lag_scale * rnd(nlag, n);
  a.R = o.lag_roots;
  out.lag_roots = o.lag_roots;
  out.divergence_pressures = q.head(nd);
  out.divergence_speeds = o.divergence_speeds;

  ModelData& md = out.model;
  auto& s = md.structure;
  s.Mhh = Mm;
  s.Khh = Km;
  s.Bhh = Eigen::MatrixXd::Zero(n, n);
  s.Mhc = Eigen::MatrixXd::Zero(n, 0);
  s.MLh = Eigen::MatrixXd::Zero(0, n);
  s.MLc = Eigen::MatrixXd::Zero(0, 0);
  s.psi = I;
  s.omega2 = out.frequencies.array().square().matrix();
  const rfa::Approximation<double> exact = a;
  md.exact = [exact](double k) { return exact.evaluate(std::complex<double>(0.0, k)); };
  AeroTable& t = md.table;
  t.nh = n;
  t.semichord = o.semichord;
  t.k.resize(o.k_count + 1);
  t.k(0) = 0.0;
  for (Eigen::Index l = 0; l < o.k_count; ++l)
    t.k(l + 1) = o.k_count == 1 ? o.k_min
                                : o.k_min * std::pow(o.k_max / o.k_min, double(l) / double(o.k_count - 1));
  for (Eigen::Index l = 0; l < t.k.size(); ++l) t.Q.push_back(md.exact(t.k(l)));
  t.validate(w);
  md.density = o.density;
  md.semichord = o.semichord;
  md.reference_speed = 1.0;
  md.name = "exact rational model (" + std::to_string(n) + " modes, " + std::to_string(nlag) + " lags, seed " +
            std::to_string(o.seed) + ")";
  return out;
}

}  // namespace ase::models
