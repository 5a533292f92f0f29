#pragma once
/// \file lyapunov.hpp
/// \brief Lyapunov, Stein and Sylvester solvers by Bartels-Stewart on a real
/// Schur form that is kept and reused for many right-hand sides.
///
/// The gust covariance (7.26) and its sensitivities (7.30) share one matrix
/// \f$A\f$ and many right-hand sides; the manual (Section 7.3) points out that the
/// Schur decomposition \f$A = U T U^T\f$ serves them all. ase::linalg::Lyapunov
/// therefore splits the work into `compute(A)` (the O(25 n^3) Schur form) and
/// `solve(Q)` (two products with U and an O(n^3/3) quasi-triangular solve).
///
/// \code
///   ase::linalg::Lyapunov<double> lyap(A);          // Schur form of A
///   if (lyap.status() != ase::Status::ok) ...;      // lambda_i + lambda_j ~ 0
///   auto r = lyap.solve(B * B.transpose());         // A X + X A^T + Q = 0, Eq. (7.26)
///   auto dr = lyap.solve(dA * r.X + r.X * dA.transpose());  // Eq. (7.30), same Schur form
/// \endcode
///
/// Dual numbers: with `Scalar = ase::dual<double, N>` the Schur form is computed
/// from the value of A and each solve is followed by one Newton step carried out
/// in dual arithmetic, which is exact to first order by the implicit-function
/// theorem: \f$X = X_0 - \mathcal{L}^{-1}(A X_0 + X_0 A^T + Q)\f$ where
/// \f$\mathcal{L}(Z) = A_0 Z + Z A_0^T\f$ is applied to value and derivative parts.
///
/// Backends (LyapunovOptions::backend): `lapack` (the default whenever ase is built with
/// `ASE_USE_LAPACK`, which CMake turns on when it finds a LAPACK: "LAPACK where it pays",
/// i.e. LAPACK dgees for the Schur form from n = lapack_schur_min_order (120) up and ase's
/// real_schur() below it, a recursive blocked quasi-triangular solve (Lyapunov and
/// Sylvester) on BLAS dgemm/dsyr2k with ase's column kernels on blocks of order <= 64,
/// dtrmm + dsyr2k for the congruences with U, see ase/linalg/lapack.hpp and
/// lyapunov_kernels.hpp) or `eigen` (ase's real_schur() and the
/// Eigen-based kernels of lyapunov_kernels.hpp; the default without `ASE_USE_LAPACK`,
/// always available). The
/// lapack backend applies to `Lyapunov<double, Eigen::Dynamic>` and
/// `Sylvester<Eigen::Dynamic, Eigen::Dynamic>`; for dual scalars and fixed sizes the
/// request falls back to the Eigen path (`backend()` tells which one ran). The
/// discrete (Stein) solve has no LAPACK kernel: it runs the Eigen kernel on the
/// LAPACK Schur form.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>

#include "ase/core/decompositions.hpp"
#include "ase/core/dual.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/linalg/lapack.hpp"
#include "ase/linalg/lyapunov_kernels.hpp"
#include "ase/linalg/real_schur.hpp"


