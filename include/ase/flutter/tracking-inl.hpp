#pragma once
/// \file tracking-inl.hpp
/// \brief Definitions of <ase/flutter/tracking.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/flutter/tracking.hpp"

namespace ase::flutter {

ASE_INLINE double mac(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b, Eigen::Index rows) {
  const Eigen::Index r = rows > 0 ? std::min<Eigen::Index>(rows, a.size()) : a.size();
  const double na = a.head(r).squaredNorm(), nb = b.head(r).squaredNorm();
  if (na == 0 || nb == 0) return 0.0;
  return std::norm(a.head(r).dot(b.head(r))) / (na * nb);
}

ASE_INLINE Eigen::MatrixXd branch_cost(const Eigen::VectorXcd& predicted, const Eigen::MatrixXcd& prev_vectors,
                            const Eigen::VectorXcd& values, const Eigen::MatrixXcd& vectors,
                            const TrackingOptions& opt) {
  const Eigen::Index n = values.size();
  const double rmax = std::max(values.cwiseAbs().maxCoeff(), predicted.cwiseAbs().maxCoeff());
  const double s0 = std::max(opt.scale_floor * rmax, 1e-300);
  const bool use_vec = opt.vector_weight > 0 && prev_vectors.cols() == n && vectors.cols() == n;
  Eigen::MatrixXd c(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      double d = std::abs(predicted(i) - values(j)) /
                 (std::abs(predicted(i)) + std::abs(values(j)) + s0);
      if (use_vec)
        d += opt.vector_weight *
             (1.0 - mac(prev_vectors.col(i), vectors.col(j), opt.correlation_rows));
      c(i, j) = d;
    }
  return c;
}

ASE_INLINE Eigen::MatrixXd mac_matrix(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b, Eigen::Index rows) {
  const char* where = "ase::flutter::mac_matrix";
  ASE_THROW_UNLESS(a.rows() == b.rows(), where << ": arguments 'a' and 'b' must have the same rows; found "
                                               << a.rows() << " and " << b.rows());
  const Eigen::Index r = rows > 0 ? std::min<Eigen::Index>(rows, a.rows()) : a.rows();
  Eigen::MatrixXd m(a.cols(), b.cols());
  Eigen::MatrixXd pa, pb;
  std::vector<Eigen::Index> ra, ia, rb, ib;
  std::vector<double> sa, sb;
  if (detail::real_basis(a, r, pa, ra, ia, sa) && detail::real_basis(b, r, pb, rb, ib, sb)) {
    // v = x + i s y, w = u + i t z: v^H w = x.u + s t y.z + i (t x.z - s y.u)
    const Eigen::MatrixXd g = pa.transpose() * pb;
    const Eigen::RowVectorXd qa = pa.colwise().squaredNorm(), qb = pb.colwise().squaredNorm();
    for (Eigen::Index j = 0; j < b.cols(); ++j) {
      const Eigen::Index u = rb[size_t(j)], z = ib[size_t(j)];
      const double t = sb[size_t(j)], nb = qb(u) + (z >= 0 ? qb(z) : 0.0);
      for (Eigen::Index i = 0; i < a.cols(); ++i) {
        const Eigen::Index x = ra[size_t(i)], y = ia[size_t(i)];
        const double s = sa[size_t(i)], na = qa(x) + (y >= 0 ? qa(y) : 0.0);
        double re = g(x, u), im = 0.0;
        if (y >= 0 && z >= 0) re += s * t * g(y, z);
        if (z >= 0) im += t * g(x, z);
        if (y >= 0) im -= s * g(y, u);
        m(i, j) = na == 0 || nb == 0 ? 0.0 : (re * re + im * im) / (na * nb);
      }
    }
    return m;
  }
  const Eigen::MatrixXcd g = a.topRows(r).adjoint() * b.topRows(r);
  const Eigen::RowVectorXd na = a.topRows(r).colwise().squaredNorm(), nb = b.topRows(r).colwise().squaredNorm();
  for (Eigen::Index j = 0; j < b.cols(); ++j)
    for (Eigen::Index i = 0; i < a.cols(); ++i)
      m(i, j) = na(i) == 0 || nb(j) == 0 ? 0.0 : std::norm(g(i, j)) / (na(i) * nb(j));
  return m;
}

ASE_INLINE Eigen::MatrixXd branch_cost_mac(const Eigen::VectorXcd& predicted, const Eigen::MatrixXd& correlation,
                                const Eigen::VectorXcd& values, const TrackingOptions& opt) {
  const Eigen::Index n = values.size();
  const double rmax = std::max(values.cwiseAbs().maxCoeff(), predicted.cwiseAbs().maxCoeff());
  const double s0 = std::max(opt.scale_floor * rmax, 1e-300);
  const bool use_vec = opt.vector_weight > 0 && correlation.rows() == n && correlation.cols() == n;
  // moduli as sqrt(x² + y²), not std::abs's (and libstdc++'s std::norm's) hypot: n² of
  // them on the serial path of flutter_sweep()
  const auto modulus = [](std::complex<double> z) {
    return std::sqrt(z.real() * z.real() + z.imag() * z.imag());
  };
  Eigen::VectorXd ap(n), av(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    ap(i) = modulus(predicted(i));
    av(i) = modulus(values(i));
  }
  Eigen::MatrixXd c(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      double d = modulus(predicted(i) - values(j)) / (ap(i) + av(j) + s0);
      if (use_vec) d += opt.vector_weight * (1.0 - correlation(i, j));
      c(i, j) = d;
    }
  return c;
}

}  // namespace ase::flutter

