#pragma once
/// \file strip_wing-inl.hpp
/// \brief Definitions of <ase/models/strip_wing.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/models/strip_wing.hpp"

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/modes.hpp"
#include "ase/modal/transform.hpp"

namespace ase::models {

ASE_INLINE void StripWingParams::validate() const {
  const char* w = "ase::models::StripWingParams::validate";
  validate::positive(w, "semispan", semispan);
  validate::positive(w, "root_semichord", root_semichord);
  validate::positive(w, "taper", taper);
  ASE_THROW_UNLESS(std::isfinite(a) && a > -1.0 && a < 1.0, w << ": argument 'a' must lie in (-1, 1); found " << a);
  validate::finite_scalar(w, "x_alpha", x_alpha);
  validate::positive(w, "r_alpha2", r_alpha2);
  ASE_THROW_UNLESS(r_alpha2 > x_alpha * x_alpha, w << ": arguments 'r_alpha2', 'x_alpha' must satisfy r_alpha2 > "
                                                      "x_alpha^2; found " << r_alpha2 << ", " << x_alpha);
  validate::positive(w, "mass_per_span", mass_per_span);
  validate::positive(w, "EI", EI);
  validate::positive(w, "GJ", GJ);
  validate::finite_scalar(w, "stiffness_exponent", stiffness_exponent);
  validate::positive(w, "density", density);
  ASE_THROW_UNLESS(n_bending >= 0 && n_torsion >= 0 && n_bending + n_torsion >= 1,
                   w << ": arguments 'n_bending', 'n_torsion' must be >= 0 with a positive sum; found "
                     << n_bending << ", " << n_torsion);
  ASE_THROW_UNLESS(n_strips >= 1, w << ": argument 'n_strips' must be >= 1; found " << n_strips);
  ASE_THROW_UNLESS(n_quadrature >= 0, w << ": argument 'n_quadrature' must be >= 0; found " << n_quadrature);
  validate::nonnegative(w, "structural_damping_g", structural_damping_g);
  ASE_THROW_UNLESS(n_uncoupled >= 0, w << ": argument 'n_uncoupled' must be >= 0; found " << n_uncoupled);
  if (n_uncoupled > 0) validate::positive(w, "uncoupled_omega", uncoupled_omega);
  if (free_root) {
    validate::nonnegative(w, "fuselage_mass", fuselage_mass);
    validate::finite_scalar(w, "fuselage_x", fuselage_x);
    validate::nonnegative(w, "fuselage_pitch_inertia", fuselage_pitch_inertia);
  }
  if (control) {
    ASE_THROW_UNLESS(std::isfinite(flap_start) && flap_start >= 0.0 && flap_start < 1.0,
                     w << ": argument 'flap_start' must lie in [0, 1); found " << flap_start);
    ASE_THROW_UNLESS(std::isfinite(c) && c > -1.0 && c < 1.0, w << ": argument 'c' must lie in (-1, 1); found " << c);
    validate::finite_scalar(w, "x_beta", x_beta);
    validate::nonnegative(w, "r_beta2", r_beta2);
  }
}

namespace detail {

/// Number of generalized coordinates: elastic, rigid-body, uncoupled.
ASE_INLINE Eigen::Index strip_coordinates(const StripWingParams& p) {
  return p.n_bending + p.n_torsion + (p.free_root ? 2 : 0) + p.n_uncoupled;
}

/// Gauss-Legendre nodes and weights on [0, L].
ASE_INLINE void gauss_legendre(int n, double L, Eigen::VectorXd& x, Eigen::VectorXd& w) {
  const double pi = 3.14159265358979323846;
  x.resize(n);
  w.resize(n);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(pi * (i + 0.75) / (n + 0.5));
    double dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x(i) = 0.5 * L * (1.0 - z);
    w(i) = L / ((1.0 - z * z) * dp * dp);
  }
}

/// Assumed shapes at y: rows [h (m, per ξ); α], and their derivatives for the stiffness.
struct StripShapes {
  Eigen::MatrixXd T;    // 2 x n: h (dimensional) and α per coordinate
  Eigen::VectorXd h2;   // b_r H_i''
  Eigen::VectorXd a1;   // A_j'
};

ASE_INLINE StripShapes strip_shapes(const StripWingParams& p, double y) {
  const double pi = 3.14159265358979323846, L = p.semispan;
  const int nb = p.n_bending, nt = p.n_torsion, n = int(strip_coordinates(p));
  StripShapes s;
  s.T = Eigen::MatrixXd::Zero(2, n);
  s.h2 = Eigen::VectorXd::Zero(n);
  s.a1 = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < nb; ++i) {
    const double g = (2.0 * i + 1.0) * pi / 2.0 / L;
    s.T(0, i) = p.root_semichord * (1.0 - std::cos(g * y));
    s.h2(i) = p.root_semichord * g * g * std::cos(g * y);
  }
  for (int j = 0; j < nt; ++j) {
    const double g = (2.0 * j + 1.0) * pi / 2.0 / L;
    s.T(1, nb + j) = std::sin(g * y);
    s.a1(nb + j) = g * std::cos(g * y);
  }
  if (p.free_root) {  // rigid plunge and pitch about the elastic axis
    s.T(0, nb + nt) = p.root_semichord;
    s.T(1, nb + nt + 1) = 1.0;
  }
  return s;
}

