// Flutter sweep at the scale of a full aircraft (issue 17 item 2): n_h = 200 modes,
// n_l = 10 aerodynamic states (410 states), a synthetic plant in the layout of (4.5).
//
//  * BM_large_sweep/<n_v>: in each iteration, on the same n_v system matrices and on
//    one thread each (thread CPU time, so the load of a shared machine matters little):
//      - flutter_sweep (threads = 1, no refinement): eigenvalues AND eigenvectors
//        (the vectors track the branches), ordering, crossings;
//      - the floor of the full-spectrum approach: n_v bare eigenvalue-only
//        decompositions, Eigen::EigenSolver(A, false);
//      - LAPACK dgeev with eigenvalues only and with right eigenvectors (when LAPACK
//        is found; run with OPENBLAS_NUM_THREADS=1 for a single-threaded LAPACK).
//      - the same sweep with SweepVectors::when_ambiguous (eigenvalues only, vectors
//        only where the order is in doubt): `lazy_ms`, `lazy/floor`, the points that
//        needed vectors and whether its roots are those of the full sweep;
//    Counters: the times per velocity (ms) and the ratios `sweep/floor`,
//    `sweep/dgeev`, `sweep/dgeev_vectors`, `floor/dgeev`; the parts of the sweep:
//    `eig_vectors_ms` (Eigen's decomposition with vectors) and `correlations_ms`.
//  * BM_large_continuation/<n_v>/<m>: flutter_sweep_branches (flutter/continuation.hpp)
//    of the m lowest branches, as a ratio to the floor and to dgeev measured in the same
//    run (`continuation/floor`, `continuation/dgeev`), the points decomposed fully
//    (`full_points`), the Hessenberg reductions alone (`hessenberg/floor`: the O(n³) part
//    of the continuation), Q applied to the tracked vectors (`q_apply/floor`: what the
//    eigenvector check costs beyond an eigenvalue-only continuation), and an untimed check against the full sweep
//    (`max_root_difference`, `crossings_same` of `crossings_tracked`).
//  * BM_large_sweep_threads/<n_v>/<threads>: wall time of the threaded sweep.
//
// n_v is 4 by default, so that the CI bench stage (every benchmark, one short run)
// stays short; the 200 velocities: ASE_BENCH_LARGE_VELOCITIES=200.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "ase/flutter.hpp"
#include "synthetic_plant.hpp"
#include "ase/linalg/lapack.hpp"  // ase::linalg::lapack_available, ASE_LAPACK_INT

#if defined(ASE_USE_LAPACK)
extern "C" {
/// LAPACK DGEEV: eigenvalues and optionally left/right eigenvectors of a general matrix.
void dgeev_(const char* jobvl, const char* jobvr, const ASE_LAPACK_INT* n, double* a,
            const ASE_LAPACK_INT* lda, double* wr, double* wi, double* vl, const ASE_LAPACK_INT* ldvl,
            double* vr, const ASE_LAPACK_INT* ldvr, double* work, const ASE_LAPACK_INT* lwork,
            ASE_LAPACK_INT* info, std::size_t jobvl_len, std::size_t jobvr_len);
}
#endif

