// Tests of ase/models/strip_wing.hpp: structure against exact beam frequencies,
// steady strip aerodynamics, normal-mode transformation, partitions, flutter of
// the Goland wing against the published value, invalid input.
#include <ase/flutter/k_method.hpp>
#include <ase/modal/modes.hpp>
#include <ase/models/strip_wing.hpp>

#include <Eigen/Dense>

#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
using ase::models::StripWingParams;
using cd = std::complex<double>;

TEST_CASE("strip_wing: uncoupled uniform wing reproduces exact cantilever frequencies", "[models]") {
  StripWingParams p;
  p.x_alpha = 0.0;  // bending and torsion decouple
  p.n_bending = 8;
  p.n_torsion = 2;
  p.n_strips = 4;
  const auto m = ase::models::strip_wing(p, Eigen::VectorXd::Constant(1, 0.1));
  const Eigen::VectorXd w = m.structure.omega2.cwiseSqrt();
  const double L = p.semispan, mm = p.mass_per_span, Ia = mm * p.r_alpha2 * p.root_semichord * p.root_semichord;
  // Euler-Bernoulli cantilever: ω1 = 1.875104² sqrt(EI/(m L⁴)); torsion ω1 = (π/2) sqrt(GJ/(I_α L²)) (exact shape)
  const double wb1 = 1.875104068711961 * 1.875104068711961 * std::sqrt(p.EI / (mm * std::pow(L, 4)));
  const double wt1 = 0.5 * 3.14159265358979323846 * std::sqrt(p.GJ / (Ia * L * L));
  CHECK_THAT(w(0), WithinRel(wb1, 2e-4));  // Rayleigh-Ritz converges from above
  CHECK(w(0) >= wb1);
  CHECK_THAT(w(1), WithinRel(wt1, 1e-10));
  CHECK((m.structure.Mhh - Eigen::MatrixXd::Identity(10, 10)).norm() < 1e-12);
  CHECK(m.structure.Khh.isDiagonal(1e-9 * m.structure.Khh.norm()));
}

TEST_CASE("strip_wing: steady strip lift in assumed coordinates", "[models]") {
  StripWingParams p;
  p.normal_modes = false;
  p.taper = 0.5;
  p.n_bending = 1;
  p.n_torsion = 2;
  p.n_strips = 30;
  p.loads = true;
  const auto m = ase::models::strip_wing(p, Eigen::VectorXd::Constant(1, 0.0));
  const Eigen::MatrixXcd& Q = m.table.Q[0];
  // steady lift per span 2πρV² b α = q 4π b α: root-shear row = -Σ Δy 4π b(y) A_j(y)
  const double L = p.semispan, dy = L / p.n_strips, pi = 3.14159265358979323846;
  for (int j = 0; j < 2; ++j) {
    double ref = 0, refm = 0;
    for (int s = 0; s < p.n_strips; ++s) {
      const double y = (s + 0.5) * dy, b = p.root_semichord * (1 - 0.5 * y / L);
      const double A = std::sin((2 * j + 1) * pi / 2 * y / L);
      ref -= dy * 4 * pi * b * A;
      refm -= dy * y * 4 * pi * b * A;
    }
    CHECK_THAT(Q(3, 1 + j).real(), WithinRel(ref, 1e-13));
    CHECK_THAT(Q(4, 1 + j).real(), WithinRel(refm, 1e-13));
  }
  // no steady aerodynamic stiffness from pure plunge
  CHECK(std::abs(Q(0, 0)) < 1e-12);
  // inertial root shear of the bending coordinate: -∫ m h dy with m ∝ b², h = b_r (1 - cos(πy/2L))
  double ref = 0;
  for (int s = 0; s < 4000; ++s) {
    const double y = (s + 0.5) * L / 4000, r = 1 - 0.5 * y / L;
    ref -= (L / 4000) * p.mass_per_span * r * r * p.root_semichord * (1 - std::cos(pi / 2 * y / L));
  }
  CHECK_THAT(m.structure.MLh(0, 0), WithinRel(ref, 1e-6));
}