namespace ase::linalg {

/// \brief Options of the Lyapunov/Sylvester solvers.
struct LyapunovOptions {
  /// Eigenvalue pairs with \f$|\lambda_i + \lambda_j| \le\f$ `separation_tol` \f$\cdot
  /// \max(1, \max_k |\lambda_k|)\f$ make the solution non-unique (Status::no_unique_solution).
  double separation_tol = 1e-12;
  /// Compute the relative residual of every solution (two extra products with A).
  bool compute_residual = true;
  /// Schur form and triangular solve by LAPACK (the default when ase is built with
  /// `ASE_USE_LAPACK`, as CMake does whenever it finds a LAPACK) or Eigen (the default
  /// otherwise). Requesting `lapack` in a build without `ASE_USE_LAPACK` throws
  /// ase::invalid_input; for dual scalars and fixed sizes it falls back to `eigen`.
  Backend backend = default_backend;
};

/// \brief Result of one solve.
/// \tparam Scalar double or ase::dual<double, N>
/// \tparam R rows of X (Eigen::Dynamic or fixed)
/// \tparam C columns of X
///
/// `X` is meaningful only when `status == Status::ok`; otherwise it is zero-sized
/// (Dynamic) or zero-filled (fixed) and `message` says why.
template <class Scalar, int R = Eigen::Dynamic, int C = R>
struct LyapunovResult {
  Eigen::Matrix<Scalar, R, C> X;  ///< the solution
  Status status = Status::ok;     ///< ok, no_unique_solution, not_converged or not_finite
  /// Relative residual \f$\|\mathcal{L}(X) + Q\|_F / (\|\mathcal{L}\|\,\|X\|_F + \|Q\|_F)\f$
  /// of the value part, with \f$\|\mathcal{L}\| = 2\|A\|_F\f$ (Lyapunov), \f$\|A\|_F^2 + 1\f$
  /// (Stein), \f$\|A\|_F + \|B\|_F\f$ (Sylvester); negative when not computed.
  double residual = -1.0;
  std::string message;  ///< reason when status != ok
};

/// \brief Order from which the LAPACK backend computes the Schur form by LAPACK dgees;
/// below it, as on the Eigen backend, by ase's own real_schur() (real_schur.hpp), which does
/// the same double-shift QR without dgees's fixed costs (workspace, ilaenv, the calls between
/// its parts). Measured with bench_lyapunov `BM_RealSchur` (OpenBLAS 0.3.21, one thread):
/// real_schur() takes 0.38 / 0.48 / 0.64 / 0.78 / 0.88 / 0.93 of dgees's time at
/// n = 4 / 8 / 16 / 32 / 50 / 100 and 1.06 at 128, where dgees's multishift QR with
/// aggressive early deflation (LAPACK's dlaqr0, from n = 75) starts to pay; at 200 it takes
/// half of ours (docs/performance.md, "Lyapunov").
inline constexpr Eigen::Index lapack_schur_min_order = 120;

namespace detail {

template <class S>
constexpr bool is_supported_lyap_scalar() {
  return std::is_same_v<S, double> || is_dual_v<S>;
}

/// Cast a double matrix to a matrix of S (constant duals).
template <class S, class Derived>
Eigen::Matrix<S, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> to_scalar(
    const Eigen::MatrixBase<Derived>& m) {
  return m.template cast<S>();
}

#if defined(ASE_USE_LAPACK)
/// \brief Real Schur form of T (overwritten) into U (n x n) on `backend`: LAPACK dgees for
/// Backend::lapack from lapack_schur_min_order up, real_schur() otherwise. Plain `inline`
/// and only with ASE_USE_LAPACK, as detail::lyapunov_recursive.
inline Status schur_by_backend(Backend backend, Eigen::MatrixXd& T, Eigen::MatrixXd& U,
                               std::string& message) {
  if (backend == Backend::lapack && T.rows() >= lapack_schur_min_order) {
    Eigen::VectorXd wr, wi;
    return lapack::real_schur(T, U, wr, wi, message);
  }
  return real_schur(T, U, message);
}
#endif

/// Throws ase::invalid_input when the lapack backend is requested but not compiled in.
inline void check_backend(const char* where, const LyapunovOptions& opt) {
  require_backend(where, "option 'backend'", opt.backend);
}


}  // namespace detail

/// \brief Continuous and discrete Lyapunov solver on a reusable real Schur form.
///
/// Solves \f$A X + X A^T + Q = 0\f$ (Eq. (7.26) with \f$Q = B_w B_w^T\f$, and
/// (7.30) for the sensitivities), \f$A^T X + X A + Q = 0\f$ (`solve_transposed`,
/// observability form), and \f$A X A^T - X + Q = 0\f$ (`solve_stein`).
/// Q must be symmetric; X is then symmetric.
///
/// Fixed sizes (N = 4, 8, 16, ...) keep every matrix on the stack: the Schur form,
/// the transformed right-hand side and the back-substitution use no heap.
///
/// \tparam Scalar double or ase::dual<double, K> (derivatives by one Newton step)
/// \tparam N order of A, or Eigen::Dynamic
template <class Scalar = double, int N = Eigen::Dynamic>
class Lyapunov {
  static_assert(detail::is_supported_lyap_scalar<Scalar>(),
                "ase::linalg::Lyapunov: Scalar must be double or ase::dual<double, K>");

 public:
  using MatrixType = Eigen::Matrix<Scalar, N, N>;       ///< type of A, Q and X
  using RealMatrix = Eigen::Matrix<double, N, N>;       ///< type of the Schur factors
  using EigenvalueVector = Eigen::Matrix<std::complex<double>, N, 1>;  ///< spectrum of A
  using Result = LyapunovResult<Scalar, N, N>;          ///< type of a solution

  /// Empty solver; call compute() before solve().
  Lyapunov() = default;
  /// Computes the Schur form of A.
  template <class Derived>
  explicit Lyapunov(const Eigen::MatrixBase<Derived>& A, LyapunovOptions opt = {}) {
    compute(A, opt);
  }

  /// \brief Real Schur form \f$A = U T U^T\f$ of (the value of) A and the
  /// separation check. Throws ase::invalid_input for a non-square or non-finite A.
  template <class Derived>
  Lyapunov& compute(const Eigen::MatrixBase<Derived>& A, LyapunovOptions opt = {}) {
    static constexpr const char* where = "ase::linalg::Lyapunov::compute";
    validate::square(where, "A", A);
    validate::finite(where, "A", A);
    if (N != Eigen::Dynamic)
      validate::size(where, "A.rows()", A.rows(), Eigen::Index(N == Eigen::Dynamic ? 0 : N));
    detail::check_backend(where, opt);
    opt_ = opt;
    backend_ = (lapack_capable && opt.backend == Backend::lapack)
                   ? Backend::lapack
                   : Backend::eigen;
    // T_ starts as (the value of) A and is overwritten by the Schur form. For double, A
    // itself is kept only for the residual, which nothing else reads: a dynamic-size A_ is
    // left empty when compute_residual is off (one n x n matrix less per solve).
    if constexpr (std::is_same_v<Scalar, double>) {
      T_ = A.template cast<double>();
      if constexpr (N == Eigen::Dynamic) {
        if (opt_.compute_residual) A_ = T_;
        else A_.resize(0, 0);
      } else {
        A_ = T_;
      }
    } else {
      A_ = A.template cast<Scalar>();
      T_ = value_of(A_).template cast<double>();
    }
    n_ = T_.rows();
    normA_ = T_.norm();
    message_.clear();
    computed_ = true;
    if (n_ == 0) {
      status_ = Status::ok;
      U_ = T_;
      ev_.resize(0);
      sep_ = std::numeric_limits<double>::infinity();
      return *this;
    }
    if (!schur_form()) return *this;
    ev_.resize(n_);
    detail::quasi_triangular_eigenvalues(T_, ev_);
    double scale = 1.0;
    for (Eigen::Index i = 0; i < n_; ++i) scale = std::max(scale, std::abs(ev_(i)));
    scale_ = scale;
    sep_ = detail::min_pair_sum(ev_, ev_, false);
    sepd_ = detail::min_pair_sum(ev_, ev_.conjugate(), true);
    status_ = sep_ <= opt_.separation_tol * scale ? Status::no_unique_solution : Status::ok;
    if (status_ != Status::ok) {
      std::ostringstream os;
      os << "ase::linalg::Lyapunov: A has eigenvalues with lambda_i + lambda_j ~ 0 (min |sum| = "
         << sep_ << ", scale " << scale << "); A X + X A^T + Q = 0 has no unique solution";
      message_ = os.str();
    }
    return *this;
  }

