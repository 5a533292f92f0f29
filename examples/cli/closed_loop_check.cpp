// Checks of the `ase` program's closed loop: the closed-loop flutter
// sweep and the gust loop (ase/analysis/pipeline.hpp: closed_loop_sweep, gust_loop) call the
// library kernel ase::statespace::closed_loop, and an ill-posed loop (I - D G singular: a unit
// feed-through closed by gain 1) is reported ill_posed and never swept, nor replaced by
// the open loop. A model file cannot produce such a loop today (the third-order
// actuators of Eq. 4.10 give the vehicle no feed-through from its actuator commands), so
// the library functions the program uses are driven here with vehicles built in C++.
// Usage: ase_closed_loop_check   (exit 0 when every check passes)
#include <cstdio>
#include <string>

#include <Eigen/Dense>

#include <ase/analysis/pipeline.hpp>

namespace {

int failures = 0;

void expect(bool ok, const std::string& what) {
  if (!ok) {
    std::printf("FAIL: %s\n", what.c_str());
    ++failures;
  }
}

// two states, inputs [u; w_G; w_G'] (nc = 1), one output read by the gain with
// feed-through `feed` from u
ase::statespace::StateSpace<double> vehicle(double feed) {
  ase::statespace::StateSpace<double> v;
  v.A.resize(2, 2);
  v.A << -0.2, 2.0, -2.0, -0.3;
  v.B.resize(2, 3);
  v.B << 1.0, 0.3, 0.0, 0.5, -0.2, 0.1;
  v.C.resize(1, 2);
  v.C << 0.7, -0.4;
  v.D.resize(1, 3);
  v.D << feed, 0.2, 0.0;
  return v;
}

ase::flutter::SweepCase sweep_case() {
  ase::flutter::SweepCase sc;
  sc.velocities = Eigen::Vector3d(1.0, 2.0, 3.0);
  sc.n_dev = 2;
  sc.density = 1.0;
  return sc;
}

ase::FlightCondition condition(double V) {
  ase::FlightCondition c;
  c.velocity = V;
  c.density = 1.0;
  return c;
}

}  // namespace

