#pragma once
/// \file aero_table.hpp
/// \brief ase::AeroTable: tabulated generalized aerodynamic force coefficients
/// Q(ik) at a list of reduced frequencies, the input of chapter 3.
///
/// Each matrix is the merged AFC matrix of Eq. (3.1) at one k:
/// \f[ Q(ik_\ell) = \begin{bmatrix} Q_{hh} & Q_{hc} & Q_{hG} \\ Q_{Lh} & Q_{Lc} & Q_{LG} \end{bmatrix} \f]
/// of size (nh + nL) x (nh + nc + nG). Sign convention (2.38): the aerodynamic
/// force is P = -q Q ξ - q Q_hc δ - (q/V) Q_hG w_G, with k = ω b / V on the
/// reference semichord b.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/validate.hpp"

namespace ase {

/// \brief Tabulated Q(ik) with its row/column partition (nh, nc, nG | nh, nL).
struct AeroTable {
  Eigen::VectorXd k;                 ///< reduced frequencies (semichord), strictly increasing, >= 0
  std::vector<Eigen::MatrixXcd> Q;   ///< one merged matrix per k, (nh+nL) x (nh+nc+nG)
  Eigen::Index nh = 0;               ///< structural modes (rows and first columns)
  Eigen::Index nc = 0;               ///< control-surface columns
  Eigen::Index ng = 0;               ///< gust columns
  Eigen::Index nl = 0;               ///< section-load rows n_L (not the lag count, which the code calls n_lags)
  double semichord = 1.0;            ///< reference semichord b on which k is defined
  std::vector<std::string> column_names;  ///< optional, nh+nc+nG names
  std::vector<std::string> row_names;     ///< optional, nh+nL names

  /// Number of tabulated reduced frequencies.
  Eigen::Index size() const noexcept { return k.size(); }
  /// Number of rows (nh + nL) and columns (nh + nc + nG) of each Q.
  Eigen::Index rows() const noexcept { return nh + nl; }
  Eigen::Index cols() const noexcept { return nh + nc + ng; }

  /// Blocks of the i-th matrix (copies; cheap at these sizes).
  Eigen::MatrixXcd Qhh(Eigen::Index i) const { return Q[size_t(i)].topLeftCorner(nh, nh); }
  Eigen::MatrixXcd Qhc(Eigen::Index i) const { return Q[size_t(i)].block(0, nh, nh, nc); }
  Eigen::MatrixXcd QhG(Eigen::Index i) const { return Q[size_t(i)].block(0, nh + nc, nh, ng); }
  Eigen::MatrixXcd QLh(Eigen::Index i) const { return Q[size_t(i)].block(nh, 0, nl, nh); }
  Eigen::MatrixXcd QLc(Eigen::Index i) const { return Q[size_t(i)].block(nh, nh, nl, nc); }
  Eigen::MatrixXcd QLG(Eigen::Index i) const { return Q[size_t(i)].block(nh, nh + nc, nl, ng); }

  /// \brief Throws ase::invalid_input unless the table is consistent: k strictly
  /// increasing and >= 0, one finite matrix of the partition's shape per k, b > 0.
  void validate(const char* where = "ase::AeroTable") const {
    ASE_THROW_UNLESS(nh >= 0 && nc >= 0 && ng >= 0 && nl >= 0,
                     where << ": partition sizes must be non-negative; found nh=" << nh
                           << " nc=" << nc << " ng=" << ng << " nl=" << nl);
    validate::reduced_frequencies(where, "k", k);
    validate::positive(where, "semichord", semichord);
    validate::size(where, "Q (number of matrices)", Eigen::Index(Q.size()), k.size());
    for (size_t i = 0; i < Q.size(); ++i) {
      const std::string name = "Q[" + std::to_string(i) + "]";
      validate::shape(where, name, Q[i], rows(), cols());
      validate::finite(where, name, Q[i]);
    }
    ASE_THROW_UNLESS(column_names.empty() || Eigen::Index(column_names.size()) == cols(),
                     where << ": argument 'column_names' must have " << cols()
                           << " entries or none; found " << column_names.size());
    ASE_THROW_UNLESS(row_names.empty() || Eigen::Index(row_names.size()) == rows(),
                     where << ": argument 'row_names' must have " << rows()
                           << " entries or none; found " << row_names.size());
  }
};

}  // namespace ase
