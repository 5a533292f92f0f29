// Tests of ase/statespace/derivatives.hpp: (4.34)-(4.40) and the gain
// derivatives, each checked three ways (analytic, dual numbers, central differences).
#include <Eigen/Dense>

#include <ase/core/dual.hpp>
#include <ase/statespace/control.hpp>
#include <ase/statespace/derivatives.hpp>
#include <ase/testing/derivatives.hpp>

#include "support/catch.hpp"
#include "support_statespace.hpp"

using namespace ase_test_ss;

namespace {

// A structure that depends linearly on three design variables, a plant with an
// accelerometer fixed-connected to the control system (exercises ∂C_p2 terms),
// another accelerometer and a displacement sensor in the gain loop, and gusts.
struct DesignRig {
  ase::modal::GeneralizedMatrices<double> st0;
  std::vector<Eigen::MatrixXd> dK, dM, dMhc, dB;
  ase::rfa::Approximation<double> ap;
  ase::FlightCondition fc{140.0, 1.0, 0.7};
  std::vector<ase::Sensor> sensors;
  std::vector<ase::Actuator> acts{{60.0, 1500.0, 20000.0, "flap"}, {80.0, 2500.0, 40000.0, "tab"}};
  ase::statespace::StateSpaceX<double> control;
  std::vector<ase::statespace::Connection> fixed;
  Eigen::MatrixXd G;
  Eigen::VectorXd v0 = (Eigen::VectorXd(3) << 0.1, -0.2, 0.3).finished();

  explicit DesignRig(bool rigid = false) {
    std::mt19937 g(123);
    const Eigen::Index nh = 3, nc = 2;
    st0 = random_structure(g, nh, nc, !rigid);
    ap = random_approximation(g, nh, nc, 1, 2);
    for (int i = 0; i < 3; ++i) {
      dK.push_back(random_spd(g, nh, 0.5));
      dM.push_back(random_spd(g, nh, 0.1) * 0.1);
      dMhc.push_back(random_matrix(g, nh, nc) * 0.05);
      dB.push_back(random_spd(g, nh, 0.1) * 0.01);
    }
    if (rigid) {  // mode 0 is a rigid-body mode: no stiffness, and none added by the design
      st0.Khh.row(0).setZero();
      st0.Khh.col(0).setZero();
      for (auto& k : dK) {
        k.row(0).setZero();
        k.col(0).setZero();
      }
    }
    sensors = {{ase::SensorKind::acceleration, random_matrix(g, 1, nh), "nz"},
               {ase::SensorKind::acceleration, random_matrix(g, 1, nh), "az"},
               {ase::SensorKind::displacement, random_matrix(g, 1, nh), "th"}};
    ase::statespace::ControlSystem cs;
    cs.add_transfer_function("filt", {1.0, 30.0}, {1.0, 20.0})  // biproper: D_c22 != 0
        .add_transfer_function("tabcmd", {1.0, 5.0}, {1.0, 9.0})
        .add_state_space("K", random_system(g, 2, 1, 2))
        .connect("filt.y", "K.u");
    control = cs.assemble();
    fixed = {{"nz", "filt.u"}, {"K.y0", "flap"}, {"tabcmd.y", "tab"}};
    G = Eigen::MatrixXd::Zero(1, 3);  // rows [tabcmd.u], columns [az, th, K.y1]
    G << 0.01, 0.3, -0.5;
  }

  template <class T>
  ase::modal::GeneralizedMatrices<T> structure(const Eigen::Matrix<T, Eigen::Dynamic, 1>& v) const {
    ase::modal::GeneralizedMatrices<T> s = st0.template cast<T>();
    for (int i = 0; i < 3; ++i) {
      s.Khh += v(i) * dK[i].template cast<T>();
      s.Mhh += v(i) * dM[i].template cast<T>();
      s.Mhc += v(i) * dMhc[i].template cast<T>();
      s.Bhh += v(i) * dB[i].template cast<T>();
    }
    return s;
  }
  template <class T>
  auto plant(const Eigen::Matrix<T, Eigen::Dynamic, 1>& v) const {
    return ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(structure(v), ap, fc, sensors), acts);
  }
  template <class T>
  ase::statespace::Vehicle<T> vehicle(const Eigen::Matrix<T, Eigen::Dynamic, 1>& v) const {
    return ase::statespace::gain_open_vehicle(plant(v), control, fixed);
  }
};

