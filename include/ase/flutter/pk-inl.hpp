#pragma once
/// \file pk-inl.hpp
/// \brief Definitions of <ase/flutter/pk.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/flutter/pk.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ase/core/bracketing.hpp"
#include "ase/core/validate.hpp"
#include "ase/linalg/complex_lu.hpp"
#include "ase/linalg/eigen_solver.hpp"

namespace ase::flutter {

ASE_INLINE QhhSpline::QhhSpline(const AeroTable& table) {
  table.validate("ase::flutter::QhhSpline");
  ASE_THROW_UNLESS(table.nh >= 1, "ase::flutter::QhhSpline: argument 'table' must have nh >= 1; "
                                  "found nh = "
                                      << table.nh);
  k_ = table.k;
  const Eigen::Index n = k_.size();
  for (Eigen::Index i = 0; i < n; ++i) y_.push_back(table.Qhh(i));
  m_.assign(size_t(n), Eigen::MatrixXcd::Zero(table.nh, table.nh));
  if (n >= 3) {
    // second derivatives M_i with parabolic run-out ends (M_0 = M_1, M_{n-1} = M_{n-2}),
    // exact for the quadratic k^2 terms of Q (a natural spline's M = 0 ends are not);
    // tridiagonal system by the Thomas algorithm
    std::vector<double> lo(size_t(n), 0.0), di(size_t(n), 0.0), up(size_t(n), 0.0);
    std::vector<Eigen::MatrixXcd> r(size_t(n), Eigen::MatrixXcd::Zero(table.nh, table.nh));
    for (Eigen::Index i = 1; i + 1 < n; ++i) {
      const double h0 = k_(i) - k_(i - 1), h1 = k_(i + 1) - k_(i);
      lo[size_t(i)] = h0 / 6;
      di[size_t(i)] = (h0 + h1) / 3;
      up[size_t(i)] = h1 / 6;
      r[size_t(i)] = (y_[size_t(i + 1)] - y_[size_t(i)]) / h1 -
                     (y_[size_t(i)] - y_[size_t(i - 1)]) / h0;
    }
    di[1] += lo[1];
    lo[1] = 0;
    di[size_t(n - 2)] += up[size_t(n - 2)];
    up[size_t(n - 2)] = 0;
    for (Eigen::Index i = 2; i + 1 < n; ++i) {
      const double w = lo[size_t(i)] / di[size_t(i - 1)];
      di[size_t(i)] -= w * up[size_t(i - 1)];
      r[size_t(i)] -= w * r[size_t(i - 1)];
    }
    for (Eigen::Index i = n - 2; i >= 1; --i) {
      Eigen::MatrixXcd rhs = r[size_t(i)];
      if (i + 1 < n - 1) rhs -= up[size_t(i)] * m_[size_t(i + 1)];
      m_[size_t(i)] = rhs / di[size_t(i)];
    }
    m_[0] = m_[1];
    m_[size_t(n - 1)] = m_[size_t(n - 2)];
  }
}

ASE_INLINE Eigen::MatrixXcd QhhSpline::eval(double k, bool deriv) const {
  const Eigen::Index n = k_.size();
  extrapolated_ = k < k_(0) || k > k_(n - 1);
  if (n == 1) return deriv ? Eigen::MatrixXcd::Zero(y_[0].rows(), y_[0].cols()) : y_[0];
  if (k < k_(0) || k > k_(n - 1)) {
    const bool lo = k < k_(0);
    const double ke = lo ? k_(0) : k_(n - 1);
    const Eigen::MatrixXcd slope = eval_in(ke, true);
    return deriv ? slope : Eigen::MatrixXcd(eval_in(ke, false) + (k - ke) * slope);
  }
  return eval_in(k, deriv);
}

ASE_INLINE Eigen::MatrixXcd QhhSpline::eval_in(double k, bool deriv) const {
  const Eigen::Index n = k_.size();
  Eigen::Index i = Eigen::Index(std::upper_bound(k_.data(), k_.data() + n, k) - k_.data()) - 1;
  i = std::clamp<Eigen::Index>(i, 0, n - 2);
  const double h = k_(i + 1) - k_(i), a = (k_(i + 1) - k) / h, b = (k - k_(i)) / h;
  const Eigen::MatrixXcd &y0 = y_[size_t(i)], &y1 = y_[size_t(i + 1)];
  const Eigen::MatrixXcd &m0 = m_[size_t(i)], &m1 = m_[size_t(i + 1)];
  if (deriv)
    return (y1 - y0) / h - (3 * a * a - 1) * h / 6 * m0 + (3 * b * b - 1) * h / 6 * m1;
  return a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6);
}

namespace detail {

ASE_INLINE PkRoot pk_root(const Eigen::MatrixXd& Minv, const Eigen::MatrixXd& K, const Eigen::MatrixXd& B,
                          const QhhSpline& Q, double V, double rho, double b, std::complex<double> s0,
                          const PkOptions& o) {
  const Eigen::Index nh = K.rows();
  const double q = 0.5 * rho * V * V;
  PkRoot out;
  out.s = s0;
  double k = std::abs(s0.imag()) * b / V;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * nh, 2 * nh);
  A.topRightCorner(nh, nh).setIdentity();
  double k_prev = 0, g_prev = 0;
  bool have_prev = false;
  linalg::RealEigenSolver es;  // its workspace kept over the iterations
  for (int it = 0; it < o.max_iterations; ++it) {
    const Eigen::MatrixXcd Qk = Q.value(k);
    out.extrapolated = Q.extrapolated();
    const Eigen::MatrixXd QI_k =
        k > 1e-8 ? Eigen::MatrixXd(Qk.imag() / k) : Eigen::MatrixXd(Q.derivative(0.0).imag());
    A.bottomLeftCorner(nh, nh) = -Minv * (K + q * Qk.real());
    A.bottomRightCorner(nh, nh) = -Minv * (B + (q * b / V) * QI_k);
    es.compute(A, false);
    if (es.info() != Eigen::Success) return out;
    const Eigen::VectorXcd ev = es.eigenvalues();
    Eigen::Index jb = -1;
    double db = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < ev.size(); ++j) {
      if (ev(j).imag() < 0) continue;
      const double d = std::abs(ev(j) - out.s);
      if (d < db) {
        db = d;
        jb = j;
      }
    }
    if (jb < 0) return out;
    const std::complex<double> s = ev(jb);
    const double knew = std::abs(s.imag()) * b / V;
    const bool conv = std::abs(knew - k) <= o.k_tol * std::max(k, o.k_floor);
    out.s = s;
    out.k = knew;
    // the fixed point k <- k_new(k) can oscillate (strongly coupled low-frequency modes,
    // e.g. a rigid-body short period): after a few steps, secant steps on k_new(k) - k
    double k_next = knew;
    if (it >= 8) {
      const double g = knew - k;
      if (have_prev && g != g_prev) {
        const double ks = k - g * (k - k_prev) / (g - g_prev);
        k_next = std::isfinite(ks) && ks >= 0 ? ks : 0.5 * (k + knew);
      }
      k_prev = k;
      g_prev = g;
      have_prev = true;
    }
    k = k_next;
    if (conv) {
      out.converged = true;
      return out;
    }
  }
  return out;
}

