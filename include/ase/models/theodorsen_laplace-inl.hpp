#pragma once
/// \file theodorsen_laplace-inl.hpp
/// \brief Definitions of <ase/models/theodorsen_laplace.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/models/theodorsen_laplace.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"

namespace ase::models {

namespace detail {

constexpr double euler_gamma = 0.57721566490153286061;

/// Ascending series of K0, K1 (and I0, I1).
ASE_INLINE void bessel_series(std::complex<double> z, std::complex<double>& k0, std::complex<double>& k1,
                          std::complex<double>& i0, std::complex<double>& i1) {
  using cd = std::complex<double>;
  const cd t = 0.25 * z * z;
  // term_k = t^k / (k! k!) for I0 and K0; t^k / (k! (k+1)!) for I1 and K1
  cd a = 1.0, b = 1.0;
  cd si0 = 0.0, sk0 = 0.0, si1 = 0.0, sk1 = 0.0;
  double H = 0.0;  // H_k
  for (int k = 0; k < 400; ++k) {
    if (k > 0) {
      a *= t / (double(k) * double(k));
      b *= t / (double(k) * double(k + 1));
      H += 1.0 / double(k);
    }
    si0 += a;
    sk0 += H * a;
    si1 += b;
    // ψ(k+1) + ψ(k+2) = 2 H_k + 1/(k+1) - 2γ
    sk1 += (2.0 * H + 1.0 / double(k + 1) - 2.0 * euler_gamma) * b;
    const double tol = 1e-17;
    if (k > 2 && std::abs(a) <= tol * std::abs(si0) && std::abs(H * a) <= tol * std::abs(sk0) + 1e-300 &&
        std::abs(b) <= tol * std::abs(si1))
      break;
  }
  const cd L = std::log(0.5 * z);
  i0 = si0;
  i1 = 0.5 * z * si1;
  k0 = -(L + euler_gamma) * i0 + sk0;
  k1 = 1.0 / z + L * i1 - 0.25 * z * sk1;
}

/// The integral representation, trapezoidal rule in s (u = s²), for |arg z| < π.
ASE_INLINE void bessel_k_integral(std::complex<double> z, std::complex<double>& k0, std::complex<double>& k1) {
  using cd = std::complex<double>;
  const double pi = 3.14159265358979323846;
  const cd sing = std::sqrt(-2.0 * z);  // branch point of (1 + s²/(2z))^{±1/2}
  const double d = 0.9 * std::abs(sing.imag());
  // error ~ e^{d² - 2π d/h} (and e^{-π²/h²} from the Gaussian): about 1e-17
  double h = 0.5;
  if (d < pi / h) h = std::min(h, 2.0 * pi * d / (39.0 + d * d));
  h = std::max(h, 1e-3);
  const cd w = 0.5 / z;
  cd s0 = 0.0, s1 = 0.0;
  for (int j = 0;; ++j) {
    const double s = h * double(j);
    const double g = std::exp(-s * s) * (j == 0 ? 0.5 : 1.0);
    if (j > 0 && g * (1.0 + s * s) * (1.0 + std::abs(w) * s * s) < 1e-19) break;
    const cd r = std::sqrt(1.0 + w * (s * s));
    s0 += g / r;
    s1 += g * (s * s) * r;
    if (j > 100000) break;
  }
  // ∫_0^∞ e^{-u} u^{-1/2} (..)^{-1/2} du = 2 ∫_0^∞ e^{-s²} (..)^{-1/2} ds, Γ(1/2) = √π;
  // ∫ e^{-u} u^{1/2} (..)^{1/2} du = 2 ∫ s² e^{-s²} (..)^{1/2} ds, Γ(3/2) = √π/2
  const cd pre = std::sqrt(pi / (2.0 * z)) * std::exp(-z);
  k0 = pre * (2.0 * h * s0) / std::sqrt(pi);
  k1 = pre * (2.0 * h * s1) / (0.5 * std::sqrt(pi));
}

/// Asymptotic expansion for large |z|, |arg z| < 3π/2 (used near the negative real axis).
ASE_INLINE void bessel_k_asymptotic(std::complex<double> z, std::complex<double>& k0, std::complex<double>& k1) {
  using cd = std::complex<double>;
  const double pi = 3.14159265358979323846;
  cd t0 = 1.0, t1 = 1.0, s0 = 1.0, s1 = 1.0;
  for (int k = 0; k < 200; ++k) {
    const double m = double(2 * k + 1) * double(2 * k + 1);
    const cd n0 = t0 * (0.0 - m) / (double(k + 1) * 8.0 * z);
    const cd n1 = t1 * (4.0 - m) / (double(k + 1) * 8.0 * z);
    if (std::abs(n0) > std::abs(t0) && k > 1) break;  // the terms start to grow
    t0 = n0;
    t1 = n1;
    s0 += t0;
    s1 += t1;
    if (std::abs(t0) < 1e-17 * std::abs(s0) && std::abs(t1) < 1e-17 * std::abs(s1)) break;
  }
  const cd pre = std::sqrt(pi / (2.0 * z)) * std::exp(-z);
  k0 = pre * s0;
  k1 = pre * s1;
}

}  // namespace detail

ASE_INLINE void bessel_k01(std::complex<double> z, std::complex<double>& k0, std::complex<double>& k1) {
  ASE_THROW_UNLESS(std::isfinite(z.real()) && std::isfinite(z.imag()) && z != std::complex<double>(0.0),
                   "ase::models::bessel_k01: argument 'z' must be finite and nonzero; found (" << z.real()
                                                                                               << ", " << z.imag() << ")");
  const double pi = 3.14159265358979323846;
  // the negative real axis: the value from above (std::log and std::sqrt of -x - 0i
  // would give the one from below)
  if (z.imag() == 0.0 && z.real() < 0) z = std::complex<double>(z.real(), 0.0);
  const double r = std::abs(z), th = std::abs(std::arg(z));
  std::complex<double> i0, i1;
  if (r <= 2.0 || (th > 0.75 * pi && r < 17.0)) detail::bessel_series(z, k0, k1, i0, i1);
  else if (th <= 0.75 * pi) detail::bessel_k_integral(z, k0, k1);
  else detail::bessel_k_asymptotic(z, k0, k1);
}

ASE_INLINE void bessel_i01(std::complex<double> z, std::complex<double>& i0, std::complex<double>& i1) {
  ASE_THROW_UNLESS(std::isfinite(z.real()) && std::isfinite(z.imag()),
                   "ase::models::bessel_i01: argument 'z' must be finite; found (" << z.real() << ", "
                                                                                   << z.imag() << ")");
  std::complex<double> k0, k1;
  if (z == std::complex<double>(0.0)) {
    i0 = 1.0;
    i1 = 0.0;
    return;
  }
  detail::bessel_series(z, k0, k1, i0, i1);
}

ASE_INLINE std::complex<double> theodorsen_laplace(std::complex<double> pbar) {
  ASE_THROW_UNLESS(std::isfinite(pbar.real()) && std::isfinite(pbar.imag()),
                   "ase::models::theodorsen_laplace: argument 'pbar' must be finite; found ("
                       << pbar.real() << ", " << pbar.imag() << ")");
  // C = 1 / (1 + K0/K1), K0/K1 = O(z ln z) at 0
  if (std::abs(pbar) < 1e-300) return 1.0;
  std::complex<double> k0, k1;
  bessel_k01(pbar, k0, k1);
  return k1 / (k0 + k1);
}

ASE_INLINE std::complex<double> theodorsen_laplace_upper(std::complex<double> pbar) {
  if (!(pbar.real() < 0 && pbar.imag() < 0)) return theodorsen_laplace(pbar);
  const double pi = 3.14159265358979323846;
  const std::complex<double> w = -pbar, mi(0.0, -pi);
  std::complex<double> k0, k1, i0, i1;
  bessel_k01(w, k0, k1);
  bessel_i01(w, i0, i1);
  const std::complex<double> K0 = k0 + mi * i0, K1 = -k1 + mi * i1;
  return K1 / (K0 + K1);
}

namespace detail {
/// Q(p̄) of the section with a given value C of Theodorsen's function (C = 0: the
/// non-circulatory part, a quadratic in p̄).
ASE_INLINE Eigen::MatrixXcd section_q_with(const TypicalSectionParams& p, std::complex<double> pbar, std::complex<double> C) {
  using cd = std::complex<double>;
  const double pi = 3.14159265358979323846;
  const double a = p.a, b = p.semichord;
  const bool flap = p.flap == FlapKind::structural;
  const double c = flap ? p.c : 1.0;
  const detail::TFunctions t = detail::t_functions(a, c);
  const cd ik = pbar, k2 = -pbar * pbar;
  const cd r_h = ik, r_a = 1.0 + ik * (0.5 - a), r_b = (t.T10 + ik * t.T11 / 2.0) / pi;
  Eigen::MatrixXcd Q = Eigen::MatrixXcd::Zero(flap ? 3 : 2, flap ? 3 : 2);
  const double f0 = 2.0 * pi * b * b, f1 = -2.0 * pi * b * b, f2 = 2.0 * b * b;
  Q(0, 0) = f0 * (-k2 + 2.0 * C * r_h);
  Q(0, 1) = f0 * (ik + a * k2 + 2.0 * C * r_a);
  const cd ca = 2.0 * (a + 0.5) * C;
  Q(1, 0) = f1 * (-a * k2 + ca * r_h);
  Q(1, 1) = f1 * (-ik * (0.5 - a) + k2 * (1.0 / 8.0 + a * a) + ca * r_a);
  if (flap) {
    const double X = -t.T1 + t.T8 + (c - a) * t.T4 - 0.5 * t.T11;
    const double Y = t.T7 + (c - a) * t.T1;
    const double Z = -2.0 * t.T9 - t.T1 + t.T4 * (a - 0.5);
    Q(0, 2) = f0 * ((-ik * t.T4 + k2 * t.T1) / pi + 2.0 * C * r_b);
    Q(1, 2) = f1 * ((-(t.T4 + t.T10) + ik * X - k2 * Y) / pi + ca * r_b);
    Q(2, 0) = f2 * (k2 * t.T1 + t.T12 * C * r_h);
    Q(2, 1) = f2 * (ik * Z - 2.0 * k2 * t.T13 + t.T12 * C * r_a);
    Q(2, 2) = f2 * ((t.T5 - t.T4 * t.T10) / pi - ik * t.T4 * t.T11 / (2.0 * pi) + k2 * t.T3 / pi +
                    t.T12 * C * r_b);
  }
  return Q;
}
}  // namespace detail

ASE_INLINE Eigen::MatrixXcd typical_section_q_laplace(const TypicalSectionParams& p, std::complex<double> pbar) {
  validate::finite_scalar("ase::models::typical_section_q_laplace", "pbar (real part)", pbar.real());
  validate::finite_scalar("ase::models::typical_section_q_laplace", "pbar (imaginary part)", pbar.imag());
  return detail::section_q_with(p, pbar, theodorsen_laplace_upper(pbar));
}

namespace detail {

/// The structural matrices of the section (those of typical_section()), 2 or 3 DOF.
ASE_INLINE void laplace_structure(const TypicalSectionParams& p, Eigen::MatrixXd& M, Eigen::MatrixXd& K,
                       Eigen::MatrixXd& B) {
  const double b = p.semichord, pi = 3.14159265358979323846;
  const double m = p.mu * pi * p.density * b * b, mb2 = m * b * b;
  const double wa = p.omega_alpha, wh = p.omega_ratio * wa, wb = p.omega_beta_ratio * wa;
  const Eigen::Index n = p.flap == FlapKind::structural ? 3 : 2;
  const double iab = p.r_beta2 + (p.c - p.a) * p.x_beta;
  Eigen::Matrix3d M3;
  M3 << 1.0, p.x_alpha, p.x_beta, p.x_alpha, p.r_alpha2, iab, p.x_beta, iab, p.r_beta2;
  M3 *= mb2;
  const Eigen::Vector3d K3 = mb2 * Eigen::Vector3d(wh * wh, p.r_alpha2 * wa * wa, p.r_beta2 * wb * wb);
  M = M3.topLeftCorner(n, n);
  K = K3.head(n).asDiagonal();
  B = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) B(i, i) = p.structural_damping_g * std::sqrt(K(i, i) * M(i, i));
}

/// F(s) = M s² + B s + K + q Q(s b / V), the columns of the free degrees of freedom
/// (zero stiffness, no damping) divided by s (they vanish at s = 0: the exact zero root).
ASE_INLINE Eigen::MatrixXcd laplace_matrix(const TypicalSectionParams& p, const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                                const Eigen::MatrixXd& B, const std::vector<bool>& free, double V,
                                std::complex<double> s) {
  const double q = 0.5 * p.density * V * V;
  const std::complex<double> pbar = s * p.semichord / V;
  Eigen::MatrixXcd F = (s * s) * M.cast<std::complex<double>>() + s * B.cast<std::complex<double>>() +
                       K.cast<std::complex<double>>() + q * typical_section_q_laplace(p, pbar);
  for (size_t j = 0; j < free.size(); ++j)
    if (free[j]) F.col(Eigen::Index(j)) /= s;
  return F;
}

/// Determinant and its Hadamard scale.
ASE_INLINE std::complex<double> scaled_det(const Eigen::MatrixXcd& F, double& scale) {
  scale = 1.0;
  for (Eigen::Index i = 0; i < F.rows(); ++i) scale *= std::max(F.row(i).norm(), 1e-300);
  return F.determinant();
}

/// Newton on det F(s) from s0 (derivative by a central difference; the fixed point is
/// that of the residual). Returns false when it does not converge.
ASE_INLINE bool laplace_newton(const TypicalSectionParams& p, const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                    const Eigen::MatrixXd& B, const std::vector<bool>& free, double V, std::complex<double>& s,
                    double& residual) {
  using cd = std::complex<double>;
  double sc = 1.0;
  const auto f = [&](cd x) { return scaled_det(laplace_matrix(p, M, K, B, free, V, x), sc); };
  const double unit = std::sqrt(K.diagonal().cwiseAbs().maxCoeff() / M.diagonal().maxCoeff()) + V / p.semichord;
  int small = 0;
  for (int it = 0; it < 80; ++it) {
    const double h = 1e-6 * (std::abs(s) + 1e-3 * unit);
    const cd fs = f(s);
    if (!(std::isfinite(fs.real()) && std::isfinite(fs.imag()))) return false;
    const cd df = (f(s + h) - f(s - h)) / (2.0 * h);
    if (df == cd(0.0)) break;
    cd step = fs / df;
    // keep a root of the upper sheet from jumping across the cut by much
    s -= step;
    if (std::abs(step) <= 4e-16 * (std::abs(s) + 1e-6 * unit)) {
      if (++small >= 2) break;
    }
  }
  const cd fs = f(s);
  residual = std::abs(fs) / sc;
  return std::isfinite(residual) && residual < 1e-8;
}

}  // namespace detail

