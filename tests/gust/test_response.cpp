// Tests of ase/gust/response.hpp: augmented system (7.20)-(7.21), reduction
// (7.23)-(7.24), covariance and RMS (7.26)-(7.28), PSDs, sensitivities (7.29)-(7.30).
#include <ase/core/dual.hpp>
#include <ase/gust/response.hpp>
#include <ase/modal/generalized.hpp>
#include <ase/models/typical_section.hpp>
#include <ase/rfa/fitter.hpp>  // FitResult; the fit itself: support/rfa_fit.hpp
#include <ase/rfa/approximation.hpp>
#include <ase/statespace/plant.hpp>
#include <ase/testing/derivatives.hpp>

#include <Eigen/Dense>
#include <random>
#include <utility>

#include "linalg/random_matrices.hpp"
#include "support/catch.hpp"
#include "support/rfa_fit.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
using ase::gust::FilterKind;

namespace {
// A hand-assembled rigid + flexible aircraft in pitch and plunge with quasi-steady
// aerodynamics, states x = [z, theta, z', theta', q_f, q_f'] (z up). The angle of
// attack alpha = theta - z'/V - w_G/V makes the plunge displacement z absent from A
// (a zero column: removed) and gives the theta = Z'/V zero root (eliminated by (7.23)).
// Affine in the design vector v: v0 scales the flexible stiffness, v1 is a pitch-
// damper gain theta' -> pitching moment (a closed-loop gain of (4.33)), v2 a
// structural coupling.
template <class S>
struct Aircraft {
  Eigen::Matrix<S, 6, 6> A;
  Eigen::Matrix<S, 6, 2> Bg;   // gust columns [w_G, w_G']
  Eigen::Matrix<S, 3, 6> C;    // outputs: plunge acceleration z'', pitch rate, q_f
  Eigen::Matrix<S, 3, 2> Dg;   // gust feed-through (acceleration row only), (7.5)
};
// `lift_error` adds to dz''/dtheta without the matching z' term: the theta = Z'/V root is
// then a small nonzero real root, as fitted tabulated aerodynamics (no k = 0) leave it.
template <class S>
Aircraft<S> aircraft(const Eigen::Matrix<S, Eigen::Dynamic, 1>& v, double lift_error = 0.0) {
  const double V = 120.0, La = 4.0, Ma = -6.0, Mq = -1.2, Mw = -0.3;
  const S wf2 = S(400.0) * (1.0 + v(0));  // flexible-mode stiffness
  const S g = v(1);                        // pitch-damper gain (negative = more damping)
  const S k = S(0.5) + v(2);               // flexible coupling into pitch
  Aircraft<S> a;
  a.A.setZero();
  a.Bg.setZero();
  a.A(0, 2) = S(1);
  a.A(1, 3) = S(1);
  // z'' = La * alpha + 0.8 q_f'' coupling through q_f
  a.A(2, 1) = S(La + lift_error);
  a.A(2, 2) = S(-La / V);
  a.A(2, 4) = S(2.0);
  // theta'' = Ma alpha + (Mq + g) theta' + k q_f
  a.A(3, 1) = S(Ma);
  a.A(3, 2) = S(-Ma / V);
  a.A(3, 3) = S(Mq) + g;
  a.A(3, 4) = k;
  // q_f'' = -wf2 q_f - 2 zeta wf q_f' + 3 alpha
  a.A(4, 5) = S(1);
  a.A(5, 4) = -wf2;
  a.A(5, 5) = S(-1.2);
  a.A(5, 1) = S(3.0);
  a.A(5, 2) = S(-3.0 / V);
  a.Bg(2, 0) = S(-La / V);
  a.Bg(3, 0) = S(-Ma / V);
  a.Bg(3, 1) = S(Mw / V);
  a.Bg(5, 0) = S(-3.0 / V);
  a.Bg(5, 1) = S(0.02);
  a.C.setZero();
  a.C.row(0) = a.A.row(2);  // z'' = A row: acceleration output (4.8)
  a.C(1, 3) = S(1);
  a.C(2, 4) = S(1);
  a.Dg.setZero();
  a.Dg.row(0) = a.Bg.row(2);  // (7.5): acceleration feed-through of the gust
  return a;
}
ase::gust::GustParams gust() {
  ase::gust::GustParams g;
  g.sigma = 2.0;
  g.scale_length = 762.0;
  g.velocity = 120.0;
  g.lowpass = 40.0;
  return g;
}
template <class S>
ase::gust::GustSystem<S> full_system(const Eigen::Matrix<S, Eigen::Dynamic, 1>& v, FilterKind fk,
                                     double lift_error = 0.0) {
  const Aircraft<S> a = aircraft<S>(v, lift_error);
  return ase::gust::augment(a.A, a.Bg, a.C, a.Dg, ase::gust::gust_filter(fk, gust()));
}
const ase::gust::Reduction kReduction{{0}, true};
}  // namespace

