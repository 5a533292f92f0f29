// SISO margins of random stable ASE-like loops, n_v = 20, 50, 100, 200:
// eigenvalue methods ((L, N) pencil for gain margins, Hamiltonian for phase
// margins, Newton refinement) against a frequency sweep with bracketed root
// refinement at equal accuracy: the sweep grid is the coarsest power-of-two
// multiple of 500 points (log-spaced, 1e-3..1e4 rad/s) that finds every crossing
// the eigenvalue method finds, with all margins equal to 1e-8.
// The eigenvalue method runs twice: with the default squared eigenproblems (size n in
// z = -omega^2, CrossingEigenproblem::squared) and with the full (2n+1) pencil and
// 2n Hamiltonian of the manual (CrossingEigenproblem::full, the earlier default).
// Counter "eig_over_sweep" (on the sweep rows) and the table printed at the end give
// eigenvalue time / sweep time for both, same run. Times are process CPU time
// (std::clock; everything is single-threaded), so that the ratios survive a loaded machine.
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <map>

#include "ase/margins.hpp"
#include "../tests/margins/support/random_loop.hpp"

namespace mg = ase::margins;

namespace {
struct Setup {
  mg::OpenLoop<double> ol;
  Eigen::VectorXd grid;
  int crossings = 0;
  bool matched = false;
};

bool same(const mg::SisoMargins<double>& a, const mg::SisoMargins<double>& b) {
  if (a.phase_crossovers.size() != b.phase_crossovers.size() ||
      a.gain_crossovers.size() != b.gain_crossovers.size())
    return false;
  const auto close = [](double x, double y) {
    return (std::isinf(x) && std::isinf(y) && (x > 0) == (y > 0)) ||
           std::abs(x - y) <= 1e-8 * std::max(std::abs(y), 1e-300);
  };
  return close(a.gm_upper_db, b.gm_upper_db) && close(a.gm_lower_db, b.gm_lower_db) &&
         close(a.pm_upper_deg, b.pm_upper_deg) && close(a.pm_lower_deg, b.pm_lower_deg);
}

const Setup& setup(int n) {
  static std::map<int, Setup> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Setup s;
  const auto r = ase_test::random_loop(n, 2, 2, 1000u + unsigned(n));
  s.ol = mg::open_loop(r.vehicle, r.G, 0, 1);
  const auto ref = mg::siso_margins(s.ol);
  s.crossings = int(ref.phase_crossovers.size() + ref.gain_crossovers.size());
  for (Eigen::Index N = 500; N <= 64000; N *= 2) {
    s.grid = mg::log_grid(1e-3, 1e4, N);
    if (same(mg::siso_margins_sweep(s.ol, s.grid), ref)) {
      s.matched = true;
      break;
    }
  }
  return cache.emplace(n, s).first->second;
}

std::map<int, double> t_eig, t_full, t_sweep;

void BM_siso_margins_eig(benchmark::State& state) {
  const int n = int(state.range(0));
  const Setup& s = setup(n);
  const std::clock_t t0 = std::clock();
  long it = 0;
  for (auto _ : state) {
    auto m = mg::siso_margins(s.ol);
    benchmark::DoNotOptimize(m.gm_upper_db);
    ++it;
  }
  t_eig[n] = double(std::clock() - t0) / CLOCKS_PER_SEC / double(it);
  state.counters["crossings"] = s.crossings;
}

void BM_siso_margins_eig_full(benchmark::State& state) {
  const int n = int(state.range(0));
  const Setup& s = setup(n);
  mg::SisoOptions opt;
  opt.eigenproblem = mg::CrossingEigenproblem::full;
  const std::clock_t t0 = std::clock();
  long it = 0;
  bool same_margins = true;
  for (auto _ : state) {
    auto m = mg::siso_margins(s.ol, opt);
    // compared before DoNotOptimize: with g++ and this libbenchmark it was seen to
    // clobber the double it is given (gm_upper_db read back as 0)
    if (it == 0) same_margins = same(m, mg::siso_margins(s.ol));
    benchmark::DoNotOptimize(m.gm_upper_db);
    ++it;
  }
  t_full[n] = double(std::clock() - t0) / CLOCKS_PER_SEC / double(it);
  state.counters["same_as_squared"] = same_margins ? 1 : 0;
}

void BM_siso_margins_sweep(benchmark::State& state) {
  const int n = int(state.range(0));
  const Setup& s = setup(n);
  const std::clock_t t0 = std::clock();
  long it = 0;
  for (auto _ : state) {
    auto m = mg::siso_margins_sweep(s.ol, s.grid);
    benchmark::DoNotOptimize(m.gm_upper_db);
    ++it;
  }
  t_sweep[n] = double(std::clock() - t0) / CLOCKS_PER_SEC / double(it);
  state.counters["grid_points"] = double(s.grid.size());
  state.counters["matched"] = s.matched ? 1 : 0;
  if (t_eig.count(n)) state.counters["eig_over_sweep"] = t_eig[n] / t_sweep[n];
  if (t_full.count(n)) state.counters["full_eig_over_sweep"] = t_full[n] / t_sweep[n];
}
}  // namespace

BENCHMARK(BM_siso_margins_eig)->Arg(20)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_siso_margins_eig_full)->Arg(20)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_siso_margins_sweep)->Arg(20)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  std::printf("\nSISO margins, eigenvalue method / sweep at equal accuracy, same run\n"
              "(squared: default n-size eigenproblems; full: (2n+1) pencil + 2n Hamiltonian):\n");
  std::printf("%6s %8s %12s %12s %12s %14s %12s %8s\n", "n_v", "grid", "squared[ms]", "full [ms]",
              "sweep [ms]", "squared/sweep", "full/sweep", "matched");
  for (const auto& [n, te] : t_eig) {
    if (!t_sweep.count(n)) continue;
    const Setup& s = setup(n);
    const double tf = t_full.count(n) ? t_full[n] : 0.0;
    std::printf("%6d %8ld %12.3f %12.3f %12.3f %14.2f %12.2f %8s\n", n, long(s.grid.size()), te * 1e3,
                tf * 1e3, t_sweep[n] * 1e3, te / t_sweep[n], tf / t_sweep[n], s.matched ? "yes" : "NO");
  }
  benchmark::Shutdown();
  return 0;
}