template <class F>
void require_ok(F&& f, const Eigen::VectorXd& x0, const std::vector<Eigen::MatrixXd>& analytic,
                const char* what, double step = 1e-6) {
  ase::testing::DerivativeCheckOptions opt;
  opt.step = step;
  const auto chk = ase::testing::check_derivatives(f, x0, analytic, opt);
  INFO(what << "\n" << chk.report);
  UNSCOPED_INFO(what << ": err_dual " << chk.err_dual << ", err_fd " << chk.err_fd);
  CHECK(chk.ok());
  WARN(what << ": |analytic-dual|/scale = " << chk.err_dual
            << ", |analytic-central|/scale = " << chk.err_fd);
}

}  // namespace

TEST_CASE("derivatives: dA_p^(2)/dv (4.36) three ways", "[derivatives]") {
  const DesignRig r;
  const auto p0 = r.plant(r.v0);
  std::vector<Eigen::MatrixXd> an;
  for (int i = 0; i < 3; ++i) an.push_back(ase::statespace::plant_derivative(p0, r.dK[i], r.dM[i], r.dMhc[i], r.dB[i]));
  require_ok([&](const auto& v) { return r.plant(v).ae.Ap2; }, r.v0, an, "dAp2");
  // the augmented-plant matrices: only rows nh..2nh-1 of A_p change
  std::vector<Eigen::MatrixXd> anA, anC;
  for (int i = 0; i < 3; ++i) {
    const auto d = ase::statespace::augmented_plant_derivative(p0, an[std::size_t(i)]);
    CHECK(d.dA.topRows(3).isZero(0.0));
    CHECK(d.dA.bottomRows(d.dA.rows() - 6).isZero(0.0));
    CHECK(d.dC.row(2).isZero(0.0));  // displacement sensor
    anA.push_back(d.dA);
    anC.push_back(d.dC);
  }
  require_ok([&](const auto& v) { return r.plant(v).ss.A; }, r.v0, anA, "dA_p");
  require_ok([&](const auto& v) { return r.plant(v).ss.C; }, r.v0, anC, "dC_p");
}

TEST_CASE("derivatives: dA_v, dC_v (4.38), dB_vw and dĀ_v (4.34) three ways", "[derivatives]") {
  const DesignRig r;
  const auto p0 = r.plant(r.v0);
  const auto v0 = ase::statespace::gain_open_vehicle(p0, r.control, r.fixed);
  const auto cl0 = ase::statespace::closed_loop(v0, r.G);
  REQUIRE(cl0.status == ase::Status::ok);
  std::vector<Eigen::MatrixXd> dA, dC, dBw, dAbar, dBbar;
  for (int i = 0; i < 3; ++i) {
    const Eigen::MatrixXd dAp2 = ase::statespace::plant_derivative(p0, r.dK[i], r.dM[i], r.dMhc[i], r.dB[i]);
    const auto dv = ase::statespace::vehicle_derivative(v0, dAp2);
    const auto dcl = ase::statespace::closed_loop_derivative(cl0, dv);
    dA.push_back(dv.dA);
    dC.push_back(dv.dC);
    dBw.push_back(dv.dBw);
    dAbar.push_back(dcl.dA);
    dBbar.push_back(dcl.dBw);
  }
  require_ok([&](const auto& v) { return r.vehicle(v).ss.A; }, r.v0, dA, "dA_v");
  require_ok([&](const auto& v) { return r.vehicle(v).ss.C; }, r.v0, dC, "dC_v");
  require_ok([&](const auto& v) { return r.vehicle(v).Bw; }, r.v0, dBw, "dB_vw");
  require_ok([&](const auto& v) { return ase::statespace::closed_loop(r.vehicle(v), r.G).A; }, r.v0, dAbar,
             "dAbar_v");
  require_ok([&](const auto& v) { return ase::statespace::closed_loop(r.vehicle(v), r.G).Bw; }, r.v0, dBbar,
             "dBbar_vw");
}

