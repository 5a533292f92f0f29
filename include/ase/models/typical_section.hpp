#pragma once
/// \file typical_section.hpp
/// \brief The typical section (2 DOF plunge/pitch, optionally a trailing-edge
/// flap as a control surface or as a third structural degree of freedom) with
/// exact incompressible Theodorsen aerodynamics, Theodorsen's flap T-functions,
/// a Sears gust column and section-load rows.
///
/// Conventions (see docs/models.md):
/// - Generalized coordinates ξ = [h/b, α(, β)]: h plunge of the elastic axis,
///   positive DOWN (Theodorsen's convention), α pitch positive nose up, β flap
///   rotation about the hinge positive trailing edge down. b is the semichord.
/// - Geometry in semichords from midchord, positive aft: elastic axis at `a`,
///   hinge at `c`; `x_alpha` = distance EA -> section CG, `x_beta` = hinge -> flap CG;
///   `r_alpha2` = I_α/(m b²) about the EA, `r_beta2` = I_β/(m b²) about the hinge.
/// - Mass per unit span m = μ π ρ b². Generalized forces are per unit span and
///   work-conjugate to ξ: [b P, M_α, M_β] where P is the aerodynamic force in
///   the direction of h (down), M_α the moment about the EA (nose up), M_β the
///   hinge moment (trailing edge down).
/// - Aerodynamic forces P = -q Q(ik) ξ - q Q_hc δ - (q/V) Q_hG w_G (Eq. (2.38)),
///   q = ρV²/2, k = ω b / V on the semichord, harmonic motion e^{iωt}.
/// - Gust: sinusoidal vertical gust velocity w_G (positive UP, i.e. increasing
///   the angle of attack) convected with the flow; the phase of w_G is referenced
///   at `gust_reference` (semichords aft of midchord; default 0 = midchord, -1 =
///   leading edge, which multiplies the Sears column by e^{-ik}).
/// - Load rows (nl = 2): section lift L (positive UP) and pitching moment about
///   the elastic axis (positive nose up), each the sum of the aerodynamic part
///   P_L = -q Q_L ξ ... (2.40) and the inertial part -M_Lh ξ̈ - M_Lc δ̈ (2.33).
///   Because h is positive down, the lift row of Q_L is -1/b times the h row of Q_h.

#include <complex>
#include <functional>
#include <string>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/modal/generalized.hpp"

namespace ase::models {

/// \brief Role of the trailing-edge flap of the typical section.
enum class FlapKind {
  none,       ///< 2 DOF plunge/pitch
  control,    ///< flap is a control surface: nc = 1, columns Q_hc and mass coupling M_hc
  structural  ///< flap is a third structural DOF with hinge stiffness ω_β
};

/// \brief Nondimensional typical-section parameters (Theodorsen/Bisplinghoff notation).
struct TypicalSectionParams {
  double a = -0.2;           ///< elastic axis, semichords aft of midchord, in (-1, 1)
  double x_alpha = 0.1;      ///< EA -> CG distance, semichords (positive aft)
  double r_alpha2 = 0.24;    ///< squared radius of gyration about the EA, semichords²
  double omega_ratio = 0.4;  ///< ω_h / ω_α (>= 0)
  double mu = 20.0;          ///< mass ratio m / (π ρ b²) (> 0)
  FlapKind flap = FlapKind::none;  ///< flap role
  double c = 0.6;            ///< hinge, semichords aft of midchord, in (-1, 1)
  double x_beta = 0.0125;    ///< hinge -> flap CG, semichords (positive aft)
  double r_beta2 = 0.00625;  ///< squared radius of gyration of the flap about the hinge, semichords²
  double omega_beta_ratio = 0.0;  ///< ω_β / ω_α (structural flap only; 0 = free-floating)
  bool gust = false;         ///< add a Sears gust column (ng = 1)
  bool loads = false;        ///< add section lift and EA-moment rows (nl = 2)
  double gust_reference = 0.0;  ///< where the phase of w_G is referenced, semichords aft of midchord
  double semichord = 1.0;    ///< b (> 0)
  double omega_alpha = 1.0;  ///< ω_α (> 0)
  double density = 1.0;      ///< ρ (> 0)
  double structural_damping_g = 0.0;  ///< g >= 0: B = g diag(sqrt(K_ii M_ii)) (equivalent viscous)

  /// \brief Throws ase::invalid_input naming the offending parameter.
  ASE_INLINE void validate() const;
};

/// \brief A model ready for chapters 3-5: structure, tabulated and exact aerodynamics.
struct ModelData {
  modal::GeneralizedMatrices<double> structure;   ///< Khh Mhh Bhh Mhc MLh MLc (psi = I, omega2)
  AeroTable table;                                ///< Q(ik) tabulated at the requested k
  std::function<Eigen::MatrixXcd(double)> exact;  ///< exact merged Q(ik) at any k >= 0, same partition
  double density = 1.0;          ///< ρ
  double semichord = 1.0;        ///< b on which k is defined
  double reference_speed = 1.0;  ///< b ω_α for the typical section (speeds reported as U/(b ω_α))
  std::string name;              ///< human-readable model name
};

/// \brief Theodorsen's function C(k) = H1⁽²⁾(k) / (H1⁽²⁾(k) + i H0⁽²⁾(k)), k >= 0, C(0) = 1.
ASE_INLINE std::complex<double> theodorsen(double k);

/// \brief Sears' function S(k) = C(k) (J0(k) - i J1(k)) + i J1(k), gust phase at midchord; S(0) = 1.
ASE_INLINE std::complex<double> sears(double k);

namespace detail {

/// Theodorsen's T-functions of the hinge position c (and the EA a for T9, T13).
struct TFunctions {
  double T1, T2, T3, T4, T5, T7, T8, T9, T10, T11, T12, T13;
};

/// Theodorsen's T-functions at hinge c and elastic axis a.
ASE_INLINE TFunctions t_functions(double a, double c);

/// Full 3 x 4 merged aerodynamic matrix [Q(ik) for h/b, α, β | gust] of the section,
/// rows = generalized forces on h/b, α, β. The β-row gust entry is not computed (0)
/// because the hinge moment of a convected gust needs the full chordwise load.
ASE_INLINE Eigen::Matrix<std::complex<double>, 3, 4> theodorsen_matrix(double k, double a, double c, double b,
                                                                       double xg);

}  // namespace detail

/// \brief Build the typical-section model: structure, Q tabulated at `k`, and the exact Q.
/// \param p parameters (validated)
/// \param k reduced frequencies (semichord), finite, >= 0, strictly increasing, at least one
ASE_INLINE ModelData typical_section(const TypicalSectionParams& p, const Eigen::VectorXd& k);

}  // namespace ase::models

#if !ASE_COMPILED
#include "ase/models/typical_section-inl.hpp"
#endif
