#pragma once
/// \file continuation.hpp
/// \brief Flutter sweep of selected branches only: each tracked root
/// is continued from one velocity to the next by shifted inverse iteration on the
/// Hessenberg form of A(V), with a full eigen-decomposition only where the
/// continuation is in doubt.
///
/// Per velocity: one real Hessenberg reduction A = Q H Qᵀ (Householder, Q kept implicit
/// and applied to the tracked vectors only); per tracked branch a shift σ extrapolated
/// from the branch's previous roots (linearly from two points, quadratically from
/// three), an O(n²) complex LU of the Hessenberg H - σI with pivoting between adjacent
/// rows only, and Rayleigh-quotient iteration from the branch's previous eigenvector
/// (mapped by Qᵀ) until the residual test ‖H x - λ x‖ <= residual_tol ‖H‖_F ‖x‖ holds,
/// then `polish` solves with the same factors (the Rayleigh quotient of a non-normal H
/// is first-order in the vector's error: without them the strip wing's roots were 300x
/// less accurate than the Schur form's). That costs one Hessenberg reduction plus
/// O(m n²) instead of a real Schur decomposition of the whole spectrum (at 410 states,
/// 200 velocities: 0.19-0.24x Eigen's eigenvalue-only EigenSolver, docs/architecture.md).
/// A point is in doubt, and is decomposed fully (below), when some branch does not
/// converge within max_iterations, two
/// branches converge to one eigenvalue, a branch's eigenvector correlates with its
/// previous one below mac_min, or its root lands farther from the prediction than
/// step_tol times the step the branch took before.
///
/// A full point (the first velocity, and each point in doubt) reuses the Hessenberg
/// matrix: its real Schur form without vectors (the eigenvalues Eigen::EigenSolver
/// computes: A is scaled by max |a_ij| as there), then per tracked branch the
/// `candidates` roots nearest its prediction get eigenvectors by inverse iteration from
/// the branch's previous vector (at a double root: the eigenvector nearest the branch's
/// own), and the branches are assigned by the cost of tracking.hpp (eigenvalue distance
/// plus w (1 - MAC)); Eigen::EigenSolver with vectors if that fails.

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/flutter/roots.hpp"
#include "ase/flutter/tracking.hpp"