/// Roots (Im >= 0) of the p-k system at (V, k).
ASE_INLINE std::vector<std::complex<double>> pk_roots_at(const Eigen::MatrixXd& Minv, const Eigen::MatrixXd& K,
                                                         const Eigen::MatrixXd& B, const QhhSpline& Q, double V,
                                                         double rho, double b, double k) {
  const Eigen::Index nh = K.rows();
  const double q = 0.5 * rho * V * V;
  const Eigen::MatrixXcd Qk = Q.value(k);
  const Eigen::MatrixXd QI_k =
      k > 1e-8 ? Eigen::MatrixXd(Qk.imag() / k) : Eigen::MatrixXd(Q.derivative(0.0).imag());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * nh, 2 * nh);
  A.topRightCorner(nh, nh).setIdentity();
  A.bottomLeftCorner(nh, nh) = -Minv * (K + q * Qk.real());
  A.bottomRightCorner(nh, nh) = -Minv * (B + (q * b / V) * QI_k);
  linalg::RealEigenSolver es;
  es.compute(A, false);
  std::vector<std::complex<double>> out;
  if (es.info() != Eigen::Success) return out;
  // a rigid-body zero root comes out with a round-off imaginary part of either sign
  const double snap = 1e-10 * std::max(es.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
  for (Eigen::Index j = 0; j < 2 * nh; ++j) {
    std::complex<double> e = es.eigenvalues()(j);
    if (std::abs(e.imag()) <= snap) e = std::complex<double>(e.real(), 0.0);
    if (e.imag() >= 0) out.push_back(e);
  }
  return out;
}

/// Give every mode its own root: a mode whose converged root another (earlier) mode
/// holds is restarted from the roots of the system at its k that no mode holds, the
/// nearest to its previous root first. Real roots come in pairs per non-oscillating
/// mode, so a real root is offered only while real-root pairs are left unclaimed.
/// With M (the Newton solver) a restart from a complex candidate is Newton, kept if it
/// converged to the root that candidate continues to (of the candidates the nearest to
/// the root); otherwise, from a real candidate, and without M, the reference iteration
/// from the candidate.
/// The candidates of mode j are shared[j] where not empty (the eigenvalues of the
/// eigen-solution that mode's doubtful root was solved from, at a k within
/// pk_group_k of its own) and, when none of them places the mode, the roots of the
/// system at its own k.
/// Counts the eigen-solutions and the reference iterations it took.
ASE_INLINE void pk_separate(const Eigen::MatrixXd* M, const Eigen::MatrixXd& Minv, const Eigen::MatrixXd& K,
                            const Eigen::MatrixXd& B, const QhhSpline& Q, double V, double rho, double b,
                            const std::vector<std::complex<double>>& prev, std::vector<PkRoot>& rs,
                            const std::vector<std::vector<std::complex<double>>>& shared, const PkOptions& o,
                            Eigen::Index& n_solutions, Eigen::Index& n_iterations) {
  const size_t n = rs.size();
  double scale = 0;
  for (const PkRoot& r : rs) scale = std::max(scale, std::abs(r.s));
  const double tol = 1e-7 * std::max(scale, 1e-300);
  auto same = [&](std::complex<double> a, std::complex<double> c) {
    return std::abs(a - c) <= std::max(tol, 1e-6 * std::abs(a));
  };
  for (size_t j = 1; j < n; ++j) {
    bool dup = false;
    for (size_t i = 0; i < j && !dup; ++i) dup = same(rs[i].s, rs[j].s);
    if (!dup) continue;
    // candidates: the group's shared eigenvalues first (computed at the group's middle k);
    // when none of them gives an unclaimed root, the eigenvalues at the mode's own k
    bool placed = false;
    const bool has_shared = j < shared.size() && !shared[j].empty();
    for (int pass = has_shared ? 0 : 1; pass < 2 && !placed; ++pass) {
      std::vector<std::complex<double>> cand;
      if (pass == 0) {
        cand = shared[j];
      } else {
        cand = pk_roots_at(Minv, K, B, Q, V, rho, b, rs[j].k);
        ++n_solutions;
      }
      size_t n_real = 0, held_real = 0;
      for (const auto& c : cand) n_real += c.imag() == 0.0 ? 1 : 0;
      for (size_t i = 0; i < n; ++i)
        if (i != j && rs[i].s.imag() == 0.0) ++held_real;
      std::sort(cand.begin(), cand.end(), [&](auto a, auto c) {
        return std::abs(a - prev[j]) < std::abs(c - prev[j]);
      });
      // the candidate nearest to s
      const auto nearest = [&](std::complex<double> s) {
        std::complex<double> best = s;
        double d = std::numeric_limits<double>::infinity();
        for (const auto& c : cand)
          if (std::abs(c - s) < d) {
            d = std::abs(c - s);
            best = c;
          }
        return best;
      };
      for (const auto& c : cand) {
        bool held = false;
        for (size_t i = 0; i < n && !held; ++i) held = i != j && same(rs[i].s, c);
        if (held) continue;
        if (c.imag() == 0.0 && 2 * (held_real + 1) > n_real) continue;  // its pair is taken
        PkRoot r;
        // a real candidate: the reference iteration settles at once (k = 0 stays 0: one
        // eigen-solution) and gives the eigenvalue itself, where Newton's root of a root
        // near zero would differ from it by round-off
        if (M && c.imag() != 0.0) {
          Eigen::VectorXcd z;
          r = pk_newton(*M, K, B, Q, V, rho, b, c, z, o);
          if (r.converged && nearest(r.s) != c) r.converged = false;
        }
        if (!r.converged) {
          r = pk_root(Minv, K, B, Q, V, rho, b, c, o);
          ++n_iterations;
        }
        bool clash = false;
        for (size_t i = 0; i < n && !clash; ++i) clash = i != j && same(rs[i].s, r.s);
        if (clash) continue;
        rs[j] = r;
        placed = true;
        break;
      }
    }
    if (!placed) {
      rs[j].converged = false;
      rs[j].duplicate = true;
    }
  }
}


/// Largest ratio of two successive Newton steps at which pk_newton() keeps its LU (chord steps).
constexpr double pk_chord_rate = 0.1;

