// Benchmarks of ase/linalg/lyapunov.hpp: continuous Lyapunov A X + X A^T + Q = 0.
//
//  * BM_Ours / BM_Slicot: one solve from scratch (Schur form + solve), n in
//    {4, 8, 16 (fixed-size types); 50, 100, 200, 400 (Dynamic)}; SLICOT's SB03MD
//    (DICO='C', TRANA='T', JOB='X', FACT='N') solves the same equation.
//  * BM_Ratio: ours (default options: the LAPACK backend when compiled in, as here when
//    LAPACK is found; fixed-size types, always the Eigen kernels, at n = 4, 8, 16) and SB03MD
//    interleaved in the same loop (< 1: ours is faster). `ours/slicot`: a new solver object
//    per solve (its Schur factors, result and workspace allocated in the call) against
//    SB03MD on arrays allocated once outside the loop; `ours/slicot_fresh`: the same against
//    SB03MD with its arrays allocated in the call, i.e. both sides from scratch;
//    `kept/slicot`: one solver object kept over the calls (compute(A) reuses its factors'
//    storage; the result and the workspace are still allocated per solve) against SB03MD
//    on arrays kept over the calls. Where glibc returns freed memory to the system between
//    calls, a fresh allocation is a page fault per 4 KiB page; in this project's VM that
//    costs about 7 us a page, a tenth of a 400-state solve (docs/performance.md).
//  * BM_Reuse: 20 extra right-hand sides on one Schur form versus 20 solves
//    from scratch; counter `reuse/scratch`.
//  * BM_Backends (when ASE_USE_LAPACK is defined): ours with the Eigen backend,
//    ours with the LAPACK backend (dgees + the recursive blocked solve, LyapunovOptions::
//    backend) and SB03MD (when ASE_HAVE_SLICOT) interleaved in one loop, Dynamic size, n in
//    {4, 8, 16, 50, 100, 200, 400}; counters `eigen/slicot`, `lapack/slicot`, `lapack/eigen`.
//  * BM_Output (gust RMS, Eqs. (7.26)-(7.27)): only C X C^T is wanted, C with 10 rows, Q =
//    b b^T of one input column. Lyapunov::solve_output ((C U) Y (C U)^T, no X) against
//    solve(b b^T) followed by C X C^T, and against SB03MD followed by C X C^T, in one loop;
//    counters `output/full`, `output/slicot`, `full/slicot`.
//  * BM_RealSchur: the Schur form alone, A = U T U^T with U: ase::linalg::real_schur (ours,
//    real_schur.hpp), LAPACK dgees (lapack::real_schur, when ASE_USE_LAPACK) and Eigen's
//    RealSchur interleaved in one loop, n in {4, 8, 16, 32, 50, 100, 128}; counters
//    `ours/dgees`, `ours/eigen` (< 1: ours is faster). Decides Lyapunov's
//    lapack_schur_min_order.
// The residual is not computed in the timed solves (SB03MD does not compute one);
// it is checked once per size before timing.
#include <benchmark/benchmark.h>

#include <ctime>
#include <cstdio>
#include <vector>

#include <string>

#include <Eigen/Dense>

#include "ase/linalg/lyapunov.hpp"
#include "ase/linalg/real_schur.hpp"

namespace {

Eigen::MatrixXd stable_matrix(Eigen::Index n, unsigned seed) {
  std::srand(seed);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, n);
  // shift so that the spectrum is in the left half plane (Gershgorin-free: use the norm)
  const double shift = B.norm() / std::sqrt(double(n)) + 1.0;
  return B - shift * Eigen::MatrixXd::Identity(n, n);
}

Eigen::MatrixXd spd_matrix(Eigen::Index n, unsigned seed) {
  std::srand(seed);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, n);
  return B * B.transpose();
}

// Thread CPU time: the machine is shared, wall-clock ratios would measure the load.
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

ase::linalg::LyapunovOptions fast_options() {
  ase::linalg::LyapunovOptions o;
  o.compute_residual = false;
  return o;
}

ase::linalg::LyapunovOptions fast_options(ase::linalg::Backend b) {
  ase::linalg::LyapunovOptions o = fast_options();
  o.backend = b;
  return o;
}