ASE_INLINE LaplaceRoots typical_section_laplace_roots(const TypicalSectionParams& p, double V, const Eigen::VectorXcd& starts) {
  p.validate();
  const char* w = "ase::models::typical_section_laplace_roots";
  validate::finite_scalar(w, "V", V);
  validate::positive(w, "V", V);
  Eigen::MatrixXd M, K, B;
  detail::laplace_structure(p, M, K, B);
  std::vector<bool> free(static_cast<size_t>(M.rows()));
  Eigen::Index nfree = 0;
  for (Eigen::Index j = 0; j < M.rows(); ++j) {
    free[size_t(j)] = K(j, j) == 0.0 && B(j, j) == 0.0;
    nfree += free[size_t(j)];
  }
  ASE_THROW_UNLESS(starts.size() == M.rows() + nfree,
                   w << ": argument 'starts' must hold " << M.rows() + nfree << " roots (one per mode, two per "
                     << "free degree of freedom); found " << starts.size());
  LaplaceRoots out;
  out.velocity = V;
  out.roots = starts;
  out.residual = Eigen::VectorXd::Zero(starts.size());
  out.exact_zero.assign(size_t(starts.size()), false);
  Eigen::Index zeros = 0;
  for (Eigen::Index r = 0; r < starts.size(); ++r) {
    if (starts(r) == std::complex<double>(0.0) && zeros < nfree) {
      out.exact_zero[size_t(r)] = true;
      ++zeros;
      continue;
    }
    std::complex<double> s = starts(r);
    double res = 0;
    if (!detail::laplace_newton(p, M, K, B, free, V, s, res)) {
      out.status = Status::not_converged;
      out.message = std::string(w) + ": Newton did not converge from the start (" + std::to_string(starts(r).real()) +
                    ", " + std::to_string(starts(r).imag()) + ") at V = " + std::to_string(V);
    }
    out.roots(r) = s;
    out.residual(r) = res;
  }
  ASE_THROW_UNLESS(zeros == nfree, w << ": argument 'starts' must hold the exact zero root of each free degree "
                                        "of freedom (" << nfree << "); found " << zeros);
  return out;
}

