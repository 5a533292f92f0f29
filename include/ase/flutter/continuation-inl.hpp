#pragma once
/// \file continuation-inl.hpp
/// \brief Definitions of <ase/flutter/continuation.hpp> (core/config.hpp, `ASE_INLINE`).

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "ase/core/validate.hpp"
#include "ase/flutter/continuation.hpp"

namespace ase::flutter {

namespace detail {

ASE_INLINE Status continue_root(const RowMatrixXd& H, double normH, std::complex<double> sigma, Eigen::VectorXcd& y,
                     std::complex<double>& lambda, const ContinuationOptions& o, linalg::HessenbergLU& lu,
                     Eigen::Index& lus) {
  const double ny = y.norm();
  if (!(ny > 0) || !std::isfinite(ny)) return Status::not_finite;
  y /= ny;
  const Eigen::Index n = H.rows();
  Eigen::VectorXcd hy(n), z(n);
  Eigen::VectorXd yr(n), yi(n), hr(n), hi(n);
  for (int it = 0; it < o.max_iterations; ++it) {
    lu.factor(H, sigma);
    ++lus;
    lu.solve_in_place(y);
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
        lu.solve_in_place(z);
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

ASE_INLINE BranchSweep flutter_sweep_branches_erased(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                                          const SweepCase& sweep, const BranchSelection& selection,
                                          const SweepOptions& options, const ContinuationOptions& co) {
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
  const Eigen::VectorXd V = sweep_velocities(sweep.velocities, sweep.n_dev);
  BranchSweep out;
  out.loop = sweep.loop;
  const Eigen::Index np = V.size();
  for (Eigen::Index k = 0; k < np; ++k) {
    out.conditions.push_back(sweep.condition(V(k)));
    out.conditions.back().validate(where);
  }
  const bool keep = options.refine || options.keep_vectors;  // the tracked vectors of every point
  std::vector<Eigen::MatrixXcd> X(keep ? size_t(np) : 0);
  Eigen::MatrixXcd x;  // n x m: the tracked vectors of the last point (A basis, unit norm)
  std::vector<double> rmax(size_t(np), 0.0);
  Eigen::Index n = -1, m = 0;
  linalg::RealEigenSolver es;
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd;
  RowMatrixXd H;
  linalg::HessenbergLU lu;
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
  const auto place = [&](Eigen::Index k, Eigen::Index branch, DoubtReason why, const Eigen::VectorXcd& values,
                         const std::function<bool(Eigen::Index, Eigen::Index, Eigen::VectorXcd&)>& vec) -> bool {
    const double rf = std::max(values.cwiseAbs().maxCoeff(), 1e-300);
    std::vector<Eigen::Index> pick;
    Eigen::VectorXcd v;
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
      Eigen::MatrixXcd xs(n, m);
      for (Eigen::Index i = 0; i < m; ++i) {
        if (!vec(-1, pick[size_t(i)], v)) return false;
        xs.col(i) = v;
      }
      out.roots.resize(m, np);
      x = std::move(xs);
    } else {
      Eigen::VectorXcd pred = out.roots.col(k - 1);
      if (k >= 2) pred += (V(k) - V(k - 1)) / (V(k - 1) - V(k - 2)) * (out.roots.col(k - 1) - out.roots.col(k - 2));
      // candidates: each branch's nearest roots by the eigenvalue distance, with their
      // vectors as seen from the branch; the cost of tracking.hpp among them
      const Eigen::Index nc = std::min<Eigen::Index>(n, std::max<Eigen::Index>(co.candidates, 1));
      std::vector<Eigen::Index> order(static_cast<size_t>(n));
      std::vector<std::vector<Eigen::Index>> cand(static_cast<size_t>(m));
      std::vector<Eigen::MatrixXcd> cvec(static_cast<size_t>(m));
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
      Eigen::MatrixXd c = Eigen::MatrixXd::Zero(nu, nu);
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
      Eigen::MatrixXcd xs(n, m);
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
  Eigen::MatrixXd Y, Xr;  // real parts | imaginary parts, n x 2m
  Eigen::MatrixXd Hc, As;
  Eigen::VectorXcd y;
  Eigen::VectorXcd lam;
  Eigen::RealSchur<Eigen::MatrixXd> rs;
  for (Eigen::Index k = 0; k < np; ++k) {
    const Eigen::MatrixXd A = system(out.conditions[size_t(k)]);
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
        Eigen::MatrixXcd xn(n, m);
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
      // vector; linalg::RealEigenSolver with vectors if that fails
      bool done = false;
      rs.computeFromHessenberg(Hc, Hc, false);
      if (rs.info() == Eigen::Success) {
        const Eigen::MatrixXd& T = rs.matrixT();
        Eigen::VectorXcd values(n);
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
          const auto vec = [&](Eigen::Index i, Eigen::Index j, Eigen::VectorXcd& v) {
            Eigen::VectorXcd z(n);
            if (i >= 0) {
              z.real() = Y.col(i);
              z.imag() = Y.col(m + i);
            }
            if (i < 0 || !(z.norm() > 0)) z.setOnes();
            cd l = values(j) / scale;
            if (continue_root(H, normH, values(j) / scale, z, l, co, lu, out.factorizations) != Status::ok) return false;
            Eigen::MatrixXd zr(n, 2);
            zr.col(0) = z.real();
            zr.col(1) = z.imag();
            const Eigen::MatrixXd w = hd.matrixQ() * zr;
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
        const auto vec = [&](Eigen::Index, Eigen::Index j, Eigen::VectorXcd& v) {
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
  const auto start = [&](const Crossing& c, Eigen::Index last_k, Eigen::VectorXcd& xa) {
    xa = X[size_t(last_k)].col(c.branch);
    return true;
  };
  finish_sweep(where, system, sweep, options, V, rmax, options.threads, start, out);
  return out;
}

}  // namespace detail

}  // namespace ase::flutter
