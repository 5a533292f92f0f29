// What a dual<double, N> costs against double in an LU solve (N = 1, 4, 16).
//
// Each benchmark factorizes and solves an n x n system. BM_lu_ratio<dual> carries
// N derivative directions through Eigen's PartialPivLU in dual arithmetic;
// BM_dual_lu_ratio solves the same system with ase::linalg::DualPartialPivLU (one
// double LU of the value part, the N derivative right-hand sides in one multi-column
// solve). The counter "ratio_vs_double" is the time per solve divided by the double
// solve of the same n measured in the same run; a table of both ratios side by side
// is printed at the end. Times are process CPU time (std::clock, single-threaded), so the
// ratios survive a loaded machine.
#include <ase/core/dual.hpp>
#include <ase/linalg/dual_solve.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace {

std::map<int, double>& double_times() {
  static std::map<int, double> t;
  return t;
}
// ratio_vs_double by (kind, N, n); kind 0 = Eigen dual LU, 1 = DualPartialPivLU
std::map<std::tuple<int, int, int>, double>& ratios() {
  static std::map<std::tuple<int, int, int>, double> r;
  return r;
}
std::mutex& times_mutex() {
  static std::mutex m;
  return m;
}

template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> make_matrix(int n, int dirs) {
  Eigen::MatrixXd A0 = Eigen::MatrixXd::Random(n, n) + n * Eigen::MatrixXd::Identity(n, n);
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> A(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if constexpr (std::is_same_v<S, double>) {
        A(i, j) = A0(i, j);
      } else {
        A(i, j) = S(A0(i, j));
        A(i, j).derivatives().setZero(dirs);
        A(i, j).derivatives()((i + j) % dirs) = 1.0;
      }
    }
  return A;
}

// Times are compared in one process: the fixture records the double time for each n
// and the dual runs report their ratio against it.
template <class S, int N>
void BM_lu_ratio(benchmark::State& state) {
  const int n = int(state.range(0));
  const auto A = make_matrix<S>(n, N == 0 ? 1 : N);
  Eigen::Matrix<S, Eigen::Dynamic, 1> b(n);
  for (int i = 0; i < n; ++i) b(i) = S(1.0 + i);
  const std::clock_t t0 = std::clock();
  for (auto _ : state) {
    Eigen::PartialPivLU<Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>> lu(A);
    Eigen::Matrix<S, Eigen::Dynamic, 1> x = lu.solve(b);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  const double secs = double(std::clock() - t0) / CLOCKS_PER_SEC;
  const double per = secs / double(std::max<benchmark::IterationCount>(1, state.iterations()));
  std::lock_guard<std::mutex> lock(times_mutex());
  if constexpr (std::is_same_v<S, double>) {
    double_times()[n] = per;
  } else {
    const auto it = double_times().find(n);
    if (it != double_times().end() && it->second > 0) {
      state.counters["ratio_vs_double"] = per / it->second;
      ratios()[{0, N, n}] = per / it->second;
    }
  }
}

// The same solve through ase::linalg::DualPartialPivLU (factorization included).
template <int N>
void BM_dual_lu_ratio(benchmark::State& state) {
  using S = ase::dual<double, N>;
  const int n = int(state.range(0));
  const auto A = make_matrix<S>(n, N);
  Eigen::Matrix<S, Eigen::Dynamic, 1> b(n);
  for (int i = 0; i < n; ++i) b(i) = S(1.0 + i);
  const std::clock_t t0 = std::clock();
  for (auto _ : state) {
    const ase::linalg::DualPartialPivLU<double, N> lu(A);
    Eigen::Matrix<S, Eigen::Dynamic, 1> x = lu.solve(b);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  const double secs = double(std::clock() - t0) / CLOCKS_PER_SEC;
  const double per = secs / double(std::max<benchmark::IterationCount>(1, state.iterations()));
  std::lock_guard<std::mutex> lock(times_mutex());
  const auto it = double_times().find(n);
  if (it != double_times().end() && it->second > 0) {
    state.counters["ratio_vs_double"] = per / it->second;
    ratios()[{1, N, n}] = per / it->second;
  }
}

using D1 = ase::dual<double, 1>;
using D4 = ase::dual<double, 4>;
using D16 = ase::dual<double, 16>;

}  // namespace

BENCHMARK_TEMPLATE(BM_lu_ratio, double, 0)->Arg(10)->Arg(50)->Arg(200);
BENCHMARK_TEMPLATE(BM_lu_ratio, D1, 1)->Arg(10)->Arg(50)->Arg(200);
BENCHMARK_TEMPLATE(BM_lu_ratio, D4, 4)->Arg(10)->Arg(50)->Arg(200);
BENCHMARK_TEMPLATE(BM_lu_ratio, D16, 16)->Arg(10)->Arg(50)->Arg(200);
BENCHMARK_TEMPLATE(BM_dual_lu_ratio, 1)->Arg(10)->Arg(50)->Arg(200);
BENCHMARK_TEMPLATE(BM_dual_lu_ratio, 4)->Arg(10)->Arg(50)->Arg(200);
BENCHMARK_TEMPLATE(BM_dual_lu_ratio, 16)->Arg(10)->Arg(50)->Arg(200);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  std::printf("\nLU solve, time / double LU solve of the same n (same run):\n");
  std::printf("%4s %5s %16s %18s\n", "N", "n", "Eigen dual LU", "DualPartialPivLU");
  for (int N : {1, 4, 16})
    for (int n : {10, 50, 200}) {
      const auto e = ratios().find({0, N, n});
      const auto f = ratios().find({1, N, n});
      if (e == ratios().end() && f == ratios().end()) continue;
      std::printf("%4d %5d %16.2f %18.2f\n", N, n, e == ratios().end() ? 0.0 : e->second,
                  f == ratios().end() ? 0.0 : f->second);
    }
  benchmark::Shutdown();
  return 0;
}
