// Tests of ase/design/evaluate.hpp: every constraint kind's values and Jacobian checked
// three ways (analytic sensitivities, dual numbers through the frozen re-evaluation,
// central differences of the whole evaluation) at the baseline, at random designs and near
// active constraints; non-smooth points (a coalescence of natural frequencies, two flutter
// roots that tie) reported as such; bad input refused or reported with a status.
#include <ase/design.hpp>
#include <ase/testing/derivatives.hpp>

#include <iostream>
#include <random>

#include "design/design_models.hpp"
#include "support/catch.hpp"

namespace ds = ase::design;
using ase::Status;

namespace test_evaluate {

struct RowErrors {
  double dual = 0.0, central = 0.0;  ///< worst relative errors over the smooth rows
  int checked = 0, skipped = 0;
  std::string report;
};

/// The three-way check of one evaluation: per row, |analytic - dual| and |analytic - central|
/// relative to the row's largest derivative (rows that are not smooth are skipped and counted).
RowErrors three_way(const ds::DesignProblem& p, const ds::Context& c, const Eigen::VectorXd& v, double step = 1e-5) {
  const ds::Evaluation at = ds::evaluate(p, c, v);
  REQUIRE(at.status != Status::singular);
  auto f = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    if constexpr (std::is_same_v<S, double>) {
      ds::EvaluateOptions o;
      o.gradients = false;
      return Eigen::VectorXd(ds::evaluate(p, c, x, o).values());
    } else {
      return ds::row_values<S>(p, c, at, x);
    }
  };
  ase::testing::DerivativeCheckOptions opt;
  opt.step = step;
  const ase::testing::DerivativeCheck chk = ase::testing::check_derivatives(f, v, at.jacobian(), opt);
  RowErrors out;
  std::ostringstream os;
  for (size_t r = 0; r < at.rows.size(); ++r) {
    const ds::Row& row = at.rows[r];
    const Eigen::Index k = Eigen::Index(r);
    if (row.smoothness != ds::Smoothness::smooth || row.status != Status::ok) {
      ++out.skipped;
      os << row.label << ": " << ds::to_string(row.smoothness) << " " << ase::to_string(row.status) << "\n";
      continue;
    }
    const double scale = std::max({chk.analytic.row(k).cwiseAbs().maxCoeff(), chk.central.row(k).cwiseAbs().maxCoeff(), 1e-10});
    const double ed = (chk.analytic.row(k) - chk.dual.row(k)).cwiseAbs().maxCoeff() / scale;
    const double ec = (chk.analytic.row(k) - chk.central.row(k)).cwiseAbs().maxCoeff() / scale;
    os << row.label << ": g " << row.value << ", analytic [" << chk.analytic.row(k) << "], dual err " << ed
       << ", central err " << ec << "\n";
    out.dual = std::max(out.dual, ed);
    out.central = std::max(out.central, ec);
    ++out.checked;
  }
  out.report = os.str();
  return out;
}

ds::Context context(const ds::DesignProblem& p) { return ds::prepare(p, ds::baseline_fit(p)); }

}  // namespace test_evaluate

TEST_CASE("design: every constraint kind, three ways, at the baseline and at random designs", "[design][dual]") {
  const ds::DesignProblem p = design_models::section_design();
  const ds::Context c = test_evaluate::context(p);
  std::mt19937 gen(7);
  std::vector<Eigen::VectorXd> designs = {ds::initial_design(p)};
  for (int t = 0; t < 2; ++t) {
    Eigen::VectorXd v(3);
    for (Eigen::Index i = 0; i < 3; ++i) {
      const ds::Variable& x = p.variables[size_t(i)];
      // inside the bounds, away from the ends where the closed loop may lose stability
      std::uniform_real_distribution<double> u(x.initial - 0.3 * (x.initial - x.lower), x.initial + 0.3 * (x.upper - x.initial));
      v(i) = u(gen);
    }
    designs.push_back(v);
  }
  for (const Eigen::VectorXd& v : designs) {
    const test_evaluate::RowErrors e = test_evaluate::three_way(p, c, v);
    INFO(e.report);
    WARN("three-way check at v = [" << v.transpose() << "]: " << e.checked << " rows, worst |analytic-dual| "
                                    << e.dual << ", |analytic-central| " << e.central << " (relative)");
    CHECK(e.checked >= 12);
    CHECK(e.dual < 1e-6);
    CHECK(e.central < 1e-4);
  }
}
