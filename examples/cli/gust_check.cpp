// Checks of the `ase gust` wiring (ctest label cli):
//
//   ase_gust_check loop
//     the closed loop with the gust input (ase::analysis::gust_loop) against the directly
//     solved interconnection in the frequency domain, and its derivative against
//     central differences, on random matrices with a non-zero feed-through D_c;
//   ase_gust_check rms MODEL.json STATE_SPACE.json RESULTS.json [REL_TOL]
//     the RMS values of RESULTS.json (Lyapunov, Eq. 7.26) against an independent
//     evaluation from the exported gain-open vehicle: the Dryden PSD through the
//     analytic filter (7.15)-(7.16), the feedback u = G y solved as a linear
//     system at each frequency (no closed-loop formula), and
//     sigma^2 = (1/pi) int_0^inf |z(i w)|^2 dw by adaptive quadrature;
//   ase_gust_check exact MODEL.json RESULTS.json REL_TOL
//     for a typical-section model (actuators, sensors, gains; no control
//     elements): every RMS, section loads included, against the frequency-domain
//     solution with the exact (Theodorsen, Sears) aerodynamics at each frequency,
//     no rational approximation and no state space; agreement is limited by the
//     fit error of the approximation the program uses.
#include <ase/gust/spectrum.hpp>
#include <ase/io/model.hpp>
#include <ase/models/typical_section.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <ase/analysis/pipeline.hpp>
#include <ase/io/results_json.hpp>

namespace {

using json = nlohmann::json;
using cd = std::complex<double>;

Eigen::MatrixXd matrix(const json& j) {
  const Eigen::Index r = Eigen::Index(j.size()), c = r ? Eigen::Index(j[0].size()) : 0;
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index k = 0; k < c; ++k) m(i, k) = j[size_t(i)][size_t(k)].get<double>();
  return m;
}

json read(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path);
  return json::parse(f);
}

/// The row of output `name` in `names` (the last one of that name), -1 if none.
Eigen::Index row_of(const std::vector<std::string>& names, const std::string& name) {
  Eigen::Index row = -1;
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) row = Eigen::Index(i);
  return row;
}

/// z(s) w for the interconnection x' = A x + Bc u + Bw w, y = Cv x + Dc u + Dvw w,
/// z = Cz x + Dzc u + Dzw w, u = G y, solved as one linear system in (x, u, y).
Eigen::MatrixXcd interconnection(const ase::analysis::GustPlantMatrices& m, const Eigen::MatrixXd& G, Eigen::Index nc,
                                 cd s, const Eigen::MatrixXcd& w) {
  const Eigen::Index n = m.A.rows(), ny = m.Cv.rows(), nw = m.B.cols() - nc;
  const Eigen::Index N = n + nc + ny;
  Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(N, N), R = Eigen::MatrixXcd::Zero(N, w.cols());
  M.topLeftCorner(n, n) = s * Eigen::MatrixXcd::Identity(n, n) - m.A.cast<cd>();
  M.block(0, n, n, nc) = -m.B.leftCols(nc).cast<cd>();
  R.topRows(n) = m.B.rightCols(nw).cast<cd>() * w;
  M.block(n, 0, ny, n) = -m.Cv.cast<cd>();
  M.block(n, n, ny, nc) = -m.Dv.leftCols(nc).cast<cd>();
  M.block(n, n + nc, ny, ny).setIdentity();
  R.middleRows(n, ny) = m.Dv.rightCols(nw).cast<cd>() * w;
  M.block(n + ny, n, nc, nc).setIdentity();
  M.block(n + ny, n + nc, nc, ny) = -G.cast<cd>();
  const Eigen::MatrixXcd X = M.partialPivLu().solve(R);
  return m.Cz.cast<cd>() * X.topRows(n) + m.Dz.leftCols(nc).cast<cd>() * X.middleRows(n, nc) +
         m.Dz.rightCols(nw).cast<cd>() * w;
}

