// Benchmarks of ase/analysis/validated_flutter.hpp: what the automatic mode (p-k
// sweep, fits matched at the p-k flutter point, state-space sweeps, per-crossing
// comparison, adaptation) costs against the plain pipeline it replaces (one
// default minimum-state fit + one state-space sweep), on the same problem.
//
// BM_single runs first for each case and records its time; BM_validated reports
// `validated_over_single`, the ratio measured in the same run, and the number of
// fits the adaptation tried (`attempts`) and the aerodynamic states it kept.
#include <benchmark/benchmark.h>

#include <ase/analysis/validated_flutter.hpp>
#include <ase/models/strip_wing.hpp>
#include <ase/models/typical_section.hpp>

#include <chrono>
#include <map>

namespace {
namespace an = ase::analysis;

struct Case {
  ase::models::ModelData model;
  ase::flutter::SweepCase sweep;
};

Case make_case(int which) {
  Case c;
  if (which == 0) {  // 2-DOF typical section, 14 tabulated k
    Eigen::VectorXd k(14);
    for (int l = 0; l < 14; ++l) k(l) = 1.5 * (l / 13.0) * (l / 13.0);
    c.model = ase::models::typical_section(ase::models::TypicalSectionParams{}, k);
    c.sweep.velocities = Eigen::VectorXd::LinSpaced(11, 0.5, 3.0) * c.model.reference_speed;
    c.sweep.n_dev = 8;
  } else {  // free-free strip wing: rigid-body modes, 2 uncoupled modes, k = 0.001..10
    c.model = ase::models::free_free_strip_wing();
    c.sweep.velocities = Eigen::VectorXd::LinSpaced(13, 20, 260);
    c.sweep.n_dev = 6;
  }
  c.sweep.density = c.model.density;
  c.sweep.semichord = c.model.semichord;
  return c;
}

std::map<int, double>& single_seconds() {
  static std::map<int, double> m;
  return m;
}

void BM_single(benchmark::State& state) {
  const Case c = make_case(int(state.range(0)));
  an::ValidatedFlutterOptions o;
  o.validate = false;  // one default fit (4 lags, default roots) + one sweep
  double total = 0;
  std::int64_t n = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const an::ValidatedFlutterResult r = an::validated_flutter(c.model.structure, c.model.table, c.sweep, o);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++n;
    benchmark::DoNotOptimize(r.flutter_speed);
  }
  single_seconds()[int(state.range(0))] = total / double(std::max<std::int64_t>(n, 1));
}

void BM_validated(benchmark::State& state) {
  const Case c = make_case(int(state.range(0)));
  const an::ValidatedFlutterOptions o;
  double total = 0;
  std::int64_t n = 0;
  an::ValidatedFlutterResult r;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    r = an::validated_flutter(c.model.structure, c.model.table, c.sweep, o);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++n;
    benchmark::DoNotOptimize(r.flutter_speed);
  }
  const double per = total / double(std::max<std::int64_t>(n, 1));
  if (single_seconds().count(int(state.range(0))))
    state.counters["validated_over_single"] = per / single_seconds()[int(state.range(0))];
  state.counters["attempts"] = double(r.attempts.size());
  state.counters["aero_states"] = double(r.aero_states());
  state.counters["validated"] = r.validated ? 1.0 : 0.0;
}
}  // namespace

// case 0: typical section; case 1: free-free strip wing
BENCHMARK(BM_single)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_validated)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