TEST_CASE("strip_wing: normal modes are the assumed-mode model transformed by ψ (2.42)", "[models]") {
  StripWingParams p;
  p.control = true;
  p.gust = true;
  p.loads = true;
  p.x_beta = 0.01;
  p.r_beta2 = 0.005;
  p.taper = 0.6;
  const Eigen::VectorXd k = (Eigen::VectorXd(3) << 0.0, 0.4, 1.2).finished();
  const auto mn = ase::models::strip_wing(p, k);
  StripWingParams pa = p;
  pa.normal_modes = false;
  const auto ma = ase::models::strip_wing(pa, k);
  const Eigen::Index n = 8;
  CHECK(mn.table.nh == n); CHECK(mn.table.nc == 1); CHECK(mn.table.ng == 1); CHECK(mn.table.nl == 3);
  CHECK(mn.table.column_names.size() == 10);
  CHECK(mn.table.row_names.size() == 11);
  const auto md = ase::modal::modified_modes(ma.structure.Khh, ma.structure.Mhh);
  const Eigen::MatrixXd P = md.psi;
  for (Eigen::Index l = 0; l < k.size(); ++l) {
    const Eigen::MatrixXcd& Qa = ma.table.Q[size_t(l)];
    const Eigen::MatrixXcd& Qn = mn.table.Q[size_t(l)];
    CHECK((Qn.topLeftCorner(n, n) - P.transpose() * Qa.topLeftCorner(n, n) * P).norm() < 1e-10 * Qa.norm());
    CHECK((Qn.topRightCorner(n, 2) - P.transpose() * Qa.topRightCorner(n, 2)).norm() < 1e-10 * Qa.norm());
    CHECK((Qn.bottomLeftCorner(3, n) - Qa.bottomLeftCorner(3, n) * P).norm() < 1e-10 * Qa.norm());
    CHECK((mn.exact(k(l)) - Qn).norm() < 1e-12 * Qn.norm());
  }
  CHECK((mn.structure.Mhc - P.transpose() * ma.structure.Mhc).norm() < 1e-10);
  CHECK((mn.structure.MLh - ma.structure.MLh * P).norm() < 1e-9 * ma.structure.MLh.norm());
  CHECK(mn.structure.Mhc.norm() > 0.0);
  // the lag content differs per strip: Q varies smoothly and is finite at high k
  CHECK(mn.exact(5.0).allFinite());
}

TEST_CASE("strip_wing: Goland wing flutter against the published value", "[models][flutter]") {
  // Goland wing (Goland, J. Appl. Mech. 12(4), 1945), strip theory with Theodorsen
  // aerodynamics, ρ = 1.02 kg/m³: flutter at 137.16 m/s, 70.7 rad/s (the "exact"
  // values quoted by Patil, Hodges & Cesnik, J. Aircraft 38(1), 2001, Table 2).
  // This model (assumed 1 - cos / sin shapes, I_α = 8.64 kg m taken about the EA)
  // gives 146.7 m/s and 69.7 rad/s: +7 % in speed, -1.4 % in frequency. Published
  // Goland-wing inputs differ between sources (reference point of I_α, density), so
  // this is a sanity bound, not a validation; the model's own value is pinned by
  // convergence in strips and shapes below, and its parts are validated separately
  // (typical-section Q against a vortex model, exact beam frequencies above).
  StripWingParams p;  // defaults are the Goland wing
  ase::flutter::KMethodOptions o;
  o.k_min = 0.05;
  o.k_max = 2.0;
  o.n_k = 150;
  const auto m = ase::models::strip_wing(p, Eigen::VectorXd::Constant(1, 0.0));
  const Eigen::VectorXd w = m.structure.omega2.cwiseSqrt();
  // published natural frequencies (same source): 49.6, 97.0, 248.9 rad/s
  CHECK_THAT(w(0), WithinRel(49.6, 0.04));
  CHECK_THAT(w(1), WithinRel(97.0, 0.04));
  const auto r = ase::flutter::k_method(m, o);
  INFO(r.message);
  REQUIRE(r.status == ase::Status::ok);
  CHECK(r.residual < 1e-10);
  CHECK_THAT(r.speed, WithinRel(137.16, 0.08));
  CHECK_THAT(r.speed, WithinRel(146.69118, 1e-5));  // this model's value (regression)
  CHECK_THAT(r.frequency, WithinRel(70.7, 0.03));
  // convergence: more strips and shapes change the flutter speed little
  StripWingParams p2 = p;
  p2.n_strips = 120;
  p2.n_bending = 6;
  p2.n_torsion = 6;
  const auto r2 = ase::flutter::k_method(ase::models::strip_wing(p2, Eigen::VectorXd::Constant(1, 0.0)), o);
  REQUIRE(r2.status == ase::Status::ok);
  CHECK_THAT(r2.speed, WithinRel(r.speed, 2e-3));
}

