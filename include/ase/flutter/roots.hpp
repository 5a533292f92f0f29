#pragma once
/// \file roots.hpp
/// \brief Roots of a system matrix (open-loop A_ae of Eq. (4.5) or closed-loop
/// Ā_v of Eq. (4.33)), their damping γ = Re λ / Im λ and the flutter
/// constraints of Eq. (5.1).

#include <algorithm>
#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "ase/core/config.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/core/flight_condition.hpp"

namespace ase::flutter {

/// \brief Whether a system matrix is the open-loop plant or the closed loop.
enum class Loop { open, closed };

/// \brief Short name of a Loop value ("open" / "closed").
inline const char* to_string(Loop l) noexcept { return l == Loop::open ? "open" : "closed"; }

/// \brief Eigenvalues (and optionally right eigenvectors) of a real system matrix.
struct Roots {
  Eigen::VectorXcd values;   ///< all n eigenvalues, in the order of the eigen-solver
  Eigen::MatrixXcd vectors;  ///< n x n right eigenvectors (unit 2-norm columns), or empty
  Status status = Status::ok;  ///< not_converged or not_finite if the eigen-solver failed
  std::string message;         ///< why, when status != ok
};

/// \brief Damping ratio of Eq. (5.1), \f$ \gamma = \mathrm{Re}\,\lambda / \mathrm{Im}\,\lambda \f$.
///
/// Defined for Im λ ≠ 0; for a real root it returns ±infinity with the sign of
/// Re λ (0 for λ = 0), never NaN.
inline double damping(std::complex<double> lambda) noexcept {
  if (lambda.imag() != 0.0) return lambda.real() / std::abs(lambda.imag());
  if (lambda.real() == 0.0) return 0.0;
  return lambda.real() > 0 ? std::numeric_limits<double>::infinity()
                           : -std::numeric_limits<double>::infinity();
}

/// \brief Roots of a real square system matrix.
/// \param A system matrix (A_ae of (4.5) or Ā_v of (4.33))
/// \param with_vectors also compute the right eigenvectors
ASE_INLINE Roots roots(const Eigen::MatrixXd& A, bool with_vectors = false);

/// \brief One flutter root of Eq. (5.1) at one flight condition.
struct ConstraintRoot {
  Eigen::Index index = 0;          ///< position in Roots::values
  std::complex<double> lambda;     ///< the root, Im λ > 0
  double gamma = 0.0;              ///< γ = Re λ / Im λ
  double g = 0.0;                  ///< constraint value (γ - γ_REQ) / GFACT, Eq. (5.1)
};

/// \brief Flutter constraints (5.1) at one user velocity of one Mach-density pair.
struct ConstraintSet {
  FlightCondition condition;        ///< where the roots were computed
  double gamma_req = 0.0;           ///< required damping γ_REQ at this velocity
  double gfact = 1.0;               ///< scale factor GFACT
  std::vector<ConstraintRoot> roots;  ///< the n_root roots with Im λ > 0, most critical first
  Status status = Status::ok;       ///< eigen-solver status
  std::string message;              ///< why, when status != ok
  /// Largest constraint value (the most critical root); -infinity if no root has Im λ > 0.
  double max_g() const noexcept {
    return roots.empty() ? -std::numeric_limits<double>::infinity() : roots.front().g;
  }
};

/// \brief Flutter constraints (5.1) from the roots of one system matrix.
///
/// \param A system matrix (A_ae or Ā_v)
/// \param gamma_req required damping γ_REQ
/// \param gfact GFACT (> 0)
/// \param condition recorded in the result
/// \return the roots with Im λ > 0 sorted by decreasing g (most critical first)
ASE_INLINE ConstraintSet flutter_constraints(const Eigen::MatrixXd& A, double gamma_req, double gfact,
                                             const FlightCondition& condition = {});

/// \brief Flutter constraints (5.1) over user velocities at Mach-density pairs.
///
/// \param system callable `FlightCondition -> Eigen::MatrixXd` (the system matrix there)
/// \param conditions the user velocities, each with its Mach-density pair
/// \param gamma_req γ_REQ per condition (size 1: the same for all)
/// \param gfact GFACT (> 0)
template <class System>
std::vector<ConstraintSet> flutter_constraints(System&& system,
                                               const std::vector<FlightCondition>& conditions,
                                               const Eigen::VectorXd& gamma_req, double gfact) {
  const char* where = "ase::flutter::flutter_constraints";
  ASE_THROW_UNLESS(gamma_req.size() == 1 || gamma_req.size() == Eigen::Index(conditions.size()),
                   where << ": argument 'gamma_req' must have 1 or " << conditions.size()
                         << " entries (one per condition); found " << gamma_req.size());
  std::vector<ConstraintSet> out;
  out.reserve(conditions.size());
  for (size_t j = 0; j < conditions.size(); ++j) {
    conditions[j].validate(where);
    const Eigen::MatrixXd A = system(conditions[j]);
    const double greq = gamma_req.size() == 1 ? gamma_req(0) : gamma_req(Eigen::Index(j));
    out.push_back(flutter_constraints(A, greq, gfact, conditions[j]));
  }
  return out;
}

}  // namespace ase::flutter

#if !ASE_COMPILED
#include "ase/flutter/roots-inl.hpp"
#endif
