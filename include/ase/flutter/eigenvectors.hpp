#pragma once
/// \file eigenvectors.hpp
/// \brief Right (column) and left (row) eigenvectors of one flutter root by the
/// partitioned solve of Eqs. (5.5)-(5.16) with one LU factorization reused for
/// both, and the Newton (implicit-function) step on an eigenpair that carries
/// dual numbers through an eigenvalue.

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/dual.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"

namespace ase::flutter {

/// \brief Options of eigenvectors().
struct EigenvectorOptions {
  /// λ is reported not simple when its reciprocal condition number
  /// \f$ |\bar X^T X| / (\|\bar X\| \|X\|) \f$ is below this (a defective or nearly
  /// defective root), or when the LU of the reduced matrix has a second
  /// pivot below this times the reduced matrix's 1-norm + |λ| (a repeated, semi-simple root).
  double simple_tol = 1e-9;
  /// Below |λ| <= zero_tol * ||A||, (5.6) divides by ~0: the unpartitioned matrix is used.
  double zero_tol = 1e-12;
};

/// \brief An eigenvalue with its right and left eigenvectors, Eqs. (5.3)-(5.4).
struct EigenPair {
  std::complex<double> lambda;  ///< the eigenvalue λ_l
  Eigen::VectorXcd right;       ///< column eigenvector X_l: (Ā - λ I) X = 0, largest |X_2| entry = 1
  Eigen::VectorXcd left;        ///< row eigenvector X̄_l: X̄^T (Ā - λ I) = 0 (transpose, not adjoint)
  std::complex<double> yx;      ///< X̄^T X, the denominator of (5.18)
  double rcond = 0.0;           ///< |X̄^T X| / (||X̄|| ||X||): reciprocal condition number of λ
  double residual = 0.0;        ///< max(||(Ā-λI)X||, ||X̄^T(Ā-λI)||) / (||Ā|| ||·||)
  Eigen::Index partition = 0;   ///< n_1 actually used in (5.5) (0: unpartitioned)
  Status status = Status::ok;   ///< not_simple if λ is repeated/defective (then (5.18) is undefined)
  std::string message;          ///< why, when status != ok
};

namespace detail {
/// Null vectors of a singular complex matrix M from one full-pivoting LU
/// P M Q = L U: right x = Q z with U z = 0, z_last = 1; left y = P^T L^{-T} e_last.
template <class Defer = void>
void lu_null_vectors(const ase::detail::dependent<Defer, Eigen::MatrixXcd>& M, double scale,
                     Eigen::VectorXcd& x,
                     Eigen::VectorXcd& y, double& second_pivot_ratio) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  const Eigen::Index m = M.rows();
  x.resize(m);
  y.resize(m);
  if (m == 1) {
    x(0) = 1.0;
    y(0) = 1.0;
    second_pivot_ratio = 1.0;
    return;
  }
  Eigen::FullPivLU<MatrixXcd> lu(M);
  const MatrixXcd& LU = lu.matrixLU();
  second_pivot_ratio = scale > 0 ? std::abs(LU(m - 2, m - 2)) / scale : 0.0;
  VectorXcd z(m);
  z(m - 1) = 1.0;
  z.head(m - 1) = -LU.topRightCorner(m - 1, 1);
  LU.topLeftCorner(m - 1, m - 1).template triangularView<Eigen::Upper>().solveInPlace(z.head(m - 1));
  x = lu.permutationQ() * z;
  VectorXcd v = VectorXcd::Zero(m);
  v(m - 1) = 1.0;
  LU.transpose().template triangularView<Eigen::UnitUpper>().solveInPlace(v);
  y = lu.permutationP().transpose() * v;
}

/// True for ase::dual<double, N> (first derivatives of a double function).
template <class S>
inline constexpr bool is_first_order_dual_v = false;
template <int N>
inline constexpr bool is_first_order_dual_v<dual<double, N>> = true;

/// The bordered Jacobian of eigenpair_newton_step in [x_re; x_im; λ_re; λ_im] at the
/// real matrix A0, λ = lr + i li, x = xr + i xi, with the normalization x_j fixed.
template <class Defer = void>
Eigen::MatrixXd eigenpair_jacobian(const ase::detail::dependent<Defer, Eigen::MatrixXd>& A0, double lr,
                                   double li,
                                   const ase::detail::dependent<Defer, Eigen::VectorXd>& xr,
                                   const ase::detail::dependent<Defer, Eigen::VectorXd>& xi,
                                   Eigen::Index j) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  const Eigen::Index n = A0.rows();
  MatrixXd J = MatrixXd::Zero(2 * n + 2, 2 * n + 2);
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

/// \brief Right and left eigenvectors of the root λ of a real system matrix by the
/// partitioned solve, Eqs. (5.5)-(5.16).
///
/// The first `n1` states must be displacements whose rows of A read [0 I 0] (the
/// ξ rows of (4.5) and of Ā_v). Then X_1 = X_2/λ (5.6), X̄_1 = (A_21^T X̄_2 +
/// A_31^T X̄_3)/λ (5.12), and both reduced problems (5.7) and (5.13) share the
/// matrix [Ã] - λI of order n - n1, factored once. Instead of fixing the first
/// entry of X_2 (5.8, 5.14) — which fails when mode 1 does not take part in the
/// root — the entry left last by complete pivoting is fixed; the same factors
/// then give the left vector through their transpose, so (5.16)'s conjugation is
/// not needed. The right vector is scaled so that its largest X_2 entry is 1.
///
/// \param A real n x n system matrix
/// \param lambda a (converged) eigenvalue of A
/// \param n1 number of displacement states with [0 I 0] rows (0: no partition)
template <class Derived>
EigenPair eigenvectors(const Eigen::MatrixBase<Derived>& A, std::complex<double> lambda,
                       Eigen::Index n1, const EigenvectorOptions& opt = {}) {
  using MatrixXd = ase::detail::dependent<Derived, Eigen::MatrixXd>;
  using MatrixXcd = ase::detail::dependent<Derived, Eigen::MatrixXcd>;
  using VectorXcd = ase::detail::dependent<Derived, Eigen::VectorXcd>;
  static_assert(std::is_same_v<typename Derived::Scalar, double>,
                "ase::flutter::eigenvectors: the system matrix must be a double matrix");
  const char* where = "ase::flutter::eigenvectors";
  validate::square(where, "A", A);
  validate::finite(where, "A", A);
  validate::finite_scalar(where, "lambda", lambda);
  const Eigen::Index n = A.rows();
  ASE_THROW_UNLESS(n >= 1, where << ": argument 'A' must have at least one row; found 0");
  ASE_THROW_UNLESS(n1 >= 0 && 2 * n1 <= n,
                   where << ": argument 'n1' must be in [0, n/2] = [0, " << n / 2 << "]; found "
                         << n1);
  const MatrixXd Ad = A.derived();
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
  MatrixXcd M = Ad.bottomRightCorner(m, m).template cast<C>();
  if (p > 0) M.leftCols(p) += Ad.bottomLeftCorner(m, p).template cast<C>() / lambda;
  M.diagonal().array() -= lambda;
  VectorXcd xr, yr;
  double pivot2 = 0.0;
  const double mscale = M.cwiseAbs().colwise().sum().maxCoeff() + std::abs(lambda);
  detail::lu_null_vectors(M, mscale, xr, yr, pivot2);
  // recover the displacement partitions, (5.6) and (5.12)
  VectorXcd X(n), Y(n);
  X.tail(m) = xr;
  Y.tail(m) = yr;
  if (p > 0) {
    X.head(p) = xr.head(p) / lambda;
    Y.head(p) = (Ad.bottomLeftCorner(m, p).transpose().template cast<C>() * yr) / lambda;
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
  MatrixXcd Ac = Ad.template cast<C>();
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

/// \brief The eigenpair after one Newton step on
/// \f$ F(x,\lambda) = [(A-\lambda I)x;\; x_j - x^0_j] = 0 \f$ with complex numbers
/// carried as real and imaginary parts (a real system of order 2n + 2).
/// \tparam Scalar double or ase::dual<double, N>
template <class Scalar>
struct EigenpairStep {
  Scalar re, im;                              ///< Re λ, Im λ after the step
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> x_re, x_im;  ///< right eigenvector after the step
  Status status = Status::ok;                 ///< singular if the bordered Jacobian is singular
  std::string message;                        ///< why, when status != ok
};

/// \brief One Newton step on an eigenpair of a real matrix A(v), evaluated in
/// the scalar of A.
///
/// At a converged double eigenpair (λ⁰, x⁰) of value_of(A) the residual has a
/// zero value, so one step in dual arithmetic returns λ with its exact first
/// derivatives (implicit-function theorem) — the dual-number check of (5.18).
/// With double it refines (λ⁰, x⁰). The normalization fixes the largest entry of x⁰.
/// \tparam Derived real matrix expression of double or ase::dual
template <class Derived>
EigenpairStep<typename Derived::Scalar> eigenpair_newton_step(const Eigen::MatrixBase<Derived>& A,
                                                              std::complex<double> lambda0,
                                                              const Eigen::VectorXcd& x0) {
  using VectorXd = ase::detail::dependent<Derived, Eigen::VectorXd>;
  using MatrixXd = ase::detail::dependent<Derived, Eigen::MatrixXd>;
  using S = typename Derived::Scalar;
  const char* where = "ase::flutter::eigenpair_newton_step";
  validate::square(where, "A", A);
  const Eigen::Index n = A.rows();
  validate::size(where, "x0", x0.size(), n);
  Eigen::Index j = 0;
  x0.cwiseAbs().maxCoeff(&j);
  const double lr = lambda0.real(), li = lambda0.imag();
  const VectorXd xr = x0.real(), xi = x0.imag();
  if constexpr (std::is_same_v<S, double> || detail::is_first_order_dual_v<S>) {
    // The Jacobian J depends on A only through its two diagonal blocks and F = F(A) is
    // linear in A, so in direction k the step's derivative solves
    // J0 d(du) = dF - dJ du0 = [dA_k (x_re - du0_re); dA_k (x_im - du0_im); 0; 0]:
    // one double LU of J0 serves the value and every direction.
    const MatrixXd A0 = value_of(A.derived());
    const MatrixXd J = detail::eigenpair_jacobian(A0, lr, li, xr, xi, j);
    VectorXd F(2 * n + 2);
    F.head(n) = A0 * xr - lr * xr + li * xi;
    F.segment(n, n) = A0 * xi - lr * xi - li * xr;
    F(2 * n) = 0.0;
    F(2 * n + 1) = 0.0;
    const Eigen::PartialPivLU<MatrixXd> lu(J);
    const VectorXd du = lu.solve(F);
    EigenpairStep<S> out;
    out.x_re = (xr - du.head(n)).template cast<S>();
    out.x_im = (xi - du.segment(n, n)).template cast<S>();
    out.re = S(lr - du(2 * n));
    out.im = S(li - du(2 * n + 1));
    if constexpr (!std::is_same_v<S, double>) {
      const Eigen::Index nd = ase::detail::dual_directions(A);
      for (Eigen::Index i = 0; i < n; ++i) {
        out.x_re(i).derivatives().setZero(nd);
        out.x_im(i).derivatives().setZero(nd);
      }
      out.re.derivatives().setZero(nd);
      out.im.derivatives().setZero(nd);
      const VectorXd yr = xr - du.head(n), yi = xi - du.segment(n, n);
      MatrixXd dA(n, n);
      VectorXd rhs = VectorXd::Zero(2 * n + 2), ddu(2 * n + 2);
      for (Eigen::Index k = 0; k < nd; ++k) {
        ase::detail::derivative_part(A, k, dA);
        rhs.head(n).noalias() = dA * yr;
        rhs.segment(n, n).noalias() = dA * yi;
        ddu = lu.solve(rhs);
        for (Eigen::Index i = 0; i < n; ++i) {
          out.x_re(i).derivatives()(k) = -ddu(i);
          out.x_im(i).derivatives()(k) = -ddu(n + i);
        }
        out.re.derivatives()(k) = -ddu(2 * n);
        out.im.derivatives()(k) = -ddu(2 * n + 1);
      }
    }
    using std::isfinite;
    if (!isfinite(value_of(out.re)) || !isfinite(value_of(out.im))) {
      out.status = Status::singular;
      out.message = "ase::flutter::eigenpair_newton_step: the bordered Jacobian is singular";
    }
    return out;
  } else {
    // other scalars (nested duals): the step in the scalar's own arithmetic
    using MatS = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
    using VecS = Eigen::Matrix<S, Eigen::Dynamic, 1>;
    const MatS As = A.derived();
    // Jacobian in [x_re; x_im; λ_re; λ_im] and residual F
    MatS J = MatS::Zero(2 * n + 2, 2 * n + 2);
    J.topLeftCorner(n, n) = As;
    J.block(n, n, n, n) = As;
    for (Eigen::Index i = 0; i < n; ++i) {
      J(i, i) -= S(lr);
      J(n + i, n + i) -= S(lr);
      J(i, n + i) = S(li);
      J(n + i, i) = S(-li);
      J(i, 2 * n) = S(-xr(i));
      J(i, 2 * n + 1) = S(xi(i));
      J(n + i, 2 * n) = S(-xi(i));
      J(n + i, 2 * n + 1) = S(-xr(i));
    }
    J(2 * n, j) = S(1);
    J(2 * n + 1, n + j) = S(1);
    VecS F(2 * n + 2);
    const VecS xrs = xr.template cast<S>(), xis = xi.template cast<S>();
    F.head(n) = As * xrs - S(lr) * xrs + S(li) * xis;
    F.segment(n, n) = As * xis - S(lr) * xis - S(li) * xrs;
    F(2 * n) = S(0);
    F(2 * n + 1) = S(0);
    Eigen::PartialPivLU<MatS> lu(J);
    const VecS du = lu.solve(F);
    EigenpairStep<S> out;
    out.x_re = xrs - du.head(n);
    out.x_im = xis - du.segment(n, n);
    out.re = S(lr) - du(2 * n);
    out.im = S(li) - du(2 * n + 1);
    using std::isfinite;
    if (!isfinite(value_of(out.re)) || !isfinite(value_of(out.im))) {
      out.status = Status::singular;
      out.message = "ase::flutter::eigenpair_newton_step: the bordered Jacobian is singular";
    }
    return out;
  }
}

}  // namespace ase::flutter
