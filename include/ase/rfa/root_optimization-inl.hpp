#pragma once
/// \file root_optimization-inl.hpp
/// \brief Definitions of <ase/rfa/root_optimization.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/rfa/root_optimization.hpp"

namespace ase::rfa::detail {

/// error_h2_and_gradient on dual numbers with N = n_lags derivatives: with N fixed an
/// operation allocates nothing (a Dynamic derivative vector is a heap allocation per
/// temporary, most of the function's time at 40 modes).
template <int N>
double error_h2_and_gradient_n(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W, const ConstraintGrid& g,
                               const Approximation<double>& a, const Eigen::VectorXd& r,
                               const std::vector<Eigen::Index>& root_of, Eigen::VectorXd& grad) {
  using D = ase::dual<double, N>;
  const Eigen::Index n_lags = r.size(), na = a.R.size(), nh = t.nh, nc = t.cols();
  Eigen::Matrix<D, Eigen::Dynamic, 1> R(na);
  for (Eigen::Index s = 0; s < na; ++s) R(s) = D::variable(r(root_of[std::size_t(s)]), root_of[std::size_t(s)], n_lags);
  auto Kd = [&](double k, Eigen::Index s) { return D(1.0) / (D(k * k) + R(s) * R(s)); };
  D f(0.0);
  for (Eigen::Index j = 0; j < nc; ++j)
    for (Eigen::Index i = 0; i < nh; ++i) {
      const ResolvedConstraint& c = g(i, j);
      D A0(a.A0(i, j)), A1(a.A1(i, j)), A2(a.A2(i, j));
      if (c.imag == ImagRule::match) {  // (3.18) with r-dependent K(k_g)
        A1 = D(t.Q[std::size_t(c.lg)](i, j).imag() / c.kg);
        for (Eigen::Index s = 0; s < na; ++s) A1 += a.D(i, s) * Kd(c.kg, s) * R(s) * a.E(s, j);
      }
      if (c.real == RealRule::match) {  // (3.20)
        A2 = (A0 - t.Q[std::size_t(c.lf)](i, j).real()) / (c.kf * c.kf);
        for (Eigen::Index s = 0; s < na; ++s) A2 += a.D(i, s) * Kd(c.kf, s) * a.E(s, j);
      }
      for (Eigen::Index l = 0; l < t.size(); ++l) {
        const double k = t.k(l), w = W[std::size_t(l)](i, j);
        if (w == 0.0) continue;
        D re = A0 - k * k * A2, im = k * A1;  // (3.5), (3.6)
        for (Eigen::Index s = 0; s < na; ++s) {
          const D de = a.D(i, s) * a.E(s, j) * Kd(k, s);
          re += k * k * de;
          im -= k * de * R(s);
        }
        re -= t.Q[std::size_t(l)](i, j).real();
        im -= t.Q[std::size_t(l)](i, j).imag();
        f += w * w * (re * re + im * im);
      }
    }
  grad = f.derivatives().size() ? Eigen::VectorXd(f.derivatives()) : Eigen::VectorXd::Zero(n_lags);
  return f.value();
}

ASE_INLINE double error_h2_and_gradient(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                                        const ConstraintGrid& g, const Approximation<double>& a,
                                        const Eigen::VectorXd& r, const std::vector<Eigen::Index>& root_of,
                                        Eigen::VectorXd& grad) {
  // the lag counts of the validated adaptation (ValidatedFlutterOptions::max_lags = 8) on
  // fixed-size derivatives, any other count on Dynamic ones: the same arithmetic
  switch (r.size()) {
    case 1: return error_h2_and_gradient_n<1>(t, W, g, a, r, root_of, grad);
    case 2: return error_h2_and_gradient_n<2>(t, W, g, a, r, root_of, grad);
    case 3: return error_h2_and_gradient_n<3>(t, W, g, a, r, root_of, grad);
    case 4: return error_h2_and_gradient_n<4>(t, W, g, a, r, root_of, grad);
    case 5: return error_h2_and_gradient_n<5>(t, W, g, a, r, root_of, grad);
    case 6: return error_h2_and_gradient_n<6>(t, W, g, a, r, root_of, grad);
    case 7: return error_h2_and_gradient_n<7>(t, W, g, a, r, root_of, grad);
    case 8: return error_h2_and_gradient_n<8>(t, W, g, a, r, root_of, grad);
    default: return error_h2_and_gradient_n<Eigen::Dynamic>(t, W, g, a, r, root_of, grad);
  }
}

}  // namespace ase::rfa::detail