template <int N>
double ours_once(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, N>& Q,
                 const ase::linalg::LyapunovOptions& opt = fast_options()) {
  ase::linalg::Lyapunov<double, N> lyap(A, opt);
  const auto r = lyap.solve(Q);
  benchmark::DoNotOptimize(r.X.data());
  return r.X(0, 0);
}

}  // namespace

#ifdef ASE_HAVE_SLICOT
extern "C" void sb03md_(const char* dico, const char* job, const char* fact, const char* trana,
                        const int* n, double* a, const int* lda, double* u, const int* ldu,
                        double* c, const int* ldc, double* scale, double* sep, double* ferr,
                        double* wr, double* wi, int* iwork, double* dwork, const int* ldwork,
                        int* info, std::size_t, std::size_t, std::size_t, std::size_t);

namespace {
// SB03MD's arrays, uninitialized as a Fortran ALLOCATE leaves them (SB03MD writes before it
// reads), so that allocating them per call (slicot_fresh_once) costs what it costs a caller.
struct SlicotWork {
  explicit SlicotWork(int n)
      : n(n), a(n, n), u(n, n), c(n, n), wr(n), wi(n), iwork(std::max(1, n * n)),
        dwork(std::max(1, std::max(2 * n * n + 4 * n, 3 * n)) + 64) {}
  int n;
  Eigen::MatrixXd a, u, c;
  Eigen::VectorXd wr, wi;
  Eigen::VectorXi iwork;
  Eigen::VectorXd dwork;
};

// A X + X A^T = -Q  is SB03MD's  op(A)' X + X op(A) = scale C  with op(A) = A^T, C = -Q.
double slicot_once(SlicotWork& w, const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q, int* info) {
  w.a = A;
  w.c = -Q;
  double scale = 1, sep = 0, ferr = 0;
  const int ld = std::max(1, w.n), ldw = int(w.dwork.size());
  sb03md_("C", "X", "N", "T", &w.n, w.a.data(), &ld, w.u.data(), &ld, w.c.data(), &ld, &scale,
          &sep, &ferr, w.wr.data(), w.wi.data(), w.iwork.data(), w.dwork.data(), &ldw, info, 1, 1,
          1, 1);
  benchmark::DoNotOptimize(w.c.data());
  return w.c(0, 0) / scale;
}

// One SB03MD solve from scratch: its arrays allocated for the call, as ours_once's solver
// allocates its Schur factors, result and workspace.
double slicot_fresh_once(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q, int* info) {
  SlicotWork w{int(A.rows())};
  return slicot_once(w, A, Q, info);
}
}  // namespace
#endif

template <int N>
static void BM_Ours(benchmark::State& state) {
  const Eigen::Index n = N == Eigen::Dynamic ? state.range(0) : N;
  const Eigen::Matrix<double, N, N> A = stable_matrix(n, 1);
  const Eigen::Matrix<double, N, N> Q = spd_matrix(n, 2);
  {
    const auto r = ase::linalg::Lyapunov<double, N>(A).solve(Q);
    state.counters["residual"] = r.residual;
  }
  for (auto _ : state) benchmark::DoNotOptimize(ours_once<N>(A, Q));
  state.counters["n"] = double(n);
}

#ifdef ASE_HAVE_SLICOT
static void BM_Slicot(benchmark::State& state) {
  const int n = int(state.range(0));
  const Eigen::MatrixXd A = stable_matrix(n, 1), Q = spd_matrix(n, 2);
  SlicotWork w(n);
  int info = 0;
  for (auto _ : state) benchmark::DoNotOptimize(slicot_once(w, A, Q, &info));
  // agreement with ours, relative
  w.a = A;
  slicot_once(w, A, Q, &info);
  const Eigen::MatrixXd Xs = w.c;
  const Eigen::MatrixXd Xo = ase::linalg::Lyapunov<>(A).solve(Q).X;
  state.counters["info"] = info;
  state.counters["rel_diff_vs_ours"] = (Xs - Xo).norm() / Xo.norm();
}

