// Generator of the data set the repository ships (examples/data/, docs/tutorial.md): a
// free-flying, aircraft-like strip-theory wing written as a NASTRAN-like SOL 145 OUTPUT4
// file. It is NOT a NASTRAN run: every number comes from ase::models::strip_wing (exact
// Theodorsen aerodynamics per strip, assumed bending and torsion shapes, docs/models.md)
// and is written by ase::io::write_op4 the way NASTRAN writes its tables.
//
//   ase_make_free_flyer DIR
//     DIR/free-flyer.op4      ASCII OUTPUT4, 1P,5E16.9 (9 digits, as NASTRAN writes):
//                               MHH, KHH, BHH 10 x 10 (BHH: 1 % structural damping);
//                               MHC 10 x 1 (flap inertia coupling);
//                               DKBEND 10 x 10 (dK of the bending-stiffness design variable);
//                               QHH 10 x 12 x 34 in NASTRAN's sign: 17 k from 0.001 to 10 at
//                               "Mach 0.3", then the same 17 k at "Mach 0.6"
//     DIR/free-flyer.json     the model file of the Mach 0.3 block (QHH occurrences 0..16)
//     DIR/free-flyer-m06.json the Mach 0.6 block (occurrences 17..33)
//
//   ase_make_free_flyer --check SHIPPED_DIR DIR
//     writes DIR as above, then compares DIR/free-flyer.op4 with SHIPPED_DIR's matrix by
//     matrix (names, sizes, types; values within 1e-8 of each matrix's largest entry: the
//     9 printed digits, whatever the compiler's last bits); exit code 1 on a difference.
//     The ctest examples/data-regenerates runs it on examples/data.
//
// The structure: the Goland wing's planform and stiffness with 3 bending and 3 torsion shapes
// clamped at a fuselage (400 kg point mass one semichord ahead of the elastic axis, 200 kg m^2),
// the wing and fuselage free to plunge and pitch (rigid-body modes 7 and 8: h = b_r xi_7,
// alpha = xi_8, exactly zero stiffness), two modes without aerodynamic coupling (in-plane
// modes a lifting-surface method does not load, 60 and 120 rad/s), an outboard trailing-edge
// flap (70 % of the span to the tip, hinge at 80 % chord) and a uniform vertical gust column.
// The eight elastic and uncoupled coordinates are replaced by their mass-normalized normal
// modes (Eq. 2.42, as a NASTRAN modal basis): that transform leaves round-off (1e-17 of the
// largest term, printed as such in 9 digits) where the uncoupled modes' Q terms are zero.
// Compressibility is the Prandtl-Glauert factor 1/sqrt(1 - M^2) on the incompressible strip
// table; both Mach numbers share the structure.
#include <ase/io/op4_reader.hpp>
#include <ase/io/op4_writer.hpp>
#include <ase/modal/modes.hpp>
#include <ase/modal/transform.hpp>
#include <ase/models/strip_wing.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
/// A row vector as a JSON array of such numbers.
std::string list(const Eigen::RowVectorXd& v) {
  std::string s = "[";
  for (Eigen::Index l = 0; l < v.size(); ++l) s += (l ? ", " : "") + num(v(l));
  return s + "]";
}

/// The wing of the data set; `ei_scale` multiplies the bending stiffness (for dK).
ase::models::StripWingParams params(double ei_scale) {
  // Goland planform and section properties, the free-free wing of the hard cases
  ase::models::StripWingParams p = ase::models::free_free_strip_wing_params();
  p.control = true;
  p.flap_start = 0.7;
  p.c = 0.6;
  p.x_beta = 0.02;
  p.r_beta2 = 0.01;
  p.gust = true;
  p.density = 1.225;
  p.normal_modes = false;  // assumed coordinates; the elastic ones are transformed below
  p.EI *= ei_scale;
  return p;
}
}  // namespace

