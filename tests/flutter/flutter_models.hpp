#pragma once
// Test models of the flutter tests, built here from first principles so the
// flutter module is checked independently of the chapter 2-4 code:
//  * the 2-DOF typical section with exact Theodorsen aerodynamics (Bessel
//    functions) and its exact k-method flutter point (Newton on the 2x2 flutter
//    determinant in (V, k));
//  * a state-space model of it whose Theodorsen function is a least-squares
//    lag fit C(p) ~ 1 + sum a_i p/(p + beta_i) (n_lag aerodynamic states, the
//    minimum-state structure: the circulatory term is rank one), assembled in
//    the layout of Eq. (4.5) and templated on the scalar for dual-number checks.
// Units: b = 1, rho = 1, omega_alpha = 1; coordinates xi = [h/b, alpha].

#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "ase/core/aero_table.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/modal/generalized.hpp"

namespace ase_test {

using cd = std::complex<double>;

/// Theodorsen's function C(k) = H1(k) / (H1(k) + i H0(k)), H_n = J_n - i Y_n.
inline cd theodorsen(double k) {
  if (k <= 0) return 1.0;
  const cd h1(std::cyl_bessel_j(1.0, k), -std::cyl_neumann(1.0, k));
  const cd h0(std::cyl_bessel_j(0.0, k), -std::cyl_neumann(0.0, k));
  return h1 / (h1 + cd(0, 1) * h0);
}

struct Section {
  double a = -0.2, xa = 0.1, mu = 20.0, ra2 = 0.24, sigma = 0.4;  // Hodges-Pierce case
  double mass() const { return mu * M_PI; }                      // m = mu pi rho b^2
};

/// Aerodynamic matrix Q(p) (P = -q Q xi) for a given circulation function value Cp.
inline Eigen::Matrix2cd section_Q(const Section& s, cd p, cd Cp) {
  const double a = s.a, tp = 2 * M_PI;
  Eigen::Matrix2cd Q;
  Q(0, 0) = tp * (p * p + 2.0 * Cp * p);
  Q(0, 1) = tp * (p - a * p * p + 2.0 * Cp * (1.0 + (0.5 - a) * p));
  Q(1, 0) = -tp * (a * p * p + 2.0 * (a + 0.5) * Cp * p);
  Q(1, 1) = tp * ((0.5 - a) * p + (0.125 + a * a) * p * p -
                  2.0 * (a + 0.5) * Cp * (1.0 + (0.5 - a) * p));
  return Q;
}

template <class S = double>
Eigen::Matrix<S, 2, 2> section_M(const Section& s, const S& xa, const S& ra2) {
  Eigen::Matrix<S, 2, 2> M;
  M << S(1), xa, xa, ra2;
  return (S(s.mass()) * M).eval();
}
template <class S = double>
Eigen::Matrix<S, 2, 2> section_K(const Section& s, const S& ra2, const S& sigma) {
  Eigen::Matrix<S, 2, 2> K;
  K << sigma * sigma, S(0), S(0), ra2;
  return (S(s.mass()) * K).eval();
}

inline ase::modal::GeneralizedMatrices<double> section_structure(const Section& s) {
  ase::modal::GeneralizedMatrices<double> g;
  g.Mhh = section_M<double>(s, s.xa, s.ra2);
  g.Khh = section_K<double>(s, s.ra2, s.sigma);
  g.Bhh = Eigen::MatrixXd::Zero(2, 2);
  g.Mhc.resize(2, 0);
  g.psi = Eigen::MatrixXd::Identity(2, 2);
  g.omega2 = Eigen::Vector2d(s.sigma * s.sigma, 1.0);
  return g;
}

/// Lag fit of C(ik) - 1 = sum a_i ik/(ik + beta_i) on k in (0, kmax], fixed beta.
struct LagFit {
  Eigen::VectorXd beta, a;
  cd eval(cd p) const {
    cd c = 1.0;
    for (Eigen::Index i = 0; i < a.size(); ++i) c += a(i) * p / (p + beta(i));
    return c;
  }
  double max_error(double kmax, int n = 400) const {
    double e = 0;
    for (int j = 1; j <= n; ++j) {
      const double k = kmax * j / n;
      e = std::max(e, std::abs(eval(cd(0, k)) - theodorsen(k)));
    }
    return e;
  }
};

inline LagFit fit_theodorsen(const Eigen::VectorXd& beta, double kmax = 1.5, int nk = 60) {
  const Eigen::Index nl = beta.size();
  Eigen::MatrixXd A(2 * nk, nl);
  Eigen::VectorXd r(2 * nk);
  for (int j = 0; j < nk; ++j) {
    const double k = kmax * (j + 1) / nk;
    const cd p(0, k), c = theodorsen(k) - 1.0;
    for (Eigen::Index i = 0; i < nl; ++i) {
      const cd t = p / (p + beta(i));
      A(2 * j, i) = t.real();
      A(2 * j + 1, i) = t.imag();
    }
    r(2 * j) = c.real();
    r(2 * j + 1) = c.imag();
  }
  LagFit f;
  f.beta = beta;
  f.a = A.colPivHouseholderQr().solve(r);
  return f;
}

/// State-space matrix in the layout of (4.5): states [xi; xi'; x_lag]. Templated
/// on the scalar; design variables xa, ra2, sigma may be dual.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> section_A(const Section& s, const LagFit& f,
                                                           double V, const S& xa, const S& ra2,
                                                           const S& sigma, double rho = 1.0) {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index nl = f.a.size(), n = 4 + nl;
  const double b = 1.0, q = 0.5 * rho * V * V, a = s.a, tp = 2 * M_PI;
  double cinf = 1.0;
  for (Eigen::Index i = 0; i < nl; ++i) cinf += f.a(i);
  Eigen::Matrix2d A1nc, A2nc;
  A1nc << 0, tp, 0, tp * (0.5 - a);
  A2nc << tp, -tp * a, -tp * a, tp * (0.125 + a * a);
  const Eigen::Vector2d w(1.0, -(a + 0.5)), u0(0.0, 1.0), u1(1.0, 0.5 - a);
  const Eigen::Matrix<S, 2, 2> M = section_M<S>(s, xa, ra2), K = section_K<S>(s, ra2, sigma);
  const Eigen::Matrix<S, 2, 2> Mbar = M + (q * b * b / (V * V) * A2nc).cast<S>();
  const Eigen::Matrix2d K0 = q * 4 * M_PI * cinf * w * u0.transpose();
  const Eigen::Matrix2d B0 = q * (b / V) * (A1nc + 4 * M_PI * cinf * w * u1.transpose());
  Eigen::MatrixXd Dl(2, nl);
  for (Eigen::Index i = 0; i < nl; ++i) Dl.col(i) = q * 4 * M_PI * w * f.a(i) * f.beta(i);
  Mat rhs(2, n);
  rhs.leftCols(2) = -(K + K0.cast<S>());
  rhs.middleCols(2, 2) = -B0.cast<S>();
  rhs.rightCols(nl) = Dl.cast<S>();
  const Mat acc = Eigen::PartialPivLU<Eigen::Matrix<S, 2, 2>>(Mbar).solve(rhs);
  Mat A = Mat::Zero(n, n);
  A(0, 2) = S(1);
  A(1, 3) = S(1);
  A.middleRows(2, 2) = acc;
  for (Eigen::Index i = 0; i < nl; ++i) {
    A(4 + i, 0) = S(V / b * u0(0));
    A(4 + i, 1) = S(V / b * u0(1));
    A(4 + i, 2) = S(u1(0));
    A(4 + i, 3) = S(u1(1));
    A(4 + i, 4 + i) = S(-V / b * f.beta(i));
  }
  return A;
}

