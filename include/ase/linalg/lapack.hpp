#pragma once
/// \file lapack.hpp
/// \brief Optional LAPACK kernels of the Lyapunov/Sylvester solvers: the real Schur
/// form with Schur vectors (dgees) and the quasi-triangular Sylvester solve (dtrsyl).
///
/// Compiled only when `ASE_USE_LAPACK` is defined (CMake: `-DASE_USE_LAPACK=ON`,
/// which also links LAPACK::LAPACK into ase::ase); otherwise this header is an
/// empty shell and ase::linalg::lapack_available is false. The wrappers report
/// LAPACK's `info` as an ase::Status with a message naming the routine; they never
/// abort. Used by ase::linalg::Lyapunov and ase::linalg::Sylvester when
/// LyapunovOptions::backend is LyapunovBackend::lapack (Section 7.3: the Schur
/// form of A serves Eq. (7.26) and all sensitivity solves (7.30)).
///
/// The Fortran interface assumed is the common one of reference LAPACK, OpenBLAS
/// and MKL (LP64): integers and LOGICALs are 32-bit `int` unless `ASE_LAPACK_INT`
/// is defined to another type (e.g. `long long` for an ILP64 build), and every
/// CHARACTER argument is followed by a hidden `std::size_t` length at the end of
/// the argument list (gfortran >= 8, ifort, flang).

namespace ase::linalg {
#if defined(ASE_USE_LAPACK)
/// True when the LAPACK backend is compiled in (`ASE_USE_LAPACK` defined).
inline constexpr bool lapack_available = true;
#else
/// True when the LAPACK backend is compiled in (`ASE_USE_LAPACK` defined).
inline constexpr bool lapack_available = false;
#endif
}  // namespace ase::linalg

#if defined(ASE_USE_LAPACK)

#include <algorithm>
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
/// LAPACK DTRSYL: op(A) X + isgn X op(B) = scale C with A, B upper quasi-triangular.
void dtrsyl_(const char* trana, const char* tranb, const ASE_LAPACK_INT* isgn,
             const ASE_LAPACK_INT* m, const ASE_LAPACK_INT* n, const double* a,
             const ASE_LAPACK_INT* lda, const double* b, const ASE_LAPACK_INT* ldb, double* c,
             const ASE_LAPACK_INT* ldc, double* scale, ASE_LAPACK_INT* info,
             std::size_t trana_len, std::size_t tranb_len);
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

/// \brief Quasi-triangular Sylvester equation by LAPACK dtrsyl:
/// \f$\mathrm{op}(S) Y + \mathrm{isgn}\, Y\, \mathrm{op}(T) = \mathrm{scale}\, C\f$,
/// S (m x m) and T (n x n) upper quasi-triangular (real Schur forms), C (m x n)
/// overwritten by Y. `scale` (0 < scale <= 1) is LAPACK's overflow guard: the
/// solution of the unscaled equation is Y / scale.
/// \param trans_s apply S transposed (TRANA = 'T')
/// \param trans_t apply T transposed (TRANB = 'T')
/// \param isgn +1 or -1
/// \return Status::ok; Status::no_unique_solution when dtrsyl reports info = 1
/// (S and -isgn T have common or close eigenvalues; perturbed values were used,
/// so Y is not trustworthy), or info < 0 (an illegal argument); `message` names
/// dtrsyl and its info. Throws ase::invalid_input for isgn not +-1 or inconsistent
/// shapes (checked here so that LAPACK's XERBLA, which stops the program, is never
/// reached).
inline Status quasi_triangular_sylvester(bool trans_s, bool trans_t, int isgn,
                                         const Eigen::Ref<const Eigen::MatrixXd>& S,
                                         const Eigen::Ref<const Eigen::MatrixXd>& T,
                                         Eigen::Ref<Eigen::MatrixXd> C, double& scale,
                                         std::string& message) {
  static constexpr const char* where = "ase::linalg::lapack::quasi_triangular_sylvester";
  ASE_THROW_UNLESS(isgn == 1 || isgn == -1,
                   where << ": argument 'isgn' must be +1 or -1; found " << isgn);
  ASE_THROW_UNLESS(S.rows() == S.cols() && T.rows() == T.cols(),
                   where << ": arguments 'S' and 'T' must be square; found " << S.rows() << " x "
                         << S.cols() << " and " << T.rows() << " x " << T.cols());
  ASE_THROW_UNLESS(C.rows() == S.rows() && C.cols() == T.rows(),
                   where << ": argument 'C' must be " << S.rows() << " x " << T.rows()
                         << "; found " << C.rows() << " x " << C.cols());
  message.clear();
  scale = 1.0;
  const lapack_int m = lapack_int(S.rows()), n = lapack_int(T.rows());
  if (m == 0 || n == 0) return Status::ok;
  const lapack_int sg = lapack_int(isgn);
  const lapack_int lda = lapack_int(S.outerStride()), ldb = lapack_int(T.outerStride());
  const lapack_int ldc = lapack_int(C.outerStride());
  lapack_int info = 0;
  dtrsyl_(trans_s ? "T" : "N", trans_t ? "T" : "N", &sg, &m, &n, S.data(), &lda, T.data(), &ldb,
          C.data(), &ldc, &scale, &info, 1, 1);
  if (info != 0) {
    std::ostringstream os;
    os << where << ": LAPACK dtrsyl returned info = " << info
       << (info == 1 ? " (eigenvalues lambda_i + isgn mu_j ~ 0: no unique solution; perturbed "
                       "values were used)"
                     : " (an argument had an illegal value)");
    message = os.str();
    return Status::no_unique_solution;
  }
  return Status::ok;
}

}  // namespace ase::linalg::lapack

#endif  // ASE_USE_LAPACK
