// Model writer for the end-to-end timing of `ase flutter` at many modes (docs/performance.md,
// "p-k, end to end"): the exact rational model of ase::models::rational_model() with MODES
// structural modes (seed 1; in-vacuo frequencies 1 to 20 rad/s; divergence at 40 and 60 m/s;
// aerodynamic damping scale 0.01; Q at k = 0 and 19 k from 0.01 to 2, i.e. 20 k; two lag
// roots) written as a NASTRAN-like OUTPUT4 file and a model file that sweeps 57 velocities
// from 11 to 39 m/s (b = 1, rho = 1).
//
//   ase_make_rational DIR MODES [DAMPING V_D1 V_D2]
//     DIR/rational-MODES.op4   MHH, KHH, QHH x 20 (one per k, in order)
//     DIR/rational-MODES.json  the model (format ase-model-1), analyses left to the command
//
//   ase flutter DIR/rational-100.json --threads 2     # the 100-mode validated run
//
// With DAMPING V_D1 V_D2: that aerodynamic damping scale, the two divergence speeds V_D1 and
// V_D2 (inside the sweep if 11 < V_D < 39), and the model's "rfa" with the two true lag roots,
// so that the model's own fit is the exact state space (the validation's first attempt).
// `ase_make_rational DIR 40 0.05 17.3 26.9` is the 40-mode case of cli/rational_40_divergences.
#include <ase/io/op4_writer.hpp>
#include <ase/models/rational_model.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

namespace {
/// A double as JSON text that reads back to the same value.
std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 6) {
    std::fprintf(stderr, "usage: ase_make_rational DIR MODES [DAMPING V_D1 V_D2]\n");
    return 2;
  }
  const std::string dir = argv[1];
  char* end = nullptr;
  const long modes = std::strtol(argv[2], &end, 10);
  if (*argv[2] == '\0' || *end != '\0' || modes < 1 || modes > 400) {
    std::fprintf(stderr, "ase_make_rational: argument MODES must be an integer in 1..400; found '%s'\n", argv[2]);
    return 2;
  }
  ase::models::RationalModelOptions o;
  o.modes = Eigen::Index(modes);
  // divergence beyond the sweep; the sweep starts where the highest mode's k = omega b / V
  // is inside the table (20 rad/s at V = 11: k = 1.8), so no p-k root needs Q beyond it
  o.divergence_speeds = (Eigen::VectorXd(2) << 40.0, 60.0).finished();
  // less aerodynamic damping than the default (0.05): the coupling of A0 and the lags then
  // gives a flutter onset inside the sweep (near 23.5 m/s at 10 modes)
  o.damping_scale = 0.01;
  const bool exact_rfa = argc == 6;
  if (exact_rfa) {
    const char* names[3] = {"DAMPING", "V_D1", "V_D2"};
    double x[3];
    for (int i = 0; i < 3; ++i) {
      x[i] = std::strtod(argv[3 + i], &end);
      if (*argv[3 + i] == '\0' || *end != '\0' || !(x[i] > 0) || !(x[i] < 1e6)) {
        std::fprintf(stderr, "ase_make_rational: argument %s must be a positive number below 1e6; found '%s'\n",
                     names[i], argv[3 + i]);
        return 2;
      }
    }
    o.damping_scale = x[0];
    o.divergence_speeds = (Eigen::VectorXd(2) << x[1], x[2]).finished();
  }
  ase::models::RationalModel r;
  try {
    r = ase::models::rational_model(o);
  } catch (const std::exception& e) {  // e.g. divergence speeds the model cannot have
    std::fprintf(stderr, "ase_make_rational: %s\n", e.what());
    return 3;
  }
  const ase::models::ModelData& m = r.model;
  std::vector<ase::io::Op4Matrix> mats = {ase::io::Op4Matrix::from_real("MHH", m.structure.Mhh),
                                          ase::io::Op4Matrix::from_real("KHH", m.structure.Khh)};
  for (const Eigen::MatrixXcd& q : m.table.Q)
    mats.push_back(ase::io::Op4Matrix::from_complex("QHH", q.topLeftCorner(m.table.nh, m.table.nh)));
  const std::string name = "rational-" + std::to_string(modes);
  ase::io::write_op4(dir + "/" + name + ".op4", mats);
  std::string k = "[";
  for (Eigen::Index l = 0; l < m.table.k.size(); ++l) k += (l ? ", " : "") + num(m.table.k(l));
  k += "]";
  std::ofstream f(dir + "/" + name + ".json");
  f << "{\n  \"format\": \"ase-model-1\",\n  \"name\": \"exact rational model, " << modes << " modes\",\n"
    << "  \"structure\": {\"Mhh\": {\"op4\": \"" << name << ".op4\", \"name\": \"MHH\"},\n"
    << "                \"Khh\": {\"op4\": \"" << name << ".op4\", \"name\": \"KHH\"}},\n"
    << "  \"aero\": {\"k\": " << k << ", \"semichord\": " << num(m.semichord) << ",\n"
    << "           \"op4\": {\"file\": \"" << name << ".op4\", \"name\": \"QHH\", \"layout\": \"list\", \"sign\": \"ase\"}},\n"
    << (exact_rfa ? "  \"rfa\": {\"method\": \"minimum_state\", \"lag_roots\": [" + num(r.lag_roots(0)) + ", " +
                          num(r.lag_roots(1)) + "]},\n"
                  : std::string())
    << "  \"flight\": {\"velocities\": [11, 39], \"density\": " << num(m.density) << ", \"n_dev\": 56}\n}\n";
  f.close();
  if (!f) {
    std::fprintf(stderr, "ase_make_rational: cannot write '%s/%s.json'\n", dir.c_str(), name.c_str());
    return 1;
  }
  return 0;
}
