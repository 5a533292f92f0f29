#pragma once
/// \file k_method.hpp
/// \brief Exact frequency-domain flutter solution (k-method) with the aerodynamics
/// evaluated exactly at every k: the reference that chapters 3-5 are validated against.
///
/// For real reduced frequency k and airspeed V the flutter determinant is
/// \f[ \det\big[-\omega^2 M_{hh} + i\omega B_{hh} + (1 + i g) K_{hh} + q\,Q_{hh}(ik)\big] = 0,
///     \quad q = \tfrac12\rho V^2,\; \omega = kV/b, \f]
/// (cf. the flutter determinant of Eq. (3.31)). Dividing by -ω² gives, at each k, the
/// eigenproblem \f$ [M - iB/\omega - \tfrac{\rho b^2}{2k^2} Q(ik)]\,z = \lambda K z \f$ with
/// \f$ \lambda = (1+ig)/\omega^2 \f$; g is the artificial structural damping needed for
/// harmonic motion. Flutter is where g of a branch crosses zero from negative to
/// positive with increasing speed. At g = 0 the solution is an exact root of the
/// undamped flutter determinant (the p-k and k methods coincide there), so refining
/// the crossing to round-off gives the exact flutter point of the model.
///
/// The scan over k and the refinement of each crossing are the library's shared
/// crossing scan and Illinois root finder (core/bracketing.hpp); a crossing is a
/// flutter::Crossing (boundary.hpp) with the k-method's extra data (KMethodCrossing).

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/decompositions.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/flutter/sweep.hpp"

namespace ase::flutter {

/// \brief Options of k_method().
struct KMethodOptions {
  double k_min = 0.01;   ///< lowest reduced frequency scanned (> 0; highest speed)
  double k_max = 3.0;    ///< highest reduced frequency scanned (lowest speed)
  int n_k = 300;         ///< scan points, logarithmically spaced (>= 2)
  double k_tol = 1e-14;  ///< relative tolerance on k of the refined crossing
  int max_iter = 200;    ///< iterations of the crossing refinement and of the damping fixed point (>= 1)
  double residual_tol = 1e-8;  ///< accepted relative smallest singular value of the flutter matrix
  /// A branch is neutral while |g| <= g_tol: modes without aerodynamic coupling have
  /// round-off g of either sign, which is not a crossing.
  double g_tol = 1e-9;
};

/// \brief One zero crossing of the artificial damping g of a k-method branch: a
/// flutter::Crossing (speed(), omega(), onset, branch, point = first scan point past
/// the crossing, condition) plus the k-method's own data.
///
/// `velocity` and `velocity_refined` (and the frequencies) hold the same refined value:
/// the k-method has no separate interpolated estimate; refine_status is the root
/// finder's status, `status` adds the residual check.
struct KMethodCrossing : Crossing {
  double k = 0;                 ///< reduced frequency ω b / V
  double dynamic_pressure = 0;  ///< q = ρ V² / 2
  double residual = 0;          ///< σ_min / σ_max of the flutter matrix at the crossing
  Status status = Status::ok;   ///< ok, or not_converged if the refinement or the residual check failed
  Eigen::VectorXcd mode;        ///< flutter mode (right null vector), max entry 1
};

/// \brief Result of k_method(): the lowest-speed flutter onset and the scan.
struct KMethodResult {
  Status status = Status::no_crossing;  ///< ok; no_crossing (no onset in [k_min, k_max]); not_converged
  std::string message;                  ///< details when status != ok
  double speed = 0, frequency = 0, k = 0, dynamic_pressure = 0;  ///< lowest onset
  Eigen::Index branch = -1;             ///< its branch
  double residual = 0;                  ///< relative σ_min of the flutter matrix there
  Eigen::VectorXcd mode;                ///< flutter mode
  std::vector<KMethodCrossing> crossings;  ///< all crossings (onsets and recoveries), by speed
  // V-g scan (rows: scan points, decreasing k; columns: branches)
  Eigen::VectorXd scan_k;               ///< scanned k (decreasing)
  Eigen::MatrixXd scan_speed, scan_frequency, scan_g;  ///< per scan point and branch (NaN = invalid)
};

namespace detail {

/// λ of every branch at k, matched to `prev` (nearest), with the damping fixed point.
/// Returns false for a branch whose λ has Re <= 0 (no real frequency).
ASE_INLINE void k_method_branches(const Eigen::MatrixXd& M,
                       const Eigen::MatrixXd& K,
                       const Eigen::MatrixXd& B,
                       const Eigen::MatrixXcd& Qhh, double rho,
                       double b, double k, const Eigen::VectorXcd* prev, int max_iter,
                       Eigen::VectorXcd& lambda, Eigen::MatrixXcd& modes);

}  // namespace detail

/// \brief Exact k-method flutter solution for generalized matrices and an exact Q(ik).
/// \param M, K, B generalized mass, stiffness, viscous damping (n x n, M and K symmetric)
/// \param Q callable k -> Q(ik) (at least n x n; the top-left n x n block is used)
/// \param density ρ; \param semichord b (k = ω b / V)
ASE_INLINE KMethodResult k_method(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                                         const Eigen::MatrixXd& B,
                                         const std::function<Eigen::MatrixXcd(double)>& Q,
                                         double density, double semichord,
                                         const KMethodOptions& opt = {});

/// \brief Exact k-method flutter solution of a model: `model` is a models::ModelData
/// (models/typical_section.hpp) or any type with its members `structure.Mhh`,
/// `structure.Khh`, `structure.Bhh`, `exact` (callable k -> Q(ik)), `density` and
/// `semichord`.
/// \tparam Model the model's type
template <class Model>
KMethodResult k_method(const Model& model, const KMethodOptions& opt = {}) {
  ASE_THROW_UNLESS(bool(model.exact), "ase::flutter::k_method: argument 'model.exact' must be "
                                      "set; found an empty function");
  return k_method(model.structure.Mhh, model.structure.Khh, model.structure.Bhh, model.exact,
                  model.density, model.semichord, opt);
}

}  // namespace ase::flutter

#if !ASE_COMPILED
#include "ase/flutter/k_method-inl.hpp"
#endif