template <int N>
static void BM_Ratio(benchmark::State& state) {
  const Eigen::Index n = N == Eigen::Dynamic ? state.range(0) : N;
  const Eigen::MatrixXd Ad = stable_matrix(n, 1), Qd = spd_matrix(n, 2);
  const Eigen::Matrix<double, N, N> A = Ad, Q = Qd;
  SlicotWork w{int(n)};
  int info = 0;
  ase::linalg::Lyapunov<double, N> kept;  // a solver object kept over the calls
  double t_ours = 0, t_slicot = 0, t_fresh = 0, t_kept = 0;
  // repeat inside each iteration so that small n are timed above the clock's resolution
  const int inner = n <= 16 ? 200 : (n <= 50 ? 40 : (n <= 100 ? 8 : 1));
  for (auto _ : state) {
    const double t0 = cpu_now();
    for (int k = 0; k < inner; ++k) benchmark::DoNotOptimize(ours_once<N>(A, Q));
    const double t1 = cpu_now();
    for (int k = 0; k < inner; ++k) benchmark::DoNotOptimize(slicot_once(w, Ad, Qd, &info));
    const double t2 = cpu_now();
    for (int k = 0; k < inner; ++k) benchmark::DoNotOptimize(slicot_fresh_once(Ad, Qd, &info));
    const double t3 = cpu_now();
    for (int k = 0; k < inner; ++k) {
      kept.compute(A, fast_options());
      const auto r = kept.solve(Q);
      benchmark::DoNotOptimize(r.X.data());
    }
    const double t4 = cpu_now();
    t_ours += (t1 - t0);
    t_slicot += (t2 - t1);
    t_fresh += (t3 - t2);
    t_kept += (t4 - t3);
  }
  const double iters = double(state.iterations()) * inner;
  state.counters["n"] = double(n);
  state.counters["ours_us"] = 1e6 * t_ours / iters;
  state.counters["slicot_us"] = 1e6 * t_slicot / iters;
  state.counters["ours/slicot"] = t_ours / t_slicot;
  state.counters["ours/slicot_fresh"] = t_ours / t_fresh;
  state.counters["kept/slicot"] = t_kept / t_slicot;
}
#endif

#ifdef ASE_USE_LAPACK
// Eigen backend, LAPACK backend and (if present) SB03MD on the same problem, same loop.
static void BM_Backends(benchmark::State& state) {
  using ase::linalg::Backend;
  const Eigen::Index n = state.range(0);
  const Eigen::MatrixXd A = stable_matrix(n, 1), Q = spd_matrix(n, 2);
  const auto oe = fast_options(Backend::eigen), ol = fast_options(Backend::lapack);
  {
    ase::linalg::LyapunovOptions chk_eigen;
    chk_eigen.backend = Backend::eigen;
    const auto re = ase::linalg::Lyapunov<>(A, chk_eigen).solve(Q);
    ase::linalg::LyapunovOptions chk;
    chk.backend = Backend::lapack;
    const auto rl = ase::linalg::Lyapunov<>(A, chk).solve(Q);
    state.counters["residual_eigen"] = re.residual;
    state.counters["residual_lapack"] = rl.residual;
    state.counters["rel_diff_lapack_vs_eigen"] = (rl.X - re.X).norm() / re.X.norm();
  }
#ifdef ASE_HAVE_SLICOT
  SlicotWork w{int(n)};
  int info = 0;
#endif
  double t_eigen = 0, t_lapack = 0, t_slicot = 0;
  const int inner = n <= 16 ? 200 : (n <= 50 ? 40 : (n <= 100 ? 8 : 1));
  for (auto _ : state) {
    const double t0 = cpu_now();
    for (int k = 0; k < inner; ++k) benchmark::DoNotOptimize(ours_once<Eigen::Dynamic>(A, Q, oe));
    const double t1 = cpu_now();
    for (int k = 0; k < inner; ++k) benchmark::DoNotOptimize(ours_once<Eigen::Dynamic>(A, Q, ol));
    const double t2 = cpu_now();
#ifdef ASE_HAVE_SLICOT
    for (int k = 0; k < inner; ++k) benchmark::DoNotOptimize(slicot_once(w, A, Q, &info));
#endif
    const double t3 = cpu_now();
    t_eigen += t1 - t0;
    t_lapack += t2 - t1;
    t_slicot += t3 - t2;
  }
  const double iters = double(state.iterations()) * inner;
  state.counters["n"] = double(n);
  state.counters["eigen_us"] = 1e6 * t_eigen / iters;
  state.counters["lapack_us"] = 1e6 * t_lapack / iters;
  state.counters["lapack/eigen"] = t_lapack / t_eigen;
#ifdef ASE_HAVE_SLICOT
  state.counters["slicot_us"] = 1e6 * t_slicot / iters;
  state.counters["eigen/slicot"] = t_eigen / t_slicot;
  state.counters["lapack/slicot"] = t_lapack / t_slicot;
#endif
}
#endif