ASE_INLINE PkRoot pk_newton(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K, const Eigen::MatrixXd& B,
                            const QhhSpline& Q, double V, double rho, double b, std::complex<double> s0,
                            Eigen::VectorXcd& xi, const PkOptions& o) {
  using cd = std::complex<double>;
  const Eigen::Index nh = K.rows();
  const double q = 0.5 * rho * V * V, kb = b / V, c1 = q * b / V;
  PkRoot out;
  out.s = s0;
  out.k = std::abs(s0.imag()) * kb;
  if (xi.size() != nh || !xi.allFinite() || xi.norm() == 0.0) xi = Eigen::VectorXcd::Ones(nh);
  const double floor_s = o.k_floor / kb;
  cd s = s0;
  if (s0.imag() == 0.0) {
    // real root: constant coefficients (k = 0)
    const Eigen::MatrixXcd Q0 = Q.value(0.0);
    const Eigen::MatrixXd K0 = K + q * Q0.real();
    const Eigen::MatrixXd D0 = B + c1 * Eigen::MatrixXd(Q.derivative(0.0).imag());
    Eigen::VectorXd z = xi.real();
    if (z.norm() == 0.0) z = xi.imag();
    Eigen::VectorXd c;
    double x = s0.real(), prev_step = 0;
    for (int it = 0; it < o.newton_iterations; ++it) {
      const Eigen::MatrixXd F = M * (x * x) + D0 * x + K0;
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(F);
      if (lu.matrixLU().diagonal().cwiseAbs().minCoeff() == 0.0) {
        // F(x) exactly singular (e.g. the free rigid-body root s = 0 of a table whose
        // Q(0) has a zero column): x is a root
        out.s = cd(x, 0.0);
        out.k = 0.0;
        out.converged = true;
        return out;
      }
      if (it == 0) {
        z = lu.solve(z);
        const double nz = z.norm();
        if (!std::isfinite(nz) || nz == 0.0) return out;
        z /= nz;
        c = z;
      }
      const Eigen::VectorXd u = lu.solve(Eigen::VectorXd((2.0 * x) * (M * z) + D0 * z));
      const double cu = c.dot(u);
      if (!std::isfinite(cu) || cu == 0.0) return out;
      const double dx = -1.0 / cu;
      z = -dx * u;
      x += dx;
      if (!std::isfinite(x)) return out;
      const double tol = o.newton_tol * std::max(std::abs(x), floor_s), st = std::abs(dx);
      // quadratic convergence: the error after this step is about st^3 / st_prev^2
      const bool quad = it > 0 && st < 1e-3 * prev_step && st * st * st <= 0.1 * tol * prev_step * prev_step;
      prev_step = st;
      if (st <= tol || quad) {
        out.s = cd(x, 0.0);
        out.k = 0.0;
        out.converged = true;
        xi = z.cast<cd>();
        return out;
      }
    }
    out.s = cd(x, 0.0);
    return out;
  }
  Eigen::VectorXcd z = xi, c;
  // The LU of F is kept while the steps contract fast: a chord step (the LU of an earlier
  // iterate) costs O(n_h^2). It is computed at the current s at the first step, after a
  // conjugation, and when the last step shrank by less than the factor pk_chord_rate; the
  // second step is a chord step on the first step's LU (a full second step was measured
  // to jump to a neighbouring mode's root on a dense 48-mode spectrum).
  linalg::ComplexLU lu;  // LAPACK zgetrf when built with it: a fifth of Eigen's time at n_h = 100-150
  // the iteration's matrices and products, allocated once
  Eigen::MatrixXcd Qk(nh, nh), dQ(nh, nh), F(nh, nh);
  Eigen::MatrixXd D(nh, nh);
  Eigen::VectorXcd Mz(nh), Dz(nh), Gz(nh), dQiz(nh), dQrz(nh);
  bool have_lu = false, prev_fresh = false;
  double prev_step = 0, rate = 0;
  for (int it = 0; it < o.newton_iterations; ++it) {
    if (s.imag() < 0) {  // F(conj s) = conj F(s): keep Im s > 0
      s = std::conj(s);
      z = z.conjugate();
      if (it > 0) c = c.conjugate();
      have_lu = false;
    }
    const double k = s.imag() * kb;
    if (!(k > o.k_floor)) {
      out.s = s;
      out.k = k;
      return out;  // reached the real axis: doubtful
    }
    Qk = Q.value(k);
    dQ = Q.derivative(k);
    // D = B + c1 Q^I/k (aerodynamic damping); F = M s^2 + D s + K + q Q^R, assembled by parts
    D = B + (c1 / k) * Qk.imag();
    const cd s2 = s * s;
    F.real() = M * s2.real() + D * s.real() + K + q * Qk.real();
    F.imag() = M * s2.imag() + D * s.imag();
    const bool fresh = !have_lu || rate > pk_chord_rate;
    if (fresh) {
      lu.compute(F);
      have_lu = true;
    }
    if (it == 0) {
      z = lu.solve(z);
      const double nz = z.norm();
      if (!std::isfinite(nz) || nz == 0.0) return out;
      z /= nz;
      c = z;
    }
    // a = dF/ds z = (2 s M + D) z; w = dF/dy z (y = Im s, k = y b/V) = i a + kb (c1 s
    // d(Q^I/k)/dk + q dQ^R/dk) z, with d(Q^I/k)/dk = (dQ^I/dk - Q^I/k) / k: real matrices
    // times complex vectors, no complex copy of a real matrix
    Mz.noalias() = M * z;
    Dz.noalias() = D * z;
    const Eigen::VectorXcd a = (2.0 * s) * Mz + Dz;
    Gz.noalias() = Qk.imag() * z;
    dQiz.noalias() = dQ.imag() * z;
    dQrz.noalias() = dQ.real() * z;
    const Eigen::VectorXcd w = cd(0.0, 1.0) * a + kb * ((c1 / k) * s * (dQiz - Gz / k) + q * dQrz);
    const Eigen::VectorXcd u = lu.solve(a), v = lu.solve(w);
    const cd al = c.dot(u), be = c.dot(v);  // c^H u, c^H v
    const double det = al.real() * be.imag() - be.real() * al.imag();
    if (!std::isfinite(det) || det == 0.0) return out;
    double dx, dy;
    if (fresh) {
      // the step (dx, dy) solves c^H (dx u + dy v) = -1; xi <- -(dx u + dy v)
      dx = -be.imag() / det;
      dy = al.imag() / det;
      z = -(dx * u + dy * v);
    } else {
      // chord: with F0 the kept matrix, F0 dz = -F(s) z - dx a - dy w and c^H (z + dz) = 1
      const Eigen::VectorXcd r = lu.solve(Eigen::VectorXcd(F * z));
      const cd g = c.dot(z) - 1.0 - c.dot(r);
      dx = (g.real() * be.imag() - be.real() * g.imag()) / det;
      dy = (al.real() * g.imag() - g.real() * al.imag()) / det;
      z -= r + dx * u + dy * v;
    }
    s += cd(dx, dy);
    if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) return out;
    out.s = s;
    const double tol = o.newton_tol * std::max(std::abs(s), floor_s), st = std::hypot(dx, dy);
    rate = it > 0 ? st / prev_step : 0.0;  // 0 after the first step: the second is a chord step
    // the error left after this step: about st^3 / st_prev^2 after two Newton steps
    // (quadratic convergence), st rate / (1 - rate) after a chord step (linear)
    const bool quad = it > 0 && (fresh && prev_fresh
                                     ? st < 1e-3 * prev_step && st * st * st <= 0.1 * tol * prev_step * prev_step
                                     : rate < 0.5 && st * rate <= 0.1 * tol * (1 - rate));
    prev_step = st;
    prev_fresh = fresh;
    if (st <= tol || quad) {
      if (s.imag() < 0) {
        s = std::conj(s);
        z = z.conjugate();
      }
      out.s = s;
      out.k = s.imag() * kb;
      out.converged = out.k > o.k_floor;
      xi = z;
      return out;
    }
  }
  out.k = std::abs(s.imag()) * kb;
  return out;
}

/// A root's k beyond the table: above its last k, or below its first by more than its
/// first step and more than 1 % of its range (a table from k = 0.001 to 10 still covers
/// a real root, k = 0; one from k = 0.2 to 2 does not).
ASE_INLINE bool pk_beyond_table(const AeroTable& t, double k) {
  const Eigen::Index n = t.k.size();
  if (k > t.k(n - 1) * (1 + 1e-12)) return true;
  const double step = n >= 2 ? t.k(1) - t.k(0) : 0.0;
  return k < t.k(0) - std::max(step, 0.01 * (t.k(n - 1) - t.k(0)));
}

/// Predicted root of a mode at V from its last (up to 3) converged points of the same
/// kind (all real or all complex): Lagrange polynomial in V; the last root otherwise.
ASE_INLINE std::complex<double> pk_predict(const std::vector<double>& Vh,
                                       const std::vector<std::complex<double>>& sh, double V) {
  const size_t n = sh.size();
  if (n == 0) return {0.0, 0.0};
  std::complex<double> p(0.0, 0.0);
  for (size_t i = 0; i < n; ++i) {
    double l = 1;
    for (size_t m = 0; m < n; ++m)
      if (m != i) l *= (V - Vh[m]) / (Vh[i] - Vh[m]);
    p += l * sh[i];
  }
  if (sh.back().imag() == 0.0) p = std::complex<double>(p.real(), 0.0);
  if (!std::isfinite(p.real()) || !std::isfinite(p.imag())) return sh.back();
  return p;
}