namespace test_response {
/// (7.29)-(7.30) after the reduction `red` at v0 = (0.1, -0.4, 0.05), Dryden: analytic
/// (dA1, dC1 exact: the model is affine in v; then reduce_derivative and sensitivity)
/// against dual numbers run straight through reduce + analyze and central differences.
/// Returns the analytic sensitivities and the nominal RMS.
std::pair<ase::gust::GustSensitivity, Eigen::VectorXd> sensitivities_three_ways(double lift_error,
                                                                                const ase::gust::Reduction& reduction) {
  const Eigen::VectorXd v0 = Eigen::Vector3d(0.1, -0.4, 0.05);
  const FilterKind fk = FilterKind::dryden;
  auto f = [&](const auto& v) {
    using S = typename std::decay_t<decltype(v)>::Scalar;
    const auto red = ase::gust::reduce(full_system<S>(v, fk, lift_error), reduction);
    const auto r = ase::gust::analyze(red.system);
    return Eigen::Matrix<S, Eigen::Dynamic, 1>(r.mean_square);
  };
  const auto full = full_system<double>(v0, fk, lift_error);
  const auto red = ase::gust::reduce(full, reduction);
  REQUIRE(red.status == ase::Status::ok);
  const auto resp = ase::gust::analyze(red.system);
  REQUIRE(resp.status == ase::Status::ok);
  std::vector<Eigen::MatrixXd> dA, dC;
  std::vector<Eigen::VectorXd> dB;
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd e = v0;
    e(k) += 1.0;
    const auto fe = full_system<double>(e, fk, lift_error);
    Eigen::MatrixXd da, dc;
    Eigen::VectorXd db;
    ase::gust::reduce_derivative(red, full, fe.A - full.A, fe.C - full.C, da, db, dc);
    dA.push_back(da);
    dB.push_back(db);
    dC.push_back(dc);
  }
  const auto sens = ase::gust::sensitivity(resp, red.system, dA, dC, dB);
  REQUIRE(sens.status == ase::Status::ok);
  const auto chk = ase::testing::check_derivatives(f, v0, sens.d_mean_square);
  INFO(chk.report);
  CHECK(chk.ok());
  CHECK(chk.err_dual < 1e-9);
  return {sens, resp.rms};
}
}  // namespace test_response

TEST_CASE("response: augmented system (7.20)-(7.21) has the block structure", "[gust]") {
  const Eigen::VectorXd v0 = Eigen::Vector3d::Zero();
  const auto a = aircraft<double>(v0);
  const auto f = ase::gust::gust_filter(FilterKind::dryden, gust());
  const auto s = ase::gust::augment(a.A, a.Bg, a.C, a.Dg, f);
  REQUIRE(s.states() == 9);
  CHECK(s.A.topLeftCorner(6, 6) == a.A);
  CHECK((s.A.topRightCorner(6, 3) - a.Bg * f.C).norm() == 0.0);
  CHECK(s.A.bottomLeftCorner(3, 6).isZero());
  CHECK(s.A.bottomRightCorner(3, 3) == f.A);
  CHECK(s.Bw.head(6).isZero());
  CHECK(s.Bw.tail(3) == f.B.col(0));
  CHECK((s.C.rightCols(3) - a.Dg * f.C).norm() == 0.0);
  REQUIRE_THROWS_WITH(ase::gust::augment(a.A, a.Bg.leftCols(1), a.C, a.Dg, f),
                      ASE_CONTAINS("argument 'Bbar_vw'"));
}