int main() {
  using ase::Status;
  const Eigen::MatrixXd G = Eigen::MatrixXd::Ones(1, 1);  // positive feedback gain 1
  const long points = long(ase::flutter::sweep_velocities(sweep_case().velocities, 2).size());

  // 1. ill posed at every velocity: nothing swept
  {
    long ticks = 0;
    const ase::flutter::FlutterSweep s = ase::analysis::closed_loop_sweep(
        [](const ase::FlightCondition&) { return vehicle(1.0); }, G, 1, sweep_case(), condition, [&] { ++ticks; });
    expect(s.status == Status::ill_posed, std::string("ill posed everywhere: status ") + ase::to_string(s.status));
    expect(s.loop == ase::flutter::Loop::closed, "ill posed everywhere: loop closed");
    expect(ticks == 0, "ill posed everywhere: " + std::to_string(ticks) + " points swept, expected none");
    expect(s.roots.size() == 0 && s.crossings.empty() && s.damping.size() == 0,
           "ill posed everywhere: no roots, no crossings");
    expect(long(s.conditions.size()) == points, "ill posed everywhere: the sweep's conditions");
    expect(s.message.find("ill posed at V = 1") != std::string::npos &&
               s.message.find("I - D G is singular") != std::string::npos,
           "ill posed everywhere: message '" + s.message + "'");
    std::printf("ill posed at every velocity: status %s, %ld points swept; %s\n", ase::to_string(s.status),
                ticks, s.message.c_str());
  }
  // 2. ill posed from V = 2.5 on: the sweep is discarded, the first ill-posed velocity named
  {
    const ase::flutter::FlutterSweep s = ase::analysis::closed_loop_sweep(
        [](const ase::FlightCondition& fc) { return vehicle(fc.velocity >= 2.5 ? 1.0 : 0.2); }, G, 1, sweep_case(),
        condition, [] {});
    expect(s.status == Status::ill_posed, std::string("ill posed from 2.5: status ") + ase::to_string(s.status));
    expect(s.roots.size() == 0 && s.crossings.empty(), "ill posed from 2.5: no roots, no crossings");
    expect(s.message.find("ill posed at V = 2.5") != std::string::npos,
           "ill posed from 2.5: message '" + s.message + "'");
    std::printf("ill posed from V = 2.5: status %s; %s\n", ase::to_string(s.status), s.message.c_str());
  }
  // 3. well posed: swept, roots of A + B G (1 - D G)^-1 C (computed here directly)
  {
    long ticks = 0;
    const ase::flutter::FlutterSweep s = ase::analysis::closed_loop_sweep(
        [](const ase::FlightCondition&) { return vehicle(0.2); }, G, 1, sweep_case(), condition, [&] { ++ticks; });
    expect(s.status == Status::ok || s.status == Status::no_crossing,
           std::string("well posed: status ") + ase::to_string(s.status));
    expect(ticks == points && s.roots.cols() == points, "well posed: every point swept");
    const ase::statespace::StateSpace<double> v = vehicle(0.2);
    const Eigen::MatrixXd Acl = v.A + v.B.leftCols(1) * (1.0 / (1.0 - 0.2)) * v.C;
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(Acl).eigenvalues();
    double worst = 0.0;
    for (Eigen::Index k = 0; k < ev.size(); ++k) {
      double best = 1e300;
      for (Eigen::Index r = 0; r < s.roots.rows(); ++r) best = std::min(best, std::abs(s.roots(r, 0) - ev(k)));
      worst = std::max(worst, best);
    }
    expect(s.roots.rows() == 2 && worst < 1e-12, "well posed: roots differ by " + std::to_string(worst));
    std::printf("well posed: status %s, %ld points, roots within %.2e of the direct closed loop\n",
                ase::to_string(s.status), ticks, worst);
  }
  // 4. the gust loop: ill posed is a status with empty matrices, never the open loop
  {
    ase::analysis::GustPlantMatrices m;
    const ase::statespace::StateSpace<double> v = vehicle(1.0);
    m.A = v.A;
    m.B = v.B;
    m.Cv = v.C;
    m.Dv = v.D;
    m.Cz = v.C;
    m.Dz = v.D;
    const ase::analysis::GustLoop ill = ase::analysis::gust_loop(m, G, 1);
    expect(ill.ill_posed && ill.closed, "gust loop: ill_posed");
    expect(ill.A.size() == 0 && ill.Bw.size() == 0 && ill.C.size() == 0 && ill.CG.size() == 0,
           "gust loop: no matrices when ill posed");
    expect(ill.message.find("ill posed") != std::string::npos, "gust loop: message '" + ill.message + "'");
    m.Dv(0, 0) = m.Dz(0, 0) = 0.2;
    const ase::analysis::GustLoop ok = ase::analysis::gust_loop(m, G, 1);
    const Eigen::MatrixXd Acl = m.A + m.B.leftCols(1) * (1.0 / (1.0 - 0.2)) * m.Cv;
    const Eigen::MatrixXd Bw = m.B.rightCols(2) + m.B.leftCols(1) * (1.0 / (1.0 - 0.2)) * m.Dv.rightCols(2);
    expect(!ok.ill_posed && (ok.A - Acl).cwiseAbs().maxCoeff() < 1e-14 && (ok.Bw - Bw).cwiseAbs().maxCoeff() < 1e-14,
           "gust loop: well-posed closed loop");
    std::printf("gust loop: ill posed -> %s; well posed within 1e-14 of the direct formula\n",
                ill.message.c_str());
  }
  if (failures == 0) std::printf("PASS: every closed-loop check\n");
  return failures == 0 ? 0 : 1;
}
