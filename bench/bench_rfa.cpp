// Benchmarks of the chapter-3 fitter: one minimum-state D->E iteration with the
// reduced solve (3.13)-(3.16) against the dense normal equations (3.9), the
// Roger fit, and a whole 50-iteration minimum-state fit.
//
// Problem: 14 reduced frequencies, nh modes, 2 extra columns (1 control, 1 gust),
// n_l lag roots, data from a random rational model plus noise (so the
// iteration does not converge early). The dense benchmark runs first for each
// size and records its time; the reduced one reports `dense_over_reduced`, the
// ratio measured in the same run. The dense case at nh = 100 costs seconds per
// iteration and is pinned to Iterations(1).
//
// Solver argument: 0 = reduced with the per-term blocks cached (TermSolver::cache_terms,
// as MinimumState::run does: the steady-state cost of an iteration), 1 = dense,
// 2 = reduced without the cache (every solve rebuilds its blocks: the cost of the first
// iteration of a fit, and of the reduced path before the blocks were cached).
// `flop` is the operation count of the cached reduced iteration (per term: the scaled
// sum of its block into the n_l x n_l system, 3 n(n+1)/2 + 2n, and the recovery of
// its local unknowns, 7n + 8; per row / column one LDLT and solve, n^3/3 + 2n^2);
// `GFLOPs` = flop / thread CPU time. BM_gemm_rate (`flop_rate`) gives the Eigen GEMM rate for scale.
#include <benchmark/benchmark.h>

#include <ase/models/synthetic.hpp>
#include <ase/rfa/fitter.hpp>

#include <ctime>
#include <map>
#include <random>

namespace {
namespace rfa = ase::rfa;

struct Problem {
  ase::AeroTable table;
  Eigen::VectorXd roots;
  std::vector<Eigen::MatrixXd> W;
  rfa::ConstraintGrid grid;
};

Problem make_problem(Eigen::Index nh, Eigen::Index nl) {
  ase::models::SyntheticOptions o;
  o.nh = nh; o.nc = 1; o.ng = 1; o.lags = nl; o.seed = 3;
  Eigen::VectorXd k(14);
  for (int i = 0; i < 14; ++i) k(i) = 2.0 * double(i * i) / 169.0;
  Problem p;
  p.table = ase::models::synthetic_rational(o, k).table;
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> U(-0.05, 0.05);
  for (std::size_t l = 1; l < p.table.Q.size(); ++l)
    for (Eigen::Index j = 0; j < p.table.cols(); ++j)
      for (Eigen::Index i = 0; i < p.table.rows(); ++i) p.table.Q[l](i, j) += std::complex<double>(U(gen), U(gen));
  p.roots = rfa::default_roots(nl, k.maxCoeff());
  p.W = rfa::UniformWeighting{}.weights(p.table);
  rfa::ConstraintOptions co;
  p.grid = rfa::resolve_constraints("bench", p.table, rfa::TermConstraint{}, co);
  return p;
}

/// One D step (3.12) followed by one E step (3.11), as in the iteration.
template <int NL>
void one_iteration(rfa::detail::TermSolver<double, NL>& ts, const Problem& p, rfa::Solver s,
                   Eigen::MatrixXd& A0, Eigen::MatrixXd& A1, Eigen::MatrixXd& A2, Eigen::MatrixXd& D,
                   Eigen::MatrixXd& E) {
  const Eigen::Index nh = p.table.nh, nc = p.table.cols();
  std::vector<rfa::detail::Term> rows(static_cast<std::size_t>(nc)), cols(static_cast<std::size_t>(nh));
  Eigen::Matrix<double, NL, 1> x(p.roots.size());
  {
    const Eigen::Matrix<double, NL, Eigen::Dynamic> P = E;
    for (Eigen::Index i = 0; i < nh; ++i) {
      for (Eigen::Index j = 0; j < nc; ++j) rows[std::size_t(j)] = rfa::detail::Term{i, j};
      ts.solve(s, rows, P, x, A0, A1, A2);
      D.row(i) = x.transpose();
    }
  }
  {
    const Eigen::Matrix<double, NL, Eigen::Dynamic> P = D.transpose();
    for (Eigen::Index j = 0; j < nc; ++j) {
      for (Eigen::Index i = 0; i < nh; ++i) cols[std::size_t(i)] = rfa::detail::Term{i, j};
      ts.solve(s, cols, P, x, A0, A1, A2);
      E.col(j) = x;
    }
  }
}

// Thread CPU time: the machine is shared, wall-clock time would measure the load.
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::map<std::pair<int, int>, double>& dense_seconds() {
  static std::map<std::pair<int, int>, double> m;
  return m;
}

template <int NL>
void BM_iteration(benchmark::State& state) {
  const Eigen::Index nh = state.range(0), nl = state.range(1);
  const rfa::Solver solver = state.range(2) == 1 ? rfa::Solver::dense : rfa::Solver::reduced;
  const Problem p = make_problem(nh, nl);
  const Eigen::Matrix<double, NL, 1> r = p.roots;
  rfa::detail::TermSolver<double, NL> ts(p.table, p.W, p.grid, r);
  if (state.range(2) == 0) ts.cache_terms(nh * p.table.cols());
  Eigen::MatrixXd A0 = Eigen::MatrixXd::Zero(nh, p.table.cols()), A1 = A0, A2 = A0;
  Eigen::MatrixXd D = Eigen::MatrixXd::Ones(nh, nl), E = Eigen::MatrixXd::Ones(nl, p.table.cols());
  for (Eigen::Index i = 0; i < nh; ++i) D(i, i % nl) += 1.0;
  one_iteration<NL>(ts, p, rfa::Solver::reduced, A0, A1, A2, D, E);  // leave the trivial start
  double total = 0;
  std::int64_t n = 0;
  for (auto _ : state) {
    const double t0 = cpu_now();
    one_iteration<NL>(ts, p, solver, A0, A1, A2, D, E);
    total += cpu_now() - t0;
    ++n;
    benchmark::DoNotOptimize(E.data());
    benchmark::ClobberMemory();
  }
  const double per = total / double(std::max<std::int64_t>(n, 1));
  const auto key = std::make_pair(int(nh), int(nl));
  if (solver == rfa::Solver::dense) {
    dense_seconds()[key] = per;
  } else if (dense_seconds().count(key)) {
    state.counters["dense_over_reduced"] = dense_seconds()[key] / per;
  }
  if (state.range(2) == 0) {
    const double nt = double(nh) * double(p.table.cols()), n = double(nl);
    const double flop = 2 * nt * (1.5 * n * (n + 1) + 9 * n + 8) +
                        double(nh + p.table.cols()) * (n * n * n / 3 + 2 * n * n);
    state.counters["flop"] = flop;
    state.counters["GFLOPs"] = flop / per * 1e-9;
  }
  state.counters["nh"] = double(nh);
  state.counters["nl"] = double(nl);
}

/// Reference rate: Eigen GEMM C = A B at n x n (flop 2 n^3).
void BM_gemm_rate(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n), B = Eigen::MatrixXd::Random(n, n);
  Eigen::MatrixXd C(n, n);
  for (auto _ : state) {
    C.noalias() = A * B;
    benchmark::DoNotOptimize(C.data());
    benchmark::ClobberMemory();
  }
  state.counters["flop_rate"] = benchmark::Counter(2.0 * double(n) * double(n) * double(n),
                                                benchmark::Counter::kIsIterationInvariantRate,
                                                benchmark::Counter::kIs1000);
}

