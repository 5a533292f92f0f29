#pragma once
/// \file boundary.hpp
/// \brief Flutter boundary, Section 5.3: a sweep of major velocities with n_dev
/// subdivisions (5.19), robust branch tracking (tracking.hpp), detection of
/// every crossing of the imaginary axis (flutter: complex pair; divergence:
/// real root) and the quadratic interpolation (5.20)-(5.24) of each crossing,
/// optionally refined by a bracketed secant iteration on the tracked branch.
/// The roots of all velocities, the eigenvector correlations of consecutive points
/// and the crossing refinements are computed in parallel (std::thread); the branch
/// order, an O(n²) step per point, advances as points complete. The result does not
/// depend on the thread count. SweepVectors::when_ambiguous decomposes with
/// eigenvalues only and computes eigenvectors only where the order is in doubt.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "ase/core/bracketing.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/flutter/roots.hpp"
#include "ase/flutter/tracking.hpp"
#include "ase/core/flight_condition.hpp"

namespace ase::flutter {

/// \brief One Mach-density case of a flutter-boundary sweep.
struct SweepCase {
  Eigen::VectorXd velocities;  ///< n_vel major velocities V_m, strictly increasing, > 0
  int n_dev = 1;               ///< equal intervals between consecutive major velocities (5.19)
  double density = 0.0;        ///< ρ of the case (unless density_at is set)
  double mach = 0.0;           ///< Mach number of the case (unless mach_at is set)
  double semichord = 1.0;      ///< reference semichord b, copied into each FlightCondition
  /// Matched-point option: ρ(V) per velocity (e.g. a standard atmosphere at fixed Mach).
  std::function<double(double)> density_at;
  /// Matched-point option: Mach(V) per velocity (e.g. at fixed altitude).
  std::function<double(double)> mach_at;
  Loop loop = Loop::open;      ///< recorded in every crossing

  /// \brief The flight condition at velocity V (density and Mach matched if requested).
  FlightCondition condition(double V) const {
    FlightCondition c;
    c.velocity = V;
    c.density = density_at ? density_at(V) : density;
    c.mach = mach_at ? mach_at(V) : mach;
    c.semichord = semichord;
    return c;
  }
};

/// \brief The velocities of the sweep, Eq. (5.19) with V_m for q_m (a known
/// typo): \f$ V = V_m + (V_{m+1} - V_m)(k-1)/n_{dev} \f$, k = 1..n_dev, plus the last V.
inline Eigen::VectorXd sweep_velocities(const Eigen::VectorXd& major, int n_dev) {
  const char* where = "ase::flutter::sweep_velocities";
  ASE_THROW_UNLESS(major.size() >= 1,
                   where << ": argument 'velocities' must hold at least one velocity; found none");
  validate::finite(where, "velocities", major);
  validate::strictly_increasing(where, "velocities", major);
  ASE_THROW_UNLESS(major(0) > 0, where << ": argument 'velocities' must be positive; found V[0] = "
                                       << major(0));
  ASE_THROW_UNLESS(n_dev >= 1, where << ": argument 'n_dev' must be >= 1; found " << n_dev);
  const Eigen::Index nv = major.size();
  Eigen::VectorXd v((nv - 1) * n_dev + 1);
  Eigen::Index c = 0;
  for (Eigen::Index m = 0; m + 1 < nv; ++m)
    for (int k = 1; k <= n_dev; ++k)
      v(c++) = major(m) + (major(m + 1) - major(m)) / n_dev * (k - 1);
  v(c) = major(nv - 1);
  return v;
}

/// \brief Kind of a crossing of the imaginary axis.
enum class CrossingKind {
  flutter,    ///< a complex pair crosses (oscillatory instability)
  divergence  ///< a real root crosses zero (static instability)
};

/// \brief Short name of a CrossingKind.
inline const char* to_string(CrossingKind k) noexcept {
  return k == CrossingKind::flutter ? "flutter" : "divergence";
}

/// \brief One crossing of the imaginary axis by a tracked branch.
struct Crossing {
  CrossingKind kind = CrossingKind::flutter;  ///< flutter or divergence
  bool onset = true;          ///< true: stable -> unstable; false: the branch re-stabilizes
  Loop loop = Loop::open;     ///< open-loop plant or closed loop
  Eigen::Index branch = 0;    ///< branch index (row of FlutterSweep::roots)
  Eigen::Index point = 0;     ///< first sweep point beyond the crossing (k of (5.20))
  double velocity = 0.0;      ///< V_f by quadratic interpolation (5.21)/(5.23)
  double frequency = 0.0;     ///< ω_f (rad/s) by (5.22)/(5.24) with the denominator of (5.23); 0 for divergence
  bool quadratic = true;      ///< false: linear interpolation was used (fewer than 3 points, or
                              ///< the quadratic left the bracketing interval)
  double velocity_refined = 0.0;   ///< V_f from the bracketed secant on the branch (if refined)
  double frequency_refined = 0.0;  ///< ω_f there
  /// ok if refined; no_crossing if not requested; not_converged (refine_iterations
  /// reached) or not_finite (an eigen-solve failed) if refinement failed
  Status refine_status = Status::no_crossing;
  FlightCondition condition;  ///< the flight condition at the (refined if available) V_f

