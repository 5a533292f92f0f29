#pragma once
/// \file strip_wing.hpp
/// \brief Strip-theory cantilever wing: assumed bending and torsion modes on a
/// tapered, unswept planform, exact Theodorsen aerodynamics per strip at its local
/// reduced frequency, optional outboard control flap, uniform gust and root loads.
///
/// Conventions (docs/models.md):
/// - y spanwise from the root (0) to the tip (L). Local semichord b(y) = b_r (1 - (1 - λ) y/L).
/// - Assumed coordinates: plunge h(y) = b_r Σ H_i(y) ξ_i (positive DOWN), H_i = 1 - cos(γ_i y/L),
///   and pitch about the elastic axis α(y) = Σ A_j(y) ξ_j (nose up), A_j = sin(γ_j y/L),
///   γ = (2i - 1)π/2: clamped at the root. The elastic axis is at `a` local semichords
///   aft of midchord on every section (a straight line only for taper 1).
/// - Section properties scale with the local chord: m ∝ b², I_α ∝ b⁴ (r_α² constant),
///   EI, GJ ∝ (b/b_r)^stiffness_exponent.
/// - Structure integrals by Gauss-Legendre quadrature; aerodynamics by n_strips
///   equal-width strips (midpoint rule), each a typical section of ase::models
///   (see typical_section.hpp) at k_s = k b(y_s)/b_r, k on the ROOT semichord b_r.
/// - normal_modes = true (default) returns mass-normalized normal modes of the
///   assumed-mode structure (M_hh = I, K_hh = diag ω²): the assumed-mode data is
///   transformed by its eigenvector matrix ψ exactly as Eq. (2.42).
/// - Loads (nl = 3): root shear (lift, positive up), root bending moment (lift
///   times y, positive tip up), root torque about the elastic axis (nose up).

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/models/typical_section.hpp"

namespace ase::models {

/// \brief Parameters of the strip-theory wing. Defaults: the Goland wing
/// (Goland, J. Appl. Mech. 12, 1945): I_α = 8.64 kg m about the elastic axis.
struct StripWingParams {
  double semispan = 6.096;          ///< L (m)
  double root_semichord = 0.9144;   ///< b_r (m), also the reference semichord of k
  double taper = 1.0;               ///< tip chord / root chord, in (0, 1]... (> 0)
  double a = -0.34;                 ///< EA, local semichords aft of midchord (33 % chord)
  double x_alpha = 0.2;             ///< EA -> CG, local semichords (CG at 43 % chord)
  double r_alpha2 = 0.289366;       ///< I_α / (m b²) about the EA (8.64 kg m)
  double mass_per_span = 35.71;     ///< m at the root (kg/m)
  double EI = 9.77e6;               ///< bending stiffness at the root (N m²)
  double GJ = 0.987e6;              ///< torsional stiffness at the root (N m²)
  double stiffness_exponent = 4.0;  ///< EI, GJ ∝ (b/b_r)^exponent
  double density = 1.02;            ///< ρ (kg/m³)
  int n_bending = 4;                ///< assumed bending shapes (>= 0)
  int n_torsion = 4;                ///< assumed torsion shapes (>= 0); n_bending + n_torsion >= 1
  int n_strips = 40;                ///< aerodynamic strips (>= 1)
  int n_quadrature = 0;             ///< Gauss points of the structure integrals (0 = automatic)
  bool control = false;             ///< outboard trailing-edge flap as a control surface (nc = 1)
  double flap_start = 0.7;          ///< flap from flap_start * L to the tip
  double c = 0.6;                   ///< hinge, local semichords aft of midchord
  double x_beta = 0.0;              ///< flap CG aft of the hinge (semichords), per the section mass
  double r_beta2 = 0.0;             ///< flap I_β / (m b²) about the hinge
  bool gust = false;                ///< uniform vertical gust column (ng = 1), phase at each local midchord
  bool loads = false;               ///< root shear, bending moment, torque rows (nl = 3)
  bool normal_modes = true;         ///< transform to mass-normalized normal modes
  double structural_damping_g = 0.0;  ///< B = g ω_j in normal modes (equivalent viscous)
  /// Free root (a free-flying wing): two rigid-body shapes are added after the elastic
  /// ones, plunge h = b_r ξ and pitch about the elastic axis α = ξ (a rigid rotation
  /// for taper 1), with a fuselage point mass at the root. Zero stiffness: ω = 0.
  bool free_root = false;
  double fuselage_mass = 0.0;           ///< fuselage mass at the root (kg), free_root only
  double fuselage_x = 0.0;              ///< its CG aft of the root elastic axis (root semichords)
  double fuselage_pitch_inertia = 0.0;  ///< its pitch inertia about its CG (kg m²)
  /// Modes without aerodynamic coupling (e.g. in-plane modes a lifting-surface method
  /// does not load), appended last: generalized mass mass_per_span * semispan each,
  /// frequencies uncoupled_omega * (1, 2, ...). Their rows and columns of Q are exactly
  /// zero in assumed coordinates and round-off after the normal-mode transform (2.42),
  /// as in a NASTRAN table.
  int n_uncoupled = 0;
  double uncoupled_omega = 60.0;        ///< rad/s of the first uncoupled mode

  /// \brief Throws ase::invalid_input naming the offending parameter.
  ASE_INLINE void validate() const;
};

/// \brief Build the strip-theory wing model, Q tabulated at `k` (root semichord).
/// The assumed-mode structure uses n_quadrature Gauss points (default 4 (n_b + n_t) + 24).
ASE_INLINE ModelData strip_wing(const StripWingParams& p, const Eigen::VectorXd& k);

/// \brief The parameters of the free-free wing of the hard cases: free root (rigid plunge and
/// pitch) with a fuselage mass of 400 at x = -1 (ahead of the aerodynamic centre) and pitch
/// inertia 200, 3 bending + 3 torsion shapes, 2 modes without aerodynamic coupling, 20
/// strips. free_free_strip_wing(), the tests and the free-flyer data set start from it.
ASE_INLINE StripWingParams free_free_strip_wing_params();

/// \brief The free-free strip wing used as the NASTRAN-like hard case of the tests and
/// benchmarks: rigid plunge and pitch (fuselage mass ahead of the aerodynamic centre),
/// 3 + 3 elastic shapes, 2 modes without aerodynamic coupling (their Q terms are
/// round-off), Q at 15 k log-spaced from 0.001 to 10 and no k = 0, as a SOL 145 table.
ASE_INLINE ModelData free_free_strip_wing();

/// \brief A smaller free-free strip wing in a vertical gust, the gust case of the rigid-body
/// reduction (7.23)-(7.24) in the tests and the `ase` program's test data: 2 + 2 elastic
/// shapes, then rigid plunge (mode 4) and pitch (mode 5) in assumed coordinates (no
/// normal-mode transform, so they stay pure rigid motions), 12 strips, a gust column, Q at
/// 12 k log-spaced from 0.001 to 3 and no k = 0.
ASE_INLINE ModelData free_free_gust_strip_wing();

}  // namespace ase::models

#if !ASE_COMPILED
#include "ase/models/strip_wing-inl.hpp"
#endif
