#pragma once
/// \file spectrum-inl.hpp
/// \brief Definitions of <ase/gust/spectrum.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/gust/spectrum.hpp"

namespace ase::gust {

ASE_INLINE statespace::StateSpace<double, Eigen::Dynamic, 1, 2> gust_filter(FilterKind kind, const GustParams& g) {
  g.validate("ase::gust::gust_filter");
  statespace::StateSpace<double, Eigen::Dynamic, 1, 2> f;
  const double t = g.tau(), a = g.lowpass, r3 = std::sqrt(3.0);
  if (kind == FilterKind::dryden) {
    f.A.resize(3, 3);
    f.A << 0, 1, 0, -1 / (t * t), -2 / t, a, 0, 0, -a;
    f.B.resize(3, 1);
    f.B << 0, 0, g.sigma;
    f.C.resize(2, 3);
    f.C << std::pow(t, -1.5), r3 * std::pow(t, -0.5), 0,  //
        -r3 * std::pow(t, -2.5), (1 - 2 * r3) * std::pow(t, -1.5), r3 * a * std::pow(t, -0.5);
  } else {
    const detail::RationalFactors fac = detail::von_karman_factors(kind);
    Eigen::MatrixXd A(1, 1);
    Eigen::VectorXd B(1);
    Eigen::RowVectorXd C(1);
    A(0, 0) = -a;
    B(0) = a * g.sigma * std::sqrt(t);
    C(0) = 1.0;
    double D = 0.0;
    // (1 + zτs)/(1 + pτs) = z/p + (1 - z/p)/(1 + pτs): state x' = -x/(pτ) + u/(pτ)
    for (std::size_t i = 0; i < fac.poles.size(); ++i) {
      const double p = fac.poles[i] * t;
      if (i < fac.zeros.size()) {
        const double z = fac.zeros[i] * t;
        detail::series(A, B, C, D, -1 / p, 1 / p, 1 - z / p, z / p);
      } else {
        detail::series(A, B, C, D, -1 / p, 1 / p, 1.0, 0.0);
      }
    }
    ASE_ASSERT(D == 0.0);
    f.A = A;
    f.B = B;
    f.C.resize(2, A.rows());
    f.C.row(0) = C;
    f.C.row(1) = C * A;
  }
  f.D = Eigen::Matrix<double, 2, 1>::Zero();
  f.input_names = {"w"};
  f.output_names = {"w_G", "w_G_dot"};
  for (Eigen::Index i = 0; i < f.A.rows(); ++i) f.state_names.push_back("x_g" + std::to_string(i));
  return f;
}

}  // namespace ase::gust

namespace ase::gust {

ASE_INLINE double normalization_factor(Normalization n) {
  return n == Normalization::two_sided ? 1.0 : 1.0 / 3.14159265358979323846;
}

ASE_INLINE double dryden_psd(const GustParams& g, double omega) {
  g.validate("ase::gust::dryden_psd");
  const double t = g.tau(), x = omega * t;
  return normalization_factor(g.normalization) * g.sigma * g.sigma * t * (1 + 3 * x * x) /
         ((1 + x * x) * (1 + x * x));
}

ASE_INLINE double von_karman_psd(const GustParams& g, double omega) {
  g.validate("ase::gust::von_karman_psd");
  const double t = g.tau(), x = 1.339 * omega * t;
  return normalization_factor(g.normalization) * g.sigma * g.sigma * t *
         (1 + 8.0 / 3.0 * x * x) / std::pow(1 + x * x, 11.0 / 6.0);
}

ASE_INLINE double psd(SpectrumKind kind, const GustParams& g, double omega) {
  return kind == SpectrumKind::dryden ? dryden_psd(g, omega) : von_karman_psd(g, omega);
}
}  // namespace ase::gust
namespace ase::gust::detail {

ASE_INLINE RationalFactors von_karman_factors(FilterKind k) {
  if (k == FilterKind::von_karman_3) return {{2.618, 0.1298}, {2.083, 0.823, 0.0898}};
  return {{2.187, 0.1833, 0.021}, {1.339, 1.118, 0.1277, 0.0146}};
}

ASE_INLINE void series(Eigen::MatrixXd& A, Eigen::VectorXd& B, Eigen::RowVectorXd& C, double& D,
                       double a2, double b2, double c2, double d2) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd An = Eigen::MatrixXd::Zero(n + 1, n + 1);
  An.topLeftCorner(n, n) = A;
  An.block(n, 0, 1, n) = b2 * C;
  An(n, n) = a2;
  Eigen::VectorXd Bn(n + 1);
  Bn.head(n) = B;
  Bn(n) = b2 * D;
  Eigen::RowVectorXd Cn(n + 1);
  Cn.head(n) = d2 * C;
  Cn(n) = c2;
  A = An;
  B = Bn;
  C = Cn;
  D = d2 * D;
}
}  // namespace ase::gust::detail
namespace ase::gust {

ASE_INLINE std::complex<double> filter_response(FilterKind kind, const GustParams& g, double omega) {
  g.validate("ase::gust::filter_response");
  const std::complex<double> s(0.0, omega);
  const double t = g.tau(), a = g.lowpass;
  const std::complex<double> lp = a / (s + a);
  if (kind == FilterKind::dryden)
    return lp * g.sigma * (std::sqrt(3.0) * std::pow(t, -0.5) * s + std::pow(t, -1.5)) /
           ((s + 1 / t) * (s + 1 / t));
  const detail::RationalFactors fac = detail::von_karman_factors(kind);
  std::complex<double> h = lp * g.sigma * std::sqrt(t);
  for (double z : fac.zeros) h *= 1.0 + z * t * s;
  for (double p : fac.poles) h /= 1.0 + p * t * s;
  return h;
}

ASE_INLINE double filter_psd(FilterKind kind, const GustParams& g, double omega) {
  return normalization_factor(g.normalization) * std::norm(filter_response(kind, g, omega));
}

}  // namespace ase::gust
