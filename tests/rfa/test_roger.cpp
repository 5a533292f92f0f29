// Tests of ase/rfa/roger.hpp: Roger's method (3.3)-(3.4), (3.10) against synthetic Roger data
// and a direct least-squares solve.
#include <ase/models/synthetic.hpp>
#include <ase/rfa/fitter.hpp>

#include <Eigen/QR>

#include "rfa/rfa_fixtures.hpp"
#include "support/catch.hpp"

namespace rfa = ase::rfa;
namespace models = ase::models;
using ase_test::WithinAbs;
using ase_test::max_rel_diff;
using ase_test::perturbed;

TEST_CASE("fitter: Roger recovers synthetic Roger data exactly and casts by (3.4)", "[fitter]") {
  const models::SyntheticModel m = ase_test::synthetic(models::SyntheticForm::roger);
  const rfa::FitResult<double> r = rfa::fit_roger(m.table, m.roots);
  CHECK(r.status == ase::Status::ok);
  CHECK(r.relative_error < 1e-9);
  CHECK(r.aero_states() == 12);  // n_l x n_h
  CHECK(max_rel_diff(r.approximation.E, m.truth.E) < 1e-9);
  CHECK(max_rel_diff(r.approximation.D, m.truth.D) < 1e-9);  // D_h = [I I I I], D_L fitted
  CHECK(r.approximation.R == m.truth.R);
}

TEST_CASE("fitter: Roger equals a direct least-squares solve of (3.10)", "[fitter]") {
  const ase::AeroTable t = perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state).table, 0.05);
  const Eigen::VectorXd g = rfa::default_roots(3, t.k.maxCoeff());
  rfa::FitOptions o;
  o.fit_loads = false;
  const rfa::FitResult<double> r = rfa::fit_roger(t, g, o);
  REQUIRE(r.status == ase::Status::ok);
  for (Eigen::Index j = 0; j < t.cols(); ++j)
    for (Eigen::Index i = 0; i < t.nh; ++i) {
      const bool gust = j >= t.nh + t.nc;  // A2 = 0 by default on gust columns
      const Eigen::Index nu = gust ? 5 : 6;
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * t.size(), nu);
      Eigen::VectorXd b(2 * t.size());
      for (Eigen::Index l = 0; l < t.size(); ++l) {
        const double k = t.k(l);
        A(2 * l, 0) = 1;
        A(2 * l + 1, 1) = k;
        Eigen::Index c = 2;
        if (!gust) A(2 * l, c++) = -k * k;
        for (Eigen::Index n = 0; n < 3; ++n) {
          const double gam = -g(n);
          A(2 * l, c + n) = k * k / (k * k + gam * gam);
          A(2 * l + 1, c + n) = k * gam / (k * k + gam * gam);
        }
        b(2 * l) = t.Q[std::size_t(l)](i, j).real();
        b(2 * l + 1) = t.Q[std::size_t(l)](i, j).imag();
      }
      const Eigen::VectorXd x = A.householderQr().solve(b);
      CHECK_THAT(r.approximation.A0(i, j), WithinAbs(x(0), 1e-11));
      CHECK_THAT(r.approximation.A1(i, j), WithinAbs(x(1), 1e-11));
      if (!gust) CHECK_THAT(r.approximation.A2(i, j), WithinAbs(x(2), 1e-11));
      for (Eigen::Index n = 0; n < 3; ++n)
        CHECK_THAT(r.approximation.E(n * t.nh + i, j), WithinAbs(x(nu - 3 + n), 1e-10));
    }
}
