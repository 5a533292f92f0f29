#pragma once
/// \file synthetic.hpp
/// \brief Synthetic aerodynamic tables generated exactly from a known rational
/// model (3.2): the independent reference for the chapter-3 fitter (exact
/// recovery) and the scalable input of the benchmarks.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/dependent.hpp"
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
template <class Defer = void>
SyntheticModel synthetic_rational(const SyntheticOptions& o, const Eigen::VectorXd& k) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  const char* where = "ase::models::synthetic_rational";
  ASE_THROW_UNLESS(o.nh >= 1, where << ": argument 'nh' must be >= 1; found " << o.nh);
  ASE_THROW_UNLESS(o.nc >= 0 && o.ng >= 0 && o.nl >= 0,
                   where << ": arguments 'nc', 'ng', 'nl' must be >= 0; found " << o.nc << ", "
                         << o.ng << ", " << o.nl);
  ASE_THROW_UNLESS(k.size() >= 1, where << ": argument 'k' must hold at least one reduced "
                                           "frequency; found none");
  validate::finite(where, "k", k);
  validate::strictly_increasing(where, "k", k);
  ASE_THROW_UNLESS(k(0) >= 0, where << ": argument 'k' must be non-negative; found k[0] = " << k(0));
  std::mt19937 gen(o.seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](Eigen::Index r, Eigen::Index c) {
    MatrixXd m(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) m(i, j) = U(gen);
    return m;
  };
  const double kmax = std::max(k.maxCoeff(), 1e-3);
  VectorXd roots = o.roots;
  if (roots.size() == 0) {
    ASE_THROW_UNLESS(o.lags >= 1, where << ": argument 'lags' must be >= 1; found " << o.lags);
    roots.resize(o.lags);
    std::uniform_real_distribution<double> u(0.2, 0.8);
    for (Eigen::Index n = 0; n < o.lags; ++n)
      roots(n) = -kmax * (0.05 + 1.45 * (double(n) + u(gen)) / double(o.lags));
  }
  for (Eigen::Index n = 0; n < roots.size(); ++n)
    ASE_THROW_UNLESS(std::isfinite(roots(n)) && roots(n) < 0,
                     where << ": argument 'roots' must be negative; found roots[" << n
                           << "] = " << roots(n));
  const Eigen::Index rows = o.nh + o.nl, cols = o.nh + o.nc + o.ng, n_lags = roots.size();
  SyntheticModel m;
  m.roots = roots;
  rfa::Approximation<double>& a = m.truth;
  a.nh = o.nh; a.nc = o.nc; a.ng = o.ng; a.nl = o.nl;
  a.A0 = rnd(rows, cols);
  a.A1 = rnd(rows, cols);
  a.A2 = 0.1 * rnd(rows, cols);
  if (o.zero_A1) a.A1.setZero();
  if (o.zero_A2) a.A2.setZero();
  a.A2.rightCols(o.ng).setZero();  // gust columns: A_G2 = 0 (chapter 7)
  if (o.form == SyntheticForm::minimum_state) {
    a.R = roots;
    a.D = rnd(rows, n_lags);
    a.E = rnd(n_lags, cols);
  } else {
    const Eigen::Index na = n_lags * o.nh;
    a.R.resize(na);
    a.D = MatrixXd::Zero(rows, na);
    for (Eigen::Index n = 0; n < n_lags; ++n)
      for (Eigen::Index i = 0; i < o.nh; ++i) {
        a.R(n * o.nh + i) = roots(n);
        a.D(i, n * o.nh + i) = 1.0;
      }
    a.D.bottomRows(o.nl) = rnd(o.nl, na);
    a.E = rnd(na, cols);
  }
  AeroTable& t = m.table;
  t.k = k;
  t.nh = o.nh; t.nc = o.nc; t.ng = o.ng; t.nl = o.nl;
  t.semichord = o.semichord;
  t.Q.resize(std::size_t(k.size()));
  MatrixXd re, im;
  for (Eigen::Index l = 0; l < k.size(); ++l) {
    a.evaluate_ik(k(l), re, im);
    t.Q[std::size_t(l)] = re.template cast<std::complex<double>>() +
                          std::complex<double>(0, 1) * im.template cast<std::complex<double>>();
  }
  return m;
}

}  // namespace ase::models
