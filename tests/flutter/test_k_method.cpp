// Tests of ase/flutter/k_method.hpp: the exact k-method flutter solution
// against a published typical-section result, an independent Python/scipy
// computation, and an independent p-k iteration written here.
#include <ase/flutter/k_method.hpp>
#include <ase/models/typical_section.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <functional>

#include <Eigen/Dense>

#include "support/catch.hpp"
#include "support/models_fixture.hpp"  // k_method compiled once (ase_test_models)

using ase_test::WithinAbs;
using ase_test::WithinRel;
using ase::models::FlapKind;
using ase::models::TypicalSectionParams;
using cd = std::complex<double>;

namespace test_k_method {

// Independent p-k iteration: at speed V, the root s of det[s² M + s B + K + q Q(ik)]
// with k = Im(s) b / V, iterated to a fixed point from the frequency guess w0.
cd pk_root(const ase::models::ModelData& m, double V, double w0) {
  const Eigen::Index n = m.structure.nh();
  const double q = 0.5 * m.density * V * V, b = m.semichord;
  const Eigen::MatrixXd Minv = m.structure.Mhh.inverse();
  double w = w0;
  cd s(0.0, w0);
  for (int it = 0; it < 200; ++it) {
    const double k = std::abs(w) * b / V;
    const Eigen::MatrixXcd Q = m.exact(k).topLeftCorner(n, n);
    Eigen::MatrixXcd A = Eigen::MatrixXcd::Zero(2 * n, 2 * n);
    A.topRightCorner(n, n).setIdentity();
    A.bottomLeftCorner(n, n) = -Minv.cast<cd>() * (m.structure.Khh.cast<cd>() + q * Q);
    A.bottomRightCorner(n, n) = -(Minv * m.structure.Bhh).cast<cd>();
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(A);
    Eigen::Index best = 0;
    for (Eigen::Index i = 1; i < 2 * n; ++i)
      if (std::abs(es.eigenvalues()(i) - s) < std::abs(es.eigenvalues()(best) - s)) best = i;
    const cd sn = es.eigenvalues()(best);
    const bool done = std::abs(sn - s) < 1e-14 * std::abs(sn);
    s = sn;
    w = s.imag();
    if (done) break;
  }
  return s;
}

// Flutter speed by bisection of the p-k damping Re(s) of the branch through (V, w).
double pk_flutter_speed(const ase::models::ModelData& m, double Vlo, double Vhi, double w0) {
  double wl = w0;
  REQUIRE(pk_root(m, Vlo, w0).real() < 0);
  REQUIRE(pk_root(m, Vhi, w0).real() > 0);
  for (int it = 0; it < 80; ++it) {
    const double Vm = 0.5 * (Vlo + Vhi);
    const cd s = pk_root(m, Vm, wl);
    if (s.real() < 0) Vlo = Vm; else Vhi = Vm;
    wl = s.imag();
    if (Vhi - Vlo < 1e-13 * Vm) break;
  }
  return 0.5 * (Vlo + Vhi);
}

// The 3-DOF typical section with a structural flap.
ase::models::ModelData flap_section() {
  TypicalSectionParams p;
  p.flap = FlapKind::structural;
  p.omega_beta_ratio = 1.5;
  p.x_beta = 0.02;
  p.r_beta2 = 0.01;
  return ase::models::typical_section(p, Eigen::VectorXd::LinSpaced(2, 0.0, 1.0));
}

}  // namespace test_k_method

using test_k_method::pk_flutter_speed;