inline Eigen::MatrixXd section_A(const Section& s, const LagFit& f, double V, double rho = 1.0) {
  return section_A<double>(s, f, V, s.xa, s.ra2, s.sigma, rho);
}

/// Tabulated Q(ik) of the section, exact Theodorsen (fit == nullptr) or the lag fit.
inline ase::AeroTable section_table(const Section& s, const Eigen::VectorXd& k,
                                    const LagFit* fit = nullptr) {
  ase::AeroTable t;
  t.k = k;
  t.nh = 2;
  t.semichord = 1.0;
  for (Eigen::Index i = 0; i < k.size(); ++i) {
    const cd p(0, k(i));
    t.Q.push_back(section_Q(s, p, fit ? fit->eval(p) : theodorsen(k(i))));
  }
  return t;
}

/// Exact k-method flutter point: det(-w^2 M + K + q Q(ik)) = 0 in (V, k), w = k V / b.
struct ExactFlutter {
  double V = 0, omega = 0, k = 0;
  bool converged = false;
};

inline ExactFlutter exact_flutter(const Section& s, double V0, double k0) {
  const Eigen::Matrix2d M = section_M<double>(s, s.xa, s.ra2), K = section_K<double>(s, s.ra2, s.sigma);
  auto F = [&](double V, double k) {
    const double w = k * V, q = 0.5 * V * V;
    const Eigen::Matrix2cd D = -w * w * M.cast<cd>() + K.cast<cd>() +
                               q * section_Q(s, cd(0, k), theodorsen(k));
    return Eigen::Vector2d(D.determinant().real(), D.determinant().imag());
  };
  ExactFlutter out;
  double V = V0, k = k0;
  for (int it = 0; it < 60; ++it) {
    const Eigen::Vector2d f = F(V, k);
    const double hv = 1e-7 * V, hk = 1e-7 * k;
    Eigen::Matrix2d J;
    J.col(0) = (F(V + hv, k) - F(V - hv, k)) / (2 * hv);
    J.col(1) = (F(V, k + hk) - F(V, k - hk)) / (2 * hk);
    const Eigen::Vector2d d = J.lu().solve(f);
    V -= d(0);
    k -= d(1);
    if (std::abs(d(0)) < 1e-14 * V && std::abs(d(1)) < 1e-14 * k) {
      out.converged = true;
      break;
    }
  }
  out.V = V;
  out.k = k;
  out.omega = k * V;
  return out;
}

/// The four-lag minimum-state fit of Theodorsen's function used across the flutter tests.
inline LagFit four_lags() {
  Eigen::VectorXd beta(4);
  beta << 0.04, 0.15, 0.45, 1.3;
  return fit_theodorsen(beta);
}

/// The typical-section sweep case of the flutter tests (U/(b w_a) 0.5..3, rho = 1).
inline ase::flutter::SweepCase section_case(int n_dev = 10) {
  ase::flutter::SweepCase c;
  c.velocities = Eigen::VectorXd::LinSpaced(6, 0.5, 3.0);
  c.n_dev = n_dev;
  c.density = 1.0;
  return c;
}

}  // namespace ase_test
