#pragma once
// The shared BAH wing (NASTRAN HA145B, ../shared/data/bah-wing-ha145b.op4) as the tests use
// it: MHH, KHH, no damping, QHHL at its 7 k on the semichord 65.616 in, and the sweep of the
// tests (2000..30000 in/s, sea-level density in lbf s^2/in^4). The file is not part of the
// project: load() returns false when it is absent, and the test is skipped with a message.
#include <fstream>
#include <string>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/io/nastran_aero.hpp"
#include "ase/io/op4_reader.hpp"
#include "ase/modal/generalized.hpp"

namespace ase_test {

struct BahWing {
  ase::modal::GeneralizedMatrices<double> structure;
  ase::AeroTable table;
  ase::flutter::SweepCase sweep;  ///< 8 major velocities 2000..30000 in/s; n_dev 8
  std::string path;

  /// Reads the file; false (and nothing read) when it is not there.
  bool load() {
    path = std::string(ASE_SHARED_DATA_DIR) + "/bah-wing-ha145b.op4";
    if (!std::ifstream(path).good()) return false;
    const ase::io::Op4File f = ase::io::read_op4(path);
    structure.Mhh = f.find("MHH").at(0)->real();
    structure.Khh = f.find("KHH").at(0)->real();
    const Eigen::Index n = structure.Mhh.rows();
    structure.Bhh = Eigen::MatrixXd::Zero(n, n);
    structure.Mhc = Eigen::MatrixXd::Zero(n, 0);
    structure.psi = Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd k(7);
    k << 0.000001, 0.001, 0.05, 0.1, 0.2, 0.5, 1.0;
    table = ase::io::split_aero_table(*f.find("QHHL").at(0), k, 65.616);
    sweep.velocities.resize(8);
    sweep.velocities << 2000, 6000, 10000, 14000, 18000, 22000, 26000, 30000;
    sweep.n_dev = 8;
    sweep.density = 1.1092e-7;
    sweep.semichord = 65.616;
    return true;
  }
};

}  // namespace ase_test