TEST_CASE("response: zero roots give a status; the reduction (7.23)-(7.24) removes them", "[gust]") {
  const Eigen::VectorXd v0 = Eigen::Vector3d(0.1, -0.5, 0.05);
  const auto full = full_system<double>(v0, FilterKind::dryden);
  SECTION("unreduced: plunge displacement gives a zero root") {
    const auto r = ase::gust::analyze(full);
    CHECK(r.status == ase::Status::unstable);
    CHECK(r.rms.size() == 0);
  }
  SECTION("only the deletion: theta = Z'/V zero root remains") {
    const auto red = ase::gust::reduce(full, ase::gust::Reduction{{0}, false});
    REQUIRE(red.system.states() == 8);
    const auto r = ase::gust::analyze(red.system);
    CHECK(r.status == ase::Status::unstable);
    CHECK(!r.message.empty());
  }
  SECTION("deletion and transformation") {
    const auto red = ase::gust::reduce(full, kReduction);
    REQUIRE(red.status == ase::Status::ok);
    REQUIRE(red.system.states() == 7);
    CHECK_THAT(red.v(1), WithinRel(120.0, 1e-12));  // v = [1, V, 0, ...]: theta = Z'/V
    // the reduced spectrum is the full one without the two zeros
    const Eigen::VectorXcd ef = full.A.eigenvalues(), er = red.system.A.eigenvalues();
    int zeros = 0;
    for (Eigen::Index i = 0; i < ef.size(); ++i) zeros += std::abs(ef(i)) < 1e-9;
    CHECK(zeros == 2);
    for (Eigen::Index i = 0; i < er.size(); ++i) {
      double best = 1e300;
      for (Eigen::Index j = 0; j < ef.size(); ++j) best = std::min(best, std::abs(er(i) - ef(j)));
      // 1e-7: the Dryden filter's double pole 1/tau is computed to about sqrt(eps)
      CHECK(best < 1e-7 * (1 + std::abs(er(i))));
      CHECK(er(i).real() < 0);
    }
    const auto r = ase::gust::analyze(red.system);
    REQUIRE(r.status == ase::Status::ok);
    CHECK(r.residual < 1e-14);
    CHECK((r.rms.array() > 0).all());
  }
  SECTION("no zero root with v(0) != 0 is reported") {
    const auto red = ase::gust::reduce(full, ase::gust::Reduction{{0, 1}, true});
    CHECK(red.status == ase::Status::degenerate);
    CHECK_THAT(red.message, ASE_CONTAINS("no zero root"));
  }
  SECTION("the theta state need not come first: zero_root_state (a permutation, same RMS)") {
    // move theta (state 1) behind the flexible states: x' = P x
    const Eigen::Index n = full.states();
    std::vector<Eigen::Index> order;  // order[i]: the old state at new position i
    order.push_back(0);
    for (Eigen::Index i = 2; i < 6; ++i) order.push_back(i);
    order.push_back(1);
    for (Eigen::Index i = 6; i < n; ++i) order.push_back(i);
    ase::gust::GustSystem<double> perm = full;
    for (Eigen::Index i = 0; i < n; ++i) {
      perm.Bw(i) = full.Bw(order[size_t(i)]);
      perm.C.col(i) = full.C.col(order[size_t(i)]);
      for (Eigen::Index j = 0; j < n; ++j) perm.A(i, j) = full.A(order[size_t(i)], order[size_t(j)]);
    }
    ase::gust::Reduction rp{{0}, true};
    rp.zero_root_state = 5;  // theta's new position
    const auto a = ase::gust::reduce(full, kReduction), b = ase::gust::reduce(perm, rp);
    REQUIRE(a.status == ase::Status::ok);
    REQUIRE(b.status == ase::Status::ok);
    CHECK(b.kept.front() == 5);
    const auto ra = ase::gust::analyze(a.system), rb = ase::gust::analyze(b.system);
    REQUIRE(rb.status == ase::Status::ok);
    for (Eigen::Index i = 0; i < ra.rms.size(); ++i) CHECK_THAT(rb.rms(i), WithinRel(ra.rms(i), 1e-12));
    ase::gust::Reduction bad = rp;
    bad.zero_root_state = 0;  // deleted
    REQUIRE_THROWS_WITH(ase::gust::reduce(perm, bad), ASE_CONTAINS("red.zero_root_state"));
    bad.zero_root_state = n;
    REQUIRE_THROWS_WITH(ase::gust::reduce(perm, bad), ASE_CONTAINS("red.zero_root_state"));
  }
}