  /// Status of compute(): ok, no_unique_solution (continuous equation), not_converged.
  Status status() const { return status_; }
  /// Why status() is not ok.
  const std::string& message() const { return message_; }
  /// Upper quasi-triangular factor T of \f$A = U T U^T\f$.
  const RealMatrix& matrixT() const { return T_; }
  /// Orthogonal factor U of \f$A = U T U^T\f$.
  const RealMatrix& matrixU() const { return U_; }
  /// Eigenvalues of A read off T (complex pairs adjacent).
  const EigenvalueVector& eigenvalues() const { return ev_; }
  /// \f$\min_{i,j} |\lambda_i + \lambda_j|\f$: zero means no unique solution.
  double separation() const { return sep_; }
  /// Order of A.
  Eigen::Index rows() const { return n_; }
  /// Backend that computed the Schur form and runs the solves (after a fallback:
  /// `eigen` for dual scalars and fixed sizes even when `lapack` was requested).
  Backend backend() const { return backend_; }

  /// \brief Solves \f$A X + X A^T + Q = 0\f$ (Eq. (7.26)); Q symmetric.
  template <class Derived>
  Result solve(const Eigen::MatrixBase<Derived>& Q) const {
    return solve_impl<Kind::continuous>(Q, "ase::linalg::Lyapunov::solve");
  }
  /// \brief Solves \f$A^T X + X A + Q = 0\f$ on the same Schur form; Q symmetric.
  template <class Derived>
  Result solve_transposed(const Eigen::MatrixBase<Derived>& Q) const {
    return solve_impl<Kind::transposed>(Q, "ase::linalg::Lyapunov::solve_transposed");
  }
  /// Result of solve_output(): the p x p output covariance in `X`.
  using OutputResult = LyapunovResult<double, Eigen::Dynamic, Eigen::Dynamic>;

  /// \brief Output covariance \f$C X C^T\f$ of \f$A X + X A^T + B B^T = 0\f$ (Eqs.
  /// (7.26)-(7.27)) without forming X.
  ///
  /// With \f$A = U T U^T\f$ the state covariance is \f$X = U Y U^T\f$, Y solving
  /// \f$T Y + Y T^T + G G^T = 0\f$ for \f$G = U^T B\f$, so \f$C X C^T = (C U) Y (C U)^T\f$:
  /// the right-hand side costs O(n^2 m) and the output O(p n^2) instead of the two
  /// n x n congruences of solve() (each about 3 n^3 flops); the Schur form and the
  /// triangular solve are the same as solve()'s, so the result equals
  /// `C * solve(B * B^T).X * C^T` to round-off. `residual` is that of the Schur-basis
  /// equation, \f$\|T Y + Y T^T + G G^T\|_F / (2\|A\|_F \|Y\|_F + \|G G^T\|_F)\f$, equal
  /// to solve()'s residual to round-off (U is orthogonal). Double only.
  /// \param B n x m (the gust input column {B_w} of (7.26): m = 1)
  /// \param C p x n output matrix
  template <class DB, class DC>
  OutputResult solve_output(const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C) const {
    static_assert(std::is_same_v<Scalar, double>,
                  "ase::linalg::Lyapunov::solve_output: double only (use solve() for dual numbers)");
    static constexpr const char* where = "ase::linalg::Lyapunov::solve_output";
    ASE_THROW_UNLESS(computed_, where << ": compute(A) must be called before solve_output");
    const auto& Bin = B.derived().eval();
    const auto& Cin = C.derived().eval();
    validate::shape(where, "B", Bin, n_, -1);
    validate::shape(where, "C", Cin, -1, n_);
    validate::finite(where, "B", Bin);
    validate::finite(where, "C", Cin);
    OutputResult res;
    if (status_ != Status::ok) {
      res.status = status_;
      res.message = message_;
      res.X.resize(0, 0);
      return res;
    }
    const bool ok = output_double(Bin, Cin, res.X, res.residual);
    if (!ok || !res.X.allFinite()) {
      res.status = ok ? Status::not_finite : Status::no_unique_solution;
      res.message = std::string(where) +
                    (ok ? ": the solution overflowed" : ": a near-singular block was met");
      res.X.resize(0, 0);
      res.residual = -1;
    }
    return res;
  }

  /// \brief Solves the discrete (Stein) equation \f$A X A^T - X + Q = 0\f$; Q symmetric.
  /// Unique iff no \f$\lambda_i \bar\lambda_j = 1\f$ (checked at the solve).
  template <class Derived>
  Result solve_stein(const Eigen::MatrixBase<Derived>& Q) const {
    return solve_impl<Kind::stein>(Q, "ase::linalg::Lyapunov::solve_stein");
  }

