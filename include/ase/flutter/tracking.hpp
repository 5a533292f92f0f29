#pragma once
/// \file tracking.hpp
/// \brief Root-branch tracking between neighbouring velocities of a flutter
/// sweep (Section 5.3): a unique assignment (Hungarian method) on a cost that
/// combines eigenvalue proximity to a predicted root and eigenvector correlation.
///
/// The manual's rule (the same-branch root is the nearest among five
/// neighbours in the eigenvalue vector) mixes branches when roots come close.
/// Here every root of the previous velocity is matched to exactly one root of the
/// current one, minimizing the total cost
/// \f[ c_{ij} = \frac{|\hat\lambda_i - \lambda_j|}{|\hat\lambda_i| + |\lambda_j| + s_0}
///            + w\,(1 - \mathrm{MAC}(X_i, X_j)), \f]
/// where \f$ \hat\lambda_i \f$ is the linear extrapolation of branch i from the two
/// previous velocities and MAC the modal assurance criterion of the eigenvectors.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"

namespace ase::flutter {

/// \brief Minimum-cost perfect assignment of an n x n cost matrix (Hungarian
/// method with potentials, O(n³)).
/// \return col[i]: the column assigned to row i
ASE_INLINE std::vector<Eigen::Index> assignment(const Eigen::MatrixXd& cost);

/// \brief Options of the branch cost.
struct TrackingOptions {
  double vector_weight = 1.0;         ///< w: weight of 1 - MAC against the eigenvalue distance
  Eigen::Index correlation_rows = 0;  ///< MAC over the first rows of the eigenvectors (0: all)
  double scale_floor = 1e-6;          ///< s_0 = scale_floor * max |λ| (keeps zero roots finite)
};

/// \brief Modal assurance criterion |a^H b|² / (|a|² |b|²) over the first `rows` entries.
ASE_INLINE double mac(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b, Eigen::Index rows = 0);

/// \brief Branch cost matrix c_ij (see the file comment).
/// \param predicted  n predicted roots of the branches (row i)
/// \param prev_vectors n x n eigenvectors of the branches at the previous velocity (column i)
/// \param values,vectors roots and eigenvectors at the current velocity (column j)
ASE_INLINE Eigen::MatrixXd branch_cost(const Eigen::VectorXcd& predicted, const Eigen::MatrixXcd& prev_vectors,
                            const Eigen::VectorXcd& values, const Eigen::MatrixXcd& vectors,
                            const TrackingOptions& opt = {});

namespace detail {
/// Columns of `v` as real vectors when they are real or come in conjugate pairs (as the
/// eigenvectors of a real matrix: column j+1 the exact conjugate of column j): p holds
/// the real parts and the imaginary parts of the first of each pair, column j of v is
/// p.col(re[j]) + i sgn[j] p.col(im[j]) (im[j] < 0: real). False for any other column.
ASE_INLINE bool real_basis(const Eigen::MatrixXcd& v, Eigen::Index rows, Eigen::MatrixXd& p,
                           std::vector<Eigen::Index>& re, std::vector<Eigen::Index>& im,
                           std::vector<double>& sgn);
}  // namespace detail

/// \brief MAC of every column of `a` with every column of `b` over the first `rows`
/// entries (0: all): m(i, j) = |a_i^H b_j|² / (|a_i|² |b_j|²), 0 where a column is zero.
///
/// One product a^H b instead of a.cols() * b.cols() dot products (flutter_sweep()
/// computes it for consecutive sweep points in its worker threads). When both hold
/// real columns and conjugate pairs (eigenvectors of real matrices) the product is a
/// real one of the real and imaginary parts of one column per pair: a quarter of the flops.
ASE_INLINE Eigen::MatrixXd mac_matrix(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b, Eigen::Index rows = 0);

/// \brief Branch cost matrix c_ij (see the file comment) from precomputed correlations.
/// \param predicted  n predicted roots of the branches (row i)
/// \param correlation n x n MAC of branch i's vector at the previous velocity with the
///        current vector j (mac_matrix()), or empty: eigenvalue distance only
/// \param values roots at the current velocity (column j)
/// Equals branch_cost() up to the rounding of the MAC.
ASE_INLINE Eigen::MatrixXd branch_cost_mac(const Eigen::VectorXcd& predicted, const Eigen::MatrixXd& correlation,
                                const Eigen::VectorXcd& values, const TrackingOptions& opt = {});

}  // namespace ase::flutter

#if !ASE_COMPILED
#include "ase/flutter/tracking-inl.hpp"
#endif
