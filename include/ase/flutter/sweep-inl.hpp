#pragma once
/// \file sweep-inl.hpp
/// \brief Definitions of <ase/flutter/sweep.hpp> (core/config.hpp, `ASE_INLINE`).

#include <algorithm>
#include <cmath>

#include "ase/core/validate.hpp"
#include "ase/flutter/sweep.hpp"

namespace ase::flutter {

ASE_INLINE Eigen::VectorXd sweep_velocities(const Eigen::VectorXd& major, int n_dev) {
  const char* where = "ase::flutter::sweep_velocities";
  ASE_THROW_UNLESS(major.size() >= 1,
                   where << ": argument 'velocities' must hold at least one velocity; found none");
  validate::finite(where, "velocities", major);
  validate::strictly_increasing(where, "velocities", major);
  ASE_THROW_UNLESS(major(0) > 0, where << ": argument 'velocities' must be positive; found V[0] = "
                                       << major(0));
  ASE_THROW_UNLESS(n_dev >= 1, where << ": argument 'n_dev' must be >= 1; found " << n_dev);
  const Eigen::Index nv = major.size();
  Eigen::VectorXd v((nv - 1) * n_dev + 1);
  Eigen::Index c = 0;
  for (Eigen::Index m = 0; m + 1 < nv; ++m)
    for (int k = 1; k <= n_dev; ++k)
      v(c++) = major(m) + (major(m + 1) - major(m)) / n_dev * (k - 1);
  v(c) = major(nv - 1);
  return v;
}

ASE_INLINE InitialInstability initial_instability(const FlutterSweep& s, const SweepOptions& o) {
  return detail::initial_instability_of(s, o);
}

}  // namespace ase::flutter