/// Appends the converged root s at velocity V to a predictor history (pk_predict), which
/// keeps the last three.
ASE_INLINE void pk_remember(std::vector<double>& Vh, std::vector<std::complex<double>>& sh, double V,
                            std::complex<double> s) {
  Vh.push_back(V);
  sh.push_back(s);
  if (sh.size() > 3) {
    Vh.erase(Vh.begin());
    sh.erase(sh.begin());
  }
}

/// The second real roots of the modes at sweep point kpt (PkSweep::second_roots), after
/// the modes' roots rs are final. For each mode that started as an oscillating pair
/// (start[j] complex) and whose root is real and converged: a prediction, from the second
/// root's own history (real, consecutive; h2V, h2s) or, at the split of the pair, the
/// reflection 2 m - s of the mode's root s about the pair's mean m = Re of the mode's
/// complex root at the previous point (the sum of the pair's roots is smooth through the
/// coalescence, where the two real roots leave the double root in opposite directions);
/// from it Newton on the real F(p) (k = 0, one real LU per step; with M, the Newton
/// solver). A Newton root stands when it converged within half the distance of the
/// prediction to the mode's root and to every other mode's root, and no mode and no
/// earlier second root holds it. Otherwise (no prediction, Newton doubtful, or the eigen
/// solver) the real eigenvalues of the 2 n_h system at k = 0, one eigen-solution per point
/// shared by those modes, give the unclaimed real root nearest the prediction (nearest the
/// mode's root without one), polished by Newton. A mode whose root is complex again (the
/// pair rejoined), or for which no real root is unclaimed, has none (NaN).
ASE_INLINE void pk_second_roots(const Eigen::MatrixXd* M, const Eigen::MatrixXd& Minv, const Eigen::MatrixXd& K,
                                const Eigen::MatrixXd& B, const std::vector<QhhSpline>& Qw,
                                const FlightCondition& fc, double b, Eigen::Index kpt,
                                const std::vector<std::complex<double>>& start, const std::vector<PkRoot>& rs,
                                PkSweep& out, std::vector<std::vector<double>>& hV,
                                std::vector<std::vector<std::complex<double>>>& hs,
                                std::vector<Eigen::VectorXcd>& xi, const PkOptions& o) {
  using cd = std::complex<double>;
  const size_t nh = rs.size();
  const double V = fc.velocity, floor_s = o.k_floor * V / b;
  const auto same = [&](double a, cd c) { return std::abs(cd(a, 0.0) - c) <= 1e-6 * std::max(std::abs(c), floor_s); };
  std::vector<size_t> modes;
  std::vector<double> pred;
  std::vector<char> has_pred;
  for (size_t j = 0; j < nh; ++j) {
    const PkRoot& r = rs[j];
    if (start[j].imag() == 0.0 || !r.converged || r.s.imag() != 0.0) {
      hV[j].clear();
      hs[j].clear();
      continue;
    }
    modes.push_back(j);
    if (!hs[j].empty()) {
      pred.push_back(pk_predict(hV[j], hs[j], V).real());
      has_pred.push_back(1);
    } else if (kpt > 0 && out.roots(Eigen::Index(j), kpt - 1).imag() != 0.0) {
      pred.push_back(2 * out.roots(Eigen::Index(j), kpt - 1).real() - r.s.real());
      has_pred.push_back(1);
    } else {
      pred.push_back(r.s.real());
      has_pred.push_back(0);
    }
  }
  if (modes.empty()) return;
  const size_t n = modes.size();
  std::vector<PkRoot> nr(n);
  if (M)
    parallel_for(Eigen::Index(n), std::max(1, o.threads), [&](Eigen::Index m, int w) {
      if (!has_pred[size_t(m)]) return;
      const size_t j = modes[size_t(m)];
      Eigen::VectorXcd z = xi[j].size() == K.rows() ? xi[j] : Eigen::VectorXcd::Ones(K.rows());
      nr[size_t(m)] = pk_newton(*M, K, B, Qw[size_t(w)], V, fc.density, b, cd(pred[size_t(m)], 0.0), z, o);
      if (nr[size_t(m)].converged) xi[j] = z;
    });
  // claimed: every mode's root, and the second roots accepted so far
  const auto claimed = [&](double x, const std::vector<double>& taken) {
    for (const PkRoot& r : rs)
      if (same(x, r.s)) return true;
    for (double t : taken)
      if (same(x, cd(t, 0.0))) return true;
    return false;
  };
  std::vector<double> taken;
  std::vector<char> ok(n, 0);
  for (size_t m = 0; m < n; ++m) {
    const PkRoot& r = nr[m];
    if (!r.converged || r.s.imag() != 0.0) continue;
    double reach = std::numeric_limits<double>::infinity();
    for (const PkRoot& q : rs) reach = std::min(reach, std::abs(q.s - cd(pred[m], 0.0)));
    if (std::abs(r.s.real() - pred[m]) > 0.5 * reach || claimed(r.s.real(), taken)) continue;
    ok[m] = 1;
    taken.push_back(r.s.real());
    ++out.second_newton;
  }
  // the rest from the real eigenvalues at k = 0
  std::vector<double> ev;
  bool have_ev = false;
  for (size_t m = 0; m < n; ++m) {
    if (ok[m]) continue;
    if (!have_ev) {
      for (const cd& e : pk_roots_at(Minv, K, B, Qw[0], V, fc.density, b, 0.0))
        if (e.imag() == 0.0) ev.push_back(e.real());
      have_ev = true;
      ++out.second_solutions;
    }
    const double aim = has_pred[m] ? pred[m] : rs[modes[m]].s.real();
    double best = std::numeric_limits<double>::quiet_NaN();
    for (double e : ev)
      if (!claimed(e, taken) && (std::isnan(best) || std::abs(e - aim) < std::abs(best - aim))) best = e;
    if (std::isnan(best)) continue;
    // polished by Newton where it stays on that eigenvalue
    if (M) {
      Eigen::VectorXcd z = Eigen::VectorXcd::Ones(K.rows());
      const PkRoot p = pk_newton(*M, K, B, Qw[0], V, fc.density, b, cd(best, 0.0), z, o);
      if (p.converged && p.s.imag() == 0.0 && same(p.s.real(), cd(best, 0.0))) {
        best = p.s.real();
        xi[modes[m]] = z;
      }
    }
    nr[m].s = cd(best, 0.0);
    ok[m] = 1;
    taken.push_back(best);
  }
  for (size_t m = 0; m < n; ++m) {
    const size_t j = modes[m];
    if (!ok[m]) {
      hV[j].clear();
      hs[j].clear();
      continue;
    }
    out.second_roots(Eigen::Index(j), kpt) = nr[m].s.real();
    pk_remember(hV[j], hs[j], V, nr[m].s);
  }
}

/// Relative width in k of a group of doubtful roots that share one eigen-solution: wide,
/// since its eigenvalues are only Newton starts, each checked against the root it leads to.
constexpr double pk_group_k = 0.3;

