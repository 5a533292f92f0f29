#pragma once
/// \file lapack.hpp
/// \brief Optional LAPACK and BLAS kernels: the real Schur form with Schur vectors (dgees)
/// and the BLAS products of the Lyapunov/Sylvester solvers, the eigen-solver's dgeev and
/// the complex LU's zgetrf/zgetrs (linalg/eigen_solver.hpp, linalg/complex_lu.hpp).
///
/// Compiled only when `ASE_USE_LAPACK` is defined (CMake: `-DASE_USE_LAPACK=ON`,
/// which also links LAPACK::LAPACK into ase::ase); otherwise this header is an
/// empty shell and ase::linalg::lapack_available is false. The wrappers report
/// LAPACK's `info` as an ase::Status with a message naming the routine; they never
/// abort. Used by ase::linalg::Lyapunov and ase::linalg::Sylvester when
/// LyapunovOptions::backend is Backend::lapack (Section 7.3: the Schur
/// form of A serves Eq. (7.26) and all sensitivity solves (7.30)).
///
/// The Fortran interface assumed is the common one of reference LAPACK, OpenBLAS
/// and MKL (LP64): integers and LOGICALs are 32-bit `int` unless `ASE_LAPACK_INT`
/// is defined to another type (e.g. `long long` for an ILP64 build), and every
/// CHARACTER argument is followed by a hidden `std::size_t` length at the end of
/// the argument list (gfortran >= 8, ifort, flang).

#include "ase/core/error.hpp"

namespace ase::linalg {
#if defined(ASE_USE_LAPACK)
/// True when the LAPACK backend is compiled in (`ASE_USE_LAPACK` defined).
inline constexpr bool lapack_available = true;
#else
/// True when the LAPACK backend is compiled in (`ASE_USE_LAPACK` defined).
inline constexpr bool lapack_available = false;
#endif

/// \brief Which library's dense kernels a decomposition runs on: the Lyapunov and
/// Sylvester solvers (LyapunovOptions::backend) and the real eigen-solver of the flutter
/// sweeps and p-k (RealEigenSolver).
enum class Backend {
  eigen,  ///< Eigen's own kernels (always available)
  lapack  ///< LAPACK and BLAS (double, dynamic size; needs ASE_USE_LAPACK)
};

/// Name of a backend, for messages.
inline const char* to_string(Backend b) { return b == Backend::lapack ? "lapack" : "eigen"; }

/// The default backend: LAPACK when it is compiled in, Eigen otherwise.
inline constexpr Backend default_backend = lapack_available ? Backend::lapack : Backend::eigen;

namespace detail {
/// Throws ase::invalid_input when `backend` is Backend::lapack in a build without
/// ASE_USE_LAPACK (the request cannot be honoured): "<where>: <what> = Backend::lapack
/// requested, ...", `what` naming the argument or option.
inline void require_backend(const char* where, const char* what, Backend backend) {
  ASE_THROW_UNLESS(backend != Backend::lapack || lapack_available,
                   where << ": " << what << " = Backend::lapack requested, but ase was built without "
                            "LAPACK; configure with -DASE_USE_LAPACK=ON (or define ASE_USE_LAPACK=1 and "
                            "link LAPACK), or use Backend::eigen");
}
}  // namespace detail
}  // namespace ase::linalg

#if defined(ASE_USE_LAPACK) && (defined(__GNUC__) || defined(__clang__))
extern "C" {
/// OpenBLAS's own thread count; declared weak, so it is null unless the BLAS linked is OpenBLAS.
void openblas_set_num_threads(int) __attribute__((weak));
}
#endif

