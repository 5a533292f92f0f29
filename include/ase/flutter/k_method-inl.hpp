#pragma once
/// \file k_method-inl.hpp
/// \brief Definitions of <ase/flutter/k_method.hpp> (core/config.hpp, `ASE_INLINE`).

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "ase/core/bracketing.hpp"
#include "ase/core/validate.hpp"
#include "ase/flutter/k_method.hpp"

namespace ase::flutter {

namespace detail {

ASE_INLINE void k_method_branches(const Eigen::MatrixXd& M,
                       const Eigen::MatrixXd& K,
                       const Eigen::MatrixXd& B,
                       const Eigen::MatrixXcd& Qhh, double rho,
                       double b, double k, const Eigen::VectorXcd* prev, int max_iter,
                       Eigen::VectorXcd& lambda, Eigen::MatrixXcd& modes) {
  using cd = std::complex<double>;
  const Eigen::Index n = M.rows();
  const Eigen::MatrixXcd A = M.cast<cd>() - (rho * b * b / (2.0 * k * k)) * Qhh;
  const Eigen::MatrixXcd Kc = K.cast<cd>();
  auto solve = [&](const Eigen::MatrixXcd& Aj, Eigen::VectorXcd& lam, Eigen::MatrixXcd& z) {
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(Aj.partialPivLu().solve(Kc));
    lam.resize(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const cd mu = es.eigenvalues()(j);
      lam(j) = std::abs(mu) > 0 ? 1.0 / mu : cd(std::numeric_limits<double>::infinity(), 0.0);
    }
    z = es.eigenvectors();
  };
  Eigen::VectorXcd lam0;
  Eigen::MatrixXcd z0;
  solve(A, lam0, z0);
  lambda.resize(n);
  modes.resize(n, n);
  // Match to the previous branches (greedy, nearest in relative distance).
  std::vector<bool> used(static_cast<size_t>(n), false);
  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  if (prev == nullptr) {
    // order by frequency (Re λ = 1/ω² decreasing => ω increasing); infinite λ last
    for (Eigen::Index j = 0; j < n; ++j) order[size_t(j)] = j;
    std::sort(order.begin(), order.end(), [&](Eigen::Index x, Eigen::Index y) {
      const double rx = lam0(x).real(), ry = lam0(y).real();
      if (!std::isfinite(rx)) return false;
      if (!std::isfinite(ry)) return true;
      return rx > ry;
    });
  } else {
    for (Eigen::Index j = 0; j < n; ++j) {
      Eigen::Index best = -1;
      double bd = std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < n; ++i) {
        if (used[size_t(i)]) continue;
        const cd p = (*prev)(j), c = lam0(i);
        double d;
        if (!std::isfinite(p.real()) || !std::isfinite(c.real()))
          d = (!std::isfinite(p.real()) && !std::isfinite(c.real())) ? 0.0
                                                                     : std::numeric_limits<double>::max();
        else
          d = std::abs(1.0 / p - 1.0 / c) / std::max(std::abs(1.0 / p), 1e-300);
        if (d < bd || best < 0) { bd = d; best = i; }
      }
      used[size_t(best)] = true;
      order[size_t(j)] = best;
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    lambda(j) = lam0(order[size_t(j)]);
    modes.col(j) = z0.col(order[size_t(j)]);
  }
  if (B.isZero(0.0)) return;
  // Viscous damping iωB: fixed point in ω per branch (the B term is -iB/ω in A).
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!std::isfinite(lambda(j).real()) || lambda(j).real() <= 0) continue;
    cd lj = lambda(j);
    for (int it = 0; it < max_iter; ++it) {
      const double w = 1.0 / std::sqrt(lj.real());
      Eigen::VectorXcd lam;
      Eigen::MatrixXcd z;
      solve(A - cd(0.0, 1.0 / w) * B.cast<cd>(), lam, z);
      Eigen::Index best = 0;
      for (Eigen::Index i = 1; i < n; ++i)
        if (std::abs(lam(i) - lj) < std::abs(lam(best) - lj)) best = i;
      const cd dl = lam(best) - lj;
      lj = lam(best);
      modes.col(j) = z.col(best);
      if (std::abs(dl) <= 1e-15 * std::abs(lj)) break;
    }
    lambda(j) = lj;
  }
}

}  // namespace detail

