// Tests of ase/rfa/term_solver.hpp, the least-squares kernel of (3.8): the reduced solve
// (3.13)-(3.16) against the dense normal equations (3.9), its cached blocks, and ill-conditioned
// tables (nearly dependent lag terms: a near-duplicate pair of lag roots, up to 10 lags,
// reduced frequencies to k = 10).
#include <ase/models/synthetic.hpp>
#include <ase/rfa.hpp>

#include <cmath>

#include "rfa/rfa_fixtures.hpp"
#include "support/catch.hpp"

namespace rfa = ase::rfa;
namespace models = ase::models;
using ase_test::WithinRel;
using ase_test::max_rel_diff;
using ase_test::perturbed;
using ase_test::table_k;

namespace test_term_solver {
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
  return models::synthetic_rational(so, ase_test::table_k(30, 10.0));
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

TEST_CASE("fitter: reduced solve (3.13)-(3.16) equals the dense normal equations", "[fitter]") {
  const ase::AeroTable t = perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state, 4, 1, 1, 1).table, 0.05);
  rfa::FitOptions o;
  rfa::MinimumStateOptions ms;
  ms.max_iterations = 6;
  o.constraints.default_set = rfa::TermConstraint{true, rfa::ImagRule::free, 0.0, rfa::RealRule::free, 0.0};
  o.constraints.columns[1] = rfa::TermConstraint{true, rfa::ImagRule::match, 0.0, rfa::RealRule::match, t.k(9)};
  o.constraints.terms[{2, 3}] = rfa::TermConstraint{false, rfa::ImagRule::zero, 0.0, rfa::RealRule::zero, 0.0};
  const Eigen::VectorXd g = rfa::default_roots(4, t.k.maxCoeff());
  const rfa::FitResult<double> red = rfa::fit_minimum_state(t, g, o, ms);
  ms.solver = rfa::Solver::dense;
  const rfa::FitResult<double> den = rfa::fit_minimum_state(t, g, o, ms);
  REQUIRE(red.history.size() == den.history.size());
  for (std::size_t i = 0; i < red.history.size(); ++i)
    CHECK_THAT(red.history[i], WithinRel(den.history[i], 1e-10));
  CHECK(max_rel_diff(red.approximation.A0, den.approximation.A0) < 1e-10);
  CHECK(max_rel_diff(red.approximation.A1, den.approximation.A1) < 1e-10);
  CHECK(max_rel_diff(red.approximation.A2, den.approximation.A2) < 1e-10);
  CHECK(max_rel_diff(red.approximation.D, den.approximation.D) < 1e-10);
  CHECK(max_rel_diff(red.approximation.E, den.approximation.E) < 1e-10);
  // the D-E iteration never increases the error
  for (std::size_t i = 1; i < red.history.size(); ++i) CHECK(red.history[i] <= red.history[i - 1] * (1 + 1e-12));
}


namespace test_term_solver_cache {
// One E step (3.11) and one D step (3.12) through a TermSolver, as MinimumState::run does.
template <int NL>
void sweep(rfa::detail::TermSolver<double, NL>& ts, const ase::AeroTable& t, rfa::Solver s,
           Eigen::MatrixXd& A0, Eigen::MatrixXd& A1, Eigen::MatrixXd& A2, Eigen::MatrixXd& D,
           Eigen::MatrixXd& E) {
  const Eigen::Index nh = t.nh, nc = t.cols();
  std::vector<rfa::detail::Term> rows(static_cast<std::size_t>(nc)), cols(static_cast<std::size_t>(nh));
  Eigen::Matrix<double, NL, 1> x(D.cols());
  const Eigen::Matrix<double, NL, Eigen::Dynamic> PD = D.transpose();
  for (Eigen::Index j = 0; j < nc; ++j) {
    for (Eigen::Index i = 0; i < nh; ++i) cols[std::size_t(i)] = rfa::detail::Term{i, j};
    REQUIRE(ts.solve(s, cols, PD, x, A0, A1, A2) == ase::Status::ok);
    E.col(j) = x;
  }
  const Eigen::Matrix<double, NL, Eigen::Dynamic> PE = E;
  for (Eigen::Index i = 0; i < nh; ++i) {
    for (Eigen::Index j = 0; j < nc; ++j) rows[std::size_t(j)] = rfa::detail::Term{i, j};
    REQUIRE(ts.solve(s, rows, PE, x, A0, A1, A2) == ase::Status::ok);
    D.row(i) = x.transpose();
  }
}

struct State {
  Eigen::MatrixXd A0, A1, A2, D, E;
};

// `cache`: -1 no cache, otherwise the number of cached terms
template <int NL>
State run(const ase::AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
          const rfa::ConstraintGrid& g, const Eigen::VectorXd& roots, rfa::Solver s,
          Eigen::Index cache) {
  const Eigen::Matrix<double, NL, 1> r = roots;
  rfa::detail::TermSolver<double, NL> ts(t, W, g, r);
  if (cache >= 0) ts.cache_terms(cache);
  State st;
  st.A0 = Eigen::MatrixXd::Zero(t.rows(), t.cols());
  st.A1 = st.A0;
  st.A2 = st.A0;
  st.D = Eigen::MatrixXd::Zero(t.nh, roots.size());
  for (Eigen::Index i = 0; i < t.nh; ++i)
    for (Eigen::Index n = 0; n < roots.size(); ++n) st.D(i, n) = std::cos(0.9 * double(i + 1) * double(n + 1)) + 0.5;
  st.E = Eigen::MatrixXd::Zero(roots.size(), t.cols());
  for (int it = 0; it < 3; ++it) sweep<NL>(ts, t, s, st.A0, st.A1, st.A2, st.D, st.E);
  return st;
}
}  // namespace test_term_solver_cache

