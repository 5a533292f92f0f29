// Tests of ase/statespace/plant.hpp: the aeroelastic plant (4.1)-(4.9), gust
// inputs (7.4)-(7.6), actuators (4.10)-(4.13) and augmentation (4.14)-(4.15).
//
// Eigen's allocation guard (on for every test target, tests/CMakeLists.txt, since a
// module's files share one translation unit) lets the fixed-size typical-section
// build prove it never touches the heap.
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include <atomic>
#include <cstdlib>
#include <new>

#include <Eigen/Dense>

#include <ase/core/dual.hpp>
#include <ase/models/typical_section.hpp>
#include <ase/rfa/fitter.hpp>  // FitResult; the fit itself: support/rfa_fit.hpp
#include <ase/statespace/operations.hpp>
#include <ase/statespace/plant.hpp>

#include "support/catch.hpp"
#include "support/rfa_fit.hpp"
#include "support_statespace.hpp"

// ---- counting operator new: std containers (names, vectors) show up here ----
namespace {
std::atomic<long> g_new_calls{0};
}
void* operator new(std::size_t n) {
  ++g_new_calls;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
// The whole family is replaced, not only the plain form: Catch allocates its test
// invokers with the nothrow form, and under ASan the runtime's own nothrow new (not
// ours) paired with our free-based delete was an alloc-dealloc mismatch.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_new_calls;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n) {
  ++g_new_calls;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  ++g_new_calls;
  return std::malloc(n ? n : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

using ase_test::WithinAbs;
using ase_test::WithinRel;
using namespace ase_test_ss;
using cd = std::complex<double>;

namespace {

// (sI - A)^{-1} B by a complex LU solve, C X + D.
template <class SS>
Eigen::MatrixXcd tf(const SS& s, cd sv) {
  const Eigen::Index n = s.states();
  const Eigen::MatrixXcd M =
      sv * Eigen::MatrixXcd::Identity(n, n) - Eigen::MatrixXd(s.A).cast<cd>();
  const Eigen::MatrixXcd X = M.partialPivLu().solve(Eigen::MatrixXd(s.B).cast<cd>());
  return (Eigen::MatrixXd(s.C).cast<cd>() * X + Eigen::MatrixXd(s.D).cast<cd>()).eval();
}

// Q̃ in the h-set modes, Eq. (4.2) applied to the frequency-domain matrices.
Eigen::MatrixXcd q_h(const ase::rfa::Approximation<double>& a, const Eigen::MatrixXd& psi, cd p) {
  const Eigen::MatrixXcd Q = a.evaluate(p);
  const Eigen::Index nh = a.nh, nc = a.nc, ng = a.ng;
  Eigen::MatrixXcd out(nh, nh + nc + ng);
  const Eigen::MatrixXcd P = psi.cast<cd>();
  out.leftCols(nh) = P.transpose() * Q.topLeftCorner(nh, nh) * P;
  out.rightCols(nc + ng) = P.transpose() * Q.block(0, nh, nh, nc + ng);
  return out;
}

}  // namespace

TEST_CASE("plant: transfer function at s = i w equals the frequency-domain equation with Q(ik)",
          "[plant]") {
  std::mt19937 g(11);
  const Eigen::Index nh = 4, nc = 2, ng = 1, na = 3;
  const auto st = random_structure(g, nh, nc, true);
  const auto ap = random_approximation(g, nh, nc, ng, na, 2);
  const ase::FlightCondition fc{180.0, 1.1e-3 * 1000, 0.9};
  std::vector<ase::Sensor> sensors;
  for (Eigen::Index j = 0; j < nh; ++j) {
    Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(nh);
    e(j) = 1.0;
    sensors.push_back({ase::SensorKind::displacement, e, "d" + std::to_string(j)});
  }
  const Eigen::RowVectorXd phi = random_matrix(g, 1, nh);
  sensors.push_back({ase::SensorKind::velocity, phi, "v"});
  sensors.push_back({ase::SensorKind::acceleration, phi, "a"});
  const auto p = ase::statespace::aeroelastic_plant(st, ap, fc, sensors);
  REQUIRE(p.ss.states() == 2 * nh + na);
  REQUIRE(p.ss.inputs() == 3 * nc + 2 * ng);
  REQUIRE(p.ss.outputs() == nh + 2);
  CHECK(p.ss.output_names[nh + 1] == "a");
  CHECK(p.ss.input_names[3 * nc + 1] == "wG_dot[0]");

  const double V = fc.velocity, b = fc.semichord, q = fc.dynamic_pressure();
  double worst = 0.0;
  for (double w : {0.3, 2.0, 7.5, 31.0}) {
    const cd s(0.0, w);
    const Eigen::MatrixXcd G = tf(p.ss, s);
    // inputs [δ; sδ; s²δ; w; s w] for unit δ_j and unit w
    Eigen::MatrixXcd U = Eigen::MatrixXcd::Zero(3 * nc + 2 * ng, nc + ng);
    for (Eigen::Index j = 0; j < nc; ++j) {
      U(j, j) = 1.0;
      U(nc + j, j) = s;
      U(2 * nc + j, j) = s * s;
    }
    for (Eigen::Index j = 0; j < ng; ++j) {
      U(3 * nc + j, nc + j) = 1.0;
      U(3 * nc + ng + j, nc + j) = s;
    }
    const Eigen::MatrixXcd Y = G * U;
    // frequency domain: (s²M + sB + K + q Q̃hh) ξ = -(s² Mhc + q Q̃hc) δ - q/V Q̃hG w
    const Eigen::MatrixXcd Q = q_h(ap, st.psi, s * b / V);
    const Eigen::MatrixXcd Z = s * s * st.Mhh.cast<cd>() + s * st.Bhh.cast<cd>() +
                               st.Khh.cast<cd>() + q * Q.leftCols(nh);
    Eigen::MatrixXcd F(nh, nc + ng);
    F.leftCols(nc) = -(s * s * st.Mhc.cast<cd>() + q * Q.middleCols(nh, nc));
    F.rightCols(ng) = -(q / V) * Q.rightCols(ng);
    const Eigen::MatrixXcd xi = Z.partialPivLu().solve(F);
    const double scale = xi.cwiseAbs().maxCoeff();
    worst = std::max(worst, (Y.topRows(nh) - xi).cwiseAbs().maxCoeff() / scale);
    const Eigen::MatrixXcd yv = s * phi.cast<cd>() * xi, ya = s * s * phi.cast<cd>() * xi;
    worst = std::max(worst, (Y.row(nh) - yv).cwiseAbs().maxCoeff() / yv.cwiseAbs().maxCoeff());
    worst = std::max(worst, (Y.row(nh + 1) - ya).cwiseAbs().maxCoeff() / ya.cwiseAbs().maxCoeff());
  }
  INFO("worst relative residual " << worst);
  CHECK(worst < 1e-11);
}

TEST_CASE("plant: augmented plant equals plant times third-order actuators", "[plant]") {
  std::mt19937 g(5);
  const Eigen::Index nh = 3, nc = 2, ng = 1, na = 2;
  const auto st = random_structure(g, nh, nc);
  const auto ap = random_approximation(g, nh, nc, ng, na);
  const ase::FlightCondition fc{100.0, 1.2, 0.5};
  std::vector<ase::Sensor> sensors{{ase::SensorKind::acceleration, random_matrix(g, 1, nh), "nz"},
                                   {ase::SensorKind::displacement, random_matrix(g, 1, nh), "th"}};
  const auto p = ase::statespace::aeroelastic_plant(st, ap, fc, sensors);
  const std::vector<ase::Actuator> acts{{60.0, 1500.0, 20000.0, "flap"},
                                        {80.0, 2500.0, 40000.0, "tab"}};
  const auto aug = ase::statespace::augmented_plant(p, acts);
  REQUIRE(aug.ss.states() == 2 * nh + na + 3 * nc);
  REQUIRE(aug.ss.inputs() == nc + 2 * ng);
  CHECK(aug.ss.input_names[0] == "flap");
  CHECK(aug.ss.input_names[2] == "wG[0]");
  CHECK(aug.ss.D.leftCols(nc).isZero(0.0));  // (4.15): no feed-through from u_ac
  const auto act = ase::statespace::actuator_model(acts);
  double worst = 0.0;
  for (double w : {0.5, 5.0, 40.0}) {
    const cd s(0.0, w);
    const Eigen::MatrixXcd Gp = tf(aug.ss, s), Gae = tf(p.ss, s);
    Eigen::MatrixXcd expect(Gp.rows(), Gp.cols());
    for (Eigen::Index j = 0; j < nc; ++j) {
      const cd T = acts[j].a3 / (s * s * s + acts[j].a1 * s * s + acts[j].a2 * s + acts[j].a3);
      expect.col(j) = (Gae.col(j) + s * Gae.col(nc + j) + s * s * Gae.col(2 * nc + j)) * T;
    }
    expect.rightCols(2 * ng) = Gae.rightCols(2 * ng);
    worst = std::max(worst, (Gp - expect).cwiseAbs().maxCoeff() / expect.cwiseAbs().maxCoeff());
    // actuator model (4.12): outputs [δ; sδ; s²δ] of T(s)
    const Eigen::MatrixXcd Ga = tf(act, s);
    for (Eigen::Index j = 0; j < nc; ++j) {
      const cd T = acts[j].a3 / (s * s * s + acts[j].a1 * s * s + acts[j].a2 * s + acts[j].a3);
      worst = std::max(worst, std::abs(Ga(j, j) - T) / std::abs(T));
      CHECK(acts[j](s) == T);  // Actuator::operator() is (4.10) itself
      worst = std::max(worst, std::abs(Ga(2 * nc + j, j) - s * s * T) / std::abs(s * s * T));
    }
  }
  INFO("worst relative residual " << worst);
  CHECK(worst < 1e-11);
  // unit DC gain of each actuator
  const Eigen::MatrixXd dc = -act.C * act.A.partialPivLu().solve(act.B);
  CHECK_THAT(dc(0, 0), WithinAbs(1.0, 1e-12));
  CHECK_THAT(dc(1, 1), WithinAbs(1.0, 1e-12));
}

TEST_CASE("plant: Actuator::from_poles is p w^2 / ((s + p)(s^2 + 2 zeta w s + w^2)), Eq. (4.10)", "[plant]") {
  const double p = 20.0, w = 30.0, z = 0.7;
  const ase::Actuator a = ase::Actuator::from_poles(p, w, z, "flap");
  CHECK(a.name == "flap");
  for (double om : {0.1, 3.0, 30.0, 400.0}) {
    const cd s(0.0, om);
    const cd T = p * w * w / ((s + p) * (s * s + 2 * z * w * s + w * w));
    CHECK(std::abs(a(s) - T) <= 1e-14 * std::abs(T));
  }
  CHECK(a(cd(0.0, 0.0)) == cd(1.0, 0.0));  // unit DC gain
  REQUIRE_THROWS_WITH(ase::Actuator::from_poles(20.0, 0.0, 0.7), ASE_CONTAINS("argument 'omega' must be positive"));
}

TEST_CASE("plant: fixed-size typical section (3 modes, 4 lags, 1 actuator) builds with no heap",
          "[plant][noheap]") {
  std::mt19937 g(3);
  const auto st_d = random_structure(g, 3, 1);
  const auto ap = random_approximation(g, 3, 1, 0, 4);
  ase::modal::GeneralizedMatrices<double, 3, 1> st;
  st.Khh = st_d.Khh;
  st.Mhh = st_d.Mhh;
  st.Bhh = st_d.Bhh;
  st.Mhc = st_d.Mhc;
  st.psi = st_d.psi;
  st.omega2 = st_d.omega2;
  const ase::FlightCondition fc{120.0, 1.225, 0.5};
  const std::vector<ase::Sensor> sensors{
      {ase::SensorKind::acceleration, random_matrix(g, 1, 3), "nz"}};
  const std::vector<ase::Actuator> acts{{50.0, 1200.0, 15000.0, "flap"}};
  ase::statespace::PlantOptions opt;
  opt.names = false;

  const long before = g_new_calls.load();
  Eigen::internal::set_is_malloc_allowed(false);
  const auto p = ase::statespace::aeroelastic_plant<4, 0, 1>(st, ap, fc, sensors, opt);
  const auto aug = ase::statespace::augmented_plant(p, acts, opt);
  Eigen::internal::set_is_malloc_allowed(true);
  const long after = g_new_calls.load();
  CHECK(after == before);
  STATIC_REQUIRE(decltype(aug.ss.A)::RowsAtCompileTime == 13);
  STATIC_REQUIRE(decltype(p.ss.A)::RowsAtCompileTime == 10);
  STATIC_REQUIRE(decltype(aug.ss.B)::ColsAtCompileTime == 1);

  // same numbers as the Dynamic build
  const auto pd = ase::statespace::aeroelastic_plant(st_d, ap, fc, sensors);
  const auto augd = ase::statespace::augmented_plant(pd, acts);
  CHECK((Eigen::MatrixXd(aug.ss.A) - augd.ss.A).cwiseAbs().maxCoeff() <=
        1e-14 * augd.ss.A.cwiseAbs().maxCoeff());
  CHECK((Eigen::MatrixXd(aug.ss.B) - augd.ss.B).cwiseAbs().maxCoeff() <=
        1e-14 * augd.ss.B.cwiseAbs().maxCoeff());
  CHECK((Eigen::MatrixXd(aug.ss.C) - augd.ss.C).cwiseAbs().maxCoeff() <=
        1e-14 * augd.ss.C.cwiseAbs().maxCoeff());
}

TEST_CASE("plant: dual-number structure gives the double plant as its value", "[plant][dual]") {
  using D = ase::dual<double>;
  std::mt19937 g(8);
  const auto st = random_structure(g, 3, 1);
  const auto ap = random_approximation(g, 3, 1, 1, 2);
  auto sd = st.cast<D>();
  sd.Khh(0, 0) = D::variable(st.Khh(0, 0), 0, 1);
  const ase::FlightCondition fc{90.0, 1.0, 0.4};
  const std::vector<ase::Sensor> sensors{{ase::SensorKind::acceleration, random_matrix(g, 1, 3), "a"}};
  const auto p = ase::statespace::aeroelastic_plant(sd, ap, fc, sensors);
  const auto pdbl = ase::statespace::aeroelastic_plant(st, ap, fc, sensors);
  CHECK((ase::value_of(p.ss.A) - pdbl.ss.A).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((ase::value_of(p.ss.D) - pdbl.ss.D).cwiseAbs().maxCoeff() < 1e-14);
  // dA(nh + i, 0)/dK00 = -(M̄^{-1})(i, 0)
  const Eigen::MatrixXd Minv = pdbl.Mbar.inverse();
  for (int i = 0; i < 3; ++i)
    CHECK_THAT(p.ss.A(3 + i, 0).derivative(0), WithinAbs(-Minv(i, 0), 1e-13));
}

TEST_CASE("plant: sizes 1 mode, no control surface, no gust", "[plant]") {
  std::mt19937 g(1);
  const auto st = random_structure(g, 1, 0);
  const auto ap = random_approximation(g, 1, 0, 0, 1);
  const auto p = ase::statespace::aeroelastic_plant(st, ap, ase::FlightCondition{50.0, 1.0, 1.0});
  CHECK(p.ss.states() == 3);
  CHECK(p.ss.inputs() == 0);
  CHECK(p.ss.outputs() == 0);
  const auto aug = ase::statespace::augmented_plant(p, {});
  CHECK(aug.ss.states() == 3);
}

TEST_CASE("plant: bad inputs are rejected with messages naming the argument", "[plant][errors]") {
  std::mt19937 g(2);
  const auto st = random_structure(g, 3, 1);
  const auto ap = random_approximation(g, 3, 1, 1, 2);
  const ase::FlightCondition fc{100.0, 1.2, 0.5};
  SECTION("flight condition") {
    REQUIRE_THROWS_WITH(ase::statespace::aeroelastic_plant(st, ap, ase::FlightCondition{-1.0, 1.0, 1.0}),
                        ASE_CONTAINS("argument 'velocity' must be positive"));
  }
  SECTION("mode count mismatch") {
    const auto ap4 = random_approximation(g, 4, 1, 0, 2);
    REQUIRE_THROWS_WITH(ase::statespace::aeroelastic_plant(st, ap4, fc),
                        ASE_CONTAINS("argument 'approximation' must have nh = 3"));
  }
  SECTION("positive lag root") {
    auto bad = ap;
    bad.R(1) = 0.3;
    REQUIRE_THROWS_WITH(ase::statespace::aeroelastic_plant(st, bad, fc),
                        ASE_CONTAINS("'approximation.R' must have negative entries"));
  }
  SECTION("nonzero A_hG2") {
    auto bad = ap;
    bad.A2(0, 4) = 0.1;
    REQUIRE_THROWS_WITH(ase::statespace::aeroelastic_plant(st, bad, fc), ASE_CONTAINS("A_hG2 = 0"));
  }
  SECTION("sensor of the wrong length") {
    const std::vector<ase::Sensor> s{{ase::SensorKind::velocity, Eigen::RowVectorXd::Ones(2), "v"}};
    REQUIRE_THROWS_WITH(ase::statespace::aeroelastic_plant(st, ap, fc, s),
                        ASE_CONTAINS("'sensors[0].phi_y' (v) must have 3 entries"));
  }
  SECTION("fixed NA mismatch") {
    REQUIRE_THROWS_WITH(ase::statespace::aeroelastic_plant<4>(st, ap, fc),
                        ASE_CONTAINS("template argument NA = 4"));
  }
  SECTION("NaN stiffness") {
    auto bad = st;
    bad.Khh(1, 2) = std::nan("");
    REQUIRE_THROWS_WITH(ase::statespace::aeroelastic_plant(bad, ap, fc),
                        ASE_CONTAINS("'structure.Khh' must have finite entries"));
  }
  SECTION("singular mass") {
    auto bad = st;
    bad.Mhh.setZero();
    auto ap0 = ap;
    ap0.A2.setZero();
    REQUIRE_THROWS_WITH(ase::statespace::aeroelastic_plant(bad, ap0, fc), ASE_CONTAINS("M̄"));
  }
  SECTION("actuators") {
    const auto p = ase::statespace::aeroelastic_plant(st, ap, fc);
    REQUIRE_THROWS_WITH(ase::statespace::augmented_plant(p, {}),
                        ASE_CONTAINS("one actuator per control surface (1); found 0"));
    REQUIRE_THROWS_WITH(ase::statespace::augmented_plant(p, {ase::Actuator{1.0, 1.0, 0.0, "f"}}),
                        ASE_CONTAINS("'actuators[0].a3' (f) must be positive"));
  }
}

TEST_CASE("plant: typical section with a fitted minimum-state approximation", "[plant][models]") {
  ase::models::TypicalSectionParams prm;
  prm.flap = ase::models::FlapKind::control;
  prm.gust = true;
  prm.structural_damping_g = 0.01;
  Eigen::VectorXd k(14);
  for (Eigen::Index i = 0; i < k.size(); ++i) k(i) = 0.1 * double(i) * double(i) / 8.0;
  const auto md = ase::models::typical_section(prm, k);
  const auto fit = ase_test::fit_minimum_state(md.table, 4);
  REQUIRE(fit.status == ase::Status::ok);
  const auto& ap = fit.approximation;
  REQUIRE(ap.ng == 1);
  const double V = 2.0 * md.reference_speed;
  const ase::FlightCondition fc{V, md.density, md.semichord};
  const std::vector<ase::Sensor> sensors{
      {ase::SensorKind::displacement, (Eigen::RowVectorXd(2) << 1.0, 0.0).finished(), "h"},
      {ase::SensorKind::displacement, (Eigen::RowVectorXd(2) << 0.0, 1.0).finished(), "alpha"}};
  const auto p = ase::statespace::aeroelastic_plant(md.structure, ap, fc, sensors);
  REQUIRE(p.ss.states() == 2 * 2 + 4);
  const auto& st = md.structure;
  const double q = fc.dynamic_pressure(), b = fc.semichord;
  double worst_fit = 0.0, worst_exact = 0.0;
  for (double kk : {0.05, 0.3, 0.9}) {
    const double w = kk * V / b;
    const cd s(0.0, w);
    const Eigen::MatrixXcd G = ase::statespace::frequency_response(p.ss, w);
    for (int which = 0; which < 2; ++which) {
      const Eigen::MatrixXcd Q = which == 0 ? ap.evaluate(cd(0.0, kk)) : md.exact(kk);
      const Eigen::MatrixXcd Z = s * s * st.Mhh.cast<cd>() + s * st.Bhh.cast<cd>() +
                                 st.Khh.cast<cd>() + q * Q.topLeftCorner(2, 2);
      Eigen::MatrixXcd F(2, 2);
      F.col(0) = -(s * s * st.Mhc.cast<cd>() + q * Q.block(0, 2, 2, 1));
      F.col(1) = -(q / V) * Q.block(0, 3, 2, 1);
      const Eigen::MatrixXcd xi = Z.partialPivLu().solve(F);
      // ss inputs [δ sδ s²δ w sw]
      Eigen::MatrixXcd Y(2, 2);
      Y.col(0) = G.col(0) + s * G.col(1) + s * s * G.col(2);
      Y.col(1) = G.col(3) + s * G.col(4);
      const double r = (Y - xi).cwiseAbs().maxCoeff() / xi.cwiseAbs().maxCoeff();
      (which == 0 ? worst_fit : worst_exact) = std::max(which == 0 ? worst_fit : worst_exact, r);
    }
  }
  INFO("vs fitted Q~(ik): " << worst_fit << ", vs exact Theodorsen/Sears Q(ik): " << worst_exact
                            << " (fit relative error " << fit.relative_error << ")");
  CHECK(worst_fit < 1e-11);
  // the response difference is the fit error (a few % here, 4 default lags, uniform
  // weights) amplified near resonance; a wrong q, q/V or b/V scaling would be O(1)
  CHECK(worst_exact < 0.25);
  WARN("typical section: plant vs fitted Q~(ik) " << worst_fit << ", vs exact Q(ik) " << worst_exact);
}