ASE_INLINE KMethodResult k_method(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                                         const Eigen::MatrixXd& B,
                                         const std::function<Eigen::MatrixXcd(double)>& Q,
                                         double density, double semichord,
                                         const KMethodOptions& opt) {
  using cd = std::complex<double>;
  const char* w = "ase::flutter::k_method";
  const Eigen::Index n = M.rows();
  ASE_THROW_UNLESS(n >= 1, w << ": argument 'M' must have at least one mode; found 0 rows");
  validate::shape(w, "M", M, n, n);
  validate::shape(w, "K", K, n, n);
  validate::shape(w, "B", B, n, n);
  validate::finite(w, "M", M);
  validate::finite(w, "K", K);
  validate::finite(w, "B", B);
  validate::spd(w, "M", M);
  validate::positive(w, "density", density);
  validate::positive(w, "semichord", semichord);
  ASE_THROW_UNLESS(bool(Q), w << ": argument 'Q' must be a callable; found an empty function");
  ASE_THROW_UNLESS(opt.k_min > 0 && opt.k_max > opt.k_min && std::isfinite(opt.k_max),
                   w << ": options 'k_min', 'k_max' must satisfy 0 < k_min < k_max; found k_min = "
                     << opt.k_min << ", k_max = " << opt.k_max);
  ASE_THROW_UNLESS(opt.n_k >= 2, w << ": option 'n_k' must be >= 2; found " << opt.n_k);
  ASE_THROW_UNLESS(opt.max_iter >= 1, w << ": option 'max_iter' must be >= 1; found " << opt.max_iter);

  const double rho = density, b = semichord;
  auto qhh = [&](double k) -> Eigen::MatrixXcd {
    const Eigen::MatrixXcd q = Q(k);
    ASE_THROW_UNLESS(q.rows() >= n && q.cols() >= n,
                     w << ": argument 'Q' must return at least " << n << " x " << n
                       << " matrices; found " << q.rows() << " x " << q.cols());
    return q.topLeftCorner(n, n);
  };

  KMethodResult res;
  res.scan_k.resize(opt.n_k);
  res.scan_speed.resize(opt.n_k, n);
  res.scan_frequency.resize(opt.n_k, n);
  res.scan_g.resize(opt.n_k, n);
  std::vector<Eigen::VectorXcd> lam(size_t(opt.n_k));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double lr = std::log(opt.k_max / opt.k_min);
  Eigen::MatrixXcd modes;
  for (int s = 0; s < opt.n_k; ++s) {
    const double k = s == opt.n_k - 1 ? opt.k_min : opt.k_max * std::exp(-lr * s / (opt.n_k - 1));
    res.scan_k(s) = k;
    detail::k_method_branches(M, K, B, qhh(k), rho, b, k, s == 0 ? nullptr : &lam[size_t(s - 1)],
                              opt.max_iter, lam[size_t(s)], modes);
    for (Eigen::Index j = 0; j < n; ++j) {
      const cd l = lam[size_t(s)](j);
      if (std::isfinite(l.real()) && l.real() > 0) {
        const double om = 1.0 / std::sqrt(l.real());
        res.scan_frequency(s, j) = om;
        res.scan_speed(s, j) = om * b / k;
        res.scan_g(s, j) = l.imag() / l.real();
      } else {
        res.scan_frequency(s, j) = res.scan_speed(s, j) = res.scan_g(s, j) = nan;
      }
    }
  }

  // g of branch j at k, tracked from the scan point `from`.
  auto branch_at = [&](double k, Eigen::Index j, const Eigen::VectorXcd& ref, cd& l,
                       Eigen::VectorXcd& z) {
    Eigen::VectorXcd lk;
    Eigen::MatrixXcd zk;
    detail::k_method_branches(M, K, B, qhh(k), rho, b, k, &ref, opt.max_iter, lk, zk);
    l = lk(j);
    z = zk.col(j);
    return lk;
  };

  for (Eigen::Index j = 0; j < n; ++j) {
    // sign changes of g between adjacent scan points: a neutral sample (|g| <= g_tol,
    // a mode without aerodynamic coupling) or an invalid one (NaN) breaks the scan
    const SignScan scan = sign_changes(res.scan_g.col(j), opt.g_tol, NeutralSamples::split);
    for (const SignChange& ch : scan.changes) {
      const Eigen::Index s = ch.lo;
      const double g0 = res.scan_g(s, j), g1 = res.scan_g(ch.hi, j);
      // Illinois (core/bracketing.hpp) on g(k) in [k1, k0], the branch tracked from the
      // λ of the end with the sign of g0 (updated whenever that end moves)
      Eigen::VectorXcd ref = lam[size_t(s)], lk_last;
      cd l = lam[size_t(s)](j);
      Eigen::VectorXcd z;
      const auto g_at = [&](double kc) {
        lk_last = branch_at(kc, j, ref, l, z);
        return l.imag() / l.real();
      };
      BracketOptions bo;
      bo.rel_tol = opt.k_tol;
      bo.max_iter = opt.max_iter;
      const BracketRoot<double> r =
          illinois_root(g_at, res.scan_k(s), res.scan_k(ch.hi), g0, g1, bo, [&](BracketEnd e) {
            if (e == BracketEnd::a) ref = lk_last;
          });
      KMethodCrossing c;
      c.kind = CrossingKind::flutter;
      c.branch = j;
      c.point = ch.hi;
      c.quadratic = false;
      c.refine_status = r.status;
      c.status = r.status == Status::ok ? Status::ok : Status::not_converged;
      const double kc = r.x;
      c.k = kc;
      c.frequency = c.frequency_refined = 1.0 / std::sqrt(l.real());
      c.velocity = c.velocity_refined = c.frequency * b / kc;
      c.dynamic_pressure = 0.5 * rho * c.velocity * c.velocity;
      c.condition.velocity = c.velocity;
      c.condition.density = rho;
      c.condition.semichord = b;
      c.onset = g0 < 0;  // k decreasing = speed increasing along the scan of this branch
      // Residual of the undamped flutter matrix at the crossing (g is ~0 there).
      const double om = c.frequency;
      const Eigen::MatrixXcd F = (-om * om) * M.cast<cd>() + cd(0.0, om) * B.cast<cd>() +
                                 K.cast<cd>() + c.dynamic_pressure * qhh(kc);
      // the rank-revealing decomposition of F: its smallest singular value and right
      // singular vector are the residual and the mode, accurate to round-off relative to
      // sigma_max even when F is singular to working precision (an eigenvector of F^H F
      // would square the condition number). F is square, where JacobiSVD does not run a
      // QR preconditioner: NoQRPreconditioner is the same computation without that code.
      Eigen::JacobiSVD<Eigen::MatrixXcd, Eigen::NoQRPreconditioner> svd(F, Eigen::ComputeFullV);
      const Eigen::VectorXd sv = svd.singularValues();
      c.residual = sv(sv.size() - 1) / std::max(sv(0), 1e-300);
      c.mode = svd.matrixV().col(n - 1);
      Eigen::Index imax = 0;
      c.mode.cwiseAbs().maxCoeff(&imax);
      c.mode /= c.mode(imax);
      if (c.residual > opt.residual_tol) c.status = Status::not_converged;
      res.crossings.push_back(c);
    }
  }
  std::sort(res.crossings.begin(), res.crossings.end(),
            [](const KMethodCrossing& x, const KMethodCrossing& y) { return x.speed() < y.speed(); });
  for (const KMethodCrossing& c : res.crossings) {
    if (!c.onset) continue;
    res.status = c.status;
    res.speed = c.speed(); res.frequency = c.omega(); res.k = c.k;
    res.dynamic_pressure = c.dynamic_pressure; res.branch = c.branch;
    res.residual = c.residual; res.mode = c.mode;
    if (c.status != Status::ok)
      res.message = "crossing refinement did not reach the residual tolerance (relative sigma_min = " +
                    std::to_string(c.residual) + ")";
    return res;
  }
  res.status = Status::no_crossing;
  res.message = "no flutter onset (damping crossing from negative to positive) for k in [" +
                std::to_string(opt.k_min) + ", " + std::to_string(opt.k_max) + "]";
  return res;
}

}  // namespace ase::flutter