TEST_CASE("derivatives: dĀ_v/dG_ij three ways", "[derivatives]") {
  const DesignRig r;
  const auto v0 = r.vehicle(Eigen::VectorXd(r.v0));
  Eigen::VectorXd g0(3);
  g0 << r.G(0, 0), r.G(0, 1), r.G(0, 2);
  const auto cl0 = ase::statespace::closed_loop(v0, r.G);
  std::vector<Eigen::MatrixXd> an;
  for (Eigen::Index j = 0; j < 3; ++j) an.push_back(ase::statespace::closed_loop_gain_derivative(cl0, 0, j));
  const ase::statespace::Vehicle<double>& vd = v0;
  const ase::statespace::Vehicle<ase::dual<double>> vdual = r.vehicle(Eigen::Matrix<ase::dual<double>, -1, 1>(r.v0.cast<ase::dual<double>>()));
  auto f = [&](const auto& g) {
    using T = typename std::decay_t<decltype(g)>::Scalar;
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> G(1, 3);
    G << g(0), g(1), g(2);
    if constexpr (std::is_same_v<T, double>)
      return Eigen::MatrixXd(ase::statespace::closed_loop(vd, G).A);
    else
      return Eigen::Matrix<T, -1, -1>(ase::statespace::closed_loop(vdual, G).A);
  };
  require_ok(f, g0, an, "dAbar/dG");
}

TEST_CASE("derivatives: dA_v dB_v dC_v dD_v of a vehicle on a plant without actuators three ways",
          "[derivatives]") {
  // the rig's structure, aerodynamics and sensors without actuators: the inputs u_v are the
  // surface motions [delta; delta'; delta''], whose B and D columns depend on the structure
  // (Mhc enters them); a biproper filter reads the accelerometer, so D_c12 D_p21 != 0
  const DesignRig r;
  ase::statespace::ControlSystem cs;
  cs.add_transfer_function("filt", {20.0, 3.0}, {1.0, 20.0});
  const ase::statespace::StateSpaceX<double> control = cs.assemble();
  const std::vector<ase::statespace::Connection> fixed{{"nz", "filt.u"}};
  const auto vehicle = [&](const auto& v) {
    return ase::statespace::gain_open_vehicle(ase::statespace::aeroelastic_plant(r.structure(v), r.ap, r.fc, r.sensors), control, fixed);
  };
  const auto ae0 = ase::statespace::aeroelastic_plant(r.structure(r.v0), r.ap, r.fc, r.sensors);
  const auto v0 = vehicle(r.v0);
  REQUIRE(v0.nu_ae == 6);
  std::vector<Eigen::MatrixXd> dA, dB, dC, dD;
  for (int i = 0; i < 3; ++i) {
    const auto dv = ase::statespace::vehicle_derivative(v0, ase::statespace::plant_derivative(ae0, r.dK[i], r.dM[i], r.dMhc[i], r.dB[i]));
    dA.push_back(dv.dA);
    dB.push_back(dv.dB);
    dC.push_back(dv.dC);
    dD.push_back(dv.dD);
  }
  CHECK(dB[2].cwiseAbs().maxCoeff() > 0.0);
  CHECK(dD[2].cwiseAbs().maxCoeff() > 0.0);
  require_ok([&](const auto& v) { return vehicle(v).ss.A; }, r.v0, dA, "dA_v, no actuators");
  require_ok([&](const auto& v) { return vehicle(v).ss.B; }, r.v0, dB, "dB_v, no actuators");
  require_ok([&](const auto& v) { return vehicle(v).ss.C; }, r.v0, dC, "dC_v, no actuators");
  require_ok([&](const auto& v) { return vehicle(v).ss.D; }, r.v0, dD, "dD_v, no actuators");
}