ASE_INLINE LaplaceLocus typical_section_laplace_locus(const TypicalSectionParams& p, const Eigen::VectorXd& velocities,
                                                      int steps) {
  using cd = std::complex<double>;
  p.validate();
  const char* w = "ase::models::typical_section_laplace_locus";
  ASE_THROW_UNLESS(velocities.size() >= 1, w << ": argument 'velocities' must hold at least one velocity; found none");
  validate::finite(w, "velocities", velocities);
  validate::strictly_increasing(w, "velocities", velocities);
  validate::positive(w, "velocities", velocities(0));
  ASE_THROW_UNLESS(steps >= 1 && steps <= 100000, w << ": argument 'steps' must be in [1, 100000]; found " << steps);
  Eigen::MatrixXd M, K, B;
  detail::laplace_structure(p, M, K, B);
  const Eigen::Index n = M.rows();
  std::vector<bool> free(static_cast<size_t>(n));
  std::vector<Eigen::Index> elastic;
  Eigen::Index nfree = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    free[size_t(j)] = K(j, j) == 0.0 && B(j, j) == 0.0;
    nfree += free[size_t(j)];
  }
  // V -> 0: q Q(s b/V) -> (ρ b²/2) N2 s², the apparent mass N2 of the non-circulatory
  // part (a quadratic in p̄ with C = 0); the roots there are those of (K, M + ρ b²/2 N2)
  const Eigen::MatrixXcd n1 = detail::section_q_with(p, 1.0, 0.0), nm1 = detail::section_q_with(p, -1.0, 0.0),
                         n0 = detail::section_q_with(p, 0.0, 0.0);
  Eigen::MatrixXd Meff = M + (0.25 * p.density * p.semichord * p.semichord) * (n1 + nm1 - 2.0 * n0).real();
  Meff = (0.5 * (Meff + Meff.transpose())).eval();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ge(K, Meff);
  std::vector<double> om;
  for (Eigen::Index j = 0; j < n; ++j)
    if (ge.eigenvalues()(j) > 1e-12 * ge.eigenvalues().cwiseAbs().maxCoeff()) om.push_back(std::sqrt(ge.eigenvalues()(j)));
  const Eigen::Index nr = Eigen::Index(om.size()) + 2 * nfree;
  LaplaceLocus out;
  out.velocities = velocities;
  out.roots.resize(nr, velocities.size());
  out.residual.resize(nr, velocities.size());
  out.roots.setConstant(std::complex<double>(std::numeric_limits<double>::quiet_NaN(), 0.0));
  out.residual.setConstant(std::numeric_limits<double>::quiet_NaN());
  out.exact_zero.assign(size_t(nr), false);
  const auto start_at = [&](double V) {
    Eigen::VectorXcd s(nr);
    for (size_t j = 0; j < om.size(); ++j) s(Eigen::Index(j)) = cd(0.0, om[j]);
    for (Eigen::Index f = 0; f < nfree; ++f) {
      s(Eigen::Index(om.size()) + 2 * f) = 0.0;
      s(Eigen::Index(om.size()) + 2 * f + 1) = -2.0 * V / ((p.mu + 1.0) * p.semichord);
    }
    return s;
  };
  for (Eigen::Index f = 0; f < nfree; ++f) out.exact_zero[size_t(Eigen::Index(om.size()) + 2 * f)] = true;
  // march: prev, cur roots at Vp, Vc
  double V = velocities(0) / double(steps);
  LaplaceRoots cur = typical_section_laplace_roots(p, V, start_at(V));
  LaplaceRoots prev = cur;
  double Vprev = 0.0;
  bool have_prev = false;
  const auto fail = [&](const std::string& m) {
    out.status = Status::not_converged;
    out.message = std::string(w) + ": " + m;
  };
  if (cur.status != Status::ok) {
    fail(cur.message);
    return out;
  }
  Eigen::Index next = 0;
  double h = velocities(0) / double(steps);
  int guard = 0;
  while (next < velocities.size()) {
    if (++guard > 1000000) {
      fail("too many continuation steps");
      return out;
    }
    if (std::abs(V - velocities(next)) <= 1e-14 * velocities(next)) {
      out.roots.col(next) = cur.roots;
      out.residual.col(next) = cur.residual;
      ++next;
      if (next < velocities.size()) h = std::min(h * 2.0, (velocities(next) - V) / 4.0 + 1e-300);
      continue;
    }
    const double target = velocities(next);
    const double Vn = std::min(V + h, target);
    Eigen::VectorXcd pred = cur.roots;
    if (have_prev) pred += (Vn - V) / (V - Vprev) * (cur.roots - prev.roots);
    else pred = start_at(Vn);  // from V -> 0: the in-vacuo starts
    for (Eigen::Index r = 0; r < nr; ++r)
      if (out.exact_zero[size_t(r)]) pred(r) = 0.0;
    const LaplaceRoots trial = typical_section_laplace_roots(p, Vn, pred);
    // accept when every root converged near its prediction
    bool ok = trial.status == Status::ok;
    for (Eigen::Index r = 0; ok && r < nr; ++r) {
      const double jump = std::abs(trial.roots(r) - pred(r));
      // from the V -> 0 starts (approximate for the damped real root): 30 %
      const double scale = std::abs(cur.roots(r) - (have_prev ? prev.roots(r) : cur.roots(r))) +
                           (have_prev ? 0.02 : 0.3) * (std::abs(pred(r)) + 1e-3 * (om.empty() ? 1.0 : om.back()));
      ok = jump <= scale;
    }
    if (!ok) {
      h *= 0.5;
      if (h < 1e-9 * target) {
        fail("the continuation step fell below 1e-9 V at V = " + std::to_string(V) +
             (trial.status != Status::ok ? " (" + trial.message + ")" : std::string(" (roots jump)")));
        return out;
      }
      continue;
    }
    prev = cur;
    Vprev = V;
    have_prev = true;
    cur = trial;
    V = Vn;
    h = std::min(h * 1.5, target - V > 0 ? target - V : h);
    if (target - V > 0 && h > target - V) h = target - V;
  }
  return out;
}

}  // namespace ase::models