#include <cmath>
#include <iostream>
#include <random>

#include "ase/margins/siso_sensitivity.hpp"
#include "ase/testing/derivatives.hpp"
#include "support/catch.hpp"
#include "margins/support/random_loop.hpp"

using ase::statespace::StateSpace;
using ase::Status;
namespace mg = ase::margins;

namespace {
struct Problem {
  ase_test::RandomLoop base;
  std::vector<mg::VehicleDerivative> dv;
};

Problem make_problem(int n, unsigned seed, bool with_bd) {
  Problem p;
  p.base = ase_test::random_loop(n, 2, 2, seed);
  std::mt19937 gen(seed + 100);
  std::normal_distribution<double> N01(0.0, 1.0);
  for (int k = 0; k < 2; ++k) {
    mg::VehicleDerivative d;
    d.dA = Eigen::MatrixXd::Zero(n, n).unaryExpr([&](double) { return N01(gen); });
    d.dC = Eigen::MatrixXd::Zero(2, n).unaryExpr([&](double) { return N01(gen); });
    if (with_bd) {
      d.dB = Eigen::MatrixXd::Zero(n, 2).unaryExpr([&](double) { return N01(gen); });
      d.dD = Eigen::MatrixXd::Zero(2, 2).unaryExpr([&](double) { return 0.1 * N01(gen); });
    }
    p.dv.push_back(d);
  }
  return p;
}

// x = [v_0, v_1, vec(G)]: the vehicle is base + sum v_k d_k; G = reshape(x.tail)
template <class S>
StateSpace<S> vehicle_at(const Problem& p, const Eigen::Matrix<S, Eigen::Dynamic, 1>& x) {
  StateSpace<S> v;
  v.A = p.base.vehicle.A.cast<S>();
  v.B = p.base.vehicle.B.cast<S>();
  v.C = p.base.vehicle.C.cast<S>();
  v.D = p.base.vehicle.D.cast<S>();
  for (std::size_t k = 0; k < p.dv.size(); ++k) {
    const S t = x(Eigen::Index(k));
    if (p.dv[k].dA.size()) v.A += p.dv[k].dA.cast<S>() * t;
    if (p.dv[k].dB.size()) v.B += p.dv[k].dB.cast<S>() * t;
    if (p.dv[k].dC.size()) v.C += p.dv[k].dC.cast<S>() * t;
    if (p.dv[k].dD.size()) v.D += p.dv[k].dD.cast<S>() * t;
  }
  return v;
}
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> gain_at(const Problem& p,
                                                         const Eigen::Matrix<S, Eigen::Dynamic, 1>& x) {
  const Eigen::Index nu = p.base.G.rows(), ny = p.base.G.cols();
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> G(nu, ny);
  for (Eigen::Index c = 0; c < nu * ny; ++c) G(c % nu, c / nu) = x(Eigen::Index(p.dv.size()) + c);
  return G;
}

void check_problem(const Problem& p, Eigen::Index i, Eigen::Index j, double& worst_dual,
                   double& worst_fd, int& checked) {
  const Eigen::Index nv = Eigen::Index(p.dv.size()), nu = p.base.G.rows(), ny = p.base.G.cols();
  Eigen::VectorXd x0(nv + nu * ny);
  x0.head(nv).setZero();
  for (Eigen::Index c = 0; c < nu * ny; ++c) x0(nv + c) = p.base.G(c % nu, c / nu);
  const auto m = mg::siso_margins(p.base.vehicle, p.base.G, i, j);
  REQUIRE(m.status == Status::ok);
  const auto sens = mg::siso_margin_sensitivities(p.base.vehicle, p.base.G, m, p.dv);
  REQUIRE(sens.status == Status::ok);
  const std::size_t npc = m.phase_crossovers.size(), ngc = m.gain_crossovers.size();
  if (npc + ngc == 0) return;
  Eigen::MatrixXd J(Eigen::Index(npc + ngc), x0.size());
  for (std::size_t k = 0; k < npc; ++k) {
    J.row(Eigen::Index(k)).head(nv) = sens.phase_crossover_dv[k].transpose();
    J.row(Eigen::Index(k)).tail(nu * ny) = Eigen::Map<const Eigen::RowVectorXd>(sens.phase_crossover_dG[k].data(), nu * ny);
  }
  for (std::size_t k = 0; k < ngc; ++k) {
    J.row(Eigen::Index(npc + k)).head(nv) = sens.gain_crossover_dv[k].transpose();
    J.row(Eigen::Index(npc + k)).tail(nu * ny) = Eigen::Map<const Eigen::RowVectorXd>(sens.gain_crossover_dG[k].data(), nu * ny);
  }
  const auto f = [&](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const auto mm = mg::siso_margins(vehicle_at<S>(p, x), gain_at<S>(p, x), i, j);
    Eigen::Matrix<S, Eigen::Dynamic, 1> out(Eigen::Index(npc + ngc));
    REQUIRE(mm.phase_crossovers.size() == npc);
    REQUIRE(mm.gain_crossovers.size() == ngc);
    for (std::size_t k = 0; k < npc; ++k) out(Eigen::Index(k)) = mm.phase_crossovers[k].gain_margin_db;
    for (std::size_t k = 0; k < ngc; ++k) out(Eigen::Index(npc + k)) = mm.gain_crossovers[k].phase_deg;
    return out;
  };
  ase::testing::DerivativeCheckOptions o;
  o.rel_tol_fd = 2e-5;
  const auto chk = ase::testing::check_derivatives(f, x0, J, o);
  INFO(chk.report);
  CHECK(chk.ok());
  worst_dual = std::max(worst_dual, chk.err_dual);
  worst_fd = std::max(worst_fd, chk.err_fd);
  checked += int(J.size());
  // (6.23): d GM[dB] / d G_ij = -20 / (ln 10 G_ij) at every finite phase crossover
  for (std::size_t k = 0; k < npc; ++k)
    CHECK_THAT(sens.phase_crossover_dG[k](i, j),
               ase_test::WithinRel(-20 / (std::log(10.0) * p.base.G(i, j)), 1e-9));
}
}  // namespace