int check_loop() {
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  auto rnd = [&](Eigen::Index r, Eigen::Index c, double scale) {
    Eigen::MatrixXd a(r, c);
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = scale * N(rng);
    return a;
  };
  const Eigen::Index n = 7, nc = 2, nw = 2, ny = 3, nz = 4;
  ase::analysis::GustPlantMatrices m, d;
  m.A = rnd(n, n, 1.0) - 3.0 * Eigen::MatrixXd::Identity(n, n);
  m.B = rnd(n, nc + nw, 1.0);
  m.Cv = rnd(ny, n, 1.0);
  m.Dv = rnd(ny, nc + nw, 0.3);
  m.Cz = rnd(nz, n, 1.0);
  m.Dz = rnd(nz, nc + nw, 0.5);
  d.A = rnd(n, n, 1.0);
  d.B = rnd(n, nc + nw, 1.0);
  d.Cv = rnd(ny, n, 1.0);
  d.Dv = rnd(ny, nc + nw, 1.0);
  d.Cz = rnd(nz, n, 1.0);
  d.Dz = rnd(nz, nc + nw, 1.0);
  const Eigen::MatrixXd G = rnd(nc, ny, 0.4);
  int failures = 0;
  // (1) closed-loop formula against the solved interconnection
  const ase::analysis::GustLoop cl = ase::analysis::gust_loop(m, G, nc);
  if (cl.ill_posed) {
    std::printf("FAIL: random loop reported ill posed\n");
    return 1;
  }
  double worst = 0.0;
  for (double om : {0.0, 0.3, 1.0, 2.7, 10.0}) {
    const cd s(0.0, om);
    const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(nw, nw);
    const Eigen::MatrixXcd direct = interconnection(m, G, nc, s, I);
    const Eigen::MatrixXcd formula =
        cl.C.cast<cd>() * (s * Eigen::MatrixXcd::Identity(n, n) - cl.A.cast<cd>()).partialPivLu().solve(cl.Bw.cast<cd>()) +
        cl.CG.cast<cd>();
    worst = std::max(worst, (direct - formula).norm() / direct.norm());
  }
  std::printf("closed loop with gust input vs. solved interconnection: max relative difference %.3g\n", worst);
  if (!(worst < 1e-12)) ++failures;
  // (2) derivative against central differences
  const ase::analysis::GustLoop dl = ase::analysis::gust_loop_derivative(m, cl, d, nc);
  const double h = 1e-6;
  auto moved = [&](double t) {
    ase::analysis::GustPlantMatrices p = m;
    p.A += t * d.A;
    p.B += t * d.B;
    p.Cv += t * d.Cv;
    p.Dv += t * d.Dv;
    p.Cz += t * d.Cz;
    p.Dz += t * d.Dz;
    return ase::analysis::gust_loop(p, G, nc);
  };
  const ase::analysis::GustLoop lp = moved(h), lm = moved(-h);
  double werr = 0.0;
  auto cmp = [&](const Eigen::MatrixXd& a, const Eigen::MatrixXd& p, const Eigen::MatrixXd& q) {
    const Eigen::MatrixXd fd = (p - q) / (2 * h);
    werr = std::max(werr, (a - fd).norm() / std::max(1e-300, fd.norm()));
  };
  cmp(dl.A, lp.A, lm.A);
  cmp(dl.Bw, lp.Bw, lm.Bw);
  cmp(dl.C, lp.C, lm.C);
  cmp(dl.CG, lp.CG, lm.CG);
  std::printf("closed-loop derivative vs. central differences (h = 1e-6): max relative difference %.3g\n", werr);
  if (!(werr < 1e-7)) ++failures;
  // (3) open loop: the gust columns unchanged
  const ase::analysis::GustLoop ol = ase::analysis::gust_loop(m, Eigen::MatrixXd(), nc);
  if (ol.closed || (ol.A - m.A).norm() != 0.0 || (ol.Bw - m.B.rightCols(nw)).norm() != 0.0) ++failures;
  std::printf(failures ? "FAILED\n" : "ok\n");
  return failures ? 1 : 0;
}

