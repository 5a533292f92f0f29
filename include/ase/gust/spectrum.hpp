#pragma once
/// \file spectrum.hpp
/// \brief Continuous-turbulence models of Section 7.2: the Dryden (7.11) and von
/// Kármán (7.14) power spectral densities, their normalization (7.12) vs (7.13),
/// and the gust filters (7.15)-(7.19) with the low-pass that removes the direct
/// white-noise feed-through, each realized with the outputs
/// \f$\tilde w_G = [w_G;\ \dot w_G]\f$ that the plant's gust columns (7.4) expect.
///
/// Convention (see docs/gust.md): ω in rad/s; a filter is driven by white noise of
/// unit intensity (\f$\Phi_w = 1\f$ in the normalization (7.12)), so that the
/// Lyapunov covariance (7.26) gives \f$\sigma^2 = \frac{1}{2\pi}\int_{-\infty}^{\infty}
/// |T(i\omega)|^2 d\omega\f$. The normalization option changes only how PSD values are
/// reported: Normalization::one_sided returns \f$\Phi/\pi\f$ so that
/// \f$\sigma^2 = \int_0^\infty \Phi\, d\omega\f$ (7.13). The random process, the filter
/// and every RMS value are the same under both.
///
/// \code
///   ase::gust::GustParams g;
///   g.sigma = 1.0; g.scale_length = 762.0; g.velocity = 200.0; g.lowpass = 200.0;
///   auto filt = ase::gust::gust_filter(ase::gust::FilterKind::dryden, g);  // (7.17)
///   double phi = ase::gust::psd(ase::gust::SpectrumKind::dryden, g, 3.0);  // (7.11)
/// \endcode

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "ase/core/decompositions.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/statespace/state_space.hpp"

namespace ase::gust {

/// \brief How a PSD value relates to the mean square.
enum class Normalization {
  /// Eq. (7.12): \f$\sigma^2 = \frac{1}{2\pi}\int_{-\infty}^{\infty}\Phi\,d\omega =
  /// \frac{1}{\pi}\int_0^\infty \Phi\,d\omega\f$; the form in which (7.11) and (7.14)
  /// are written and in which unit-intensity white noise gives (7.26). Default.
  two_sided,
  /// Eq. (7.13): \f$\sigma^2 = \int_0^\infty \Phi\,d\omega\f$ (the aeroelastician's
  /// one-sided PSD, \f$\Phi_{(7.13)} = \Phi_{(7.12)}/\pi\f$).
  one_sided
};

/// \brief Which analytic spectrum.
enum class SpectrumKind {
  dryden,     ///< Eq. (7.11)
  von_karman  ///< Eq. (7.14)
};

/// \brief Which gust filter (each including the low-pass a/(s+a), Eq. (7.16)).
enum class FilterKind {
  dryden,        ///< Eqs. (7.15)-(7.17): 3 states, exact Dryden times the low-pass
  von_karman_3,  ///< Eq. (7.18) + low-pass: 4 states; |T|² within 4.5 % of (7.14) for τω <= 20
  von_karman_4   ///< Eq. (7.19) (Hoblit) + low-pass: 5 states; within 10.4 % for τω <= 200
};

/// \brief Gust inputs: RMS velocity, scale of turbulence, flight speed, low-pass.
struct GustParams {
  double sigma = 1.0;         ///< RMS gust velocity σ_wG (> 0), velocity units
  double scale_length = 0.0;  ///< scale of turbulence L_g (> 0), e.g. 2500 ft
  double velocity = 0.0;      ///< flight speed V (> 0), same length unit per second
  double lowpass = 0.0;       ///< low-pass break frequency a of (7.16) in rad/s (> 0)
  Normalization normalization = Normalization::two_sided;  ///< PSD reporting convention

