// Tests of ase/rfa/weighting.hpp: uniform, normalization, physical weights
// (3.31)-(3.40) against a hand-computed 2-mode case, mode importance (3.41).
#include <ase/models/strip_wing.hpp>
#include <ase/rfa/fitter.hpp>
#include <ase/rfa/root_optimization.hpp>
#include <ase/rfa/weighting.hpp>
#include "support/models_fixture.hpp"  // strip_wing compiled once

#include "support/catch.hpp"

using ase_test::WithinAbs;
using ase_test::WithinRel;
namespace rfa = ase::rfa;
using cd = std::complex<double>;

namespace {
ase::AeroTable two_mode_table() {
  ase::AeroTable t;
  t.nh = 2; t.nc = 1; t.ng = 1;
  t.k = Eigen::Vector3d(0.0, 0.2, 0.5);
  t.Q.resize(3);
  for (int l = 0; l < 3; ++l) {
    const double k = t.k(l);
    Eigen::MatrixXcd q(2, 4);
    q << cd(0.5 - k * k, 0.3 * k), cd(1.0 + 0.2 * k, 0.1 * k), cd(0.4 - 0.1 * k, 0.05 * k), cd(1.0, -0.2 * k),
         cd(-0.3, 0.2 * k), cd(2.0 - 0.5 * k * k, 0.6 * k), cd(0.2, 0.3 * k), cd(0.5 - 0.2 * k, 0.4 * k);
    t.Q[std::size_t(l)] = q;
  }
  return t;
}

rfa::PhysicalWeighting two_mode_weighting() {
  rfa::PhysicalWeighting pw;
  pw.structure.Mhh = Eigen::Matrix2d::Identity();
  pw.structure.Khh = Eigen::Vector2d(4.0, 25.0).asDiagonal();
  pw.structure.omega2 = Eigen::Vector2d(4.0, 25.0);
  pw.flight.velocity = 10.0;
  pw.flight.density = 0.02;  // q = 1
  pw.flight.semichord = 1.0;
  pw.g = 0.03;
  pw.actuator = ase::Actuator::from_poles(20.0, 30.0, 0.7);
  pw.control_gain = Eigen::VectorXd::Constant(1, 2.0);
  pw.phi_sh = Eigen::RowVector2d(1.0, -0.5);
  pw.phi_zh = Eigen::RowVector2d(0.3, 1.0);
  pw.gust_sigma = Eigen::VectorXd::Constant(1, 1.5);
  pw.gust_length = 5.0;
  pw.n_wd = 1;
  pw.W_cut = 0.1;
  return pw;
}
}  // namespace

TEST_CASE("weighting: uniform and normalization", "[weighting]") {
  const ase::AeroTable t = two_mode_table();
  const std::vector<Eigen::MatrixXd> u = rfa::UniformWeighting{}.weights(t);
  REQUIRE(u.size() == 3);
  CHECK(u[1] == Eigen::MatrixXd::Ones(2, 4));
  const std::vector<Eigen::MatrixXd> n = rfa::NormalizationWeighting{}.weights(t);
  for (Eigen::Index j = 0; j < 4; ++j)
    for (Eigen::Index i = 0; i < 2; ++i) {
      const double mx = std::max({std::abs(t.Q[0](i, j)), std::abs(t.Q[1](i, j)), std::abs(t.Q[2](i, j))});
      CHECK_THAT(n[2](i, j), WithinRel(1.0 / mx, 1e-15));
    }
}