  /// The best available flutter/divergence speed (refined if refinement succeeded).
  double speed() const noexcept { return refine_status == Status::ok ? velocity_refined : velocity; }
  /// The best available frequency, rad/s.
  double omega() const noexcept {
    return refine_status == Status::ok ? frequency_refined : frequency;
  }
};

/// \brief Where flutter_sweep() computes eigenvectors for the branch tracking.
enum class SweepVectors {
  every_point,    ///< at every point (the reference: the cost always has the MAC term)
  when_ambiguous  ///< eigenvalues only, vectors only at the points (and their predecessors)
                  ///< where the eigenvalue-only assignment is in doubt (see ambiguity)
};

/// \brief Options of flutter_sweep().
struct SweepOptions {
  int threads = 1;                 ///< threads for the root computations (>= 1); results identical
  bool track = true;               ///< false: index-based branches (roots sorted by Im, Re) for comparison
  TrackingOptions tracking;        ///< branch-cost options
  /// A complex root is neutral (no sign) while |Re λ| <= damping_tol |Im λ|: uncoupled
  /// modes with round-off damping never produce a crossing.
  double damping_tol = 1e-8;
  /// A root is neutral while |λ| <= zero_tol * max|λ| on a branch that has stayed in
  /// this band from the first sweep point on (rigid-body zero roots, whose double roots
  /// split to ~sqrt(eps) real or complex pairs under round-off); a root that only passes
  /// near zero keeps its sign (a divergence is never hidden).
  double zero_tol = 1e-7;
  /// A root is real when |Im λ| <= real_tol * max(|λ|, scale).
  double real_tol = 1e-10;
  bool refine = true;              ///< refine each crossing on the branch with the system callable
  int refine_iterations = 60;      ///< maximum secant/bisection steps
  double refine_tol = 1e-11;       ///< relative velocity tolerance of the refinement
  bool keep_vectors = false;       ///< keep the eigenvectors of every point in the result
  /// every_point, or when_ambiguous: a point is decomposed with eigenvectors (and the
  /// MAC term enters its cost, as every_point's) only where some branch's eigenvalue
  /// cost to its assigned root exceeds `ambiguity` times its cost to the next-nearest
  /// root, or some root's cost to its branch exceeds `ambiguity` times the next-nearest
  /// branch's. The roots are those of every_point whenever the eigenvalue-only and the
  /// full assignments agree at the unambiguous points; keep_vectors forces every_point.
  SweepVectors vectors = SweepVectors::every_point;
  double ambiguity = 0.25;         ///< see vectors (0 < ambiguity < 1)
};

/// \brief Result of a flutter-boundary sweep.
struct FlutterSweep {
  Loop loop = Loop::open;                   ///< open or closed loop (from the case)
  std::vector<FlightCondition> conditions;  ///< one per sweep point
  Eigen::MatrixXcd roots;      ///< n x n_points: row = branch, column = sweep point
  Eigen::MatrixXd damping;     ///< γ = Re λ / |Im λ| per branch and point (±inf for real roots)
  std::vector<Eigen::MatrixXcd> vectors;  ///< per point, columns in branch order (if kept)
  std::vector<Crossing> crossings;        ///< every crossing, sorted by velocity
  Status status = Status::ok;  ///< no_crossing if none; not_converged/not_finite if an eigen-solve failed
  std::string message;         ///< what failed, where
  Eigen::Index vector_points = 0;  ///< points decomposed with eigenvectors for the tracking

