// Flutter benchmarks: a 200-velocity boundary sweep of a synthetic plant with
// n_h = 50 modes and n_l = 8 aerodynamic states (serial vs threaded), and the
// eigenvalue sensitivities (5.18) to 20 design variables (analytic vs central
// differences, the baseline); BM_sweep_phases: the serial fraction of the sweep.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <complex>
#include <ctime>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "ase/flutter.hpp"
#include "ase/linalg/eigen_solver.hpp"
#include "synthetic_plant.hpp"

namespace {

constexpr Eigen::Index kNh = 50, kNl = 8;

// bench/synthetic_plant.hpp at n_h = 50, n_l = 8
struct SyntheticPlant : ase_bench::SyntheticPlant {
  SyntheticPlant() : ase_bench::SyntheticPlant(kNh, kNl, 30.0, 0.02) {}
};

ase::flutter::SweepCase sweep_case() {
  ase::flutter::SweepCase c;
  c.velocities.resize(2);
  c.velocities << 1.0, 40.0;
  c.n_dev = 199;  // 200 velocities
  c.density = 0.02;
  return c;
}

void BM_sweep(benchmark::State& st) {
  const SyntheticPlant plant;
  ase::flutter::SweepOptions o;
  o.threads = int(st.range(0));
  o.refine = false;
  std::size_t crossings = 0;
  for (auto _ : st) {
    const ase::flutter::FlutterSweep sw = ase::flutter::flutter_sweep(plant, sweep_case(), o);
    crossings = sw.crossings.size();
    benchmark::DoNotOptimize(sw.roots.data());
  }
  st.counters["threads"] = double(o.threads);
  st.counters["velocities"] = 200;
  st.counters["crossings"] = double(crossings);
}
BENCHMARK(BM_sweep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same sweep with eigenvalue-only decompositions and eigenvectors only where the
// branch order is in doubt (SweepVectors::when_ambiguous).
void BM_sweep_lazy(benchmark::State& st) {
  const SyntheticPlant plant;
  ase::flutter::SweepOptions o;
  o.threads = int(st.range(0));
  o.refine = false;
  o.vectors = ase::flutter::SweepVectors::when_ambiguous;
  Eigen::Index vector_points = 0;
  for (auto _ : st) {
    const ase::flutter::FlutterSweep sw = ase::flutter::flutter_sweep(plant, sweep_case(), o);
    vector_points = sw.vector_points;
    benchmark::DoNotOptimize(sw.roots.data());
  }
  st.counters["threads"] = double(o.threads);
  st.counters["vector_points"] = double(vector_points);
}
BENCHMARK(BM_sweep_lazy)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Where the time of a single-threaded BM_sweep goes (thread CPU time, each phase the
// minimum of 3 runs, so that the load of a shared machine matters little): the
// parallel part (system matrices and eigen-decompositions with vectors,
// detail::roots_at; the eigenvector correlations of consecutive points, mac_matrix)
// and the serial part (the branch ordering: the cost from the correlations and the
// assignment, as flutter_sweep does it), measured directly; `unaccounted_ms` is the
// whole sweep minus the three (crossing scan, copies; and the noise of a difference).
// Amdahl: 2 threads give 1 / (f + (1 - f) / 2) with f = serial_fraction (1.8x needs
// f <= 0.11).
double thread_cpu() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void BM_sweep_phases(benchmark::State& st) {
  const SyntheticPlant plant;
  ase::flutter::SweepOptions o;
  o.refine = false;
  const ase::flutter::SweepCase sc = sweep_case();
  const Eigen::VectorXd V = ase::flutter::sweep_velocities(sc.velocities, sc.n_dev);
  std::vector<ase::FlightCondition> cond;
  for (Eigen::Index k = 0; k < V.size(); ++k) cond.push_back(sc.condition(V(k)));
  const double big = 1e300;
  double t_eig = big, t_mac = big, t_order = big, t_sweep = big;
  for (auto _ : st) {
    for (int rep = 0; rep < 3; ++rep) {
      double t0 = thread_cpu();
      const std::vector<ase::flutter::Roots> R = ase::flutter::detail::roots_at(plant, cond, 1);
      t_eig = std::min(t_eig, thread_cpu() - t0);
      const Eigen::Index n = R[0].values.size();
      std::vector<Eigen::MatrixXd> M(R.size());
      t0 = thread_cpu();
      for (size_t k = 1; k < R.size(); ++k) M[k] = ase::flutter::mac_matrix(R[k - 1].vectors, R[k].vectors);
      t_mac = std::min(t_mac, thread_cpu() - t0);
      t0 = thread_cpu();
      Eigen::MatrixXcd roots(n, V.size());
      std::vector<Eigen::Index> perm(static_cast<size_t>(n));
      for (Eigen::Index i = 0; i < n; ++i) perm[size_t(i)] = i;
      roots.col(0) = R[0].values;
      for (Eigen::Index k = 1; k < V.size(); ++k) {
        Eigen::VectorXcd pred = roots.col(k - 1);
        if (k >= 2) pred += (V(k) - V(k - 1)) / (V(k - 1) - V(k - 2)) * (roots.col(k - 1) - roots.col(k - 2));
        Eigen::MatrixXd c(n, n);
        for (Eigen::Index i = 0; i < n; ++i) c.row(i) = M[size_t(k)].row(perm[size_t(i)]);
        perm = ase::flutter::assignment(ase::flutter::branch_cost_mac(pred, c, R[size_t(k)].values, o.tracking));
        for (Eigen::Index i = 0; i < n; ++i) roots(i, k) = R[size_t(k)].values(perm[size_t(i)]);
      }
      t_order = std::min(t_order, thread_cpu() - t0);
      benchmark::DoNotOptimize(roots.data());
      t0 = thread_cpu();
      const ase::flutter::FlutterSweep sw = ase::flutter::flutter_sweep(plant, sc, o);
      t_sweep = std::min(t_sweep, thread_cpu() - t0);
      benchmark::DoNotOptimize(sw.roots.data());
    }
  }
  const double parallel = t_eig + t_mac;
  st.counters["eig_ms"] = 1e3 * t_eig;
  st.counters["correlations_ms"] = 1e3 * t_mac;
  st.counters["ordering_ms"] = 1e3 * t_order;
  st.counters["sweep_ms"] = 1e3 * t_sweep;
  st.counters["unaccounted_ms"] = 1e3 * (t_sweep - parallel - t_order);
  st.counters["serial_fraction"] = t_order / (parallel + t_order);
  st.counters["amdahl_2_threads"] = (parallel + t_order) / (t_order + 0.5 * parallel);
}
BENCHMARK(BM_sweep_phases)->Unit(benchmark::kMillisecond)->Iterations(1);

struct SensitivitySetup {
  SyntheticPlant plant;
  ase::FlightCondition fc;
  Eigen::MatrixXd A;
  std::vector<Eigen::MatrixXd> dA;
  std::complex<double> lambda;
  SensitivitySetup() {
    fc.velocity = 20;
    fc.density = 0.02;
    A = plant(fc);
    const Eigen::Index n = A.rows();
    std::srand(7u);
    for (int i = 0; i < 20; ++i) {  // design changes act on the structural rows, as (4.36)
      Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
      d.block(kNh, 0, kNh, 2 * kNh + kNl) = 0.01 * Eigen::MatrixXd::Random(kNh, 2 * kNh + kNl);
      dA.push_back(d);
    }
    const auto r = ase::flutter::roots(A);
    Eigen::Index j = 0;
    (r.values.imag().array() > 0).select(r.values.real().array(), -1e300).maxCoeff(&j);
    lambda = r.values(j);
  }
};

void BM_sensitivity_analytic(benchmark::State& st) {
  const SensitivitySetup s;
  for (auto _ : st) {
    const ase::flutter::EigenPair p = ase::flutter::eigenvectors(s.A, s.lambda, kNh);
    const auto d = ase::flutter::eigenvalue_sensitivity(p, s.dA);
    benchmark::DoNotOptimize(d.dlambda.data());
  }
  st.counters["design_variables"] = 20;
}
BENCHMARK(BM_sensitivity_analytic)->Unit(benchmark::kMicrosecond);

void BM_sensitivity_central_differences(benchmark::State& st) {
  const SensitivitySetup s;
  const double h = 1e-6;
  for (auto _ : st) {
    Eigen::VectorXcd d(20);
    for (int i = 0; i < 20; ++i) {
      std::complex<double> l[2];
      for (int sgn = 0; sgn < 2; ++sgn) {
        const auto r = ase::flutter::roots(Eigen::MatrixXd(s.A + (sgn ? h : -h) * s.dA[size_t(i)]));
        Eigen::Index j = 0;
        (r.values.array() - s.lambda).abs().minCoeff(&j);
        l[sgn] = r.values(j);
      }
      d(i) = (l[1] - l[0]) / (2 * h);
    }
    benchmark::DoNotOptimize(d.data());
  }
  st.counters["design_variables"] = 20;
}
BENCHMARK(BM_sensitivity_central_differences)->Unit(benchmark::kMillisecond);

}  // namespace

// The real eigen-solver of the sweeps and p-k on its two backends (linalg::RealEigenSolver):
// LAPACK dgeev over Eigen's EigenSolver on one random n x n matrix, thread CPU time of each
// (the minimum of 3 runs of `reps` decompositions), with vectors (Arg 1: every sweep point
// and crossing-refinement step) and without (Arg 0: p-k's eigen-solutions). Counter
// `lapack_over_eigen` is the ratio. Run without OpenBLAS's threads (OPENBLAS_NUM_THREADS=1):
// the sweeps call it from their own threads.
void BM_eigen_backends(benchmark::State& st) {
  const Eigen::Index n = Eigen::Index(st.range(0));
  const bool vectors = st.range(1) != 0;
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
  const int reps = std::max(1, int(200000 / (n * n)));
  const auto time_of = [&](ase::linalg::Backend b) {
    ase::linalg::RealEigenSolver es(b);
    double best = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
      const double t0 = thread_cpu();
      for (int r = 0; r < reps; ++r) benchmark::DoNotOptimize(es.compute(A, vectors).eigenvalues().data());
      best = std::min(best, (thread_cpu() - t0) / reps);
    }
    return best;
  };
  double te = 0, tl = 0;
  for (auto _ : st) {
    te = time_of(ase::linalg::Backend::eigen);
    tl = ase::linalg::lapack_available ? time_of(ase::linalg::Backend::lapack) : te;
  }
  st.counters["eigen_ms"] = 1e3 * te;
  st.counters["lapack_ms"] = 1e3 * tl;
  st.counters["lapack_over_eigen"] = tl / te;
}
BENCHMARK(BM_eigen_backends)
    ->ArgsProduct({{50, 100, 200}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

BENCHMARK_MAIN();