 private:
  enum class Kind { continuous, transposed, stein };
  /// LAPACK's routines take column-major double arrays of run-time size.
  static constexpr bool lapack_capable = std::is_same_v<Scalar, double> && N == Eigen::Dynamic;

  // T_ (holding A on entry) and U_ of A = U T U^T by the selected backend; false (status_,
  // message_ set) on failure.
  bool schur_form();

  // Solve in double for a double right-hand side; returns false if near-singular
  template <Kind kind>
  bool solve_double(const RealMatrix& Q, RealMatrix& X) const;

  template <Kind kind>
  double residual_of(const RealMatrix& A0, const RealMatrix& X, const RealMatrix& Q) const;

  // solve_output(): Yo = (C U) Y (C U)^T; false if near-singular.
  bool output_double(const Eigen::MatrixXd& B, const Eigen::MatrixXd& C, Eigen::MatrixXd& Yo,
                     double& residual) const;

  template <Kind kind, class Derived>
  Result solve_impl(const Eigen::MatrixBase<Derived>& Qx, const char* where) const {
    ASE_THROW_UNLESS(computed_, where << ": compute(A) must be called before solve");
    // an expression (e.g. the (7.30) right-hand side dA X + X dA^T) is evaluated once here,
    // not once by every check below; a plain matrix is not copied
    const auto& Qin = Qx.derived().eval();
    validate::shape(where, "Q", Qin, n_, n_);
    validate::finite(where, "Q", Qin);
    validate::symmetric(where, "Q", Qin, 1e-10);
    Result res;
    if (status_ == Status::not_converged ||
        (status_ == Status::no_unique_solution && kind != Kind::stein)) {
      res.status = status_;
      res.message = message_;
      set_empty(res.X);
      return res;
    }
    if (kind == Kind::stein && sepd_ <= opt_.separation_tol * std::max(1.0, scale_ * scale_)) {
      res.status = Status::no_unique_solution;
      res.message =
          "ase::linalg::Lyapunov::solve_stein: A has eigenvalues with lambda_i conj(lambda_j) ~ 1;"
          " A X A^T - X + Q = 0 has no unique solution";
      set_empty(res.X);
      return res;
    }
    if (n_ == 0) {
      res.X = MatrixType::Zero(n_, n_);  // Zero: no uninitialized fixed-size copy
      res.residual = 0;
      return res;
    }
    // value parts: for double, the argument and A_ themselves, and the solution is
    // written into res.X (no copies of n x n matrices: each was a page-faulting
    // allocation and a pass over memory, 10 % of a 400-state solve)
    using QinType = std::decay_t<decltype(Qin)>;
    constexpr bool q_as_is = std::is_same_v<Scalar, double> && std::is_same_v<QinType, RealMatrix>;
    RealMatrix A0v, X0v, Q0v;
    MatrixType Q;  // the right-hand side in Scalar (dual numbers: its derivative parts)
    if constexpr (!std::is_same_v<Scalar, double>) {
      Q = Qin.template cast<Scalar>();
      Q0v = value_of(Q).template cast<double>();
      A0v = value_of(A_).template cast<double>();
      X0v.resize(n_, n_);
    } else if constexpr (!q_as_is) {
      Q0v = Qin.template cast<double>();
    }
    const RealMatrix* q0 = &Q0v;
    if constexpr (q_as_is) q0 = &Qin;
    const RealMatrix& Q0 = *q0;
    const RealMatrix& A0 = value_part(A_, A0v);
    RealMatrix* x0 = &X0v;
    if constexpr (std::is_same_v<Scalar, double>) {
      res.X.resize(n_, n_);
      x0 = &res.X;
    }
    RealMatrix& X0 = *x0;
    const bool ok = solve_double<kind>(Q0, X0);
    if (!ok || !X0.allFinite()) {
      res.status = ok ? Status::not_finite : Status::no_unique_solution;
      res.message = std::string(where) +
                    (ok ? ": the solution overflowed" : ": a near-singular block was met");
      set_empty(res.X);
      return res;
    }
    if constexpr (!std::is_same_v<Scalar, double>) {
      // One Newton step in dual arithmetic: X = X0 - L^{-1}(L_A(X0) + Q). X0 is a
      // constant, so the residual's derivative in direction k is the double matrix
      // R_k = L_{dA_k}(X0) + dQ_k (continuous: dA_k X0 + X0 dA_k^T; transposed:
      // dA_k^T X0 + X0 dA_k; Stein: dA_k X0 A0^T + A0 X0 dA_k^T), built with double
      // products one direction at a time instead of products of dual matrices.
      const Eigen::Index nd =
          std::max(ase::detail::dual_directions(A_), ase::detail::dual_directions(Q));
      res.X = X0.template cast<Scalar>();
      RealMatrix dAk(n_, n_), Rk(n_, n_), Dk(n_, n_), W(n_, n_);
      for (Eigen::Index i = 0; i < n_; ++i)
        for (Eigen::Index j = 0; j < n_; ++j) {
          res.X(i, j).derivatives().setZero(nd);
        }
      for (Eigen::Index k = 0; k < nd; ++k) {
        ase::detail::derivative_part(A_, k, dAk);
        ase::detail::derivative_part(Q, k, Rk);
        if (kind == Kind::continuous) {
          W.noalias() = dAk * X0;
        } else if (kind == Kind::transposed) {
          W.noalias() = dAk.transpose() * X0;
        } else {
          Dk.noalias() = dAk * X0;
          W.noalias() = Dk * A0.transpose();
        }
        Rk += W;
        Rk += W.transpose();
        detail::symmetrize(Rk);
        solve_double<kind>(Rk, Dk);  // L(Dk) + Rk = 0
        for (Eigen::Index j = 0; j < n_; ++j)
          for (Eigen::Index i = 0; i < n_; ++i) res.X(i, j).derivatives()(k) = Dk(i, j);
      }
    }
    if (opt_.compute_residual) res.residual = residual_of<kind>(A0, X0, Q0);
    return res;
  }