TEST_CASE("response: a near-zero root (fitted data) is eliminated with its own eigenvector", "[gust]") {
  const Eigen::VectorXd v0 = Eigen::Vector3d(0.1, -0.5, 0.05);
  const double eps = 2e-3;  // |lambda0| / |A| about 1e-6
  const auto full = full_system<double>(v0, FilterKind::dryden, eps);
  // the exact-zero default refuses it, naming the root it found
  const auto strict = ase::gust::reduce(full, kReduction);
  CHECK(strict.status == ase::Status::degenerate);
  CHECK_THAT(strict.message, ASE_CONTAINS("zero_root_tol"));
  ase::gust::Reduction loose = kReduction;
  loose.zero_root_tol = 1e-4;
  const auto red = ase::gust::reduce(full, loose);
  REQUIRE(red.status == ase::Status::ok);
  // lambda0 is the eigenvalue nearest 0 of the system after the deletion, and the reduced
  // spectrum is the rest of it (the transformation (7.23) with the exact eigenvector)
  ase::gust::GustSystem<double> deleted = ase::gust::reduce(full, ase::gust::Reduction{{0}, false}).system;
  const Eigen::VectorXcd ed = deleted.A.eigenvalues(), er = red.system.A.eigenvalues();
  Eigen::Index i0 = 0;
  for (Eigen::Index i = 1; i < ed.size(); ++i)
    if (std::abs(ed(i)) < std::abs(ed(i0))) i0 = i;
  INFO("lambda0 " << red.zero_root << " eigenvalue " << ed(i0));
  CHECK(std::abs(red.zero_root) > 0);
  CHECK_THAT(red.zero_root, WithinRel(ed(i0).real(), 1e-8));
  CHECK(std::abs(ed(i0).imag()) < 1e-12);
  REQUIRE(er.size() == ed.size() - 1);
  for (Eigen::Index i = 0; i < er.size(); ++i) {
    double best = 1e300;
    for (Eigen::Index j = 0; j < ed.size(); ++j)
      if (j != i0) best = std::min(best, std::abs(er(i) - ed(j)));
    CHECK(best < 1e-7 * (1 + std::abs(er(i))));  // the filter's double pole: about sqrt(eps)
  }
  CHECK(((deleted.A - red.zero_root * Eigen::MatrixXd::Identity(7 + 1, 7 + 1)) * red.v).norm() <
        1e-12 * deleted.A.norm() * red.v.norm());
  // the RMS tends to the exact-zero one as the lift error vanishes (continuity in eps)
  const auto exact = ase::gust::analyze(ase::gust::reduce(full_system<double>(v0, FilterKind::dryden), kReduction).system);
  const auto near = ase::gust::analyze(red.system);
  REQUIRE(near.status == ase::Status::ok);
  for (Eigen::Index i = 0; i < near.rms.size(); ++i) CHECK_THAT(near.rms(i), WithinRel(exact.rms(i), 5e-2));
}

TEST_CASE("response: sensitivities through a near-zero root elimination, three ways", "[gust][dual]") {
  ase::gust::Reduction loose = kReduction;
  loose.zero_root_tol = 1e-4;
  test_response::sensitivities_three_ways(2e-3, loose);
}

TEST_CASE("response: RMS^2 from Lyapunov equals the integral of the output PSD", "[gust]") {
  const Eigen::VectorXd v0 = Eigen::Vector3d(0.0, -0.5, 0.0);
  for (FilterKind fk : {FilterKind::dryden, FilterKind::von_karman_3, FilterKind::von_karman_4}) {
    const auto red = ase::gust::reduce(full_system<double>(v0, fk), kReduction);
    REQUIRE(red.status == ase::Status::ok);
    const auto r = ase::gust::analyze(red.system);
    REQUIRE(r.status == ase::Status::ok);
    for (Eigen::Index i = 0; i < red.system.outputs(); ++i) {
      const auto q = ase::gust::mean_square_by_integration(red.system, i, 1.0);
      REQUIRE(q.status == ase::Status::ok);
      INFO("filter " << int(fk) << " output " << i << ": Lyapunov " << r.mean_square(i)
                     << " PSD integral " << q.value);
      CHECK_THAT(r.mean_square(i), WithinRel(q.value, 1e-9));
    }
  }
}

