// Tests of ase/statespace/closed_loop.hpp: gain-open vehicle (4.26)-(4.29),
// gust terms (7.8), closed loop (4.30)-(4.33), (7.9), and the closed-loop kernel
// (against the frequency-domain loop formula, its derivatives, ill-posed loops).
#include <array>
#include <random>

#include <Eigen/Dense>

#include <ase/core/dual.hpp>
#include <ase/statespace/closed_loop.hpp>
#include <ase/statespace/control.hpp>
#include <ase/statespace/derivatives.hpp>
#include <ase/testing/derivatives.hpp>

#include "support/catch.hpp"
#include "support_statespace.hpp"

using ase_test::WithinAbs;
using namespace ase_test_ss;
using cd = std::complex<double>;

namespace {

struct Rig {
  ase::statespace::AugmentedPlant<double> plant;
  ase::statespace::StateSpaceX<double> control;
  std::vector<ase::statespace::Connection> fixed;
  ase::modal::GeneralizedMatrices<double> st;
  ase::rfa::Approximation<double> ap;
  ase::FlightCondition fc{150.0, 1.1, 0.6};
  std::vector<ase::Sensor> sensors;
  std::vector<ase::Actuator> acts{{60.0, 1500.0, 20000.0, "flap"}, {80.0, 2500.0, 40000.0, "tab"}};
};

Rig make_rig(bool with_gain_junction = false) {
  std::mt19937 g(77);
  Rig r;
  r.st = random_structure(g, 3, 2);
  r.ap = random_approximation(g, 3, 2, 1, 2);
  r.sensors = {{ase::SensorKind::acceleration, random_matrix(g, 1, 3), "nz"},
               {ase::SensorKind::displacement, random_matrix(g, 1, 3), "th"},
               {ase::SensorKind::velocity, random_matrix(g, 1, 3), "q"}};
  r.plant = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(r.st, r.ap, r.fc, r.sensors), r.acts);
  ase::statespace::StateSpaceX<double> K = random_system(g, 2, 1, 2);
  ase::statespace::ControlSystem cs;
  cs.add_transfer_function("filt", {20.0}, {1.0, 20.0})
      .add_transfer_function("tabcmd", {1.0, 5.0}, {1.0, 9.0})
      .add_state_space("K", K)
      .connect("filt.y", "K.u");
  if (with_gain_junction) cs.add_junction("gain", Eigen::MatrixXd::Constant(1, 1, 2.0));
  r.control = cs.assemble();
  r.fixed = {{"q", "filt.u"}, {"K.y0", "flap"}, {"tabcmd.y", "tab"}};
  return r;
}

// the plant without its gust inputs, for the generic connect() path
ase::statespace::StateSpaceX<double> with_inputs(const ase::statespace::AugmentedPlant<double>& p, Eigen::Index n) {
  ase::statespace::StateSpaceX<double> s;
  s.A = p.ss.A;
  s.B = p.ss.B.leftCols(n);
  s.C = p.ss.C;
  s.D = p.ss.D.leftCols(n);
  s.input_names.assign(p.ss.input_names.begin(), p.ss.input_names.begin() + n);
  s.output_names = p.ss.output_names;
  return s;
}

}  // namespace

TEST_CASE("closed_loop: gain-open vehicle equals the generic fixed-connection closure",
          "[closed_loop]") {
  const Rig r = make_rig();
  const auto v = ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed);
  REQUIRE(v.inputs() == 1);
  REQUIRE(v.outputs() == 3);
  CHECK(v.ss.input_names[0] == "tabcmd.u");
  CHECK(v.ss.output_names[0] == "nz");
  CHECK(v.ss.output_names[2] == "K.y1");
  CHECK(v.input_index("tabcmd.u") == 0);
  CHECK(v.output_index("K.y1") == 2);
  // independent path: append everything (gust inputs included) and close with (4.25)
  const auto all = ase::statespace::append(with_inputs(r.plant, r.plant.ss.inputs()), r.control);
  const auto ref = ase::statespace::connect(all, r.fixed);
  // ref inputs: [wG, wG_dot, tabcmd.u]; outputs [nz, th, K.y1]
  REQUIRE(ref.inputs() == 3);
  REQUIRE(ref.input_names[2] == "tabcmd.u");
  const double sa = ref.A.cwiseAbs().maxCoeff();
  CHECK((v.ss.A - ref.A).cwiseAbs().maxCoeff() <= 1e-13 * sa);
  CHECK((v.ss.B - ref.B.rightCols(1)).cwiseAbs().maxCoeff() <= 1e-13 * sa);
  CHECK((v.Bw - ref.B.leftCols(2)).cwiseAbs().maxCoeff() <= 1e-13 * sa);
  CHECK((v.ss.C - ref.C).cwiseAbs().maxCoeff() <= 1e-13 * ref.C.cwiseAbs().maxCoeff());
  CHECK((v.Cw - ref.D.leftCols(2)).cwiseAbs().maxCoeff() <= 1e-13 * ref.C.cwiseAbs().maxCoeff());
  CHECK((v.ss.D - ref.D.rightCols(1)).cwiseAbs().maxCoeff() <= 1e-14);
}

