// Tests of ase/flutter/sensitivity.hpp: (5.18), (5.2) and the gain derivative of
// (4.33), each checked three ways (analytic, dual numbers, central differences).
#include "support/catch.hpp"

#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "ase/core/dual.hpp"
#include "ase/flutter/sensitivity.hpp"
#include "ase/testing/derivatives.hpp"
#include "flutter/flutter_models.hpp"

using cd = std::complex<double>;

using ase_test::four_lags;

namespace {
// The root of A (value) nearest `target`, then one Newton step in the scalar of A.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> root_near(const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& A,
                                              cd target) {
  const Eigen::MatrixXd Av = ase::value_of(A);
  const auto r = ase::flutter::roots(Av, true);
  Eigen::Index j = 0;
  (r.values.array() - target).abs().minCoeff(&j);
  const auto st = ase::flutter::eigenpair_newton_step(A, r.values(j), r.vectors.col(j));
  Eigen::Matrix<S, Eigen::Dynamic, 1> out(2);
  out << st.re, st.im;
  return out;
}
}  // namespace

TEST_CASE("eigenvalue and flutter-constraint sensitivities to structural variables, three ways",
          "[flutter][sensitivity]") {
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  const double V = 2.1;  // just below flutter
  Eigen::VectorXd v0(3);
  v0 << s.xa, s.ra2, s.sigma;
  auto A_of = [&](const auto& v) {
    using S = typename std::decay_t<decltype(v)>::Scalar;
    return ase_test::section_A<S>(s, f, V, v(0), v(1), v(2));
  };
  // dA/dv_i: the input chapter 4 provides by (4.36); here by dual numbers
  using D = ase::dual<double>;
  Eigen::Matrix<D, Eigen::Dynamic, 1> vd(3);
  for (int i = 0; i < 3; ++i) vd(i) = D::variable(v0(i), i, 3);
  const auto Ad = A_of(vd);
  const Eigen::MatrixXd A = ase::value_of(Ad);
  std::vector<Eigen::MatrixXd> dA(3, Eigen::MatrixXd(A.rows(), A.cols()));
  for (int i = 0; i < 3; ++i)
    for (Eigen::Index c = 0; c < A.cols(); ++c)
      for (Eigen::Index r = 0; r < A.rows(); ++r) dA[size_t(i)](r, c) = Ad(r, c).derivative(i);

  const auto cs = ase::flutter::flutter_constraints(A, -0.01, 0.1);
  REQUIRE(!cs.roots.empty());
  for (const auto& root : cs.roots) {
    const cd lam = root.lambda;
    INFO("root " << lam);
    const ase::flutter::EigenPair p = ase::flutter::eigenvectors(A, lam, 2);
    REQUIRE(p.status == ase::Status::ok);
    const auto sens = ase::flutter::eigenvalue_sensitivity(p, dA);
    REQUIRE(sens.status == ase::Status::ok);
    Eigen::MatrixXd J(2, 3);
    J.row(0) = sens.dlambda.real().transpose();
    J.row(1) = sens.dlambda.imag().transpose();
    auto lam_of = [&](const auto& v) { return root_near(A_of(v), lam); };
    const auto chk = ase::testing::check_derivatives(lam_of, v0, J);
    INFO(chk.report);
    CHECK(chk.ok());
    // constraint (5.2)
    const Eigen::VectorXd dg = ase::flutter::constraint_sensitivity(lam, sens.dlambda, 0.1);
    auto g_of = [&](const auto& v) {
      using S = typename std::decay_t<decltype(v)>::Scalar;
      const Eigen::Matrix<S, Eigen::Dynamic, 1> l = root_near(A_of(v), lam);
      return S((l(0) / l(1) - S(-0.01)) / S(0.1));
    };
    const auto chk_g = ase::testing::check_derivatives(g_of, v0, Eigen::MatrixXd(dg.transpose()));
    INFO(chk_g.report);
    CHECK(chk_g.ok());
  }
}

TEST_CASE("eigenvalue sensitivity to control gains of the closed loop (4.33), three ways",
          "[flutter][sensitivity]") {
  const ase_test::Section s;
  const Eigen::MatrixXd Ae = ase_test::section_A(s, four_lags(), 2.0);
  const Eigen::Index n = Ae.rows(), nu = 2, ny = 3;
  std::srand(11u);
  Eigen::MatrixXd Bv = Eigen::MatrixXd::Zero(n, nu);
  Bv.middleRows(2, 2) = Eigen::MatrixXd::Random(2, nu);  // forces on the velocity rows
  const Eigen::MatrixXd Cv = Eigen::MatrixXd::Random(ny, n);
  const Eigen::MatrixXd Dv = 0.3 * Eigen::MatrixXd::Random(ny, nu);
  const Eigen::MatrixXd G0 = 0.2 * Eigen::MatrixXd::Random(nu, ny);
  const auto cl = ase::flutter::closed_loop_matrix(Ae, Bv, Cv, Dv, G0);
  REQUIRE(cl.status == ase::Status::ok);
  const auto r = ase::flutter::roots(cl.A);
  Eigen::VectorXd g0(nu * ny);
  for (Eigen::Index j = 0; j < ny; ++j)
    for (Eigen::Index i = 0; i < nu; ++i) g0(j * nu + i) = G0(i, j);
  int n_checked = 0;
  for (Eigen::Index k = 0; k < r.values.size(); ++k) {
    if (r.values(k).imag() <= 0) continue;
    const cd lam = r.values(k);
    const auto p = ase::flutter::eigenvectors(cl.A, lam, 2);
    REQUIRE(p.status == ase::Status::ok);
    const auto gs = ase::flutter::eigenvalue_gain_sensitivity(p, Bv, Cv, Dv, G0);
    REQUIRE(gs.status == ase::Status::ok);
    REQUIRE(gs.dlambda.rows() == nu);
    REQUIRE(gs.dlambda.cols() == ny);
    Eigen::MatrixXd J(2, nu * ny);
    for (Eigen::Index j = 0; j < ny; ++j)
      for (Eigen::Index i = 0; i < nu; ++i) {
        J(0, j * nu + i) = gs.dlambda(i, j).real();
        J(1, j * nu + i) = gs.dlambda(i, j).imag();
      }
    auto lam_of = [&](const auto& g) {
      using S = typename std::decay_t<decltype(g)>::Scalar;
      using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
      M G(nu, ny);
      for (Eigen::Index j = 0; j < ny; ++j)
        for (Eigen::Index i = 0; i < nu; ++i) G(i, j) = g(j * nu + i);
      const M Ac = ase::flutter::closed_loop_matrix(M(Ae.cast<S>()), M(Bv.cast<S>()),
                                                    M(Cv.cast<S>()), M(Dv.cast<S>()), G)
                       .A;
      return root_near(Ac, lam);
    };
    const auto chk = ase::testing::check_derivatives(lam_of, g0, J);
    INFO("root " << lam << "\n" << chk.report);
    CHECK(chk.ok());
    ++n_checked;
  }
  CHECK(n_checked >= 2);
}

