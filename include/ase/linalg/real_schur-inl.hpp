#pragma once
/// \file real_schur-inl.hpp
/// \brief Definitions of real_schur.hpp (compiled once in ase::compiled; included by the
/// header otherwise).

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "ase/linalg/real_schur.hpp"

namespace ase::linalg {
namespace detail {

/// Column-major view of an n x n matrix: element (i, j) at p[i + j * ld].
struct ColMajor {
  double* p;
  Eigen::Index ld;
  double& operator()(Eigen::Index i, Eigen::Index j) const { return p[i + j * ld]; }
};

/// The overflow- and underflow-safe path of householder(): scaled 2-norm, hypot, and a
/// rescaling of tiny beta so that 1/(alpha - beta) does not overflow. Kept out of line so
/// that the common path inlines into the QR sweep.
#if defined(__GNUC__)
__attribute__((noinline))
#endif
inline double householder_safe(Eigen::Index m, double& alpha, double* x, Eigen::Index inc) {
  double xnorm = 0.0;
  {
    double scale = 0.0, ssq = 1.0;  // overflow-safe 2-norm
    for (Eigen::Index i = 0; i < m - 1; ++i) {
      const double v = x[i * inc];
      if (v != 0.0) {
        const double av = std::abs(v);
        if (scale < av) {
          ssq = 1.0 + ssq * (scale / av) * (scale / av);
          scale = av;
        } else {
          ssq += (av / scale) * (av / scale);
        }
      }
    }
    xnorm = scale * std::sqrt(ssq);
  }
  if (xnorm == 0.0) return 0.0;
  double beta = -std::copysign(std::hypot(alpha, xnorm), alpha);
  const double safmin =
      std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
  int knt = 0;
  if (std::abs(beta) < safmin) {
    const double rsafmn = 1.0 / safmin;
    do {
      ++knt;
      for (Eigen::Index i = 0; i < m - 1; ++i) x[i * inc] *= rsafmn;
      beta *= rsafmn;
      alpha *= rsafmn;
    } while (std::abs(beta) < safmin && knt < 20);
    double s2 = 0.0;
    for (Eigen::Index i = 0; i < m - 1; ++i) s2 += x[i * inc] * x[i * inc];
    beta = -std::copysign(std::hypot(alpha, std::sqrt(s2)), alpha);
  }
  const double tau = (beta - alpha) / beta;
  const double f = 1.0 / (alpha - beta);
  for (Eigen::Index i = 0; i < m - 1; ++i) x[i * inc] *= f;
  for (int k = 0; k < knt; ++k) beta *= safmin;
  alpha = beta;
  return tau;
}

/// \brief Householder reflector \f$H = I - \tau v v^T\f$ with \f$H [\alpha; x] = [\beta; 0]\f$,
/// \f$v = [1; x_{\text{out}}]\f$: on exit `alpha` is beta and x holds v's tail (m - 1 entries,
/// stride `inc`); \f$\tau = 0\f$ when x is already zero.
inline double householder(Eigen::Index m, double& alpha, double* x, Eigen::Index inc) {
  if (m <= 1) return 0.0;
  // Fast path: every entry in [2^-500, 2^500] (or zero) makes the plain sum of squares
  // safe from overflow and underflow, and sqrt is much cheaper than hypot; the bulges of
  // the QR sweep (m = 3) take it almost always.
  constexpr double tiny = 0x1p-500, huge = 0x1p+500;
  double ss = 0.0;
  bool plain = std::abs(alpha) <= huge;
  for (Eigen::Index i = 0; i < m - 1; ++i) {
    const double av = std::abs(x[i * inc]);
    ss += av * av;
    plain = plain && av <= huge && (av >= tiny || av == 0.0);
  }
  if (plain && ss == 0.0) return 0.0;
  if (plain && (std::abs(alpha) >= tiny || alpha == 0.0) && ss >= tiny * tiny) {
    const double beta = -std::copysign(std::sqrt(alpha * alpha + ss), alpha);
    const double tau = (beta - alpha) / beta;
    const double f = 1.0 / (alpha - beta);
    for (Eigen::Index i = 0; i < m - 1; ++i) x[i * inc] *= f;
    alpha = beta;
    return tau;
  }
  return householder_safe(m, alpha, x, inc);
}

/// \brief Standardizes the 2x2 block [a b; c d] by a rotation
/// \f$[a\ b;\ c\ d] = [cs\ {-sn};\ sn\ cs]\,[a'\ b';\ c'\ d']\,[cs\ sn;\ {-sn}\ cs]\f$:
/// real eigenvalues give c' = 0 (upper triangular); a complex pair gives a' = d' and
/// b' c' < 0. The rotation is computed so that it is accurate for nearly equal or tiny
/// entries (the case analysis of LAPACK's dlanv2, derived from the eigenvalues of the block).
inline void standardize_2x2(double& a, double& b, double& c, double& d, double& cs, double& sn) {
  const double eps = std::numeric_limits<double>::epsilon();
  // 2^-485 and 2^485: the square root of safmin / eps, rounded to a power of two, brackets
  // the range in which the squares of the scaled entries are safe
  constexpr double safmn2 = 0x1p-485, safmx2 = 0x1p+485;
  cs = 1.0;
  sn = 0.0;
  if (c == 0.0) return;
  if (b == 0.0) {
    // swap rows and columns: [a 0; c d] -> [d -c; 0 a]
    cs = 0.0;
    sn = 1.0;
    std::swap(a, d);
    b = -c;
    c = 0.0;
    return;
  }
  if (a - d == 0.0 && std::signbit(b) != std::signbit(c)) return;  // already standard
  double temp = a - d;
  double p = 0.5 * temp;
  const double bcmax = std::max(std::abs(b), std::abs(c));
  const double bcmis =
      std::min(std::abs(b), std::abs(c)) * std::copysign(1.0, b) * std::copysign(1.0, c);
  double scale = std::max(std::abs(p), bcmax);
  double z = p / scale * p + bcmax / scale * bcmis;
  if (z >= 4.0 * eps) {
    // real eigenvalues: the triangular form directly
    z = p + std::copysign(std::sqrt(scale) * std::sqrt(z), p);
    a = d + z;
    d = d - bcmax / z * bcmis;
    const double tau = std::hypot(c, z);
    cs = z / tau;
    sn = c / tau;
    b = b - c;
    c = 0.0;
    return;
  }
  // complex or nearly equal real eigenvalues: equalize the diagonal
  double sigma = b + c;
  for (int count = 0; count < 20; ++count) {
    scale = std::max(std::abs(temp), std::abs(sigma));
    if (scale >= safmx2) {
      sigma *= safmn2;
      temp *= safmn2;
    } else if (scale <= safmn2) {
      sigma *= safmx2;
      temp *= safmx2;
    } else {
      break;
    }
  }
  p = 0.5 * temp;
  double tau = std::hypot(sigma, temp);
  cs = std::sqrt(0.5 * (1.0 + std::abs(sigma) / tau));
  sn = -(p / (tau * cs)) * std::copysign(1.0, sigma);
  // [aa bb; cc dd] = [a b; c d] [cs -sn; sn cs], then [a b; c d] = [cs sn; -sn cs] [aa bb; cc dd]
  const double aa = a * cs + b * sn, bb = -a * sn + b * cs;
  const double cc = c * cs + d * sn, dd = -c * sn + d * cs;
  a = aa * cs + cc * sn;
  b = bb * cs + dd * sn;
  c = -aa * sn + cc * cs;
  d = -bb * sn + dd * cs;
  temp = 0.5 * (a + d);
  a = temp;
  d = temp;
  if (c != 0.0) {
    if (b != 0.0) {
      if (std::signbit(b) == std::signbit(c)) {
        // real eigenvalues after all: one more rotation to upper triangular
        const double sab = std::sqrt(std::abs(b)), sac = std::sqrt(std::abs(c));
        p = std::copysign(sab * sac, c);
        tau = 1.0 / std::sqrt(std::abs(b + c));
        a = temp + p;
        d = temp - p;
        b = b - c;
        c = 0.0;
        const double cs1 = sab * tau, sn1 = sac * tau;
        temp = cs * cs1 - sn * sn1;
        sn = cs * sn1 + sn * cs1;
        cs = temp;
      }
    } else {
      b = -c;
      c = 0.0;
      temp = cs;
      cs = -sn;
      sn = temp;
    }
  }
}

/// Plane rotation of two strided vectors: x <- cs x + sn y, y <- cs y - sn x.
inline void rotate(Eigen::Index m, double* x, Eigen::Index incx, double* y, Eigen::Index incy,
                   double cs, double sn) {
  for (Eigen::Index k = 0; k < m; ++k) {
    const double xv = x[k * incx], yv = y[k * incy];
    x[k * incx] = cs * xv + sn * yv;
    y[k * incy] = cs * yv - sn * xv;
  }
}

/// \brief Householder reduction of the n x n matrix `h` to upper-Hessenberg form and the
/// orthogonal factor in `z`: A = Z H Z^T. `tau` and `w` are scratch of length n.
inline void hessenberg_reduce(Eigen::Index n, ColMajor h, ColMajor z, double* tau, double* w) {
  for (Eigen::Index k = 0; k + 2 < n; ++k) {
    const Eigen::Index m = n - k - 1;  // length of the reflector, rows k+1..n-1
    double alpha = h(k + 1, k);
    double* v = &h(k + 2, k);  // tail of v, stored in place of the zeroed entries
    const double t = householder(m, alpha, v, 1);
    tau[k] = t;
    h(k + 1, k) = alpha;
    if (t == 0.0) continue;
    // from the right on columns k+1..n-1, all rows: w = H(:, k+1:) v, H(:, k+1+i) -= t v_i w
    for (Eigen::Index r = 0; r < n; ++r) w[r] = h(r, k + 1);
    for (Eigen::Index i = 1; i < m; ++i) {
      const double vi = v[i - 1];
      const double* col = &h(0, k + 1 + i);
      for (Eigen::Index r = 0; r < n; ++r) w[r] += vi * col[r];
    }
    for (Eigen::Index r = 0; r < n; ++r) w[r] *= t;
    {
      double* col = &h(0, k + 1);
      for (Eigen::Index r = 0; r < n; ++r) col[r] -= w[r];
    }
    for (Eigen::Index i = 1; i < m; ++i) {
      const double vi = v[i - 1];
      double* col = &h(0, k + 1 + i);
      for (Eigen::Index r = 0; r < n; ++r) col[r] -= vi * w[r];
    }
    // from the left on rows k+1..n-1, columns k+1..n-1: one dot product per column
    for (Eigen::Index j = k + 1; j < n; ++j) {
      double* col = &h(k + 1, j);
      double s = col[0];
      for (Eigen::Index i = 1; i < m; ++i) s += v[i - 1] * col[i];
      s *= t;
      col[0] -= s;
      for (Eigen::Index i = 1; i < m; ++i) col[i] -= s * v[i - 1];
    }
  }
  // Z = H_0 H_1 ... H_{n-3}, accumulated backward: each reflector acts on the trailing
  // block only, which is the identity outside the rows and columns already touched.
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) z(i, j) = i == j ? 1.0 : 0.0;
  for (Eigen::Index k = n - 3; k >= 0; --k) {
    const double t = tau[k];
    const Eigen::Index m = n - k - 1;
    double* v = &h(k + 2, k);
    if (t != 0.0) {
      for (Eigen::Index j = k + 1; j < n; ++j) {
        double* col = &z(k + 1, j);
        double s = col[0];
        for (Eigen::Index i = 1; i < m; ++i) s += v[i - 1] * col[i];
        s *= t;
        if (s == 0.0) continue;
        col[0] -= s;
        for (Eigen::Index i = 1; i < m; ++i) col[i] -= s * v[i - 1];
      }
    }
    for (Eigen::Index i = 0; i < m - 1; ++i) v[i] = 0.0;  // H is Hessenberg again
  }
}

/// \brief Francis double-shift QR on the Hessenberg matrix `h` to real Schur form, the
/// transformations accumulated into `z` (all n rows). Returns the number of eigenvalues
/// not converged (0 on success): the iteration stops after `max_sweeps` sweeps in all.
inline Eigen::Index francis_qr(Eigen::Index n, ColMajor h, ColMajor z, long max_sweeps) {
  if (n == 0) return 0;
  const double safmin = std::numeric_limits<double>::min();
  const double ulp = std::numeric_limits<double>::epsilon();
  const double smlnum = safmin * (double(n) / ulp);
  const int kexsh = 10;  // exceptional shift after this many sweeps without deflation
  const double dat1 = 0.75, dat2 = -0.4375;
  long sweeps = 0;
  int kdefl = 0;  // sweeps since the last deflation
  Eigen::Index i = n - 1;
  while (i >= 0) {
    Eigen::Index l = 0;
    bool converged = false;
    while (true) {
      // a negligible subdiagonal entry h(k, k-1), searched from the bottom of the window
      Eigen::Index k = i;
      for (; k > l; --k) {
        const double hkk1 = std::abs(h(k, k - 1));
        if (hkk1 <= smlnum) break;
        double tst = std::abs(h(k - 1, k - 1)) + std::abs(h(k, k));
        if (tst == 0.0) {
          if (k - 2 >= 0) tst += std::abs(h(k - 1, k - 2));
          if (k + 1 < n) tst += std::abs(h(k + 1, k));
        }
        if (hkk1 <= ulp * tst) {
          // Ahues-Tisseur: compare with the products of the neighbouring entries
          const double ab = std::max(hkk1, std::abs(h(k - 1, k)));
          const double ba = std::min(hkk1, std::abs(h(k - 1, k)));
          const double dkk = std::abs(h(k - 1, k - 1) - h(k, k));
          const double aa = std::max(std::abs(h(k, k)), dkk);
          const double bb = std::min(std::abs(h(k, k)), dkk);
          const double s = aa + ab;
          if (ba * (ab / s) <= std::max(smlnum, ulp * (bb * (aa / s)))) break;
        }
      }
      l = k;
      if (l > 0) h(l, l - 1) = 0.0;
      if (l >= i - 1) {
        converged = true;
        break;
      }
      if (sweeps >= max_sweeps) break;
      ++sweeps;
      ++kdefl;
      // the shifts: eigenvalues of the trailing 2x2 block, or exceptional ones
      double h11, h12, h21, h22;
      if (kdefl % (2 * kexsh) == 0) {
        const double s = std::abs(h(i, i - 1)) + std::abs(h(i - 1, i - 2));
        h11 = dat1 * s + h(i, i);
        h12 = dat2 * s;
        h21 = s;
        h22 = h11;
      } else if (kdefl % kexsh == 0) {
        const double s = std::abs(h(l + 1, l)) + std::abs(h(l + 2, l + 1));
        h11 = dat1 * s + h(l, l);
        h12 = dat2 * s;
        h21 = s;
        h22 = h11;
      } else {
        h11 = h(i - 1, i - 1);
        h21 = h(i, i - 1);
        h12 = h(i - 1, i);
        h22 = h(i, i);
      }
      double rt1r = 0, rt1i = 0, rt2r = 0, rt2i = 0;
      {
        const double s = std::abs(h11) + std::abs(h12) + std::abs(h21) + std::abs(h22);
        if (s != 0.0) {
          h11 /= s;
          h21 /= s;
          h12 /= s;
          h22 /= s;
          const double tr = 0.5 * (h11 + h22);
          const double det = (h11 - tr) * (h22 - tr) - h12 * h21;
          const double rtdisc = std::sqrt(std::abs(det));
          if (det >= 0.0) {
            rt1r = tr * s;
            rt2r = rt1r;
            rt1i = rtdisc * s;
            rt2i = -rt1i;
          } else {
            // two real shifts: use the one closer to h22 twice
            rt1r = tr + rtdisc;
            rt2r = tr - rtdisc;
            if (std::abs(rt1r - h22) <= std::abs(rt2r - h22)) {
              rt1r *= s;
              rt2r = rt1r;
            } else {
              rt2r *= s;
              rt1r = rt2r;
            }
          }
        }
      }
      // start the bulge where two consecutive subdiagonals are small enough
      double v[3];
      Eigen::Index m = i - 2;
      for (;; --m) {
        double h21s = h(m + 1, m);
        double s = std::abs(h(m, m) - rt2r) + std::abs(rt2i) + std::abs(h21s);
        h21s = h(m + 1, m) / s;
        v[0] = h21s * h(m, m + 1) + (h(m, m) - rt1r) * ((h(m, m) - rt2r) / s) - rt1i * (rt2i / s);
        v[1] = h21s * (h(m, m) + h(m + 1, m + 1) - rt1r - rt2r);
        v[2] = h21s * h(m + 2, m + 1);
        s = std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]);
        v[0] /= s;
        v[1] /= s;
        v[2] /= s;
        if (m == l) break;
        const double h00 = std::abs(h(m, m - 1)) * (std::abs(v[1]) + std::abs(v[2]));
        const double h11m =
            std::abs(v[0]) * (std::abs(h(m - 1, m - 1)) + std::abs(h(m, m)) +
                              std::abs(h(m + 1, m + 1)));
        if (h00 <= ulp * h11m) break;
      }
      // the double-shift sweep: chase the bulge from row m to the bottom of the window
      for (Eigen::Index k2 = m; k2 <= i - 1; ++k2) {
        const Eigen::Index nr = std::min<Eigen::Index>(3, i - k2 + 1);
        if (k2 > m) {
          for (Eigen::Index r = 0; r < nr; ++r) v[r] = h(k2 + r, k2 - 1);
        }
        double alpha = v[0];
        const double t1 = householder(nr, alpha, v + 1, 1);
        v[0] = alpha;
        if (k2 > m) {
          h(k2, k2 - 1) = v[0];
          h(k2 + 1, k2 - 1) = 0.0;
          if (k2 < i - 1) h(k2 + 2, k2 - 1) = 0.0;
        } else if (m > l) {
          // the sweep starts inside the window: h(m, m-1) changes sign only in exact
          // arithmetic; multiplying by (1 - t1) keeps it right when v[1], v[2] underflow
          h(k2, k2 - 1) *= (1.0 - t1);
        }
        const double v2 = v[1], t2 = t1 * v2;
        if (nr == 3) {
          const double v3 = v[2], t3 = t1 * v3;
          for (Eigen::Index j = k2; j < n; ++j) {
            const double sum = h(k2, j) + v2 * h(k2 + 1, j) + v3 * h(k2 + 2, j);
            h(k2, j) -= sum * t1;
            h(k2 + 1, j) -= sum * t2;
            h(k2 + 2, j) -= sum * t3;
          }
          const Eigen::Index jend = std::min(k2 + 3, i);
          double* c0 = &h(0, k2);
          double* c1 = &h(0, k2 + 1);
          double* c2 = &h(0, k2 + 2);
          for (Eigen::Index j = 0; j <= jend; ++j) {
            const double sum = c0[j] + v2 * c1[j] + v3 * c2[j];
            c0[j] -= sum * t1;
            c1[j] -= sum * t2;
            c2[j] -= sum * t3;
          }
          double* z0 = &z(0, k2);
          double* z1 = &z(0, k2 + 1);
          double* z2 = &z(0, k2 + 2);
          for (Eigen::Index j = 0; j < n; ++j) {
            const double sum = z0[j] + v2 * z1[j] + v3 * z2[j];
            z0[j] -= sum * t1;
            z1[j] -= sum * t2;
            z2[j] -= sum * t3;
          }
        } else if (nr == 2) {
          for (Eigen::Index j = k2; j < n; ++j) {
            const double sum = h(k2, j) + v2 * h(k2 + 1, j);
            h(k2, j) -= sum * t1;
            h(k2 + 1, j) -= sum * t2;
          }
          double* c0 = &h(0, k2);
          double* c1 = &h(0, k2 + 1);
          for (Eigen::Index j = 0; j <= i; ++j) {
            const double sum = c0[j] + v2 * c1[j];
            c0[j] -= sum * t1;
            c1[j] -= sum * t2;
          }
          double* z0 = &z(0, k2);
          double* z1 = &z(0, k2 + 1);
          for (Eigen::Index j = 0; j < n; ++j) {
            const double sum = z0[j] + v2 * z1[j];
            z0[j] -= sum * t1;
            z1[j] -= sum * t2;
          }
        }
      }
    }
    if (!converged) return i + 1;
    if (l == i - 1) {
      // a 2x2 block: standardize it and apply the rotation to the rest of H and to Z
      double cs, sn;
      standardize_2x2(h(i - 1, i - 1), h(i - 1, i), h(i, i - 1), h(i, i), cs, sn);
      if (i + 1 < n) rotate(n - i - 1, &h(i - 1, i + 1), h.ld, &h(i, i + 1), h.ld, cs, sn);
      if (i - 1 > 0) rotate(i - 1, &h(0, i - 1), 1, &h(0, i), 1, cs, sn);
      rotate(n, &z(0, i - 1), 1, &z(0, i), 1, cs, sn);
    }
    kdefl = 0;
    i = l - 1;
  }
  return 0;
}

}  // namespace detail