TEST_CASE("margin sensitivities (6.21)-(6.33): analytic vs dual vs central differences") {
  double worst_dual = 0, worst_fd = 0;
  int checked = 0;
  SECTION("structural dA, dC (Eq. (4.34)) and every G_v entry") {
    check_problem(make_problem(6, 31, false), 0, 1, worst_dual, worst_fd, checked);
    check_problem(make_problem(10, 32, false), 1, 0, worst_dual, worst_fd, checked);
  }
  SECTION("with dB, dD and feed-through (crossings at infinity included)") {
    check_problem(make_problem(8, 33, true), 1, 1, worst_dual, worst_fd, checked);
    check_problem(make_problem(5, 34, true), 0, 0, worst_dual, worst_fd, checked);
  }
  std::cout << "[margins] SISO sensitivities: " << checked << " entries, max rel err dual "
            << worst_dual << ", central " << worst_fd << "\n";
}

TEST_CASE("margin sensitivities: margins carry their crossing's entries; status paths") {
  const Problem p = make_problem(6, 31, false);
  const auto m = mg::siso_margins(p.base.vehicle, p.base.G, 0, 1);
  const auto s = mg::siso_margin_sensitivities(p.base.vehicle, p.base.G, m, p.dv);
  if (m.has_gm_upper()) CHECK(s.gm_upper_db_dv == s.phase_crossover_dv[std::size_t(m.gm_upper_index)]);
  else CHECK(s.gm_upper_db_dv.size() == 0);
  if (m.has_pm_lower()) CHECK(s.pm_lower_deg_dG == s.gain_crossover_dG[std::size_t(m.pm_lower_index)]);
  else CHECK(s.pm_lower_deg_dG.size() == 0);
  mg::SisoMargins<double> bad = m;
  bad.status = Status::unstable;
  CHECK(mg::siso_margin_sensitivities(p.base.vehicle, p.base.G, bad, p.dv).status == Status::unstable);
  std::vector<mg::VehicleDerivative> wrong(1);
  wrong[0].dA = Eigen::MatrixXd::Zero(3, 3);
  REQUIRE_THROWS_WITH(mg::siso_margin_sensitivities(p.base.vehicle, p.base.G, m, wrong),
                      ASE_CONTAINS("argument 'derivatives[0].dA'"));
}