  // m itself for double (MatrixType is RealMatrix), else its value part v
  static const RealMatrix& value_part(const MatrixType& m, const RealMatrix& v) {
    if constexpr (std::is_same_v<Scalar, double>) {
      (void)v;
      return m;
    } else {
      (void)m;
      return v;
    }
  }

  static void set_empty(MatrixType& X) {
    if constexpr (N == Eigen::Dynamic) {
      X.resize(0, 0);
    } else {
      X.setZero();
    }
  }

  LyapunovOptions opt_{};
  Backend backend_ = Backend::eigen;
  MatrixType A_;
  RealMatrix T_, U_;
  EigenvalueVector ev_;
  Eigen::Index n_ = 0;
  double normA_ = 0, scale_ = 1, sep_ = 0, sepd_ = 0;
  Status status_ = Status::ok;
  std::string message_;
  bool computed_ = false;
};

// The heavy members of Lyapunov, defined outside the class so that they are not
// inline: ase::compiled's explicit instantiation declarations (end of this header)
// then suppress them in user translation units at every optimization level.

template <class Scalar, int N>
bool Lyapunov<Scalar, N>::schur_form() {
  U_.resize(n_, n_);
#if defined(ASE_USE_LAPACK)
  if constexpr (lapack_capable) status_ = detail::schur_by_backend(backend_, T_, U_, message_);
  else
#endif
    status_ = real_schur(T_, U_, message_);
  if (status_ != Status::ok) {
    message_ = "ase::linalg::Lyapunov::compute: " + message_;
    return false;
  }
  return true;
}

template <class Scalar, int N>
template <typename Lyapunov<Scalar, N>::Kind kind>
bool Lyapunov<Scalar, N>::solve_double(const RealMatrix& Q, RealMatrix& X) const {
  // LAPACK's choice for the perturbed pivots of the small blocks (as dtrsyl: eps*|T|).
  const double smin =
      std::max(std::numeric_limits<double>::epsilon() * scale_, std::numeric_limits<double>::min());
  // X holds the right-hand side in the Schur basis, then Y, then the solution: one n x n
  // matrix and one workspace per solve (each fresh n x n allocation is a pass of page faults
  // over 8 n^2 bytes: at n = 400 they were a tenth of the solve).
  X.resize(n_, n_);
  RealMatrix tmp(n_, n_);
#if defined(ASE_USE_LAPACK)
  if constexpr (lapack_capable && kind != Kind::stein) {
    if (backend_ == Backend::lapack) {
      // F = -U^T Q U (dtrmm + dsyr2k); continuous: T Y + Y T^T = F, transposed: T^T Y + Y T = F,
      // by the recursive blocked solve (level-3 off the diagonal, ase's column kernel on
      // diagonal blocks of order <= lyapunov_leaf_order); X = U Y U^T (dtrmm + dsyr2k, which
      // read Y before they write X over it).
      detail::blas_congruence(true, -1.0, Q, U_, X, tmp);
      bool ok = true;
      if constexpr (kind == Kind::transposed) {
        // T^T Y + Y T = F: reversing the index order makes T^T upper quasi-triangular
        const RealMatrix Tr = T_.transpose().reverse();
        X.reverseInPlace();
        ok = detail::lyapunov_recursive(Tr, X, smin);
        X.reverseInPlace();
      } else {
        ok = detail::lyapunov_recursive(T_, X, smin);
      }
      detail::blas_congruence(false, 1.0, X, U_, X, tmp);
      return ok;
    }
  }
#endif
  // Schur basis: F = U^T Q U (for the transposed equation A^T = U T^T U^T), in X.
  // Both congruences are symmetric: the second product forms one triangle only (Eigen's
  // triangular-product kernel, 3 n^3 flops for the pair instead of 4 n^3), mirrored.
  tmp.noalias() = Q * U_;
  X.template triangularView<Eigen::Upper>() = U_.transpose() * tmp;
  for (Eigen::Index j = 0; j < n_; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) X(j, i) = X(i, j) = -X(i, j);
    X(j, j) = -X(j, j);
  }
  bool ok = true;
  if constexpr (kind == Kind::continuous) {
    ok = detail::lyapunov_schur_solve(T_, X, smin);
  } else if constexpr (kind == Kind::transposed) {
    // A^T X + X A = -Q  <=>  T^T Y + Y T = -F; reversing the index order turns
    // T^T into an upper quasi-triangular matrix: P T^T P with P the flip.
    const RealMatrix Tr = T_.transpose().reverse();
    X.reverseInPlace();
    ok = detail::lyapunov_schur_solve(Tr, X, smin);
    X.reverseInPlace();
  } else {
    ok = detail::stein_schur_solve(T_, X, smin);
    // Stein: T Y T^T - Y = -F  (F already negated)
  }
  // X = U Y U^T: tmp = U Y reads Y, then the triangle of tmp U^T is written over it
  tmp.noalias() = U_ * X;
  X.template triangularView<Eigen::Upper>() = tmp * U_.transpose();
  for (Eigen::Index j = 0; j < n_; ++j)
    for (Eigen::Index i = 0; i < j; ++i) X(j, i) = X(i, j);
  return ok;
}

