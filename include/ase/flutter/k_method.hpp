#pragma once
/// \file k_method.hpp
/// \brief Exact frequency-domain flutter solution (k-method) with the aerodynamics
/// evaluated exactly at every k: the reference that chapters 3-5 are validated against.
///
/// For real reduced frequency k and airspeed V the flutter determinant is
/// \f[ \det\big[-\omega^2 M_{hh} + i\omega B_{hh} + (1 + i g) K_{hh} + q\,Q_{hh}(ik)\big] = 0,
///     \quad q = \tfrac12\rho V^2,\; \omega = kV/b, \f]
/// (cf. the flutter determinant of Eq. (3.31)). Dividing by -ω² gives, at each k, the
/// eigenproblem \f$ [M - iB/\omega - \tfrac{\rho b^2}{2k^2} Q(ik)]\,z = \lambda K z \f$ with
/// \f$ \lambda = (1+ig)/\omega^2 \f$; g is the artificial structural damping needed for
/// harmonic motion. Flutter is where g of a branch crosses zero from negative to
/// positive with increasing speed. At g = 0 the solution is an exact root of the
/// undamped flutter determinant (the p-k and k methods coincide there), so refining
/// the crossing to round-off gives the exact flutter point of the model.
///
/// The scan over k and the refinement of each crossing are the library's shared
/// crossing scan and Illinois root finder (core/bracketing.hpp); a crossing is a
/// flutter::Crossing (boundary.hpp) with the k-method's extra data (KMethodCrossing).

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "ase/core/bracketing.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/flutter/boundary.hpp"

