// Tests of ase/modal/modes.hpp: modified modes (2.17)-(2.19), baseline ψ (2.21),
// eigenvalue sensitivities (2.20) three ways, eigenvector derivatives, rigid-body
// and repeated eigenvalues, invalid input.
#include <ase/modal/modes.hpp>
#include <ase/testing/derivatives.hpp>

#include <Eigen/Dense>

#include "random_model.hpp"
#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;

namespace {

// Classical modal-expansion derivative of a mass-normalized eigenvector
// (an independent formula; ψ' = Σ_{l≠j} ψ_l ψ_lᵀ(K' - Ω_j M')ψ_j/(Ω_j - Ω_l) - ½(ψ_jᵀM'ψ_j)ψ_j).
template <int NI, int NC>
std::vector<Eigen::MatrixXd> psi_derivative(const ase::modal::DesignModel<double, NI, NC>& m,
                                            const ase::modal::Modes<double, NI>& md) {
  std::vector<Eigen::MatrixXd> out;
  const Eigen::MatrixXd P = md.psi;
  for (Eigen::Index i = 0; i < m.ndv(); ++i) {
    const Eigen::MatrixXd Kp = m.DGKV[size_t(i)], Mp = m.DGMV[size_t(i)];
    Eigen::MatrixXd dP = Eigen::MatrixXd::Zero(P.rows(), P.cols());
    for (Eigen::Index j = 0; j < P.cols(); ++j) {
      const Eigen::VectorXd r = (Kp - md.omega2(j) * Mp) * P.col(j);
      for (Eigen::Index l = 0; l < P.cols(); ++l)
        if (l != j) dP.col(j) += P.col(l) * (P.col(l).dot(r) / (md.omega2(j) - md.omega2(l)));
      dP.col(j) -= 0.5 * P.col(j).dot(Mp * P.col(j)) * P.col(j);
    }
    out.push_back(dP);
  }
  return out;
}

template <int NI, int NC>
void check_model(unsigned seed, Eigen::Index ni, Eigen::Index nd, Eigen::Index rigid = 0) {
  INFO("seed " << seed << " n_i " << ni << " n_dv " << nd << " rigid " << rigid);
  const Eigen::Index nc = NC == Eigen::Dynamic ? 2 : NC;
  const auto m = ase_test::random_model<NI, NC>(seed, ni, nd, nc, 3, rigid);
  const Eigen::VectorXd v = ase_test::random_design(seed, m.vb);
  const auto md = ase::modal::modified_modes(m, v);
  REQUIRE(md.status == ase::Status::ok);
  const Eigen::MatrixXd K = m.Kii(v), M = m.Mii(v);
  // (2.18), (2.19)
  CHECK((md.psi.transpose() * M * md.psi - Eigen::MatrixXd::Identity(ni, ni)).norm() < 1e-12 * ni);
  const Eigen::MatrixXd Om = md.psi.transpose() * K * md.psi;
  CHECK((Om - Eigen::MatrixXd(md.omega2.asDiagonal())).norm() < 1e-11 * md.omega2.cwiseAbs().maxCoeff());
  for (Eigen::Index j = 0; j + 1 < ni; ++j) CHECK(md.omega2(j) < md.omega2(j + 1));
  for (Eigen::Index j = 0; j < rigid; ++j) CHECK(std::abs(md.omega2(j)) < 1e-12 * md.omega2.maxCoeff());

  // (2.20): analytic vs dual (Newton step) vs central differences
  const auto sens = ase::modal::eigenvalue_sensitivities(m, md);
  REQUIRE(sens.status == ase::Status::ok);
  auto f_omega = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const auto ms = m.template cast<S>();
    const auto r = ase::modal::modified_modes(ms, x);
    return Eigen::Matrix<S, Eigen::Dynamic, 1>(r.omega2);
  };
  const Eigen::MatrixXd J = sens.d_omega2;
  const auto chk = ase::testing::check_derivatives(f_omega, v, J);
  INFO(chk.report);
  CHECK(chk.ok());
  // eigenvectors: classical formula vs dual vs central differences
  auto f_psi = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const auto ms = m.template cast<S>();
    return Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(ase::modal::modified_modes(ms, x).psi);
  };
  ase::testing::DerivativeCheckOptions o;
  o.rel_tol_fd = 1e-5;
  const auto chk2 = ase::testing::check_derivatives(f_psi, v, psi_derivative(m, md), o);
  INFO(chk2.report);
  CHECK(chk2.ok());
}

}  // namespace

