#pragma once
/// \file problem-inl.hpp
/// \brief Definitions of <ase/analysis/problem.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/analysis/problem.hpp"

namespace ase::analysis {

ASE_INLINE modal::GeneralizedMatrices<double> perturbed(const Problem& p, const Eigen::VectorXd& dv) {
  modal::GeneralizedMatrices<double> g = p.structure;
  for (size_t i = 0; i < p.design_variables.size(); ++i) {
    const DesignVariable& d = p.design_variables[i];
    const double h = dv(Eigen::Index(i));
    if (d.dK.size()) g.Khh += h * d.dK;
    if (d.dM.size()) g.Mhh += h * d.dM;
    if (d.dB.size()) g.Bhh += h * d.dB;
  }
  return g;
}

ASE_INLINE rfa::FitResult<double> fit_problem(const Problem& p, std::function<void(int, double)> on_iteration) {
  rfa::FitOptions o;
  o.roots = p.fit.roots;
  o.lag_count = p.fit.lag_count;
  rfa::AnyMethod method = p.fit.method;  // one Fitter: the method is a run-time policy value
  if (rfa::MinimumState<>* ms = method.minimum_state()) ms->options.on_iteration = std::move(on_iteration);
  if (p.fit.steady_match) {  // (3.17) on every term: the run-time constraint policy's default set
    rfa::TermConstraint steady;
    steady.steady = true;
    o.constraints.default_set = steady;
  }
  const rfa::Fitter<double, rfa::AnyMethod, rfa::UniformWeighting, rfa::AnyConstraints> fitter(o, std::move(method));
  const AeroTable& t = p.table;
  if (p.fit.optimize_roots && fitter.method().minimum_state()) {
    // lag roots that minimize the fit error, from the roots or the default roots of lag_count
    const VectorXd r0 =
        p.fit.roots.size() > 0 ? p.fit.roots
                               : rfa::default_roots(p.fit.lag_count, t.k.maxCoeff() > 0 ? t.k.maxCoeff() : 1.0);
    return rfa::optimize_roots(fitter, t, r0).fit;
  }
  return fitter.fit(t);
}

ASE_INLINE void set_max_iterations(Problem& p, int n) {
  if (rfa::MinimumState<>* ms = p.fit.method.minimum_state()) ms->options.max_iterations = n;
  p.validation.max_iterations = n;
}

}  // namespace ase::analysis

namespace ase::analysis::detail {

ASE_INLINE Eigen::VectorXcd natural_frequency_squares(const modal::GeneralizedMatrices<double>& g) {
  if (g.Mhh.rows() == 0) return VectorXcd();
  return MatrixXd(g.Mhh.partialPivLu().solve(g.Khh)).eigenvalues();
}

ASE_INLINE double highest_natural_frequency(const modal::GeneralizedMatrices<double>& g) {
  const VectorXcd ev = natural_frequency_squares(g);
  double m = 0.0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) m = std::max(m, ev(i).real());
  return std::sqrt(m);
}

ASE_INLINE Eigen::Index rigid_body_mode_count(const modal::GeneralizedMatrices<double>& g) {
  const VectorXcd ev = natural_frequency_squares(g);
  double top = 0.0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) top = std::max(top, std::abs(ev(i)));
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) n += std::abs(ev(i)) <= 1e-8 * top;
  return n;
}


}  // namespace ase::analysis::detail