namespace ase::linalg {
/// \brief Sets the thread count of the linked BLAS where it has one of its own (OpenBLAS),
/// and returns whether it did (false without LAPACK, or on a BLAS without that call).
///
/// ase parallelizes its sweeps itself (the `threads` options): a multithreaded BLAS inside
/// each of those threads oversubscribes the cores, and at the sizes of a flutter sweep (a few
/// hundred states) its threads do not pay even alone (docs/performance.md, "Flutter sweep").
/// The `ase` program calls set_blas_threads(1) at its start; a program that runs ase's
/// parallel sweeps on OpenBLAS does the same, or sets OPENBLAS_NUM_THREADS=1.
inline bool set_blas_threads(int threads) {
#if defined(ASE_USE_LAPACK) && (defined(__GNUC__) || defined(__clang__))
  if (openblas_set_num_threads != nullptr) {
    openblas_set_num_threads(threads);
    return true;
  }
#endif
  (void)threads;
  return false;
}
}  // namespace ase::linalg

#if defined(ASE_USE_LAPACK)

#include <algorithm>
#include <complex>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/error.hpp"

#ifndef ASE_LAPACK_INT
/// Fortran INTEGER/LOGICAL of the LAPACK linked against (32-bit for LP64 builds).
#define ASE_LAPACK_INT int
#endif

extern "C" {
/// LAPACK DGEES: real Schur form A = Z T Z^T with Schur vectors Z.
void dgees_(const char* jobvs, const char* sort,
            ASE_LAPACK_INT (*select)(const double*, const double*), const ASE_LAPACK_INT* n,
            double* a, const ASE_LAPACK_INT* lda, ASE_LAPACK_INT* sdim, double* wr, double* wi,
            double* vs, const ASE_LAPACK_INT* ldvs, double* work, const ASE_LAPACK_INT* lwork,
            ASE_LAPACK_INT* bwork, ASE_LAPACK_INT* info, std::size_t jobvs_len,
            std::size_t sort_len);
/// LAPACK DGEEV: eigenvalues and, optionally, right eigenvectors of a general real matrix.
void dgeev_(const char* jobvl, const char* jobvr, const ASE_LAPACK_INT* n, double* a,
            const ASE_LAPACK_INT* lda, double* wr, double* wi, double* vl, const ASE_LAPACK_INT* ldvl,
            double* vr, const ASE_LAPACK_INT* ldvr, double* work, const ASE_LAPACK_INT* lwork,
            ASE_LAPACK_INT* info, std::size_t jobvl_len, std::size_t jobvr_len);
/// LAPACK ZGETRF: A = P L U of a complex m x n matrix, partial pivoting (blocked).
void zgetrf_(const ASE_LAPACK_INT* m, const ASE_LAPACK_INT* n, std::complex<double>* a,
             const ASE_LAPACK_INT* lda, ASE_LAPACK_INT* ipiv, ASE_LAPACK_INT* info);
/// LAPACK ZGETRS: solves op(A) X = B with the factors of ZGETRF.
void zgetrs_(const char* trans, const ASE_LAPACK_INT* n, const ASE_LAPACK_INT* nrhs,
             const std::complex<double>* a, const ASE_LAPACK_INT* lda, const ASE_LAPACK_INT* ipiv,
             std::complex<double>* b, const ASE_LAPACK_INT* ldb, ASE_LAPACK_INT* info,
             std::size_t trans_len);
}

