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
