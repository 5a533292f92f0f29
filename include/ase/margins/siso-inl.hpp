#pragma once
/// \file siso-inl.hpp
/// \brief Definitions of <ase/margins/siso.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/margins/siso.hpp"
#include "ase/linalg/eigen_solver.hpp"

namespace ase::margins {

namespace detail {

ASE_INLINE bool newton_crossing(const SisoResponse& r, bool phase, double w0, const SisoOptions& opt,
                     double& w_out, double& residual) {
  double w = w0;
  residual = std::numeric_limits<double>::infinity();
  for (int it = 0; it < opt.newton_max_iter; ++it) {
    std::complex<double> T, dT;
    if (!r.evaluate(w, T, &dT) || std::abs(T) == 0) return false;
    double f, fp;
    if (phase) {
      const double a = std::abs(T);
      f = T.imag() / a;
      // d(Im T/|T|)/dw = (Im T' |T|^2 - Im T Re(conj(T) T')) / |T|^3
      fp = (dT.imag() * a * a - T.imag() * (std::conj(T) * dT).real()) / (a * a * a);
    } else {
      f = std::log(std::abs(T));
      fp = (dT / T).real();
    }
    residual = std::abs(f);
    if (!(std::abs(fp) > 0) || !std::isfinite(fp)) return false;
    double step = -f / fp;
    // keep the iterate positive: a root at omega = 0 is reported separately
    if (w + step <= 0) step = -0.5 * w;
    w += step;
    if (!std::isfinite(w)) return false;
    if (std::abs(step) <= opt.newton_tol * std::max(w, 1e-300)) {
      std::complex<double> T2;
      if (!r.evaluate(w, T2) || std::abs(T2) == 0) return false;
      residual = phase ? std::abs(T2.imag() / std::abs(T2)) : std::abs(std::log(std::abs(T2)));
      w_out = w;
      return true;
    }
  }
  w_out = w;
  return residual <= opt.accept_tol;
}

ASE_INLINE std::vector<Refined> refine_all(const SisoResponse& r, bool phase,
                                const std::vector<double>& cand, double w_floor,
                                const SisoOptions& opt, int& dropped) {
  std::vector<Refined> out;
  for (double w0 : cand) {
    double w = 0, res = 0;
    const bool conv = newton_crossing(r, phase, w0, opt, w, res);
    if (conv && res <= opt.accept_tol && w > w_floor) {
      out.push_back({w, Status::ok});
    } else {
      // keep a clearly imaginary candidate whose residual is small although Newton stalled
      std::complex<double> T;
      if (r.evaluate(w0, T) && std::abs(T) > 0) {
        const double f0 = phase ? std::abs(T.imag() / std::abs(T)) : std::abs(std::log(std::abs(T)));
        if (f0 <= 1e-6) {
          out.push_back({w0, Status::not_converged});
          continue;
        }
      }
      ++dropped;
    }
  }
  std::sort(out.begin(), out.end(), [](const Refined& a, const Refined& b) { return a.omega < b.omega; });
  std::vector<Refined> merged;
  for (const Refined& x : out) {
    if (!merged.empty() && std::abs(x.omega - merged.back().omega) <= opt.merge_tol * x.omega) {
      if (merged.back().status != Status::ok && x.status == Status::ok) merged.back() = x;
      continue;
    }
    merged.push_back(x);
  }
  return merged;
}

ASE_INLINE void qz_eigenvalues(const Eigen::MatrixXd& S, const Eigen::MatrixXd& T, Eigen::VectorXcd& alpha,
                    Eigen::VectorXd& beta) {
  const Index n = S.rows();
  alpha.resize(n);
  beta.resize(n);
  for (Index i = 0; i < n;) {
    if (i == n - 1 || S(i + 1, i) == 0.0) {
      alpha(i) = S(i, i);
      beta(i) = T(i, i);
      ++i;
      continue;
    }
    const double s00 = S(i, i), s01 = S(i, i + 1), s10 = S(i + 1, i), s11 = S(i + 1, i + 1);
    const double t00 = T(i, i), t01 = T(i, i + 1), t11 = T(i + 1, i + 1);
    // beta^2 lambda^2 ... : (beta lambda)^2 - bq (beta lambda) + beta (s00 s11 - s01 s10) = 0
    // with beta = t00 t11, x = s00 t11, y = s11 t00, w = s10 t01, bq = x + y - w
    const double x = s00 * t11, y = s11 * t00, w = s10 * t01, p = 0.5 * (x - y);
    const double re = 0.5 * (x + y - w);
    // re^2 - beta (s00 s11 - s01 s10), in the form that does not cancel for a complex pair
    const double q = p * p - 0.5 * w * (x + y) + 0.25 * w * w + (s01 * t00) * (s10 * t11);
    const double z = std::sqrt(std::abs(q));
    const double b = t00 * t11;
    if (q < 0) {
      alpha(i) = std::complex<double>(re, -z);
      alpha(i + 1) = std::complex<double>(re, z);
    } else {
      alpha(i) = re - z;
      alpha(i + 1) = re + z;
    }
    beta(i) = beta(i + 1) = b;
    i += 2;
  }
}

ASE_INLINE std::vector<double> pencil_candidates(const Eigen::MatrixXd& L,
                                      const Eigen::MatrixXd& N,
                                      double scale, double tol, PencilMethod method) {
  const auto by_qz = [&](std::vector<double>& w) {
    Eigen::RealQZ<Eigen::MatrixXd> qz(L.rows());
    qz.compute(L, N, false);
    if (qz.info() != Eigen::Success) return false;
    Eigen::VectorXcd alpha;
    Eigen::VectorXd beta;
    qz_eigenvalues(qz.matrixS(), qz.matrixT(), alpha, beta);
    w = imaginary_candidates(alpha, beta, scale, tol);
    return true;
  };
  const auto by_shift_invert = [&](std::vector<double>& w) {
    // a real shift away from the (symmetric about the imaginary axis) eigenvalues
    const Index n = L.rows();
    for (double f : {0.6180339887498949, 1.3247179572447460, 0.2725540575, 2.2055694304}) {
      const double sigma = f * std::max(scale / std::sqrt(double(std::max<Index>(n, 1))), 1e-300);
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(L - sigma * N);
      if (!(lu.rcond() > 1e-10)) continue;
      const Eigen::MatrixXd M = lu.solve(N);
      ase::linalg::RealEigenSolver es;
      es.compute(M, false);
      if (es.info() != Eigen::Success) continue;
      const Eigen::VectorXcd mu = es.eigenvalues();
      const double mmax = mu.cwiseAbs().maxCoeff();
      Eigen::VectorXcd alpha(mu.size());
      Eigen::VectorXd beta(mu.size());
      for (Index k = 0; k < mu.size(); ++k) {
        // lambda = sigma + 1/mu = (sigma mu + 1) / mu; mu ~ 0 is an infinite eigenvalue
        alpha(k) = sigma * mu(k) + 1.0;
        beta(k) = 1.0;
        if (!(std::abs(mu(k)) > 1e-12 * mmax)) {
          beta(k) = 0.0;
          continue;
        }
        alpha(k) = sigma + 1.0 / mu(k);
      }
      w = imaginary_candidates(alpha, beta, scale, tol);
      return true;
    }
    return false;
  };
  std::vector<double> w;
  if (method == PencilMethod::shift_invert) {
    if (!by_shift_invert(w)) by_qz(w);
  } else if (!by_qz(w)) {
    by_shift_invert(w);
  }
  return w;
}

ASE_INLINE void phase_pencil(const Eigen::MatrixXd& A,
                  const Eigen::VectorXd& b,
                  const Eigen::RowVectorXd& c,
                  Eigen::MatrixXd& L, Eigen::MatrixXd& N) {
  const Index n = A.rows();
  L = Eigen::MatrixXd::Zero(2 * n + 1, 2 * n + 1);
  L.topLeftCorner(n, n) = A;
  L.block(n, n, n, n) = -A.transpose();
  L.block(0, 2 * n, n, 1) = b;
  L.block(n, 2 * n, n, 1) = -c.transpose();
  L.block(2 * n, 0, 1, n) = c;
  L.block(2 * n, n, 1, n) = -b.transpose();
  N = Eigen::MatrixXd::Zero(2 * n + 1, 2 * n + 1);
  N.topLeftCorner(2 * n, 2 * n).setIdentity();
}

ASE_INLINE void gain_pencil(const Eigen::MatrixXd& A,
                 const Eigen::VectorXd& b,
                 const Eigen::RowVectorXd& c, double d,
                 Eigen::MatrixXd& L, Eigen::MatrixXd& N) {
  const Index n = A.rows();
  L = Eigen::MatrixXd::Zero(2 * n + 1, 2 * n + 1);
  L.topLeftCorner(n, n) = A;
  L.block(n, 0, n, n) = -c.transpose() * c;
  L.block(n, n, n, n) = -A.transpose();
  L.block(0, 2 * n, n, 1) = b;
  L.block(n, 2 * n, n, 1) = -d * c.transpose();
  L.block(2 * n, 0, 1, n) = -d * c;
  L.block(2 * n, n, 1, n) = -b.transpose();
  L(2 * n, 2 * n) = 1 - d * d;
  N = Eigen::MatrixXd::Zero(2 * n + 1, 2 * n + 1);
  N.topLeftCorner(2 * n, 2 * n).setIdentity();
}

}  // namespace detail

ASE_INLINE std::vector<double> phase_crossover_candidates(const Eigen::MatrixXd& A,
                                               const Eigen::VectorXd& b,
                                               const Eigen::RowVectorXd& c,
                                               double imag_tol,
                                               PencilMethod method) {
  if (A.rows() == 0) return {};
  Eigen::MatrixXd L, N;
  detail::phase_pencil(A, b, c, L, N);
  const double scale = std::max({A.norm(), b.norm() * c.norm(), 1e-300});
  return detail::pencil_candidates(L, N, scale, imag_tol, method);
}

ASE_INLINE std::vector<double> gain_crossover_candidates(const Eigen::MatrixXd& A,
                                              const Eigen::VectorXd& b,
                                              const Eigen::RowVectorXd& c, double d,
                                              double imag_tol,
                                              double dbar_tol,
                                              PencilMethod method) {
  const Index n = A.rows();
  if (n == 0) return {};
  const double dbar = 1 - d * d;
  const double scale = std::max({A.norm(), b.norm() * c.norm(), 1e-300});
  if (std::abs(dbar) > dbar_tol) {
    Eigen::MatrixXd H(2 * n, 2 * n);  // (6.15)
    const Eigen::MatrixXd Ad = A + b * c * (d / dbar);
    H.topLeftCorner(n, n) = Ad;
    H.topRightCorner(n, n) = b * b.transpose() / dbar;
    H.bottomLeftCorner(n, n) = -c.transpose() * c / dbar;
    H.bottomRightCorner(n, n) = -Ad.transpose();
    ase::linalg::RealEigenSolver es;
    es.compute(H, false);
    return detail::imaginary_candidates(es.eigenvalues(), Eigen::VectorXd::Ones(2 * n),
                                        std::max(scale, H.norm()), imag_tol);
  }
  Eigen::MatrixXd L, N;
  detail::gain_pencil(A, b, c, d, L, N);
  return detail::pencil_candidates(L, N, scale, imag_tol, method);
}

ASE_INLINE std::vector<double> squared_phase_crossover_candidates(const Eigen::MatrixXd& A,
                                                       const Eigen::VectorXd& b,
                                                       const Eigen::RowVectorXd& c,
                                                       double imag_tol) {
  const Index n = A.rows();
  if (n == 0) return {};
  const double scale = std::max({A.norm(), b.norm() * c.norm(), 1e-300});
  Eigen::MatrixXd M(n, n);
  M.noalias() = A * A;
  Eigen::VectorXd u = b;
  Eigen::RowVectorXd v = c;
  Eigen::VectorXd essential, work(n);
  for (Index m = n; m > 0; --m) {
    const double cn = v.norm();
    if (!(u.norm() > 0) || !(cn > 0)) return {};  // Im T identically zero: no isolated crossing
    double tau = 0, beta = 0;
    u.makeHouseholder(essential, tau, beta);
    M.applyHouseholderOnTheLeft(essential, tau, work.data());
    M.applyHouseholderOnTheRight(essential, tau, work.data());
    v.applyHouseholderOnTheRight(essential, tau, work.data());
    const double c1 = v(0);
    if (m == 1) return {};
    if (std::abs(c1) > 1e-9 * cn) {
      Eigen::MatrixXd Z = M.bottomRightCorner(m - 1, m - 1);
      Z.noalias() -= M.col(0).tail(m - 1) * (v.tail(m - 1) / c1);
      ase::linalg::RealEigenSolver es;
      es.compute(Z, false);
      return detail::squared_candidates(es.eigenvalues(), Eigen::VectorXd::Ones(m - 1), scale,
                                        imag_tol);
    }
    const Eigen::MatrixXd M22 = M.bottomRightCorner(m - 1, m - 1);
    u = M.col(0).tail(m - 1);
    v = v.tail(m - 1).eval();
    M = M22;
  }
  return {};
}

ASE_INLINE std::vector<double> squared_gain_crossover_candidates(const Eigen::MatrixXd& A,
                                                      const Eigen::VectorXd& b,
                                                      const Eigen::RowVectorXd& c, double d,
                                                      double imag_tol) {
  const Index n = A.rows();
  if (n == 0) return {};
  const double dbar = 1 - d * d;
  const Eigen::MatrixXd Acl = A + b * c / (1 - d);
  const Eigen::RowVectorXd cA = c * Acl;
  Eigen::MatrixXd M(n, n);
  M.noalias() = Acl * Acl;
  M.noalias() -= (2 / dbar) * b * cA;
  const double scale = std::max({A.norm(), b.norm() * c.norm(), 1e-300});
  ase::linalg::RealEigenSolver es;
  es.compute(M, false);
  return detail::squared_candidates(es.eigenvalues(), Eigen::VectorXd::Ones(n),
                                    std::max(scale, Acl.norm()), imag_tol);
}

}  // namespace ase::margins