TEST_CASE("response: an unstable closed loop gives Status::unstable, not numbers", "[gust]") {
  const Eigen::VectorXd v = Eigen::Vector3d(0.0, 5.0, 0.0);  // destabilizing pitch-rate gain
  const auto red = ase::gust::reduce(full_system<double>(v, FilterKind::dryden), kReduction);
  const auto r = ase::gust::analyze(red.system);
  CHECK(r.status == ase::Status::unstable);
  CHECK(r.max_real_eigenvalue > 0);
  CHECK(r.X.size() == 0);
  CHECK(r.rms.size() == 0);
  REQUIRE_THROWS_WITH(ase::gust::sensitivity(r, red.system, {}), ASE_CONTAINS("status ok"));
}

TEST_CASE("response: sensitivities (7.29)-(7.30) three ways", "[gust][dual]") {
  const auto [sens, rms] = test_response::sensitivities_three_ways(0.0, kReduction);
  // d(rms) = d(sigma^2) / (2 sigma)
  for (Eigen::Index i = 0; i < sens.d_rms.rows(); ++i)
    CHECK_THAT(sens.d_rms(i, 0), WithinRel(sens.d_mean_square(i, 0) / (2 * rms(i)), 1e-14));
}

TEST_CASE("response: output PSD curves for plots", "[gust]") {
  const Eigen::VectorXd v0 = Eigen::Vector3d(0.0, -0.5, 0.0);
  auto red = ase::gust::reduce(full_system<double>(v0, FilterKind::dryden), kReduction);
  red.system.output_names = {"z_ddot", "theta_dot", "q_f"};
  const auto c = ase::gust::psd_curve(red.system, 0.01, 100.0, 50);
  REQUIRE(c.omega.size() == 50);
  CHECK_THAT(c.omega(0), WithinRel(0.01, 1e-14));
  CHECK_THAT(c.omega(49), WithinRel(100.0, 1e-12));
  REQUIRE(c.psd.rows() == 3);
  CHECK((c.psd.array() >= 0).all());
  CHECK(c.names.size() == 3);
  const auto one = ase::gust::output_psd(red.system, c.omega, ase::gust::Normalization::one_sided);
  CHECK((one * 3.14159265358979323846 - c.psd).norm() < 1e-12 * c.psd.norm());
  REQUIRE_THROWS_WITH(ase::gust::psd_curve(red.system, 1.0, 0.5, 10), ASE_CONTAINS("omega_max"));
}