TEST_CASE("closed_loop: A_v + B_v G (I - D_v G)^-1 C_v equals closing G as a junction, and its "
          "eigenvalues are zeros of det(I - G P(s))",
          "[closed_loop]") {
  const Rig r = make_rig();
  const auto v = ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed);
  Eigen::MatrixXd G = v.zero_gain();
  G(0, v.output_index("nz")) = 0.02;
  G(0, v.output_index("K.y1")) = -0.7;
  const auto cl = ase::statespace::closed_loop(v, G);
  REQUIRE(cl.status == ase::Status::ok);
  // G as a zero-order element closing u_v = G y_v (positive feedback)
  ase::statespace::StateSpaceX<double> gj;
  gj.A.resize(0, 0);
  gj.B.resize(0, 3);
  gj.C.resize(1, 0);
  gj.D = G;
  gj.input_names = {"g.u0", "g.u1", "g.u2"};
  gj.output_names = {"g.y"};
  ase::statespace::StateSpaceX<double> vs = v.ss;
  const auto loop = ase::statespace::connect(ase::statespace::append(vs, gj), std::vector<ase::statespace::Connection>{
                                                          {"nz", "g.u0"},
                                                          {"th", "g.u1"},
                                                          {"K.y1", "g.u2"},
                                                          {"g.y", "tabcmd.u"}});
  CHECK((cl.A - loop.A).cwiseAbs().maxCoeff() <= 1e-13 * loop.A.cwiseAbs().maxCoeff());
  // closed-loop eigenvalues are zeros of det(I - G P(s))
  Eigen::EigenSolver<Eigen::MatrixXd> es(cl.A, false);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k) {
    const cd lam = es.eigenvalues()(k);
    const Eigen::MatrixXcd P = ase::statespace::transfer_matrix(v.ss, lam);
    const Eigen::MatrixXcd M = Eigen::MatrixXcd::Identity(1, 1) - G.cast<cd>() * P;
    worst = std::max(worst, std::abs(M(0, 0)) / std::max(1.0, (G.cast<cd>() * P).cwiseAbs().maxCoeff()));
  }
  INFO("worst |det(I - G P(lambda))| " << worst);
  CHECK(worst < 1e-6);  // eigenvalues of a stiff 18-state matrix: |dλ| ~ eps ||A||
  // the identity behind it: det(I - G P(s)) = det(I - G D) det(sI - Ā) / det(sI - A_v)
  Eigen::EigenSolver<Eigen::MatrixXd> eo(v.ss.A, false);
  const Eigen::MatrixXcd GD = Eigen::MatrixXcd::Identity(1, 1) - (G * v.ss.D).cast<cd>();
  double worst_ratio = 0.0;
  for (cd s : {cd(0.3, 2.0), cd(-1.0, 15.0), cd(2.0, -40.0)}) {
    cd ratio = GD.determinant();
    for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k)
      ratio *= (s - es.eigenvalues()(k)) / (s - eo.eigenvalues()(k));
    const cd lhs = (Eigen::MatrixXcd::Identity(1, 1) - G.cast<cd>() * ase::statespace::transfer_matrix(v.ss, s))
                       .determinant();
    worst_ratio = std::max(worst_ratio, std::abs(lhs - ratio) / std::abs(lhs));
  }
  INFO("worst determinant identity residual " << worst_ratio);
  CHECK(worst_ratio < 1e-9);
  // the open-loop eigenvalues are not (sanity: the gain changes the spectrum)
  const cd lam0 = eo.eigenvalues()(0);
  const Eigen::MatrixXcd P0 = ase::statespace::transfer_matrix(v.ss, lam0 + cd(1e-3, 0));
  CHECK(std::abs(1.0 - (G.cast<cd>() * P0)(0, 0)) > 1e-3);
}

