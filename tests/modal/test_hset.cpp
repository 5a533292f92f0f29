// Tests of ase/modal/hset.hpp: h-set matrices (2.24)-(2.29), (2.35)-(2.36),
// prescribed forces (2.27), prescribed section loads (2.32), and the fixed-ψ sensitivities (2.30), (2.31), (2.37)
// three ways (analytic, dual numbers, central differences).
#include <ase/modal/hset.hpp>
#include <ase/testing/derivatives.hpp>

#include <Eigen/Dense>

#include "random_model.hpp"
#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;

namespace {

template <int NI, int NC>
void check_hset(unsigned seed, Eigen::Index ni, Eigen::Index nd, Eigen::Index nc, Eigen::Index nl) {
  INFO("seed " << seed << " n_i " << ni << " n_dv " << nd << " n_c " << nc << " n_L " << nl);
  const auto m = ase_test::random_model<NI, NC>(seed, ni, nd, nc, nl);
  const Eigen::VectorXd v = ase_test::random_design(seed, m.vb);
  const auto md = ase::modal::modified_modes(m, v);
  REQUIRE(md.status == ase::Status::ok);
  const auto g = ase::modal::generalized_matrices(m, v, md);
  const Eigen::MatrixXd P = md.psi;
  // (2.24), (2.25): the second forms hold because ψ solves (2.17)-(2.19)
  const Eigen::MatrixXd Kh = Eigen::MatrixXd(md.omega2.asDiagonal()) + P.transpose() * m.K2 * P;
  const Eigen::MatrixXd Mh = Eigen::MatrixXd::Identity(ni, ni) + P.transpose() * m.M2 * P;
  CHECK((Eigen::MatrixXd(g.Khh) - Kh).norm() < 1e-11 * Kh.norm());
  CHECK((Eigen::MatrixXd(g.Mhh) - Mh).norm() < 1e-12 * Mh.norm());
  // (2.26) with the damping table looked up at ω_h = sqrt(Ω̃)
  Eigen::MatrixXd Bh = P.transpose() * m.B2 * P;
  for (Eigen::Index j = 0; j < ni; ++j) {
    const double w = std::sqrt(md.omega2(j));
    Bh(j, j) += m.damping.table.g_at(w) * w + m.damping.g / m.damping.omega3 * md.omega2(j);
  }
  CHECK((Eigen::MatrixXd(g.Bhh) - Bh).norm() < 1e-13 * Bh.norm());
  // (2.29), (2.36), (2.35)
  CHECK((Eigen::MatrixXd(g.Mhc) - P.transpose() * (Eigen::MatrixXd(m.Mic(v)) + m.M2ic)).norm() < 1e-13);
  CHECK((Eigen::MatrixXd(g.MLh) - Eigen::MatrixXd(m.MLi(v)) * P).norm() < 1e-13);
  CHECK(g.nl() == nl);
  CHECK(g.nc() == nc);

  // Sensitivities with ψ fixed at the current design (Sec. 2.4.2)
  const auto sens = ase::modal::hset_sensitivities(m, md.psi);
  auto fixed = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const auto ms = m.template cast<S>();
    ase::modal::Modes<S, NI> mf;
    mf.psi = md.psi.template cast<double>().unaryExpr([](double y) { return S(y); });
    mf.omega2 = md.omega2.unaryExpr([](double y) { return S(y); });
    mf.simple = md.simple;
    return ase::modal::generalized_matrices(ms, x, mf);
  };
  std::vector<Eigen::MatrixXd> dK, dMM, dL;
  for (Eigen::Index i = 0; i < nd; ++i) {
    dK.push_back(sens.dKhh[size_t(i)]);
    Eigen::MatrixXd a(ni, ni + nc);
    a << Eigen::MatrixXd(sens.dMhh[size_t(i)]), Eigen::MatrixXd(sens.dMhc[size_t(i)]);
    dMM.push_back(a);
    Eigen::MatrixXd b(nl, ni + nc);
    b << Eigen::MatrixXd(sens.dMLh[size_t(i)]), Eigen::MatrixXd(sens.dMLc[size_t(i)]);
    dL.push_back(b);
  }
  auto fK = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    return Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(fixed(x).Khh);
  };
  auto fM = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const auto gg = fixed(x);
    Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> out(ni, ni + nc);
    out << Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(gg.Mhh), Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(gg.Mhc);
    return out;
  };
  auto fL = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const auto gg = fixed(x);
    Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> out(nl, ni + nc);
    out << Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(gg.MLh), Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(gg.MLc);
    return out;
  };
  const auto c1 = ase::testing::check_derivatives(fK, v, dK);
  INFO("(2.30) " << c1.report);
  CHECK(c1.ok());
  const auto c2 = ase::testing::check_derivatives(fM, v, dMM);
  INFO("(2.31) " << c2.report);
  CHECK(c2.ok());
  if (nl > 0) {
    const auto c3 = ase::testing::check_derivatives(fL, v, dL);
    INFO("(2.37) " << c3.report);
    CHECK(c3.ok());
  }
  // Total derivative of K_hh when ψ follows the design and K² = 0: K_hh = Ω̃, so
  // d K_hh / dv is diag((2.20)) — dual (Newton step through ψ) vs differences vs (2.20).
  auto m0 = m;
  m0.K2.setZero();
  const auto es = ase::modal::eigenvalue_sensitivities(m0, ase::modal::modified_modes(m0, v));
  std::vector<Eigen::MatrixXd> dKt;
  for (Eigen::Index i = 0; i < nd; ++i) dKt.push_back(Eigen::MatrixXd(es.d_omega2.col(i).asDiagonal()));
  auto fKt = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const auto ms = m0.template cast<S>();
    return Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(ase::modal::generalized_matrices(ms, x).Khh);
  };
  ase::testing::DerivativeCheckOptions o;
  o.rel_tol_dual = 1e-7;  // off-diagonal entries are round-off-level values of ψᵀKψ
  const auto c4 = ase::testing::check_derivatives(fKt, v, dKt, o);
  INFO("total dKhh " << c4.report);
  CHECK(c4.ok());
}

}  // namespace