// Section loads (7.22) on a plant assembled by ase::statespace::aeroelastic_plant (4.5), (7.4): the
// load rows times the harmonic state response must equal the frequency-domain load
// -q [Q~_Lh(p) xi + Q~_LG(p) w_G / V] + omega^2 M_Lh xi with Q~(p) from the
// approximation's own evaluation (an independent code path) and p = i omega b / V.
TEST_CASE("response: section loads (7.22) by summation of forces", "[gust]") {
  const Eigen::Index nh = 2, nl = 2, na = 2;
  ase::modal::GeneralizedMatrices<double> st;
  st.Khh = Eigen::Vector2d(40.0, 250.0).asDiagonal();
  st.Mhh = Eigen::Matrix2d::Identity();
  st.Mhh(0, 1) = st.Mhh(1, 0) = 0.1;
  st.Bhh = 0.05 * Eigen::Matrix2d::Identity();
  st.Mhc = Eigen::MatrixXd::Zero(nh, 0);
  st.MLh.resize(nl, nh);
  st.MLh << 0.7, -0.2, 0.1, 0.4;
  st.MLc = Eigen::MatrixXd::Zero(nl, 0);
  ase::rfa::Approximation<double> ap;
  ap.nh = nh;
  ap.nc = 0;
  ap.ng = 1;
  ap.nl = nl;
  ap.A0 = 0.3 * Eigen::MatrixXd(ase_test::random_matrix(nh + nl, nh + 1, 1));
  ap.A1 = 0.2 * Eigen::MatrixXd(ase_test::random_matrix(nh + nl, nh + 1, 2));
  ap.A2 = 0.05 * Eigen::MatrixXd(ase_test::random_matrix(nh + nl, nh + 1, 3));
  ap.A2.col(nh).setZero();  // A_hG2 = A_LG2 = 0 (text after (7.1))
  ap.D = 0.2 * Eigen::MatrixXd(ase_test::random_matrix(nh + nl, na, 4));
  ap.E = 0.5 * Eigen::MatrixXd(ase_test::random_matrix(na, nh + 1, 5));
  ap.R = Eigen::Vector2d(-0.25, -0.9);
  ase::FlightCondition fc;
  fc.velocity = 60.0;
  fc.density = 1.2;
  fc.semichord = 0.8;
  const double q = fc.dynamic_pressure(), V = fc.velocity, b = fc.semichord;
  const auto plant = ase::statespace::aeroelastic_plant(st, ap, fc);
  const Eigen::Index nx = plant.ss.A.rows();
  REQUIRE(nx == 2 * nh + na);
  REQUIRE(plant.ss.B.cols() == 2);
  const auto filt = ase::gust::gust_filter(FilterKind::dryden, gust());
  const Eigen::MatrixXd A = plant.ss.A, Bw = plant.ss.B;
  const auto sys0 = ase::gust::augment(A, Bw, Eigen::MatrixXd::Zero(0, nx), Eigen::MatrixXd::Zero(0, 2), filt);
  ase::gust::LoadLayout lay;
  lay.xi = 0;
  lay.xi_dot = nh;
  lay.xa = 2 * nh;
  lay.xg = nx;
  const Eigen::MatrixXd L =
      ase::gust::section_load_rows(ap, st.MLh, st.MLc, q, V, b, lay, sys0.A, filt.C);
  REQUIRE(L.rows() == nl);
  REQUIRE(L.cols() == sys0.states());
  for (double w : {0.05, 0.7, 3.0, 11.0, 40.0}) {
    const Eigen::Index n = sys0.states();
    Eigen::MatrixXcd M = -sys0.A.cast<std::complex<double>>();
    M.diagonal().array() += std::complex<double>(0, w);
    const Eigen::VectorXcd x = M.partialPivLu().solve(sys0.Bw.cast<std::complex<double>>());
    const Eigen::VectorXcd xi = x.head(nh);
    const std::complex<double> wg = (filt.C.row(0).cast<std::complex<double>>() * x.tail(n - nx))(0);
    const Eigen::MatrixXcd Q = ap.evaluate(std::complex<double>(0, w * b / V));
    const Eigen::VectorXcd expected = -q * (Q.block(nh, 0, nl, nh) * xi + Q.block(nh, nh, nl, 1) * (wg / V)) +
                                      w * w * st.MLh.cast<std::complex<double>>() * xi;
    const Eigen::VectorXcd got = L.cast<std::complex<double>>() * x;
    INFO("omega " << w);
    CHECK((got - expected).norm() < 1e-10 * expected.norm());
  }
  // (this random aerodynamic model is not stable, so no RMS here: the load RMS is checked
  // on the typical section below)
  CHECK(ase::gust::analyze(sys0).status == ase::Status::unstable);
  REQUIRE_THROWS_WITH(ase::gust::section_load_rows(ap, st.MLh.leftCols(1), st.MLc, q, V, b, lay,
                                                   sys0.A, filt.C),
                      ASE_CONTAINS("argument 'MLh'"));
}