/// Assumed-coordinate merged Q(ik) (rows: nh then loads; columns: nh, flap, gust).
ASE_INLINE Eigen::MatrixXcd strip_wing_q(const StripWingParams& p, double k) {
  using cd = std::complex<double>;
  ASE_THROW_UNLESS(std::isfinite(k) && k >= 0.0,
                   "ase::models::strip_wing (exact): argument 'k' must be finite and >= 0; found " << k);
  const Eigen::Index n = strip_coordinates(p);
  const Eigen::Index nc = p.control ? 1 : 0, ng = p.gust ? 1 : 0, nl = p.loads ? 3 : 0;
  Eigen::MatrixXcd Q = Eigen::MatrixXcd::Zero(n + nl, n + nc + ng);
  const double L = p.semispan, dy = L / p.n_strips, br = p.root_semichord;
  for (int s = 0; s < p.n_strips; ++s) {
    const double y = (s + 0.5) * dy;
    const double b = br * (1.0 - (1.0 - p.taper) * y / L);
    const bool flap = p.control && y >= p.flap_start * L;
    const double c = p.control ? p.c : 1.0;
    const Eigen::Matrix<cd, 3, 4> F = theodorsen_matrix(k * b / br, p.a,
    c, b, 0.0);
    const StripShapes sh = strip_shapes(p, y);
    Eigen::MatrixXd G = sh.T;  // local coordinates [h/b; α]
    G.row(0) /= b;
    const Eigen::MatrixXcd Gc = G.cast<cd>();
    const Eigen::Matrix<cd, 2, 2> F2 = F.topLeftCorner<2, 2>();
    Q.topLeftCorner(n, n) += dy * (Gc.transpose() * F2 * Gc);
    // columns: flap, gust
    Eigen::Index col = n;
    if (p.control) {
      if (flap) Q.block(0, col, n, 1) += dy * (Gc.transpose() * F.block<2, 1>(0, 2));
      ++col;
    }
    if (p.gust) Q.block(0, col, n, 1) += dy * (Gc.transpose() * F.block<2, 1>(0, 3));
    if (nl == 3) {
      // lift (up) = -(1/b) (row h of F) x_loc; bending moment = y * lift; torque = row α
      Eigen::Matrix<cd, 3, 4> R;
      R.row(0) = -F.row(0) / b;
      R.row(1) = -y * F.row(0) / b;
      R.row(2) = F.row(1);
      const Eigen::Matrix<cd, 3, 2> R2 = R.leftCols<2>();
      Q.block(n, 0, 3, n) += dy * (R2 * Gc);
      Eigen::Index cc = n;
      if (p.control) {
        if (flap) Q.block(n, cc, 3, 1) += dy * R.col(2);
        ++cc;
      }
      if (p.gust) Q.block(n, cc, 3, 1) += dy * R.col(3);
    }
  }
  return Q;
}

}  // namespace detail