namespace ase::flutter {

ASE_INLINE std::vector<Eigen::Index> assignment(const Eigen::MatrixXd& cost) {
  const char* where = "ase::flutter::assignment";
  validate::square(where, "cost", cost);
  validate::finite(where, "cost", cost);
  const Eigen::Index n = cost.rows();
  const double inf = std::numeric_limits<double>::infinity();
  // 1-based potentials u (rows), v (cols); p[j] = row matched to column j
  std::vector<double> u(size_t(n + 1), 0.0), v(size_t(n + 1), 0.0);
  std::vector<Eigen::Index> p(size_t(n + 1), 0), way(size_t(n + 1), 0);
  for (Eigen::Index i = 1; i <= n; ++i) {
    p[0] = i;
    Eigen::Index j0 = 0;
    std::vector<double> minv(size_t(n + 1), inf);
    std::vector<char> used(size_t(n + 1), 0);
    do {
      used[size_t(j0)] = 1;
      const Eigen::Index i0 = p[size_t(j0)];
      double delta = inf;
      Eigen::Index j1 = 0;
      for (Eigen::Index j = 1; j <= n; ++j) {
        if (used[size_t(j)]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[size_t(i0)] - v[size_t(j)];
        if (cur < minv[size_t(j)]) {
          minv[size_t(j)] = cur;
          way[size_t(j)] = j0;
        }
        if (minv[size_t(j)] < delta) {
          delta = minv[size_t(j)];
          j1 = j;
        }
      }
      for (Eigen::Index j = 0; j <= n; ++j) {
        if (used[size_t(j)]) {
          u[size_t(p[size_t(j)])] += delta;
          v[size_t(j)] -= delta;
        } else {
          minv[size_t(j)] -= delta;
        }
      }
      j0 = j1;
    } while (p[size_t(j0)] != 0);
    do {
      const Eigen::Index j1 = way[size_t(j0)];
      p[size_t(j0)] = p[size_t(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<Eigen::Index> col(size_t(n), 0);
  for (Eigen::Index j = 1; j <= n; ++j) col[size_t(p[size_t(j)] - 1)] = j - 1;
  return col;
}
}  // namespace ase::flutter
namespace ase::flutter::detail {

ASE_INLINE bool real_basis(const Eigen::MatrixXcd& v, Eigen::Index rows, Eigen::MatrixXd& p,
                           std::vector<Eigen::Index>& re, std::vector<Eigen::Index>& im,
                           std::vector<double>& sgn) {
  const Eigen::Index n = v.cols();
  p.resize(rows, n);
  re.assign(size_t(n), 0);
  im.assign(size_t(n), -1);
  sgn.assign(size_t(n), 1.0);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (v.col(j).imag().isZero(0.0)) {
      p.col(j) = v.col(j).head(rows).real();
      re[size_t(j)] = j;
      continue;
    }
    if (j + 1 >= n || !(v.col(j + 1) == v.col(j).conjugate())) return false;
    p.col(j) = v.col(j).head(rows).real();
    p.col(j + 1) = v.col(j).head(rows).imag();
    re[size_t(j)] = re[size_t(j + 1)] = j;
    im[size_t(j)] = im[size_t(j + 1)] = j + 1;
    sgn[size_t(j + 1)] = -1.0;
    ++j;
  }
  return true;
}

}  // namespace ase::flutter::detail
