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

#include "ase/core/config.hpp"
#include "ase/core/decompositions.hpp"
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
/// True for ase::dual<double, N> (first derivatives of a double function).
template <class S>
inline constexpr bool is_first_order_dual_v = false;
template <int N>
inline constexpr bool is_first_order_dual_v<dual<double, N>> = true;

/// The bordered Jacobian of eigenpair_newton_step in [x_re; x_im; λ_re; λ_im] at the
/// real matrix A0, λ = lr + i li, x = xr + i xi, with the normalization x_j fixed.
ASE_INLINE Eigen::MatrixXd eigenpair_jacobian(const Eigen::MatrixXd& A0, double lr, double li,
                                              const Eigen::VectorXd& xr, const Eigen::VectorXd& xi,
                                              Eigen::Index j);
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
ASE_INLINE EigenPair eigenvectors(const Eigen::MatrixXd& A, std::complex<double> lambda,
                                  Eigen::Index n1, const EigenvectorOptions& opt = {});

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
  using S = typename Derived::Scalar;
  const char* where = "ase::flutter::eigenpair_newton_step";
  validate::square(where, "A", A);
  const Eigen::Index n = A.rows();
  validate::size(where, "x0", x0.size(), n);
  Eigen::Index j = 0;
  x0.cwiseAbs().maxCoeff(&j);
  const double lr = lambda0.real(), li = lambda0.imag();
  const Eigen::VectorXd xr = x0.real(), xi = x0.imag();
  if constexpr (std::is_same_v<S, double> || detail::is_first_order_dual_v<S>) {
    // The Jacobian J depends on A only through its two diagonal blocks and F = F(A) is
    // linear in A, so in direction k the step's derivative solves
    // J0 d(du) = dF - dJ du0 = [dA_k (x_re - du0_re); dA_k (x_im - du0_im); 0; 0]:
    // one double LU of J0 serves the value and every direction.
    const Eigen::MatrixXd A0 = value_of(A.derived());
    const Eigen::MatrixXd J = detail::eigenpair_jacobian(A0, lr, li, xr, xi, j);
    Eigen::VectorXd F(2 * n + 2);
    F.head(n) = A0 * xr - lr * xr + li * xi;
    F.segment(n, n) = A0 * xi - lr * xi - li * xr;
    F(2 * n) = 0.0;
    F(2 * n + 1) = 0.0;
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
    const Eigen::VectorXd du = lu.solve(F);
    EigenpairStep<S> out;
    out.x_re = (xr - du.head(n)).cast<S>();
    out.x_im = (xi - du.segment(n, n)).cast<S>();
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
      const Eigen::VectorXd yr = xr - du.head(n), yi = xi - du.segment(n, n);
      Eigen::MatrixXd dA(n, n);
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * n + 2), ddu(2 * n + 2);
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
    const VecS xrs = xr.cast<S>(), xis = xi.cast<S>();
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

#if !ASE_COMPILED
#include "ase/flutter/eigenvectors-inl.hpp"
#endif
