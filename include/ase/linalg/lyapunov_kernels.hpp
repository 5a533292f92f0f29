#pragma once
/// \file lyapunov_kernels.hpp
/// \brief The quasi-triangular kernels of the Bartels-Stewart solvers of lyapunov.hpp:
/// Lyapunov \f$T Y + Y T^T = C\f$, Stein \f$T Y T^T - Y = C\f$ and Sylvester
/// \f$S Y + Y T = C\f$ with S, T upper quasi-triangular (a real Schur form), by block
/// back-substitution over the 1x1 and 2x2 diagonal blocks; the eigenvalues of such a
/// matrix and their separation. With ASE_USE_LAPACK, the recursive blocked Lyapunov and
/// Sylvester solves on BLAS dgemm and dsyr2k (the glue is lapack.hpp). Templates on the matrix types
/// (fixed sizes stay on the stack); double values.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "ase/core/error.hpp"
#include "ase/linalg/lapack.hpp"

namespace ase::linalg::detail {

/// Block starts of an upper quasi-triangular matrix: `start[k]`, sizes 1 or 2.
template <class TM>
bool is_block_start_2(const TM& T, Eigen::Index i) {
  return i + 1 < T.rows() && T(i + 1, i) != 0.0;
}

/// \brief Solves the m x m system K z = b (m = 2 or 4, the Kronecker forms of
/// small_sylvester) by Gaussian elimination with complete pivoting; K and b are overwritten.
/// A pivot below `smin` is replaced by `smin` and reported by returning false. The order is
/// a template parameter so that the loops unroll: these systems are solved once per pair of
/// diagonal blocks, O(n^2) times per solve.
template <int m>
bool complete_pivoting_solve(double (&K)[4][4], double (&b)[4], double (&z)[4], double smin) {
  int perm[m];
  for (int k = 0; k < m; ++k) perm[k] = k;
  bool ok = true;
  for (int k = 0; k < m; ++k) {
    int pr = k, pc = k;
    double best = -1;
    for (int i = k; i < m; ++i)
      for (int j = k; j < m; ++j)
        if (std::abs(K[i][j]) > best) { best = std::abs(K[i][j]); pr = i; pc = j; }
    if (pr != k) {
      for (int j = 0; j < m; ++j) std::swap(K[k][j], K[pr][j]);
      std::swap(b[k], b[pr]);
    }
    if (pc != k) {
      for (int i = 0; i < m; ++i) std::swap(K[i][k], K[i][pc]);
      std::swap(perm[k], perm[pc]);
    }
    if (std::abs(K[k][k]) < smin) { K[k][k] = (K[k][k] < 0 ? -smin : smin); ok = false; }
    for (int i = k + 1; i < m; ++i) {
      const double f = K[i][k] / K[k][k];
      if (f == 0.0) continue;
      for (int j = k + 1; j < m; ++j) K[i][j] -= f * K[k][j];
      b[i] -= f * b[k];
    }
  }
  double y[4];
  for (int k = m - 1; k >= 0; --k) {
    double s = b[k];
    for (int j = k + 1; j < m; ++j) s -= K[k][j] * y[j];
    y[k] = s / K[k][k];
  }
  for (int k = 0; k < m; ++k) z[perm[k]] = y[k];
  return ok;
}

/// \brief Solve the small system \f$S Z + Z M = R\f$ (continuous, `discrete` false)
/// or \f$S Z M - Z = R\f$ (discrete) with S q x q, M p x p, q, p in {1, 2}, in place
/// in R. Gaussian elimination with complete pivoting on the Kronecker form; a
/// pivot below `smin` is replaced by `smin` (the solution stays finite) and the
/// near-singularity is reported by returning false.
template <bool discrete, class SM, class MM, class RM>
bool small_sylvester(const SM& S, Eigen::Index q, const MM& M, Eigen::Index p, RM& Rb,
                     double smin) {
  if (q == 1 && p == 1) {
    const double k = discrete ? S(0, 0) * M(0, 0) - 1.0 : S(0, 0) + M(0, 0);
    bool ok = true;
    double kk = k;
    if (std::abs(kk) < smin) { kk = (kk < 0 ? -smin : smin); ok = false; }
    Rb(0, 0) /= kk;
    return ok;
  }
  const int m = int(q * p);
  double K[4][4] = {};
  double b[4];
  // vec(S Z) = (I_p (x) S) vec Z ; vec(Z M) = (M^T (x) I_q) vec Z ; vec(S Z M) = (M^T (x) S) vec Z
  for (int c = 0; c < int(p); ++c)
    for (int r = 0; r < int(q); ++r) {
      const int row = c * int(q) + r;
      b[row] = Rb(r, c);
      for (int c2 = 0; c2 < int(p); ++c2)
        for (int r2 = 0; r2 < int(q); ++r2) {
          const int col = c2 * int(q) + r2;
          double v;
          if (discrete) {
            v = M(c2, c) * S(r, r2) - (row == col ? 1.0 : 0.0);
          } else {
            v = (c == c2 ? S(r, r2) : 0.0) + (r == r2 ? M(c2, c) : 0.0);
          }
          K[row][col] = v;
        }
    }
  double z[4];
  const bool ok = m == 2 ? complete_pivoting_solve<2>(K, b, z, smin)
                         : complete_pivoting_solve<4>(K, b, z, smin);
  for (int c = 0; c < int(p); ++c)
    for (int r = 0; r < int(q); ++r) Rb(r, c) = z[c * int(q) + r];
  return ok;
}

/// \brief Back-substitution for a block column: solve
/// \f$S_{0:r} Z + Z M = R\f$ (continuous) or \f$S_{0:r} Z M - Z = R\f$ (discrete)
/// for the rows 0..r-1 of Z (R is r x p, overwritten by Z), S upper
/// quasi-triangular whose 2x2 blocks do not straddle row r. Column-oriented
/// updates keep the access to S contiguous.
template <bool discrete, class SM, class MM, class RM>
bool quasi_triangular_block_solve(const SM& S, Eigen::Index r, const MM& M, Eigen::Index p,
                                  RM& Rb, double smin) {
  bool ok = true;
  Eigen::Index ie = r;  // one past the current row block
  while (ie > 0) {
    const Eigen::Index is = (ie >= 2 && S(ie - 1, ie - 2) != 0.0) ? ie - 2 : ie - 1;
    const Eigen::Index q = ie - is;
    Eigen::Block<RM> Z = Rb.block(is, 0, q, p);
    ok = small_sylvester<discrete>(S.block(is, is, q, q), q, M, p, Z, smin) && ok;
    if (is > 0) {
      // R_{0:is} -= S_{0:is, I} W with W = Z (continuous) or Z M (discrete), q x p with
      // q, p <= 2: as q p column updates (axpy), since a matrix product of depth q would
      // first copy (pack) the panel of S
      Eigen::Matrix<double, 2, 2> W = Eigen::Matrix<double, 2, 2>::Zero();
      if (discrete) W.topLeftCorner(q, p) = Z * M.topLeftCorner(p, p);
      else W.topLeftCorner(q, p) = Z;
      for (Eigen::Index c = 0; c < p; ++c)
        for (Eigen::Index k = 0; k < q; ++k)
          Rb.col(c).head(is) -= W(k, c) * S.col(is + k).head(is);
    }
    ie = is;
  }
  return ok;
}

/// \brief Solve \f$T Y + Y T^T = C\f$ for symmetric C, T upper quasi-triangular,
/// in place (C becomes Y). Only the upper triangle is solved for; the lower
/// triangle is mirrored as the block columns complete, so the updates are products
/// of contiguous panels with the rows of T (Eigen GEMV/GEMM kernels).
template <class TM, class CM>
bool lyapunov_schur_solve(const TM& T, CM& C, double smin) {
  const Eigen::Index n = T.rows();
  bool ok = true;
  Eigen::Index je1 = n;  // one past the current block column
  while (je1 > 0) {
    const Eigen::Index js = (je1 >= 2 && T(je1 - 1, je1 - 2) != 0.0) ? je1 - 2 : je1 - 1;
    const Eigen::Index p = je1 - js;
    if (je1 < n) {
      const Eigen::Index rest = n - je1;
      // C(0:je1, J) -= Y(0:je1, rest) T(J, rest)^T + T(0:je1, rest) Y(rest, J), a column at
      // a time: matrix-vector products stream the panels once each, where a matrix product
      // with one or two columns would first copy (pack) them
      for (Eigen::Index c = js; c < je1; ++c) {
        C.col(c).head(je1).noalias() -=
            C.block(0, je1, je1, rest) * T.row(c).segment(je1, rest).transpose();
        C.col(c).head(je1).noalias() -= T.block(0, je1, je1, rest) * C.col(c).segment(je1, rest);
      }
    }
    const Eigen::Matrix<double, 2, 2> M = [&] {
      Eigen::Matrix<double, 2, 2> m = Eigen::Matrix<double, 2, 2>::Zero();
      m.topLeftCorner(p, p) = T.block(js, js, p, p).transpose();
      return m;
    }();
    Eigen::Block<CM> Rb = C.block(0, js, je1, p);
    ok = quasi_triangular_block_solve<false>(T, je1, M, p, Rb, smin) && ok;
    C.block(js, 0, p, js) = C.block(0, js, js, p).transpose();
    // the diagonal block is symmetric in exact arithmetic; symmetrize round-off
    if (p == 2) {
      const double off = 0.5 * (C(js, js + 1) + C(js + 1, js));
      C(js, js + 1) = C(js + 1, js) = off;
    }
    je1 = js;
  }
  return ok;
}

/// \brief Solve \f$T Y T^T - Y = C\f$ (discrete Lyapunov/Stein) in place, full Y.
template <class TM, class CM>
bool stein_schur_solve(const TM& T, CM& C, double smin) {
  const Eigen::Index n = T.rows();
  bool ok = true;
  using Panel = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                              TM::MaxRowsAtCompileTime == 1 ? Eigen::RowMajor : Eigen::ColMajor,
                              TM::MaxRowsAtCompileTime, 2>;
  Eigen::Index je1 = n;
  while (je1 > 0) {
    const Eigen::Index js = (je1 >= 2 && T(je1 - 1, je1 - 2) != 0.0) ? je1 - 2 : je1 - 1;
    const Eigen::Index p = je1 - js;
    if (je1 < n) {
      const Eigen::Index rest = n - je1;
      // (T Y T^T)_{:,J} = T (Y_J T_JJ^T + W), W = Y(:, rest) T(J, rest)^T
      Panel W(n, p);
      W.noalias() = C.block(0, je1, n, rest) * T.block(js, je1, p, rest).transpose();
      C.block(0, js, n, p).noalias() -= T * W;
    }
    Eigen::Matrix<double, 2, 2> M = Eigen::Matrix<double, 2, 2>::Zero();
    M.topLeftCorner(p, p) = T.block(js, js, p, p).transpose();
    Eigen::Block<CM> Rb = C.block(0, js, n, p);
    ok = quasi_triangular_block_solve<true>(T, n, M, p, Rb, smin) && ok;
    je1 = js;
  }
  return ok;
}

/// \brief Solve \f$S Y + Y T = C\f$ in place, S (m x m) and T (n x n) upper
/// quasi-triangular; block columns of Y from left to right.
template <class SM, class TM, class CM>
bool sylvester_schur_solve(const SM& S, const TM& T, CM& C, double smin) {
  const Eigen::Index m = S.rows(), n = T.rows();
  bool ok = true;
  Eigen::Index js = 0;
  while (js < n) {
    const Eigen::Index p = (js + 1 < n && T(js + 1, js) != 0.0) ? 2 : 1;
    if (js > 0)
      for (Eigen::Index c = js; c < js + p; ++c)  // matrix-vector products (no packing)
        C.col(c).noalias() -= C.leftCols(js) * T.col(c).head(js);
    Eigen::Matrix<double, 2, 2> M = Eigen::Matrix<double, 2, 2>::Zero();
    M.topLeftCorner(p, p) = T.block(js, js, p, p);
    Eigen::Block<CM> Rb = C.block(0, js, m, p);
    ok = quasi_triangular_block_solve<false>(S, m, M, p, Rb, smin) && ok;
    js += p;
  }
  return ok;
}

/// \brief Solve \f$S Y + Y T^T = C\f$ in place, S (m x m) and T (n x n) upper
/// quasi-triangular: \f$T^T\f$ is lower, so the block columns of Y are found from the
/// right, \f$S Y_J + Y_J T_{JJ}^T = C_J - Y_{:,J+} T_{J,J+}^T\f$ (J+ the columns after the
/// block J). The off-diagonal blocks of the Lyapunov recursion (lyapunov_recursive).
template <class SM, class TM, class CM>
bool sylvester_schur_solve_transposed(const SM& S, const TM& T, CM& C, double smin) {
  const Eigen::Index m = S.rows(), n = T.rows();
  bool ok = true;
  Eigen::Index je1 = n;  // one past the current block column
  while (je1 > 0) {
    const Eigen::Index js = (je1 >= 2 && T(je1 - 1, je1 - 2) != 0.0) ? je1 - 2 : je1 - 1;
    const Eigen::Index p = je1 - js;
    if (je1 < n)
      for (Eigen::Index c = js; c < je1; ++c)  // matrix-vector products, as lyapunov_schur_solve's
        C.col(c).noalias() -= C.block(0, je1, m, n - je1) * T.row(c).segment(je1, n - je1).transpose();
    Eigen::Matrix<double, 2, 2> M = Eigen::Matrix<double, 2, 2>::Zero();
    M.topLeftCorner(p, p) = T.block(js, js, p, p).transpose();
    Eigen::Block<CM> Rb = C.block(0, js, m, p);
    ok = quasi_triangular_block_solve<false>(S, m, M, p, Rb, smin) && ok;
    je1 = js;
  }
  return ok;
}

/// Eigenvalues of an upper quasi-triangular matrix, read off its diagonal blocks.
template <class TM, class EV>
void quasi_triangular_eigenvalues(const TM& T, EV& ev) {
  const Eigen::Index n = T.rows();
  Eigen::Index i = 0;
  while (i < n) {
    if (i + 1 < n && T(i + 1, i) != 0.0) {
      const double a = T(i, i), b = T(i, i + 1), c = T(i + 1, i), d = T(i + 1, i + 1);
      const double pm = 0.5 * (a + d), h = 0.5 * (a - d);
      const double disc = h * h + b * c;
      if (disc < 0) {
        const double w = std::sqrt(-disc);
        ev(i) = std::complex<double>(pm, w);
        ev(i + 1) = std::complex<double>(pm, -w);
      } else {
        const double w = std::sqrt(disc);
        ev(i) = std::complex<double>(pm + w, 0);
        ev(i + 1) = std::complex<double>(pm - w, 0);
      }
      i += 2;
    } else {
      ev(i) = std::complex<double>(T(i, i), 0);
      i += 1;
    }
  }
}

/// Smallest |lambda_i + mu_j| (or |lambda_i mu_j - 1|) over the two spectra.
/// O(n^2) in real arithmetic on squared magnitudes: std::abs of a complex number
/// (hypot) and the complex product (with its inf/NaN recovery) made this loop about
/// 10 ms of a 400-state solve. Squares overflow only for |.| > 1e154 (then the
/// minimum is over the others) and underflow only below 1e-154, far under any
/// separation tolerance, so the decisions are those of the exact magnitudes.
template <class EA, class EB>
double min_pair_sum(const EA& a, const EB& b, bool product_minus_one) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double ar = a(i).real(), ai = a(i).imag();
    for (Eigen::Index j = 0; j < b.size(); ++j) {
      const double br = b(j).real(), bi = b(j).imag();
      const double x = product_minus_one ? ar * br - ai * bi - 1.0 : ar + br;
      const double y = product_minus_one ? ar * bi + ai * br : ai + bi;
      best = std::min(best, x * x + y * y);
    }
  }
  return std::sqrt(best);
}

