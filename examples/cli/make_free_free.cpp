// Test-data writer for the `ase` program (ctest label cli): the free-free strip
// wing of ase::models::free_free_strip_wing() (rigid plunge and pitch, two modes
// without aerodynamic coupling whose Q terms are round-off, 15 k from 0.001 to 10,
// no k = 0) written as a NASTRAN-like SOL 145 OUTPUT4 file with TWO Mach numbers
// in one QHH list (30 matrices in file order), and two model files that pick one
// Mach number each by `occurrences`.
//
//   ase_make_free_free DIR
//     DIR/free-free-wing.op4       MHH, KHH, QHH x 30 (Mach 0: the strip-theory table;
//                                  "Mach 0.5": the same x 1/sqrt(1 - 0.5^2), Prandtl-Glauert)
//     DIR/free-free-wing.json      the first Mach number (occurrences 0..14)
//     DIR/free-free-wing-m05.json  the second one (occurrences {first: 15, count: 15})
//     DIR/free-free-gust.op4       a smaller free-free strip wing (2 bending, 2 torsion, rigid
//                                  plunge = mode 4 and pitch = mode 5 in assumed coordinates)
//                                  with a gust column: MHH, KHH, QHG x 12 (k = 0.001..3)
//     DIR/free-free-gust.json      its gust RMS with the rigid-body reduction (7.23)-(7.24)
//     DIR/free-free-gust-unreduced.json  the same without it (zero roots: status unstable)
//
// The exact (k-method) flutter speed of the first is 165.77 m/s and its p-k one
// 165.79 m/s (tests/analysis/test_validated_flutter.cpp checks both).
#include <ase/io/op4_writer.hpp>
#include <ase/models/strip_wing.hpp>

#include <cmath>
#include <cstdio>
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
/// A vector as a JSON array of such numbers.
std::string list(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index l = 0; l < v.size(); ++l) s += (l ? ", " : "") + num(v(l));
  return s + "]";
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: ase_make_free_free DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  const ase::models::ModelData m = ase::models::free_free_strip_wing();
  std::vector<ase::io::Op4Matrix> mats = {ase::io::Op4Matrix::from_real("MHH", m.structure.Mhh),
                                          ase::io::Op4Matrix::from_real("KHH", m.structure.Khh)};
  const double pg = 1.0 / std::sqrt(1.0 - 0.25);
  for (int mach = 0; mach < 2; ++mach)
    for (const Eigen::MatrixXcd& q : m.table.Q) {
      const Eigen::MatrixXcd qhh = q.topLeftCorner(m.table.nh, m.table.nh) * (mach == 0 ? 1.0 : pg);
      mats.push_back(ase::io::Op4Matrix::from_complex("QHH", qhh));
    }
  ase::io::write_op4(dir + "/free-free-wing.op4", mats);
  const std::string k = list(m.table.k), rho = num(m.density), bref = num(m.semichord);
  auto model = [&](const std::string& name, const std::string& occ) {
    std::ofstream f(dir + "/" + name);
    f << "{\n  \"format\": \"ase-model-1\",\n  \"name\": \"free-free strip wing, " << name << "\",\n"
      << "  \"structure\": {\"Mhh\": {\"op4\": \"free-free-wing.op4\", \"name\": \"MHH\"},\n"
      << "                \"Khh\": {\"op4\": \"free-free-wing.op4\", \"name\": \"KHH\"}},\n"
      << "  \"aero\": {\"k\": " << k << ", \"semichord\": " << bref << ",\n"
      << "           \"op4\": {\"file\": \"free-free-wing.op4\", \"name\": \"QHH\", \"layout\": \"list\", \"sign\": \"ase\", "
      << "\"occurrences\": " << occ << "}},\n"
      << "  \"flight\": {\"velocities\": [20, 40, 60, 80, 100, 120, 140, 160, 180, 200, 220, 240, 260], \"density\": " << rho
      << ", \"n_dev\": 6}\n}\n";
    return bool(f);
  };
  const bool ok = model("free-free-wing.json", "{\"first\": 0, \"count\": 15}") &&
                  model("free-free-wing-m05.json", "{\"first\": 15, \"count\": 15}");
  // the gust case (tests/analysis/test_pipeline.cpp builds the same problem in C++ from the same model)
  const ase::models::ModelData g = ase::models::free_free_gust_strip_wing();
  std::vector<ase::io::Op4Matrix> gm = {ase::io::Op4Matrix::from_real("MHH", g.structure.Mhh),
                                        ase::io::Op4Matrix::from_real("KHH", g.structure.Khh)};
  for (const Eigen::MatrixXcd& q : g.table.Q)
    gm.push_back(ase::io::Op4Matrix::from_complex("QHG", q.topLeftCorner(g.table.nh, g.table.nh + 1)));
  ase::io::write_op4(dir + "/free-free-gust.op4", gm);
  auto gust_model = [&](const std::string& name, bool reduced) {
    std::ofstream f(dir + "/" + name);
    f << "{\n  \"format\": \"ase-model-1\",\n  \"name\": \"free-free strip wing in a gust, " << name << "\",\n"
      << "  \"structure\": {\"Mhh\": {\"op4\": \"free-free-gust.op4\", \"name\": \"MHH\"},\n"
      << "                \"Khh\": {\"op4\": \"free-free-gust.op4\", \"name\": \"KHH\"}},\n"
      << "  \"aero\": {\"k\": " << list(g.table.k) << ", \"semichord\": " << num(g.semichord) << ", \"ng\": 1,\n"
      << "           \"op4\": {\"file\": \"free-free-gust.op4\", \"name\": \"QHG\", \"layout\": \"list\", \"sign\": \"ase\"}},\n"
      << "  \"sensors\": [{\"name\": \"pitch_rate\", \"kind\": \"velocity\", \"phi\": [0, 0, 0, 0, 0, 1]},\n"
      << "              {\"name\": \"tip_acceleration\", \"kind\": \"acceleration\", \"phi\": [1, 0, 0, 0, 1, 0]}],\n"
      << "  \"design_variables\": [{\"name\": \"bending_stiffness\", \"value\": 1.0, \"step\": 0.05, \"dK\": [["
      << num(0.05 * g.structure.Khh(0, 0)) << ", 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0], "
      << "[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0]]}],\n"
      << "  \"flight\": {\"velocities\": [40, 80, 120], \"density\": " << num(g.density) << "},\n"
      << "  \"analyses\": [\"fit\", \"gust\"],\n"
      << "  \"gust\": {\"scale_length\": 762, \"rms\": 2, \"velocity\": 100"
      << (reduced ? ",\n           \"rigid_body\": {\"delete_modes\": [4], \"zero_root_mode\": 5}" : "")
      << "}\n}\n";
    return bool(f);
  };
  const bool ok_gust = gust_model("free-free-gust.json", true) && gust_model("free-free-gust-unreduced.json", false);
  if (!ok || !ok_gust) {
    std::fprintf(stderr, "ase_make_free_free: cannot write the model files in '%s'\n", dir.c_str());
    return 1;
  }
  return 0;
}