TEST_CASE("k_method: Hodges & Pierce typical section with exact Theodorsen aerodynamics",
          "[flutter][k_method]") {
  // Case: Hodges & Pierce, Introduction to Structural Dynamics and Aeroelasticity
  // (Cambridge Univ. Press), Ch. 5 flutter example: a = -1/5, e = -1/10 (x_θ = e - a = 0.1),
  // μ = 20, r² = 6/25, σ = ω_h/ω_θ = 2/5. The textbook's flutter speed with Theodorsen
  // aerodynamics is U_F/(b ω_θ) ≈ 2.17-2.2 (read from its V-g plot; its value depends on
  // the aerodynamic model used there, docs/conventions.md on published figures).
  // Independent reference for the exact value: a separate Python implementation
  // (scipy.special.jv/yv for C(k), numpy.linalg.eigvals for the k-method eigenproblem,
  // scipy.optimize.brentq on g(k), xtol 1e-14) gives
  //   k_F = 0.29716520510546107, ω_F/ω_θ = 0.6489835368056494, U_F/(b ω_θ) = 2.1839149592743583.
  TypicalSectionParams p;  // defaults are exactly this case
  const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(2, 0.0, 1.0);
  const ase::models::ModelData m = ase::models::typical_section(p, k);
  const ase::flutter::KMethodResult r = ase::flutter::k_method(m);
  INFO(r.message);
  REQUIRE(r.status == ase::Status::ok);
  const double UF = r.speed / m.reference_speed;
  CHECK_THAT(UF, WithinRel(2.185, 0.01));  // published range 2.17-2.2
  CHECK_THAT(UF, WithinRel(2.1839149592743583, 1e-9));
  CHECK_THAT(r.frequency, WithinRel(0.6489835368056494, 1e-9));
  CHECK_THAT(r.k, WithinRel(0.29716520510546107, 1e-9));
  CHECK_THAT(r.dynamic_pressure, WithinRel(0.5 * r.speed * r.speed, 1e-14));
  CHECK(r.residual < 1e-10);  // the determinant vanishes there
  CHECK(r.branch == 1);       // the pitch-dominated (higher-frequency) branch
  CHECK(r.mode.size() == 2);

  SECTION("independent p-k iteration on the exact Q gives the same flutter speed") {
    const double Vpk = pk_flutter_speed(m, 0.97 * r.speed, 1.03 * r.speed, r.frequency);
    CHECK_THAT(Vpk, WithinRel(r.speed, 1e-9));
  }
  SECTION("the result is dimensionally consistent (b, ρ, ω_α scale out)") {
    TypicalSectionParams p2 = p;
    p2.semichord = 0.7; p2.density = 1.2; p2.omega_alpha = 30.0;
    const auto m2 = ase::models::typical_section(p2, k);
    const auto r2 = ase::flutter::k_method(m2);
    REQUIRE(r2.status == ase::Status::ok);
    CHECK_THAT(r2.speed / m2.reference_speed, WithinRel(UF, 1e-10));
    CHECK_THAT(r2.k, WithinRel(r.k, 1e-10));
  }
  SECTION("the V-g scan is populated and g crosses zero at the reported k") {
    CHECK(r.scan_k.size() == 300);
    CHECK(r.scan_g.cols() == 2);
    CHECK(std::isfinite(r.scan_g(0, 0)));
    bool found = false;
    for (const auto& c : r.crossings) found = found || (c.onset && c.speed() == r.speed);
    CHECK(found);
  }
}

TEST_CASE("k_method: viscous structural damping raises the flutter speed; p-k agrees",
          "[flutter][k_method]") {
  TypicalSectionParams p;
  p.structural_damping_g = 0.03;
  const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(2, 0.0, 1.0);
  const auto m = ase::models::typical_section(p, k);
  const auto r = ase::flutter::k_method(m);
  REQUIRE(r.status == ase::Status::ok);
  CHECK(r.speed > 2.1839149592743583);
  CHECK(r.residual < 1e-10);
  const double Vpk = pk_flutter_speed(m, 0.97 * r.speed, 1.03 * r.speed, r.frequency);
  CHECK_THAT(Vpk, WithinRel(r.speed, 1e-9));
}

TEST_CASE("k_method: 3-DOF section with a structural flap, cross-checked by p-k",
          "[flutter][k_method]") {
  const auto m = test_k_method::flap_section();
  const auto r = ase::flutter::k_method(m);
  INFO(r.message);
  REQUIRE(r.status == ase::Status::ok);
  CHECK(r.residual < 1e-10);
  CHECK(r.mode.size() == 3);
  const double Vpk = pk_flutter_speed(m, 0.99 * r.speed, 1.01 * r.speed, r.frequency);
  CHECK_THAT(Vpk, WithinRel(r.speed, 1e-8));
}