TEST_CASE("hset: matrices and fixed-ψ sensitivities on random models", "[modal]") {
  unsigned seed = 101;
  for (Eigen::Index ni : {1, 4, 20})
    for (Eigen::Index nd : {1, 5}) check_hset<Eigen::Dynamic, Eigen::Dynamic>(seed++, ni, nd, 2, 3);
  check_hset<Eigen::Dynamic, Eigen::Dynamic>(seed++, 6, 3, 0, 0);  // no controls, no load rows
}

TEST_CASE("hset: fixed-size 3 modes, 1 control surface", "[modal]") {
  check_hset<3, 1>(7, 3, 3, 1, 2);
}

TEST_CASE("hset: one-call overload returns the modes' status", "[modal]") {
  const auto m = ase_test::random_model(2, 4, 2);
  ase::Status st = ase::Status::error_increased;
  const auto g = ase::modal::generalized_matrices(m, m.vb, &st);
  CHECK(st == ase::Status::ok);
  CHECK(g.psi.rows() == 4);
  // at the baseline design ψ = ψ_b: M_hh = I + ψ_bᵀ M² ψ_b
  const Eigen::MatrixXd Pb = ase::modal::baseline_psi(m.Mb);
  CHECK((g.Mhh - (Eigen::MatrixXd::Identity(4, 4) + Pb * m.M2 * Pb)).norm() < 1e-12);
}

TEST_CASE("hset: prescribed forces (2.27) and load-mass matrices (2.34)-(2.36) from g-set data", "[modal]") {
  std::mt19937 rng(3);
  const Eigen::Index ng = 8, ni = 4;
  ase::modal::GsetData gs;
  const Eigen::MatrixXd A = ase_test::random_matrix(rng, ng, ng, 1.0);
  gs.DKV0 = A * A.transpose() + Eigen::MatrixXd::Identity(ng, ng);
  gs.DMV0 = Eigen::MatrixXd::Identity(ng, ng);
  gs.DKV = {ase_test::random_symmetric(rng, ng, 0.1)};
  gs.DMV = {0.1 * Eigen::MatrixXd::Identity(ng, ng) + ase_test::random_symmetric(rng, ng, 0.01)};
  gs.vb = Eigen::VectorXd::Constant(1, 1.0);
  const Eigen::MatrixXd Kgg = gs.DKV0 + gs.DKV[0], Mgg = gs.DMV0 + gs.DMV[0];
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Kgg, Mgg);
  gs.phi_gi = es.eigenvectors().leftCols(ni);
  gs.phi_gc = ase_test::random_matrix(rng, ng, 1, 1.0);
  gs.phi_gL = ase_test::random_matrix(rng, ng, 2, 1.0);
  const Eigen::MatrixXd B = ase_test::random_matrix(rng, ng, ng, 0.1);
  gs.M2gg = B * B.transpose();
  const auto m = ase::modal::from_gset(gs);
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(1, 1.25);
  const auto g = ase::modal::generalized_matrices(m, v);
  const Eigen::MatrixXd Mv = gs.DMV0 + v(0) * gs.DMV[0];
  const Eigen::MatrixXd phi_h = gs.phi_gi * g.psi;  // (2.22)
  // M_Lh = φ_gLᵀ (M_gg + M²_gg) φ_gh and M_Lc = φ_gLᵀ (M_gg + M²_gg) φ_gc at the design
  CHECK((g.MLh - gs.phi_gL.transpose() * (Mv + gs.M2gg) * phi_h).norm() < 1e-12);
  CHECK((g.MLc - gs.phi_gL.transpose() * (Mv + gs.M2gg) * gs.phi_gc).norm() < 1e-12);
  CHECK((g.Mhc - phi_h.transpose() * (Mv + gs.M2gg) * gs.phi_gc).norm() < 1e-12);
  CHECK((g.Mhh - phi_h.transpose() * (Mv + gs.M2gg) * phi_h).norm() < 1e-12);
  // (2.27)
  const Eigen::MatrixXd F = ase_test::random_matrix(rng, ng, 3, 1.0);
  const Eigen::MatrixXd Ph = ase::modal::prescribed_forces(g.psi, gs.phi_gi, F);
  CHECK((Ph - phi_h.transpose() * F).norm() < 1e-13);
  const Eigen::MatrixXd fi = gs.phi_gi.transpose() * F;
  CHECK((ase::modal::prescribed_forces(g.psi, fi) - Ph).norm() < 1e-14);
  REQUIRE_THROWS_WITH(ase::modal::prescribed_forces(g.psi, gs.phi_gi, F.topRows(3)), ASE_CONTAINS("argument 'F'"));
  REQUIRE_THROWS_WITH(ase::modal::prescribed_forces(g.psi, fi.topRows(2)), ASE_CONTAINS("argument 'f_i'"));
}

