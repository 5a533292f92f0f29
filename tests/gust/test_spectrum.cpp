// Tests of ase/gust/spectrum.hpp: Dryden and von Karman PSDs, normalization,
// gust filters and the half-line quadrature.
#include <ase/gust/spectrum.hpp>
#include <ase/linalg/lyapunov.hpp>

#include <Eigen/Dense>

#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
using ase::gust::FilterKind;
using ase::gust::Normalization;
using ase::gust::SpectrumKind;

namespace {
ase::gust::GustParams params(double lowpass = 200.0) {
  ase::gust::GustParams g;
  g.sigma = 1.7;
  g.scale_length = 762.0;  // 2500 ft in m
  g.velocity = 250.0;
  g.lowpass = lowpass;
  return g;
}
std::complex<double> ss_response(const ase::statespace::StateSpace<double, Eigen::Dynamic, 1, 2>& f, double w,
                                 int row) {
  const Eigen::Index n = f.A.rows();
  const Eigen::MatrixXcd M = std::complex<double>(0, w) * Eigen::MatrixXcd::Identity(n, n) -
                             f.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(f.B.cast<std::complex<double>>());
  return (f.C.row(row).cast<std::complex<double>>() * x)(0);
}
}  // namespace

TEST_CASE("spectrum: the integral of the PSD is sigma^2 in both normalizations", "[gust]") {
  ase::gust::GustParams g = params();
  const double tau = g.tau();
  for (Normalization nrm : {Normalization::two_sided, Normalization::one_sided}) {
    g.normalization = nrm;
    const double factor = nrm == Normalization::two_sided ? 1.0 / 3.14159265358979323846 : 1.0;
    const auto d = ase::gust::integrate_half_line(
        [&](double w) { return ase::gust::dryden_psd(g, w); }, 1.0 / tau);
    REQUIRE(d.status == ase::Status::ok);
    CHECK_THAT(factor * d.value, WithinRel(g.sigma * g.sigma, 1e-11));  // (7.12) / (7.13)
    const auto v = ase::gust::integrate_half_line(
        [&](double w) { return ase::gust::von_karman_psd(g, w); }, 1.0 / tau);
    REQUIRE(v.status == ase::Status::ok);
    // the rounded constant 1.339 in (7.14) loses 1.1e-5 of the variance
    CHECK_THAT(factor * v.value, WithinRel(g.sigma * g.sigma * (1 - 1.0994e-5), 1e-7));
  }
}

TEST_CASE("spectrum: Dryden filter (7.17) reproduces (7.11) times the low-pass exactly", "[gust]") {
  const ase::gust::GustParams g = params(150.0);
  const auto f = ase::gust::gust_filter(FilterKind::dryden, g);
  REQUIRE(f.A.rows() == 3);
  CHECK(f.D.isZero());
  for (double w : {0.0, 0.01, 0.3, 1.0, 7.0, 40.0, 150.0, 1e3}) {
    const std::complex<double> h = ss_response(f, w, 0), hd = ss_response(f, w, 1);
    const std::complex<double> ht = ase::gust::filter_response(FilterKind::dryden, g, w);
    CHECK(std::abs(h - ht) < 1e-13 * std::abs(ht));
    CHECK(std::abs(hd - std::complex<double>(0, w) * h) < 1e-12 * std::abs(ht) * (1 + w));
    const double lp2 = 150.0 * 150.0 / (150.0 * 150.0 + w * w);
    CHECK_THAT(std::norm(h), WithinRel(ase::gust::dryden_psd(g, w) * lp2, 1e-12));
  }
}

TEST_CASE("spectrum: von Karman filters (7.18), (7.19) within their documented error", "[gust]") {
  const ase::gust::GustParams g = params(1e4);
  const double tau = g.tau();
  struct Case { FilterKind kind; Eigen::Index states; double range, tol; };
  for (const Case c : {Case{FilterKind::von_karman_3, 4, 20.0, 0.045},
                       Case{FilterKind::von_karman_4, 5, 200.0, 0.104}}) {
    const auto f = ase::gust::gust_filter(c.kind, g);
    REQUIRE(f.A.rows() == c.states);
    double worst = 0;
    for (int i = 0; i <= 400; ++i) {
      const double x = c.range * i / 400.0, w = x / tau;
      const std::complex<double> h = ss_response(f, w, 0), hd = ss_response(f, w, 1);
      const std::complex<double> ht = ase::gust::filter_response(c.kind, g, w);
      CHECK(std::abs(h - ht) < 1e-12 * std::abs(ht));
      CHECK(std::abs(hd - std::complex<double>(0, w) * h) < 1e-10 * std::abs(ht) * (1 + w));
      const double lp2 = 1e8 / (1e8 + w * w);
      worst = std::max(worst, std::abs(std::norm(h) / lp2 / ase::gust::von_karman_psd(g, w) - 1));
    }
    INFO("max relative PSD error " << worst);
    CHECK(worst < c.tol);
  }
}

TEST_CASE("spectrum: filter variance by Lyapunov (7.26) equals the PSD integral", "[gust]") {
  for (FilterKind k : {FilterKind::dryden, FilterKind::von_karman_3, FilterKind::von_karman_4}) {
    const ase::gust::GustParams g = params(60.0);
    const auto f = ase::gust::gust_filter(k, g);
    const Eigen::MatrixXd Q = f.B * f.B.transpose();
    const auto r = ase::linalg::lyapunov(f.A, Q);
    REQUIRE(r.status == ase::Status::ok);
    const Eigen::Matrix2d Y = f.C * r.X * f.C.transpose();
    const double pi = 3.14159265358979323846;
    const auto q0 = ase::gust::integrate_half_line(
        [&](double w) { return ase::gust::filter_psd(k, g, w); }, 1.0 / g.tau());
    const auto q1 = ase::gust::integrate_half_line(
        [&](double w) { return w * w * ase::gust::filter_psd(k, g, w); }, 1.0 / g.tau());
    CHECK_THAT(Y(0, 0), WithinRel(q0.value / pi, 1e-10));
    CHECK_THAT(Y(1, 1), WithinRel(q1.value / pi, 1e-9));
    // the low-pass removes little of sigma^2 when a tau >> 1
    if (k == FilterKind::dryden) CHECK_THAT(Y(0, 0), WithinRel(g.sigma * g.sigma, 0.05));
  }
}

TEST_CASE("spectrum: bad inputs name the field", "[gust]") {
  ase::gust::GustParams g = params();
  g.lowpass = 0.0;
  REQUIRE_THROWS_WITH(ase::gust::gust_filter(FilterKind::dryden, g), ASE_CONTAINS("params.lowpass"));
  g = params();
  g.scale_length = -1;
  REQUIRE_THROWS_WITH(ase::gust::dryden_psd(g, 1.0), ASE_CONTAINS("params.scale_length"));
  g = params();
  g.sigma = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_AS(ase::gust::von_karman_psd(g, 1.0), ase::invalid_input);
  REQUIRE_THROWS_WITH(ase::gust::integrate_half_line([](double) { return 1.0; }, 0.0),
                      ASE_CONTAINS("omega_scale"));
}
