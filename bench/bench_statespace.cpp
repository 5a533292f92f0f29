// Chapter-4 model assembly: what fixed sizes and the block structure buy.
//
//  BM_plant_dynamic / BM_plant_fixed: aeroelastic + augmented plant of a
//    3-mode, 4-lag, 1-actuator section; counter "ratio_vs_dynamic".
//  BM_vehicle_rebuild / BM_vehicle_update: a design change through a full
//    gain_open_vehicle() vs update_plant() (plant blocks only); counter
//    "ratio_vs_rebuild".
//  BM_dAbar_structured / BM_dAbar_dual: dĀ_v/dv for 3 design variables by
//    (4.34)-(4.38) vs pushing dual numbers through the whole build; counter
//    "ratio_vs_dual".
#include <ase/core/dual.hpp>
#include <ase/statespace.hpp>
#include <ase/statespace/derivatives.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include <chrono>
#include <map>
#include <random>
#include <string>

namespace {

std::map<std::string, double>& times() {
  static std::map<std::string, double> t;
  return t;
}

Eigen::MatrixXd rnd(std::mt19937& g, Eigen::Index r, Eigen::Index c) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = u(g);
  return m;
}

struct Data {
  ase::modal::GeneralizedMatrices<double> st;
  ase::modal::GeneralizedMatrices<double, 3, 1> stf;
  ase::rfa::Approximation<double> ap;
  ase::FlightCondition fc{120.0, 1.2, 0.5};
  std::vector<ase::Sensor> sensors;
  std::vector<ase::Actuator> acts{{50.0, 1200.0, 15000.0, "flap"}};
  ase::statespace::StateSpaceX<double> control;
  std::vector<ase::statespace::Connection> fixed{{"nz", "K.u"}};  // gain loop: flap <- [th, K.y0, K.y1]
  Eigen::MatrixXd G = (Eigen::MatrixXd(1, 3) << 0.01, 0.5, 0.0).finished();
  std::vector<Eigen::MatrixXd> dK, dM;
  Data() {
    std::mt19937 g(1);
    const Eigen::MatrixXd x = rnd(g, 3, 3);
    st.Mhh = Eigen::MatrixXd::Identity(3, 3) + 0.1 * x * x.transpose();
    st.Khh = 40.0 * Eigen::MatrixXd::Identity(3, 3) + 3.0 * x * x.transpose();
    st.Bhh = 0.01 * st.Khh;
    st.Mhc = 0.1 * rnd(g, 3, 1);
    st.psi = Eigen::MatrixXd::Identity(3, 3);
    stf.Mhh = st.Mhh; stf.Khh = st.Khh; stf.Bhh = st.Bhh; stf.Mhc = st.Mhc; stf.psi = st.psi;
    stf.omega2 = st.Khh.diagonal();
    ap.nh = 3; ap.nc = 1; ap.ng = 0; ap.nl = 0;
    ap.A0 = rnd(g, 3, 4); ap.A1 = rnd(g, 3, 4); ap.A2 = 0.1 * rnd(g, 3, 4);
    ap.D = rnd(g, 3, 4); ap.E = rnd(g, 4, 4);
    ap.R = (Eigen::VectorXd(4) << -0.1, -0.3, -0.7, -1.2).finished();
    sensors = {{ase::SensorKind::acceleration, rnd(g, 1, 3), "nz"},
               {ase::SensorKind::displacement, rnd(g, 1, 3), "th"}};
    ase::statespace::ControlSystem cs;
    ase::statespace::StateSpaceX<double> K;
    K.A = rnd(g, 2, 2) - 3.0 * Eigen::MatrixXd::Identity(2, 2);
    K.B = rnd(g, 2, 1); K.C = rnd(g, 2, 2); K.D = 0.1 * rnd(g, 2, 1);
    cs.add_state_space("K", K);
    control = cs.assemble();
    for (int i = 0; i < 3; ++i) {
      dK.push_back(rnd(g, 3, 3));
      dM.push_back(0.1 * rnd(g, 3, 3));
    }
  }
};

const Data& data() {
  static const Data d;
  return d;
}

template <class F>
void timed(benchmark::State& state, const std::string& name, F&& f) {
  long n = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    f();
    ++n;
  }
  const double dt =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / double(std::max(1L, n));
  times()[name] = dt;
}

