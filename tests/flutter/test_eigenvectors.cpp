// Tests of ase/flutter/eigenvectors.hpp: partitioned eigenvectors (5.5)-(5.16)
// and the Newton step on an eigenpair.
#include "support/catch.hpp"

#include <complex>

#include <Eigen/Dense>

#include "ase/core/dual.hpp"
#include "ase/flutter/eigenvectors.hpp"
#include "ase/flutter/roots.hpp"
#include "flutter/flutter_models.hpp"

using cd = std::complex<double>;

using ase_test::four_lags;
using ase_test::section_case;

namespace {
// Two uncoupled oscillators x'' + 2 z w x' + w^2 x = 0 in the layout of (5.5).
Eigen::MatrixXd two_oscillators(double w1, double w2, double z1, double z2) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4);
  A(0, 2) = 1;
  A(1, 3) = 1;
  A(2, 0) = -w1 * w1;
  A(2, 2) = -2 * z1 * w1;
  A(3, 1) = -w2 * w2;
  A(3, 3) = -2 * z2 * w2;
  return A;
}
}  // namespace

TEST_CASE("partitioned eigenvectors of the typical-section plant satisfy (5.3) and (5.4)",
          "[flutter][eigenvectors]") {
  const ase_test::Section s;
  const Eigen::MatrixXd A = ase_test::section_A(s, four_lags(), 2.0);
  const auto r = ase::flutter::roots(A, true);
  int checked = 0;
  for (Eigen::Index i = 0; i < r.values.size(); ++i) {
    for (Eigen::Index n1 : {Eigen::Index(2), Eigen::Index(0)}) {
      const ase::flutter::EigenPair p = ase::flutter::eigenvectors(A, r.values(i), n1);
      INFO("root " << r.values(i) << " n1 " << n1);
      REQUIRE(p.status == ase::Status::ok);
      CHECK(p.residual < 1e-12);
      CHECK(p.rcond > 1e-3);
      CHECK(p.partition == n1);
      // same direction as the eigen-solver's vector
      const double mac = std::norm(p.right.dot(r.vectors.col(i))) /
                         (p.right.squaredNorm() * r.vectors.col(i).squaredNorm());
      CHECK_THAT(mac, ase_test::WithinAbs(1.0, 1e-10));
      // (5.6): displacement = velocity / λ
      if (n1 == 2) CHECK((p.right.head(2) * r.values(i) - p.right.segment(2, 2)).norm() < 1e-12);
      ++checked;
    }
  }
  CHECK(checked == 16);
}

TEST_CASE("a root in which the first mode does not take part is handled (5.8 would fail)",
          "[flutter][eigenvectors]") {
  const Eigen::MatrixXd A = two_oscillators(1.0, 3.0, 0.01, 0.02);
  const cd l2(-0.02 * 3.0, 3.0 * std::sqrt(1 - 0.0004));
  const auto p = ase::flutter::eigenvectors(A, l2, 2);
  REQUIRE(p.status == ase::Status::ok);
  CHECK(std::abs(p.right(0)) < 1e-14);  // mode 1 absent
  CHECK(std::abs(p.right(3) - 1.0) < 1e-14);  // largest velocity entry normalized to 1
  CHECK(p.residual < 1e-14);
}

TEST_CASE("repeated or defective roots are reported not_simple", "[flutter][eigenvectors]") {
  // two identical uncoupled modes: a semi-simple double root
  const Eigen::MatrixXd A = two_oscillators(2.0, 2.0, 0.05, 0.05);
  const cd l(-0.1, 2.0 * std::sqrt(1 - 0.0025));
  CHECK(ase::flutter::eigenvectors(A, l, 2).status == ase::Status::not_simple);
  CHECK(ase::flutter::eigenvectors(A, l, 0).status == ase::Status::not_simple);
  // a critically damped oscillator: a defective double root at -1
  Eigen::Matrix2d J;
  J << 0, 1, -1, -2;
  CHECK(ase::flutter::eigenvectors(J, cd(-1.0, 0.0), 1).status == ase::Status::not_simple);
  // a zero (rigid-body) root falls back to the unpartitioned matrix
  Eigen::MatrixXd R = two_oscillators(0.0, 2.0, 0.0, 0.1);
  R(2, 2) = -0.5;  // a damped rigid-body mode: roots 0 and -0.5
  const auto p0 = ase::flutter::eigenvectors(R, cd(0.0, 0.0), 2);
  CHECK(p0.partition == 0);
  CHECK(p0.status == ase::Status::ok);
  CHECK(p0.residual < 1e-14);
}

TEST_CASE("eigenvectors reject bad input", "[flutter][eigenvectors]") {
  const Eigen::MatrixXd A = two_oscillators(1.0, 3.0, 0.01, 0.02);
  REQUIRE_THROWS_WITH(ase::flutter::eigenvectors(A, cd(0, 1), 3), ASE_CONTAINS("argument 'n1'"));
  Eigen::MatrixXd B = A;
  B(0, 0) = 0.5;
  REQUIRE_THROWS_WITH(ase::flutter::eigenvectors(B, cd(0, 1), 2),
                      ASE_CONTAINS("rows [0 I 0]"));
  REQUIRE_THROWS_WITH(ase::flutter::eigenvectors(A, cd(std::nan(""), 1), 2),
                      ASE_CONTAINS("argument 'lambda'"));
  REQUIRE_THROWS_WITH(ase::flutter::eigenvectors(Eigen::MatrixXd(2, 3), cd(0, 1), 0),
                      ASE_CONTAINS("square"));
}