TEST_CASE("modes: (2.17)-(2.20) on random SPD models, three-way derivative checks", "[modal]") {
  unsigned seed = 11;
  for (Eigen::Index ni : {1, 2, 7, 20})
    for (Eigen::Index nd : {1, 3, 5}) check_model<Eigen::Dynamic, Eigen::Dynamic>(seed++, ni, nd);
}

TEST_CASE("modes: fixed-size 3-mode instantiation", "[modal]") {
  check_model<3, 1>(5, 3, 2);
  check_model<3, Eigen::Dynamic>(6, 3, 4);
}

TEST_CASE("modes: a rigid-body mode (zero eigenvalue) works, derivatives included", "[modal]") {
  check_model<Eigen::Dynamic, Eigen::Dynamic>(21, 5, 3, 1);
}

TEST_CASE("modes: baseline ψ_b = M_b^{-1/2} (2.21) and agreement with the eigen solution", "[modal]") {
  const auto m = ase_test::random_model(3, 6, 2);
  const Eigen::MatrixXd Pb = ase::modal::baseline_psi(m.Mb);
  CHECK(Pb.isDiagonal(0.0));
  for (Eigen::Index j = 0; j < 6; ++j) CHECK_THAT(Pb(j, j), WithinRel(1.0 / std::sqrt(m.Mb(j, j)), 1e-15));
  const auto md = ase::modal::modified_modes(m, m.vb);  // at the baseline design
  CHECK((md.psi - Pb).norm() < 1e-12);
  CHECK((md.omega2 - m.Kb.diagonal().cwiseQuotient(m.Mb.diagonal())).norm() < 1e-12 * md.omega2.maxCoeff());
  // general SPD M_b: symmetric inverse square root
  Eigen::MatrixXd Mf = m.Mb;
  Mf(0, 1) = Mf(1, 0) = 0.1;
  const Eigen::MatrixXd Pf = ase::modal::baseline_psi(Mf);
  CHECK((Pf * Mf * Pf - Eigen::MatrixXd::Identity(6, 6)).norm() < 1e-13);
  CHECK((Pf - Pf.transpose()).norm() < 1e-14);
}

TEST_CASE("modes: full-basis modal model reproduces the finite-element modes of the modified structure (2.16)",
          "[modal]") {
  // With n_i = n_g the modal assumption is exact: φ_gi ψ must be the FE modes at v.
  std::mt19937 rng(7);
  const Eigen::Index ng = 6;
  ase::modal::GsetData g;
  Eigen::MatrixXd A = ase_test::random_matrix(rng, ng, ng, 1.0);
  g.DKV0 = A * A.transpose() + ng * Eigen::MatrixXd::Identity(ng, ng);
  g.DMV0 = Eigen::MatrixXd::Identity(ng, ng);
  for (int i = 0; i < 2; ++i) {
    Eigen::MatrixXd B = ase_test::random_matrix(rng, ng, ng, 0.5);
    g.DKV.push_back(B * B.transpose());
    g.DMV.push_back(0.1 * Eigen::MatrixXd(Eigen::VectorXd::LinSpaced(ng, 0.5, 1.5).asDiagonal()));
  }
  g.vb = Eigen::Vector2d(1.0, 1.0);
  Eigen::MatrixXd Kgg = g.DKV0 + g.DKV[0] + g.DKV[1], Mgg = g.DMV0 + g.DMV[0] + g.DMV[1];
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Kgg, Mgg);
  g.phi_gi = es.eigenvectors() * 2.0;  // arbitrary normalization: M_b = 4 I
  g.phi_gc = Eigen::MatrixXd::Zero(ng, 0);
  g.phi_gL = Eigen::MatrixXd::Zero(ng, 0);
  const auto m = ase::modal::from_gset(g);
  const Eigen::Vector2d v(1.3, 0.8);
  const auto md = ase::modal::modified_modes(m, v);
  Kgg = g.DKV0 + v(0) * g.DKV[0] + v(1) * g.DKV[1];
  Mgg = g.DMV0 + v(0) * g.DMV[0] + v(1) * g.DMV[1];
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ev(Kgg, Mgg);
  CHECK((md.omega2 - ev.eigenvalues()).norm() < 1e-11 * ev.eigenvalues().maxCoeff());
  const Eigen::MatrixXd phi_h = g.phi_gi * md.psi;  // (2.22)
  for (Eigen::Index j = 0; j < ng; ++j) {
    const double s = phi_h.col(j).dot(ev.eigenvectors().col(j)) > 0 ? 1.0 : -1.0;
    CHECK((phi_h.col(j) - s * ev.eigenvectors().col(j)).norm() < 1e-9);
  }
}