// The typical section (ch. 2 model, exact Theodorsen/Sears aerodynamics) with a control
// flap held fixed, fitted by the ch. 3 minimum-state fitter, assembled by the ch. 4
// plant, in Dryden turbulence. Two independent checks: (a) the Lyapunov mean squares
// equal the PSD integrals of the same state-space model; (b) they agree with a
// frequency-domain response that uses the exact tabulation-free aerodynamics Q(ik)
// instead of the rational approximation (the difference is the RFA error).
TEST_CASE("response: typical section in Dryden turbulence", "[gust][integration]") {
  ase::models::TypicalSectionParams p;
  p.gust = true;
  p.loads = true;
  p.flap = ase::models::FlapKind::control;
  p.structural_damping_g = 0.02;
  const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(16, 0.0, 1.5);
  const auto md = ase::models::typical_section(p, k);
  const auto fr = ase_test::fit_minimum_state(md.table, 4);  // = Fitter<double>(lag_count 4).fit
  REQUIRE(fr.status == ase::Status::ok);
  ase::FlightCondition fc;
  fc.velocity = 1.2 * md.reference_speed;
  fc.density = md.density;
  fc.semichord = md.semichord;
  const double q = fc.dynamic_pressure(), V = fc.velocity, b = fc.semichord;
  const auto plant = ase::statespace::aeroelastic_plant(md.structure, fr.approximation, fc);
  const Eigen::Index nh = md.structure.Khh.rows(), nx = plant.ss.A.rows(), nl = fr.approximation.nl;
  REQUIRE(nh == 2);
  REQUIRE(nl == 2);
  const Eigen::MatrixXd A = plant.ss.A;
  const Eigen::MatrixXd Bw = plant.ss.B.rightCols(2);  // [w_G, w_G'] columns of (7.4); flap fixed
  ase::gust::GustParams g;
  g.sigma = 0.01 * V;
  g.scale_length = 50.0 * b;
  g.velocity = V;
  g.lowpass = 30.0 * p.omega_alpha;
  const auto filt = ase::gust::gust_filter(FilterKind::dryden, g);
  Eigen::MatrixXd CR = Eigen::MatrixXd::Zero(2 * nh, nx);
  CR.leftCols(2 * nh).setIdentity();  // h/b, alpha, their rates
  auto sys = ase::gust::augment(A, Bw, CR, Eigen::MatrixXd::Zero(2 * nh, 2), filt);
  ase::gust::LoadLayout lay;
  lay.xi = 0;
  lay.xi_dot = nh;
  lay.xa = 2 * nh;
  lay.xg = nx;
  const Eigen::MatrixXd L = ase::gust::section_load_rows(fr.approximation, md.structure.MLh,
                                                         md.structure.MLc, q, V, b, lay, sys.A, filt.C);
  Eigen::MatrixXd C(2 * nh + nl, sys.states());
  C << sys.C, L;
  sys.C = C;
  const auto r = ase::gust::analyze(sys);
  REQUIRE(r.status == ase::Status::ok);
  CHECK(r.residual < 1e-13);
  // (a) same model, frequency domain
  for (Eigen::Index i = 0; i < sys.outputs(); ++i) {
    const auto qd = ase::gust::mean_square_by_integration(sys, i, p.omega_alpha);
    INFO("output " << i << " Lyapunov " << r.mean_square(i) << " integral " << qd.value);
    CHECK_THAT(r.mean_square(i), WithinRel(qd.value, 1e-8));
  }
  // (b) exact aerodynamics: [-w^2 M + i w B + K + q Q_hh(k)] xi = -(q/V) Q_hG(k) w_G
  const auto& st = md.structure;
  auto exact_response = [&](double w, Eigen::VectorXcd& xi, std::complex<double>& wg,
                            Eigen::MatrixXcd& Q) {
    Q = md.exact(w * b / V);
    wg = ase::gust::filter_response(FilterKind::dryden, g, w);
    const std::complex<double> iw(0, w);
    const Eigen::MatrixXcd Z = -w * w * st.Mhh.cast<std::complex<double>>() +
                               iw * st.Bhh.cast<std::complex<double>>() +
                               st.Khh.cast<std::complex<double>>() + q * Q.topLeftCorner(nh, nh);
    xi = Z.partialPivLu().solve(Eigen::VectorXcd(-(q / V) * Q.block(0, nh + 1, nh, 1) * wg));
  };
  const double pi = 3.14159265358979323846;
  for (Eigen::Index i = 0; i < nh + nl; ++i) {
    const bool load = i >= nh;
    const auto qe = ase::gust::integrate_half_line(
        [&](double w) {
          Eigen::VectorXcd xi;
          std::complex<double> wg;
          Eigen::MatrixXcd Q;
          exact_response(w, xi, wg, Q);
          if (!load) return std::norm(xi(i));
          const Eigen::Index l = i - nh;
          const std::complex<double> PL =
              (-q * (Q.block(nh + l, 0, 1, nh) * xi)(0) - q * Q(nh + l, nh + 1) * wg / V) +
              w * w * (st.MLh.row(l).cast<std::complex<double>>() * xi)(0);
          return std::norm(PL);
        },
        p.omega_alpha, 1e-10);
    const double ms_exact = qe.value / pi;
    const Eigen::Index out = load ? 2 * nh + (i - nh) : i;
    INFO("output " << out << ": Lyapunov (RFA) " << r.mean_square(out) << ", exact aerodynamics "
                   << ms_exact);
    CHECK_THAT(r.mean_square(out), WithinRel(ms_exact, 0.05));
  }
}