TEMPLATE_TEST_CASE("Newton step on an eigenpair: double refines, dual differentiates",
                   "[flutter][eigenvectors]", double, (ase::dual<double, 1>)) {
  using S = TestType;
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  // design variable: the frequency ratio sigma
  S sigma = S(s.sigma);
  if constexpr (ase::is_dual_v<S>) sigma = S::variable(s.sigma, 0, 1);
  const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> A =
      ase_test::section_A<S>(s, f, 2.0, S(s.xa), S(s.ra2), sigma);
  const Eigen::MatrixXd Av = ase::value_of(A);
  const auto r = ase::flutter::roots(Av, true);
  Eigen::Index i = 0;
  r.values.imag().maxCoeff(&i);
  const auto step = ase::flutter::eigenpair_newton_step(A, r.values(i), r.vectors.col(i));
  REQUIRE(step.status == ase::Status::ok);
  CHECK_THAT(ase::value_of(step.re), ase_test::WithinAbs(r.values(i).real(), 1e-12));
  CHECK_THAT(ase::value_of(step.im), ase_test::WithinAbs(r.values(i).imag(), 1e-12));
  if constexpr (ase::is_dual_v<S>) {
    // against (5.18) with dA/dsigma and central differences
    Eigen::MatrixXd dA(Av.rows(), Av.cols());
    for (Eigen::Index c = 0; c < dA.cols(); ++c)
      for (Eigen::Index rr = 0; rr < dA.rows(); ++rr) dA(rr, c) = A(rr, c).derivative(0);
    const auto p = ase::flutter::eigenvectors(Av, r.values(i), 2);
    const cd dl = (p.left.transpose() * (dA * p.right)).value() / p.yx;
    CHECK_THAT(step.re.derivative(0), ase_test::WithinAbs(dl.real(), 1e-10));
    CHECK_THAT(step.im.derivative(0), ase_test::WithinAbs(dl.imag(), 1e-10));
    const double h = 1e-6;
    auto lam = [&](double sg) {
      const auto rr = ase::flutter::roots(ase_test::section_A<double>(s, f, 2.0, s.xa, s.ra2, sg));
      Eigen::Index j = 0;
      (rr.values.array() - r.values(i)).abs().minCoeff(&j);
      return rr.values(j);
    };
    const cd fd = (lam(s.sigma + h) - lam(s.sigma - h)) / (2 * h);
    CHECK_THAT(fd.real(), ase_test::WithinAbs(dl.real(), 1e-6));
    CHECK_THAT(fd.imag(), ase_test::WithinAbs(dl.imag(), 1e-6));
  }
}

TEST_CASE("Newton step on an eigenpair: eigenvector derivatives in two directions match central "
          "differences",
          "[flutter][eigenvectors][dual]") {
  // The dual step is carried out in double, one derivative direction at a time; check
  // the eigenvector's derivatives too (not only λ's), with constant entries (x_a) mixed in.
  using D = ase::dual<double>;
  const ase_test::Section s;
  const ase_test::LagFit f = four_lags();
  const D ra2 = D::variable(s.ra2, 0, 2), sigma = D::variable(s.sigma, 1, 2);
  const Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic> A =
      ase_test::section_A<D>(s, f, 2.0, D(s.xa), ra2, sigma);
  const Eigen::MatrixXd Av = ase::value_of(A);
  const auto r = ase::flutter::roots(Av, true);
  Eigen::Index i = 0;
  r.values.imag().maxCoeff(&i);
  const Eigen::VectorXcd x0 = r.vectors.col(i);
  Eigen::Index j = 0;
  x0.cwiseAbs().maxCoeff(&j);
  const auto step = ase::flutter::eigenpair_newton_step(A, r.values(i), x0);
  REQUIRE(step.status == ase::Status::ok);
  // eigenvector at perturbed parameters, scaled so that entry j keeps x0(j) (the step's
  // normalization)
  auto vec = [&](double ra2v, double sigv) {
    const auto rr =
        ase::flutter::roots(ase_test::section_A<double>(s, f, 2.0, s.xa, ra2v, sigv), true);
    Eigen::Index k = 0;
    (rr.values.array() - r.values(i)).abs().minCoeff(&k);
    const Eigen::VectorXcd x = rr.vectors.col(k);
    return Eigen::VectorXcd(x * (x0(j) / x(j)));
  };
  const double h = 1e-6;
  for (int d = 0; d < 2; ++d) {
    const double e0 = d == 0 ? h : 0.0, e1 = d == 1 ? h : 0.0;
    const Eigen::VectorXcd fd =
        (vec(s.ra2 + e0, s.sigma + e1) - vec(s.ra2 - e0, s.sigma - e1)) / (2 * h);
    INFO("direction " << d);
    CHECK(fd.norm() > 1e-3);  // the vector does depend on the variable
    for (Eigen::Index e = 0; e < x0.size(); ++e) {
      INFO("entry " << e);
      CHECK_THAT(step.x_re(e).derivative(d), ase_test::WithinAbs(fd(e).real(), 1e-6));
      CHECK_THAT(step.x_im(e).derivative(d), ase_test::WithinAbs(fd(e).imag(), 1e-6));
    }
    CHECK_THAT(step.x_re(j).derivative(d), ase_test::WithinAbs(0.0, 1e-13));
    CHECK_THAT(step.x_im(j).derivative(d), ase_test::WithinAbs(0.0, 1e-13));
  }
}
