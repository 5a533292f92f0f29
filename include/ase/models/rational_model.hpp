#pragma once
/// \file rational_model.hpp
/// \brief Exact rational models: a structure (random SPD M and K, seeded) with the
/// aerodynamics Q(ik) = A0 + ik A1 + (ik)² A2 + D diag(ik/(ik - g)) E, Eq. (3.2) with
/// the lag roots g, so that the state space of chapter 4 built from the returned
/// rfa::Approximation represents the model exactly. A0 is built so that the
/// divergence dynamic pressures, the q > 0 with det(K + q Q(0)) = 0, are the ones
/// asked for, exactly: the references of the state-space crossings (docs/models.md).

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/aero_table.hpp"
#include "ase/core/approximation.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/models/typical_section.hpp"

namespace ase::models {

/// \brief Options of rational_model().
struct RationalModelOptions {
  Eigen::Index modes = 8;        ///< n structural modes, 1..400
  std::uint32_t seed = 1;        ///< seed of std::mt19937 (M, mode shapes, aerodynamic matrices)
  double omega_min = 1.0;        ///< lowest in-vacuo frequency, rad/s (> 0)
  double omega_max = 20.0;       ///< highest in-vacuo frequency, rad/s (>= omega_min); geometric spacing
  /// The lag roots g of Q (negative, distinct), nondimensional on the semichord.
  Eigen::VectorXd lag_roots = (Eigen::VectorXd(2) << -0.2, -0.8).finished();
  /// Exact divergence speeds V_j (> 0, distinct): det(K + q_j Q(0)) = 0 at q_j = ρ V_j²/2.
  /// The other n - size() roots q of that determinant are negative (no divergence).
  Eigen::VectorXd divergence_speeds = (Eigen::VectorXd(2) << 20.0, 30.0).finished();
  double density = 1.0;          ///< ρ (> 0)
  double semichord = 1.0;        ///< b (> 0)
  double damping_scale = 0.05;   ///< size of A1 (aerodynamic damping), relative to M
  double mass_scale = 0.01;      ///< size of A2 (apparent mass), relative to M
  double lag_scale = 0.1;        ///< size of the entries of D and E
  /// The tabulated k: 0 and k_count values geometrically spaced over [k_min, k_max].
  Eigen::Index k_count = 19;
  double k_min = 0.01;           ///< lowest nonzero tabulated k (> 0)
  double k_max = 2.0;            ///< highest tabulated k (> k_min)
};

/// \brief An exact rational model: the model data, the exact approximation and the
/// exact divergence speeds.
struct RationalModel {
  ModelData model;                      ///< structure, table (k = 0 and k_min..k_max), exact Q(ik)
  rfa::Approximation<double> approximation;  ///< the exact (3.2) of Q: aeroelastic_plant() of it is exact
  Eigen::VectorXd lag_roots;            ///< g, as given
  Eigen::VectorXd divergence_pressures; ///< q_j > 0, ascending
  Eigen::VectorXd divergence_speeds;    ///< V_j = sqrt(2 q_j / ρ), ascending
  Eigen::VectorXd frequencies;          ///< in-vacuo frequencies, rad/s, ascending
};

namespace detail {
/// Uniform in [-1, 1) from the raw 32-bit outputs of mt19937 (the same on every
/// standard library, unlike std::uniform_real_distribution).
inline double rational_uniform(std::mt19937& g) {
  return (double(g()) + 0.5) / 2147483648.0 - 1.0;
}
}  // namespace detail

/// \brief Generates an exact rational model (docs/models.md, "Exact rational models").
///
/// - M = L Lᵀ with L = I + 0.3 R/√n (R uniform in [-1, 1], lower triangular);
///   mode shapes Φ = L⁻ᵀ U (U orthogonal, from a QR of a random matrix), so ΦᵀMΦ = I;
///   K = M Φ Ω² Φᵀ M with Ω geometric over [omega_min, omega_max]: K SPD, the
///   generalized eigenvalues of (K, M) exactly Ω².
/// - A0 = -K T diag(1/q_j) T⁻¹ with T = I + 0.3 R/√n: det(K + q A0) = det K
///   Π_j (1 - q/q_j), zero exactly at the q_j, the requested divergence pressures
///   and n - n_div negative ones (-q_max (1 + j/2)).
/// - A1 = damping_scale (S Sᵀ/n + I/2) + 0.2 damping_scale R (SPD part plus a
///   non-symmetric coupling), A2 = mass_scale (S Sᵀ/n + I/2), D, E = lag_scale R.
/// Deterministic for a seed.
template <class Defer = void>
RationalModel rational_model(const RationalModelOptions& o = {}) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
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
    MatrixXd m(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) m(i, j) = detail::rational_uniform(gen);
    return m;
  };
  const double sn = std::sqrt(double(n));
  const MatrixXd I = MatrixXd::Identity(n, n);
  RationalModel out;
  // structure
  const MatrixXd L = I + (0.3 / sn) * MatrixXd(rnd(n, n).template triangularView<Eigen::StrictlyLower>());
  const MatrixXd Mm = L * L.transpose();
  const Eigen::HouseholderQR<MatrixXd> qr(rnd(n, n));
  const MatrixXd U = qr.householderQ();
  const MatrixXd Phi = L.transpose().template triangularView<Eigen::Upper>().solve(U);
  out.frequencies.resize(n);
  for (Eigen::Index i = 0; i < n; ++i)
    out.frequencies(i) = n == 1 ? o.omega_min
                                : o.omega_min * std::pow(o.omega_max / o.omega_min, double(i) / double(n - 1));
  const MatrixXd MPhi = Mm * Phi;
  MatrixXd Km = MPhi * out.frequencies.array().square().matrix().asDiagonal() * MPhi.transpose();
  Km = 0.5 * (Km + Km.transpose()).eval();
  // divergence pressures and A0
  VectorXd q(n);
  double qmax = 0;
  for (Eigen::Index j = 0; j < nd; ++j) {
    q(j) = 0.5 * o.density * o.divergence_speeds(j) * o.divergence_speeds(j);
    qmax = std::max(qmax, q(j));
  }
  if (qmax == 0) qmax = 0.5 * o.density * 400.0;  // no divergence asked: stiffening on the scale V = 20
  for (Eigen::Index j = nd; j < n; ++j) q(j) = -qmax * (1.0 + 0.5 * double(j - nd));
  const MatrixXd T = I + (0.3 / sn) * rnd(n, n);
  const Eigen::PartialPivLU<MatrixXd> Tlu(T);
  const MatrixXd Z = T * q.cwiseInverse().asDiagonal() * Tlu.inverse();
  rfa::Approximation<double>& a = out.approximation;
  a.nh = n;
  a.nc = a.ng = a.nl = 0;
  a.A0 = -Km * Z;
  const MatrixXd S1 = rnd(n, n), S2 = rnd(n, n);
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
  s.Bhh = MatrixXd::Zero(n, n);
  s.Mhc = MatrixXd::Zero(n, 0);
  s.MLh = MatrixXd::Zero(0, n);
  s.MLc = MatrixXd::Zero(0, 0);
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