TEST_CASE("closed_loop: gust input of the closed loop (7.9)", "[closed_loop]") {
  const Rig r = make_rig();
  const auto v = ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed);
  Eigen::MatrixXd G = v.zero_gain();
  G(0, 0) = 0.03;
  G(0, 1) = 0.5;
  const auto cl = ase::statespace::closed_loop(v, G);
  // B̄_vw by the closure of the full system with the gust inputs left open
  const auto all = ase::statespace::append(with_inputs(r.plant, r.plant.ss.inputs()), r.control);
  const auto veh = ase::statespace::connect(all, r.fixed);  // inputs [wG wG_dot tabcmd.u]
  ase::statespace::StateSpaceX<double> gj;
  gj.A.resize(0, 0);
  gj.B.resize(0, 3);
  gj.C.resize(1, 0);
  gj.D = G;
  gj.input_names = {"g.u0", "g.u1", "g.u2"};
  gj.output_names = {"g.y"};
  const auto loop = ase::statespace::connect(ase::statespace::append(veh, gj), std::vector<ase::statespace::Connection>{
      {"nz", "g.u0"}, {"th", "g.u1"}, {"K.y1", "g.u2"}, {"g.y", "tabcmd.u"}});
  REQUIRE(loop.inputs() == 2);
  CHECK((cl.Bw - loop.B).cwiseAbs().maxCoeff() <= 1e-13 * loop.B.cwiseAbs().maxCoeff());
}

TEST_CASE("closed_loop: a design change rebuilds only the plant blocks", "[closed_loop]") {
  Rig r = make_rig();
  const auto v = ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed);
  auto st2 = r.st;
  st2.Khh *= 1.3;
  st2.Mhh(0, 0) += 0.2;
  const auto p2 = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(st2, r.ap, r.fc, r.sensors), r.acts);
  const auto v2 = ase::statespace::update_plant(v, p2);
  const auto fresh = ase::statespace::gain_open_vehicle(p2, r.control, r.fixed);
  CHECK((v2.ss.A - fresh.ss.A).cwiseAbs().maxCoeff() == 0.0);
  CHECK((v2.ss.C - fresh.ss.C).cwiseAbs().maxCoeff() == 0.0);
  CHECK((v2.Bw - fresh.Bw).cwiseAbs().maxCoeff() == 0.0);
  // control block untouched
  CHECK((v2.ss.A.bottomRightCorner(v.nxc, v.nxc) - v.ss.A.bottomRightCorner(v.nxc, v.nxc))
            .cwiseAbs()
            .maxCoeff() == 0.0);
}

TEST_CASE("closed_loop: ill-posed gain loop is a status, not an exception", "[closed_loop]") {
  const Rig r = make_rig(true);
  const auto v = ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed);
  Eigen::MatrixXd G = v.zero_gain();
  G(v.input_index("gain.u"), v.output_index("gain.y")) = 0.5;  // 1 - 2 * 0.5 = 0
  const auto cl = ase::statespace::closed_loop(v, G);
  CHECK(cl.status == ase::Status::ill_posed);
  CHECK(cl.A.size() == 0);
  G(v.input_index("gain.u"), v.output_index("gain.y")) = 0.25;
  const auto ok = ase::statespace::closed_loop(v, G);
  CHECK(ok.status == ase::Status::ok);
  CHECK_THAT(ok.rcond, WithinAbs(0.5, 0.5));
}

TEST_CASE("closed_loop: bad vehicle connections are rejected naming the connection",
          "[closed_loop][errors]") {
  const Rig r = make_rig();
  using C = std::vector<ase::statespace::Connection>;
  REQUIRE_THROWS_WITH(ase::statespace::gain_open_vehicle(r.plant, r.control, C{{"nz", "flap"}}),
                      ASE_CONTAINS("connection #0 ('nz' -> 'flap'): plant-to-plant"));
  REQUIRE_THROWS_WITH(ase::statespace::gain_open_vehicle(r.plant, r.control, C{{"K.y0", "tabcmd.u"}}),
                      ASE_CONTAINS("control-to-control"));
  REQUIRE_THROWS_WITH(ase::statespace::gain_open_vehicle(r.plant, r.control, C{{"zz", "flap"}}),
                      ASE_CONTAINS("no plant sensor or control output named 'zz'"));
  REQUIRE_THROWS_WITH(ase::statespace::gain_open_vehicle(r.plant, r.control, C{{"K.y0", "wG[0]"}}),
                      ASE_CONTAINS("'wG[0]' is a gust input"));
  REQUIRE_THROWS_WITH(
      ase::statespace::gain_open_vehicle(r.plant, r.control, C{{"K.y0", "flap"}, {"K.y1", "flap"}}),
      ASE_CONTAINS("connection #1 ('K.y1' -> 'flap'): actuator input 'flap' already appears in "
                   "connection #0"));
  const auto v = ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed);
  REQUIRE_THROWS_WITH(ase::statespace::closed_loop(v, Eigen::MatrixXd::Zero(2, 2)),
                      ASE_CONTAINS("argument 'Gv' must be 1 x 3; found 2 x 2"));
  REQUIRE_THROWS_WITH(v.input_index("nope"), ASE_CONTAINS("found 'nope'"));
}

