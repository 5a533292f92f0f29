#pragma once
/// \file synthetic.hpp
/// \brief Synthetic aerodynamic tables generated exactly from a known rational
/// model (3.2): the independent reference for the chapter-3 fitter (exact
/// recovery) and the scalable input of the benchmarks.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/approximation.hpp"

namespace ase::models {

/// \brief Form of the generating rational model.
enum class SyntheticForm {
  minimum_state,  ///< full D (nh+nL) x n_l, distinct roots
  roger           ///< Eq. (3.4): D_h = [I I ...], repeated roots, n_a = n_l nh
};

/// \brief Options of synthetic_rational().
struct SyntheticOptions {
  Eigen::Index nh = 3;     ///< structural modes
  Eigen::Index nc = 0;     ///< control columns
  Eigen::Index ng = 0;     ///< gust columns (A2 = 0 on them)
  Eigen::Index nl = 0;     ///< load rows
  Eigen::Index lags = 4;   ///< distinct lag roots n_l
  SyntheticForm form = SyntheticForm::minimum_state;
  /// Lag roots (negative, distinct); empty: random in -k_max [0.05, 1.5].
  Eigen::VectorXd roots;
  unsigned seed = 1;       ///< random seed (std::mt19937)
  double semichord = 1.0;  ///< semichord stored in the table
  bool zero_A2 = false;    ///< A2 = 0 in every column (e.g. to test RealZero)
  bool zero_A1 = false;    ///< A1 = 0 in every column
};

/// \brief A synthetic model: the generating approximation and its table.
struct SyntheticModel {
  rfa::Approximation<double> truth;  ///< exact rational model
  Eigen::VectorXd roots;             ///< the n_l distinct roots
  AeroTable table;                   ///< Q(ik_l) = truth evaluated at p = i k_l
};

/// \brief Generate a random stable rational model and tabulate it at k.
///
/// Entries of A0, A1, A2, D, E are uniform in [-1, 1] (A2 scaled by 0.1 so the
/// k^2 term does not dominate at the highest k). Deterministic for a seed.
ASE_INLINE SyntheticModel synthetic_rational(const SyntheticOptions& o, const Eigen::VectorXd& k);

}  // namespace ase::models

#if !ASE_COMPILED
#include "ase/models/synthetic-inl.hpp"
#endif