TEST_CASE("weighting: physical weights equal a hand-computed 2-mode case", "[weighting]") {
  const ase::AeroTable t = two_mode_table();
  const rfa::PhysicalWeighting pw = two_mode_weighting();
  const double V = 10, q = 1, b = 1, g = 0.03, w1 = 2, w2 = 5;
  // raw weights by hand: explicit 2x2 inverse of C_hh (3.31)
  std::vector<Eigen::Matrix<double, 2, 4>> Wb(3);
  for (int l = 0; l < 3; ++l) {
    const double k = t.k(l);
    const cd I(0, 1);
    const cd c11 = -k * k * V * V / (b * b) + I * k * V * g / b * w1 + 4.0 + q * t.Q[std::size_t(l)](0, 0);
    const cd c22 = -k * k * V * V / (b * b) + I * k * V * g / b * w2 + 25.0 + q * t.Q[std::size_t(l)](1, 1);
    const cd c12 = q * t.Q[std::size_t(l)](0, 1), c21 = q * t.Q[std::size_t(l)](1, 0);
    const cd det = c11 * c22 - c12 * c21;
    const cd i11 = c22 / det, i12 = -c12 / det, i21 = -c21 / det, i22 = c11 / det;
    Wb[l](0, 0) = q * std::abs(i11); Wb[l](0, 1) = q * std::abs(i21);  // |C^-1|^T (3.32)
    Wb[l](1, 0) = q * std::abs(i12); Wb[l](1, 1) = q * std::abs(i22);
    const cd s = I * k * V / b;
    const cd T = 2.0 * (20.0 * 900.0) / ((s + 20.0) * (s * s + 2 * 0.7 * 30.0 * s + 900.0));
    Wb[l](0, 2) = q * std::abs(T * (1.0 * i11 - 0.5 * i21));  // (3.34)
    Wb[l](1, 2) = q * std::abs(T * (1.0 * i12 - 0.5 * i22));
    const double x = k * 5.0 / b;
    const double psd = 1.5 * 1.5 * 5.0 / (M_PI * V) * (1 + 3 * x * x) / ((1 + x * x) * (1 + x * x));
    Wb[l](0, 3) = k * k * q * V / (b * b) * std::abs(0.3 * i11 + 1.0 * i21) * std::sqrt(psd);  // (3.36)
    Wb[l](1, 3) = k * k * q * V / (b * b) * std::abs(0.3 * i12 + 1.0 * i22) * std::sqrt(psd);
  }
  const std::vector<Eigen::MatrixXd> raw = pw.raw_weights(t);
  for (int l = 0; l < 3; ++l)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 2; ++i) CHECK_THAT(raw[std::size_t(l)](i, j), WithinRel(Wb[l](i, j), 1e-12));
  // one widening cycle, then (3.38)-(3.39) per group {hh}, {hc}, {hG}
  std::vector<Eigen::Matrix<double, 2, 4>> Ww = Wb;
  Ww[0] = Wb[0].cwiseMax(Wb[1]);
  Ww[1] = Wb[0].cwiseMax(Wb[1]).cwiseMax(Wb[2]);
  Ww[2] = Wb[1].cwiseMax(Wb[2]);
  const int g0[3] = {0, 2, 3}, g1[3] = {2, 3, 4};
  const std::vector<Eigen::MatrixXd> W = pw.weights(t);
  for (int gr = 0; gr < 3; ++gr) {
    double Wt[2][4] = {}, mx = 0;
    for (int j = g0[gr]; j < g1[gr]; ++j)
      for (int i = 0; i < 2; ++i) {
        for (int l = 0; l < 3; ++l) Wt[i][j] = std::max(Wt[i][j], std::abs(t.Q[std::size_t(l)](i, j)) * Ww[l](i, j));
        mx = std::max(mx, Wt[i][j]);
      }
    for (int j = g0[gr]; j < g1[gr]; ++j)
      for (int i = 0; i < 2; ++i)
        for (int l = 0; l < 3; ++l) {
          const double f = std::max(1.0 / mx, 0.1 / Wt[i][j]);
          CHECK_THAT(W[std::size_t(l)](i, j), WithinRel(f * Ww[l](i, j), 1e-12));
        }
  }
  // the weighted magnitudes (3.40) fall in [W_cut, 1] in each group (max over k)
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 2; ++i) {
      double m = 0;
      for (int l = 0; l < 3; ++l) m = std::max(m, W[std::size_t(l)](i, j) * std::abs(t.Q[std::size_t(l)](i, j)));
      CHECK(m >= 0.1 - 1e-12);
      CHECK(m <= 1.0 + 1e-12);
    }
  // n_wd = n_k and W_cut = 1 give the data normalization (section 3.5.2)
  rfa::PhysicalWeighting pn = pw;
  pn.n_wd = 3;
  pn.W_cut = 1.0;
  const std::vector<Eigen::MatrixXd> Wn = pn.weights(t), N = rfa::NormalizationWeighting{}.weights(t);
  for (int l = 0; l < 3; ++l) CHECK((Wn[std::size_t(l)] - N[std::size_t(l)]).norm() < 1e-12 * N[std::size_t(l)].norm());
}

