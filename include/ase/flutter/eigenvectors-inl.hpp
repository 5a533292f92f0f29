#pragma once
/// \file eigenvectors-inl.hpp
/// \brief Definitions of <ase/flutter/eigenvectors.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/flutter/eigenvectors.hpp"

namespace ase::flutter {

namespace detail {

/// Null vectors of a singular complex matrix M from one full-pivoting LU
/// P M Q = L U: right x = Q z with U z = 0, z_last = 1; left y = P^T L^{-T} e_last.
ASE_INLINE void lu_null_vectors(const Eigen::MatrixXcd& M, double scale, Eigen::VectorXcd& x,
                                Eigen::VectorXcd& y, double& second_pivot_ratio) {
  const Eigen::Index m = M.rows();
  x.resize(m);
  y.resize(m);
  if (m == 1) {
    x(0) = 1.0;
    y(0) = 1.0;
    second_pivot_ratio = 1.0;
    return;
  }
  Eigen::FullPivLU<Eigen::MatrixXcd> lu(M);
  const Eigen::MatrixXcd& LU = lu.matrixLU();
  second_pivot_ratio = scale > 0 ? std::abs(LU(m - 2, m - 2)) / scale : 0.0;
  Eigen::VectorXcd z(m);
  z(m - 1) = 1.0;
  z.head(m - 1) = -LU.topRightCorner(m - 1, 1);
  LU.topLeftCorner(m - 1, m - 1).triangularView<Eigen::Upper>().solveInPlace(z.head(m - 1));
  x = lu.permutationQ() * z;
  Eigen::VectorXcd v = Eigen::VectorXcd::Zero(m);
  v(m - 1) = 1.0;
  LU.transpose().triangularView<Eigen::UnitUpper>().solveInPlace(v);
  y = lu.permutationP().transpose() * v;
}

/// The bordered Jacobian of eigenpair_newton_step in [x_re; x_im; λ_re; λ_im] at the
/// real matrix A0, λ = lr + i li, x = xr + i xi, with the normalization x_j fixed.
ASE_INLINE Eigen::MatrixXd eigenpair_jacobian(const Eigen::MatrixXd& A0, double lr, double li,
                                              const Eigen::VectorXd& xr, const Eigen::VectorXd& xi,
                                              Eigen::Index j) {
  const Eigen::Index n = A0.rows();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2 * n + 2, 2 * n + 2);
  J.topLeftCorner(n, n) = A0;
  J.block(n, n, n, n) = A0;
  for (Eigen::Index i = 0; i < n; ++i) {
    J(i, i) -= lr;
    J(n + i, n + i) -= lr;
    J(i, n + i) = li;
    J(n + i, i) = -li;
    J(i, 2 * n) = -xr(i);
    J(i, 2 * n + 1) = xi(i);
    J(n + i, 2 * n) = -xi(i);
    J(n + i, 2 * n + 1) = -xr(i);
  }
  J(2 * n, j) = 1.0;
  J(2 * n + 1, n + j) = 1.0;
  return J;
}

}  // namespace detail

ASE_INLINE EigenPair eigenvectors(const Eigen::MatrixXd& A, std::complex<double> lambda,
                                  Eigen::Index n1, const EigenvectorOptions& opt) {
  const char* where = "ase::flutter::eigenvectors";
  validate::square(where, "A", A);
  validate::finite(where, "A", A);
  validate::finite_scalar(where, "lambda", lambda);
  const Eigen::Index n = A.rows();
  ASE_THROW_UNLESS(n >= 1, where << ": argument 'A' must have at least one row; found 0");
  ASE_THROW_UNLESS(n1 >= 0 && 2 * n1 <= n,
                   where << ": argument 'n1' must be in [0, n/2] = [0, " << n / 2 << "]; found "
                         << n1);
  const Eigen::MatrixXd& Ad = A;
  for (Eigen::Index i = 0; i < n1; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double expect = (j == n1 + i) ? 1.0 : 0.0;
      ASE_THROW_UNLESS(Ad(i, j) == expect,
                       where << ": argument 'A' must have rows [0 I 0] in its first n1 = " << n1
                             << " (displacement) rows, Eq. (5.5); found A(" << i << ", " << j
                             << ") = " << Ad(i, j) << " (expected " << expect << ")");
    }
  using C = std::complex<double>;
  EigenPair out;
  out.lambda = lambda;
  const double anorm = std::max(Ad.cwiseAbs().rowwise().sum().maxCoeff(), 1e-300);
  Eigen::Index p = n1;
  if (std::abs(lambda) <= opt.zero_tol * anorm) p = 0;
  out.partition = p;
  const Eigen::Index m = n - p;
  // reduced matrix of (5.7): [A22 + A21/λ, A23; A32 + A31/λ, A33] - λ I
  Eigen::MatrixXcd M = Ad.bottomRightCorner(m, m).cast<C>();
  if (p > 0) M.leftCols(p) += Ad.bottomLeftCorner(m, p).cast<C>() / lambda;
  M.diagonal().array() -= lambda;
  Eigen::VectorXcd xr, yr;
  double pivot2 = 0.0;
  const double mscale = M.cwiseAbs().colwise().sum().maxCoeff() + std::abs(lambda);
  detail::lu_null_vectors(M, mscale, xr, yr, pivot2);
  // recover the displacement partitions, (5.6) and (5.12)
  Eigen::VectorXcd X(n), Y(n);
  X.tail(m) = xr;
  Y.tail(m) = yr;
  if (p > 0) {
    X.head(p) = xr.head(p) / lambda;
    Y.head(p) = (Ad.bottomLeftCorner(m, p).transpose().cast<C>() * yr) / lambda;
  }
  // normalization: largest |X_2| entry (or largest entry) equal to 1
  Eigen::Index imax = 0;
  const Eigen::Index off = p > 0 ? p : 0, len = p > 0 ? p : n;
  X.segment(off, len).cwiseAbs().maxCoeff(&imax);
  const C s = X(off + imax);
  if (std::abs(s) > 0) X /= s;
  Y /= Y.cwiseAbs().maxCoeff();
  out.right = X;
  out.left = Y;
  out.yx = Y.transpose() * X;
  out.rcond = std::abs(out.yx) / (X.norm() * Y.norm());
  Eigen::MatrixXcd Ac = Ad.cast<C>();
  Ac.diagonal().array() -= lambda;
  out.residual = std::max((Ac * X).norm() / (anorm * X.norm()),
                          (Ac.transpose() * Y).norm() / (anorm * Y.norm()));
  if (!X.allFinite() || !Y.allFinite()) {
    out.status = Status::not_finite;
    out.message = "ase::flutter::eigenvectors: the eigenvectors are not finite";
  } else if (out.rcond < opt.simple_tol || (m >= 2 && pivot2 < opt.simple_tol)) {
    out.status = Status::not_simple;
    out.message = "ase::flutter::eigenvectors: the eigenvalue is not simple to working precision "
                  "(|Y^T X| / (|X| |Y|) = " + std::to_string(out.rcond) + ", simple_tol = " +
                  std::to_string(opt.simple_tol) + "): Eq. (5.18) is undefined";
  }
  return out;
}

}  // namespace ase::flutter
