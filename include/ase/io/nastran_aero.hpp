#pragma once
/// \file nastran_aero.hpp
/// \brief NASTRAN's tabulated generalized aerodynamics as an ase::AeroTable: the split of one
/// OUTPUT4 matrix (QHHL with every k side by side or stacked) or of a list of per-k matrices
/// (one QHH per k) into the blocks of Eq. (3.1).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/io/op4.hpp"

namespace ase::io {

/// \brief How the tabulated Q blocks sit in one OUTPUT4 matrix.
enum class AeroLayout {
  automatic,     ///< side by side if NCOL = nk * NROW-partition columns, else stacked
  side_by_side,  ///< NCOL = nk * ncols_block: [Q(k1) Q(k2) ...] (QHHL as the BAH file holds it)
  stacked        ///< NROW = nk * nrows_block: [Q(k1); Q(k2); ...]
};

/// \brief The row/column partition of each Q block, Eq. (3.1): rows nh + nL,
/// columns nh + nc + nG. nh = -1 takes the block's row count minus nl.
struct AeroPartition {
  Eigen::Index nh = -1;  ///< structural modes (-1: all rows not claimed by nl)
  Eigen::Index nc = 0;   ///< control columns
  Eigen::Index ng = 0;   ///< gust columns
  Eigen::Index nl = 0;   ///< load rows
  AeroLayout layout = AeroLayout::automatic;
  /// NASTRAN's QHH enters its flutter equation as [M p² + B p + K - q Q] u = 0,
  /// i.e. the aerodynamic force is +q Q u, opposite to ase's P = -q Q ξ of
  /// Eq. (2.38): the blocks are negated on the way in. False: the file already
  /// holds Q in ase's sign (e.g. written by ase).
  bool nastran_sign = true;
};

/// \brief Splits one OUTPUT4 matrix holding nk tabulated blocks Q(i k_l) into
/// an ase::AeroTable with k and the semichord b (k = ω b / V).
///
/// NASTRAN's QHHL holds nk blocks of NROW rows side by side. A stacked layout
/// (blocks one under the other) is also accepted. The partition gives nh, nc,
/// nG, nL of each block (Eq. 3.1); with the defaults each block is square Qhh.
/// By default the blocks are negated from NASTRAN's sign to ase's (see
/// AeroPartition::nastran_sign).
ASE_INLINE AeroTable split_aero_table(const Op4Matrix& q, const Eigen::VectorXd& k, double semichord,
                                      const AeroPartition& part = {});

/// \brief Builds an ase::AeroTable from one matrix per reduced frequency, taking
/// them over (the table holds them, negated in place from NASTRAN's sign unless
/// AeroPartition::nastran_sign is false): no copy of the blocks is made.
ASE_INLINE AeroTable aero_table_from_list(std::vector<Eigen::MatrixXcd> blocks, const Eigen::VectorXd& k, double semichord,
                                          const AeroPartition& part = {});

/// \brief Builds an ase::AeroTable from one OUTPUT4 matrix per reduced
/// frequency (e.g. the repeated QHH of a file, Op4File::find("QHH")); the table
/// holds copies, the matrices stay with their file.
ASE_INLINE AeroTable aero_table_from_list(const std::vector<const Op4Matrix*>& blocks, const Eigen::VectorXd& k,
                                          double semichord, const AeroPartition& part = {});


}  // namespace ase::io

#if !ASE_COMPILED
#include "ase/io/nastran_aero-inl.hpp"
#endif