// ---- the closed-loop kernel ase::statespace::closed_loop(A, B, C, D, G) ----

namespace test_closed_loop {

template <class S>
using MatS = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

template <class S>
MatS<S> rnd(std::mt19937& g, Eigen::Index r, Eigen::Index c, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatS<S> m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) {
      if constexpr (ase::is_complex_v<S>) m(i, j) = scale * cd(u(g), u(g));
      else m(i, j) = scale * u(g);
    }
  return m;
}

// P(s) = C (sI - A)^-1 B + D, evaluated directly (complex LU), independent of the kernel
template <class S>
Eigen::MatrixXcd tf(const MatS<S>& A, const MatS<S>& B, const MatS<S>& C, const MatS<S>& D, cd s) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXcd sIA = s * Eigen::MatrixXcd::Identity(n, n) - A.template cast<cd>();
  return C.template cast<cd>() * sIA.partialPivLu().solve(B.template cast<cd>()) + D.template cast<cd>();
}

template <class S>
double rel_diff(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// the closed loop of the kernel, from r (added at u) to y, against the loop formula
// Y = (I - P(s) G)^-1 P(s) R at several s; returns the worst relative difference
template <class S>
double kernel_vs_loop_formula(std::mt19937& g) {
  const Eigen::Index n = 6, nu = 2, ny = 3;
  MatS<S> A = rnd<S>(g, n, n);
  A -= MatS<S>::Identity(n, n) * S(2.5);
  const MatS<S> B = rnd<S>(g, n, nu), C = rnd<S>(g, ny, n), D = rnd<S>(g, ny, nu, 0.5),
                G = rnd<S>(g, nu, ny, 0.4);
  const auto cl = ase::statespace::closed_loop(A, B, C, D, G);
  REQUIRE(cl.status == ase::Status::ok);
  REQUIRE(cl.message.empty());
  double worst = 0.0;
  for (cd s : {cd(0.3, 2.0), cd(-1.0, 15.0), cd(2.0, -40.0), cd(0.0, 0.7)}) {
    const Eigen::MatrixXcd P = tf<S>(A, B, C, D, s);
    const Eigen::MatrixXcd loop =
        (Eigen::MatrixXcd::Identity(ny, ny) - P * G.template cast<cd>()).partialPivLu().solve(P);
    const Eigen::MatrixXcd ss = tf<S>(cl.A, cl.Bt, cl.Ct, cl.Dt, s);
    worst = std::max(worst, rel_diff<S>(ss, loop));
  }
  // the factors agree with their definitions
  const MatS<S> L = MatS<S>::Identity(ny, ny) - D * G;
  const MatS<S> Li = L.inverse();
  CHECK((cl.K - G * Li).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((cl.BGL - B * G * Li).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((cl.A - (A + B * G * Li * C)).cwiseAbs().maxCoeff() < 1e-12);
  return worst;
}

// plant and controller as one block-diagonal system closed by u_p = y_c, u_c = y_p:
// the loop of (4.33) with G a permutation; from r at u_p to y_p it is
// G_cl(s) = (I - G_p(s) G_c(s))^-1 G_p(s) (positive feedback, Eq. 4.30)
template <class S>
double plant_controller_vs_loop_formula(std::mt19937& g) {
  const Eigen::Index np = 5, nk = 3, m = 2;  // plant 2 x 2, controller 2 x 2
  MatS<S> Ap = rnd<S>(g, np, np), Ak = rnd<S>(g, nk, nk);
  Ap -= MatS<S>::Identity(np, np) * S(2.0);
  Ak -= MatS<S>::Identity(nk, nk) * S(3.0);
  const MatS<S> Bp = rnd<S>(g, np, m), Cp = rnd<S>(g, m, np), Dp = rnd<S>(g, m, m, 0.4);
  const MatS<S> Bk = rnd<S>(g, nk, m), Ck = rnd<S>(g, m, nk), Dk = rnd<S>(g, m, m, 0.4);
  const Eigen::Index n = np + nk;
  MatS<S> A = MatS<S>::Zero(n, n), B = MatS<S>::Zero(n, 2 * m), C = MatS<S>::Zero(2 * m, n),
          D = MatS<S>::Zero(2 * m, 2 * m), G = MatS<S>::Zero(2 * m, 2 * m);
  A.topLeftCorner(np, np) = Ap;
  A.bottomRightCorner(nk, nk) = Ak;
  B.topLeftCorner(np, m) = Bp;
  B.bottomRightCorner(nk, m) = Bk;
  C.topLeftCorner(m, np) = Cp;
  C.bottomRightCorner(m, nk) = Ck;
  D.topLeftCorner(m, m) = Dp;
  D.bottomRightCorner(m, m) = Dk;
  G.topRightCorner(m, m).setIdentity();    // u_p = y_c
  G.bottomLeftCorner(m, m).setIdentity();  // u_c = y_p
  const auto cl = ase::statespace::closed_loop(A, B, C, D, G);
  REQUIRE(cl.status == ase::Status::ok);
  double worst = 0.0;
  for (cd s : {cd(0.5, 1.0), cd(-0.2, 6.0), cd(1.0, -25.0)}) {
    const Eigen::MatrixXcd Gp = tf<S>(Ap, Bp, Cp, Dp, s), Gc = tf<S>(Ak, Bk, Ck, Dk, s);
    const Eigen::MatrixXcd ref = (Eigen::MatrixXcd::Identity(m, m) - Gp * Gc).partialPivLu().solve(Gp);
    const Eigen::MatrixXcd ss = tf<S>(cl.A, cl.Bt, cl.Ct, cl.Dt, s).topLeftCorner(m, m);
    worst = std::max(worst, rel_diff<S>(ss, ref));
  }
  return worst;
}

}  // namespace test_closed_loop

TEST_CASE("closed_loop kernel: the state-space closed loop equals (I - P(s) G)^-1 P(s), double "
          "and complex",
          "[closed_loop][kernel]") {
  std::mt19937 g(2015);
  for (int trial = 0; trial < 3; ++trial) {
    const double wd = test_closed_loop::kernel_vs_loop_formula<double>(g);
    const double wc = test_closed_loop::kernel_vs_loop_formula<cd>(g);
    INFO("trial " << trial << ": worst relative difference double " << wd << ", complex " << wc);
    CHECK(wd < 1e-10);
    CHECK(wc < 1e-10);
  }
}

TEST_CASE("closed_loop kernel: plant and controller closed by a permutation gain give "
          "(I - G_p(s) G_c(s))^-1 G_p(s)",
          "[closed_loop][kernel]") {
  std::mt19937 g(4330);
  for (int trial = 0; trial < 3; ++trial) {
    const double wd = test_closed_loop::plant_controller_vs_loop_formula<double>(g);
    const double wc = test_closed_loop::plant_controller_vs_loop_formula<cd>(g);
    INFO("trial " << trial << ": worst relative difference double " << wd << ", complex " << wc);
    CHECK(wd < 1e-10);
    CHECK(wc < 1e-10);
  }
}

TEST_CASE("closed_loop kernel: derivative in A, B, C, D and G, analytic vs dual vs central "
          "differences",
          "[closed_loop][kernel][derivatives]") {
  std::mt19937 g(434);
  using test_closed_loop::rnd;
  const Eigen::Index n = 5, nu = 2, ny = 3;
  const Eigen::MatrixXd A0 = rnd<double>(g, n, n) - 2.0 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd B0 = rnd<double>(g, n, nu), C0 = rnd<double>(g, ny, n),
                        D0 = rnd<double>(g, ny, nu, 0.5), G0 = rnd<double>(g, nu, ny, 0.4);
  // five parameters, each moving one matrix (p0 moves A and D together)
  const Eigen::MatrixXd A1 = rnd<double>(g, n, n), B1 = rnd<double>(g, n, nu),
                        C1 = rnd<double>(g, ny, n), D1 = rnd<double>(g, ny, nu),
                        G1 = rnd<double>(g, nu, ny);
  const Eigen::VectorXd p0 = (Eigen::VectorXd(5) << 0.1, -0.2, 0.3, 0.05, -0.1).finished();
  auto mats = [&](const auto& p) {
    using S = typename std::decay_t<decltype(p)>::Scalar;
    using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
    return std::array<M, 5>{M(A0.cast<S>() + A1.cast<S>() * p(0)), M(B0.cast<S>() + B1.cast<S>() * p(1)),
                            M(C0.cast<S>() + C1.cast<S>() * p(2)),
                            M(D0.cast<S>() + D1.cast<S>() * p(0) + D1.cast<S>() * p(3)),
                            M(G0.cast<S>() + G1.cast<S>() * p(4))};
  };
  const auto m0 = mats(p0);
  const auto cl = ase::statespace::closed_loop(m0[0], m0[1], m0[2], m0[3], m0[4]);
  REQUIRE(cl.status == ase::Status::ok);
  const Eigen::MatrixXd Z;  // empty: zero derivative
  const std::array<std::array<Eigen::MatrixXd, 5>, 5> dirs{{{A1, Z, Z, D1, Z},
                                                            {Z, B1, Z, Z, Z},
                                                            {Z, Z, C1, Z, Z},
                                                            {Z, Z, Z, D1, Z},
                                                            {Z, Z, Z, Z, G1}}};
  Eigen::MatrixXd JA(n * n, 5), JK(nu * ny, 5);
  for (int i = 0; i < 5; ++i) {
    const auto& d = dirs[size_t(i)];
    const Eigen::MatrixXd dA = d[0].size() ? d[0] : Eigen::MatrixXd(Eigen::MatrixXd::Zero(n, n));
    const Eigen::MatrixXd dAbar = ase::statespace::closed_loop_matrix_derivative(cl, dA, d[1], d[2], d[3], d[4]);
    const Eigen::MatrixXd dK = ase::statespace::closed_loop_gain_factor_derivative(cl, d[3], d[4]);
    JA.col(i) = Eigen::Map<const Eigen::VectorXd>(dAbar.data(), dAbar.size());
    JK.col(i) = Eigen::Map<const Eigen::VectorXd>(dK.data(), dK.size());
  }
  const auto fA = [&](const auto& p) {
    const auto m = mats(p);
    return ase::statespace::closed_loop(m[0], m[1], m[2], m[3], m[4]).A;
  };
  const auto fK = [&](const auto& p) {
    const auto m = mats(p);
    return ase::statespace::closed_loop(m[0], m[1], m[2], m[3], m[4]).K;
  };
  const auto ca = ase::testing::check_derivatives(fA, p0, JA);
  INFO("closed-loop matrix:\n" << ca.report);
  CHECK(ca.ok());
  const auto ck = ase::testing::check_derivatives(fK, p0, JK);
  INFO("gain factor K:\n" << ck.report);
  CHECK(ck.ok());
  // the gain derivative of chapter 6 is the same thing with dG = e_i e_j^T
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nu, ny);
  E(1, 2) = 1.0;
  CHECK((ase::statespace::closed_loop_gain_derivative(cl, 1, 2) -
         ase::statespace::closed_loop_matrix_derivative(cl, Eigen::MatrixXd(Eigen::MatrixXd::Zero(n, n)), Z, Z, Z, E))
            .cwiseAbs()
            .maxCoeff() < 1e-14);
}

TEST_CASE("closed_loop kernel: D G = I (unit feed-through, gain 1) is ill_posed, never a matrix",
          "[closed_loop][kernel]") {
  std::mt19937 g(7);
  using test_closed_loop::rnd;
  const Eigen::MatrixXd A = rnd<double>(g, 3, 3) - 2.0 * Eigen::MatrixXd::Identity(3, 3);
  const Eigen::MatrixXd B = rnd<double>(g, 3, 1), C = rnd<double>(g, 1, 3);
  const Eigen::MatrixXd D = Eigen::MatrixXd::Ones(1, 1), G = Eigen::MatrixXd::Ones(1, 1);
  auto check_ill = [](const auto& cl) {
    CHECK(cl.status == ase::Status::ill_posed);
    CHECK_FALSE(cl.ok());
    CHECK(cl.rcond <= ase::statespace::closed_loop_rcond_tol);
    CHECK(cl.A.size() == 0);
    CHECK(cl.Bt.size() == 0);
    CHECK(cl.Ct.size() == 0);
    CHECK(cl.Dt.size() == 0);
    CHECK(cl.K.size() == 0);
    CHECK(cl.BGL.size() == 0);
    CHECK_THAT(cl.message, ASE_CONTAINS("ill posed"));
  };
  check_ill(ase::statespace::closed_loop(A, B, C, D, G));
  check_ill(ase::statespace::closed_loop(A, B, C, D, Eigen::MatrixXcd(G.cast<cd>())));  // complex gain
  using Dl = ase::dual<double, 1>;
  Eigen::Matrix<Dl, -1, -1> Dd = D.cast<Dl>();
  Dd(0, 0).derivatives()(0) = 3.0;  // the derivative part does not make it regular
  check_ill(ase::statespace::closed_loop(Eigen::Matrix<Dl, -1, -1>(A.cast<Dl>()), Eigen::Matrix<Dl, -1, -1>(B.cast<Dl>()),
                             Eigen::Matrix<Dl, -1, -1>(C.cast<Dl>()), Dd, G));
  // two loops, D G singular but not zero: the rank-one defect is found
  const Eigen::MatrixXd B2 = rnd<double>(g, 3, 2), C2 = rnd<double>(g, 2, 3);
  Eigen::MatrixXd D2(2, 2), G2(2, 2);
  D2 << 2.0, 1.0, 0.0, 0.0;
  G2 << 0.5, 0.0, 0.0, 0.3;  // D G = [1 0.3; 0 0]: I - D G has a zero column
  check_ill(ase::statespace::closed_loop(A, B2, C2, D2, G2));
  // near the threshold: rcond ~ 1e-14 is ill posed, ~ 1e-6 is not
  check_ill(ase::statespace::closed_loop(A, B, C, D, Eigen::MatrixXd::Constant(1, 1, 1.0 - 1e-14)));
  const auto ok = ase::statespace::closed_loop(A, B, C, D, Eigen::MatrixXd::Constant(1, 1, 1.0 - 1e-6));
  CHECK(ok.status == ase::Status::ok);
  CHECK(ok.A.rows() == 3);
  // derivatives of an ill-posed loop are refused
  REQUIRE_THROWS_WITH(ase::statespace::closed_loop_matrix_derivative(ase::statespace::closed_loop(A, B, C, D, G), A, B, C, D, G),
                      ASE_CONTAINS("must be well posed; found status ill_posed"));
  // an empty loop (no gains) is the open loop, well posed
  const auto none = ase::statespace::closed_loop(A, Eigen::MatrixXd(3, 0), Eigen::MatrixXd(0, 3), Eigen::MatrixXd(0, 0),
                                     Eigen::MatrixXd(0, 0));
  CHECK(none.status == ase::Status::ok);
  CHECK((none.A - A).cwiseAbs().maxCoeff() == 0.0);
  REQUIRE_THROWS_WITH(ase::statespace::closed_loop(A, B, C, D, Eigen::MatrixXd::Ones(2, 1)),
                      ASE_CONTAINS("ase::statespace::closed_loop: argument 'G' must be 1 x 1; found 2 x 1"));
}

// ---- output selection and the plant without actuators ----

TEST_CASE("gain_open_vehicle: VehicleOptions::outputs selects rows of (4.28); unknown or connected "
          "names are refused",
          "[closed_loop]") {
  const Rig r = make_rig();
  const auto all = ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed);  // outputs nz, th, K.y1
  ase::statespace::VehicleOptions o;
  o.outputs = std::vector<std::string>{"K.y1", "nz"};
  const auto v = ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed, o);
  REQUIRE(v.ss.output_names == std::vector<std::string>{"nz", "K.y1"});
  CHECK(v.ss.A == all.ss.A);
  CHECK(v.ss.B == all.ss.B);
  CHECK(v.Bw == all.Bw);
  for (Eigen::Index k : {0, 1}) {
    const Eigen::Index row = k == 0 ? 0 : 2;
    CHECK(v.ss.C.row(k) == all.ss.C.row(row));
    CHECK(v.ss.D.row(k) == all.ss.D.row(row));
    CHECK(v.Cw.row(k) == all.Cw.row(row));
  }
  o.outputs = std::vector<std::string>{};  // none: no gain-loop output
  CHECK(ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed, o).outputs() == 0);
  o.outputs = std::vector<std::string>{"nz", "q"};  // q drives filt.u
  REQUIRE_THROWS_WITH(ase::statespace::gain_open_vehicle(r.plant, r.control, r.fixed, o),
                      ASE_CONTAINS("argument 'options.outputs[1]' must name a plant sensor or control output not "
                                   "in a fixed connection; found 'q'"));
}