namespace ase::flutter {

/// \brief Which branches flutter_sweep_branches() tracks, chosen at the first velocity.
struct BranchSelection {
  /// The `lowest` oscillatory roots (Im λ > 0, one of each conjugate pair; not the
  /// neutral rigid-body zero roots of SweepOptions::zero_tol) of lowest frequency.
  Eigen::Index lowest = 0;
  /// And the root nearest each seed (any root with Im λ >= 0, also a real one), in this
  /// order after the lowest ones; each must pick a root not picked before.
  std::vector<std::complex<double>> seeds;
};

/// \brief Options of the continuation (flutter_sweep_branches()).
struct ContinuationOptions {
  int max_iterations = 6;      ///< Rayleigh-quotient steps per branch and point before doubt
  double residual_tol = 1e-13; ///< converged when ‖Hx - λx‖ <= residual_tol ‖H‖_F ‖x‖
  double mac_min = 0.9;        ///< doubt below this MAC of a branch's vector with its previous one
  /// Doubt when |λ - λ̂| > step_tol (s + 1e-8 |λ|), λ̂ the prediction, s the branch's
  /// last step scaled to the current interval (from the third point on).
  double step_tol = 0.5;
  /// Doubt when two tracked roots are within coalescence_tol max(|λ_i|, |λ_j|).
  double coalescence_tol = 1e-6;
  /// At a full point, each branch is assigned among its `candidates` roots nearest its
  /// prediction (their eigenvectors computed by inverse iteration from its previous one).
  Eigen::Index candidates = 4;
  /// Solves with the converged factors after the residual test holds (each kept while
  /// the residual does not grow): the Rayleigh quotient's error is first-order in the
  /// vector's for a non-normal H, so this buys accuracy for about half an iteration each.
  int polish = 1;
};

/// \brief Why a point was decomposed fully.
enum class DoubtReason {
  first_point,    ///< the first velocity (the branches are selected there)
  not_converged,  ///< a branch's residual test failed after max_iterations
  not_finite,     ///< a branch's iteration produced a non-finite value
  coalescence,    ///< two tracked branches converged to (nearly) one eigenvalue
  low_mac,        ///< a branch's eigenvector correlated below mac_min with its previous one
  large_step      ///< a branch's root is far from its prediction (step_tol)
};

/// \brief Short name of a DoubtReason.
inline const char* to_string(DoubtReason r) noexcept {
  switch (r) {
    case DoubtReason::first_point: return "first_point";
    case DoubtReason::not_converged: return "not_converged";
    case DoubtReason::not_finite: return "not_finite";
    case DoubtReason::coalescence: return "coalescence";
    case DoubtReason::low_mac: return "low_mac";
    case DoubtReason::large_step: return "large_step";
  }
  return "unknown";
}

/// \brief One point decomposed fully, with the first doubtful branch and the reason.
struct ContinuationDoubt {
  Eigen::Index point = 0;   ///< sweep point
  Eigen::Index branch = 0;  ///< the first branch found in doubt (row of roots)
  DoubtReason reason = DoubtReason::first_point;
};

/// \brief Result of flutter_sweep_branches(): a FlutterSweep whose rows are the tracked
/// branches only, plus the record of the continuation.
struct BranchSweep : FlutterSweep {
  Eigen::Index full_points = 0;          ///< points decomposed fully (the first included)
  std::vector<ContinuationDoubt> doubts; ///< one per fully decomposed point, in point order
  Eigen::Index factorizations = 0;       ///< Hessenberg LU factorizations of the continuation
};

namespace detail {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXcd = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// LU of the upper Hessenberg H - σI with pivoting between adjacent rows only:
/// P_{n-2} L_{n-2} ... P_0 L_0 (H - σI) = U, O(n²). A zero pivot is replaced by `tiny`
/// (σ an exact eigenvalue: the solve then returns a huge multiple of the eigenvector).
template <class Defer = void>
struct BasicHessenbergLU {
  // the Eigen types of the body depend on Defer (core/dependent.hpp): analysed where used
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using RowMatrixXcd = ase::detail::dependent<Defer, ase::flutter::detail::RowMatrixXcd>;
  RowMatrixXcd U;
  VectorXcd l;
  std::vector<char> swapped;