// The Schur form alone: ours, dgees and Eigen's RealSchur on the same matrix, same loop.
static void BM_RealSchur(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const Eigen::MatrixXd A = stable_matrix(n, 1);
  Eigen::MatrixXd T(n, n), U(n, n);
  std::string msg;
  {
    T = A;
    ase::linalg::real_schur(T, U, msg);
    state.counters["backward_error"] = (A - U * T * U.transpose()).norm() / A.norm();
  }
  Eigen::RealSchur<Eigen::MatrixXd> eigen_schur(n);
#ifdef ASE_USE_LAPACK
  Eigen::VectorXd wr, wi;
#endif
  double t_ours = 0, t_dgees = 0, t_eigen = 0;
  const int inner = n <= 16 ? 200 : (n <= 50 ? 20 : 2);
  // thread CPU time of `inner` calls
  const auto timed = [&](auto&& call) {
    const double t0 = cpu_now();
    for (int k = 0; k < inner; ++k) call();
    return cpu_now() - t0;
  };
  for (auto _ : state) {
    t_ours += timed([&] {
      T = A;
      benchmark::DoNotOptimize(ase::linalg::real_schur(T, U, msg));
    });
#ifdef ASE_USE_LAPACK
    t_dgees += timed([&] {
      T = A;
      benchmark::DoNotOptimize(ase::linalg::lapack::real_schur(T, U, wr, wi, msg));
    });
#endif
    t_eigen += timed([&] { benchmark::DoNotOptimize(eigen_schur.compute(A, true).matrixT().data()); });
  }
  const double per_call = 1e6 / (double(state.iterations()) * inner);
  state.counters["n"] = double(n);
  state.counters["ours_us"] = t_ours * per_call;
  state.counters["eigen_us"] = t_eigen * per_call;
  state.counters["ours/eigen"] = t_ours / t_eigen;
#ifdef ASE_USE_LAPACK
  state.counters["dgees_us"] = t_dgees * per_call;
  state.counters["ours/dgees"] = t_ours / t_dgees;
#else
  (void)t_dgees;
#endif
}

// C X C^T only (gust RMS): solve_output vs the full solve + C X C^T (and SB03MD + C X C^T).
static void BM_Output(benchmark::State& state) {
  const Eigen::Index n = state.range(0), p = 10;
  const Eigen::MatrixXd A = stable_matrix(n, 1);
  std::srand(5);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  const Eigen::MatrixXd C = Eigen::MatrixXd::Random(p, n);
  const Eigen::MatrixXd Q = b * b.transpose();
  const auto opt = fast_options();
  {
    ase::linalg::Lyapunov<> l(A);
    const Eigen::MatrixXd Yf = C * l.solve(Q).X * C.transpose();
    const auto out = l.solve_output(b, C);
    state.counters["rel_diff_output_vs_full"] = (out.X - Yf).norm() / Yf.norm();
    state.counters["residual_output"] = out.residual;
  }
#ifdef ASE_HAVE_SLICOT
  SlicotWork w{int(n)};
  int info = 0;
#endif
  double t_out = 0, t_full = 0, t_slicot = 0;
  const int inner = n <= 16 ? 200 : (n <= 50 ? 40 : (n <= 100 ? 8 : 1));
  Eigen::MatrixXd Y(p, p);
  for (auto _ : state) {
    const double t0 = cpu_now();
    for (int k = 0; k < inner; ++k) {
      ase::linalg::Lyapunov<> l(A, opt);
      benchmark::DoNotOptimize(l.solve_output(b, C).X.data());
    }
    const double t1 = cpu_now();
    for (int k = 0; k < inner; ++k) {
      ase::linalg::Lyapunov<> l(A, opt);
      const auto r = l.solve(Q);
      Y.noalias() = C * r.X * C.transpose();
      benchmark::DoNotOptimize(Y.data());
    }
    const double t2 = cpu_now();
#ifdef ASE_HAVE_SLICOT
    for (int k = 0; k < inner; ++k) {
      slicot_once(w, A, Q, &info);
      Y.noalias() = C * w.c * C.transpose();
      benchmark::DoNotOptimize(Y.data());
    }
#endif
    const double t3 = cpu_now();
    t_out += t1 - t0;
    t_full += t2 - t1;
    t_slicot += t3 - t2;
  }
  const double iters = double(state.iterations()) * inner;
  state.counters["n"] = double(n);
  state.counters["output_us"] = 1e6 * t_out / iters;
  state.counters["full_us"] = 1e6 * t_full / iters;
  state.counters["output/full"] = t_out / t_full;
#ifdef ASE_HAVE_SLICOT
  state.counters["output/slicot"] = t_out / t_slicot;
  state.counters["full/slicot"] = t_full / t_slicot;
#endif
}