ASE_INLINE PkSweep pk_sweep_hh(const Eigen::MatrixXd& M, const Eigen::MatrixXd& B, const Eigen::MatrixXd& K,
                               const AeroTable& table, const SweepCase& sweep, const PkOptions& options) {
  using cd = std::complex<double>;
  const char* where = "ase::flutter::pk_sweep";
  ASE_THROW_UNLESS(options.threads >= 1,
                   where << ": argument 'options.threads' must be >= 1; found " << options.threads);
  ASE_THROW_UNLESS(options.solver == PkSolver::newton || options.solver == PkSolver::eigen,
                   where << ": argument 'options.solver' must be PkSolver::newton or PkSolver::eigen; found "
                         << int(options.solver));
  ASE_THROW_UNLESS(options.newton_iterations >= 1 && options.max_iterations >= 1,
                   where << ": arguments 'options.newton_iterations' and 'options.max_iterations' must be "
                            ">= 1; found "
                         << options.newton_iterations << " and " << options.max_iterations);
  ASE_THROW_UNLESS(options.k_floor > 0 && options.newton_tol > 0,
                   where << ": arguments 'options.k_floor' and 'options.newton_tol' must be > 0; found "
                         << options.k_floor << " and " << options.newton_tol);
  const Eigen::Index nh = K.rows();
  ASE_THROW_UNLESS(table.nh == nh, where << ": argument 'table' must have nh = " << nh
                                         << " (the structure's modes); found nh = " << table.nh);
  validate::shape(where, "structure.Mhh", M, nh, nh);
  validate::shape(where, "structure.Bhh", B, nh, nh);
  validate::finite(where, "structure.Khh", K);
  validate::finite(where, "structure.Mhh", M);
  validate::finite(where, "structure.Bhh", B);
  ASE_THROW_UNLESS(std::abs(sweep.semichord - table.semichord) <= 1e-12 * table.semichord,
                   where << ": argument 'sweep.semichord' must equal the table's semichord "
                         << table.semichord << " (k = ω b / V); found " << sweep.semichord);
  // one spline per worker: evaluation records extrapolated() in the spline
  const int nt = std::max(1, options.threads);
  const std::vector<QhhSpline> Qw(size_t(nt), QhhSpline{table});
  Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  ASE_THROW_UNLESS(lu.isInvertible(), where << ": argument 'structure.Mhh' must be invertible; "
                                               "found rank "
                                            << lu.rank() << " of " << nh);
  const Eigen::MatrixXd Minv = lu.inverse();
  const double b = table.semichord;
  const double k_max = table.k(table.k.size() - 1);
  const Eigen::VectorXd V = sweep_velocities(sweep.velocities, sweep.n_dev);
  const Eigen::Index np = V.size();
  const bool newton = options.solver == PkSolver::newton;
  PkSweep out;
  out.roots.resize(nh, np);
  out.k.resize(nh, np);
  out.damping.resize(nh, np);
  out.converged.resize(nh, np);
  out.extrapolated.resize(nh, np);
  out.second_roots.setConstant(nh, np, std::numeric_limits<double>::quiet_NaN());
  // in-vacuo starting roots, one per mode, by increasing frequency
  Eigen::MatrixXd A0 = Eigen::MatrixXd::Zero(2 * nh, 2 * nh);
  A0.topRightCorner(nh, nh).setIdentity();
  A0.bottomLeftCorner(nh, nh) = -Minv * K;
  A0.bottomRightCorner(nh, nh) = -Minv * B;
  linalg::RealEigenSolver es0;
  es0.compute(A0, false);
  std::vector<cd> start, real_roots;
  for (Eigen::Index j = 0; j < 2 * nh; ++j) {
    const cd e = es0.eigenvalues()(j);
    if (e.imag() > 0) start.push_back(e);
    else if (e.imag() == 0) real_roots.push_back(e);
  }
  // a mode without oscillation (rigid body: a double zero; overdamped) has two real
  // roots: one start per pair, the one nearer zero
  std::sort(real_roots.begin(), real_roots.end(), [](auto a, auto c) { return std::abs(a) < std::abs(c); });
  for (size_t j = 0; j < real_roots.size(); j += 2) start.push_back(real_roots[j]);
  std::sort(start.begin(), start.end(), [](auto a, auto c) { return a.imag() < c.imag(); });
  start.resize(size_t(nh), cd(0.0, 0.0));
  std::vector<cd> cur(start.begin(), start.end());
  std::vector<Eigen::VectorXcd> xi(static_cast<size_t>(nh));       // Newton: each mode's last vector
  std::vector<std::vector<double>> hV(static_cast<size_t>(nh));     // predictor history per mode
  std::vector<std::vector<cd>> hs(static_cast<size_t>(nh));
  std::vector<char> doubtful(size_t(nh), 0);
  std::vector<std::vector<double>> h2V(static_cast<size_t>(nh));   // second real roots: history
  std::vector<std::vector<cd>> h2s(static_cast<size_t>(nh));
  std::vector<Eigen::VectorXcd> xi2(static_cast<size_t>(nh));      // and their last vectors
  for (Eigen::Index kpt = 0; kpt < np; ++kpt) {
    const FlightCondition fc = sweep.condition(V(kpt));
    fc.validate(where);
    out.conditions.push_back(fc);
    std::vector<detail::PkRoot> rs(static_cast<size_t>(nh));
    std::vector<cd> pred(static_cast<size_t>(nh));
    for (size_t j = 0; j < size_t(nh); ++j)
      pred[j] = kpt == 0 ? start[j] : detail::pk_predict(hV[j], hs[j], fc.velocity);
    const double floor_s = options.k_floor * fc.velocity / b;
    // doubtful roots (serial, deterministic): no convergence, a jump from its base point
    // (prediction or previous root) by more than half the distance of the base to another
    // mode's prediction or to its own conjugate, another mode's new root nearer to its
    // previous root (mode switching) unless the prediction was within 0.1 % of the root's
    // motion, or a root another mode holds
    // 0 if the root stands, else the reason (PkDoubtReason)
    const auto doubt = [&](size_t j, cd base) -> int {
      const detail::PkRoot& r = rs[j];
      if (!r.converged) return 1;
      double reach = base.imag() != 0.0 ? 2 * std::abs(base.imag()) : std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < size_t(nh); ++i)
        if (i != j) reach = std::min(reach, std::abs(pred[i] - base));
      if (std::abs(r.s - base) > 0.5 * reach) return 2;
      // mode switching, unless the prediction caught the root's motion to 0.1 %
      const double own = std::abs(r.s - cur[j]);
      if (std::abs(r.s - pred[j]) > 1e-3 * own)
        for (size_t i = 0; i < size_t(nh); ++i)
          if (i != j && std::abs(rs[i].s - cur[j]) < own) return 3;
      for (size_t i = 0; i < size_t(nh); ++i)
        if (i != j && rs[i].converged && std::abs(rs[i].s - r.s) <= 1e-6 * std::max(std::abs(r.s), floor_s))
          return 4;
      return 0;
    };
    const auto is_doubtful = [&](size_t j, cd base, PkDoubtCounts& why) {
      const int d = doubt(j, base);
      if (d == 1) ++why.not_converged;
      if (d == 2) ++why.moved_far;
      if (d == 3) ++why.switching;
      if (d == 4) ++why.claimed_twice;
      return d != 0;
    };
    std::fill(doubtful.begin(), doubtful.end(), char(1));
    // per mode: the eigenvalues of the shared eigen-solution its root stands on (else empty)
    std::vector<std::vector<cd>> shared(static_cast<size_t>(nh));
    Eigen::Index n_newton = 0;
    if (newton) {
      // Newton from the prediction; at the first velocity from the in-vacuo root, except
      // real starts (rigid-body pairs: the eigen iteration and the separation below)
      const std::vector<Eigen::VectorXcd> xi0 = xi;
      parallel_for(nh, nt, [&](Eigen::Index j, int w) {
        if (kpt == 0 && start[size_t(j)].imag() == 0.0) return;
        rs[size_t(j)] = detail::pk_newton(M, K, B, Qw[size_t(w)], fc.velocity, fc.density, b,
                                          pred[size_t(j)], xi[size_t(j)], options);
      });
      // (the first velocity's real starts are not solved by Newton: not counted)
      PkDoubtCounts at_start;
      for (size_t j = 0; j < size_t(nh); ++j)
        doubtful[j] = is_doubtful(j, pred[j], kpt > 0 ? out.doubt_prediction : at_start) ? 1 : 0;
      // a second Newton from the previous root (where the reference iteration starts)
      std::vector<Eigen::Index> again;
      for (size_t j = 0; j < size_t(nh); ++j)
        if (doubtful[j] && kpt > 0) again.push_back(Eigen::Index(j));
      parallel_for(Eigen::Index(again.size()), nt, [&](Eigen::Index m, int w) {
        const size_t j = size_t(again[size_t(m)]);
        xi[j] = xi0[j];
        rs[j] = detail::pk_newton(M, K, B, Qw[size_t(w)], fc.velocity, fc.density, b, cur[j], xi[j], options);
      });
      for (Eigen::Index j : again) doubtful[size_t(j)] = is_doubtful(size_t(j), cur[size_t(j)], out.doubt_previous) ? 1 : 0;
      for (size_t j = 0; j < size_t(nh); ++j) n_newton += doubtful[j] ? 0 : 1;
      // Still doubtful: Newton from the eigenvalue nearest the previous root of the 2 n_h
      // system at the previous root's k (the first iterate of the reference iteration).
      // One eigen-solution per group of nearly equal k, shared by the group's modes.
      std::vector<Eigen::Index> dj;
      for (Eigen::Index j : again)
        if (doubtful[size_t(j)]) dj.push_back(j);
      out.doubtful_roots += Eigen::Index(dj.size());
      const auto k_of = [&](Eigen::Index j) { return std::abs(cur[size_t(j)].imag()) * b / fc.velocity; };
      std::stable_sort(dj.begin(), dj.end(), [&](Eigen::Index i, Eigen::Index j) { return k_of(i) < k_of(j); });
      std::vector<Eigen::Index> first;  // index into dj of each group's first mode
      for (size_t m = 0; m < dj.size(); ++m)
        if (first.empty() || k_of(dj[m]) > k_of(dj[size_t(first.back())]) * (1 + detail::pk_group_k) + options.k_floor)
          first.push_back(Eigen::Index(m));
      first.push_back(Eigen::Index(dj.size()));
      const Eigen::Index ng = Eigen::Index(first.size()) - 1;
      std::vector<std::vector<cd>> ev(static_cast<size_t>(ng));
      parallel_for(ng, nt, [&](Eigen::Index g, int w) {
        const double k_lo = k_of(dj[size_t(first[size_t(g)])]), k_hi = k_of(dj[size_t(first[size_t(g + 1)] - 1)]);
        ev[size_t(g)] = detail::pk_roots_at(Minv, K, B, Qw[size_t(w)], fc.velocity, fc.density, b, 0.5 * (k_lo + k_hi));
      });
      out.eigen_solutions += ng;
      // the eigenvalue of group g nearest to s
      const auto nearest = [&](Eigen::Index g, cd s) {
        cd best = s;
        double d = std::numeric_limits<double>::infinity();
        for (const cd& e : ev[size_t(g)])
          if (std::abs(e - s) < d) {
            d = std::abs(e - s);
            best = e;
          }
        return best;
      };
      std::vector<cd> base(static_cast<size_t>(nh));
      std::vector<Eigen::Index> group(static_cast<size_t>(nh), -1);
      for (Eigen::Index g = 0; g < ng; ++g)
        for (Eigen::Index m = first[size_t(g)]; m < first[size_t(g + 1)]; ++m) {
          const size_t j = size_t(dj[size_t(m)]);
          group[j] = g;
          base[j] = nearest(g, cur[j]);
        }
      parallel_for(Eigen::Index(dj.size()), nt, [&](Eigen::Index m, int w) {
        const size_t j = size_t(dj[size_t(m)]);
        xi[j] = xi0[j];
        rs[j] = detail::pk_newton(M, K, B, Qw[size_t(w)], fc.velocity, fc.density, b, base[j], xi[j], options);
      });
      // The eigen-solution settles what made the root doubtful (a near-coalescence, modes
      // crossing in frequency): the root stands if Newton converged to the root its start
      // continues to (of the group's eigenvalues the start is the nearest to the root). If
      // another mode holds that root, it stands too: two modes crossing in frequency, where
      // the reference iteration from the previous root converges to the same root, and the
      // separation below gives the later mode another root.
      for (Eigen::Index j : dj) {
        const detail::PkRoot& r = rs[size_t(j)];
        const bool own = r.converged && nearest(group[size_t(j)], r.s) == base[size_t(j)];
        if (!r.converged) ++out.doubt_shared.not_converged;
        else if (!own) ++out.doubt_shared.moved_far;
        for (size_t i = 0; i < size_t(nh) && own; ++i)
          if (i != size_t(j) && rs[i].converged &&
              std::abs(rs[i].s - r.s) <= 1e-6 * std::max(std::abs(r.s), floor_s)) {
            ++out.doubt_shared.claimed_twice;
            break;
          }
        doubtful[size_t(j)] = own ? 0 : 1;
        if (own) shared[size_t(j)] = ev[size_t(group[size_t(j)])];
      }
      for (Eigen::Index j : dj) n_newton += doubtful[size_t(j)] ? 0 : 1;
    }
    std::vector<Eigen::Index> redo;
    for (size_t j = 0; j < size_t(nh); ++j)
      if (doubtful[j]) redo.push_back(Eigen::Index(j));
    parallel_for(Eigen::Index(redo.size()), nt, [&](Eigen::Index m, int w) {
      const size_t j = size_t(redo[size_t(m)]);
      const detail::PkRoot nr = rs[j];
      rs[j] = detail::pk_root(Minv, K, B, Qw[size_t(w)], fc.velocity, fc.density, b, cur[j], options);
      // the reference iteration does not settle (e.g. a heavily damped root whose fixed
      // point oscillates) where Newton converged: Newton's root stands
      if (!rs[j].converged && nr.converged) rs[j] = nr;
    });
    out.eigen_roots += Eigen::Index(redo.size());
    out.newton_roots += n_newton;
    // Two modes on one root (rigid-body modes start together at s = 0): the later mode
    // is restarted from the unclaimed roots of the system at its k, nearest first.
    detail::pk_separate(newton ? &M : nullptr, Minv, K, B, Qw[0], fc.velocity, fc.density, b, cur, rs, shared, options,
                        out.separate_solutions, out.separate_iterations);
    for (Eigen::Index j = 0; j < nh; ++j) {
      const detail::PkRoot& r = rs[size_t(j)];
      const bool beyond = detail::pk_beyond_table(table, r.k);
      if (!r.converged && !beyond && out.status == Status::ok) {
        std::ostringstream os;
        os << where << ": p-k iteration of mode " << j << " (in-vacuo root " << start[size_t(j)]
           << ") did not converge at V = " << fc.velocity << ": "
           << (r.duplicate ? "it shares its root with another mode (no unclaimed root left)"
                           : "the reduced frequency still changes after max_iterations")
           << "; last root s = " << r.s << ", k = " << r.k;
        out.status = Status::not_converged;
        out.message = os.str();
      }
      if (!r.converged && beyond) {
        std::ostringstream os;
        os << "mode " << j << ": the p-k iteration did not converge at V = " << fc.velocity << " where k = "
           << r.k << " lies beyond the table (k from " << table.k(0) << " to " << k_max
           << "); last root s = " << r.s;
        out.warnings.push_back(os.str());
      }
      // history for the predictor: converged roots of one kind, consecutive
      auto& Vh = hV[size_t(j)];
      auto& sh = hs[size_t(j)];
      if (!r.converged || (!sh.empty() && (sh.back().imag() == 0.0) != (r.s.imag() == 0.0))) {
        Vh.clear();
        sh.clear();
      }
      if (r.converged) detail::pk_remember(Vh, sh, fc.velocity, r.s);
      cur[size_t(j)] = r.s;
      out.roots(j, kpt) = r.s;
      out.k(j, kpt) = r.k;
      out.damping(j, kpt) = damping(r.s);
      out.converged(j, kpt) = r.converged;
      out.extrapolated(j, kpt) = beyond;
    }
    detail::pk_second_roots(newton ? &M : nullptr, Minv, K, B, Qw, fc, b, kpt, start, rs, out, h2V, h2s, xi2, options);
    if (options.on_progress) options.on_progress(long(kpt + 1), long(np));
  }
  // one warning per mode with extrapolated roots: the k and velocity range
  for (Eigen::Index j = 0; j < nh; ++j) {
    Eigen::Index n_ex = 0, first = -1, last_ex = -1;
    double kmx = 0;
    for (Eigen::Index kpt = 0; kpt < np; ++kpt)
      if (out.extrapolated(j, kpt)) {
        ++n_ex;
        if (first < 0) first = kpt;
        last_ex = kpt;
        kmx = std::max(kmx, out.k(j, kpt));
      }
    if (n_ex == 0) continue;
    std::ostringstream os;
    os << "mode " << j << ": k up to " << kmx << " beyond the table (k from " << table.k(0) << " to " << k_max
       << ") at " << n_ex << " of " << np << " velocities, from V = " << V(first) << " to V = " << V(last_ex)
       << ": Q(ik) extrapolated (linear run-out of the spline)";
    out.warnings.push_back(os.str());
  }
  // crossings: sign changes of Re s along each mode (core/bracketing.hpp); a root is
  // neutral while |Re s| <= damping_tol |Im s| (a real root only at Re s = 0)
  const auto is_real = [&](cd s, double vel) { return std::abs(s.imag()) * b / vel <= options.k_floor; };
  // A real root through zero is s = 0, k = 0: F(0) = K + q Q^R(0) singular, i.e. q a
  // real positive eigenvalue of K ξ = -q Q^R(0) ξ (the divergence pressures, computed
  // once, only if some crossing has a real end root)
  std::vector<double> q_div;
  bool have_q_div = false;
  const auto divergence_pressures = [&]() -> const std::vector<double>& {
    if (have_q_div) return q_div;
    have_q_div = true;
    const Eigen::MatrixXd QR0 = Qw[0].value(0.0).real();
    Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ge(K, Eigen::MatrixXd(-QR0), false);
    if (ge.info() != Eigen::Success) return q_div;
    for (Eigen::Index i = 0; i < nh; ++i) {
      const cd a = ge.alphas()(i);
      const double be = ge.betas()(i);
      if (be == 0.0 || std::abs(a.imag()) > 1e-10 * std::abs(a)) continue;
      const double qq = a.real() / be;
      if (std::isfinite(qq) && qq > 0) q_div.push_back(qq);
    }
    std::sort(q_div.begin(), q_div.end());
    return q_div;
  };
  // the divergence pressure inside [q(V_lo), q(V_hi)] nearest to q at V_mid, or -1
  const auto q_in = [&](double v_lo, double v_hi, double v_mid) {
    const auto qof = [&](double v) { const FlightCondition f = sweep.condition(v); return 0.5 * f.density * v * v; };
    const double q_lo = std::min(qof(v_lo), qof(v_hi)), q_hi = std::max(qof(v_lo), qof(v_hi)), qm = qof(v_mid);
    double best = -1;
    for (double qq : divergence_pressures())
      if (qq >= q_lo * (1 - 1e-12) && qq <= q_hi * (1 + 1e-12) &&
          (best < 0 || std::abs(qq - qm) < std::abs(best - qm)))
        best = qq;
    return best;
  };
  std::vector<Eigen::Index> last;  // per crossing: its last point before the sign change
  for (Eigen::Index j = 0; j < nh; ++j) {
    const SignScan scan = sign_changes(np, [&](Eigen::Index kpt) {
      const cd s = out.roots(j, kpt);
      const bool real = s.imag() == 0.0;
      // a real root within round-off of zero (a free rigid-body root) is neutral
      const double zero = 1e-12 * V(kpt) / b;
      if (real ? std::abs(s.real()) > zero : std::abs(s.real()) > options.damping_tol * std::abs(s.imag()))
        return s.real() > 0 ? SampleSign::positive : SampleSign::negative;
      return SampleSign::neutral;
    });
    for (const SignChange& ch : scan.changes) {
      const Eigen::Index kpt = ch.hi, lk = ch.lo;
      const cd s = out.roots(j, kpt), sa0 = out.roots(j, lk);
      Crossing c;
      // the end root nearer the axis decides until the refinement gives the root at it
      const bool near_hi = std::abs(s.real()) < std::abs(sa0.real());
      const bool real_end = is_real(s, V(kpt)) || is_real(sa0, V(lk));
      c.kind = is_real(near_hi ? s : sa0, near_hi ? V(kpt) : V(lk)) ||
                       (real_end && q_in(V(lk), V(kpt), 0.5 * (V(lk) + V(kpt))) > 0)
                   ? CrossingKind::divergence
                   : CrossingKind::flutter;
      c.onset = ch.rising;
      c.loop = Loop::open;
      c.branch = j;
      c.point = kpt;
      const double t = sa0.real() / (sa0.real() - s.real());
      c.velocity = V(lk) + t * (V(kpt) - V(lk));
      c.frequency = c.kind == CrossingKind::divergence
                        ? 0.0
                        : std::abs(sa0.imag()) + t * (std::abs(s.imag()) - std::abs(sa0.imag()));
      c.quadratic = false;
      c.condition = sweep.condition(c.velocity);
      out.crossings.push_back(c);
      last.push_back(lk);
    }
  }
  // The second real roots through zero: a divergence where a divergence pressure lies in
  // the bracket (a real root changes sign only through s = 0, F(0) singular), not already
  // reported by a mode's own root. Each run of second roots is scanned with the pair's
  // root at the point before the split and after the rejoin (Re of the complex root: a
  // real root born from a coalescence may cross zero before the next sweep point).
  const size_t n_mode_crossings = out.crossings.size();
  for (Eigen::Index j = 0; j < nh; ++j) {
    const auto has2 = [&](Eigen::Index kpt) { return kpt >= 0 && kpt < np && std::isfinite(out.second_roots(j, kpt)); };
    if (!out.second_roots.row(j).array().isFinite().any()) continue;
    // the value scanned at each point: the second root, the pair's Re s next to a run, else NaN
    const auto value = [&](Eigen::Index kpt) {
      if (has2(kpt)) return out.second_roots(j, kpt);
      const cd s = out.roots(j, kpt);
      if (s.imag() != 0.0 && (has2(kpt - 1) || has2(kpt + 1))) return s.real();
      return std::numeric_limits<double>::quiet_NaN();
    };
    const SignScan scan = sign_changes(np, [&](Eigen::Index kpt) {
      const double x = value(kpt);
      if (std::isnan(x)) return SampleSign::invalid;
      const double band = has2(kpt) ? 1e-12 * V(kpt) / b : options.damping_tol * std::abs(out.roots(j, kpt).imag());
      return sample_sign(x, band);
    });
    for (const SignChange& ch : scan.changes) {
      const double a = value(ch.lo), z = value(ch.hi), t = a / (a - z);
      const double vc = V(ch.lo) + t * (V(ch.hi) - V(ch.lo));
      // the pressure the refinement takes (the one nearest q(vc))
      const double qd = q_in(V(ch.lo), V(ch.hi), vc);
      if (!(qd > 0)) continue;
      bool reported = false;
      for (size_t i = 0; i < n_mode_crossings && !reported; ++i) {
        const Crossing& o = out.crossings[i];
        reported = o.kind == CrossingKind::divergence && q_in(V(last[i]), V(o.point), o.velocity) == qd;
      }
      if (reported) continue;
      Crossing c;
      c.kind = CrossingKind::divergence;
      c.onset = ch.rising;
      c.loop = Loop::open;
      c.branch = j;
      c.point = ch.hi;
      c.velocity = vc;
      c.frequency = 0.0;
      c.quadratic = false;
      c.condition = sweep.condition(c.velocity);
      out.crossings.push_back(c);
      last.push_back(ch.lo);
    }
  }
  // refinement: independent per crossing
  if (options.refine)
    parallel_for(Eigen::Index(out.crossings.size()), nt, [&](Eigen::Index m, int w) {
      Crossing& c = out.crossings[size_t(m)];
      const QhhSpline& Q = Qw[size_t(w)];
      const Eigen::Index j = c.branch, kpt = c.point, lk = last[size_t(m)];
      const cd s = out.roots(j, kpt), sa0 = out.roots(j, lk);
      if (c.kind == CrossingKind::divergence) {
        // the root at the crossing is s = 0: V where q(V) is the divergence pressure
        const double qd = q_in(V(lk), V(kpt), c.velocity);
        if (qd > 0) {
          const auto g = [&](double v) { const FlightCondition f = sweep.condition(v); return 0.5 * f.density * v * v - qd; };
          BracketOptions bo;
          bo.rel_tol = options.refine_tol;
          bo.max_iter = options.refine_iterations;
          const BracketRoot<double> r = illinois_root(g, V(lk), V(kpt), g(V(lk)), g(V(kpt)), bo);
          c.refine_status = r.status == Status::not_finite ? Status::not_converged : r.status;
          if (r.status == Status::ok) {
            c.velocity_refined = r.x;
            c.frequency_refined = 0.0;
            c.condition = sweep.condition(r.x);
          }
          return;
        }
      }
      {
        // Illinois on Re s(V), each trial started from the root interpolated between
        // the bracket ends (Newton, the eigen iteration where Newton fails or leaves
        // the bracket's neighbourhood); a p-k iteration that does not converge stops
        // the refinement (the ends and the root at each are kept by BracketEnds,
        // core/bracketing.hpp)
        BracketEnds<double, cd> ends;
        ends.a = V(lk);
        ends.b = V(kpt);
        ends.at_a = sa0;
        ends.at_b = s;
        ends.x = ends.a;
        ends.at_x = sa0;
        const auto re_root = [&](double vm) {
          ends.x = vm;
          const FlightCondition cm = sweep.condition(vm);
          const double tt = (vm - ends.a) / (ends.b - ends.a);
          cd s0 = ends.at_a + tt * (ends.at_b - ends.at_a);
          // both ends real: the start is real
          if (ends.at_a.imag() == 0.0 && ends.at_b.imag() == 0.0) s0 = cd(s0.real(), 0.0);
          detail::PkRoot r;
          if (newton) {
            Eigen::VectorXcd z;
            r = detail::pk_newton(M, K, B, Q, cm.velocity, cm.density, b, s0, z, options);
            const double reach = std::abs(ends.at_b - ends.at_a) + 1e-6 * std::abs(s0);
            if (r.converged && std::abs(r.s - s0) > reach) r.converged = false;
          }
          if (!r.converged) r = detail::pk_root(Minv, K, B, Q, cm.velocity, cm.density, b, s0, options);
          if (!r.converged) return std::numeric_limits<double>::quiet_NaN();
          ends.at_x = r.s;
          return ends.at_x.real();
        };
        BracketOptions bo;
        bo.rel_tol = options.refine_tol;
        bo.max_iter = options.refine_iterations;
        const BracketRoot<double> r = illinois_root(re_root, V(lk), V(kpt), sa0.real(), s.real(), bo, ends);
        const cd lm = ends.at_x;
        // a failed p-k iteration is not_converged, as the sweep's own status
        c.refine_status = r.status == Status::not_finite ? Status::not_converged : r.status;
        if (r.status == Status::ok) {
          c.velocity_refined = r.x;
          // classified by the root at the crossing
          c.kind = is_real(lm, r.x) ? CrossingKind::divergence : CrossingKind::flutter;
          c.frequency_refined = c.kind == CrossingKind::divergence ? 0.0 : std::abs(lm.imag());
          if (c.kind == CrossingKind::divergence) c.frequency = 0.0;
          c.condition = sweep.condition(r.x);
        }
      }
    });
  std::stable_sort(out.crossings.begin(), out.crossings.end(),
                   [](const Crossing& a, const Crossing& c) { return a.speed() < c.speed(); });
  if (out.crossings.empty() && out.status == Status::ok) {
    out.status = Status::no_crossing;
    out.message = std::string(where) + ": no crossing of the imaginary axis for V in [" +
                  std::to_string(V(0)) + ", " + std::to_string(V(V.size() - 1)) + "]";
  }
  return out;
}

}  // namespace detail