TEST_CASE("derivatives: actuator effectiveness G_p(0) (4.39) and its sensitivity (4.40)",
          "[derivatives]") {
  const DesignRig r(true);
  const auto p0 = r.plant(r.v0);
  const auto e = ase::statespace::actuator_effectiveness(p0, {0});
  REQUIRE(e.status == ase::Status::ok);
  REQUIRE(e.G.rows() == 3);
  REQUIRE(e.G.cols() == 2);
  // independent static solution on the flexible modes: (K + q A0)_ff ξ_f = -q A0_fc δ, y = φ_f ξ_f
  const auto st = r.structure(Eigen::VectorXd(r.v0));
  const double q = r.fc.dynamic_pressure();
  const Eigen::MatrixXd Kff = (st.Khh + q * r.ap.A0.topLeftCorner(3, 3)).bottomRightCorner(2, 2);
  const Eigen::MatrixXd Afc = q * r.ap.A0.block(1, 3, 2, 2);
  const Eigen::MatrixXd xi = -Kff.partialPivLu().solve(Afc);
  Eigen::MatrixXd expect = Eigen::MatrixXd::Zero(3, 2);  // accelerations vanish at DC
  expect.row(2) = r.sensors[2].phi_y.tail(2) * xi;
  INFO("G_p(0) =\n" << e.G << "\nexpected\n" << expect);
  CHECK((e.G - expect).cwiseAbs().maxCoeff() <= 1e-12 * expect.cwiseAbs().maxCoeff());
  CHECK(e.G.topRows(2).isZero(0.0));  // accelerations vanish at DC
  std::vector<Eigen::MatrixXd> an;
  for (int i = 0; i < 3; ++i) {
    an.push_back(ase::statespace::actuator_effectiveness_derivative(e, p0, r.dK[i], r.dM[i], r.dMhc[i], r.dB[i]));
  }
  require_ok([&](const auto& v) { return ase::statespace::actuator_effectiveness(r.plant(v), {0}).G; }, r.v0,
             an, "dG_p(0)");
  // bad input
  REQUIRE_THROWS_WITH(ase::statespace::actuator_effectiveness(p0, {0, 0}), ASE_CONTAINS("must not repeat"));
  REQUIRE_THROWS_WITH(ase::statespace::actuator_effectiveness(p0, {5}),
                      ASE_CONTAINS("argument 'rigid_modes[0]' must be in [0, 3); found 5"));
}

TEST_CASE("derivatives: without rigid modes G_p(0) is the DC gain -C_p A_p^-1 B_p", "[derivatives]") {
  const DesignRig r;
  const auto p0 = r.plant(r.v0);
  const auto e = ase::statespace::actuator_effectiveness(p0);
  const auto dc = ase::statespace::dc_gain(p0.ss);
  REQUIRE(e.status == ase::Status::ok);
  REQUIRE(dc.status == ase::Status::ok);
  const Eigen::MatrixXd ref = dc.gain.leftCols(2);  // generic -C A^-1 B: 1e-13 noise in the zero rows
  CHECK((e.G - ref).cwiseAbs().maxCoeff() <= 1e-11 * ref.cwiseAbs().maxCoeff());
  std::vector<Eigen::MatrixXd> an;
  for (int i = 0; i < 3; ++i)
    an.push_back(ase::statespace::actuator_effectiveness_derivative(e, p0, r.dK[i], r.dM[i], r.dMhc[i], r.dB[i]));
  require_ok([&](const auto& v) { return ase::statespace::actuator_effectiveness(r.plant(v)).G; }, r.v0, an,
             "dG_p(0) no rigid modes");
}

TEST_CASE("derivatives: bad derivative shapes are rejected", "[derivatives][errors]") {
  const DesignRig r;
  const auto p0 = r.plant(r.v0);
  REQUIRE_THROWS_WITH(ase::statespace::plant_derivative(p0, Eigen::MatrixXd::Zero(2, 2), r.dM[0], r.dMhc[0], r.dB[0]),
                      ASE_CONTAINS("argument 'dKhh' must be 3 x 3; found 2 x 2"));
  // empty dMhc / dBhh mean zero
  const Eigen::MatrixXd a = ase::statespace::plant_derivative(p0, r.dK[0], r.dM[0], Eigen::MatrixXd(), Eigen::MatrixXd());
  const Eigen::MatrixXd b = ase::statespace::plant_derivative(p0, r.dK[0], r.dM[0], Eigen::MatrixXd::Zero(3, 2),
                                                  Eigen::MatrixXd::Zero(3, 3));
  CHECK((a - b).cwiseAbs().maxCoeff() == 0.0);
}
