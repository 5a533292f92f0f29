// Tests of ase/rfa/options.hpp: default roots, root validation, the result's accessors and
// its weighted error (3.7).
#include <ase/models/synthetic.hpp>
#include <ase/rfa/fitter.hpp>

#include "rfa/rfa_fixtures.hpp"
#include "support/catch.hpp"

namespace rfa = ase::rfa;
namespace models = ase::models;
using ase_test::WithinRel;
using ase_test::perturbed;

TEST_CASE("fitter: default roots, root validation and result accessors", "[fitter]") {
  const Eigen::VectorXd r = rfa::default_roots(4, 2.0);
  for (int n = 1; n <= 4; ++n) CHECK_THAT(r(n - 1), WithinRel(-1.7 * 2.0 * (n / 5.0) * (n / 5.0), 1e-15));
  const models::SyntheticModel m = ase_test::synthetic(models::SyntheticForm::minimum_state);
  rfa::FitOptions o;
  o.lag_count = 5;
  const rfa::FitResult<double> f = rfa::Fitter<double>(o).fit(m.table);
  CHECK(f.lag_roots.size() == 5);
  CHECK(f.lag_roots == rfa::default_roots(5, m.table.k.maxCoeff()));
  CHECK(f.error_per_term.rows() == 5);
  CHECK(f.error_per_term.cols() == 5);
  CHECK(f.error_per_k.size() == 14);
  CHECK_THAT(f.error_per_k.norm(), WithinRel(f.error, 1e-12));
  CHECK_THAT(f.error_per_term.norm(), WithinRel(f.error, 1e-12));
  CHECK(f.error_h <= f.error);
  CHECK(!f.history.empty());
  const rfa::FitResult<double> f2 = rfa::fit_minimum_state(m.table, Eigen::Index(5));
  CHECK_THAT(f2.error, WithinRel(f.error, 1e-12));
}


TEST_CASE("fitter: the reported error (3.7) equals the weighted misfit of evaluate(p) at p = ik",
          "[fitter]") {
  const ase::AeroTable t = perturbed(ase_test::synthetic(models::SyntheticForm::minimum_state, 4, 1, 1, 2).table, 0.05);
  rfa::FitOptions o;
  rfa::MinimumStateOptions ms;
  ms.max_iterations = 5;
  using Fit = rfa::Fitter<double, rfa::MinimumState<>, rfa::NormalizationWeighting>;
  const rfa::FitResult<double> r = Fit(o, rfa::MinimumState<>(ms)).fit(t, rfa::default_roots(3, t.k.maxCoeff()));
  const std::vector<Eigen::MatrixXd> W = rfa::NormalizationWeighting{}.weights(t);
  double e2 = 0, eh2 = 0;
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    const Eigen::MatrixXcd q = r.evaluate({0.0, t.k(l)});
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i) {
        const double v = std::pow(W[std::size_t(l)](i, j) * std::abs(q(i, j) - t.Q[std::size_t(l)](i, j)), 2);
        e2 += v;
        if (i < t.nh) eh2 += v;
      }
  }
  CHECK(r.error > 1e-4);
  CHECK_THAT(r.error, WithinRel(std::sqrt(e2), 1e-12));
  CHECK_THAT(r.error_h, WithinRel(std::sqrt(eh2), 1e-12));
}