  void factor(const RowMatrixXd& H, std::complex<double> sigma, double tiny) {
    const Eigen::Index n = H.rows();
    U.resize(n, n);
    l.resize(n);
    swapped.assign(size_t(n), 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index j0 = std::max<Eigen::Index>(i - 1, 0);
      for (Eigen::Index j = j0; j < n; ++j) U(i, j) = H(i, j);
      U(i, i) -= sigma;
    }
    for (Eigen::Index j = 0; j + 1 < n; ++j) {
      if (std::norm(U(j + 1, j)) > std::norm(U(j, j))) {
        for (Eigen::Index c = j; c < n; ++c) std::swap(U(j, c), U(j + 1, c));
        swapped[size_t(j)] = 1;
      }
      if (U(j, j) == 0.0) U(j, j) = tiny;
      const std::complex<double> m = U(j + 1, j) / U(j, j);
      l(j) = m;
      U(j + 1, j) = 0.0;
      const Eigen::Index len = n - j - 1;
      U.row(j + 1).segment(j + 1, len) -= m * U.row(j).segment(j + 1, len);
    }
    if (n > 0 && U(n - 1, n - 1) == 0.0) U(n - 1, n - 1) = tiny;
  }
  /// y <- (H - σI)^{-1} y
  void solve(VectorXcd& y) const {
    const Eigen::Index n = U.rows();
    for (Eigen::Index j = 0; j + 1 < n; ++j) {
      if (swapped[size_t(j)]) std::swap(y(j), y(j + 1));
      y(j + 1) -= l(j) * y(j);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      std::complex<double> s = y(i);
      const Eigen::Index len = n - i - 1;
      if (len > 0) s -= (U.row(i).segment(i + 1, len) * y.segment(i + 1, len)).value();
      y(i) = s / U(i, i);
    }
  }
};
/// The Hessenberg LU above (a class template so that its bodies are analysed only where used).
using HessenbergLU = BasicHessenbergLU<>;

/// Rayleigh-quotient iteration on H from the shift sigma and the start vector y (any
/// norm): on success (residual test) lambda and the unit vector y, the LU count in lus.
template <class Defer = void>
Status continue_root(const RowMatrixXd& H, double normH, std::complex<double> sigma, Eigen::VectorXcd& y,
                     std::complex<double>& lambda, const ContinuationOptions& o, HessenbergLU& lu,
                     Eigen::Index& lus) {
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  const double tiny = std::max(normH, 1e-300) * std::numeric_limits<double>::epsilon();
  const double ny = y.norm();
  if (!(ny > 0) || !std::isfinite(ny)) return Status::not_finite;
  y /= ny;
  const Eigen::Index n = H.rows();
  VectorXcd hy(n), z(n);
  VectorXd yr(n), yi(n), hr(n), hi(n);
  for (int it = 0; it < o.max_iterations; ++it) {
    lu.factor(H, sigma, tiny);
    ++lus;
    lu.solve(y);
    const double nz = y.norm();
    if (!(nz > 0) || !std::isfinite(nz)) return Status::not_finite;
    y /= nz;
    yr = y.real();
    yi = y.imag();
    hr.noalias() = H * yr;
    hi.noalias() = H * yi;
    hy.real() = hr;
    hy.imag() = hi;
    lambda = y.dot(hy);  // yᴴ H y, ‖y‖ = 1
    if (!std::isfinite(lambda.real()) || !std::isfinite(lambda.imag())) return Status::not_finite;
    double r = (hy - lambda * y).norm();
    if (r <= o.residual_tol * normH) {
      // polish: further solves with the same factors (the Rayleigh quotient of a
      // non-normal H is only first-order accurate in the vector), kept while the
      // residual does not grow
      for (int p = 0; p < o.polish; ++p) {
        z = y;
        lu.solve(z);
        const double nq = z.norm();
        if (!(nq > 0) || !std::isfinite(nq)) break;
        z /= nq;
        yr = z.real();
        yi = z.imag();
        hr.noalias() = H * yr;
        hi.noalias() = H * yi;
        hy.real() = hr;
        hy.imag() = hi;
        const std::complex<double> lz = z.dot(hy);
        const double rz = (hy - lz * z).norm();
        if (!(rz <= r)) break;
        y = z;
        lambda = lz;
        r = rz;
      }
      return Status::ok;
    }
    sigma = lambda;
  }
  return Status::not_converged;
}

/// flutter_sweep_branches() behind a type-erased system (one instantiation for every callable).
template <class Defer = void>
BranchSweep flutter_sweep_branches_erased(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                                          const SweepCase& sweep, const BranchSelection& selection,
                                          const SweepOptions& options, const ContinuationOptions& co) {
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using cd = std::complex<double>;
  const char* where = "ase::flutter::flutter_sweep_branches";
  ASE_THROW_UNLESS(options.threads >= 1,
                   where << ": argument 'options.threads' must be >= 1; found " << options.threads);
  ASE_THROW_UNLESS(selection.lowest >= 0,
                   where << ": argument 'selection.lowest' must be >= 0; found " << selection.lowest);
  ASE_THROW_UNLESS(selection.lowest + Eigen::Index(selection.seeds.size()) >= 1,
                   where << ": argument 'selection' must select at least one branch (lowest >= 1 or a "
                            "seed); found lowest = "
                         << selection.lowest << " and no seeds");
  for (size_t s = 0; s < selection.seeds.size(); ++s)
    ASE_THROW_UNLESS(std::isfinite(selection.seeds[s].real()) && std::isfinite(selection.seeds[s].imag()),
                     where << ": argument 'selection.seeds' must be finite; found seed " << s << " = "
                           << selection.seeds[s]);
  ASE_THROW_UNLESS(co.max_iterations >= 1, where << ": argument 'continuation.max_iterations' must be >= 1; found "
                                                 << co.max_iterations);
  ASE_THROW_UNLESS(co.residual_tol > 0 && std::isfinite(co.residual_tol),
                   where << ": argument 'continuation.residual_tol' must be positive; found " << co.residual_tol);
  ASE_THROW_UNLESS(co.mac_min >= 0 && co.mac_min <= 1,
                   where << ": argument 'continuation.mac_min' must be in [0, 1]; found " << co.mac_min);
  ASE_THROW_UNLESS(co.step_tol > 0, where << ": argument 'continuation.step_tol' must be positive; found "
                                          << co.step_tol);
  ASE_THROW_UNLESS(co.polish >= 0, where << ": argument 'continuation.polish' must be >= 0; found " << co.polish);
  ASE_THROW_UNLESS(co.candidates >= 1,
                   where << ": argument 'continuation.candidates' must be >= 1; found " << co.candidates);
  ASE_THROW_UNLESS(co.coalescence_tol >= 0,
                   where << ": argument 'continuation.coalescence_tol' must be >= 0; found " << co.coalescence_tol);
  const VectorXd V = sweep_velocities(sweep.velocities, sweep.n_dev);
  BranchSweep out;
  out.loop = sweep.loop;
  const Eigen::Index np = V.size();
  for (Eigen::Index k = 0; k < np; ++k) {
    out.conditions.push_back(sweep.condition(V(k)));
    out.conditions.back().validate(where);
  }
  const bool keep = options.refine || options.keep_vectors;  // the tracked vectors of every point
  std::vector<MatrixXcd> X(keep ? size_t(np) : 0);
  MatrixXcd x;  // n x m: the tracked vectors of the last point (A basis, unit norm)
  std::vector<double> rmax(size_t(np), 0.0);
  Eigen::Index n = -1, m = 0;
  Eigen::EigenSolver<MatrixXd> es;
  Eigen::HessenbergDecomposition<MatrixXd> hd;
  RowMatrixXd H;
  HessenbergLU lu;
  double rfull = 0.0;  // spectral radius at the last full point
  const auto fail = [&](Status s, const std::string& what, Eigen::Index k) {
    out.status = s;
    out.message = std::string(where) + ": " + what + " (" + to_string(s) + ") at V = " + std::to_string(V(k));
    out.roots.resize(0, 0);
    out.damping.resize(0, 0);
    out.vectors.clear();
    return out;
  };
  // A full point k: all n roots `values` (spectral radius rf), the tracked branches
  // selected (k = 0) or assigned by the tracking cost among each branch's nearest roots;
  // vec(i, j, v): the unit A-basis eigenvector v of root j as seen from branch i (-1: none)
  const auto place = [&](Eigen::Index k, Eigen::Index branch, DoubtReason why, const VectorXcd& values,
                         const std::function<bool(Eigen::Index, Eigen::Index, VectorXcd&)>& vec) -> bool {
    const double rf = std::max(values.cwiseAbs().maxCoeff(), 1e-300);
    std::vector<Eigen::Index> pick;
    VectorXcd v;
    if (k == 0) {
      std::vector<Eigen::Index> osc;
      for (Eigen::Index j = 0; j < n; ++j) {
        const cd l = values(j);
        if (l.imag() > options.real_tol * std::max(std::abs(l), rf) && std::abs(l) > options.zero_tol * rf)
          osc.push_back(j);
      }
      ASE_THROW_UNLESS(selection.lowest <= Eigen::Index(osc.size()),
                       where << ": argument 'selection.lowest' must not exceed the " << osc.size()
                             << " oscillatory roots (Im > 0) at the first velocity V = " << V(0) << "; found "
                             << selection.lowest);
      std::stable_sort(osc.begin(), osc.end(),
                       [&](Eigen::Index a, Eigen::Index b) { return values(a).imag() < values(b).imag(); });
      pick.assign(osc.begin(), osc.begin() + selection.lowest);
      for (size_t s = 0; s < selection.seeds.size(); ++s) {
        Eigen::Index best = -1;
        for (Eigen::Index j = 0; j < n; ++j) {
          const cd l = values(j);
          if (l.imag() < -options.real_tol * std::max(std::abs(l), rf)) continue;
          if (best < 0 || std::abs(l - selection.seeds[s]) < std::abs(values(best) - selection.seeds[s])) best = j;
        }
        ASE_THROW_UNLESS(best >= 0, where << ": argument 'selection.seeds': no root with Im >= 0 at the first "
                                             "velocity for seed "
                                          << s);
        ASE_THROW_UNLESS(std::find(pick.begin(), pick.end(), best) == pick.end(),
                         where << ": argument 'selection.seeds' must pick distinct roots; seed " << s << " = "
                               << selection.seeds[s] << " picks the root " << values(best) << " picked before");
        pick.push_back(best);
      }
      m = Eigen::Index(pick.size());
      MatrixXcd xs(n, m);
      for (Eigen::Index i = 0; i < m; ++i) {
        if (!vec(-1, pick[size_t(i)], v)) return false;
        xs.col(i) = v;
      }
      out.roots.resize(m, np);
      x = std::move(xs);
    } else {
      VectorXcd pred = out.roots.col(k - 1);
      if (k >= 2) pred += (V(k) - V(k - 1)) / (V(k - 1) - V(k - 2)) * (out.roots.col(k - 1) - out.roots.col(k - 2));
      // candidates: each branch's nearest roots by the eigenvalue distance, with their
      // vectors as seen from the branch; the cost of tracking.hpp among them
      const Eigen::Index nc = std::min<Eigen::Index>(n, std::max<Eigen::Index>(co.candidates, 1));
      std::vector<Eigen::Index> order(static_cast<size_t>(n));
      std::vector<std::vector<Eigen::Index>> cand(static_cast<size_t>(m));
      std::vector<MatrixXcd> cvec(static_cast<size_t>(m));
      std::vector<Eigen::Index> cols;  // the union, for the assignment
      for (Eigen::Index i = 0; i < m; ++i) {
        for (Eigen::Index j = 0; j < n; ++j) order[size_t(j)] = j;
        std::partial_sort(order.begin(), order.begin() + nc, order.end(), [&](Eigen::Index a, Eigen::Index b) {
          return std::abs(values(a) - pred(i)) < std::abs(values(b) - pred(i));
        });
        cand[size_t(i)].assign(order.begin(), order.begin() + nc);
        cvec[size_t(i)].resize(n, nc);
        for (Eigen::Index q = 0; q < nc; ++q) {
          if (!vec(i, cand[size_t(i)][size_t(q)], v)) return false;
          cvec[size_t(i)].col(q) = v;
          if (std::find(cols.begin(), cols.end(), cand[size_t(i)][size_t(q)]) == cols.end())
            cols.push_back(cand[size_t(i)][size_t(q)]);
        }
      }
      // the square assignment: m branches (cost to a non-candidate: that of the farthest
      // possible, 1 + w) plus free rows, over the union of the candidates (at least m
      // columns: every other column of a branch costs the maximum)
      for (Eigen::Index j = 0; Eigen::Index(cols.size()) < m && j < n; ++j)
        if (std::find(cols.begin(), cols.end(), j) == cols.end()) cols.push_back(j);
      const Eigen::Index nu = Eigen::Index(cols.size());
      const TrackingOptions& t = options.tracking;
      const double smax = std::max(rf, pred.cwiseAbs().maxCoeff());
      const double s0 = std::max(t.scale_floor * smax, 1e-300);
      MatrixXd c = MatrixXd::Zero(nu, nu);
      for (Eigen::Index i = 0; i < m; ++i)
        for (Eigen::Index u = 0; u < nu; ++u) {
          const Eigen::Index j = cols[size_t(u)];
          const auto it = std::find(cand[size_t(i)].begin(), cand[size_t(i)].end(), j);
          const double d = std::abs(pred(i) - values(j)) / (std::abs(pred(i)) + std::abs(values(j)) + s0);
          c(i, u) = it == cand[size_t(i)].end()
                        ? 1.0 + std::max(t.vector_weight, 0.0)
                        : d + (t.vector_weight > 0
                                   ? t.vector_weight * (1.0 - mac(x.col(i), cvec[size_t(i)].col(it - cand[size_t(i)].begin()),
                                                                  t.correlation_rows))
                                   : 0.0);
        }
      const std::vector<Eigen::Index> asg = assignment(c);
      MatrixXcd xs(n, m);
      for (Eigen::Index i = 0; i < m; ++i) {
        const Eigen::Index j = cols[size_t(asg[size_t(i)])];
        pick.push_back(j);
        const auto it = std::find(cand[size_t(i)].begin(), cand[size_t(i)].end(), j);
        if (it != cand[size_t(i)].end()) {
          xs.col(i) = cvec[size_t(i)].col(it - cand[size_t(i)].begin());
        } else {
          if (!vec(i, j, v)) return false;
          xs.col(i) = v;
        }
      }
      x = std::move(xs);
    }
    for (Eigen::Index i = 0; i < m; ++i) out.roots(i, k) = values(pick[size_t(i)]);
    ++out.full_points;
    out.doubts.push_back({k, branch, why});
    rfull = rf;
    rmax[size_t(k)] = rf;
    return true;
  };
  MatrixXd Y, Xr;  // real parts | imaginary parts, n x 2m
  MatrixXd Hc, As;
  VectorXcd y;
  VectorXcd lam;
  Eigen::RealSchur<MatrixXd> rs;
  for (Eigen::Index k = 0; k < np; ++k) {
    const MatrixXd A = system(out.conditions[size_t(k)]);
    if (k == 0) {
      n = A.rows();
      ASE_THROW_UNLESS(n >= 1 && A.cols() == n, where << ": argument 'system' must return a square matrix with at least "
                                                         "one row; found "
                                                      << A.rows() << " x " << A.cols() << " at V = " << V(0));
    }
    ASE_THROW_UNLESS(A.rows() == A.cols() && A.rows() == n,
                     where << ": argument 'system' must return square matrices of one size; found "
                           << A.rows() << " x " << A.cols() << " at V = " << V(k) << " and " << n
                           << " states at V = " << V(0));
    if (!A.allFinite()) return fail(Status::not_finite, "the system matrix is not finite", k);
    // the Hessenberg form of A / max|a_ij| (RealSchur's scaling: the same Schur form as
    // Eigen::EigenSolver's at a full point)
    double scale = n > 0 ? A.cwiseAbs().maxCoeff() : 1.0;
    if (!(scale > 0)) scale = 1.0;
    As = A / scale;
    hd.compute(As);
    Hc = hd.matrixH();
    H = Hc;
    const double normH = H.norm();
    Eigen::Index bad = -1;
    DoubtReason why = DoubtReason::first_point;
    if (k > 0) {
      // continuation of every branch on the Hessenberg form
      Xr.resize(n, 2 * m);
      Xr.leftCols(m) = x.real();
      Xr.rightCols(m) = x.imag();
      Y.noalias() = hd.matrixQ().adjoint() * Xr;
      lam.resize(m);
      for (Eigen::Index i = 0; i < m && bad < 0; ++i) {
        cd pred = out.roots(i, k - 1);
        double s = 0.0;  // the last step, scaled to this interval
        if (k >= 3) {    // quadratic through the last three points (Lagrange)
          const double v0 = V(k - 3), v1 = V(k - 2), v2 = V(k - 1), v = V(k);
          const cd l0 = out.roots(i, k - 3), l1 = out.roots(i, k - 2), l2 = out.roots(i, k - 1);
          pred = l0 * ((v - v1) * (v - v2) / ((v0 - v1) * (v0 - v2))) +
                 l1 * ((v - v0) * (v - v2) / ((v1 - v0) * (v1 - v2))) +
                 l2 * ((v - v0) * (v - v1) / ((v2 - v0) * (v2 - v1)));
        } else if (k == 2) {
          pred += (V(k) - V(k - 1)) / (V(k - 1) - V(k - 2)) * (out.roots(i, k - 1) - out.roots(i, k - 2));
        }
        if (k >= 2) s = std::abs(out.roots(i, k - 1) - out.roots(i, k - 2)) * (V(k) - V(k - 1)) / (V(k - 1) - V(k - 2));
        y.resize(n);
        y.real() = Y.col(i);
        y.imag() = Y.col(m + i);
        cd l = pred / scale;
        const Status st = continue_root(H, normH, pred / scale, y, l, co, lu, out.factorizations);
        l *= scale;
        if (st != Status::ok) {
          bad = i;
          why = st == Status::not_finite ? DoubtReason::not_finite : DoubtReason::not_converged;
          break;
        }
        if (k >= 2 && std::abs(l - pred) > co.step_tol * (s + 1e-8 * std::abs(l))) {
          bad = i;
          why = DoubtReason::large_step;
          break;
        }
        for (Eigen::Index j = 0; j < i; ++j)
          if (std::abs(l - lam(j)) <= co.coalescence_tol * std::max(std::abs(l), std::abs(lam(j)))) {
            bad = i;
            why = DoubtReason::coalescence;
          }
        if (bad >= 0) break;
        lam(i) = l;
        Y.col(i) = y.real();
        Y.col(m + i) = y.imag();
      }
      if (bad < 0) {
        Xr.noalias() = hd.matrixQ() * Y;
        MatrixXcd xn(n, m);
        xn.real() = Xr.leftCols(m);
        xn.imag() = Xr.rightCols(m);
        for (Eigen::Index i = 0; i < m && bad < 0; ++i)
          if (mac(x.col(i), xn.col(i), options.tracking.correlation_rows) < co.mac_min) {
            bad = i;
            why = DoubtReason::low_mac;
          }
        if (bad < 0) {
          x = std::move(xn);
          out.roots.col(k) = lam;
          rmax[size_t(k)] = std::max(rfull, lam.cwiseAbs().maxCoeff());
        }
      }
    }
    if (k == 0 || bad >= 0) {
      // full point: eigenvalues from the real Schur form of this Hessenberg matrix, the
      // vectors of the candidate roots by inverse iteration from the branch's previous
      // vector; Eigen::EigenSolver with vectors if that fails
      bool done = false;
      rs.computeFromHessenberg(Hc, Hc, false);
      if (rs.info() == Eigen::Success) {
        const MatrixXd& T = rs.matrixT();
        VectorXcd values(n);
        for (Eigen::Index j = 0; j < n; ++j) {
          if (j + 1 < n && T(j + 1, j) != 0.0) {  // a 2 x 2 block: (a + d)/2 ± sqrt(((a - d)/2)² + bc)
            const double h = 0.5 * (T(j, j) - T(j + 1, j + 1)), mid = 0.5 * (T(j, j) + T(j + 1, j + 1));
            const cd root = std::sqrt(cd(h * h + T(j, j + 1) * T(j + 1, j), 0.0));
            values(j) = scale * (mid + root);
            values(j + 1) = scale * (mid - root);
            if (values(j).imag() < values(j + 1).imag()) std::swap(values(j), values(j + 1));
            ++j;
          } else {
            values(j) = scale * T(j, j);
          }
        }
        if (values.allFinite()) {
          const auto vec = [&](Eigen::Index i, Eigen::Index j, VectorXcd& v) {
            VectorXcd z(n);
            if (i >= 0) {
              z.real() = Y.col(i);
              z.imag() = Y.col(m + i);
            }
            if (i < 0 || !(z.norm() > 0)) z.setOnes();
            cd l = values(j) / scale;
            if (continue_root(H, normH, values(j) / scale, z, l, co, lu, out.factorizations) != Status::ok) return false;
            MatrixXd zr(n, 2);
            zr.col(0) = z.real();
            zr.col(1) = z.imag();
            const MatrixXd w = hd.matrixQ() * zr;
            v.resize(n);
            v.real() = w.col(0);
            v.imag() = w.col(1);
            v /= v.norm();
            return true;
          };
          done = place(k, bad < 0 ? 0 : bad, why, values, vec);
        }
      }
      if (!done) {
        Roots r;
        roots_of(A, es, r, true);
        if (r.status != Status::ok) return fail(r.status, "eigenvalues failed", k);
        const auto vec = [&](Eigen::Index, Eigen::Index j, VectorXcd& v) {
          v = r.vectors.col(j);
          return true;
        };
        if (!place(k, bad < 0 ? 0 : bad, why, r.values, vec))
          return fail(Status::not_converged, "eigenvalues failed", k);
      }
    }
    if (keep) X[size_t(k)] = x;
  }
  out.vector_points = out.full_points;
  if (options.keep_vectors) out.vectors = X;
  out.damping.resize(m, np);
  for (Eigen::Index k = 0; k < np; ++k)
    for (Eigen::Index i = 0; i < m; ++i) out.damping(i, k) = damping(out.roots(i, k));
  std::vector<PendingCrossing> pending;
  find_crossings(out.roots, V, rmax, sweep, options, out.crossings, pending);
  if (options.refine) {
    const int nt = int(std::max<Eigen::Index>(1, std::min<Eigen::Index>(options.threads, Eigen::Index(pending.size()))));
    parallel_for(Eigen::Index(pending.size()), nt, [&](Eigen::Index q, int) {
      Crossing& c = out.crossings[size_t(q)];
      const Eigen::Index i = c.branch, k = c.point, last_k = pending[size_t(q)].last_k;
      refine_crossing(system, sweep, options, X[size_t(last_k)].col(i), V(last_k), V(k), out.roots(i, last_k),
                      out.roots(i, k), pending[size_t(q)].divergence, c);
    });
  }
  std::stable_sort(out.crossings.begin(), out.crossings.end(),
                   [](const Crossing& a, const Crossing& b) { return a.speed() < b.speed(); });
  if (out.crossings.empty()) out.status = Status::no_crossing;
  return out;
}

}  // namespace detail

/// \brief Flutter-boundary sweep of selected branches only (the flutter-relevant ones,
/// e.g. the m lowest frequencies), by continuation (see the file comment).
///
/// What is reported: roots (m x n_points, row i = tracked branch i: first the
/// selection.lowest roots of lowest frequency at the first velocity in increasing
/// frequency, then one per seed), damping, the crossings of these branches found and
/// refined exactly as flutter_sweep() does (Crossing::branch is the row here), the
/// vectors of the tracked branches (A basis, unit norm) with keep_vectors, and how the
/// sweep went: full_points (full eigen-decompositions, the first velocity included),
/// doubts (the point, the first doubtful branch and the reason for each), factorizations.
///
/// What is not: the untracked branches are not watched. A crossing of a root that was
/// not selected at the first velocity is not found, and a tracked branch is followed
/// only as long as it stays itself (a branch that hands its identity to an untracked
/// one at a coalescence is assigned by the tracking cost at a full decomposition, as in
/// flutter_sweep()). The neutral band zero_tol uses, at continued points, the larger
/// of the tracked |λ| and the spectral radius of the last full decomposition instead of
/// the spectral radius. options.threads runs the refinements in parallel; the
/// continuation itself is serial (each point starts from the previous one).
///
/// \param system callable `FlightCondition -> Eigen::MatrixXd` (A_ae of (4.5) or Ā_v of (4.33));
///        safe to call from several threads at once when options.threads > 1 (refinements)
/// \param sweep the case (velocities, n_dev, density/Mach)
/// \param selection the branches (at least one; lowest <= the oscillatory roots at V_0)
/// \param options the sweep options of flutter_sweep() (tracking cost, neutral bands,
///        refinement; `vectors`, `ambiguity` and `track` do not apply)
/// \param continuation the iteration and doubt thresholds
/// \return status not_finite (a non-finite system matrix) or not_converged (a full
///         decomposition failed) with roots empty and a message naming V; no_crossing if none
template <class System>
BranchSweep flutter_sweep_branches(System&& system, const SweepCase& sweep, const BranchSelection& selection,
                                   const SweepOptions& options = {}, const ContinuationOptions& continuation = {}) {
  using MatrixXd = ase::detail::dependent<System, Eigen::MatrixXd>;
  const std::function<MatrixXd(const FlightCondition&)> erased =
      [&system](const FlightCondition& fc) -> MatrixXd { return system(fc); };
  return detail::flutter_sweep_branches_erased<>(erased, sweep, selection, options, continuation);
}

}  // namespace ase::flutter

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#if ASE_INSTANTIATE_FLUTTER_CONTINUATION
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::flutter {
ASE_INST_ BranchSweep detail::flutter_sweep_branches_erased<>(
    const std::function<Eigen::MatrixXd(const FlightCondition&)>&, const SweepCase&, const BranchSelection&,
    const SweepOptions&, const ContinuationOptions&);
}  // namespace ase::flutter
#undef ASE_INST_
#endif