TEST_CASE("weighting: mode importance (3.41) and a physically weighted fit", "[weighting]") {
  const ase::AeroTable t = two_mode_table();
  const rfa::PhysicalWeighting pw = two_mode_weighting();
  const rfa::ModeImportance mi = rfa::mode_importance(t, pw);
  REQUIRE(mi.Qh.size() == 2);
  REQUIRE(mi.Qc.size() == 2);
  REQUIRE(mi.Qg.size() == 2);
  CHECK_THAT(mi.Qh.maxCoeff(), WithinAbs(1.0, 1e-14));  // 1.0 appears once per group
  CHECK_THAT(mi.Qc.maxCoeff(), WithinAbs(1.0, 1e-14));
  CHECK_THAT(mi.Qg.maxCoeff(), WithinAbs(1.0, 1e-14));
  CHECK(mi.Qh.minCoeff() > 0);
  rfa::FitOptions o;
  o.roots = Eigen::VectorXd::Constant(1, -0.3);
  const rfa::FitResult<double> r = rfa::Fitter<double, rfa::Roger, rfa::PhysicalWeighting>(o, pw).fit(t);
  CHECK(r.status == ase::Status::ok);
  CHECK(std::isfinite(r.error));
}

TEST_CASE("weighting: physical weighting bad input", "[weighting][input]") {
  const ase::AeroTable t = two_mode_table();
  rfa::PhysicalWeighting pw = two_mode_weighting();
  pw.phi_sh = Eigen::RowVector3d(1, 2, 3);
  REQUIRE_THROWS_WITH(pw.weights(t), ASE_CONTAINS("argument 'phi_sh' must be 1 x 2; found 1 x 3"));
  pw = two_mode_weighting();
  pw.flight.velocity = 0;
  REQUIRE_THROWS_WITH(pw.weights(t), ASE_CONTAINS("argument 'velocity' must be positive"));
  pw = two_mode_weighting();
  pw.W_cut = 2;
  REQUIRE_THROWS_WITH(pw.weights(t), ASE_CONTAINS("argument 'W_cut' must be in [0, 1]"));
  pw = two_mode_weighting();
  pw.actuator = ase::Actuator{};
  REQUIRE_THROWS_WITH(pw.weights(t), ASE_CONTAINS("argument 'actuator' must be set"));
  pw = two_mode_weighting();
  pw.structure.Mhh(0, 1) = 0.5;
  REQUIRE_THROWS_WITH(pw.weights(t), ASE_CONTAINS("argument 'structure.Mhh' must be symmetric"));
  REQUIRE_THROWS_WITH(ase::Actuator::from_poles(-1, 2, 0.5), ASE_CONTAINS("argument 'p' must be positive"));
}