TEST_CASE("k_method: statuses and invalid input", "[flutter][k_method]") {
  TypicalSectionParams p;
  const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(2, 0.0, 1.0);
  const auto m = ase::models::typical_section(p, k);
  SECTION("no crossing in the scanned range") {
    ase::flutter::KMethodOptions o;
    o.k_min = 0.5;  // speeds below flutter only
    o.n_k = 20;
    const auto r = ase::flutter::k_method(m, o);
    CHECK(r.status == ase::Status::no_crossing);
    CHECK(r.message.find("no flutter onset") != std::string::npos);
  }
  SECTION("bad arguments name themselves") {
    ase::flutter::KMethodOptions o;
    o.k_min = 0.0;
    REQUIRE_THROWS_WITH(ase::flutter::k_method(m, o), ASE_CONTAINS("k_min"));
    o = {};
    o.n_k = 1;
    REQUIRE_THROWS_WITH(ase::flutter::k_method(m, o), ASE_CONTAINS("n_k"));
    Eigen::MatrixXd Mbad = m.structure.Mhh;
    Mbad(0, 0) = -1.0;
    REQUIRE_THROWS_WITH(ase::flutter::k_method(Mbad, m.structure.Khh, m.structure.Bhh, m.exact,
                                                       1.0, 1.0),
                        ASE_CONTAINS("argument 'M'"));
    REQUIRE_THROWS_WITH(ase::flutter::k_method(m.structure.Mhh, m.structure.Khh.topRows(1),
                                                       m.structure.Bhh, m.exact, 1.0, 1.0),
                        ASE_CONTAINS("argument 'K'"));
    REQUIRE_THROWS_WITH(ase::flutter::k_method(m.structure.Mhh, m.structure.Khh, m.structure.Bhh,
                                                       m.exact, -1.0, 1.0),
                        ASE_CONTAINS("argument 'density'"));
    ase::models::ModelData empty = m;
    empty.exact = nullptr;
    REQUIRE_THROWS_WITH(ase::flutter::k_method(empty), ASE_CONTAINS("model.exact"));
  }
}

TEST_CASE("k_method: its crossings are flutter::Crossing (speed(), omega(), condition) with the k data",
          "[flutter][k_method]") {
  TypicalSectionParams p;
  const auto m = ase::models::typical_section(p, Eigen::VectorXd::LinSpaced(2, 0.0, 1.0));
  const ase::flutter::KMethodResult r = ase::flutter::k_method(m);
  REQUIRE(r.status == ase::Status::ok);
  REQUIRE_FALSE(r.crossings.empty());
  for (const ase::flutter::KMethodCrossing& c : r.crossings) {
    const ase::flutter::Crossing& base = c;  // the type the state-space and p-k sweeps report
    CHECK(base.kind == ase::flutter::CrossingKind::flutter);
    CHECK(base.refine_status == ase::Status::ok);
    CHECK(base.speed() == base.velocity);
    CHECK(base.omega() == base.frequency);
    CHECK_THAT(base.speed(), WithinRel(base.omega() * m.semichord / c.k, 1e-15));  // V = ω b / k
    CHECK(base.condition.velocity == base.speed());
    CHECK(base.condition.density == m.density);
    CHECK(base.condition.semichord == m.semichord);
    CHECK_THAT(c.dynamic_pressure, WithinRel(base.condition.dynamic_pressure(), 1e-15));
    // point: the first scan point past the crossing (k decreasing = speed increasing)
    REQUIRE(base.point >= 1);
    CHECK(r.scan_k(base.point) < c.k);
    CHECK(r.scan_k(base.point - 1) > c.k);
  }
  const ase::flutter::KMethodCrossing& first = r.crossings[0];
  CHECK(first.speed() == r.speed);
  CHECK(first.omega() == r.frequency);
}