TEST_CASE("fitter: cached per-term blocks of the reduced solve equal rebuilt blocks and the dense path",
          "[fitter]") {
  using namespace test_term_solver_cache;
  const ase::AeroTable t = perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state, 5, 1, 1, 0).table, 0.05);
  // weights that differ per term and per k, one term without weight at one k
  std::vector<Eigen::MatrixXd> W(static_cast<std::size_t>(t.size()));
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    W[std::size_t(l)] = Eigen::MatrixXd::Constant(t.rows(), t.cols(), 1.0);
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i)
        W[std::size_t(l)](i, j) = 0.5 + 0.1 * double((i + 2 * j + 3 * l) % 7);
  }
  W[4](1, 2) = 0.0;
  rfa::ConstraintOptions co;
  co.default_set = rfa::TermConstraint{true, rfa::ImagRule::free, 0.0, rfa::RealRule::free, 0.0};
  co.columns[1] = rfa::TermConstraint{true, rfa::ImagRule::match, 0.0, rfa::RealRule::match, t.k(9)};
  co.terms[{2, 3}] = rfa::TermConstraint{false, rfa::ImagRule::zero, 0.0, rfa::RealRule::zero, 0.0};
  const rfa::ConstraintGrid g = rfa::resolve_constraints("test", t, rfa::TermConstraint{}, co);
  const Eigen::VectorXd roots = rfa::default_roots(4, t.k.maxCoeff());
  const Eigen::Index nterms = t.nh * t.cols();
  const State dense = run<Eigen::Dynamic>(t, W, g, roots, rfa::Solver::dense, -1);
  const State none = run<Eigen::Dynamic>(t, W, g, roots, rfa::Solver::reduced, -1);
  const State all = run<Eigen::Dynamic>(t, W, g, roots, rfa::Solver::reduced, nterms);
  const State part = run<Eigen::Dynamic>(t, W, g, roots, rfa::Solver::reduced, nterms / 2 + 1);
  const State fixed = run<4>(t, W, g, roots, rfa::Solver::reduced, nterms);
  // the same arithmetic whether a block is kept or rebuilt: identical results
  for (const State* s : {&all, &part}) {
    CHECK(s->A0 == none.A0);
    CHECK(s->A1 == none.A1);
    CHECK(s->A2 == none.A2);
    CHECK(s->D == none.D);
    CHECK(s->E == none.E);
  }
  // fixed lag count and the dense normal equations (3.9): equal to round-off
  for (const State* s : {&fixed, &dense}) {
    CHECK(max_rel_diff(s->A0, none.A0) < 1e-10);
    CHECK(max_rel_diff(s->A1, none.A1) < 1e-10);
    CHECK(max_rel_diff(s->A2, none.A2) < 1e-10);
    CHECK(max_rel_diff(s->D, none.D) < 1e-10);
    CHECK(max_rel_diff(s->E, none.E) < 1e-10);
  }
  CHECK(none.E.cwiseAbs().maxCoeff() > 1e-3);  // the sweeps did something
}
