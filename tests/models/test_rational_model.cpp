// Tests of ase/models/rational_model.hpp: the structure (SPD, exact frequencies), the
// table equals the exact approximation, the divergence pressures are exact, the state
// space of chapter 4 is exact (its roots solve the Laplace-domain determinant), and a
// Roger fit with the true lag roots reproduces the table to round-off.
#include "support/catch.hpp"

#include <cmath>
#include <complex>

#include <Eigen/Dense>

#include "ase/models/rational_model.hpp"
#include "ase/rfa/fitter.hpp"
#include "ase/statespace/plant.hpp"

using cd = std::complex<double>;
namespace md = ase::models;

TEST_CASE("rational_model: structure, table, exact divergence pressures", "[models][rational]") {
  for (const Eigen::Index n : {4, 8, 16, 40}) {
    CAPTURE(n);
    md::RationalModelOptions o;
    o.modes = n;
    o.seed = 3;
    const md::RationalModel m = md::rational_model(o);
    const auto& s = m.model.structure;
    // M SPD, K SPD, generalized eigenvalues the requested frequencies² (1..20 geometric)
    CHECK(Eigen::LLT<Eigen::MatrixXd>(s.Mhh).info() == Eigen::Success);
    CHECK(Eigen::LLT<Eigen::MatrixXd>(s.Khh).info() == Eigen::Success);
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ge(s.Khh, s.Mhh);
    for (Eigen::Index i = 0; i < n; ++i)
      CHECK_THAT(std::sqrt(ge.eigenvalues()(i)), ase_test::WithinRel(m.frequencies(i), 1e-10));
    CHECK(m.frequencies(0) == 1.0);
    CHECK_THAT(m.frequencies(n - 1), ase_test::WithinRel(20.0, 1e-14));
    // the table: k = 0 and 19 k from 0.01 to 2; Q(ik) by its definition, term by term
    const ase::AeroTable& t = m.model.table;
    REQUIRE(t.k.size() == 20);
    CHECK(t.k(0) == 0.0);
    CHECK_THAT(t.k(1), ase_test::WithinRel(0.01, 1e-14));
    CHECK_THAT(t.k(19), ase_test::WithinRel(2.0, 1e-14));
    const auto& a = m.approximation;
    for (Eigen::Index l = 0; l < t.k.size(); ++l) {
      const cd ik(0.0, t.k(l));
      Eigen::MatrixXcd q = a.A0 + ik * a.A1 + ik * ik * a.A2;
      for (Eigen::Index j = 0; j < a.R.size(); ++j)
        q += (ik / (ik - m.lag_roots(j))) * a.D.col(j) * a.E.row(j);
      CHECK((q - t.Q[size_t(l)]).norm() <= 1e-14 * q.norm());
    }
    // det(K + q Q(0)) = 0 at each q_j: the smallest singular value at round-off, and the
    // generalized eigenvalues of (K, -Q(0)) hold the q_j (independent of the construction)
    const Eigen::MatrixXd Q0 = t.Q[0].real();
    REQUIRE(m.divergence_pressures.size() == 2);
    for (Eigen::Index j = 0; j < 2; ++j) {
      CHECK_THAT(m.divergence_speeds(j), ase_test::WithinRel(std::sqrt(2.0 * m.divergence_pressures(j) / o.density), 1e-15));
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(s.Khh + m.divergence_pressures(j) * Q0);
      CHECK(svd.singularValues()(n - 1) <= 1e-12 * svd.singularValues()(0));
    }
    const Eigen::VectorXcd mu = Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(
                                    (-Q0).partialPivLu().solve(s.Khh).cast<cd>())
                                    .eigenvalues();
    int positive = 0;
    for (const cd x : mu)
      if (std::abs(x.imag()) < 1e-8 * std::abs(x) && x.real() > 0) ++positive;
    CHECK(positive == 2);
  }
}

TEST_CASE("rational_model: aeroelastic_plant() of the approximation is the exact state space",
          "[models][rational]") {
  md::RationalModelOptions o;
  o.modes = 8;
  const md::RationalModel m = md::rational_model(o);
  const auto& s = m.model.structure;
  for (const double V : {5.0, 20.0, 35.0}) {
    ase::FlightCondition fc;
    fc.velocity = V;
    fc.density = o.density;
    fc.semichord = o.semichord;
    const auto plant = ase::statespace::aeroelastic_plant(s, m.approximation, fc);
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(plant.ss.A, false).eigenvalues();
    REQUIRE(ev.size() == 2 * 8 + 2);
    const double q = 0.5 * o.density * V * V;
    for (const cd lam : ev) {
      // every eigenvalue, those of the lag states too, is a root of det(M λ² + K + q Q(λ b/V))
      const cd pb = lam * o.semichord / V;
      const Eigen::MatrixXcd F = lam * lam * s.Mhh.cast<cd>() + s.Khh.cast<cd>() + q * m.approximation.evaluate(pb);
      const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(F);
      CAPTURE(V, lam);
      CHECK(svd.singularValues()(7) <= 1e-10 * svd.singularValues()(0));
    }
  }
}

TEST_CASE("rational_model: a Roger fit with the true lag roots reproduces the table to round-off; bad options",
          "[models][rational]") {
  md::RationalModelOptions o;
  o.modes = 6;
  const md::RationalModel m = md::rational_model(o);
  const ase::rfa::FitResult<double> f = ase::rfa::fit_roger(m.model.table, m.lag_roots);
  REQUIRE(f.status == ase::Status::ok);
  CHECK(f.relative_error < 1e-13);
  for (Eigen::Index l = 0; l < m.model.table.k.size(); ++l) {
    const Eigen::MatrixXcd e = m.model.table.Q[size_t(l)];
    CHECK((f.evaluate(cd(0.0, m.model.table.k(l))) - e).norm() <= 1e-13 * e.norm());
  }
  md::RationalModelOptions bad = o;
  bad.modes = 0;
  REQUIRE_THROWS_WITH(md::rational_model(bad), ASE_CONTAINS("argument 'modes'"));
  bad = o;
  bad.lag_roots = Eigen::Vector2d(-0.2, 0.1);
  REQUIRE_THROWS_WITH(md::rational_model(bad), ASE_CONTAINS("argument 'lag_roots'"));
  bad = o;
  bad.divergence_speeds = Eigen::Vector2d(30.0, 20.0);
  REQUIRE_THROWS_WITH(md::rational_model(bad), ASE_CONTAINS("divergence_speeds"));
  // deterministic for a seed
  CHECK((md::rational_model(o).approximation.A0 - m.approximation.A0).norm() == 0.0);
}
