#pragma once
/// \file roots-inl.hpp
/// \brief Definitions of <ase/flutter/roots.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/flutter/roots.hpp"
#include "ase/linalg/eigen_solver.hpp"

namespace ase::flutter {

ASE_INLINE Roots roots(const Eigen::MatrixXd& A, bool with_vectors) {
  validate::square("ase::flutter::roots", "A", A);
  validate::finite("ase::flutter::roots", "A", A);
  Roots out;
  if (A.rows() == 0) return out;
  linalg::RealEigenSolver es;
  es.compute(A, with_vectors);
  if (es.info() != Eigen::Success) {
    out.status = Status::not_converged;
    out.message = "ase::flutter::roots: the eigenvalue iteration did not converge";
    return out;
  }
  out.values = es.eigenvalues();
  if (with_vectors) {
    out.vectors = es.eigenvectors();
    for (Eigen::Index j = 0; j < out.vectors.cols(); ++j) {
      const double nrm = out.vectors.col(j).norm();
      if (nrm > 0) out.vectors.col(j) /= nrm;
    }
  }
  for (Eigen::Index i = 0; i < out.values.size(); ++i)
    if (!std::isfinite(out.values(i).real()) || !std::isfinite(out.values(i).imag())) {
      out.status = Status::not_finite;
      out.message = "ase::flutter::roots: an eigenvalue is not finite";
    }
  return out;
}

ASE_INLINE ConstraintSet flutter_constraints(const Eigen::MatrixXd& A, double gamma_req, double gfact,
                                             const FlightCondition& condition) {
  const char* where = "ase::flutter::flutter_constraints";
  validate::finite_scalar(where, "gamma_req", gamma_req);
  validate::positive(where, "gfact", gfact);
  ConstraintSet out;
  out.condition = condition;
  out.gamma_req = gamma_req;
  out.gfact = gfact;
  const Roots r = roots(A);
  out.status = r.status;
  out.message = r.message;
  if (r.status != Status::ok) return out;
  for (Eigen::Index i = 0; i < r.values.size(); ++i) {
    if (!(r.values(i).imag() > 0.0)) continue;
    ConstraintRoot c;
    c.index = i;
    c.lambda = r.values(i);
    c.gamma = damping(c.lambda);
    c.g = (c.gamma - gamma_req) / gfact;
    out.roots.push_back(c);
  }
  std::stable_sort(out.roots.begin(), out.roots.end(),
                   [](const ConstraintRoot& a, const ConstraintRoot& b) { return a.g > b.g; });
  return out;
}

}  // namespace ase::flutter