  /// \f$\tau_g = L_g / V\f$.
  double tau() const { return scale_length / velocity; }
  /// Throws ase::invalid_input naming the first bad field.
  void validate(const char* where) const {
    validate::positive(where, "params.sigma", sigma);
    validate::positive(where, "params.scale_length", scale_length);
    validate::positive(where, "params.velocity", velocity);
    validate::positive(where, "params.lowpass", lowpass);
  }
};

/// \brief Factor that converts a (7.12)-normalized PSD value to the requested one.
ASE_INLINE double normalization_factor(Normalization n);

/// \brief Dryden PSD, Eq. (7.11): \f$\sigma^2\tau\,(1 + 3(\omega\tau)^2)/(1 + (\omega\tau)^2)^2\f$.
ASE_INLINE double dryden_psd(const GustParams& g, double omega);

/// \brief von Kármán PSD, Eq. (7.14):
/// \f$\sigma^2\tau\,(1 + \frac83(1.339\omega\tau)^2)/(1 + (1.339\omega\tau)^2)^{11/6}\f$.
/// With the rounded constant 1.339 its integral is \f$\sigma^2 (1 - 1.1\cdot10^{-5})\f$.
ASE_INLINE double von_karman_psd(const GustParams& g, double omega);

/// \brief The PSD of the chosen spectrum at ω (rad/s).
ASE_INLINE double psd(SpectrumKind kind, const GustParams& g, double omega);

namespace detail {
struct RationalFactors {
  std::vector<double> zeros;  // coefficients c of (1 + c τ s) in the numerator
  std::vector<double> poles;  // coefficients of (1 + c τ s) in the denominator
};
ASE_INLINE RationalFactors von_karman_factors(FilterKind k);
// series connection y = sys2(sys1(u)), single input, single output, as plain matrices
ASE_INLINE void series(Eigen::MatrixXd& A, Eigen::VectorXd& B, Eigen::RowVectorXd& C, double& D,
                       double a2, double b2, double c2, double d2);
}  // namespace detail

/// \brief The gust filter \f$\tilde T_g(s)\f$ as a state-space system driven by unit
/// white noise w with the two outputs \f$[w_G;\ \dot w_G]\f$ and no feed-through,
/// Eq. (7.17): \f$\dot x_g = A_g x_g + B_g w,\ \tilde w_G = C_g x_g\f$.
///
/// Dryden: the realization (7.17) of the manual, entry by entry. von Kármán: the
/// low-pass followed by first-order lead-lag sections \f$(1+z\tau s)/(1+p\tau s)\f$ and a
/// final lag of (7.18) or (7.19) (a cascade, better conditioned than a companion
/// form), gain \f$\sigma\sqrt\tau\f$ in \f$B_g\f$; \f$\dot w_G = C_{g,1} A_g x_g\f$ since the
/// relative degree is at least 2.
ASE_INLINE statespace::StateSpace<double, Eigen::Dynamic, 1, 2> gust_filter(FilterKind kind, const GustParams& g);

/// \brief The filter's transfer function \f$\tilde T_g(i\omega) = w_G/w\f$ from the
/// factored formulas (7.15)-(7.16), (7.18), (7.19), independent of the realization.
ASE_INLINE std::complex<double> filter_response(FilterKind kind, const GustParams& g, double omega);

/// \brief The PSD the filter produces, \f$|\tilde T_g(i\omega)|^2 \Phi_w\f$, in the
/// requested normalization (unit-intensity white noise under (7.12)).
ASE_INLINE double filter_psd(FilterKind kind, const GustParams& g, double omega);

/// \brief Result of integrate_half_line().
struct QuadratureResult {
  double value = 0.0;          ///< the integral
  double error_estimate = 0.0; ///< sum of |Gauss-Kronrod differences| over the intervals
  int intervals = 0;           ///< intervals used
  Status status = Status::ok;  ///< not_converged when max_intervals was reached
  std::string message;         ///< why, when status != ok
};

/// \brief \f$\int_0^\infty f(\omega)\,d\omega\f$ by adaptive 7/15-point Gauss-Kronrod
/// quadrature in \f$\theta\f$ with \f$\omega = c\tan\theta\f$, \f$\theta\in(0,\pi/2)\f$.
///
/// The substitution maps the half line onto a finite interval; a PSD decaying at
/// least like \f$\omega^{-2}\f$ gives a bounded integrand. `omega_scale` c should be
/// near the frequencies where f varies (e.g. the lowest break frequency); intervals
/// are bisected where the Gauss and Kronrod estimates differ most until the sum of
/// the differences is below `rel_tol` times the integral.
/// \tparam F callable double(double)
template <class F>
QuadratureResult integrate_half_line(F&& f, double omega_scale, double rel_tol = 1e-12,
                                     int max_intervals = 4000) {
  validate::positive("ase::gust::integrate_half_line", "omega_scale", omega_scale);
  static const double xk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                               0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                               0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                               0.207784955007898467600689403773245, 0.0};
  static const double wk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                               0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                               0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                               0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
  static const double wg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                               0.381830050505118944950369775488975, 0.417959183673469387755102040816327};
  const double c = omega_scale;
  auto g = [&](double th) {
    const double ct = std::cos(th);
    if (ct <= 0.0) return 0.0;
    const double w = c * std::tan(th);
    return f(w) * c / (ct * ct);
  };
  struct Piece { double a, b, k, e; };
  auto eval = [&](double a, double b) {
    const double m = 0.5 * (a + b), h = 0.5 * (b - a);
    double k = wk[7] * g(m), gs = wg[3] * g(m);
    for (int i = 0; i < 7; ++i) {
      const double f1 = g(m - h * xk[i]), f2 = g(m + h * xk[i]);
      k += wk[i] * (f1 + f2);
      if (i % 2 == 1) gs += wg[i / 2] * (f1 + f2);
    }
    return Piece{a, b, k * h, std::abs((k - gs) * h)};
  };
  std::vector<Piece> pieces;
  const int n0 = 16;
  const double half_pi = 1.57079632679489661923;
  for (int i = 0; i < n0; ++i) pieces.push_back(eval(half_pi * i / n0, half_pi * (i + 1) / n0));
  QuadratureResult r;
  for (;;) {
    double total = 0, err = 0;
    std::size_t worst = 0;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      total += pieces[i].k;
      err += pieces[i].e;
      if (pieces[i].e > pieces[worst].e) worst = i;
    }
    r.value = total;
    r.error_estimate = err;
    r.intervals = int(pieces.size());
    if (err <= rel_tol * std::abs(total) || err == 0.0) break;
    if (int(pieces.size()) >= max_intervals) {
      r.status = Status::not_converged;
      r.message = "ase::gust::integrate_half_line: max_intervals = " + std::to_string(max_intervals) +
                  " reached with the error estimate " + std::to_string(err) + " above rel_tol * |value|";
      break;
    }
    const Piece p = pieces[worst];
    const double m = 0.5 * (p.a + p.b);
    pieces[worst] = eval(p.a, m);
    pieces.push_back(eval(m, p.b));
  }
  return r;
}

}  // namespace ase::gust

#if !ASE_COMPILED
#include "ase/gust/spectrum-inl.hpp"
#endif
