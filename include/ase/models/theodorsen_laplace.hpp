#pragma once
/// \file theodorsen_laplace.hpp
/// \brief Theodorsen's function continued to a complex nondimensional Laplace variable,
/// C(p̄) = K1(p̄) / (K0(p̄) + K1(p̄)), with modified Bessel functions K0, K1 of complex
/// argument, and the exact Laplace-domain equation of the typical section
/// (models/typical_section.hpp with ik replaced by p̄ = s b / V): every root at a
/// velocity by Newton on the determinant, continued over V from the in-vacuo roots.
/// The exact references for damped roots (docs/models.md, "Damped roots").
///
/// K_ν of complex z (principal branch, cut on the negative real axis), ν = 0, 1:
/// - |z| <= 2: the ascending series (A&S 9.6.10-9.6.11 form),
///   K0 = -(ln(z/2) + γ) I0 + Σ H_k t^k/(k!)², t = z²/4, H_k the harmonic number;
///   K1 = 1/z + ln(z/2) I1 - (z/4) Σ (ψ(k+1) + ψ(k+2)) t^k/(k!(k+1)!).
/// - |z| > 2, |arg z| <= 3π/4: the integral
///   K_ν(z) = √(π/(2z)) e^{-z} / Γ(ν+1/2) ∫_0^∞ e^{-u} u^{ν-1/2} (1 + u/(2z))^{ν-1/2} du,
///   with u = s² an even analytic integrand in s, summed by the trapezoidal rule (which
///   converges geometrically; the step is set by the distance of the branch point
///   s² = -2z from the real axis).
/// - |z| > 2, |arg z| > 3π/4: the series for |z| < 17 (no cancellation there: K grows
///   like e^{|Re z|}), the asymptotic expansion Σ a_k(ν)/z^k beyond (smallest term e^{-2|z|}).

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/types.hpp"
#include "ase/models/typical_section.hpp"

namespace ase::models {

/// \brief K0(z) and K1(z) of complex z, principal branch (|arg z| < π; on the negative
/// real axis the value from above, Im z -> 0+). Throws ase::invalid_input at z = 0 or a
/// non-finite z. Relative accuracy about 1e-14 (tests/models/test_theodorsen_laplace.cpp).
ASE_INLINE void bessel_k01(std::complex<double> z, std::complex<double>& k0, std::complex<double>& k1);

/// \brief I0(z) and I1(z) of complex z by the ascending series (entire functions);
/// accurate where the terms do not cancel (|Re z| not small against |z|, or |z| <~ 5).
ASE_INLINE void bessel_i01(std::complex<double> z, std::complex<double>& i0, std::complex<double>& i1);

/// \brief Theodorsen's function at a complex nondimensional Laplace variable p̄ = s b/V,
/// C(p̄) = K1/(K0 + K1), principal branch (cut on the negative real axis, where the value
/// from above is returned); C(0) = 1, and C(ik) equals theodorsen(k) for k > 0.
ASE_INLINE std::complex<double> theodorsen_laplace(std::complex<double> pbar);

/// \brief C(p̄) continued analytically from the upper half plane across the negative real
/// axis (for Re p̄ < 0, Im p̄ < 0: K0(p̄) = K0(-p̄) - iπ I0(-p̄), K1(p̄) = -K1(-p̄) - iπ I1(-p̄)).
/// Equals theodorsen_laplace() for Im p̄ >= 0 and for Re p̄ >= 0.
ASE_INLINE std::complex<double> theodorsen_laplace_upper(std::complex<double> pbar);


// ---------------------------------------------------------------------------------------
// The typical section in the Laplace domain

/// \brief Aerodynamic matrix Q(p̄) of the typical section (rows/columns h/b, α and, for a
/// structural flap, β), the Q(ik) of models/typical_section.hpp with ik -> p̄, k² -> -p̄²
/// and C(k) -> C(p̄) (the upper continuation theodorsen_laplace_upper). A control flap is
/// not a degree of freedom here: its column is left out.
ASE_INLINE Eigen::MatrixXcd typical_section_q_laplace(const TypicalSectionParams& p, std::complex<double> pbar);

/// \brief Roots of the exact Laplace-domain typical section at one velocity.
struct LaplaceRoots {
  double velocity = 0.0;       ///< V
  Eigen::VectorXcd roots;      ///< s (1/s), Im s >= 0 of each pair; see typical_section_laplace_roots()
  Eigen::VectorXd residual;    ///< |det F(s)| / Π_i ||row i of F(s)|| (Hadamard-scaled) per root
  std::vector<bool> exact_zero;  ///< the root s = 0 of a free (zero-stiffness) degree of freedom
  Status status = Status::ok;  ///< ok, or not_converged (Newton) with the message
  std::string message;
};

/// \brief The exact roots of the typical section along increasing velocities.
struct LaplaceLocus {
  Eigen::VectorXd velocities;   ///< as given
  Eigen::MatrixXcd roots;       ///< roots x velocities, in a fixed order (continued)
  Eigen::MatrixXd residual;     ///< the Hadamard-scaled |det| of each root
  std::vector<bool> exact_zero; ///< per root: the exact s = 0 root of a free degree of freedom
  Status status = Status::ok;   ///< ok, or not_converged with the message
  std::string message;
};

/// \brief Every root of the exact Laplace-domain typical section at velocity V, by Newton
/// on det(M s² + B s + K + q Q(s b/V)) from `starts` (one per root, e.g. the roots at a
/// nearby velocity). Degrees of freedom with zero stiffness and no structural damping
/// (a free plunge, omega_ratio = 0) have the exact root s = 0: their columns are divided
/// by s, the zero root is reported exactly (exact_zero) and the starts hold it too.
ASE_INLINE LaplaceRoots typical_section_laplace_roots(const TypicalSectionParams& p, double V,
                                                      const Eigen::VectorXcd& starts);

/// \brief The exact roots along increasing velocities, continued from the in-vacuo roots:
/// from V→0 (where only the apparent mass N2 of Q remains and the roots are ±iω of
/// (K, M + ρb²/2 N2)); each free degree of freedom
/// gives the exact zero root and an aerodynamically damped real root s ≈ -2V/((μ+1) b),
/// whose p̄ tends to a constant) over `steps` substeps up to the first velocity, then
/// between consecutive velocities with a linear predictor, halving a step whose roots jump.
/// Roots are ordered: each elastic mode by increasing in-vacuo frequency (Im s >= 0 of
/// the pair), then per free degree of freedom the zero root and the damped real root.
ASE_INLINE LaplaceLocus typical_section_laplace_locus(const TypicalSectionParams& p, const Eigen::VectorXd& velocities,
                                                      int steps = 40);

}  // namespace ase::models

#if !ASE_COMPILED
#include "ase/models/theodorsen_laplace-inl.hpp"
#endif