namespace ase::linalg::lapack {

/// Fortran integer type of the linked LAPACK.
using lapack_int = ASE_LAPACK_INT;

/// \brief Real Schur form \f$A = U T U^T\f$ by LAPACK dgees (JOBVS = 'V', no sorting).
///
/// On entry `A` holds the matrix; on exit the upper quasi-triangular T, with the
/// entries below the first subdiagonal set to zero and the 2x2 blocks in LAPACK's
/// standard form (equal diagonal, off-diagonal entries of opposite sign). `U` is
/// resized to n x n and receives the orthogonal Schur vectors; `wr`, `wi` the real
/// and imaginary parts of the eigenvalues (conjugate pairs adjacent, positive
/// imaginary part first).
/// \return Status::ok, or Status::not_converged with `message` naming dgees and
/// its info (info > 0: the QR iteration failed; info < 0: an illegal argument).
/// Throws ase::invalid_input for a non-square or non-finite A (checked here so that
/// LAPACK's XERBLA, which stops the program, is never reached).
inline Status real_schur(Eigen::Ref<Eigen::MatrixXd> A, Eigen::MatrixXd& U, Eigen::VectorXd& wr,
                         Eigen::VectorXd& wi, std::string& message) {
  ASE_THROW_UNLESS(A.rows() == A.cols(), "ase::linalg::lapack::real_schur: argument 'A' must be "
                                         "square; found " << A.rows() << " x " << A.cols());
  ASE_THROW_UNLESS(A.allFinite(),
                   "ase::linalg::lapack::real_schur: argument 'A' must be finite; found NaN/Inf");
  message.clear();
  const lapack_int n = lapack_int(A.rows());
  U.resize(A.rows(), A.rows());
  wr.resize(A.rows());
  wi.resize(A.rows());
  if (n == 0) return Status::ok;
  const lapack_int lda = lapack_int(A.outerStride()), ldvs = std::max<lapack_int>(1, n);
  lapack_int sdim = 0, info = 0, lwork = -1;
  lapack_int bwork = 0;  // not referenced for SORT = 'N'
  double wquery = 0;
  // Below the crossovers of LAPACK's blocked codes (dgehrd and dorghr: 128, dhseqr's
  // multishift QR: 75) dgees runs unblocked, for which the minimal workspace 3n is optimal:
  // the query is skipped (at n <= 16 it is a fifth of the whole call).
  if (n < 64) wquery = 3.0 * double(n);
  else
    dgees_("V", "N", nullptr, &n, A.data(), &lda, &sdim, wr.data(), wi.data(), U.data(), &ldvs,
           &wquery, &lwork, &bwork, &info, 1, 1);
  if (info == 0) {
    lwork = std::max<lapack_int>(lapack_int(wquery), 3 * n);
    std::vector<double> work(static_cast<std::size_t>(lwork));
    dgees_("V", "N", nullptr, &n, A.data(), &lda, &sdim, wr.data(), wi.data(), U.data(), &ldvs,
           work.data(), &lwork, &bwork, &info, 1, 1);
  }
  if (info != 0) {
    std::ostringstream os;
    os << "ase::linalg::lapack::real_schur: LAPACK dgees returned info = " << info
       << (info > 0 ? " (the QR algorithm failed to compute all eigenvalues)"
                    : " (an argument had an illegal value)");
    message = os.str();
    return Status::not_converged;
  }
  if (n > 2) A.bottomLeftCorner(n - 2, n - 2).triangularView<Eigen::Lower>().setZero();
  return Status::ok;
}

}  // namespace ase::linalg::lapack

// ---- BLAS and LAPACK kernels of the Lyapunov/Sylvester solvers' LAPACK backend

extern "C" {
/// BLAS DGEMM: C = alpha op(A) op(B) + beta C (the back-transformations of the LAPACK backend).
void dgemm_(const char* transa, const char* transb, const ASE_LAPACK_INT* m, const ASE_LAPACK_INT* n,
            const ASE_LAPACK_INT* k, const double* alpha, const double* a, const ASE_LAPACK_INT* lda,
            const double* b, const ASE_LAPACK_INT* ldb, const double* beta, double* c,
            const ASE_LAPACK_INT* ldc, std::size_t transa_len, std::size_t transb_len);
/// BLAS DTRMM: B = alpha op(A) B or alpha B op(A) with A triangular.
void dtrmm_(const char* side, const char* uplo, const char* transa, const char* diag,
            const ASE_LAPACK_INT* m, const ASE_LAPACK_INT* n, const double* alpha, const double* a,
            const ASE_LAPACK_INT* lda, double* b, const ASE_LAPACK_INT* ldb, std::size_t side_len,
            std::size_t uplo_len, std::size_t transa_len, std::size_t diag_len);
/// BLAS DSYR2K: C = alpha (A B^T + B A^T) + beta C on one triangle of C (n x n, A and B n x k).
void dsyr2k_(const char* uplo, const char* trans, const ASE_LAPACK_INT* n, const ASE_LAPACK_INT* k,
             const double* alpha, const double* a, const ASE_LAPACK_INT* lda, const double* b,
             const ASE_LAPACK_INT* ldb, const double* beta, double* c, const ASE_LAPACK_INT* ldc,
             std::size_t uplo_len, std::size_t trans_len);
}