TEST_CASE("k_method: on badly scaled coordinates (cond(F) ~ 1e12) the SVD keeps the crossing, the mode "
          "and a round-off residual; an eigenvector of F^H F does not",
          "[flutter][k_method]") {
  // the 3-DOF section in coordinates x = S x' with S = diag(1, 1e-3, 1e3): the same flutter
  // problem (M' = S M S, ..., Q' = S Q S), its flutter matrix F' = S F S ill-conditioned
  const auto m = test_k_method::flap_section();
  const ase::flutter::KMethodResult r = ase::flutter::k_method(m);
  REQUIRE(r.status == ase::Status::ok);
  const Eigen::Vector3d sd(1.0, 1e-3, 1e3);
  const Eigen::MatrixXd S = sd.asDiagonal();
  const Eigen::MatrixXd Ms = S * m.structure.Mhh * S, Ks = S * m.structure.Khh * S, Bs = S * m.structure.Bhh * S;
  const std::function<Eigen::MatrixXcd(double)> Qs = [&](double k) -> Eigen::MatrixXcd {
    const Eigen::MatrixXcd Q = m.exact(k).topLeftCorner(3, 3);
    return S.cast<cd>() * Q * S.cast<cd>();
  };
  const ase::flutter::KMethodResult rs = ase::flutter::k_method(Ms, Ks, Bs, Qs, m.density, m.semichord);
  INFO(rs.message);
  REQUIRE(rs.status == ase::Status::ok);
  CHECK_THAT(rs.speed, WithinRel(r.speed, 1e-9));
  CHECK_THAT(rs.k, WithinRel(r.k, 1e-9));
  CHECK(rs.residual < 1e-12);
  // the mode in the original coordinates: x = S x'
  Eigen::VectorXcd x = S.cast<cd>() * rs.mode;
  Eigen::Index imax = 0;
  x.cwiseAbs().maxCoeff(&imax);
  x /= x(imax);
  CHECK((x - r.mode).norm() < 1e-7);

  // the flutter matrix at the crossing
  const double om = rs.frequency;
  const Eigen::MatrixXcd F = (-om * om) * Ms.cast<cd>() + cd(0.0, om) * Bs.cast<cd>() + Ks.cast<cd>() +
                             rs.dynamic_pressure * Qs(rs.k);
  const Eigen::JacobiSVD<Eigen::MatrixXcd> full(F, Eigen::ComputeFullV);
  REQUIRE(full.singularValues()(0) / full.singularValues()(1) > 1e3);  // ill-conditioned beyond the null space
  // k_method's JacobiSVD without the QR preconditioner is the same computation on square F
  const Eigen::JacobiSVD<Eigen::MatrixXcd, Eigen::NoQRPreconditioner> nopre(F, Eigen::ComputeFullV);
  CHECK(nopre.singularValues() == full.singularValues());
  CHECK(nopre.matrixV() == full.matrixV());
  // residual ||F v|| / ||F|| of the null vector: the SVD's attains sigma_min (the reported
  // residual); the eigenvector of F^H F of its smallest eigenvalue can only do worse
  const Eigen::VectorXcd v_svd = nopre.matrixV().col(2);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> normal(F.adjoint() * F);
  const Eigen::VectorXcd v_eig = normal.eigenvectors().col(0);
  const double res_svd = (F * v_svd).norm() / F.norm(), res_eig = (F * v_eig).norm() / F.norm();
  INFO("residual: SVD " << res_svd << ", eigenvector of F^H F " << res_eig << ", reported " << rs.residual);
  CHECK(res_svd <= 1.01 * rs.residual + 1e-15);
  CHECK(res_svd <= res_eig + 1e-15);
}

TEST_CASE("k_method's null vector: the SVD is accurate where the eigenvectors of F^H F lose the "
          "square of the condition number", "[flutter][k_method]") {
  // F = U diag(1, 1e-6, 0) V^H with random unitary U, V: singular, and ill-conditioned on
  // the complement of its null vector V e_2
  std::srand(7);  // Eigen's Random draws from std::rand: the same U, V whatever ran before
  const Eigen::MatrixXcd X = Eigen::MatrixXcd::Random(3, 3), Y = Eigen::MatrixXcd::Random(3, 3);
  const Eigen::MatrixXcd U = Eigen::HouseholderQR<Eigen::MatrixXcd>(X).householderQ();
  const Eigen::MatrixXcd V = Eigen::HouseholderQR<Eigen::MatrixXcd>(Y).householderQ();
  const Eigen::MatrixXcd F = U * Eigen::Vector3cd(1.0, 1e-6, 0.0).asDiagonal() * V.adjoint();
  const Eigen::JacobiSVD<Eigen::MatrixXcd, Eigen::NoQRPreconditioner> svd(F, Eigen::ComputeFullV);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> normal(F.adjoint() * F);
  const double res_svd = (F * svd.matrixV().col(2)).norm() / F.norm();
  const double res_eig = (F * normal.eigenvectors().col(0)).norm() / F.norm();
  const double err_svd = std::sqrt(std::max(0.0, 1.0 - std::norm(V.col(2).dot(svd.matrixV().col(2)))));
  const double err_eig = std::sqrt(std::max(0.0, 1.0 - std::norm(V.col(2).dot(normal.eigenvectors().col(0)))));
  INFO("residual: SVD " << res_svd << ", F^H F " << res_eig << "; angle to the null vector: SVD " << err_svd
                        << ", F^H F " << err_eig);
  CHECK(res_svd < 1e-15);
  // the angle as sqrt(1 - |v^H w|^2) cannot resolve less than sqrt(eps): the SVD's is at that
  // floor, the normal equations' about eps / sigma_1^2 = 1e-4
  CHECK(err_svd < 1e-7);
  CHECK(err_eig > 100 * err_svd);
  CHECK(res_eig > 1e-13);  // that angle times sigma_1
  CHECK(res_eig > 100 * res_svd);
}
