#include <cmath>
#include <iostream>

#include "ase/margins/mimo.hpp"
#include "ase/margins/siso.hpp"
#include "ase/testing/derivatives.hpp"
#include "support/catch.hpp"
#include "margins/support/random_loop.hpp"

using ase::statespace::StateSpace;
using ase::Status;
namespace mg = ase::margins;
using cd = std::complex<double>;

namespace {
// sigma_min by a plain dense computation (no Hessenberg, direct inverse)
double sigma_dense(const StateSpace<double>& v, const Eigen::MatrixXd& G, double w, mg::LoopPoint pt,
                   mg::ReturnMatrix which) {
  const Eigen::Index n = v.A.rows();
  Eigen::MatrixXcd M = cd(0, w) * Eigen::MatrixXcd::Identity(n, n) - v.A.cast<cd>();
  const Eigen::MatrixXcd P = v.C.cast<cd>() * M.inverse() * v.B.cast<cd>() + v.D.cast<cd>();
  const Eigen::MatrixXcd L = pt == mg::LoopPoint::input ? Eigen::MatrixXcd(G.cast<cd>() * P)
                                                        : Eigen::MatrixXcd(P * G.cast<cd>());
  const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(L.rows(), L.rows());
  // square matrices: JacobiSVD never runs its QR preconditioner on them, so NoQRPreconditioner
  // gives the same singular values without instantiating the preconditioner's kernels
  using Svd = Eigen::JacobiSVD<Eigen::MatrixXcd, Eigen::NoQRPreconditioner>;
  if (which == mg::ReturnMatrix::return_difference) {
    Svd svd(I - L);
    return svd.singularValues().minCoeff();
  }
  // (I - L^{-1})^{-1} = -L (I - L)^{-1}: defined also where L is singular
  Svd svd(Eigen::MatrixXcd(L * (I - L).inverse()));
  return 1.0 / svd.singularValues().maxCoeff();
}
}  // namespace

TEST_CASE("MIMO sigma minima (6.36)-(6.37) agree with a dense sweep") {
  const auto r = ase_test::random_loop(10, 3, 2, 41);
  const auto mm = mg::mimo_margins(r.vehicle, r.G);
  REQUIRE(mm.status == Status::ok);
  double worst = 0;
  for (mg::LoopPoint pt : {mg::LoopPoint::input, mg::LoopPoint::output})
    for (mg::ReturnMatrix wh : {mg::ReturnMatrix::return_difference, mg::ReturnMatrix::inverse_return_difference}) {
      const mg::MimoPointMargins& m = pt == mg::LoopPoint::input ? mm.input : mm.output;
      const mg::SigmaMinimum& s = wh == mg::ReturnMatrix::return_difference ? m.return_difference
                                                                             : m.inverse_return_difference;
      REQUIRE(s.status == Status::ok);
      // dense sweep: nothing below the refined minimum, and refinement beats the grid
      double grid_min = std::numeric_limits<double>::infinity();
      for (const double w : mg::log_grid(1e-3, 1e4, 6000)) {
        const double sd = sigma_dense(r.vehicle, r.G, w, pt, wh);
        grid_min = std::min(grid_min, sd);
      }
      if (std::isfinite(grid_min)) {
        CHECK(s.sigma <= grid_min * (1 + 1e-12));
        if (std::isfinite(s.omega) && s.omega > 0) {
          const double at = sigma_dense(r.vehicle, r.G, s.omega, pt, wh);
          worst = std::max(worst, std::abs(at - s.sigma) / s.sigma);
          CHECK_THAT(at, ase_test::WithinRel(s.sigma, 1e-10));
          // a local minimum: both neighbours at +-1e-4 relative are not lower
          CHECK(sigma_dense(r.vehicle, r.G, s.omega * (1 + 1e-4), pt, wh) >= s.sigma * (1 - 1e-12));
          CHECK(sigma_dense(r.vehicle, r.G, s.omega * (1 - 1e-4), pt, wh) >= s.sigma * (1 - 1e-12));
        }
      }
    }
  std::cout << "[margins] MIMO sigma minima vs dense evaluation: max rel diff " << worst << "\n";
  // G P is 3x3 of rank 2: (G P)^{-1} does not exist, but sigma_min(I - (G P)^{-1}) =
  // 1 / sigma_max(G P (I - G P)^{-1}) has a finite limit; its sensitivity needs L^{-1}
  CHECK(std::isfinite(mm.input.inverse_return_difference.sigma));
  CHECK(mg::sigma_sensitivity(r.vehicle, r.G, mm.input.inverse_return_difference, mg::LoopPoint::input,
                              mg::ReturnMatrix::inverse_return_difference).status == Status::singular);
}