namespace ase::margins::detail {

ASE_INLINE bool finite_eigenvalue(std::complex<double> a, double b, std::complex<double>& l) {
  if (!(std::abs(b) > 1e3 * std::numeric_limits<double>::epsilon() * std::abs(a)) || std::abs(b) == 0)
    return false;  // infinite eigenvalue
  l = a / b;
  return std::isfinite(l.real()) && std::isfinite(l.imag());
}

ASE_INLINE std::vector<double> imaginary_candidates(const Eigen::VectorXcd& alpha,
                                                    const Eigen::VectorXd& beta, double scale,
                                                    double tol) {
  std::vector<double> w;
  const double floor = 1e-8 * scale;
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    std::complex<double> l;
    if (!finite_eigenvalue(alpha(k), beta(k), l)) continue;
    if (l.imag() <= floor) continue;
    if (std::abs(l.real()) <= tol * std::max(std::abs(l), floor)) w.push_back(l.imag());
  }
  return w;
}

ASE_INLINE std::vector<double> squared_candidates(const Eigen::VectorXcd& alpha,
                                                  const Eigen::VectorXd& beta, double scale,
                                                  double tol) {
  std::vector<double> w;
  const double floor = 1e-8 * scale;
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    std::complex<double> z;
    if (!finite_eigenvalue(alpha(k), beta(k), z)) continue;
    if (!(-z.real() > floor * floor)) continue;
    if (std::abs(z.imag()) <= 2 * tol * std::abs(z)) w.push_back(std::sqrt(-z.real()));
  }
  return w;
}

}  // namespace ase::margins::detail