TEST_CASE("sensitivities report not_simple and ill_posed, and reject bad input",
          "[flutter][sensitivity]") {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4);
  A(0, 2) = A(1, 3) = 1;
  A(2, 0) = A(3, 1) = -4;  // two identical undamped modes
  const auto p = ase::flutter::eigenvectors(A, cd(0, 2), 2);
  REQUIRE(p.status == ase::Status::not_simple);
  const auto s = ase::flutter::eigenvalue_sensitivity(p, {Eigen::MatrixXd::Identity(4, 4)});
  CHECK(s.status == ase::Status::not_simple);
  CHECK(s.dlambda.size() == 0);

  Eigen::MatrixXd B = Eigen::MatrixXd::Ones(4, 1), C = Eigen::MatrixXd::Ones(1, 4);
  Eigen::MatrixXd D(1, 1), G(1, 1);
  D << 2.0;
  G << 0.5;  // 1 - D G = 0
  CHECK(ase::flutter::closed_loop_matrix(A, B, C, D, G).status == ase::Status::ill_posed);

  A(2, 1) = 0.5;  // couple them: simple roots
  const auto q = ase::flutter::eigenvectors(A, ase::flutter::roots(A).values(0), 2);
  REQUIRE_THROWS_WITH(ase::flutter::eigenvalue_sensitivity(q, {Eigen::MatrixXd::Identity(3, 3)}),
                      ASE_CONTAINS("argument 'dA[0]' must be 4 x 4"));
  REQUIRE_THROWS_WITH(ase::flutter::constraint_sensitivity(cd(1, 1), Eigen::VectorXcd(1), 0.0),
                      ASE_CONTAINS("argument 'gfact'"));
  REQUIRE_THROWS_WITH(ase::flutter::damping_sensitivity(cd(1, 0), Eigen::VectorXcd(1)),
                      ASE_CONTAINS("argument 'lambda'"));
  REQUIRE_THROWS_WITH(ase::flutter::closed_loop_matrix(A, B, C, D, Eigen::MatrixXd(2, 1)),
                      ASE_CONTAINS("argument 'G'"));
}

TEST_CASE("closed loop (4.33) in chapter 5: a D G = I loop is ill_posed, never the open loop, "
          "and has no gain sensitivity",
          "[flutter][sensitivity][closed_loop]") {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4);
  A(0, 2) = A(1, 3) = 1;
  A(2, 0) = -4;
  A(3, 1) = -9;
  A(2, 1) = 0.5;
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(4, 1), C = Eigen::MatrixXd::Ones(1, 4);
  const Eigen::MatrixXd D = Eigen::MatrixXd::Ones(1, 1), G = Eigen::MatrixXd::Ones(1, 1);  // unit feed-through, gain 1
  const auto cl = ase::flutter::closed_loop_matrix(A, B, C, D, G);
  CHECK(cl.status == ase::Status::ill_posed);
  CHECK(cl.A.size() == 0);  // not A: an ill-posed loop is never handed on as a system matrix
  CHECK_THAT(cl.message, ASE_CONTAINS("ill posed"));
  const auto p = ase::flutter::eigenvectors(A, ase::flutter::roots(A).values(0), 2);
  REQUIRE(p.status == ase::Status::ok);
  const auto gs = ase::flutter::eigenvalue_gain_sensitivity(p, B, C, D, G);
  CHECK(gs.status == ase::Status::ill_posed);
  CHECK(gs.dlambda.size() == 0);
  CHECK_THAT(gs.message, ASE_CONTAINS("ill posed"));
  // a well-posed gain: the same matrix as the chapter-4 kernel and the formula
  const Eigen::MatrixXd G2 = Eigen::MatrixXd::Constant(1, 1, 0.25);
  const auto ok = ase::flutter::closed_loop_matrix(A, B, C, D, G2);
  REQUIRE(ok.status == ase::Status::ok);
  CHECK((ok.A - (A + B * G2 * C / (1.0 - 0.25))).cwiseAbs().maxCoeff() < 1e-14);
}