// 20 extra right-hand sides: one Schur form reused vs 20 independent solves.
template <int N>
static void BM_Reuse(benchmark::State& state) {
  const Eigen::Index n = N == Eigen::Dynamic ? state.range(0) : N;
  const Eigen::Matrix<double, N, N> A = stable_matrix(n, 3);
  std::vector<Eigen::Matrix<double, N, N>> Qs;
  for (int k = 0; k < 20; ++k) Qs.push_back(spd_matrix(n, 10 + k));
  double t_reuse = 0, t_scratch = 0;
  for (auto _ : state) {
    const double t0 = cpu_now();
    {
      ase::linalg::Lyapunov<double, N> lyap(A, fast_options());
      for (const auto& Q : Qs) benchmark::DoNotOptimize(lyap.solve(Q).X.data());
    }
    const double t1 = cpu_now();
    for (const auto& Q : Qs) benchmark::DoNotOptimize(ours_once<N>(A, Q));
    const double t2 = cpu_now();
    t_reuse += (t1 - t0);
    t_scratch += (t2 - t1);
  }
  state.counters["n"] = double(n);
  state.counters["reuse/scratch"] = t_reuse / t_scratch;
}

BENCHMARK_TEMPLATE(BM_Ours, 4);
BENCHMARK_TEMPLATE(BM_Ours, 8);
BENCHMARK_TEMPLATE(BM_Ours, 16);
BENCHMARK_TEMPLATE(BM_Ours, Eigen::Dynamic)->Arg(50)->Arg(100)->Arg(200)->Arg(400)
    ->Unit(benchmark::kMillisecond);
#ifdef ASE_HAVE_SLICOT
BENCHMARK(BM_Slicot)->Arg(4)->Arg(8)->Arg(16)->Arg(50)->Arg(100)->Arg(200)->Arg(400)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Ratio, 4);
BENCHMARK_TEMPLATE(BM_Ratio, 8);
BENCHMARK_TEMPLATE(BM_Ratio, 16);
BENCHMARK_TEMPLATE(BM_Ratio, Eigen::Dynamic)->Arg(50)->Arg(100)->Arg(200)->Arg(400)
    ->Unit(benchmark::kMillisecond);
#endif
#ifdef ASE_USE_LAPACK
BENCHMARK(BM_Backends)->Arg(4)->Arg(8)->Arg(16)->Arg(50)->Arg(100)->Arg(200)->Arg(400)
    ->Unit(benchmark::kMillisecond);
#endif
BENCHMARK(BM_RealSchur)->Arg(4)->Arg(8)->Arg(16)->Arg(32)->Arg(50)->Arg(100)->Arg(128)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Output)->Arg(16)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Reuse, 8);
BENCHMARK_TEMPLATE(BM_Reuse, 16);
BENCHMARK_TEMPLATE(BM_Reuse, Eigen::Dynamic)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
#ifndef ASE_HAVE_SLICOT
  std::printf("bench_lyapunov: SLICOT not available (ASE_HAVE_SLICOT undefined); "
              "the SB03MD comparison is skipped.\n");
#endif
#ifndef ASE_USE_LAPACK
  std::printf("bench_lyapunov: LAPACK backend not compiled in (ASE_USE_LAPACK undefined); "
              "BM_Backends is skipped.\n");
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