int check_rms(const std::string& model_path, const std::string& ss_path, const std::string& res_path,
              double rel_tol) {
  const json model = read(model_path), ss = read(ss_path), res = read(res_path);
  const json& g = res.at("gust");
  if (g.at("status").get<std::string>() != "ok") {
    std::printf("FAIL: gust status %s\n", g.at("status").get<std::string>().c_str());
    return 1;
  }
  if (g.at("model").get<std::string>() != "dryden") {
    std::printf("FAIL: this check knows the Dryden filter only\n");
    return 1;
  }
  const double sigma = g.at("sigma"), Lg = g.at("scale_length"), V = g.at("velocity"), a = g.at("lowpass");
  if (std::abs(ss.at("velocity").get<double>() - V) > 1e-12 * V) {
    std::printf("FAIL: state space exported at V = %g, gust velocity %g\n", ss.at("velocity").get<double>(), V);
    return 1;
  }
  const double tau = Lg / V;
  ase::analysis::GustPlantMatrices m;
  m.A = matrix(ss.at("A"));
  m.B = matrix(ss.at("B"));
  const Eigen::MatrixXd Call = matrix(ss.at("C")), Dall = matrix(ss.at("D"));
  // the gains read the first feedback_outputs rows; the section-load rows (7.22) follow
  const Eigen::Index ny = ss.value("feedback_outputs", Call.rows());
  m.Cv = Call.topRows(ny);
  m.Dv = Dall.topRows(ny);
  const Eigen::Index nc = m.B.cols() - 2;
  const Eigen::MatrixXd G = model.contains("gains") ? matrix(model.at("gains")) : Eigen::MatrixXd::Zero(nc, m.Cv.rows());
  const std::vector<std::string> names = ss.at("output_names");
  const Eigen::Index load_outputs = ss.value("load_outputs", Eigen::Index(0));
  Eigen::Index load_rows_checked = 0;
  int failures = 0;
  for (const json& o : g.at("outputs")) {
    const std::string name = o.at("name");
    const double rms = o.at("rms");
    const Eigen::Index row = row_of(names, name);
    if (row < 0) {
      std::printf("skip %s (not a vehicle output of the exported state space)\n", name.c_str());
      continue;
    }
    ase::analysis::GustPlantMatrices one = m;
    one.Cz = Call.row(row);
    one.Dz = Dall.row(row);
    auto psd = [&](double om) {
      const cd s(0.0, om);
      // Dryden filter (7.15) with the low-pass (7.16): w_G / white noise
      const cd T = sigma * std::sqrt(tau) * (1.0 + std::sqrt(3.0) * tau * s) / ((1.0 + tau * s) * (1.0 + tau * s)) *
                   (a / (s + a));
      Eigen::MatrixXcd w(2, 1);
      w << T, s * T;
      return std::norm(interconnection(one, G, nc, s, w)(0, 0));
    };
    if (row >= ny) ++load_rows_checked;
    const ase::gust::QuadratureResult q = ase::gust::integrate_half_line(psd, 1.0 / tau, 1e-11, 20000);
    const double ref = std::sqrt(q.value / 3.14159265358979323846);
    const double rel = std::abs(rms - ref) / ref;
    std::printf("%-12s RMS (ase, Lyapunov) %.10g   frequency-domain %.10g   relative difference %.2e  (%d intervals)\n",
                name.c_str(), rms, ref, rel, q.intervals);
    if (!(rel <= rel_tol) || q.status != ase::Status::ok) ++failures;
  }
  // every section-load row of the export is one of the gust outputs (7.22)
  std::printf("section-load rows of the export checked: %ld of %ld\n", long(load_rows_checked), long(load_outputs));
  if (load_rows_checked != load_outputs) ++failures;
  std::printf(failures ? "FAILED\n" : "ok\n");
  return failures ? 1 : 0;
}

