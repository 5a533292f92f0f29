#pragma once
/// \file boundary-inl.hpp
/// \brief Definitions of <ase/flutter/boundary.hpp> (core/config.hpp, `ASE_INLINE`).

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include "ase/flutter/boundary.hpp"

namespace ase::flutter {

namespace detail {

ASE_INLINE void roots_of(const Eigen::MatrixXd& A, linalg::RealEigenSolver& es, Roots& r,
              bool vectors) {
  if (A.rows() != A.cols() || !A.allFinite()) {
    r.status = Status::not_finite;
    return;
  }
  es.compute(A, vectors);
  if (es.info() != Eigen::Success) {
    r.status = Status::not_converged;
    return;
  }
  r.values = es.eigenvalues();
  if (!vectors) {
    if (!r.values.allFinite()) r.status = Status::not_finite;
    return;
  }
  r.vectors = es.eigenvectors();
  for (Eigen::Index j = 0; j < r.vectors.cols(); ++j) {
    const double nrm = r.vectors.col(j).norm();
    if (nrm > 0) r.vectors.col(j) /= nrm;
  }
  if (!r.values.allFinite()) r.status = Status::not_finite;
}

ASE_INLINE int root_sign(std::complex<double> l, double rmax, const SweepOptions& o, bool& is_real,
                     bool rigid) {
  is_real = std::abs(l.imag()) <= o.real_tol * std::max(std::abs(l), rmax);
  // a rigid-body double zero root splits into ±sqrt(eps)-sized real or complex roots
  if (rigid && std::abs(l) <= o.zero_tol * rmax) return 0;
  if (!is_real && std::abs(l.real()) <= o.damping_tol * std::abs(l.imag())) return 0;
  if (l.real() == 0) return 0;
  return l.real() > 0 ? 1 : -1;
}

ASE_INLINE BracketOptions refine_options(const SweepOptions& o) {
  BracketOptions b;
  b.rel_tol = o.refine_tol;
  b.max_iter = o.refine_iterations;
  return b;
}

ASE_INLINE bool quadratic_at_zero(const double z[3], const double y[3], double& out) {
  const double d = (z[2] - z[1]) * (z[2] - z[0]) * (z[1] - z[0]);
  if (!(std::abs(d) > 0) || !std::isfinite(d)) return false;
  out = (y[0] * z[1] * z[2] * (z[2] - z[1]) - y[1] * z[0] * z[2] * (z[2] - z[0]) +
         y[2] * z[0] * z[1] * (z[1] - z[0])) /
        d;
  return std::isfinite(out);
}

}  // namespace detail

ASE_INLINE bool interpolate_crossing(const double V[3], const std::complex<double> lambda[3],
                                 double& Vf, double& wf) {
  const double z[3] = {lambda[0].real(), lambda[1].real(), lambda[2].real()};
  const double w[3] = {std::abs(lambda[0].imag()), std::abs(lambda[1].imag()),
                       std::abs(lambda[2].imag())};
  return detail::quadratic_at_zero(z, V, Vf) && detail::quadratic_at_zero(z, w, wf);
}

namespace detail {

ASE_INLINE bool vectors_in_order(const Eigen::MatrixXd& A,
                      const Eigen::VectorXcd& values,
                      linalg::RealEigenSolver& es, Eigen::MatrixXcd& vectors) {
  Roots r;
  roots_of(A, es, r, true);
  if (r.status != Status::ok || r.values.size() != values.size()) return false;
  if ((r.values.array() == values.array()).all()) {
    vectors = std::move(r.vectors);
    return true;
  }
  const Eigen::Index n = values.size();
  Eigen::MatrixXd d(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) d(i, j) = std::abs(values(i) - r.values(j));
  const std::vector<Eigen::Index> m = assignment(d);
  vectors.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i) vectors.col(i) = r.vectors.col(m[size_t(i)]);
  return true;
}

ASE_INLINE void refine_crossing(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                     const SweepCase& sweep, const SweepOptions& options,
                     const Eigen::VectorXcd& xa,
                     double va, double vb, std::complex<double> la, std::complex<double> lb,
                     bool divergence, Crossing& c) {
  // Illinois on Re λ of the branch between va and vb; the branch's root at a trial
  // velocity is the root nearest the root interpolated between the bracket ends and
  // best correlated with the branch's vector there. The ends and the branch's root at
  // each are kept by BracketEnds (core/bracketing.hpp) in step with the root finder.
  BracketEnds<double, std::complex<double>> ends;
  ends.a = va;
  ends.b = vb;
  ends.at_a = la;
  ends.at_b = lb;
  ends.x = va;
  linalg::RealEigenSolver es;
  const double fa = la.real(), fb = lb.real();
  const auto re_branch = [&](double vm) {
    ends.x = vm;
    es.compute(system(sweep.condition(vm)), true);
    if (es.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
    const double t = (vm - ends.a) / (ends.b - ends.a);
    const std::complex<double> pred = ends.at_a + t * (ends.at_b - ends.at_a);
    const Eigen::VectorXcd ev = es.eigenvalues();
    const Eigen::MatrixXcd evec = es.eigenvectors();
    Eigen::Index jbest = 0;
    double dbest = std::numeric_limits<double>::infinity();
    const double s0 = std::max(options.tracking.scale_floor * ev.cwiseAbs().maxCoeff(), 1e-300);
    for (Eigen::Index j = 0; j < ev.size(); ++j) {
      // a divergence: distance to the real prediction (an end may be a pair about to
      // meet the real axis) on the scale of the root's change over the bracket, so that
      // the other real root of the pair is far; the correlation keeps other roots near
      // zero (rigid body) out
      const double dist =
          divergence ? std::abs(ev(j) - pred.real()) / (std::abs(ends.at_b - ends.at_a) + s0)
                     : std::abs(ev(j) - pred) / (std::abs(pred) + std::abs(ev(j)) + s0);
      const double d =
          dist + options.tracking.vector_weight * (1.0 - mac(xa, evec.col(j), options.tracking.correlation_rows));
      if (d < dbest) {
        dbest = d;
        jbest = j;
      }
    }
    ends.at_x = ev(jbest);
    return ends.at_x.real();
  };
  const BracketRoot<double> r =
      illinois_root(re_branch, va, vb, fa, fb, detail::refine_options(options), ends);
  const std::complex<double> lm = ends.at_x;
  c.refine_status = r.status;
  if (r.status == Status::ok) {
    c.velocity_refined = r.x;
    c.frequency_refined = divergence ? 0.0 : std::abs(lm.imag());
    c.condition = sweep.condition(r.x);
  }
}

ASE_INLINE void find_crossings(const Eigen::MatrixXcd& roots, const Eigen::VectorXd& V, const std::vector<double>& rmax,
                    const SweepCase& sweep, const SweepOptions& options, std::vector<Crossing>& crossings,
                    std::vector<PendingCrossing>& pending) {
  const Eigen::Index n = roots.rows(), np = roots.cols();
  // rigid[i]: points 0..rigid[i]-1 of branch i lie in the zero band (a rigid-body root)
  std::vector<Eigen::Index> rigid(static_cast<size_t>(n), 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Index k = 0;
    while (k < np && std::abs(roots(i, k)) <= options.zero_tol * rmax[size_t(k)]) ++k;
    rigid[size_t(i)] = k;
  }
  const auto sign_at = [&](Eigen::Index i, Eigen::Index k, bool& is_real) {
    return detail::root_sign(roots(i, k), rmax[size_t(k)], options, is_real, k < rigid[size_t(i)]);
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const SignScan scan = sign_changes(np, [&](Eigen::Index k) {
      bool is_real = false;
      return SampleSign(sign_at(i, k, is_real));
    });
    for (const SignChange& ch : scan.changes) {
      const Eigen::Index k = ch.hi, last_k = ch.lo;
      const std::complex<double> lk = roots(i, k), lj = roots(i, last_k);
      bool real_k = false, real_j = false;
      const int sk = sign_at(i, k, real_k), sj = sign_at(i, last_k, real_j);
      bool divergence = real_k && real_j;
      bool report = divergence || (!real_k && !real_j && lk.imag() > 0);
      if (real_k != real_j) {
        const Eigen::Index kc = real_k ? last_k : k;  // the complex end
        const std::complex<double> target = std::conj(roots(i, kc));
        Eigen::Index partner = -1;
        double best = std::numeric_limits<double>::infinity();
        for (Eigen::Index p = 0; p < n; ++p) {
          const double d = std::abs(roots(p, kc) - target);
          if (p != i && d < best) {
            best = d;
            partner = p;
          }
        }
        bool pr = false;
        const bool both = partner >= 0 && sign_at(partner, last_k, pr) == sj && sign_at(partner, k, pr) == sk;
        divergence = !both;
        report = divergence || roots(i, kc).imag() > 0;
      }
      if (!report) continue;
      Crossing c;
      c.kind = divergence ? CrossingKind::divergence : CrossingKind::flutter;
      c.onset = ch.rising;
      c.loop = sweep.loop;
      c.branch = i;
      c.point = k;
      // (5.20)-(5.23) on the points k-2, k-1, k of the branch (a divergence: all three real,
      // Re λ of a pair has a kink where it meets the real axis)
      bool ok = false;
      if (k >= 2) {
        const double Vs[3] = {V(k - 2), V(k - 1), V(k)};
        const std::complex<double> ls[3] = {roots(i, k - 2), roots(i, k - 1), lk};
        bool all_real = true;
        for (int m = 0; m < 3; ++m)
          all_real = all_real && std::abs(ls[m].imag()) <=
                                     options.real_tol * std::max(std::abs(ls[m]), rmax[size_t(k - 2 + m)]);
        double vf = 0, wf = 0;
        ok = (!divergence || all_real) && interpolate_crossing(Vs, ls, vf, wf) && vf >= V(last_k) &&
             vf <= V(k);
        if (ok) {
          c.velocity = vf;
          c.frequency = divergence ? 0.0 : wf;
        }
      }
      if (!ok) {
        const double t = lj.real() / (lj.real() - lk.real());
        c.velocity = V(last_k) + t * (V(k) - V(last_k));
        c.frequency = divergence
                          ? 0.0
                          : std::abs(lj.imag()) + t * (std::abs(lk.imag()) - std::abs(lj.imag()));
        c.quadratic = false;
      }
      c.condition = sweep.condition(c.velocity);
      crossings.push_back(c);
      pending.push_back({last_k, divergence});
    }
  }
}

ASE_INLINE void finish_sweep(const char* where,
                             const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                             const SweepCase& sweep, const SweepOptions& options, const Eigen::VectorXd& V,
                             const std::vector<double>& rmax, int threads, const SweepStart& start,
                             FlutterSweep& out) {
  const Eigen::Index n = out.roots.rows(), np = out.roots.cols();
  out.damping.resize(n, np);
  for (Eigen::Index k = 0; k < np; ++k)
    for (Eigen::Index i = 0; i < n; ++i) out.damping(i, k) = damping(out.roots(i, k));
  std::vector<PendingCrossing> pending;
  find_crossings(out.roots, V, rmax, sweep, options, out.crossings, pending);
  if (options.refine)
    parallel_for(Eigen::Index(pending.size()), threads, [&](Eigen::Index q, int) {
      Crossing& c = out.crossings[size_t(q)];
      const Eigen::Index i = c.branch, k = c.point, last_k = pending[size_t(q)].last_k;
      Eigen::VectorXcd xa;
      if (!start(c, last_k, xa)) {
        c.refine_status = Status::not_converged;
        return;
      }
      refine_crossing(system, sweep, options, xa, V(last_k), V(k), out.roots(i, last_k), out.roots(i, k),
                      pending[size_t(q)].divergence, c);
    });
  std::stable_sort(out.crossings.begin(), out.crossings.end(),
                   [](const Crossing& a, const Crossing& b) { return a.speed() < b.speed(); });
  if (out.crossings.empty()) {
    out.status = Status::no_crossing;
    out.message = std::string(where) + ": no crossing of the imaginary axis for V in [" +
                  std::to_string(V(0)) + ", " + std::to_string(V(V.size() - 1)) + "]";
  }
}

ASE_INLINE FlutterSweep flutter_sweep_erased(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                                  const SweepCase& sweep, const SweepOptions& options) {
  const char* where = "ase::flutter::flutter_sweep";
  ASE_THROW_UNLESS(options.threads >= 1,
                   where << ": argument 'options.threads' must be >= 1; found " << options.threads);
  const Eigen::VectorXd V = sweep_velocities(sweep.velocities, sweep.n_dev);
  FlutterSweep out;
  out.loop = sweep.loop;
  const Eigen::Index np = V.size();
  for (Eigen::Index k = 0; k < np; ++k) {
    out.conditions.push_back(sweep.condition(V(k)));
    out.conditions.back().validate(where);
  }
  ASE_THROW_UNLESS(options.ambiguity > 0 && options.ambiguity < 1,
                   where << ": argument 'options.ambiguity' must be in (0, 1); found " << options.ambiguity);
  const bool use_vec = options.track && options.tracking.vector_weight > 0;
  // values only in the workers, vectors where the eigenvalue-only order is in doubt
  const bool lazy = use_vec && options.vectors == SweepVectors::when_ambiguous && !options.keep_vectors;
  const bool pairs = use_vec && !lazy;  // correlations of consecutive points in the workers
  const int nt = int(std::max<Eigen::Index>(1, std::min<Eigen::Index>(options.threads, np)));
  std::vector<Roots> R(static_cast<size_t>(np));
  std::vector<linalg::RealEigenSolver> solvers(static_cast<size_t>(nt));
  // ends[k]: how many of the points k-1, k are decomposed; ready[k]: point k can be ordered
  std::vector<std::atomic<int>> ends(static_cast<size_t>(np));
  std::vector<std::atomic<bool>> ready(static_cast<size_t>(np));
  for (Eigen::Index k = 0; k < np; ++k) {
    ends[size_t(k)] = 0;
    ready[size_t(k)] = false;
  }
  std::vector<Eigen::MatrixXd> corr(static_cast<size_t>(np));  // raw columns k-1 x k, freed once used
  std::vector<std::vector<Eigen::Index>> perms(static_cast<size_t>(np));
  std::mutex order_mutex;
  std::atomic<Eigen::Index> ordered{0};
  std::atomic<bool> order_failed{false};
  Eigen::Index n = -1;
  // when_ambiguous: vectors of the points where needed, in the order of R's values
  std::vector<Eigen::MatrixXcd> lazy_vec(lazy ? static_cast<size_t>(np) : 0);
  linalg::RealEigenSolver order_es;
  const auto lazy_vectors = [&](Eigen::Index k) -> const Eigen::MatrixXcd& {
    Eigen::MatrixXcd& v = lazy_vec[size_t(k)];
    if (v.size() == 0) {
      ++out.vector_points;
      if (!vectors_in_order(system(out.conditions[size_t(k)]), R[size_t(k)].values, order_es, v))
        v.resize(0, 0);
    }
    return v;
  };
  // some branch's cost to its root, or some root's cost to its branch, is not clearly
  // below the next-nearest
  const auto ambiguous = [&](const Eigen::MatrixXd& c, const std::vector<Eigen::Index>& p) {
    const double a = options.ambiguity;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index j0 = p[size_t(i)];
      const double d = c(i, j0);
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != j0 && d >= a * c(i, j)) return true;
      for (Eigen::Index i2 = 0; i2 < n; ++i2)
        if (i2 != i && d >= a * c(i2, j0)) return true;
    }
    return false;
  };
  // --- branch order of point k (serial: each step uses the previous two)
  const auto order_point = [&](Eigen::Index k) {
    const Roots& r = R[size_t(k)];
    if (k == 0) n = r.values.size();
    if (r.status != Status::ok || r.values.size() != n) return false;
    if (k == 0) out.roots.resize(n, np);
    std::vector<Eigen::Index> perm(static_cast<size_t>(n));
    if (k == 0 || !options.track) {
      for (Eigen::Index i = 0; i < n; ++i) perm[size_t(i)] = i;
      std::stable_sort(perm.begin(), perm.end(), [&](Eigen::Index a, Eigen::Index b) {
        if (r.values(a).imag() != r.values(b).imag()) return r.values(a).imag() > r.values(b).imag();
        return r.values(a).real() > r.values(b).real();
      });
    } else {
      Eigen::VectorXcd pred = out.roots.col(k - 1);
      if (k >= 2) {
        const double t = (V(k) - V(k - 1)) / (V(k - 1) - V(k - 2));
        pred += t * (out.roots.col(k - 1) - out.roots.col(k - 2));
      }
      Eigen::MatrixXd c;  // MAC of branch i (previous point) with root j
      if (lazy) {
        const Eigen::MatrixXd c0 = branch_cost_mac(pred, c, r.values, options.tracking);
        perm = assignment(c0);
        if (ambiguous(c0, perm)) {
          const Eigen::MatrixXcd &va = lazy_vectors(k - 1), &vb = lazy_vectors(k);
          if (va.size() > 0 && vb.size() > 0) corr[size_t(k)] = mac_matrix(va, vb, options.tracking.correlation_rows);
        }
        if (k >= 2) lazy_vec[size_t(k - 2)] = Eigen::MatrixXcd();
      }
      if (corr[size_t(k)].size() > 0) {
        const std::vector<Eigen::Index>& prev = perms[size_t(k - 1)];
        c.resize(n, n);
        for (Eigen::Index i = 0; i < n; ++i) c.row(i) = corr[size_t(k)].row(prev[size_t(i)]);
      }
      if (!lazy || c.size() > 0) perm = assignment(branch_cost_mac(pred, c, r.values, options.tracking));
    }
    corr[size_t(k)] = Eigen::MatrixXd();
    // both correlations of point k-1 are done: its vectors are needed only to refine
    // crossings or to be kept (at 410 states, 200 points hold 0.5 GB of vectors)
    if (k >= 1 && !options.keep_vectors && !options.refine) R[size_t(k - 1)].vectors = Eigen::MatrixXcd();
    for (Eigen::Index i = 0; i < n; ++i) out.roots(i, k) = r.values(perm[size_t(i)]);
    perms[size_t(k)] = std::move(perm);
    return true;
  };
  // order every ready point, in point order, unless another thread is doing so (a worker
  // does not wait: the lock's owner, or the final pass after the join, orders the point)
  const auto advance = [&](bool wait) {
    std::unique_lock<std::mutex> lock(order_mutex, std::defer_lock);
    if (wait) lock.lock();
    else if (!lock.try_lock()) return;
    Eigen::Index k = ordered.load();
    while (!order_failed.load() && k < np && ready[size_t(k)].load()) {
      if (!order_point(k)) order_failed = true;
      else ordered = ++k;
    }
  };
  // pair (k-1, k) once both are decomposed: correlations, then point k is ready
  const auto pair_done = [&](Eigen::Index k) {
    const Roots &a = R[size_t(k - 1)], &b = R[size_t(k)];
    if (a.status == Status::ok && b.status == Status::ok &&
        a.vectors.rows() == b.vectors.rows())
      corr[size_t(k)] = mac_matrix(a.vectors, b.vectors, options.tracking.correlation_rows);
    ready[size_t(k)] = true;
  };
  parallel_for(np, nt, [&](Eigen::Index k, int w) {
    roots_of(system(out.conditions[size_t(k)]), solvers[size_t(w)], R[size_t(k)], !lazy);
    if (k == 0 || !pairs) {
      ready[size_t(k)] = true;
    } else if (ends[size_t(k)].fetch_add(1) == 1) {
      pair_done(k);
    }
    if (pairs && k + 1 < np && ends[size_t(k + 1)].fetch_add(1) == 1) pair_done(k + 1);
    advance(false);
  });
  for (Eigen::Index k = 0; k < np; ++k) {
    if (R[size_t(k)].status != Status::ok) {
      out.status = R[size_t(k)].status;
      out.message = std::string(where) + ": eigenvalues failed (" + to_string(out.status) +
                    ") at V = " + std::to_string(V(k));
      out.roots.resize(0, 0);
      return out;
    }
    ASE_THROW_UNLESS(R[size_t(k)].values.size() == R[0].values.size(),
                     where << ": argument 'system' must return matrices of one size; found "
                           << R[size_t(k)].values.size() << " states at V = " << V(k)
                           << " and " << R[0].values.size() << " at V = " << V(0));
  }
  advance(true);  // the points no worker got to order
  ASE_THROW_UNLESS(!order_failed && ordered == np, where << ": internal error: " << ordered
                                                         << " of " << np << " points ordered");
  if (!lazy && use_vec) out.vector_points = np;
  if (options.keep_vectors) {
    out.vectors.resize(size_t(np));
    parallel_for(np, nt, [&](Eigen::Index k, int) {
      const Roots& r = R[size_t(k)];
      Eigen::MatrixXcd& vec = out.vectors[size_t(k)];
      vec.resize(n, n);
      for (Eigen::Index i = 0; i < n; ++i) vec.col(i) = r.vectors.col(perms[size_t(k)][size_t(i)]);
    });
  }
  // --- crossings: a change of the last definite sign of Re λ along a branch
  std::vector<double> rmax(static_cast<size_t>(np));
  for (Eigen::Index k = 0; k < np; ++k)
    rmax[size_t(k)] = std::max(out.roots.col(k).cwiseAbs().maxCoeff(), 1e-300);
  // --- refinement from the branch's vector at the last point before the crossing
  const auto start = [&](const Crossing& c, Eigen::Index last_k, Eigen::VectorXcd& xa) {
    Eigen::MatrixXcd lv;  // values-only points: the vectors of last_k, computed here
    if (R[size_t(last_k)].vectors.cols() != n) {
      linalg::RealEigenSolver es;
      if (!vectors_in_order(system(out.conditions[size_t(last_k)]), R[size_t(last_k)].values, es, lv)) return false;
    }
    const Eigen::MatrixXcd& vl = lv.size() > 0 ? lv : R[size_t(last_k)].vectors;
    xa = vl.col(perms[size_t(last_k)][size_t(c.branch)]);
    return true;
  };
  finish_sweep(where, system, sweep, options, V, rmax, nt, start, out);
  return out;
}

}  // namespace detail

}  // namespace ase::flutter