template <class Scalar, int N>
template <typename Lyapunov<Scalar, N>::Kind kind>
double Lyapunov<Scalar, N>::residual_of(const RealMatrix& A0, const RealMatrix& X,
                                        const RealMatrix& Q) const {
  RealMatrix R(n_, n_);
  if (kind == Kind::continuous) {
    R.noalias() = A0 * X;
    R += R.transpose().eval();
  } else if (kind == Kind::transposed) {
    R.noalias() = A0.transpose() * X;
    R += R.transpose().eval();
  } else {
    RealMatrix AX(n_, n_);
    AX.noalias() = A0 * X;
    R.noalias() = AX * A0.transpose();
    R -= X;
  }
  R += Q;
  const double opn = kind == Kind::stein ? normA_ * normA_ + 1.0 : 2.0 * normA_;
  const double den = opn * X.norm() + Q.norm();
  return den > 0 ? R.norm() / den : R.norm();
}

template <class Scalar, int N>
bool Lyapunov<Scalar, N>::output_double(const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                                        Eigen::MatrixXd& Yo, double& residual) const {
  residual = -1;
  const Eigen::Index p = C.rows();
  if (n_ == 0) {
    Yo = Eigen::MatrixXd::Zero(p, p);
    residual = 0;
    return true;
  }
  // Schur basis: G = U^T B, F = -G G^T
  const Eigen::MatrixXd G = U_.transpose() * B;
  RealMatrix F(n_, n_);
  F.noalias() = -G * G.transpose();
  const RealMatrix Fq = opt_.compute_residual ? F : RealMatrix();
  const double smin =
      std::max(std::numeric_limits<double>::epsilon() * scale_, std::numeric_limits<double>::min());
  bool ok = true;
#if defined(ASE_USE_LAPACK)
  if constexpr (lapack_capable) {
    if (backend_ == Backend::lapack) {
      ok = detail::lyapunov_recursive(T_, F, smin);
    } else {
      ok = detail::lyapunov_schur_solve(T_, F, smin);
    }
  } else {
    ok = detail::lyapunov_schur_solve(T_, F, smin);
  }
#else
  ok = detail::lyapunov_schur_solve(T_, F, smin);
#endif
  const Eigen::MatrixXd CU = C * U_;
  const Eigen::MatrixXd W = CU * F;
  Yo.resize(p, p);
  Yo.noalias() = W * CU.transpose();
  detail::symmetrize(Yo);
  if (opt_.compute_residual) {
    RealMatrix R(n_, n_);
    R.noalias() = T_ * F;
    R += R.transpose().eval();
    R -= Fq;  // Fq = -G G^T
    const double den = 2.0 * normA_ * F.norm() + Fq.norm();
    residual = den > 0 ? R.norm() / den : R.norm();
  }
  return ok;
}

/// \brief One-shot continuous Lyapunov solve \f$A X + X A^T + Q = 0\f$ (Eq. (7.26)).
/// \tparam DA, DQ Eigen expression types (scalar double or dual)
template <class DA, class DQ>
auto lyapunov(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DQ>& Q,
              LyapunovOptions opt = {}) {
  using S = typename DA::Scalar;
  constexpr int N = DA::RowsAtCompileTime;
  return Lyapunov<S, N>(A, opt).solve(Q);
}

/// \brief Sylvester solver \f$A X + X B = C\f$ on reusable Schur forms of A and B.
///
/// Unique iff no \f$\lambda_i(A) + \mu_j(B) = 0\f$. Used for cross-covariances of
/// cascaded systems, e.g. the plant/filter blocks of (7.20).
/// \tparam M order of A, or Eigen::Dynamic
/// \tparam N order of B, or Eigen::Dynamic
template <int M = Eigen::Dynamic, int N = Eigen::Dynamic>
class Sylvester {
 public:
  using MatrixA = Eigen::Matrix<double, M, M>;  ///< type of A and its Schur factors
  using MatrixB = Eigen::Matrix<double, N, N>;  ///< type of B and its Schur factors
  using MatrixX = Eigen::Matrix<double, M, N>;  ///< type of C and X
  using Result = LyapunovResult<double, M, N>;  ///< solution type

  /// Empty solver; call compute().
  Sylvester() = default;
  /// Schur forms of A and B.
  template <class DA, class DB>
  Sylvester(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
            LyapunovOptions opt = {}) {
    compute(A, B, opt);
  }

