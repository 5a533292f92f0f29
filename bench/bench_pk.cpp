// p-k benchmarks: Newton on the n_h x n_h flutter matrix (PkSolver::newton, the
// default) against the NASTRAN-style PK baseline (PkSolver::eigen: every mode at every
// velocity, one full eigen-solution of the 2 n_h first-order system per iteration,
// continuation from the previous velocity), on exact rational random models
// (tests/flutter/pk_models.hpp: random SPD M, K, frequencies 1 to 20; Q at k = 0 and 19 k
// from 0.01 to 2, i.e. 20 k) with 57 sweep velocities from 1 to 20. Ratios: divide the
// two rows of one n_h in the same run. Counters: roots solved by Newton and by the eigen
// iteration, roots Newton left doubtful and the eigen-solutions they shared, the reasons
// (PkDoubtCounts), the eigen-solutions of the separation of modes on one root, crossings,
// and an estimate of the peak working memory (bytes).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "ase/flutter/pk.hpp"
#include "flutter/pk_models.hpp"

namespace {

ase::flutter::SweepCase pk_case() {
  ase::flutter::SweepCase c;
  c.velocities.resize(2);
  c.velocities << 1.0, 20.0;
  c.n_dev = 56;  // 57 velocities
  c.density = 1.0;
  c.semichord = 1.0;
  return c;
}

void run(benchmark::State& st, ase::flutter::PkSolver solver) {
  const Eigen::Index nh = st.range(0);
  const ase_test::RationalPkModel m = ase_test::rational_pk_model(nh, 7u, {50.0, 120.0});
  ase::flutter::PkOptions o;
  o.solver = solver;
  o.threads = int(st.range(1));
  Eigen::Index newton = 0, eigen = 0, doubtful = 0, solutions = 0, crossings = 0, separate = 0;
  ase::flutter::PkDoubtCounts prediction, previous, shared;
  for (auto _ : st) {
    const ase::flutter::PkSweep pk = ase::flutter::pk_sweep(m.structure, m.table, pk_case(), o);
    newton = pk.newton_roots;
    eigen = pk.eigen_roots;
    doubtful = pk.doubtful_roots;
    solutions = pk.eigen_solutions;
    crossings = Eigen::Index(pk.crossings.size());
    separate = pk.separate_solutions;
    prediction = pk.doubt_prediction;
    previous = pk.doubt_previous;
    shared = pk.doubt_shared;
    benchmark::DoNotOptimize(pk.roots.data());
  }
  const double n = double(nh), nk = double(m.table.k.size()), nt = double(o.threads);
  // the spline per worker (values and second derivatives, complex), the results, and the
  // per-worker matrices: Newton ~8 complex n_h^2; eigen 2 n_h x 2 n_h real system and
  // its Schur workspace (~4 of them)
  const double spline = nt * 2 * nk * n * n * 16, results = 57 * n * 40;
  const double work = solver == ase::flutter::PkSolver::newton ? nt * 8 * n * n * 16 : nt * 4 * 4 * n * n * 8;
  st.counters["modes"] = n;
  st.counters["newton_roots"] = double(newton);
  st.counters["eigen_roots"] = double(eigen);
  st.counters["doubtful_roots"] = double(doubtful);
  st.counters["eigen_solutions"] = double(solutions);
  st.counters["crossings"] = double(crossings);
  st.counters["separate_solutions"] = double(separate);
  // why roots were doubtful (PkDoubtCounts): after Newton from the prediction, from the
  // previous root, and from the shared eigenvalue (claimed twice there: the separation)
  st.counters["pred_far"] = double(prediction.moved_far);
  st.counters["pred_switch"] = double(prediction.switching);
  st.counters["prev_far"] = double(previous.moved_far);
  st.counters["shared_claimed"] = double(shared.claimed_twice);
  st.counters["peak_bytes_estimate"] = spline + results + work;
}

void BM_pk_newton(benchmark::State& st) { run(st, ase::flutter::PkSolver::newton); }
void BM_pk_eigen_baseline(benchmark::State& st) { run(st, ase::flutter::PkSolver::eigen); }

BENCHMARK(BM_pk_newton)
    ->Args({20, 1})->Args({40, 1})->Args({80, 1})->Args({100, 1})->Args({40, 2})->Args({100, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
// the baseline costs ~n_h^4 (40 modes: ~15 s): 20 and 40 modes only
BENCHMARK(BM_pk_eigen_baseline)->Args({20, 1})->Args({40, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