TEST_CASE("MIMO guaranteed margins: inverting (6.36)/(6.37), and they hold") {
  // closed forms
  const auto a = mg::margins_from_return_difference(0.5);
  CHECK_THAT(a.gm_upper_db, ase_test::WithinRel(20 * std::log10(2.0), 1e-14));
  CHECK_THAT(a.gm_lower_db, ase_test::WithinRel(20 * std::log10(1 / 1.5), 1e-14));
  CHECK_THAT(a.pm_deg, ase_test::WithinRel(2 * std::asin(0.25) * 180 / M_PI, 1e-14));
  const auto b = mg::margins_from_inverse_return_difference(0.5);
  CHECK_THAT(b.gm_upper_db, ase_test::WithinRel(20 * std::log10(1.5), 1e-14));
  CHECK_THAT(b.gm_lower_db, ase_test::WithinRel(20 * std::log10(0.5), 1e-14));
  CHECK(mg::margins_from_return_difference(1.5).gm_upper_db == std::numeric_limits<double>::infinity());
  CHECK(mg::margins_from_inverse_return_difference(1.5).gm_lower_db == -std::numeric_limits<double>::infinity());
  CHECK(mg::margins_from_return_difference(2.5).pm_deg == 180.0);
  // the guaranteed input margins hold for simultaneous gain and phase changes at all inputs
  const auto r = ase_test::random_loop(8, 2, 2, 42);
  const auto mm = mg::mimo_margins(r.vehicle, r.G);
  REQUIRE(mm.status == Status::ok);
  const mg::GuaranteedMargins& g = mm.input.combined;
  const double gu = std::isfinite(g.gm_upper_db) ? std::pow(10.0, g.gm_upper_db / 20) : 1e3;
  const double gl = std::pow(10.0, g.gm_lower_db / 20);
  const double ph = g.pm_deg * M_PI / 180;
  for (double f : {0.999 * gu, 1.001 * gl})
    for (double f2 : {0.999 * gu, 1.001 * gl}) {
      Eigen::MatrixXd Li = Eigen::Vector2d(f, f2).asDiagonal();
      const auto cl = mg::closed_loop_matrix(r.vehicle, Eigen::MatrixXd(Li * r.G));
      REQUIRE(cl.status == Status::ok);
      CHECK(mg::spectral_abscissa(cl.A) < 0);
    }
  for (double p1 : {-0.999 * ph, 0.999 * ph})
    for (double p2 : {-0.999 * ph, 0.999 * ph}) {
      Eigen::MatrixXcd Li = Eigen::Vector2cd(std::exp(cd(0, p1)), std::exp(cd(0, p2))).asDiagonal();
      const auto cl = mg::closed_loop_matrix(r.vehicle, Eigen::MatrixXcd(Li * r.G.cast<cd>()));
      REQUIRE(cl.status == Status::ok);
      CHECK(mg::spectral_abscissa(cl.A) < 0);
    }
  // on a SISO loop the guaranteed margins never exceed the true SISO margins
  StateSpace<double> v;
  v.A.resize(3, 3);
  v.A << 0, 1, 0, 0, 0, 1, -1, -3, -3;
  v.B = Eigen::Vector3d(0, 0, 1);
  v.C = Eigen::RowVector3d(1, 0, 0);
  v.D = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::MatrixXd G = Eigen::MatrixXd::Constant(1, 1, -2.0);
  const auto s = mg::siso_margins(v, G, 0, 0);
  const auto mi = mg::mimo_margins(v, G);
  CHECK(mi.input.combined.gm_upper_db <= s.gm_upper_db);
  CHECK(mi.input.combined.pm_deg <= s.pm_upper_deg);
  // SISO: sigma(I - L) is the distance of the Nyquist curve from +1
  CHECK_THAT(mi.input.return_difference.sigma, ase_test::WithinRel(mi.output.return_difference.sigma, 1e-10));
}