namespace ase::linalg::detail {


/// C = alpha op(A) op(B) + beta C (BLAS dgemm) for column-major double matrices or blocks
/// of them: C is m x n, the inner dimension k is read off A.
template <class MA, class MB, class MC>
void blas_gemm(bool ta, bool tb, double alpha, const MA& A, const MB& B, double beta, MC&& C) {
  const ASE_LAPACK_INT m = ASE_LAPACK_INT(C.rows()), n = ASE_LAPACK_INT(C.cols());
  const ASE_LAPACK_INT k = ASE_LAPACK_INT(ta ? A.rows() : A.cols());
  if (m == 0 || n == 0) return;
  const ASE_LAPACK_INT lda = std::max<ASE_LAPACK_INT>(1, ASE_LAPACK_INT(A.outerStride()));
  const ASE_LAPACK_INT ldb = std::max<ASE_LAPACK_INT>(1, ASE_LAPACK_INT(B.outerStride()));
  const ASE_LAPACK_INT ldc = std::max<ASE_LAPACK_INT>(1, ASE_LAPACK_INT(C.outerStride()));
  dgemm_(ta ? "T" : "N", tb ? "T" : "N", &m, &n, &k, &alpha, A.data(), &lda, B.data(), &ldb, &beta,
         C.data(), &ldc, 1, 1);
}

/// Copies the strict upper triangle of the square C into its strict lower triangle.
template <class CM>
void mirror_upper(CM&& C) {
  for (Eigen::Index j = 0; j < C.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) C(j, i) = C(i, j);
}

/// \brief \f$F = \alpha\, U^T Q U\f$ (`transpose_u` true) or \f$\alpha\, U Q U^T\f$ (false)
/// for symmetric Q, all n x n: with \f$Q = L + L^T\f$, L the lower triangle of Q with half
/// its diagonal, \f$U^T Q U = V^T U + U^T V\f$ for \f$V = L^T U\f$ (dtrmm) and the sum
/// is one dsyr2k on one triangle, mirrored: 1.55 instead of 2 dgemm times (OpenBLAS,
/// docs/performance.md). `W` is workspace. F may be Q itself: Q is read (dtrmm, its diagonal)
/// before dsyr2k writes F.
template <class MQ, class MU, class MF, class MW>
void blas_congruence(bool transpose_u, double alpha, const MQ& Q, const MU& U, MF& F, MW& W) {
  const ASE_LAPACK_INT n = ASE_LAPACK_INT(U.rows());
  if (n == 0) return;
  const ASE_LAPACK_INT ld = n;
  const double one = 1.0, zero = 0.0;
  W = U;
  if (transpose_u) {
    // V = L^T U: lower(Q)^T U by dtrmm, minus half the diagonal's share
    dtrmm_("L", "L", "T", "N", &n, &n, &one, Q.data(), &ld, W.data(), &ld, 1, 1, 1, 1);
    for (Eigen::Index i = 0; i < U.rows(); ++i) W.row(i) -= (0.5 * Q(i, i)) * U.row(i);
    dsyr2k_("U", "T", &n, &n, &alpha, W.data(), &ld, U.data(), &ld, &zero, F.data(), &ld, 1, 1);
  } else {
    // W = U L: U lower(Q) by dtrmm, minus half the diagonal's share; U Q U^T = W U^T + U W^T
    dtrmm_("R", "L", "N", "N", &n, &n, &one, Q.data(), &ld, W.data(), &ld, 1, 1, 1, 1);
    for (Eigen::Index j = 0; j < U.cols(); ++j) W.col(j) -= (0.5 * Q(j, j)) * U.col(j);
    dsyr2k_("U", "N", &n, &n, &alpha, W.data(), &ld, U.data(), &ld, &zero, F.data(), &ld, 1, 1);
  }
  mirror_upper(F);
}

}  // namespace ase::linalg::detail

#endif  // ASE_USE_LAPACK