TEST_CASE("gain_open_vehicle on an aeroelastic plant without actuators: equals the generic closure, "
          "its derivative (with dB_v, dD_v) central differences",
          "[closed_loop][derivatives]") {
  std::mt19937 g(91);
  ase::modal::GeneralizedMatrices<double> st = random_structure(g, 3, 2);
  st.psi.resize(0, 0);
  const ase::rfa::Approximation<double> ap = random_approximation(g, 3, 2, 1, 2);
  const ase::FlightCondition fc{150.0, 1.1, 0.6};
  const std::vector<ase::Sensor> sensors{{ase::SensorKind::acceleration, random_matrix(g, 1, 3), "nz"},
                                         {ase::SensorKind::displacement, random_matrix(g, 1, 3), "th"},
                                         {ase::SensorKind::velocity, random_matrix(g, 1, 3), "q"}};
  ase::statespace::ControlSystem cs;
  cs.add_transfer_function("filt", {20.0, 3.0}, {1.0, 20.0})  // feed-through: nz's D reaches y_v
      .add_junction("split", Eigen::Vector2d(1.0, 1.0))
      .add_transfer_function("lag", {4.0}, {1.0, 4.0})
      .connect("split.y0", "filt.u")
      .connect("split.y1", "lag.u");
  const ase::statespace::StateSpaceX<double> control = cs.assemble();
  const std::vector<ase::statespace::Connection> fixed{{"nz", "split.u"}};
  auto vehicle = [&](const ase::modal::GeneralizedMatrices<double>& s) {
    return ase::statespace::gain_open_vehicle(ase::statespace::aeroelastic_plant(s, ap, fc, sensors), control, fixed);
  };
  const ase::statespace::AeroelasticPlant<double> ae = ase::statespace::aeroelastic_plant(st, ap, fc, sensors);
  const auto v = vehicle(st);
  REQUIRE(v.inputs() == 6);  // [delta; delta'; delta''] of 2 surfaces
  REQUIRE(v.nu_ae == 6);
  REQUIRE(v.ss.output_names == std::vector<std::string>{"th", "q", "filt.y", "lag.y"});
  // independent path: append everything and close with (4.25)
  ase::statespace::StateSpaceX<double> P;
  P.A = ae.ss.A;
  P.B = ae.ss.B;
  P.C = ae.ss.C;
  P.D = ae.ss.D;
  P.input_names = ae.ss.input_names;
  P.output_names = ae.ss.output_names;
  const auto ref = ase::statespace::connect(ase::statespace::append(P, control), fixed);
  REQUIRE(ref.inputs() == 8);
  const double sa = ref.A.cwiseAbs().maxCoeff(), sc = ref.C.cwiseAbs().maxCoeff();
  CHECK((v.ss.A - ref.A).cwiseAbs().maxCoeff() <= 1e-13 * sa);
  CHECK((v.ss.B - ref.B.leftCols(6)).cwiseAbs().maxCoeff() <= 1e-13 * sa);
  CHECK((v.Bw - ref.B.rightCols(2)).cwiseAbs().maxCoeff() <= 1e-13 * sa);
  CHECK((v.ss.C - ref.C).cwiseAbs().maxCoeff() <= 1e-13 * sc);
  CHECK((v.ss.D - ref.D.leftCols(6)).cwiseAbs().maxCoeff() <= 1e-13 * sc);
  CHECK((v.Cw - ref.D.rightCols(2)).cwiseAbs().maxCoeff() <= 1e-13 * sc);
  CHECK(v.ss.D.row(2).cwiseAbs().maxCoeff() > 0);  // the accelerometer's delta'' feed-through through filt
  CHECK(v.gust_input_names.size() == 2);
  // derivative: dK (linear) and dM (through M-bar^-1)
  const Eigen::MatrixXd dK = random_matrix(g, 3, 3) * 0.3, dM = random_matrix(g, 3, 3) * 0.02;
  const Eigen::MatrixXd dAp2 = ase::statespace::plant_derivative(ae, dK, dM, Eigen::MatrixXd(), Eigen::MatrixXd());
  const auto dv = ase::statespace::vehicle_derivative(v, dAp2);
  const double h = 1e-5;
  ase::modal::GeneralizedMatrices<double> sp = st, sm = st;
  sp.Khh += h * dK;
  sp.Mhh += h * dM;
  sm.Khh -= h * dK;
  sm.Mhh -= h * dM;
  const auto vp = vehicle(sp), vm = vehicle(sm);
  auto close = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    REQUIRE(a.rows() == b.rows());
    REQUIRE(a.cols() == b.cols());
    return (a - b).cwiseAbs().maxCoeff() <= 1e-6 * std::max(1.0, b.cwiseAbs().maxCoeff());
  };
  CHECK(close(dv.dA, (vp.ss.A - vm.ss.A) / (2 * h)));
  CHECK(close(dv.dB, (vp.ss.B - vm.ss.B) / (2 * h)));
  CHECK(close(dv.dC, (vp.ss.C - vm.ss.C) / (2 * h)));
  CHECK(close(dv.dD, (vp.ss.D - vm.ss.D) / (2 * h)));
  CHECK(close(dv.dBw, (vp.Bw - vm.Bw) / (2 * h)));
  CHECK(close(dv.dCw, (vp.Cw - vm.Cw) / (2 * h)));
  CHECK(dv.dB.cwiseAbs().maxCoeff() > 1e-6);
  CHECK(dv.dD.cwiseAbs().maxCoeff() > 1e-6);
  // the closed-loop derivative (4.34) assumes dB_v = dD_v = 0: refused, naming why
  const auto cl = ase::statespace::closed_loop(v, v.zero_gain());
  REQUIRE_THROWS_WITH(ase::statespace::closed_loop_derivative(cl, dv), ASE_CONTAINS("argument 'dv' must have"));
  // a control output cannot drive a plant input of a plant without actuators
  const std::vector<ase::statespace::Connection> bad{{"nz", "split.u"}, {"lag.y", ae.ss.input_names[0]}};
  REQUIRE_THROWS_WITH(ase::statespace::gain_open_vehicle(ae, control, bad), ASE_CONTAINS("connection #1"));
}