TEST_CASE("modes: repeated eigenvalues give Status::not_simple, not a wrong derivative", "[modal]") {
  auto m = ase::modal::DesignModel<double>::zeros(3, 0, 0, 1);
  m.Kb.diagonal() << 1.0, 2.0, 2.0;
  m.DGKV[0] = Eigen::Matrix3d::Random();
  m.DGKV[0] = (m.DGKV[0] + m.DGKV[0].transpose()).eval();
  m.vb << 1.0;
  const auto md = ase::modal::modified_modes(m, m.vb);
  CHECK(md.status == ase::Status::not_simple);
  CHECK(md.simple == std::vector<bool>{true, false, false});
  CHECK(md.message.find("repeated") != std::string::npos);
  const auto s = ase::modal::eigenvalue_sensitivities(m, md);
  CHECK(s.status == ase::Status::not_simple);
  CHECK(s.d_omega2(1, 0) == 0.0);
  CHECK(s.d_omega2(0, 0) != 0.0);  // the simple mode still has its derivative
  // two rigid-body modes are a repeated (zero) eigenvalue too
  auto r = ase::modal::DesignModel<double>::zeros(4, 0, 0, 1);
  r.Kb.diagonal() << 0.0, 0.0, 3.0, 7.0;
  const auto mr = ase::modal::modified_modes(r, r.vb);
  CHECK(mr.status == ase::Status::not_simple);
  CHECK(mr.simple == std::vector<bool>{false, false, true, true});
  // ψᵀMψ = I still holds for the values
  CHECK((mr.psi.transpose() * r.Mb * mr.psi - Eigen::Matrix4d::Identity()).norm() < 1e-13);
}

TEST_CASE("modes: deterministic order and signs", "[modal]") {
  Eigen::Matrix3d K, M = Eigen::Matrix3d::Identity();
  K << 5, 1, 0, 1, 3, 0.5, 0, 0.5, 1;
  const auto a = ase::modal::modified_modes(K, M);
  const auto b = ase::modal::modified_modes((-1.0 * -1.0) * K, M);
  CHECK(a.psi == b.psi);
  for (Eigen::Index j = 0; j < 3; ++j) {
    Eigen::Index imax = 0;
    a.psi.col(j).cwiseAbs().maxCoeff(&imax);
    CHECK(a.psi(imax, j) > 0);
  }
  CHECK(a.omega2(0) < a.omega2(1));
  // permuting the coordinates permutes ψ's rows and keeps the eigenvalues
  Eigen::PermutationMatrix<3> p;
  p.indices() << 2, 0, 1;
  const Eigen::Matrix3d Kp = p * K * p.transpose();
  const auto c = ase::modal::modified_modes(Kp, M);
  CHECK((c.omega2 - a.omega2).norm() < 1e-13);
  CHECK((c.psi - p * a.psi).norm() < 1e-12);
}

TEST_CASE("modes: size 0 and invalid input", "[modal]") {
  const Eigen::MatrixXd E(0, 0);
  const auto z = ase::modal::modified_modes(E, E);
  CHECK(z.psi.size() == 0);
  CHECK(z.status == ase::Status::ok);
  Eigen::Matrix2d K, M;
  K << 2, 0, 0, 1;
  M << 1, 2, 2, 1;  // symmetric, indefinite
  REQUIRE_THROWS_WITH(ase::modal::modified_modes(K, M), ASE_CONTAINS("argument 'M'"));
  Eigen::Matrix2d Kn = K;
  Kn(0, 0) = std::nan("");
  REQUIRE_THROWS_WITH(ase::modal::modified_modes(Kn, Eigen::Matrix2d::Identity()), ASE_CONTAINS("argument 'K'"));
  Eigen::Matrix2d Ka = K;
  Ka(0, 1) = 1.0;
  REQUIRE_THROWS_WITH(ase::modal::modified_modes(Ka, Eigen::Matrix2d::Identity()), ASE_CONTAINS("symmetric"));
  const Eigen::MatrixXd K3 = Eigen::MatrixXd::Identity(3, 3), M2 = Eigen::MatrixXd::Identity(2, 2);
  REQUIRE_THROWS_WITH(ase::modal::modified_modes(K3, M2), ASE_CONTAINS("argument 'M'"));
  const auto m = ase_test::random_model(1, 3, 2);
  REQUIRE_THROWS_WITH(ase::modal::modified_modes(m, Eigen::VectorXd::Zero(3)), ASE_CONTAINS("argument 'v'"));
  REQUIRE_THROWS_WITH(ase::modal::baseline_psi(M), ASE_CONTAINS("argument 'Mb'"));
}