void BM_roger_fit(benchmark::State& state) {
  const Problem p = make_problem(state.range(0), state.range(1));
  rfa::FitOptions o;
  for (auto _ : state) {
    rfa::FitResult<double> r = rfa::fit_roger(p.table, p.roots, o);
    benchmark::DoNotOptimize(r.error);
  }
}

void BM_minimum_state_fit_50(benchmark::State& state) {
  const Problem p = make_problem(state.range(0), state.range(1));
  rfa::FitOptions o;
  rfa::MinimumStateOptions ms;
  ms.max_iterations = 50;
  ms.tolerance = 0.0;  // run all 50 iterations
  int iters = 0;
  for (auto _ : state) {
    rfa::FitResult<double> r = rfa::fit_minimum_state(p.table, p.roots, o, ms);
    iters = r.iterations;
    benchmark::DoNotOptimize(r.error);
  }
  state.counters["iterations"] = iters;
}
}  // namespace

// nh = 3 with the lag count fixed at compile time (MinimumState<4>, <8>)
BENCHMARK_TEMPLATE(BM_iteration, 4)->Args({3, 4, 1})->Args({3, 4, 0})->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_iteration, 8)->Args({3, 8, 1})->Args({3, 8, 0})->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_iteration, Eigen::Dynamic)
    ->Args({10, 4, 1})->Args({10, 4, 0})->Args({10, 8, 1})->Args({10, 8, 0})
    ->Args({50, 4, 1})->Args({50, 4, 0})->Args({50, 8, 1})->Args({50, 8, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_iteration, Eigen::Dynamic)
    ->Args({100, 4, 1})->Args({100, 8, 1})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_iteration, Eigen::Dynamic)
    ->Args({100, 4, 0})->Args({100, 8, 0})->Args({100, 4, 2})->Args({100, 8, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_iteration, 8)->Args({100, 8, 0})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_gemm_rate)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_roger_fit)->Args({10, 4})->Args({100, 8})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_minimum_state_fit_50)->Args({100, 8})->Iterations(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