int main(int argc, char** argv) {
  const bool check = argc == 4 && std::string(argv[1]) == "--check";
  if (argc != 2 && !check) {
    std::fprintf(stderr, "usage: ase_make_free_flyer DIR | ase_make_free_flyer --check SHIPPED_DIR DIR\n");
    return 2;
  }
  const std::string dir = argv[check ? 3 : 1];
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);  // an error shows when the files are written
  const std::vector<double> kv = {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3,
                                  0.5,   0.7,   1.0,   1.5,  2.0,  3.0,  5.0, 10.0};
  const Eigen::VectorXd k = Eigen::Map<const Eigen::VectorXd>(kv.data(), Eigen::Index(kv.size()));
  const ase::models::ModelData m = ase::models::strip_wing(params(1.0), k);
  // K is linear in EI: the bending-stiffness design variable's dK is K(2 EI) - K(EI)
  const Eigen::MatrixXd dK = ase::models::strip_wing(params(2.0), k).structure.Khh - m.structure.Khh;
  const Eigen::Index n = m.table.nh;  // 10: bending 1-3, torsion 1-3, plunge, pitch, uncoupled 1-2
  const Eigen::Index plunge = 6, pitch = 7;

  // normal modes of the elastic and uncoupled coordinates (rigid plunge and pitch kept)
  // in an interleaved order (bending 1-2, uncoupled 1, bending 3, torsion 1, uncoupled 2,
  // torsion 2-3): the eigensolver's reflections then mix the decoupled coordinates and
  // cancel them again to round-off, as a NASTRAN eigenvector has it
  const std::vector<Eigen::Index> el = {0, 1, 8, 2, 3, 9, 4, 5};
  const Eigen::Index ne = Eigen::Index(el.size());
  Eigen::MatrixXd Ke(ne, ne), Me(ne, ne);
  for (Eigen::Index a = 0; a < ne; ++a)
    for (Eigen::Index b = 0; b < ne; ++b) {
      Ke(a, b) = m.structure.Khh(el[size_t(a)], el[size_t(b)]);
      Me(a, b) = m.structure.Mhh(el[size_t(a)], el[size_t(b)]);
    }
  const auto modes = ase::modal::modified_modes(Ke, Me);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index a = 0; a < ne; ++a)
    for (Eigen::Index b = 0; b < ne; ++b) P(el[size_t(a)], el[size_t(b)]) = modes.psi(a, b);
  P(plunge, plunge) = 1.0;
  P(pitch, pitch) = 1.0;

  auto sym = [](const Eigen::MatrixXd& x) { return Eigen::MatrixXd(0.5 * (x + x.transpose())); };
  const Eigen::MatrixXd Mhh = sym(P.transpose() * m.structure.Mhh * P);
  Eigen::MatrixXd Khh = sym(P.transpose() * m.structure.Khh * P);
  Khh.row(plunge).setZero();  // rigid-body rows and columns are exactly zero in K
  Khh.col(plunge).setZero();
  Khh.row(pitch).setZero();
  Khh.col(pitch).setZero();
  // 1 % of critical structural damping in each elastic and uncoupled mode (the normal modes
  // are mass-normalized: B_jj = 2 zeta omega_j); none in the rigid-body modes
  Eigen::MatrixXd Bhh = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index a = 0; a < ne; ++a)
    Bhh(el[size_t(a)], el[size_t(a)]) = 2.0 * 0.01 * std::sqrt(std::max(modes.omega2(a), 0.0));
  const Eigen::MatrixXd Mhc = P.transpose() * m.structure.Mhc;
  const Eigen::MatrixXd dKh = sym(P.transpose() * dK * P);
  const ase::AeroTable t = ase::modal::transform(m.table, P);  // (2.42)

  std::vector<ase::io::Op4Matrix> mats = {
      ase::io::Op4Matrix::from_real("MHH", Mhh), ase::io::Op4Matrix::from_real("KHH", Khh),
      ase::io::Op4Matrix::from_real("BHH", Bhh), ase::io::Op4Matrix::from_real("MHC", Mhc), ase::io::Op4Matrix::from_real("DKBEND", dKh)};
  const double mach[2] = {0.3, 0.6};
  for (double M : mach) {
    const double pg = 1.0 / std::sqrt(1.0 - M * M);
    for (const Eigen::MatrixXcd& q : t.Q)  // ase's P = -q Q xi; NASTRAN's QHH is +q Q: negate
      mats.push_back(ase::io::Op4Matrix::from_complex(
          "QHH", Eigen::MatrixXcd((-pg * q).array() + std::complex<double>(0.0, 0.0))));  // no -0
  }
  ase::io::Op4WriteOptions wo;
  wo.digits = 9;  // 1P,5E16.9
  ase::io::write_op4(dir + "/free-flyer.op4", mats, wo);

  // sensors in assumed coordinates, then in the modal basis: phi_h = phi_a P (Eqs. 4.6-4.8)
  Eigen::RowVectorXd pitch_a = Eigen::RowVectorXd::Zero(n), tip_a = Eigen::RowVectorXd::Zero(n);
  pitch_a(pitch) = 1.0;  // fuselage pitch attitude (the torsion shapes vanish at the root)
  for (Eigen::Index j = 0; j < 3; ++j) tip_a(j) = 1.0;  // H_i(L) = 1 - cos(gamma_i) = 1
  tip_a(plunge) = 1.0;                                  // tip plunge at the elastic axis, / b_r
  const Eigen::RowVectorXd pitch_h = pitch_a * P, tip_h = tip_a * P;

  std::string ks = "[";
  for (size_t l = 0; l < kv.size(); ++l) ks += (l ? ", " : "") + num(kv[l]);
  ks += "]";
  auto model = [&](const std::string& name, int block) {
    std::ofstream f(dir + "/" + name);
    const std::string op4 = "\"free-flyer.op4\"";
    f << "{\n  \"format\": \"ase-model-1\",\n"
      << "  \"name\": \"free-flying strip-theory wing with a flap and a gust column, Mach " << mach[block]
      << " (generated by examples/data/make_free_flyer.cpp; not a NASTRAN run)\",\n"
      << "  \"units\": \"m, s, kg\",\n"
      << "  \"structure\": {\"Mhh\": {\"op4\": " << op4 << ", \"name\": \"MHH\"},\n"
      << "                \"Khh\": {\"op4\": " << op4 << ", \"name\": \"KHH\"},\n"
      << "                \"Bhh\": {\"op4\": " << op4 << ", \"name\": \"BHH\"},\n"
      << "                \"Mhc\": {\"op4\": " << op4 << ", \"name\": \"MHC\"}},\n"
      << "  \"aero\": {\"k\": " << ks << ", \"semichord\": " << num(m.semichord) << ", \"ng\": 1,\n"
      << "           \"op4\": {\"file\": " << op4 << ", \"name\": \"QHH\", \"layout\": \"list\", "
      << "\"occurrences\": {\"first\": " << block * int(kv.size()) << ", \"count\": " << kv.size() << "}}},\n"
      << "  \"rfa\": {\"method\": \"minimum_state\", \"lag_count\": 4},\n"
      << "  \"actuators\": [{\"name\": \"flap\", \"a1\": 190, \"a2\": 17000, \"a3\": 500000}],\n"
      << "  \"sensors\": [{\"name\": \"pitch_rate\", \"kind\": \"velocity\", \"phi\": " << list(pitch_h) << "},\n"
      << "              {\"name\": \"tip_acceleration\", \"kind\": \"acceleration\", \"phi\": " << list(tip_h)
      << "}],\n"
      << "  \"gains\": [[-0.02, 0.0]],\n"
      << "  \"design_variables\": [{\"name\": \"bending_stiffness\", \"value\": 1.0, \"step\": 0.05, "
      << "\"dK\": {\"op4\": " << op4 << ", \"name\": \"DKBEND\"}}],\n"
      << "  \"flight\": {\"velocities\": [20, 40, 60, 80, 100, 120, 140, 160, 180, 200, 220, 240, 260, 280, 300], "
      << "\"density\": " << num(m.density) << ", \"n_dev\": 4, \"mach\": " << mach[block] << "},\n"
      << "  \"gust\": {\"model\": \"dryden\", \"scale_length\": 762, \"rms\": 2, \"velocity\": 100,\n"
      << "           \"rigid_body\": {\"delete_modes\": [" << plunge << "], \"zero_root_mode\": " << pitch << "}}\n}\n";
    return bool(f);
  };
  if (!model("free-flyer.json", 0) || !model("free-flyer-m06.json", 1)) {
    std::fprintf(stderr, "ase_make_free_flyer: cannot write the model files in '%s'\n", dir.c_str());
    return 1;
  }
  if (check) {
    const ase::io::Op4File a = ase::io::read_op4(std::string(argv[2]) + "/free-flyer.op4");
    const ase::io::Op4File b = ase::io::read_op4(dir + "/free-flyer.op4");
    if (a.matrices.size() != b.matrices.size()) {
      std::fprintf(stderr, "ase_make_free_flyer --check: %zu matrices shipped, %zu generated\n", a.matrices.size(),
                   b.matrices.size());
      return 1;
    }
    for (size_t i = 0; i < a.matrices.size(); ++i) {
      const ase::io::Op4Matrix &x = a.matrices[i], &y = b.matrices[i];
      const bool same_shape = x.name == y.name && x.type == y.type && x.rows() == y.rows() && x.cols() == y.cols();
      const double scale = std::max(x.values.cwiseAbs().maxCoeff(), 1e-300);
      const double diff = same_shape ? (x.values - y.values).cwiseAbs().maxCoeff() / scale : 1.0;
      if (!same_shape || !(diff <= 1e-8)) {
        std::fprintf(stderr, "ase_make_free_flyer --check: matrix %zu (%s) differs: %s, relative difference %.3g\n", i,
                     x.name.c_str(), same_shape ? "same shape" : "name, type or shape", diff);
        return 1;
      }
    }
    std::printf("ase_make_free_flyer --check: %zu matrices agree with the shipped file (1e-8 of each largest entry)\n",
                a.matrices.size());
  }
  return 0;
}
