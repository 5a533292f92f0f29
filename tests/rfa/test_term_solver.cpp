// Tests of the term solver (the least-squares kernel of (3.8)) on ill-conditioned tables:
// nearly dependent lag terms (a near-duplicate pair of lag roots), up to 10 lags, reduced
// frequencies to k = 10.
#include <ase/models/synthetic.hpp>
#include <ase/rfa.hpp>

#include <cmath>

#include "support/catch.hpp"

namespace rfa = ase::rfa;
namespace models = ase::models;

namespace test_term_solver {
/// n reduced frequencies in [0, kmax], quadratically spaced.
inline Eigen::VectorXd reduced_frequencies(int n, double kmax) {
  Eigen::VectorXd k(n);
  for (int i = 0; i < n; ++i) k(i) = kmax * double(i * i) / double((n - 1) * (n - 1));
  return k;
}
/// `lags` roots log-spaced in [-10, -0.1], the second moved to the first times (1 + gap).
inline Eigen::VectorXd clustered_roots(int lags, double gap) {
  Eigen::VectorXd r(lags);
  for (int n = 0; n < lags; ++n) r(n) = -0.1 * std::pow(10.0, 2.0 * n / (lags - 1));
  r(1) = r(0) * (1 + gap);
  return r;
}
/// Exact minimum-state data (3 modes, a control and a gust column, 2 load rows) on those roots.
inline models::SyntheticModel clustered(int lags, double gap) {
  models::SyntheticOptions so;
  so.nh = 3; so.nc = 1; so.ng = 1; so.nl = 2;
  so.roots = clustered_roots(lags, gap);
  so.seed = 3;
  return models::synthetic_rational(so, reduced_frequencies(30, 10.0));
}
/// sqrt(sum_l |Q~ - Q|^2 / sum_l |Q|^2) over rows r0 .. r0 + nr - 1, on the table.
inline double relative_misfit(const rfa::FitResult<double>& r, const ase::AeroTable& t, Eigen::Index r0,
                              Eigen::Index nr) {
  double e = 0, q = 0;
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    const Eigen::MatrixXcd f = r.evaluate({0.0, t.k(l)});
    e += (f - t.Q[std::size_t(l)]).middleRows(r0, nr).squaredNorm();
    q += t.Q[std::size_t(l)].middleRows(r0, nr).squaredNorm();
  }
  return std::sqrt(e / q);
}
}  // namespace test_term_solver

TEST_CASE("term solver: rank-deficient load rows on nearly dependent lag terms, minimum-norm solve", "[term_solver]") {
  // Roger's fit of minimum-state data: each root's lag matrix has rank one, so the lag part of
  // E does not determine the load rows' D_L (rank-deficient: the minimum-norm solve). The
  // near-duplicate roots make the remaining columns nearly dependent; the data are exact, so
  // the load rows are reproduced to the accuracy the equations allow. The normal matrix
  // squares their condition number: its eigendecomposition, the former solve, left
  // 3.5e-10 .. 5.9e-9 (gap 1e-3) and 2.6e-9 .. 5.3e-8 (gap 1e-4) of the load rows' data.
  struct Case { int lags; double gap, tol; };
  for (const Case c : {Case{4, 1e-3, 1e-11}, Case{6, 1e-3, 1e-11}, Case{10, 1e-3, 1e-10},
                       Case{4, 1e-4, 1e-10}, Case{6, 1e-4, 1e-10}, Case{10, 1e-4, 1e-9}}) {
    CAPTURE(c.lags, c.gap);
    const models::SyntheticModel m = test_term_solver::clustered(c.lags, c.gap);
    rfa::FitOptions o;
    o.roots = m.roots;
    const rfa::FitResult<double> r = rfa::Fitter<double, rfa::Roger>(o).fit(m.table);
    REQUIRE(r.status == ase::Status::ok);
    CHECK_THAT(r.message, ASE_CONTAINS("rank-deficient"));
    CHECK(test_term_solver::relative_misfit(r, m.table, 0, 3) < 1e-10);
    CHECK(test_term_solver::relative_misfit(r, m.table, 3, 2) < c.tol);
    CHECK(r.approximation.D.bottomRows(2).allFinite());
  }
}

TEST_CASE("term solver: minimum-state start on nearly dependent lag terms", "[term_solver]") {
  // The start D (leading left singular vectors of the Roger lag matrices, by an SVD of each
  // lag matrix) on exact data: one D->E->D iteration reproduces the data to what the Roger
  // fit of the start resolves (the same numbers as the former eigendecomposition of L L^T).
  struct Case { int lags; double gap, tol; };
  for (const Case c : {Case{4, 1e-3, 1e-9}, Case{10, 1e-3, 1e-7}, Case{4, 1e-4, 1e-7}}) {
    CAPTURE(c.lags, c.gap);
    const models::SyntheticModel m = test_term_solver::clustered(c.lags, c.gap);
    rfa::FitOptions o;
    o.roots = m.roots;
    rfa::MinimumStateOptions ms;
    ms.max_iterations = 1;
    const rfa::FitResult<double> r = rfa::Fitter<double, rfa::MinimumState<>>(o, rfa::MinimumState<>(ms)).fit(m.table);
    CHECK(r.iterations == 1);
    CHECK(test_term_solver::relative_misfit(r, m.table, 0, 3) < c.tol);
    CHECK(test_term_solver::relative_misfit(r, m.table, 3, 2) < 10 * c.tol);
  }
}
