#pragma once
/// \file typical_section-inl.hpp
/// \brief Definitions of <ase/models/typical_section.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/models/typical_section.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"

namespace ase::models {

namespace detail {

ASE_INLINE TFunctions t_functions(double a, double c) {
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double ac = std::acos(c);
  TFunctions t{};
  t.T1 = -(2.0 + c * c) * s / 3.0 + c * ac;
  t.T2 = c * (1.0 - c * c) - (1.0 + c * c) * s * ac + c * ac * ac;
  t.T3 = -(1.0 / 8.0 + c * c) * ac * ac + 0.25 * c * s * ac * (7.0 + 2.0 * c * c) -
         0.125 * (1.0 - c * c) * (5.0 * c * c + 4.0);
  t.T4 = -ac + c * s;
  t.T5 = -(1.0 - c * c) - ac * ac + 2.0 * c * s * ac;
  t.T7 = -(1.0 / 8.0 + c * c) * ac + 0.125 * c * s * (7.0 + 2.0 * c * c);
  t.T8 = -(1.0 + 2.0 * c * c) * s / 3.0 + c * ac;
  t.T9 = 0.5 * ((1.0 - c * c) * s / 3.0 + a * t.T4);
  t.T10 = s + ac;
  t.T11 = ac * (1.0 - 2.0 * c) + s * (2.0 - c);
  t.T12 = s * (2.0 + c) - ac * (2.0 * c + 1.0);
  t.T13 = 0.5 * (-t.T7 - (c - a) * t.T1);
  return t;
}

ASE_INLINE Eigen::Matrix<std::complex<double>, 3, 4> theodorsen_matrix(double k, double a, double c, double b,
                                                                       double xg) {
  using cd = std::complex<double>;
  const double pi = 3.14159265358979323846;
  const cd i(0.0, 1.0);
  const cd C = theodorsen(k);
  const TFunctions t = t_functions(a, c);
  const double k2 = k * k;
  // Circulatory downwash at the 3/4 chord, per V: Qc/V = R ξ (Theodorsen).
  const cd r_h = i * k;
  const cd r_a = 1.0 + i * k * (0.5 - a);
  const cd r_b = (t.T10 + i * k * t.T11 / 2.0) / pi;
  Eigen::Matrix<cd, 3, 4> Q = Eigen::Matrix<cd, 3, 4>::Zero();
  // Lift (up) L = 2 q π b {...}; generalized force on h/b is -b L, so row = 2π b² {...}.
  Q(0, 0) = -k2 + 2.0 * C * r_h;
  Q(0, 1) = i * k + a * k2 + 2.0 * C * r_a;
  Q(0, 2) = (-i * k * t.T4 + k2 * t.T1) / pi + 2.0 * C * r_b;
  Q.row(0) *= 2.0 * pi * b * b;
  // Moment about the EA (nose up) M_α = 2 q π b² {...}; row = -2π b² {...}.
  const cd ca = 2.0 * (a + 0.5) * C;
  const double X = -t.T1 + t.T8 + (c - a) * t.T4 - 0.5 * t.T11;
  const double Y = t.T7 + (c - a) * t.T1;
  Q(1, 0) = -a * k2 + ca * r_h;
  Q(1, 1) = -i * k * (0.5 - a) + k2 * (1.0 / 8.0 + a * a) + ca * r_a;
  Q(1, 2) = (-(t.T4 + t.T10) + i * k * X - k2 * Y) / pi + ca * r_b;
  Q.row(1) *= -2.0 * pi * b * b;
  // Hinge moment (trailing edge down) M_β = -2 q b² {...}; row = 2 b² {...}.
  const double Z = -2.0 * t.T9 - t.T1 + t.T4 * (a - 0.5);
  Q(2, 0) = k2 * t.T1 + t.T12 * C * r_h;
  Q(2, 1) = i * k * Z - 2.0 * k2 * t.T13 + t.T12 * C * r_a;
  Q(2, 2) = (t.T5 - t.T4 * t.T10) / pi - i * k * t.T4 * t.T11 / (2.0 * pi) + k2 * t.T3 / pi +
            t.T12 * C * r_b;
  Q.row(2) *= 2.0 * b * b;
  // Sears gust: L = 2π ρ V b S(k) w0 at the quarter chord; w0 = w_G e^{ik xg}.
  // (q/V) Q_G w_G = -F  =>  Q_hG = 4π b² S e^{ik xg}, Q_αG = -4π b² (a + 1/2) S e^{ik xg}.
  const cd S = sears(k) * std::exp(i * k * xg);
  Q(0, 3) = 4.0 * pi * b * b * S;
  Q(1, 3) = -4.0 * pi * b * b * (a + 0.5) * S;
  return Q;
}

}  // namespace detail

ASE_INLINE std::complex<double> theodorsen(double k) {
  ASE_THROW_UNLESS(std::isfinite(k) && k >= 0.0,
                   "ase::models::theodorsen: argument 'k' must be finite and >= 0; found " << k);
  // C(k) = 1 - (π/2) k + O(k² ln k): below 1e-12 the Bessel form loses nothing worth keeping.
  if (k < 1e-12) return {1.0, 0.0};
  const double j0 = std::cyl_bessel_j(0.0, k), j1 = std::cyl_bessel_j(1.0, k);
  const double y0 = std::cyl_neumann(0.0, k), y1 = std::cyl_neumann(1.0, k);
  // H_n^(2) = J_n - i Y_n
  const std::complex<double> h0(j0, -y0), h1(j1, -y1);
  return h1 / (h1 + std::complex<double>(0.0, 1.0) * h0);
}

ASE_INLINE std::complex<double> sears(double k) {
  ASE_THROW_UNLESS(std::isfinite(k) && k >= 0.0,
                   "ase::models::sears: argument 'k' must be finite and >= 0; found " << k);
  const double j0 = std::cyl_bessel_j(0.0, k), j1 = std::cyl_bessel_j(1.0, k);
  const std::complex<double> i(0.0, 1.0);
  return theodorsen(k) * (j0 - i * j1) + i * j1;
}

ASE_INLINE void TypicalSectionParams::validate() const {
  const char* w = "ase::models::TypicalSectionParams::validate";
  auto fin = [&](const char* n, double x) { validate::finite_scalar(w, n, x); };
  fin("a", a); fin("x_alpha", x_alpha); fin("r_alpha2", r_alpha2); fin("omega_ratio", omega_ratio);
  fin("mu", mu); fin("c", c); fin("x_beta", x_beta); fin("r_beta2", r_beta2);
  fin("omega_beta_ratio", omega_beta_ratio); fin("gust_reference", gust_reference);
  fin("semichord", semichord); fin("omega_alpha", omega_alpha); fin("density", density);
  fin("structural_damping_g", structural_damping_g);
  ASE_THROW_UNLESS(a > -1.0 && a < 1.0, w << ": argument 'a' must lie in (-1, 1) semichords; found " << a);
  validate::positive(w, "mu", mu);
  validate::positive(w, "r_alpha2", r_alpha2);
  validate::nonnegative(w, "omega_ratio", omega_ratio);
  validate::positive(w, "semichord", semichord);
  validate::positive(w, "omega_alpha", omega_alpha);
  validate::positive(w, "density", density);
  validate::nonnegative(w, "structural_damping_g", structural_damping_g);
  ASE_THROW_UNLESS(r_alpha2 > x_alpha * x_alpha,
                   w << ": arguments 'r_alpha2', 'x_alpha' must satisfy r_alpha2 > x_alpha^2 (positive "
                        "definite mass); found r_alpha2 = " << r_alpha2 << ", x_alpha = " << x_alpha);
  if (flap != FlapKind::none) {
    ASE_THROW_UNLESS(c > -1.0 && c < 1.0, w << ": argument 'c' must lie in (-1, 1) semichords; found " << c);
    validate::positive(w, "r_beta2", r_beta2);
    validate::nonnegative(w, "omega_beta_ratio", omega_beta_ratio);
    ASE_THROW_UNLESS(r_beta2 > x_beta * x_beta,
                     w << ": arguments 'r_beta2', 'x_beta' must satisfy r_beta2 > x_beta^2; found r_beta2 = "
                       << r_beta2 << ", x_beta = " << x_beta);
  }
  ASE_THROW_UNLESS(!(gust && flap == FlapKind::structural),
                   w << ": argument 'gust' is not supported with flap = structural (the hinge moment "
                        "of a convected gust is not implemented); found gust = true");
}

namespace detail {
/// Merged Q of the section for the partition implied by p.
ASE_INLINE Eigen::MatrixXcd typical_section_q(const TypicalSectionParams& p, double k) {
  ASE_THROW_UNLESS(std::isfinite(k) && k >= 0.0,
                   "ase::models::typical_section (exact): argument 'k' must be finite and >= 0; found " << k);
  const double c = p.flap == FlapKind::none ? 1.0 : p.c;
  const Eigen::Matrix<std::complex<double>, 3, 4> F =
      theodorsen_matrix(k, p.a, c, p.semichord, p.gust_reference);
  const Eigen::Index nh = p.flap == FlapKind::structural ? 3 : 2;
  const Eigen::Index nc = p.flap == FlapKind::control ? 1 : 0;
  const Eigen::Index ng = p.gust ? 1 : 0, nl = p.loads ? 2 : 0;
  // Source rows (forces on h/b, α, β) and columns (h/b, α, β, gust) of each partition entry.
  std::vector<int> cols = {0, 1};
  if (p.flap != FlapKind::none) cols.push_back(2);
  if (p.gust) cols.push_back(3);
  Eigen::MatrixXcd Q(nh + nl, nh + nc + ng);
  for (Eigen::Index j = 0; j < Q.cols(); ++j) {
    for (Eigen::Index i = 0; i < nh; ++i) Q(i, j) = F(i, cols[size_t(j)]);
    if (nl == 2) {
      Q(nh, j) = -F(0, cols[size_t(j)]) / p.semichord;  // lift, positive up
      Q(nh + 1, j) = F(1, cols[size_t(j)]);             // moment about the EA
    }
  }
  return Q;
}
}  // namespace detail

ASE_INLINE ModelData typical_section(const TypicalSectionParams& p, const Eigen::VectorXd& k) {
  p.validate();
  const char* w = "ase::models::typical_section";
  validate::reduced_frequencies(w, "k", k);

  const double b = p.semichord, pi = 3.14159265358979323846;
  const double m = p.mu * pi * p.density * b * b;
  const double mb2 = m * b * b;
  const double wa = p.omega_alpha, wh = p.omega_ratio * wa, wb = p.omega_beta_ratio * wa;
  // Full 3-DOF inertia (coordinates h/b, α, β), work-conjugate forces [b P, M_α, M_β].
  Eigen::Matrix3d M3;
  const double iab = p.r_beta2 + (p.c - p.a) * p.x_beta;
  M3 << 1.0, p.x_alpha, p.x_beta,
        p.x_alpha, p.r_alpha2, iab,
        p.x_beta, iab, p.r_beta2;
  M3 *= mb2;
  const Eigen::Vector3d K3 = mb2 * Eigen::Vector3d(wh * wh, p.r_alpha2 * wa * wa, p.r_beta2 * wb * wb);

  const Eigen::Index nh = p.flap == FlapKind::structural ? 3 : 2;
  const Eigen::Index nc = p.flap == FlapKind::control ? 1 : 0;
  const Eigen::Index nl = p.loads ? 2 : 0;

  ModelData out;
  auto& s = out.structure;
  s.Mhh = M3.topLeftCorner(nh, nh);
  s.Khh = K3.head(nh).asDiagonal();
  s.Bhh = Eigen::MatrixXd::Zero(nh, nh);
  for (Eigen::Index i = 0; i < nh; ++i)
    s.Bhh(i, i) = p.structural_damping_g * std::sqrt(s.Khh(i, i) * s.Mhh(i, i));
  s.Mhc = M3.block(0, 2, nh, nc);
  s.psi = Eigen::MatrixXd::Identity(nh, nh);
  s.omega2 = Eigen::Vector3d(wh * wh, wa * wa, wb * wb).head(nh);
  s.MLh = Eigen::MatrixXd::Zero(nl, nh);
  s.MLc = Eigen::MatrixXd::Zero(nl, nc);
  if (nl == 2) {
    // (2.33): P_L^i = -M_Lh ξ̈ - M_Lc δ̈. Lift (up) gains +m b (ξ̈1 + x_α α̈ + x_β β̈) from the
    // d'Alembert force of the downward acceleration; the EA moment loses row 2 of M.
    const Eigen::Vector3d lift = -(m * b) * Eigen::Vector3d(1.0, p.x_alpha, p.x_beta);
    const Eigen::Vector3d mom = M3.row(1).transpose();
    s.MLh.row(0) = lift.head(nh).transpose();
    s.MLh.row(1) = mom.head(nh).transpose();
    if (nc == 1) { s.MLc(0, 0) = lift(2); s.MLc(1, 0) = mom(2); }
  }

  const TypicalSectionParams pc = p;
  out.exact = [pc](double kk) { return detail::typical_section_q(pc, kk); };
  AeroTable& t = out.table;
  t.k = k;
  t.nh = nh; t.nc = nc; t.ng = p.gust ? 1 : 0; t.nl = nl;
  t.semichord = b;
  t.Q.reserve(size_t(k.size()));
  for (Eigen::Index i = 0; i < k.size(); ++i) t.Q.push_back(detail::typical_section_q(p, k(i)));
  t.column_names = {"h/b", "alpha"};
  t.row_names = {"h/b", "alpha"};
  if (nh == 3) { t.column_names.push_back("beta"); t.row_names.push_back("beta"); }
  if (nc == 1) t.column_names.push_back("beta");
  if (p.gust) t.column_names.push_back("w_G");
  if (nl == 2) { t.row_names.push_back("lift"); t.row_names.push_back("moment_ea"); }
  t.validate(w);

  out.density = p.density;
  out.semichord = b;
  out.reference_speed = b * wa;
  out.name = std::string("typical section (") +
             (p.flap == FlapKind::none ? "2 DOF" : p.flap == FlapKind::control ? "2 DOF + control flap"
                                                                                 : "3 DOF flap") + ")";
  return out;
}

}  // namespace ase::models