TEST_CASE("hset: prescribed forces (2.27) and section loads (2.32) against explicit sums", "[modal]") {
  // hand-computed: 3 g-set points, 2 modes, 1 load row, 2 load cases
  Eigen::MatrixXd phi_gi(3, 2), phi_gL(3, 1), psi(2, 2), F(3, 2);
  phi_gi << 1.0, 0.0,
            0.5, 1.0,
            0.0, 2.0;
  phi_gL << 1.0, -1.0, 0.5;
  psi << 2.0, 1.0,
         0.0, 1.0;
  F << 1.0, 0.0,
       2.0, 1.0,
       4.0, -2.0;
  // φ_giᵀ F = [2 0.5; 10 -3]; ψᵀ of it = [4 1; 12 -2.5]; φ_gLᵀ F = [1 -2]
  Eigen::MatrixXd Ph(2, 2), PL(1, 2);
  Ph << 4.0, 1.0,
        12.0, -2.5;
  PL << 1.0, -2.0;
  CHECK(ase::modal::prescribed_forces(psi, phi_gi, F) == Ph);
  CHECK(ase::modal::prescribed_section_loads(phi_gL, F) == PL);

  // random sizes: P_L(l, t) = Σ_g φ_gL(g, l) F(g, t), P_h(h, t) = Σ_i ψ(i, h) Σ_g φ_gi(g, i) F(g, t)
  std::mt19937 rng(7);
  const Eigen::Index ng = 9, ni = 4, nl = 3, nt = 5;
  const Eigen::MatrixXd Gi = ase_test::random_matrix(rng, ng, ni, 1.0), GL = ase_test::random_matrix(rng, ng, nl, 1.0);
  const Eigen::MatrixXd S = ase_test::random_matrix(rng, ni, ni, 1.0), Fg = ase_test::random_matrix(rng, ng, nt, 1.0);
  Eigen::MatrixXd loads = Eigen::MatrixXd::Zero(nl, nt), forces = Eigen::MatrixXd::Zero(ni, nt);
  for (Eigen::Index t = 0; t < nt; ++t) {
    for (Eigen::Index l = 0; l < nl; ++l)
      for (Eigen::Index g = 0; g < ng; ++g) loads(l, t) += GL(g, l) * Fg(g, t);
    for (Eigen::Index h = 0; h < ni; ++h)
      for (Eigen::Index i = 0; i < ni; ++i) {
        double fi = 0.0;
        for (Eigen::Index g = 0; g < ng; ++g) fi += Gi(g, i) * Fg(g, t);
        forces(h, t) += S(i, h) * fi;
      }
  }
  CHECK((ase::modal::prescribed_section_loads(GL, Fg) - loads).norm() < 1e-13 * loads.norm());
  CHECK((ase::modal::prescribed_forces(S, Gi, Fg) - forces).norm() < 1e-13 * forces.norm());
  REQUIRE_THROWS_WITH(ase::modal::prescribed_section_loads(GL, Fg.topRows(ng - 1)),
                      ASE_CONTAINS("ase::modal::prescribed_section_loads: argument 'F'"));
}

TEST_CASE("hset: invalid ψ is rejected", "[modal]") {
  const auto m = ase_test::random_model(4, 3, 2);
  ase::modal::Modes<double> md = ase::modal::modified_modes(m, m.vb);
  md.psi = Eigen::MatrixXd::Identity(2, 2);
  REQUIRE_THROWS_WITH(ase::modal::generalized_matrices(m, m.vb, md), ASE_CONTAINS("argument 'modes.psi'"));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(3, 3);
  bad(1, 1) = std::nan("");
  REQUIRE_THROWS_WITH(ase::modal::hset_sensitivities(m, bad), ASE_CONTAINS("argument 'psi'"));
}