ASE_INLINE InitialInstability initial_instability(const PkSweep& s, const SweepOptions& o) {
  return detail::initial_instability_of(s, o);
}

ASE_INLINE FlutterComparison compare_flutter(const FlutterSweep& ss, const PkSweep& pk, CrossingKind kind) {
  FlutterComparison c;
  const Eigen::Index i = ss.first(kind), j = pk.first(kind);
  if (i < 0 || j < 0) {
    c.status = Status::no_crossing;
    c.message = std::string("ase::flutter::compare_flutter: no ") + to_string(kind) + " onset in the " +
                (i < 0 && j < 0 ? "state-space and p-k sweeps" : i < 0 ? "state-space sweep" : "p-k sweep");
    return c;
  }
  const Crossing &a = ss.crossings[size_t(i)], &p = pk.crossings[size_t(j)];
  c.velocity_state_space = a.speed();
  c.velocity_pk = p.speed();
  c.frequency_state_space = a.omega();
  c.frequency_pk = p.omega();
  c.velocity_difference = c.velocity_state_space - c.velocity_pk;
  c.relative_difference = c.velocity_difference / c.velocity_pk;
  c.frequency_relative_difference =
      c.frequency_pk != 0 ? (c.frequency_state_space - c.frequency_pk) / c.frequency_pk : 0.0;
  return c;
}


}  // namespace ase::flutter