TEST_CASE("weighting: round-off terms are not up-weighted; fits on a free-free NASTRAN-like table", "[weighting]") {
  const ase::models::ModelData m = ase::models::free_free_strip_wing();
  const ase::AeroTable& t = m.table;
  Eigen::MatrixXd mx, bm;
  rfa::detail::term_scales(t, mx, bm);
  int null_terms = 0;
  for (Eigen::Index j = 0; j < t.cols(); ++j)
    for (Eigen::Index i = 0; i < t.rows(); ++i) null_terms += mx(i, j) <= 1e-9 * bm(i, j) ? 1 : 0;
  CHECK(null_terms == 2 * 2 * 10 - 4);  // the rows and columns of the two uncoupled modes
  // normalization: a null term gets the weight of its block's largest term, not 1 / 1e-16
  const std::vector<Eigen::MatrixXd> wn = rfa::NormalizationWeighting{}.weights(t);
  const double wmax = wn[0].maxCoeff(), wmin = wn[0].minCoeff();
  CHECK(wmax / wmin < 1e9);
  rfa::FitOptions o;
  o.lag_count = 4;
  rfa::MinimumState<> ms;
  ms.options.max_iterations = 200;
  const rfa::FitResult<double> fn = rfa::Fitter<double, rfa::MinimumState<>, rfa::NormalizationWeighting>(o, ms).fit(t);
  INFO(fn.message);
  CHECK((fn.status == ase::Status::ok || fn.status == ase::Status::not_converged));
  CHECK(fn.relative_error < 0.2);

  // physical weighting with rigid-body modes (omega = 0, K singular), nc = ng = 0
  rfa::PhysicalWeighting pw;
  pw.structure = m.structure;
  pw.flight.velocity = 100.0;
  pw.flight.density = m.density;
  pw.flight.semichord = m.semichord;
  const std::vector<Eigen::MatrixXd> wp = pw.weights(t);
  for (const Eigen::MatrixXd& w : wp) {
    CHECK(w.allFinite());
    CHECK(w.minCoeff() > 0);  // every term keeps equations (C^-1 has exact zeros between uncoupled modes)
  }
  const rfa::FitResult<double> fp = rfa::Fitter<double, rfa::MinimumState<>, rfa::PhysicalWeighting>(o, ms, pw).fit(t);
  INFO(fp.message);
  CHECK((fp.status == ase::Status::ok || fp.status == ase::Status::not_converged));
  CHECK(fp.relative_error < 0.2);
  // and the root optimization on top of it
  const rfa::RootOptimizationResult ro = rfa::optimize_roots(
      rfa::Fitter<double, rfa::MinimumState<>, rfa::PhysicalWeighting>(o, ms, pw), t, rfa::default_roots(4, 2.0));
  INFO(ro.message);
  CHECK(ro.error_after <= ro.error_before);
  CHECK(ro.fit.relative_error < 0.2);
}

TEST_CASE("weighting: steady match at a small lowest k (NASTRAN's k = 0.001) is reported", "[weighting][constraints]") {
  const ase::models::ModelData m = ase::models::free_free_strip_wing();
  rfa::FitOptions o;
  o.lag_count = 4;
  rfa::MinimumState<> ms;
  ms.options.max_iterations = 200;
  const rfa::FitResult<double> f =
      rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, rfa::Constraints<rfa::SteadyMatch>>(o, ms).fit(m.table);
  INFO(f.message);
  CHECK((f.status == ase::Status::ok || f.status == ase::Status::not_converged));
  CHECK(f.steady_k == m.table.k(0));
  CHECK_THAT(f.message, ASE_CONTAINS("steady match (3.17) at the lowest tabulated k = 0.001"));
  // A0 is the real part of the quasi-steady entry, term by term
  CHECK((f.approximation.A0 - m.table.Q[0].real()).cwiseAbs().maxCoeff() == 0.0);
  // too large a lowest k is still an input error
  rfa::FitOptions o2 = o;
  o2.constraints.steady_k_max = 1e-4;
  REQUIRE_THROWS_WITH(
      (rfa::Fitter<double, rfa::MinimumState<>, rfa::UniformWeighting, rfa::Constraints<rfa::SteadyMatch>>(o2, ms).fit(m.table)),
      ASE_CONTAINS("must contain k = 0 (or a lowest k <= steady_k_max = 0.0001)"));
}