/// X = (X + X^T) / 2 in place (the same bits as the expression, no temporary).
template <class M>
void symmetrize(M& X) {
  for (Eigen::Index j = 0; j < X.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) {
      const double v = 0.5 * (X(i, j) + X(j, i));
      X(i, j) = v;
      X(j, i) = v;
    }
}

#if defined(ASE_USE_LAPACK)
/// Order up to which the LAPACK backend's quasi-triangular Lyapunov solve runs ase's
/// column-oriented kernel (detail::lyapunov_schur_solve) directly; larger problems are
/// split recursively (detail::lyapunov_recursive) until the diagonal blocks are this small.
/// Measured with bench/bench_lyapunov.cpp built with -DASE_LYAPUNOV_LEAF_ORDER=16, 32, 64,
/// 128: within the noise of each other from n = 50 to 400 (docs/performance.md).
#ifndef ASE_LYAPUNOV_LEAF_ORDER
#define ASE_LYAPUNOV_LEAF_ORDER 64
#endif
inline constexpr Eigen::Index lyapunov_leaf_order = ASE_LYAPUNOV_LEAF_ORDER;

/// \brief Recursive blocked solve of \f$S Y + Y \mathrm{op}(T) = C\f$ in place, S (m x m)
/// and T (n x n) upper quasi-triangular, op(T) = T^T (`transposed_t`: the off-diagonal
/// blocks of lyapunov_recursive) or T (ase::linalg::Sylvester).
///
/// The larger of the two orders is halved between diagonal blocks (a 2x2 block stays
/// whole). Rows, \f$S = [S_{11}\ S_{12};\ 0\ S_{22}]\f$: \f$S_{22} Y_2 + Y_2\,\mathrm{op}(T)
/// = C_2\f$, then \f$S_{11} Y_1 + Y_1\,\mathrm{op}(T) = C_1 - S_{12} Y_2\f$. Columns,
/// \f$T = [T_{11}\ T_{12};\ 0\ T_{22}]\f$ and \f$Y = [Y_a\ Y_b]\f$: for op(T) = T^T first
/// \f$S Y_b + Y_b T_{22}^T = C_b\f$, then \f$S Y_a + Y_a T_{11}^T = C_a - Y_b T_{12}^T\f$;
/// for op(T) = T first \f$S Y_a + Y_a T_{11} = C_a\f$, then \f$S Y_b + Y_b T_{22} = C_b - Y_a
/// T_{12}\f$. The updates are BLAS dgemm; blocks with both orders <= lyapunov_leaf_order go
/// to ase's column kernels (sylvester_schur_solve_transposed, sylvester_schur_solve), so
/// that all but O(leaf n^2) of the work is level-3. False when a near-singular pivot was
/// perturbed (\f$\lambda_i(S) + \lambda_j(T) \approx 0\f$).
template <bool transposed_t>
bool sylvester_recursive(const Eigen::Ref<const Eigen::MatrixXd>& S,
                         const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::Ref<Eigen::MatrixXd> C,
                         double smin) {
  const Eigen::Index m = S.rows(), n = T.rows();
  if (m == 0 || n == 0) return true;
  if (m <= lyapunov_leaf_order && n <= lyapunov_leaf_order) {
    if constexpr (transposed_t) return sylvester_schur_solve_transposed(S, T, C, smin);
    else return sylvester_schur_solve(S, T, C, smin);
  }
  bool ok = true;
  if (m >= n) {
    Eigen::Index k = m / 2;
    if (S(k, k - 1) != 0.0) ++k;  // a 2x2 block stays whole
    const Eigen::Index r = m - k;
    ok = sylvester_recursive<transposed_t>(S.bottomRightCorner(r, r), T, C.bottomRows(r), smin);
    blas_gemm(false, false, -1.0, S.topRightCorner(k, r), C.bottomRows(r), 1.0, C.topRows(k));
    ok = sylvester_recursive<transposed_t>(S.topLeftCorner(k, k), T, C.topRows(k), smin) && ok;
  } else {
    Eigen::Index k = n / 2;
    if (T(k, k - 1) != 0.0) ++k;
    const Eigen::Index r = n - k;
    if constexpr (transposed_t) {
      ok = sylvester_recursive<true>(S, T.bottomRightCorner(r, r), C.rightCols(r), smin);
      blas_gemm(false, true, -1.0, C.rightCols(r), T.topRightCorner(k, r), 1.0, C.leftCols(k));
      ok = sylvester_recursive<true>(S, T.topLeftCorner(k, k), C.leftCols(k), smin) && ok;
    } else {
      ok = sylvester_recursive<false>(S, T.topLeftCorner(k, k), C.leftCols(k), smin);
      blas_gemm(false, false, -1.0, C.leftCols(k), T.topRightCorner(k, r), 1.0, C.rightCols(r));
      ok = sylvester_recursive<false>(S, T.bottomRightCorner(r, r), C.rightCols(r), smin) && ok;
    }
  }
  return ok;
}

