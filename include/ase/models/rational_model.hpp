#pragma once
/// \file rational_model.hpp
/// \brief Exact rational models: a structure (random SPD M and K, seeded) with the
/// aerodynamics Q(ik) = A0 + ik A1 + (ik)² A2 + D diag(ik/(ik - g)) E, Eq. (3.2) with
/// the lag roots g, so that the state space of chapter 4 built from the returned
/// rfa::Approximation represents the model exactly. A0 is built so that the
/// divergence dynamic pressures, the q > 0 with det(K + q Q(0)) = 0, are the ones
/// asked for, exactly: the references of the state-space crossings (docs/models.md).

#include <cstdint>

#include <Eigen/Core>

#include "ase/core/approximation.hpp"
#include "ase/core/config.hpp"
#include "ase/models/typical_section.hpp"

namespace ase::models {

/// \brief Options of rational_model().
struct RationalModelOptions {
  Eigen::Index modes = 8;        ///< n structural modes, 1..400
  std::uint32_t seed = 1;        ///< seed of std::mt19937 (M, mode shapes, aerodynamic matrices)
  double omega_min = 1.0;        ///< lowest in-vacuo frequency, rad/s (> 0)
  double omega_max = 20.0;       ///< highest in-vacuo frequency, rad/s (>= omega_min); geometric spacing
  /// The lag roots g of Q (negative, distinct), nondimensional on the semichord.
  Eigen::VectorXd lag_roots = Eigen::Vector2d(-0.2, -0.8);
  /// Exact divergence speeds V_j (> 0, distinct): det(K + q_j Q(0)) = 0 at q_j = ρ V_j²/2.
  /// The other n - size() roots q of that determinant are negative (no divergence).
  Eigen::VectorXd divergence_speeds = Eigen::Vector2d(20.0, 30.0);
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
ASE_INLINE RationalModel rational_model(const RationalModelOptions& o = {});

}  // namespace ase::models

#if !ASE_COMPILED
#include "ase/models/rational_model-inl.hpp"
#endif