namespace {

constexpr Eigen::Index kNh = 200, kNl = 10;

double thread_cpu() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

int velocities_from_env() {
  const char* s = std::getenv("ASE_BENCH_LARGE_VELOCITIES");
  const int n = s ? std::atoi(s) : 0;
  return n >= 2 ? n : 4;
}

// bench/synthetic_plant.hpp at n_h = 200, n_l = 10
struct LargePlant : ase_bench::SyntheticPlant {
  LargePlant() : ase_bench::SyntheticPlant(kNh, kNl, 60.0, 0.01) {}
};

ase::flutter::SweepCase large_case(int n_v) {
  ase::flutter::SweepCase c;
  c.velocities.resize(2);
  c.velocities << 1.0, 40.0;
  c.n_dev = n_v - 1;
  c.density = 0.02;
  return c;
}

// The n_v system matrices, computed once; the sweep's system returns them by velocity.
struct LargeSetup {
  LargePlant plant;
  ase::flutter::SweepCase sweep;
  Eigen::VectorXd V;
  std::vector<Eigen::MatrixXd> A;
  explicit LargeSetup(int n_v) : sweep(large_case(n_v)) {
    V = ase::flutter::sweep_velocities(sweep.velocities, sweep.n_dev);
    for (Eigen::Index k = 0; k < V.size(); ++k) A.push_back(plant(sweep.condition(V(k))));
  }
  Eigen::MatrixXd operator()(const ase::FlightCondition& c) const {
    const Eigen::Index k = Eigen::Index(std::lower_bound(V.data(), V.data() + V.size(), c.velocity) - V.data());
    if (k < V.size() && V(k) == c.velocity) return A[size_t(k)];
    return plant(c);  // a refinement velocity
  }
};

#if defined(ASE_USE_LAPACK)
// dgeev on a copy of A; jobvr 'N': eigenvalues only, 'V': with right eigenvectors
double dgeev_seconds(const std::vector<Eigen::MatrixXd>& mats, char jobvr, int& info_out) {
  const ASE_LAPACK_INT n = ASE_LAPACK_INT(mats[0].rows()), one = 1;
  Eigen::MatrixXd a(n, n), vr(jobvr == 'V' ? n : 1, jobvr == 'V' ? n : 1);
  Eigen::VectorXd wr(n), wi(n);
  double vl = 0, wq = 0;
  ASE_LAPACK_INT lwork = -1, info = 0;
  const ASE_LAPACK_INT ldvr = ASE_LAPACK_INT(vr.rows());
  dgeev_("N", &jobvr, &n, a.data(), &n, wr.data(), wi.data(), &vl, &one, vr.data(), &ldvr, &wq, &lwork,
         &info, 1, 1);
  lwork = ASE_LAPACK_INT(wq);
  std::vector<double> work(size_t(std::max<ASE_LAPACK_INT>(lwork, 1)));
  const double t0 = thread_cpu();
  for (const Eigen::MatrixXd& m : mats) {
    a = m;
    dgeev_("N", &jobvr, &n, a.data(), &n, wr.data(), wi.data(), &vl, &one, vr.data(), &ldvr, work.data(),
           &lwork, &info, 1, 1);
    benchmark::DoNotOptimize(wr.data());
    if (info != 0) info_out = int(info);
  }
  return thread_cpu() - t0;
}
#endif

void BM_large_sweep(benchmark::State& st) {
  const int n_v = int(st.range(0));
  const LargeSetup s(n_v);
  ase::flutter::SweepOptions o;
  o.threads = 1;
  o.refine = false;
  double t_sweep = 0, t_floor = 0, t_dgeev = 0, t_dgeev_vec = 0, t_vec = 0, t_mac = 0, t_lazy = 0;
  ase::flutter::SweepOptions lazy = o;
  lazy.vectors = ase::flutter::SweepVectors::when_ambiguous;
  Eigen::Index vector_points = 0;
  bool same = false;
  int info = 0;
  std::size_t crossings = 0;
  Eigen::EigenSolver<Eigen::MatrixXd> es;  // the floor
  ase::linalg::RealEigenSolver rs;         // the sweep's own eigen-solver (the default backend)
  for (auto _ : st) {
    double t0 = thread_cpu();
    const ase::flutter::FlutterSweep sw = ase::flutter::flutter_sweep(s, s.sweep, o);
    t_sweep += thread_cpu() - t0;
    crossings = sw.crossings.size();
    benchmark::DoNotOptimize(sw.roots.data());
    t0 = thread_cpu();
    const ase::flutter::FlutterSweep lz = ase::flutter::flutter_sweep(s, s.sweep, lazy);
    t_lazy += thread_cpu() - t0;
    vector_points = lz.vector_points;
    same = lz.crossings.size() == sw.crossings.size() &&
           (lz.roots - sw.roots).cwiseAbs().maxCoeff() <= 1e-12 * sw.roots.cwiseAbs().maxCoeff();
    t0 = thread_cpu();
    for (const Eigen::MatrixXd& A : s.A) {
      es.compute(A, false);
      benchmark::DoNotOptimize(es.eigenvalues().data());
    }
    t_floor += thread_cpu() - t0;
    // where the sweep's time goes: the decompositions with vectors, the correlations
    t0 = thread_cpu();
    ase::flutter::Roots prev, cur;
    for (size_t k = 0; k < s.A.size(); ++k) {
      ase::flutter::detail::roots_of(s.A[k], rs, cur);
      const double t1 = thread_cpu();
      if (k > 0) {
        const Eigen::MatrixXd m = ase::flutter::mac_matrix(prev.vectors, cur.vectors);
        benchmark::DoNotOptimize(m.data());
      }
      t_mac += thread_cpu() - t1;
      std::swap(prev, cur);
    }
    t_vec += thread_cpu() - t0;
#if defined(ASE_USE_LAPACK)
    t_dgeev += dgeev_seconds(s.A, 'N', info);
    t_dgeev_vec += dgeev_seconds(s.A, 'V', info);
#endif
  }
  const double it = double(st.iterations()), per = 1e3 / (it * n_v);
  st.counters["states"] = double(s.A[0].rows());
  st.counters["velocities"] = n_v;
  st.counters["crossings"] = double(crossings);
  st.counters["sweep_ms"] = t_sweep * per;
  st.counters["floor_ms"] = t_floor * per;
  st.counters["sweep/floor"] = t_sweep / t_floor;
  st.counters["lazy_ms"] = t_lazy * per;  // SweepVectors::when_ambiguous
  st.counters["lazy/floor"] = t_lazy / t_floor;
  st.counters["lazy_vector_points"] = double(vector_points);
  st.counters["lazy_same_roots"] = same ? 1 : 0;  // branch order and crossings as every_point
  st.counters["eig_vectors_ms"] = (t_vec - t_mac) * per;  // Eigen with vectors, normalised
  st.counters["correlations_ms"] = t_mac * per;           // mac_matrix of consecutive points
  if (ase::linalg::lapack_available) {
    st.counters["dgeev_ms"] = t_dgeev * per;
    st.counters["dgeev_vectors_ms"] = t_dgeev_vec * per;
    st.counters["sweep/dgeev"] = t_sweep / t_dgeev;
    st.counters["sweep/dgeev_vectors"] = t_sweep / t_dgeev_vec;
    st.counters["floor/dgeev"] = t_floor / t_dgeev;
    st.counters["dgeev_info"] = info;
  }
}

// The continuation sweep of the m lowest branches (flutter/continuation.hpp) against the
// floor (eigenvalue-only decompositions of the same matrices) and dgeev in the same run,
// thread CPU time; also one bare Hessenberg reduction per matrix (the continuation's
// O(n³) part). Checked once (untimed): its roots equal the full sweep's rows of the same
// branches (when_ambiguous, whose roots are every_point's) to 1e-10 of the largest root.
void BM_large_continuation(benchmark::State& st) {
  const int n_v = int(st.range(0));
  const LargeSetup s(n_v);
  ase::flutter::SweepOptions o;
  o.threads = 1;
  o.refine = false;
  ase::flutter::BranchSelection sel;
  sel.lowest = st.range(1);
  double t_cont = 0, t_floor = 0, t_hess = 0, t_q = 0, t_dgeev = 0;
  const Eigen::MatrixXd X2 = Eigen::MatrixXd::Random(s.A[0].rows(), 2 * sel.lowest);
  int info = 0;
  ase::flutter::BranchSweep b;
  Eigen::EigenSolver<Eigen::MatrixXd> es;
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd;
  for (auto _ : st) {
    double t0 = thread_cpu();
    b = ase::flutter::flutter_sweep_branches(s, s.sweep, sel, o);
    t_cont += thread_cpu() - t0;
    benchmark::DoNotOptimize(b.roots.data());
    t0 = thread_cpu();
    for (const Eigen::MatrixXd& A : s.A) {
      es.compute(A, false);
      benchmark::DoNotOptimize(es.eigenvalues().data());
    }
    t_floor += thread_cpu() - t0;
    for (const Eigen::MatrixXd& A : s.A) {
      t0 = thread_cpu();
      hd.compute(A);
      benchmark::DoNotOptimize(hd.householderCoefficients().data());
      const double t1 = thread_cpu();
      t_hess += t1 - t0;
      // the continuation's use of Q: the tracked vectors (real | imaginary parts) mapped
      // to the Hessenberg basis and back, once per point
      Eigen::MatrixXd Y = hd.matrixQ().adjoint() * X2;
      Y = hd.matrixQ() * Y;
      benchmark::DoNotOptimize(Y.data());
      t_q += thread_cpu() - t1;
    }
#if defined(ASE_USE_LAPACK)
    t_dgeev += dgeev_seconds(s.A, 'N', info);
#endif
  }
  // the check against the full sweep of the same matrices
  ase::flutter::SweepOptions lazy = o;
  lazy.vectors = ase::flutter::SweepVectors::when_ambiguous;
  const ase::flutter::FlutterSweep a = ase::flutter::flutter_sweep(s, s.sweep, lazy);
  const double scale = a.roots.cwiseAbs().maxCoeff();
  double worst = 0;
  size_t same_crossings = 0, tracked_crossings = 0;
  for (Eigen::Index i = 0; i < b.roots.rows(); ++i) {
    Eigen::Index r = -1;
    for (Eigen::Index j = 0; j < a.roots.rows(); ++j)
      if (std::abs(a.roots(j, 0) - b.roots(i, 0)) <= 1e-12 * scale) r = j;
    worst = r < 0 ? 1.0 : std::max(worst, (a.roots.row(r) - b.roots.row(i)).cwiseAbs().maxCoeff() / scale);
    for (const ase::flutter::Crossing& c : a.crossings)
      if (c.branch == r) {
        ++tracked_crossings;
        for (const ase::flutter::Crossing& d : b.crossings)
          if (d.branch == i && d.point == c.point && d.kind == c.kind && d.onset == c.onset &&
              std::abs(d.velocity - c.velocity) <= 1e-8 * c.velocity)
            ++same_crossings;
      }
  }
  const double it = double(st.iterations()), per = 1e3 / (it * n_v);
  st.counters["states"] = double(s.A[0].rows());
  st.counters["velocities"] = n_v;
  st.counters["branches"] = double(sel.lowest);
  st.counters["continuation_ms"] = t_cont * per;
  st.counters["floor_ms"] = t_floor * per;
  st.counters["hessenberg_ms"] = t_hess * per;
  st.counters["continuation/floor"] = t_cont / t_floor;
  st.counters["hessenberg/floor"] = t_hess / t_floor;
  st.counters["q_apply/floor"] = t_q / t_floor;  // Q^T and Q on the n x 2m vectors
  st.counters["full_points"] = double(b.full_points);
  st.counters["factorizations_per_branch_point"] =
      double(b.factorizations) / double(sel.lowest * std::max<Eigen::Index>(1, n_v - b.full_points));
  st.counters["max_root_difference"] = worst;  // relative to the largest root
  st.counters["crossings_tracked"] = double(tracked_crossings);  // the full sweep's, on these branches
  st.counters["crossings_same"] = double(same_crossings);
  st.counters["crossings"] = double(b.crossings.size());
  if (ase::linalg::lapack_available) {
    st.counters["dgeev_ms"] = t_dgeev * per;
    st.counters["continuation/dgeev"] = t_cont / t_dgeev;
    st.counters["dgeev_info"] = info;
  }
}

void BM_large_sweep_threads(benchmark::State& st) {
  const LargeSetup s(int(st.range(0)));
  ase::flutter::SweepOptions o;
  o.threads = int(st.range(1));
  o.refine = false;
  for (auto _ : st) {
    const ase::flutter::FlutterSweep sw = ase::flutter::flutter_sweep(s, s.sweep, o);
    benchmark::DoNotOptimize(sw.roots.data());
  }
  st.counters["threads"] = double(o.threads);
  st.counters["velocities"] = double(st.range(0));
}

}  // namespace

int main(int argc, char** argv) {
  const int n_v = velocities_from_env();
  benchmark::RegisterBenchmark("BM_large_sweep", BM_large_sweep)
      ->Arg(n_v)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
  for (int m : {10, 20})
    benchmark::RegisterBenchmark("BM_large_continuation", BM_large_continuation)
        ->Args({n_v, m})
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
  for (int t : {1, 2})
    benchmark::RegisterBenchmark("BM_large_sweep_threads", BM_large_sweep_threads)
        ->Args({n_v, t})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