/// \brief Recursive blocked solve of \f$T Y + Y T^T = C\f$ (C symmetric, T upper
/// quasi-triangular in Schur canonical form), in place: C becomes Y, both triangles.
///
/// With \f$T = [T_{11}\ T_{12};\ 0\ T_{22}]\f$ split between diagonal blocks and Y
/// conformally, the equation falls into the smaller Lyapunov equation
/// \f$T_{22} Y_{22} + Y_{22} T_{22}^T = C_{22}\f$, the Sylvester equation
/// \f$T_{11} Y_{12} + Y_{12} T_{22}^T = C_{12} - T_{12} Y_{22}\f$ (sylvester_recursive) and
/// \f$T_{11} Y_{11} + Y_{11} T_{11}^T = C_{11} - T_{12} Y_{12}^T - Y_{12} T_{12}^T\f$ (the
/// update by BLAS dsyr2k, one triangle), so that all but the small diagonal problems
/// (order <= lyapunov_leaf_order, ase's column kernel) run as level-3 BLAS and only one
/// triangle of each symmetric block is formed. False when a near-singular pivot was
/// perturbed (\f$\lambda_i + \lambda_j \approx 0\f$); the kernels do not rescale against
/// overflow (an overflowed solution is the caller's Status::not_finite).
///
/// Plain `inline` in this header, not in an -inl.hpp: whether it exists depends on the
/// translation unit's ASE_USE_LAPACK, which may differ from the library's (lyapunov.hpp,
/// the list of explicit instantiations).
inline bool lyapunov_recursive(const Eigen::Ref<const Eigen::MatrixXd>& T, Eigen::Ref<Eigen::MatrixXd> C,
                               double smin) {
  const Eigen::Index n = T.rows();
  if (n <= lyapunov_leaf_order) return lyapunov_schur_solve(T, C, smin);
  Eigen::Index k = n / 2;
  if (T(k, k - 1) != 0.0) ++k;  // a 2x2 block stays whole
  const Eigen::Index m = n - k;
  bool ok = lyapunov_recursive(T.bottomRightCorner(m, m), C.bottomRightCorner(m, m), smin);
  // C12 -= T12 Y22, then T11 Y12 + Y12 T22^T = C12
  blas_gemm(false, false, -1.0, T.topRightCorner(k, m), C.bottomRightCorner(m, m), 1.0,
            C.topRightCorner(k, m));
  ok = sylvester_recursive<true>(T.topLeftCorner(k, k), T.bottomRightCorner(m, m),
                                 C.topRightCorner(k, m), smin) && ok;
  // C11 -= T12 Y12^T + Y12 T12^T (upper triangle), mirrored for the diagonal blocks' solves
  {
    const ASE_LAPACK_INT nk = ASE_LAPACK_INT(k), nm = ASE_LAPACK_INT(m);
    const ASE_LAPACK_INT ldt = ASE_LAPACK_INT(T.outerStride()), ldc = ASE_LAPACK_INT(C.outerStride());
    const double alpha = -1.0, beta = 1.0;
    dsyr2k_("U", "N", &nk, &nm, &alpha, T.data() + k * T.outerStride(), &ldt,
            C.data() + k * C.outerStride(), &ldc, &beta, C.data(), &ldc, 1, 1);
  }
  mirror_upper(C.topLeftCorner(k, k));
  ok = lyapunov_recursive(T.topLeftCorner(k, k), C.topLeftCorner(k, k), smin) && ok;
  C.bottomLeftCorner(m, k) = C.topRightCorner(k, m).transpose();
  return ok;
}
#endif  // ASE_USE_LAPACK

}  // namespace ase::linalg::detail