TEST_CASE("strip_wing: invalid parameters name themselves", "[models]") {
  const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(3, 0.0, 1.0);
  auto expect = [&](StripWingParams p, const char* arg) {
    INFO(arg);
    REQUIRE_THROWS_WITH(ase::models::strip_wing(p, k), ASE_CONTAINS(arg));
  };
  StripWingParams p;
  { auto q = p; q.semispan = -1; expect(q, "argument 'semispan'"); }
  { auto q = p; q.taper = 0; expect(q, "argument 'taper'"); }
  { auto q = p; q.n_bending = 0; q.n_torsion = 0; expect(q, "n_bending"); }
  { auto q = p; q.n_strips = 0; expect(q, "argument 'n_strips'"); }
  { auto q = p; q.control = true; q.flap_start = 1.2; expect(q, "argument 'flap_start'"); }
  { auto q = p; q.EI = std::nan(""); expect(q, "argument 'EI'"); }
  { auto q = p; q.r_alpha2 = 0.01; expect(q, "r_alpha2"); }
  REQUIRE_THROWS_WITH(ase::models::strip_wing(p, Eigen::VectorXd(0)), ASE_CONTAINS("argument 'k'"));
  const Eigen::VectorXd bad = (Eigen::VectorXd(2) << 0.5, 0.1).finished();
  REQUIRE_THROWS_WITH(ase::models::strip_wing(p, bad), ASE_CONTAINS("argument 'k'"));
}


TEST_CASE("strip_wing: free root adds rigid-body modes, uncoupled modes carry round-off", "[models]") {
  StripWingParams p = ase::models::free_free_strip_wing_params();
  p.normal_modes = false;
  const Eigen::VectorXd k = Eigen::Vector3d(0.001, 0.1, 10.0);
  const auto ma = ase::models::strip_wing(p, k);
  REQUIRE(ma.table.nh == 10);
  CHECK(ma.table.column_names[6] == "rigid_plunge");
  CHECK(ma.table.column_names[9] == "uncoupled2");
  // assumed coordinates: rigid shapes have no stiffness; uncoupled rows/columns are exactly 0
  CHECK(ma.structure.Khh.row(6).isZero(0.0));
  CHECK(ma.structure.Khh.row(7).isZero(0.0));
  for (const auto& q : ma.table.Q) {
    CHECK(q.row(8).isZero(0.0));
    CHECK(q.col(9).isZero(0.0));
  }
  // rigid-body mass: wing mass + fuselage (plunge), static moment about the EA
  const double mw = p.mass_per_span * p.semispan, br = p.root_semichord;
  CHECK_THAT(ma.structure.Mhh(6, 6), WithinRel((mw + p.fuselage_mass) * br * br, 1e-12));
  CHECK_THAT(ma.structure.Mhh(6, 7), WithinRel(br * (mw * p.x_alpha * br + p.fuselage_mass * p.fuselage_x * br), 1e-12));
  // rigid plunge has no steady aerodynamic force (Q(0) column 0); rigid pitch lifts 2π per
  // radian: on h = b_r ξ_p the generalized force is 2π (2 b_r) L q b_r = 4π b_r² L q (taper 1)
  const Eigen::MatrixXcd q0 = ase::models::strip_wing(p, Eigen::VectorXd::Constant(1, 0.0)).table.Q[0];
  CHECK(std::abs(q0(6, 6)) < 1e-12);
  CHECK_THAT(q0(6, 7).real(), WithinRel(4.0 * 3.14159265358979323846 * br * br * p.semispan, 1e-12));

  // normal modes: two zero frequencies (exactly 0), the uncoupled ones at their own values,
  // and the uncoupled rows/columns of Q at round-off of the table's scale
  const auto mn = ase::models::strip_wing(ase::models::free_free_strip_wing_params(), k);
  const Eigen::VectorXd w2 = mn.structure.omega2;
  CHECK(w2(0) == 0.0);
  CHECK(w2(1) == 0.0);
  CHECK(w2(2) > 1.0);
  int uncoupled = 0;
  for (Eigen::Index j = 0; j < 10; ++j) {
    double mx = 0;
    for (const auto& q : mn.table.Q) mx = std::max(mx, q.col(j).cwiseAbs().maxCoeff());
    const double scale = mn.table.Q[1].cwiseAbs().maxCoeff();
    if (mx < 1e-12 * scale) {
      ++uncoupled;
      // its frequency is one of the uncoupled ones
      const double w = std::sqrt(w2(j));
      CHECK((std::abs(w - p.uncoupled_omega) < 1e-8 * w || std::abs(w - 2 * p.uncoupled_omega) < 1e-8 * w));
    }
  }
  CHECK(uncoupled == 2);
  CHECK(mn.exact(0.1).isApprox(mn.table.Q[1], 1e-12));
}