int check_exact(const std::string& model_path, const std::string& res_path, double rel_tol) {
  const ase::analysis::Problem spec = ase::io::read_model(model_path);
  const json res = read(res_path);
  const json& g = res.at("gust");
  if (!spec.typical_section || !spec.control.empty() || g.at("status").get<std::string>() != "ok" ||
      g.at("model").get<std::string>() != "dryden") {
    std::printf("FAIL: needs a typical section without control elements, Dryden, status ok\n");
    return 1;
  }
  // the typical section as the program builds it (pipeline.hpp build())
  const ase::models::TypicalSectionParams& p = *spec.typical_section;
  const ase::models::ModelData b = ase::models::typical_section(p, spec.table.k);
  const ase::modal::GeneralizedMatrices<double>& st = b.structure;
  const Eigen::Index nh = st.Mhh.rows(), nc = st.Mhc.cols(), nl = b.table.nl;
  const double sigma = g.at("sigma"), V = g.at("velocity"), a = g.at("lowpass"), tau = g.at("scale_length").get<double>() / V;
  const double rho = p.density, bs = b.table.semichord, q = 0.5 * rho * V * V;
  const bool closed = spec.gains.size() > 0;
  struct Sensor {
    std::string name;
    int order;  // 0 displacement, 1 velocity, 2 acceleration
    Eigen::RowVectorXd phi;
  };
  std::vector<Sensor> sensors;
  for (const ase::Sensor& x : spec.sensors) sensors.push_back({x.name, int(x.kind), x.phi_y});
  int failures = 0;
  // response z(i w) per unit white noise: rows [sensors; loads]
  auto response = [&](double om) {
    const cd s(0.0, om);
    const Eigen::MatrixXcd Q = b.exact(om * bs / V);  // [Qhh Qhc QhG; QLh QLc QLG]
    const cd T = sigma * std::sqrt(tau) * (1.0 + std::sqrt(3.0) * tau * s) / ((1.0 + tau * s) * (1.0 + tau * s)) *
                 (a / (s + a));
    const cd wV = T / V;  // the gust columns act on w_G / V (Eq. 7.2)
    // sensors y = Phi(s) xi
    Eigen::MatrixXcd Phi(Eigen::Index(sensors.size()), nh);
    for (size_t i = 0; i < sensors.size(); ++i) {
      const cd f = sensors[i].order == 0 ? cd(1.0) : sensors[i].order == 1 ? s : s * s;
      Phi.row(Eigen::Index(i)) = f * sensors[i].phi.cast<cd>();
    }
    // delta = H_act(s) G Phi xi (closed loop), else 0
    Eigen::MatrixXcd Hd = Eigen::MatrixXcd::Zero(nc, nh);
    if (closed) {
      Eigen::MatrixXcd Ha = Eigen::MatrixXcd::Zero(nc, nc);
      for (Eigen::Index i = 0; i < nc; ++i) {
        Ha(i, i) = spec.actuators[size_t(i)](s);  // (4.10)
      }
      Hd = Ha * spec.gains.cast<cd>() * Phi;
    }
    // (s^2 M + s B + K + q Qhh) xi + (s^2 Mhc + q Qhc) delta = -q QhG w/V   (P = -q Q [xi; delta; w/V])
    const Eigen::MatrixXcd Zhh = s * s * st.Mhh.cast<cd>() + s * st.Bhh.cast<cd>() + st.Khh.cast<cd>() + q * Q.topLeftCorner(nh, nh);
    Eigen::MatrixXcd Z = Zhh;
    if (nc > 0) Z += (s * s * st.Mhc.cast<cd>() + q * Q.block(0, nh, nh, nc)) * Hd;
    const Eigen::VectorXcd xi = Z.partialPivLu().solve(Eigen::VectorXcd(-q * Q.block(0, nh + nc, nh, 1) * wV));
    const Eigen::VectorXcd delta = Hd * xi;
    Eigen::VectorXcd z(Phi.rows() + nl);
    z.head(Phi.rows()) = Phi * xi;
    if (nl > 0) {
      // P_L = -q (QLh xi + QLc delta + QLG w/V) - s^2 (MLh xi + MLc delta)   (7.22, 2.33)
      Eigen::VectorXcd PL = -q * (Q.block(nh, 0, nl, nh) * xi + Q.block(nh, nh + nc, nl, 1) * wV) -
                            s * s * st.MLh.cast<cd>() * xi;
      if (nc > 0) PL += -q * Q.block(nh, nh, nl, nc) * delta - s * s * st.MLc.cast<cd>() * delta;
      z.tail(nl) = PL;
    }
    return z;
  };
  std::vector<std::string> names;
  for (const Sensor& x : sensors) names.push_back(x.name);
  for (Eigen::Index l = 0; l < nl; ++l) names.push_back(b.table.row_names[size_t(nh + l)]);
  for (const json& o : g.at("outputs")) {
    const std::string name = o.at("name");
    const double rms = o.at("rms");
    const Eigen::Index row = row_of(names, name);
    if (row < 0) continue;
    const ase::gust::QuadratureResult r =
        ase::gust::integrate_half_line([&](double om) { return std::norm(response(om)(row)); }, 1.0 / tau, 1e-9, 20000);
    const double ref = std::sqrt(r.value / 3.14159265358979323846);
    const double rel = std::abs(rms - ref) / ref;
    std::printf("%-12s RMS (ase: RFA + state space + Lyapunov) %.6g   exact aerodynamics, frequency domain %.6g   "
                "relative difference %.2e\n", name.c_str(), rms, ref, rel);
    if (!(rel <= rel_tol) || r.status != ase::Status::ok) ++failures;
  }
  std::printf(failures ? "FAILED\n" : "ok\n");
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "loop") return check_loop();
    if (mode == "exact" && argc >= 5) return check_exact(argv[2], argv[3], std::atof(argv[4]));
    if (mode == "rms" && argc >= 5) return check_rms(argv[2], argv[3], argv[4], argc > 5 ? std::atof(argv[5]) : 1e-6);
    std::fprintf(stderr, "usage: ase_gust_check loop | rms MODEL.json STATE_SPACE.json RESULTS.json [REL_TOL]"
                         " | exact MODEL.json RESULTS.json REL_TOL\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ase_gust_check: %s\n", e.what());
    return 1;
  }
}