  /// Real Schur forms of A and B and the separation check.
  template <class DA, class DB>
  Sylvester& compute(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                     LyapunovOptions opt = {}) {
    static constexpr const char* where = "ase::linalg::Sylvester::compute";
    validate::square(where, "A", A);
    validate::square(where, "B", B);
    validate::finite(where, "A", A);
    validate::finite(where, "B", B);
    detail::check_backend(where, opt);
    opt_ = opt;
    backend_ = (lapack_capable && opt.backend == Backend::lapack)
                   ? Backend::lapack
                   : Backend::eigen;
    A_ = A;
    B_ = B;
    m_ = A_.rows();
    n_ = B_.rows();
    computed_ = true;
    status_ = Status::ok;
    message_.clear();
    if (m_ == 0 || n_ == 0) return *this;
    if (!schur_forms()) return *this;
    Eigen::Matrix<std::complex<double>, M, 1> ea(m_);
    Eigen::Matrix<std::complex<double>, N, 1> eb(n_);
    detail::quasi_triangular_eigenvalues(S_, ea);
    detail::quasi_triangular_eigenvalues(T_, eb);
    scale_ = 1.0;
    for (Eigen::Index i = 0; i < m_; ++i) scale_ = std::max(scale_, std::abs(ea(i)));
    for (Eigen::Index i = 0; i < n_; ++i) scale_ = std::max(scale_, std::abs(eb(i)));
    sep_ = detail::min_pair_sum(ea, eb, false);
    if (sep_ <= opt_.separation_tol * scale_) {
      status_ = Status::no_unique_solution;
      std::ostringstream os;
      os << "ase::linalg::Sylvester: lambda_i(A) + mu_j(B) ~ 0 (min |sum| = " << sep_
         << "); A X + X B = C has no unique solution";
      message_ = os.str();
    }
    return *this;
  }

  /// Status of compute().
  Status status() const { return status_; }
  /// \f$\min_{i,j}|\lambda_i(A) + \mu_j(B)|\f$.
  double separation() const { return sep_; }
  /// Backend in use (`eigen` after a fallback for fixed sizes).
  Backend backend() const { return backend_; }

  /// Solves \f$A X + X B = C\f$.
  template <class DC>
  Result solve(const Eigen::MatrixBase<DC>& C) const {
    static constexpr const char* where = "ase::linalg::Sylvester::solve";
    ASE_THROW_UNLESS(computed_, where << ": compute(A, B) must be called before solve");
    validate::shape(where, "C", C, m_, n_);
    validate::finite(where, "C", C);
    Result res;
    if (status_ != Status::ok) {
      res.status = status_;
      res.message = message_;
      if constexpr (M == Eigen::Dynamic || N == Eigen::Dynamic) res.X.resize(0, 0);
      else res.X.setZero();
      return res;
    }
    if (m_ == 0 || n_ == 0) {
      res.X = MatrixX::Zero(m_, n_);
      res.residual = 0;
      return res;
    }
    MatrixX F(m_, n_);
    {
      Eigen::Matrix<double, M, N> tmp(m_, n_);
      tmp.noalias() = C * UB_;
      F.noalias() = UA_.transpose() * tmp;
    }
    const double smin =
        std::max(std::numeric_limits<double>::epsilon() * scale_, std::numeric_limits<double>::min());
    bool ok = true;
#if defined(ASE_USE_LAPACK)
    if constexpr (lapack_capable) {
      if (backend_ == Backend::lapack) {
        ok = detail::sylvester_recursive<false>(S_, T_, F, smin);
      } else {
        ok = detail::sylvester_schur_solve(S_, T_, F, smin);
      }
    } else {
      ok = detail::sylvester_schur_solve(S_, T_, F, smin);
    }
#else
    ok = detail::sylvester_schur_solve(S_, T_, F, smin);
#endif
    Eigen::Matrix<double, M, N> tmp(m_, n_);
    tmp.noalias() = UA_ * F;
    res.X.noalias() = tmp * UB_.transpose();
    if (!ok) {
      res.status = Status::no_unique_solution;
      res.message = "ase::linalg::Sylvester::solve: a near-singular block was met";
    }
    if (opt_.compute_residual) {
      MatrixX R = A_ * res.X;
      R.noalias() += res.X * B_;
      R -= C;
      const double den = (A_.norm() + B_.norm()) * res.X.norm() + C.norm();
      res.residual = den > 0 ? R.norm() / den : R.norm();
    }
    return res;
  }

 private:
  static constexpr bool lapack_capable = M == Eigen::Dynamic && N == Eigen::Dynamic;

  // Schur forms of A_ and B_ by the selected backend; false (status_, message_ set) on failure.
  bool schur_forms();

  LyapunovOptions opt_{};
  Backend backend_ = Backend::eigen;
  MatrixA A_, S_, UA_;
  MatrixB B_, T_, UB_;
  Eigen::Index m_ = 0, n_ = 0;
  double scale_ = 1, sep_ = 0;
  Status status_ = Status::ok;
  std::string message_;
  bool computed_ = false;
};

// Not inline (outside the class): see Lyapunov's heavy members above.
template <int M, int N>
bool Sylvester<M, N>::schur_forms() {
  S_ = A_;
  T_ = B_;
  UA_.resize(m_, m_);
  UB_.resize(n_, n_);
#if defined(ASE_USE_LAPACK)
  if constexpr (lapack_capable) {
    status_ = detail::schur_by_backend(backend_, S_, UA_, message_);
    if (status_ == Status::ok) status_ = detail::schur_by_backend(backend_, T_, UB_, message_);
  } else
#endif
  {
    status_ = real_schur(S_, UA_, message_);
    if (status_ == Status::ok) status_ = real_schur(T_, UB_, message_);
  }
  if (status_ != Status::ok) {
    message_ = "ase::linalg::Sylvester::compute: " + message_;
    return false;
  }
  return true;
}