TEST_CASE("response: RMS from the output covariance alone equals the full solve's", "[gust]") {
  // Covariance::output_only forms [C][X][C]^T as (C U) Y (C U)^T on the Schur form,
  // without X; the numbers must be those of the state covariance to round-off, and
  // sensitivity() must give the same derivatives from either response.
  const Eigen::VectorXd v0 = Eigen::Vector3d(0.1, -0.4, 0.05);
  for (FilterKind fk : {FilterKind::dryden, FilterKind::von_karman_3}) {
    const auto full = full_system<double>(v0, fk);
    const auto red = ase::gust::reduce(full, kReduction);
    REQUIRE(red.status == ase::Status::ok);
    const auto rs = ase::gust::analyze(red.system);
    const auto ro = ase::gust::analyze(red.system, {}, 1e-12, ase::gust::Covariance::output_only);
    REQUIRE(rs.status == ase::Status::ok);
    REQUIRE(ro.status == ase::Status::ok);
    CHECK(ro.X.size() == 0);
    REQUIRE(ro.rms.size() == rs.rms.size());
    REQUIRE(ro.Y.rows() == rs.Y.rows());
    INFO("filter " << int(fk) << ": rel. difference of Y " << (ro.Y - rs.Y).norm() / rs.Y.norm()
                   << ", residuals " << ro.residual << " / " << rs.residual);
    CHECK((ro.Y - rs.Y).norm() <= 1e-12 * rs.Y.norm());
    for (Eigen::Index i = 0; i < rs.rms.size(); ++i)
      CHECK_THAT(ro.rms(i), ase_test::WithinRel(rs.rms(i), 1e-12));
    CHECK(ro.residual >= 0.0);
    CHECK(ro.residual < 1e-13);
    // sensitivities from the output-only response (X formed inside from the kept Schur form)
    std::vector<Eigen::MatrixXd> dA, dC;
    std::vector<Eigen::VectorXd> dB;
    for (int k = 0; k < 3; ++k) {
      Eigen::VectorXd e = v0;
      e(k) += 1.0;
      const auto fe = full_system<double>(e, fk);
      Eigen::MatrixXd da, dc;
      Eigen::VectorXd db;
      ase::gust::reduce_derivative(red, full, fe.A - full.A, fe.C - full.C, da, db, dc);
      dA.push_back(da);
      dB.push_back(db);
      dC.push_back(dc);
    }
    const auto ss = ase::gust::sensitivity(rs, red.system, dA, dC, dB);
    const auto so = ase::gust::sensitivity(ro, red.system, dA, dC, dB);
    REQUIRE(ss.status == ase::Status::ok);
    REQUIRE(so.status == ase::Status::ok);
    CHECK((so.d_mean_square - ss.d_mean_square).norm() <= 1e-11 * ss.d_mean_square.norm());
  }
  // an unstable system gives the same status and no numbers either way
  const Eigen::VectorXd vu = Eigen::Vector3d(0.0, 5.0, 0.0);  // destabilizing pitch-rate gain
  const auto sys = ase::gust::reduce(full_system<double>(vu, FilterKind::dryden), kReduction).system;
  const auto ru = ase::gust::analyze(sys, {}, 1e-12, ase::gust::Covariance::output_only);
  CHECK(ru.status == ase::Status::unstable);
  CHECK(ru.rms.size() == 0);
}