namespace ase::flutter {

/// \brief Options of k_method().
struct KMethodOptions {
  double k_min = 0.01;   ///< lowest reduced frequency scanned (> 0; highest speed)
  double k_max = 3.0;    ///< highest reduced frequency scanned (lowest speed)
  int n_k = 300;         ///< scan points, logarithmically spaced (>= 2)
  double k_tol = 1e-14;  ///< relative tolerance on k of the refined crossing
  int max_iter = 200;    ///< iterations of the crossing refinement and of the damping fixed point (>= 1)
  double residual_tol = 1e-8;  ///< accepted relative smallest singular value of the flutter matrix
  /// A branch is neutral while |g| <= g_tol: modes without aerodynamic coupling have
  /// round-off g of either sign, which is not a crossing.
  double g_tol = 1e-9;
};

/// \brief One zero crossing of the artificial damping g of a k-method branch: a
/// flutter::Crossing (speed(), omega(), onset, branch, point = first scan point past
/// the crossing, condition) plus the k-method's own data.
///
/// `velocity` and `velocity_refined` (and the frequencies) hold the same refined value:
/// the k-method has no separate interpolated estimate; refine_status is the root
/// finder's status, `status` adds the residual check.
struct KMethodCrossing : Crossing {
  double k = 0;                 ///< reduced frequency ω b / V
  double dynamic_pressure = 0;  ///< q = ρ V² / 2
  double residual = 0;          ///< σ_min / σ_max of the flutter matrix at the crossing
  Status status = Status::ok;   ///< ok, or not_converged if the refinement or the residual check failed
  Eigen::VectorXcd mode;        ///< flutter mode (right null vector), max entry 1
};

/// \brief Result of k_method(): the lowest-speed flutter onset and the scan.
struct KMethodResult {
  Status status = Status::no_crossing;  ///< ok; no_crossing (no onset in [k_min, k_max]); not_converged
  std::string message;                  ///< details when status != ok
  double speed = 0, frequency = 0, k = 0, dynamic_pressure = 0;  ///< lowest onset
  Eigen::Index branch = -1;             ///< its branch
  double residual = 0;                  ///< relative σ_min of the flutter matrix there
  Eigen::VectorXcd mode;                ///< flutter mode
  std::vector<KMethodCrossing> crossings;  ///< all crossings (onsets and recoveries), by speed
  // V-g scan (rows: scan points, decreasing k; columns: branches)
  Eigen::VectorXd scan_k;               ///< scanned k (decreasing)
  Eigen::MatrixXd scan_speed, scan_frequency, scan_g;  ///< per scan point and branch (NaN = invalid)
};

namespace detail {

/// λ of every branch at k, matched to `prev` (nearest), with the damping fixed point.
/// Returns false for a branch whose λ has Re <= 0 (no real frequency).
template <class Defer = void>
void k_method_branches(const ase::detail::dependent<Defer, Eigen::MatrixXd>& M,
                       const ase::detail::dependent<Defer, Eigen::MatrixXd>& K,
                       const ase::detail::dependent<Defer, Eigen::MatrixXd>& B,
                       const ase::detail::dependent<Defer, Eigen::MatrixXcd>& Qhh, double rho,
                       double b, double k, const Eigen::VectorXcd* prev, int max_iter,
                       Eigen::VectorXcd& lambda, Eigen::MatrixXcd& modes) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using cd = std::complex<double>;
  const Eigen::Index n = M.rows();
  const MatrixXcd A = M.template cast<cd>() - (rho * b * b / (2.0 * k * k)) * Qhh;
  const MatrixXcd Kc = K.template cast<cd>();
  auto solve = [&](const MatrixXcd& Aj, VectorXcd& lam, MatrixXcd& z) {
    Eigen::ComplexEigenSolver<MatrixXcd> es(Aj.partialPivLu().solve(Kc));
    lam.resize(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const cd mu = es.eigenvalues()(j);
      lam(j) = std::abs(mu) > 0 ? 1.0 / mu : cd(std::numeric_limits<double>::infinity(), 0.0);
    }
    z = es.eigenvectors();
  };
  VectorXcd lam0;
  MatrixXcd z0;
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
      VectorXcd lam;
      MatrixXcd z;
      solve(A - cd(0.0, 1.0 / w) * B.template cast<cd>(), lam, z);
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

/// \brief Exact k-method flutter solution for generalized matrices and an exact Q(ik).
/// \param M, K, B generalized mass, stiffness, viscous damping (n x n, M and K symmetric)
/// \param Q callable k -> Q(ik) (at least n x n; the top-left n x n block is used)
/// \param density ρ; \param semichord b (k = ω b / V)
template <class Defer = void>
KMethodResult k_method(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                                         const Eigen::MatrixXd& B,
                                         const std::function<Eigen::MatrixXcd(double)>& Q,
                                         double density, double semichord,
                                         const KMethodOptions& opt = {}) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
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
  auto qhh = [&](double k) -> MatrixXcd {
    const MatrixXcd q = Q(k);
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
  std::vector<VectorXcd> lam(size_t(opt.n_k));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double lr = std::log(opt.k_max / opt.k_min);
  MatrixXcd modes;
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
  auto branch_at = [&](double k, Eigen::Index j, const VectorXcd& ref, cd& l,
                       VectorXcd& z) {
    VectorXcd lk;
    MatrixXcd zk;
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
      VectorXcd ref = lam[size_t(s)], lk_last;
      cd l = lam[size_t(s)](j);
      VectorXcd z;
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
      const MatrixXcd F = (-om * om) * M.template cast<cd>() + cd(0.0, om) * B.template cast<cd>() +
                                 K.template cast<cd>() + c.dynamic_pressure * qhh(kc);
      // F is square: the Jacobi SVD runs its QR preconditioner only for rectangular input,
      // so without it the result is the same and 7.5 s of g++ -O1 per TU are not compiled
      Eigen::JacobiSVD<MatrixXcd, Eigen::NoQRPreconditioner> svd(F, Eigen::ComputeFullV);
      const VectorXd sv = svd.singularValues();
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

/// \brief Exact k-method flutter solution of a model: `model` is a models::ModelData
/// (models/typical_section.hpp) or any type with its members `structure.Mhh`,
/// `structure.Khh`, `structure.Bhh`, `exact` (callable k -> Q(ik)), `density` and
/// `semichord`.
/// \tparam Model the model's type
template <class Model>
KMethodResult k_method(const Model& model, const KMethodOptions& opt = {}) {
  ASE_THROW_UNLESS(bool(model.exact), "ase::flutter::k_method: argument 'model.exact' must be "
                                      "set; found an empty function");
  return k_method(model.structure.Mhh, model.structure.Khh, model.structure.Bhh, model.exact,
                  model.density, model.semichord, opt);
}

}  // namespace ase::flutter

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#if ASE_INSTANTIATE_FLUTTER_K_METHOD
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::flutter {
ASE_INST_ KMethodResult k_method<>(const Eigen::MatrixXd&, const Eigen::MatrixXd&, const Eigen::MatrixXd&, const std::function<Eigen::MatrixXcd(double)>&, double, double, const KMethodOptions&);
}  // namespace ase::flutter
#undef ASE_INST_
#endif