/// \brief One-shot Sylvester solve \f$A X + X B = C\f$.
template <class DA, class DB, class DC>
auto sylvester(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
               const Eigen::MatrixBase<DC>& C, LyapunovOptions opt = {}) {
  return Sylvester<DA::RowsAtCompileTime, DB::RowsAtCompileTime>(A, B, opt).solve(C);
}

}  // namespace ase::linalg

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
// The double, Dynamic-size solvers: the Schur form (real_schur, or dgees with
// ASE_USE_LAPACK), the triangular solves and the residual compiled once. The
// library and the user must agree on ASE_USE_LAPACK (the Schur-form code differs):
// ase_compiled defines ASE_COMPILED_WITH_LAPACK when it was built with the LAPACK
// backend, and a translation unit that defines ASE_USE_LAPACK on its own (e.g. the
// LAPACK backend's test) instantiates these itself instead of using the library's.
#if ASE_INSTANTIATE_LINALG_LYAPUNOV
#define ASE_INST_ template
#elif ASE_COMPILED && (defined(ASE_USE_LAPACK) == defined(ASE_COMPILED_WITH_LAPACK))
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::linalg {
ASE_INST_ class Lyapunov<double, Eigen::Dynamic>;
ASE_INST_ Lyapunov<double, Eigen::Dynamic>::Lyapunov(const Eigen::MatrixBase<Eigen::MatrixXd>&, LyapunovOptions);
ASE_INST_ Lyapunov<double, Eigen::Dynamic>& Lyapunov<double, Eigen::Dynamic>::compute<Eigen::MatrixXd>(const Eigen::MatrixBase<Eigen::MatrixXd>&, LyapunovOptions);
ASE_INST_ LyapunovResult<double, Eigen::Dynamic, Eigen::Dynamic> Lyapunov<double, Eigen::Dynamic>::solve<Eigen::MatrixXd>(const Eigen::MatrixBase<Eigen::MatrixXd>&) const;
ASE_INST_ LyapunovResult<double, Eigen::Dynamic, Eigen::Dynamic> Lyapunov<double, Eigen::Dynamic>::solve_transposed<Eigen::MatrixXd>(const Eigen::MatrixBase<Eigen::MatrixXd>&) const;
ASE_INST_ LyapunovResult<double, Eigen::Dynamic, Eigen::Dynamic> Lyapunov<double, Eigen::Dynamic>::solve_stein<Eigen::MatrixXd>(const Eigen::MatrixBase<Eigen::MatrixXd>&) const;
ASE_INST_ Lyapunov<double, Eigen::Dynamic>::OutputResult Lyapunov<double, Eigen::Dynamic>::solve_output<Eigen::VectorXd, Eigen::MatrixXd>(const Eigen::MatrixBase<Eigen::VectorXd>&, const Eigen::MatrixBase<Eigen::MatrixXd>&) const;
ASE_INST_ Lyapunov<double, Eigen::Dynamic>::OutputResult Lyapunov<double, Eigen::Dynamic>::solve_output<Eigen::MatrixXd, Eigen::MatrixXd>(const Eigen::MatrixBase<Eigen::MatrixXd>&, const Eigen::MatrixBase<Eigen::MatrixXd>&) const;
ASE_INST_ bool Lyapunov<double, Eigen::Dynamic>::solve_double<Lyapunov<double, Eigen::Dynamic>::Kind::continuous>(const Eigen::MatrixXd&, Eigen::MatrixXd&) const;
ASE_INST_ bool Lyapunov<double, Eigen::Dynamic>::solve_double<Lyapunov<double, Eigen::Dynamic>::Kind::transposed>(const Eigen::MatrixXd&, Eigen::MatrixXd&) const;
ASE_INST_ bool Lyapunov<double, Eigen::Dynamic>::solve_double<Lyapunov<double, Eigen::Dynamic>::Kind::stein>(const Eigen::MatrixXd&, Eigen::MatrixXd&) const;
ASE_INST_ double Lyapunov<double, Eigen::Dynamic>::residual_of<Lyapunov<double, Eigen::Dynamic>::Kind::continuous>(const Eigen::MatrixXd&, const Eigen::MatrixXd&, const Eigen::MatrixXd&) const;
ASE_INST_ double Lyapunov<double, Eigen::Dynamic>::residual_of<Lyapunov<double, Eigen::Dynamic>::Kind::transposed>(const Eigen::MatrixXd&, const Eigen::MatrixXd&, const Eigen::MatrixXd&) const;
ASE_INST_ double Lyapunov<double, Eigen::Dynamic>::residual_of<Lyapunov<double, Eigen::Dynamic>::Kind::stein>(const Eigen::MatrixXd&, const Eigen::MatrixXd&, const Eigen::MatrixXd&) const;
ASE_INST_ class Sylvester<Eigen::Dynamic, Eigen::Dynamic>;
ASE_INST_ Sylvester<Eigen::Dynamic, Eigen::Dynamic>::Sylvester(const Eigen::MatrixBase<Eigen::MatrixXd>&, const Eigen::MatrixBase<Eigen::MatrixXd>&, LyapunovOptions);
ASE_INST_ Sylvester<Eigen::Dynamic, Eigen::Dynamic>& Sylvester<Eigen::Dynamic, Eigen::Dynamic>::compute<Eigen::MatrixXd, Eigen::MatrixXd>(const Eigen::MatrixBase<Eigen::MatrixXd>&, const Eigen::MatrixBase<Eigen::MatrixXd>&, LyapunovOptions);
ASE_INST_ LyapunovResult<double, Eigen::Dynamic, Eigen::Dynamic> Sylvester<Eigen::Dynamic, Eigen::Dynamic>::solve<Eigen::MatrixXd>(const Eigen::MatrixBase<Eigen::MatrixXd>&) const;
}  // namespace ase::linalg
#undef ASE_INST_
#endif