void set_ratio(benchmark::State& state, const std::string& name, const std::string& base,
               const char* counter) {
  if (times().count(base) && times()[base] > 0)
    state.counters[counter] = times()[name] / times()[base];
}

void BM_plant_dynamic(benchmark::State& state) {
  const Data& d = data();
  ase::statespace::PlantOptions o;
  o.names = false;
  timed(state, "plant_dynamic", [&] {
    auto p = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(d.st, d.ap, d.fc, d.sensors, o), d.acts, o);
    benchmark::DoNotOptimize(p.ss.A.data());
  });
}
void BM_plant_fixed(benchmark::State& state) {
  const Data& d = data();
  ase::statespace::PlantOptions o;
  o.names = false;
  timed(state, "plant_fixed", [&] {
    auto p = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant<4, 0, 2>(d.stf, d.ap, d.fc, d.sensors, o),
                                  d.acts, o);
    benchmark::DoNotOptimize(p.ss.A.data());
  });
  set_ratio(state, "plant_fixed", "plant_dynamic", "ratio_vs_dynamic");
}

void BM_vehicle_rebuild(benchmark::State& state) {
  const Data& d = data();
  const auto p = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(d.st, d.ap, d.fc, d.sensors), d.acts);
  timed(state, "vehicle_rebuild", [&] {
    auto v = ase::statespace::gain_open_vehicle(p, d.control, d.fixed);
    benchmark::DoNotOptimize(v.ss.A.data());
  });
}
void BM_vehicle_update(benchmark::State& state) {
  const Data& d = data();
  const auto p = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(d.st, d.ap, d.fc, d.sensors), d.acts);
  const auto v0 = ase::statespace::gain_open_vehicle(p, d.control, d.fixed);
  timed(state, "vehicle_update", [&] {
    auto v = ase::statespace::update_plant(v0, p);
    benchmark::DoNotOptimize(v.ss.A.data());
  });
  set_ratio(state, "vehicle_update", "vehicle_rebuild", "ratio_vs_rebuild");
}

void BM_dAbar_dual(benchmark::State& state) {
  const Data& d = data();
  using D = ase::dual<double>;
  timed(state, "dAbar_dual", [&] {
    auto s = d.st.cast<D>();
    for (int i = 0; i < 3; ++i) {
      const D v = D::variable(0.0, i, 3);
      s.Khh += v * d.dK[std::size_t(i)].cast<D>();
      s.Mhh += v * d.dM[std::size_t(i)].cast<D>();
    }
    const auto p = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(s, d.ap, d.fc, d.sensors), d.acts);
    const auto cl = ase::statespace::closed_loop(ase::statespace::gain_open_vehicle(p, d.control, d.fixed), d.G);
    benchmark::DoNotOptimize(cl.A.data());
  });
}
void BM_dAbar_structured(benchmark::State& state) {
  const Data& d = data();
  const Eigen::MatrixXd z31 = Eigen::MatrixXd::Zero(3, 1), z33 = Eigen::MatrixXd::Zero(3, 3);
  timed(state, "dAbar_structured", [&] {
    const auto p = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(d.st, d.ap, d.fc, d.sensors), d.acts);
    const auto v = ase::statespace::gain_open_vehicle(p, d.control, d.fixed);
    const auto cl = ase::statespace::closed_loop(v, d.G);
    for (int i = 0; i < 3; ++i) {
      const Eigen::MatrixXd dA = ase::statespace::plant_derivative(p, d.dK[std::size_t(i)], d.dM[std::size_t(i)], z31, z33);
      const auto dcl = ase::statespace::closed_loop_derivative(cl, ase::statespace::vehicle_derivative(v, dA));
      benchmark::DoNotOptimize(dcl.dA.data());
    }
  });
  set_ratio(state, "dAbar_structured", "dAbar_dual", "ratio_vs_dual");
}

}  // namespace

BENCHMARK(BM_plant_dynamic);
BENCHMARK(BM_plant_fixed);
BENCHMARK(BM_vehicle_rebuild);
BENCHMARK(BM_vehicle_update);
BENCHMARK(BM_dAbar_dual);
BENCHMARK(BM_dAbar_structured);
BENCHMARK_MAIN();
