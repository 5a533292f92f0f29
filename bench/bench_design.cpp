// Benchmarks of ase/design/evaluate.hpp: one design iteration (every constraint value and
// the analytic Jacobian, the rational approximation held fixed) against one analysis of the
// same design, for 10 and 50 design variables on the typical section with a control flap
// (tests/design/design_models.hpp: damping at two velocities, two roots and KS, open- and
// closed-loop flutter speed, gain and phase margin, two σ_min, gust RMS, a frequency bound),
// and for 10 variables with a compensator whose rate pole is one of them.
//
// BM_values is the analysis of the design loop (evaluate() without gradients: the same
// sweeps, margins and gust response); BM_analyze is analysis::analyze of the problem at the
// design (the fit, the sweeps, p-k, margins and gust of the `ase` program); BM_iteration
// reports `over_values` and `over_analyze`, the ratios of CPU times measured in the same run
// (run with --benchmark_min_time=2 or more for stable ratios).
#include <benchmark/benchmark.h>

#include <ase/design.hpp>

#include <ctime>
#include <map>
#include <random>

#include "../tests/design/design_models.hpp"

namespace {
namespace ds = ase::design;

/// The section design with n variables: the pitch-rate gain and n - 1 structural variables
/// with random symmetric dK and dM of 5 % and 1 % of the structure's scale. `control`: the
/// compensated section (a control element between the sensors and the gains) with its rate
/// pole as the last of the n variables in place of a structural one.
ds::DesignProblem problem(int n, bool control) {
  ds::DesignProblem d = design_models::section_design();
  if (control) d.analysis = design_models::with_gust(ase_test::compensated_section_problem());
  const std::vector<ds::Variable> base = design_models::section_variables(d.analysis);
  d.variables = {base[2]};
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::MatrixXd& K = d.analysis.structure.Khh;
  const Eigen::MatrixXd& M = d.analysis.structure.Mhh;
  for (int i = 1; i < n; ++i) {
    ds::Variable v;
    v.name = "v" + std::to_string(i);
    v.baseline = v.initial = 0.0;
    v.lower = -1.0;
    v.upper = 1.0;
    Eigen::Matrix2d a, b;
    a << u(gen), u(gen), 0, u(gen);
    b << u(gen), u(gen), 0, u(gen);
    a(1, 0) = a(0, 1);
    b(1, 0) = b(0, 1);
    v.dK = 0.05 * K.cwiseAbs().maxCoeff() * a;
    v.dM = 0.01 * M.cwiseAbs().maxCoeff() * b;
    v.mass = 1.0;
    d.variables.push_back(v);
  }
  if (control)
    d.variables.back() = design_models::element_variable("rate_pole", "comp", ds::ElementMatrix::A, 1, 1, -15.0, -30.0, -5.0);
  return d;
}

/// A benchmark's case: range(0) variables, range(1) = 1 with a control-element variable.
int key(const benchmark::State& state) { return int(2 * state.range(0) + state.range(1)); }

struct Fixture {
  ds::DesignProblem p;
  ds::Context c;
  Eigen::VectorXd v;
};
Fixture& fixture(const benchmark::State& state) {
  static std::map<int, Fixture> f;
  const int n = key(state);
  auto it = f.find(n);
  if (it == f.end()) {
    Fixture x;
    x.p = problem(int(state.range(0)), state.range(1) != 0);
    x.c = ds::prepare(x.p, ds::baseline_fit(x.p));
    x.v = ds::initial_design(x.p);
    it = f.emplace(n, std::move(x)).first;
  }
  return it->second;
}
std::map<int, double>& seconds(const char* what) {
  static std::map<std::string, std::map<int, double>> m;
  return m[what];
}

/// CPU time of the process (every thread the evaluation uses), not wall time: the machine
/// the benchmark runs on may be shared.
double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

template <class F>
void timed(benchmark::State& state, const char* what, F&& f) {
  double total = 0;
  std::int64_t k = 0;
  for (auto _ : state) {
    const double t0 = cpu_seconds();
    f();
    total += cpu_seconds() - t0;
    ++k;
  }
  seconds(what)[key(state)] = total / double(k);
}

void BM_values(benchmark::State& state) {
  Fixture& x = fixture(state);
  ds::EvaluateOptions o;
  o.gradients = false;
  timed(state, "values", [&] { benchmark::DoNotOptimize(ds::evaluate(x.p, x.c, x.v, o).objective); });
}

void BM_analyze(benchmark::State& state) {
  Fixture& x = fixture(state);
  const ase::analysis::Problem q = ds::problem_at(x.p, x.v);
  timed(state, "analyze", [&] {
    const ase::analysis::AnalysisResult r = ase::analysis::analyze(q, ase::analysis::AnalysisOptions{});
    benchmark::DoNotOptimize(r.status);
  });
}

void BM_iteration(benchmark::State& state) {
  const int n = key(state);
  Fixture& x = fixture(state);
  timed(state, "iteration", [&] { benchmark::DoNotOptimize(ds::evaluate(x.p, x.c, x.v).objective); });
  const double it = seconds("iteration")[n];
  if (seconds("values").count(n)) state.counters["over_values"] = it / seconds("values")[n];
  if (seconds("analyze").count(n)) state.counters["over_analyze"] = it / seconds("analyze")[n];
  state.counters["rows"] = double(ds::evaluate(x.p, x.c, x.v).rows.size());
}

}  // namespace

// {variables, control-element variable}
BENCHMARK(BM_values)->Args({10, 0})->Args({50, 0})->Args({10, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_analyze)->Args({10, 0})->Args({50, 0})->Args({10, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_iteration)->Args({10, 0})->Args({50, 0})->Args({10, 1})->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