  /// Index into crossings of the lowest-speed onset of the given kind, or -1.
  Eigen::Index first(CrossingKind kind = CrossingKind::flutter) const {
    Eigen::Index best = -1;
    for (size_t i = 0; i < crossings.size(); ++i)
      if (crossings[i].kind == kind && crossings[i].onset &&
          (best < 0 || crossings[i].speed() < crossings[size_t(best)].speed()))
        best = Eigen::Index(i);
    return best;
  }
  /// Frequencies Im λ per branch and point (rad/s).
  Eigen::MatrixXd frequency() const { return roots.imag(); }
};

/// \brief Branches of a sweep that are unstable at its first velocity, where no
/// crossing can report them (negative stiffness, an unstable compensator, or a
/// spurious unstable root of a rational approximation).
struct InitialInstability {
  bool unstable = false;               ///< some branch is unstable at the first velocity
  double velocity = 0.0;               ///< the first sweep velocity
  std::vector<Eigen::Index> branches;  ///< the unstable branches (one of each conjugate pair)
  std::vector<std::complex<double>> roots;  ///< their roots at the first velocity
  std::vector<double> stable_from;     ///< per branch: velocity of its first stabilizing crossing, 0: none
  double until = 0.0;                  ///< the highest stable_from; 0 when none re-stabilizes
  bool to_end = false;                 ///< some branch stays unstable over the whole sweep
};

/// \brief The branches of `s` unstable at its first velocity, with the neutral bands
/// of `o` (rigid-body zero roots and round-off damping of uncoupled modes do not count).
inline InitialInstability initial_instability(const FlutterSweep& s, const SweepOptions& o = {}) {
  InitialInstability r;
  if (s.roots.cols() == 0 || s.conditions.empty()) return r;
  r.velocity = s.conditions[0].velocity;
  double scale = 0;
  for (Eigen::Index i = 0; i < s.roots.rows(); ++i) scale = std::max(scale, std::abs(s.roots(i, 0)));
  for (Eigen::Index i = 0; i < s.roots.rows(); ++i) {
    const std::complex<double> l = s.roots(i, 0);
    // one of each conjugate pair; real roots (|Im| at round-off) all count
    if (l.imag() < -o.real_tol * std::max(std::abs(l), 1.0)) continue;
    if (!(std::abs(l) > o.zero_tol * scale) || !(l.real() > o.damping_tol * std::abs(l.imag()))) continue;
    double from = 0.0;
    for (const Crossing& c : s.crossings)
      if (c.branch == i && !c.onset) {
        from = c.speed();
        break;
      }
    r.unstable = true;
    r.branches.push_back(i);
    r.roots.push_back(l);
    r.stable_from.push_back(from);
    if (from > 0) r.until = std::max(r.until, from);
    else r.to_end = true;
  }
  return r;
}

namespace detail {

/// Threads parallel_for() was asked for but could not create (the largest shortfall
/// since the start of the process; 0: none), and how many the call that fell short
/// asked for. The results do not depend on it; a program reports it as a warning.
inline std::atomic<int>& thread_shortfall() {
  static std::atomic<int> n{0};
  return n;
}
inline std::atomic<int>& thread_shortfall_asked() {
  static std::atomic<int> n{0};
  return n;
}

/// \brief fn(i, worker) for every i in [0, n) on min(threads, n) threads (the calling
/// thread is worker 0), the indices handed out one at a time in increasing order.
///
/// Results that fn writes to per-index slots do not depend on the thread count. An
/// exception thrown by fn stops handing out indices; every lower index still runs, and
/// the exception of the lowest throwing index is rethrown (the one a serial loop throws).
/// Fewer threads than asked when the system cannot create more (see thread_shortfall()).
template <class Fn>
void parallel_for(Eigen::Index n, int threads, Fn&& fn) {
  const int nt = int(std::max<Eigen::Index>(1, std::min<Eigen::Index>(threads, n)));
  if (nt <= 1) {
    for (Eigen::Index i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  std::atomic<Eigen::Index> next{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  Eigen::Index error_index = n;
  std::exception_ptr error;
  const auto loop = [&](int worker) {
    while (!stop.load()) {
      const Eigen::Index i = next.fetch_add(1);
      if (i >= n) return;
      try {
        fn(i, worker);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  // a thread the system cannot create (memory or process limits) is not an error: the
  // loop runs on the threads that were created, and thread_shortfall() reports it
  try {
    pool.reserve(std::size_t(nt - 1));
    for (int t = 1; t < nt; ++t) pool.emplace_back(loop, t);
  } catch (const std::exception&) {
    thread_shortfall().store(std::max(thread_shortfall().load(), nt - int(pool.size()) - 1));
    thread_shortfall_asked().store(std::max(thread_shortfall_asked().load(), nt));
  }
  loop(0);
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

/// Roots with unit-norm vectors of one system matrix (status not_finite / not_converged).
template <class = void>
void roots_of(const Eigen::MatrixXd& A, Eigen::EigenSolver<Eigen::MatrixXd>& es, Roots& r,
              bool vectors = true) {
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

/// Roots with vectors at every condition, in parallel (detail::parallel_for). Each
/// worker owns its eigen-solver (its workspace is reused from one velocity to the
/// next); every velocity is computed by the same code on its own matrix, so the
/// result does not depend on the thread count.
template <class System>
std::vector<Roots> roots_at(System& system, const std::vector<FlightCondition>& cond,
                            int threads) {
  using MatrixXd = ase::detail::dependent<System, Eigen::MatrixXd>;
  const Eigen::Index np = Eigen::Index(cond.size());
  std::vector<Roots> out(cond.size());
  std::vector<Eigen::EigenSolver<MatrixXd>> es(size_t(std::max(1, threads)));
  parallel_for(np, threads, [&](Eigen::Index k, int w) {
    roots_of(system(cond[size_t(k)]), es[size_t(w)], out[size_t(k)]);
  });
  return out;
}

/// -1 stable, +1 unstable, 0 neutral (round-off damping, rigid-body zero root).
/// The zero band |λ| <= zero_tol rmax applies only when `rigid`: to a branch that has
/// stayed within it from the first sweep point on (a rigid-body root, zero at V -> 0),
/// never to a root that merely passes near zero (a divergence).
inline int root_sign(std::complex<double> l, double rmax, const SweepOptions& o, bool& is_real,
                     bool rigid = true) {
  is_real = std::abs(l.imag()) <= o.real_tol * std::max(std::abs(l), rmax);
  // a rigid-body double zero root splits into ±sqrt(eps)-sized real or complex roots
  if (rigid && std::abs(l) <= o.zero_tol * rmax) return 0;
  if (!is_real && std::abs(l.real()) <= o.damping_tol * std::abs(l.imag())) return 0;
  if (l.real() == 0) return 0;
  return l.real() > 0 ? 1 : -1;
}
/// The termination rules of the crossing refinement (bracket width refine_tol * V).
inline BracketOptions refine_options(const SweepOptions& o) {
  BracketOptions b;
  b.rel_tol = o.refine_tol;
  b.max_iter = o.refine_iterations;
  return b;
}
/// V_f (or ω_f) of (5.23): the quadratic through (z_i, y_i), i = 0, 1, 2, at z = 0.
/// Returns false if two z coincide.
inline bool quadratic_at_zero(const double z[3], const double y[3], double& out) {
  const double d = (z[2] - z[1]) * (z[2] - z[0]) * (z[1] - z[0]);
  if (!(std::abs(d) > 0) || !std::isfinite(d)) return false;
  out = (y[0] * z[1] * z[2] * (z[2] - z[1]) - y[1] * z[0] * z[2] * (z[2] - z[0]) +
         y[2] * z[0] * z[1] * (z[1] - z[0])) /
        d;
  return std::isfinite(out);
}

}  // namespace detail

/// \brief Quadratic interpolation of a crossing, Eqs. (5.20)-(5.24).
///
/// Given three same-branch roots z + iω at velocities V, returns V_f and ω_f at
/// z = 0. The denominator of ω_f is that of (5.23) (the printed (5.24) has a typo).
/// \return false if two real parts coincide (the Vandermonde matrix of (5.21) is singular)
inline bool interpolate_crossing(const double V[3], const std::complex<double> lambda[3],
                                 double& Vf, double& wf) {
  const double z[3] = {lambda[0].real(), lambda[1].real(), lambda[2].real()};
  const double w[3] = {std::abs(lambda[0].imag()), std::abs(lambda[1].imag()),
                       std::abs(lambda[2].imag())};
  return detail::quadratic_at_zero(z, V, Vf) && detail::quadratic_at_zero(z, w, wf);
}

namespace detail {
/// The eigenvectors of A in the order of `values` (A's eigenvalues from a values-only
/// decomposition: the same Schur form, so normally the same values in the same order;
/// otherwise the columns are matched to the nearest values). False if the solve fails.
template <class Defer = void>
bool vectors_in_order(const ase::detail::dependent<Defer, Eigen::MatrixXd>& A,
                      const ase::detail::dependent<Defer, Eigen::VectorXcd>& values,
                      Eigen::EigenSolver<Eigen::MatrixXd>& es, Eigen::MatrixXcd& vectors) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  Roots r;
  roots_of(A, es, r, true);
  if (r.status != Status::ok || r.values.size() != values.size()) return false;
  if ((r.values.array() == values.array()).all()) {
    vectors = std::move(r.vectors);
    return true;
  }
  const Eigen::Index n = values.size();
  MatrixXd d(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) d(i, j) = std::abs(values(i) - r.values(j));
  const std::vector<Eigen::Index> m = assignment(d);
  vectors.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i) vectors.col(i) = r.vectors.col(m[size_t(i)]);
  return true;
}

/// Refines crossing `c` of the branch whose vector at V = va is xa, bracketed by the
/// roots la at va and lb at vb (core/bracketing.hpp), with its own eigen-solver.
template <class Defer = void>
void refine_crossing(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                     const SweepCase& sweep, const SweepOptions& options,
                     const ase::detail::dependent<Defer, Eigen::VectorXcd>& xa,
                     double va, double vb, std::complex<double> la, std::complex<double> lb,
                     bool divergence, Crossing& c) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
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
  Eigen::EigenSolver<MatrixXd> es;
  const double fa = la.real(), fb = lb.real();
  const auto re_branch = [&](double vm) {
    ends.x = vm;
    es.compute(system(sweep.condition(vm)), true);
    if (es.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
    const double t = (vm - ends.a) / (ends.b - ends.a);
    const std::complex<double> pred = ends.at_a + t * (ends.at_b - ends.at_a);
    const VectorXcd ev = es.eigenvalues();
    const MatrixXcd evec = es.eigenvectors();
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

/// A crossing found by find_crossings() before its refinement: the last point with a
/// definite sign before it, and whether it is a divergence (a real root through zero).
struct PendingCrossing {
  Eigen::Index last_k;
  bool divergence;
};

/// Every crossing of the imaginary axis along the rows (branches) of `roots` (n x n_points,
/// at the velocities V): a change of the last definite sign of Re λ (root_sign with the
/// scale rmax[k] of point k), interpolated by (5.20)-(5.24) (linearly where the quadratic
/// fails). Appends to `crossings` and, in the same order, to `pending`.
///
/// Neutral samples: round-off damping of a complex root (damping_tol), and the zero band
/// (zero_tol) only on a branch that has stayed in it from the first point on (a rigid-body
/// root); a root that passes near zero keeps its sign (docs/flutter.md, "Every crossing").
///
/// Kind and reports, with `lo`, `hi` the definite samples around the change:
/// - real at both: divergence, reported on its branch;
/// - complex at both: flutter, one report per conjugate pair (the branch with Im λ > 0 at hi);
/// - real at one end and complex at the other (a pair coalesced on the real axis between
///   the samples, or split from it): the conjugate partner is the branch nearest the
///   conjugate at the complex end. If the partner changes sign over the same samples the
///   pair crossed while complex: flutter, reported once (the branch with Im λ > 0 at the
///   complex end). Otherwise only this root crossed, on the real axis: divergence.
template <class = void>
void find_crossings(const Eigen::MatrixXcd& roots, const Eigen::VectorXd& V, const std::vector<double>& rmax,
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

/// flutter_sweep() behind a type-erased system: one instantiation serves every callable
/// (and ase::compiled holds it), the call costs one indirect call per condition.
///
/// Threads: the workers take the sweep points in increasing order; a worker computes
/// the system matrix and its eigen-decomposition, and whichever of the two workers of
/// consecutive points k-1, k finishes last computes their eigenvector correlations
/// (mac_matrix()). The branch order (each point uses the previous two) is then an O(n²)
/// cost plus an assignment, advanced in point order by whichever worker finds the next
/// point ready (the calling thread finishes it after the join). Crossing refinements
/// run in parallel, one per crossing. Every value is computed by the same code on the
/// same data whatever the thread count, so the result is identical bit for bit.
template <class Defer = void>
FlutterSweep flutter_sweep_erased(const std::function<Eigen::MatrixXd(const FlightCondition&)>& system,
                                  const SweepCase& sweep, const SweepOptions& options) {
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  const char* where = "ase::flutter::flutter_sweep";
  ASE_THROW_UNLESS(options.threads >= 1,
                   where << ": argument 'options.threads' must be >= 1; found " << options.threads);
  const VectorXd V = sweep_velocities(sweep.velocities, sweep.n_dev);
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
  std::vector<Eigen::EigenSolver<MatrixXd>> solvers(static_cast<size_t>(nt));
  // ends[k]: how many of the points k-1, k are decomposed; ready[k]: point k can be ordered
  std::vector<std::atomic<int>> ends(static_cast<size_t>(np));
  std::vector<std::atomic<bool>> ready(static_cast<size_t>(np));
  for (Eigen::Index k = 0; k < np; ++k) {
    ends[size_t(k)] = 0;
    ready[size_t(k)] = false;
  }
  std::vector<MatrixXd> corr(static_cast<size_t>(np));  // raw columns k-1 x k, freed once used
  std::vector<std::vector<Eigen::Index>> perms(static_cast<size_t>(np));
  std::mutex order_mutex;
  std::atomic<Eigen::Index> ordered{0};
  std::atomic<bool> order_failed{false};
  Eigen::Index n = -1;
  // when_ambiguous: vectors of the points where needed, in the order of R's values
  std::vector<MatrixXcd> lazy_vec(lazy ? static_cast<size_t>(np) : 0);
  Eigen::EigenSolver<MatrixXd> order_es;
  const auto lazy_vectors = [&](Eigen::Index k) -> const MatrixXcd& {
    MatrixXcd& v = lazy_vec[size_t(k)];
    if (v.size() == 0) {
      ++out.vector_points;
      if (!vectors_in_order(system(out.conditions[size_t(k)]), R[size_t(k)].values, order_es, v))
        v.resize(0, 0);
    }
    return v;
  };
  // some branch's cost to its root, or some root's cost to its branch, is not clearly
  // below the next-nearest
  const auto ambiguous = [&](const MatrixXd& c, const std::vector<Eigen::Index>& p) {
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
      VectorXcd pred = out.roots.col(k - 1);
      if (k >= 2) {
        const double t = (V(k) - V(k - 1)) / (V(k - 1) - V(k - 2));
        pred += t * (out.roots.col(k - 1) - out.roots.col(k - 2));
      }
      MatrixXd c;  // MAC of branch i (previous point) with root j
      if (lazy) {
        const MatrixXd c0 = branch_cost_mac(pred, c, r.values, options.tracking);
        perm = assignment(c0);
        if (ambiguous(c0, perm)) {
          const MatrixXcd &va = lazy_vectors(k - 1), &vb = lazy_vectors(k);
          if (va.size() > 0 && vb.size() > 0) corr[size_t(k)] = mac_matrix(va, vb, options.tracking.correlation_rows);
        }
        if (k >= 2) lazy_vec[size_t(k - 2)] = MatrixXcd();
      }
      if (corr[size_t(k)].size() > 0) {
        const std::vector<Eigen::Index>& prev = perms[size_t(k - 1)];
        c.resize(n, n);
        for (Eigen::Index i = 0; i < n; ++i) c.row(i) = corr[size_t(k)].row(prev[size_t(i)]);
      }
      if (!lazy || c.size() > 0) perm = assignment(branch_cost_mac(pred, c, r.values, options.tracking));
    }
    corr[size_t(k)] = MatrixXd();
    // both correlations of point k-1 are done: its vectors are needed only to refine
    // crossings or to be kept (at 410 states, 200 points hold 0.5 GB of vectors)
    if (k >= 1 && !options.keep_vectors && !options.refine) R[size_t(k - 1)].vectors = MatrixXcd();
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
      MatrixXcd& vec = out.vectors[size_t(k)];
      vec.resize(n, n);
      for (Eigen::Index i = 0; i < n; ++i) vec.col(i) = r.vectors.col(perms[size_t(k)][size_t(i)]);
    });
  }
  out.damping.resize(n, np);
  for (Eigen::Index k = 0; k < np; ++k)
    for (Eigen::Index i = 0; i < n; ++i) out.damping(i, k) = damping(out.roots(i, k));

  // --- crossings: a change of the last definite sign of Re λ along a branch
  std::vector<double> rmax(static_cast<size_t>(np));
  for (Eigen::Index k = 0; k < np; ++k)
    rmax[size_t(k)] = std::max(out.roots.col(k).cwiseAbs().maxCoeff(), 1e-300);
  std::vector<PendingCrossing> pending;
  find_crossings(out.roots, V, rmax, sweep, options, out.crossings, pending);
  // --- refinement: independent per crossing
  if (options.refine)
    parallel_for(Eigen::Index(pending.size()), nt, [&](Eigen::Index m, int) {
      Crossing& c = out.crossings[size_t(m)];
      const Eigen::Index i = c.branch, k = c.point, last_k = pending[size_t(m)].last_k;
      MatrixXcd lv;  // values-only points: the vectors of last_k, computed here
      if (R[size_t(last_k)].vectors.cols() != n) {
        Eigen::EigenSolver<MatrixXd> es;
        if (!vectors_in_order(system(out.conditions[size_t(last_k)]), R[size_t(last_k)].values, es, lv)) {
          c.refine_status = Status::not_converged;
          return;
        }
      }
      const MatrixXcd& vl = lv.size() > 0 ? lv : R[size_t(last_k)].vectors;
      const VectorXcd xa = vl.col(perms[size_t(last_k)][size_t(i)]);
      refine_crossing(system, sweep, options, xa, V(last_k), V(k), out.roots(i, last_k),
                      out.roots(i, k), pending[size_t(m)].divergence, c);
    });
  std::stable_sort(out.crossings.begin(), out.crossings.end(),
                   [](const Crossing& a, const Crossing& b) { return a.speed() < b.speed(); });
  if (out.crossings.empty()) out.status = Status::no_crossing;
  return out;
}
}  // namespace detail

/// \brief Flutter-boundary sweep of one Mach-density case, Section 5.3.
///
/// \param system callable `FlightCondition -> Eigen::MatrixXd` returning the system
///        matrix (A_ae of (4.5) or Ā_v of (4.33)) there; it must be safe to call
///        from several threads at once when options.threads > 1
/// \param sweep the case: major velocities, n_dev, density/Mach (or matched functions)
/// \param options threads, tracking and neutral tolerances, refinement
template <class System>
FlutterSweep flutter_sweep(System&& system, const SweepCase& sweep,
                           const SweepOptions& options = {}) {
  using MatrixXd = ase::detail::dependent<System, Eigen::MatrixXd>;
  const std::function<MatrixXd(const FlightCondition&)> erased =
      [&system](const FlightCondition& fc) -> MatrixXd { return system(fc); };
  return detail::flutter_sweep_erased<>(erased, sweep, options);
}

/// \brief Flutter-boundary sweeps of several Mach-density cases at once: element i
/// equals flutter_sweep(system, cases[i], options) bit for bit. With at least as many
/// cases as options.threads the cases run in parallel, one thread each; otherwise one
/// after the other, each with options.threads. `system` must be safe to call from
/// several threads at once when options.threads > 1.
template <class System>
std::vector<FlutterSweep> flutter_sweeps(System&& system, const std::vector<SweepCase>& cases,
                                         const SweepOptions& options = {}) {
  using MatrixXd = ase::detail::dependent<System, Eigen::MatrixXd>;
  ASE_THROW_UNLESS(options.threads >= 1, "ase::flutter::flutter_sweeps: argument 'options.threads' "
                                         "must be >= 1; found "
                                             << options.threads);
  const std::function<MatrixXd(const FlightCondition&)> erased =
      [&system](const FlightCondition& fc) -> MatrixXd { return system(fc); };
  const Eigen::Index nc = Eigen::Index(cases.size());
  const bool by_case = nc >= options.threads;
  SweepOptions inner = options;
  if (by_case) inner.threads = 1;
  std::vector<FlutterSweep> out(cases.size());
  detail::parallel_for(nc, by_case ? options.threads : 1, [&](Eigen::Index i, int) {
    out[size_t(i)] = detail::flutter_sweep_erased<>(erased, cases[size_t(i)], inner);
  });
  return out;
}

}  // namespace ase::flutter

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#if ASE_INSTANTIATE_FLUTTER_BOUNDARY
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::flutter {
ASE_INST_ FlutterSweep detail::flutter_sweep_erased<>(const std::function<Eigen::MatrixXd(const FlightCondition&)>&, const SweepCase&, const SweepOptions&);
}  // namespace ase::flutter
#undef ASE_INST_
#endif