TEST_CASE("MIMO sensitivity (6.38): analytic vs dual vs central differences") {
  const auto r = ase_test::random_loop(7, 2, 2, 43);
  std::mt19937 gen(7);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::vector<mg::VehicleDerivative> dv(2);
  for (auto& d : dv) {
    d.dA = Eigen::MatrixXd::Zero(7, 7).unaryExpr([&](double) { return N01(gen); });
    d.dB = Eigen::MatrixXd::Zero(7, 2).unaryExpr([&](double) { return N01(gen); });
    d.dC = Eigen::MatrixXd::Zero(2, 7).unaryExpr([&](double) { return N01(gen); });
    d.dD = Eigen::MatrixXd::Zero(2, 2).unaryExpr([&](double) { return 0.1 * N01(gen); });
  }
  const auto mm = mg::mimo_margins(r.vehicle, r.G);
  REQUIRE(mm.status == Status::ok);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
  for (int c = 0; c < 4; ++c) x0(2 + c) = r.G(c % 2, c / 2);
  double worst_dual = 0, worst_fd = 0;
  for (mg::LoopPoint pt : {mg::LoopPoint::input, mg::LoopPoint::output})
    for (mg::ReturnMatrix wh : {mg::ReturnMatrix::return_difference, mg::ReturnMatrix::inverse_return_difference}) {
      const mg::MimoPointMargins& m = pt == mg::LoopPoint::input ? mm.input : mm.output;
      const mg::SigmaMinimum& s = wh == mg::ReturnMatrix::return_difference ? m.return_difference
                                                                             : m.inverse_return_difference;
      const auto sens = mg::sigma_sensitivity(r.vehicle, r.G, s, pt, wh, dv);
      REQUIRE(sens.status == Status::ok);
      Eigen::MatrixXd J(1, 6);
      J.leftCols(2) = sens.dv.transpose();
      J.rightCols(4) = Eigen::Map<const Eigen::RowVectorXd>(sens.dG.data(), 4);
      const auto f = [&](const auto& x) {
        using S = typename std::decay_t<decltype(x)>::Scalar;
        StateSpace<S> v;
        v.A = r.vehicle.A.cast<S>() + dv[0].dA.cast<S>() * x(0) + dv[1].dA.cast<S>() * x(1);
        v.B = r.vehicle.B.cast<S>() + dv[0].dB.cast<S>() * x(0) + dv[1].dB.cast<S>() * x(1);
        v.C = r.vehicle.C.cast<S>() + dv[0].dC.cast<S>() * x(0) + dv[1].dC.cast<S>() * x(1);
        v.D = r.vehicle.D.cast<S>() + dv[0].dD.cast<S>() * x(0) + dv[1].dD.cast<S>() * x(1);
        Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> G(2, 2);
        G << x(2), x(4), x(3), x(5);
        if constexpr (std::is_same_v<S, double>) {
          // central differences: the full minimization, re-located at each step
          const auto mp = mg::mimo_margins(v, G);
          const mg::MimoPointMargins& q = pt == mg::LoopPoint::input ? mp.input : mp.output;
          return wh == mg::ReturnMatrix::return_difference ? q.return_difference.sigma
                                                           : q.inverse_return_difference.sigma;
        } else {
          return mg::sigma_at(v, G, s, pt, wh);
        }
      };
      ase::testing::DerivativeCheckOptions o;
      o.rel_tol_fd = 1e-5;
      const auto chk = ase::testing::check_derivatives(f, x0, J, o);
      INFO(chk.report);
      CHECK(chk.ok());
      worst_dual = std::max(worst_dual, chk.err_dual);
      worst_fd = std::max(worst_fd, chk.err_fd);
    }
  std::cout << "[margins] MIMO sensitivities: max rel err dual " << worst_dual << ", central " << worst_fd << "\n";
}

TEST_CASE("MIMO: unstable and bad input") {
  const auto r = ase_test::random_loop(6, 2, 2, 44);
  const auto m = mg::mimo_margins(r.vehicle, Eigen::MatrixXd(r.G * 1e4));
  if (mg::spectral_abscissa(mg::closed_loop_matrix(r.vehicle, Eigen::MatrixXd(r.G * 1e4)).A) >= 0)
    CHECK(m.status == Status::unstable);
  REQUIRE_THROWS_WITH(mg::mimo_margins(r.vehicle, Eigen::MatrixXd::Ones(3, 2)), ASE_CONTAINS("argument 'Gv'"));
  mg::MimoOptions o;
  o.omega = Eigen::Vector2d(2.0, 1.0);
  REQUIRE_THROWS_WITH(mg::mimo_margins(r.vehicle, r.G, o), ASE_CONTAINS("opt.omega"));
}

TEST_CASE("MIMO: a D G = I loop is ill_posed, nothing computed", "[margins][closed_loop]") {
  StateSpace<double> v;
  v.A = -Eigen::MatrixXd::Identity(2, 2);
  v.B = Eigen::MatrixXd::Identity(2, 2);
  v.C = Eigen::MatrixXd::Identity(2, 2);
  v.D = Eigen::MatrixXd::Identity(2, 2);  // unit feed-through
  const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2);  // feedback gain 1: I - D G = 0
  const auto mm = mg::mimo_margins(v, G);
  CHECK(mm.status == Status::ill_posed);
  CHECK_FALSE(mm.message.empty());
  CHECK(mm.input.return_difference.u.size() == 0);  // not computed
}