ASE_INLINE ModelData strip_wing(const StripWingParams& p, const Eigen::VectorXd& k) {
  p.validate();
  const char* w = "ase::models::strip_wing";
  validate::reduced_frequencies(w, "k", k);

  const Eigen::Index n = detail::strip_coordinates(p);
  const Eigen::Index nc = p.control ? 1 : 0, nl = p.loads ? 3 : 0;
  const double L = p.semispan, br = p.root_semichord;
  const int nq = p.n_quadrature > 0 ? p.n_quadrature : int(4 * n + 24);
  Eigen::VectorXd yq, wq;
  detail::gauss_legendre(nq, L, yq, wq);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n), K = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd Mhc = Eigen::MatrixXd::Zero(n, nc), MLh = Eigen::MatrixXd::Zero(nl, n),
                  MLc = Eigen::MatrixXd::Zero(nl, nc);
  for (int q = 0; q < nq; ++q) {
    const double y = yq(q), b = br * (1.0 - (1.0 - p.taper) * y / L), r = b / br;
    const double m = p.mass_per_span * r * r, Sa = m * p.x_alpha * b, Ia = m * p.r_alpha2 * b * b;
    const double EI = p.EI * std::pow(r, p.stiffness_exponent), GJ = p.GJ * std::pow(r, p.stiffness_exponent);
    const detail::StripShapes sh = detail::strip_shapes(p, y);
    Eigen::Matrix2d mm;
    mm << m, Sa, Sa, Ia;
    M += wq(q) * (sh.T.transpose() * mm * sh.T);
    K += wq(q) * (EI * sh.h2 * sh.h2.transpose() + GJ * sh.a1 * sh.a1.transpose());
    const bool flap = p.control && y >= p.flap_start * L;
    const double Sb = m * b * p.x_beta, Iab = m * b * b * (p.r_beta2 + (p.c - p.a) * p.x_beta);
    if (flap) Mhc += wq(q) * (sh.T.transpose() * Eigen::Vector2d(Sb, Iab));
    if (nl == 3) {
      const Eigen::RowVector2d lift(-m, -Sa), tq(Sa, Ia);
      MLh.row(0) += wq(q) * (lift * sh.T);
      MLh.row(1) += wq(q) * y * (lift * sh.T);
      MLh.row(2) += wq(q) * (tq * sh.T);
      if (flap) {
        MLc(0, 0) += -wq(q) * Sb;
        MLc(1, 0) += -wq(q) * y * Sb;
        MLc(2, 0) += wq(q) * Iab;
      }
    }
  }
  const Eigen::Index ne = p.n_bending + p.n_torsion;
  if (p.free_root) {  // fuselage point mass at the root: h = b_r ξ_p + d α
    const double d = p.fuselage_x * br, mf = p.fuselage_mass;
    M(ne, ne) += mf * br * br;
    M(ne, ne + 1) += mf * br * d;
    M(ne + 1, ne) += mf * br * d;
    M(ne + 1, ne + 1) += mf * d * d + p.fuselage_pitch_inertia;
  }
  for (int u = 0; u < p.n_uncoupled; ++u) {
    const Eigen::Index j = n - p.n_uncoupled + u;
    const double mu = p.mass_per_span * L, om = p.uncoupled_omega * (u + 1);
    M(j, j) = mu;
    K(j, j) = mu * om * om;
  }
  M = (0.5 * (M + M.transpose())).eval();
  K = (0.5 * (K + K.transpose())).eval();

  ModelData out;
  AeroTable t;
  t.k = k;
  t.nh = n; t.nc = nc; t.ng = p.gust ? 1 : 0; t.nl = nl;
  t.semichord = br;
  for (Eigen::Index i = 0; i < k.size(); ++i) t.Q.push_back(detail::strip_wing_q(p, k(i)));
  for (int i = 0; i < p.n_bending; ++i) t.column_names.push_back("bending" + std::to_string(i + 1));
  for (int j = 0; j < p.n_torsion; ++j) t.column_names.push_back("torsion" + std::to_string(j + 1));
  if (p.free_root) { t.column_names.push_back("rigid_plunge"); t.column_names.push_back("rigid_pitch"); }
  for (int u = 0; u < p.n_uncoupled; ++u) t.column_names.push_back("uncoupled" + std::to_string(u + 1));
  if (!p.normal_modes) t.row_names = t.column_names;
  if (p.normal_modes) {
    t.column_names.clear();
    for (Eigen::Index j = 0; j < n; ++j) t.column_names.push_back("mode" + std::to_string(j + 1));
    t.row_names = t.column_names;
  }
  if (p.control) t.column_names.push_back("flap");
  if (p.gust) t.column_names.push_back("w_G");
  if (nl == 3) { t.row_names.push_back("root_shear"); t.row_names.push_back("root_bending"); t.row_names.push_back("root_torque"); }

  auto& s = out.structure;
  if (p.normal_modes) {
    modal::Modes<double> md = modal::modified_modes(K, M);  // (2.17)-(2.19)
    // rigid-body modes: omega^2 is round-off of the largest; make it exactly 0
    const double w2max = std::max(md.omega2.cwiseAbs().maxCoeff(), 1e-300);
    for (Eigen::Index j = 0; j < n; ++j)
      if (std::abs(md.omega2(j)) <= 1e-10 * w2max) md.omega2(j) = 0.0;
    const Eigen::MatrixXd P = md.psi;
    s.Mhh = Eigen::MatrixXd::Identity(n, n);
    s.Khh = md.omega2.asDiagonal();
    s.Bhh = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index j = 0; j < n; ++j) s.Bhh(j, j) = p.structural_damping_g * std::sqrt(std::max(md.omega2(j), 0.0));
    s.Mhc = P.transpose() * Mhc;   // (2.29)
    s.MLh = MLh * P;               // (2.36)
    s.MLc = MLc;
    s.psi = Eigen::MatrixXd::Identity(n, n);
    s.omega2 = md.omega2;
    t = modal::transform(t, P);    // (2.42)
    const StripWingParams pc = p;
    out.exact = [pc, P](double kk) {
      AeroTable one;
      one.k = Eigen::VectorXd::Constant(1, kk);
      one.nh = detail::strip_coordinates(pc); one.nc = pc.control ? 1 : 0; one.ng = pc.gust ? 1 : 0;
      one.nl = pc.loads ? 3 : 0; one.semichord = pc.root_semichord;
      one.Q.push_back(detail::strip_wing_q(pc, kk));
      return Eigen::MatrixXcd(modal::transform(one, P).Q[0]);
    };
  } else {
    s.Mhh = M;
    s.Khh = K;
    const modal::Modes<double> md = modal::modified_modes(K, M);
    Eigen::VectorXd gw(n);
    for (Eigen::Index j = 0; j < n; ++j) gw(j) = p.structural_damping_g * std::sqrt(std::max(md.omega2(j), 0.0));
    // B = M ψ diag(g ω) ψᵀ M: the same modal damping expressed in assumed coordinates
    s.Bhh = M * md.psi * gw.asDiagonal() * md.psi.transpose() * M;
    s.Mhc = Mhc;
    s.MLh = MLh;
    s.MLc = MLc;
    s.psi = Eigen::MatrixXd::Identity(n, n);
    s.omega2 = md.omega2;
    const StripWingParams pc = p;
    out.exact = [pc](double kk) { return detail::strip_wing_q(pc, kk); };
  }
  t.validate(w);
  out.table = t;
  out.density = p.density;
  out.semichord = br;
  out.reference_speed = 1.0;  // speeds in the model's units (m/s for the defaults)
  out.name = "strip-theory wing (" + std::to_string(p.n_bending) + " bending + " + std::to_string(p.n_torsion) +
             " torsion shapes, " + std::to_string(p.n_strips) + " strips)";
  return out;
}

ASE_INLINE StripWingParams free_free_strip_wing_params() {
  StripWingParams p;
  p.free_root = true;
  p.fuselage_mass = 400;
  p.fuselage_x = -1.0;
  p.fuselage_pitch_inertia = 200;
  p.n_uncoupled = 2;
  p.n_bending = 3;
  p.n_torsion = 3;
  p.n_strips = 20;
  return p;
}

ASE_INLINE ModelData free_free_strip_wing() {
  const StripWingParams p = free_free_strip_wing_params();
  Eigen::VectorXd k(15);
  for (int l = 0; l < 15; ++l) k(l) = 0.001 * std::pow(1e4, l / 14.0);
  return strip_wing(p, k);
}

ASE_INLINE ModelData free_free_gust_strip_wing() {
  StripWingParams p = free_free_strip_wing_params();
  p.n_uncoupled = 0;
  p.n_bending = 2;
  p.n_torsion = 2;
  p.n_strips = 12;
  p.gust = true;
  p.normal_modes = false;
  Eigen::VectorXd k(12);
  for (int l = 0; l < 12; ++l) k(l) = 0.001 * std::pow(3000.0, l / 11.0);
  return strip_wing(p, k);
}

}  // namespace ase::models