ASE_INLINE Status real_schur(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> U,
                             std::string& message, const RealSchurOptions& options) {
  static constexpr const char* where = "ase::linalg::real_schur";
  ASE_THROW_UNLESS(A.rows() == A.cols(), where << ": argument 'A' must be square; found "
                                               << A.rows() << " x " << A.cols());
  ASE_THROW_UNLESS(U.rows() == A.rows() && U.cols() == A.rows(),
                   where << ": argument 'U' must be " << A.rows() << " x " << A.rows()
                         << " (the order of A); found " << U.rows() << " x " << U.cols());
  ASE_THROW_UNLESS(A.allFinite(), where << ": argument 'A' must be finite; found NaN/Inf");
  ASE_THROW_UNLESS(options.max_iterations_per_eigenvalue >= 0,
                   where << ": option 'max_iterations_per_eigenvalue' must be >= 0; found "
                         << options.max_iterations_per_eigenvalue);
  message.clear();
  const Eigen::Index n = A.rows();
  if (n == 0) return Status::ok;
  constexpr Eigen::Index stack_order = 128;
  double stack[2 * stack_order];
  std::vector<double> heap;
  double* scratch = stack;
  if (n > stack_order) {
    heap.resize(static_cast<std::size_t>(2 * n));
    scratch = heap.data();
  }
  // Entries far from 1 are scaled by a power of two (exact) into [2^-460, 2^460], as dgees
  // scales into [sqrt(safmin)/eps, its inverse]: below that, every subdiagonal entry would
  // pass the absolute deflation threshold (about 1e-291 at n = 12) unreduced, and above it
  // the shifts' products overflow.
  const double amax = A.cwiseAbs().maxCoeff();
  int exponent = 0;
  if (amax != 0.0 && (amax < 0x1p-460 || amax > 0x1p+460)) {
    exponent = -std::ilogb(amax);
    A *= std::ldexp(1.0, exponent);
  }
  const detail::ColMajor h{A.data(), A.outerStride()}, z{U.data(), U.outerStride()};
  detail::hessenberg_reduce(n, h, z, scratch, scratch + n);
  const long max_sweeps = long(options.max_iterations_per_eigenvalue) * std::max<long>(10, long(n));
  const Eigen::Index left = detail::francis_qr(n, h, z, max_sweeps);
  if (exponent != 0) A *= std::ldexp(1.0, -exponent);
  if (left != 0) {
    std::ostringstream os;
    os << where << ": the QR iteration did not converge within " << max_sweeps
       << " sweeps (max_iterations_per_eigenvalue = " << options.max_iterations_per_eigenvalue
       << " times max(10, n), n = " << n << "); eigenvalues 1.." << left
       << " are not converged";
    message = os.str();
    return Status::not_converged;
  }
  return Status::ok;
}

}  // namespace ase::linalg
