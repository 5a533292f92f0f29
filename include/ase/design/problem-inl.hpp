#pragma once
/// \file problem-inl.hpp
/// \brief Definitions of <ase/design/problem.hpp> (core/config.hpp, `ASE_INLINE`).

#include <cmath>
#include <string>
#include <vector>

#include "ase/design/problem.hpp"
#include "ase/modal/hset.hpp"

namespace ase::design {

ASE_INLINE std::vector<Variable> structural_variables(const modal::DesignModel<double>& model,
                                                      const Eigen::MatrixXd& psi,
                                                      const std::vector<std::string>& names) {
  const char* where = "ase::design::structural_variables";
  ASE_THROW_UNLESS(names.empty() || Eigen::Index(names.size()) == model.ndv(),
                   where << ": argument 'names' must hold " << model.ndv() << " names or none; found " << names.size());
  const modal::HsetSensitivity<double, Eigen::Dynamic, Eigen::Dynamic> s = modal::hset_sensitivities(model, psi);
  std::vector<Variable> out;
  for (Eigen::Index i = 0; i < model.ndv(); ++i) {
    Variable v;
    v.name = names.empty() ? "v" + std::to_string(i) : names[size_t(i)];
    v.kind = VariableKind::structural;
    v.baseline = model.vb(i);
    v.initial = model.vb(i);
    v.dK = s.dKhh[size_t(i)];
    v.dM = s.dMhh[size_t(i)];
    if (model.nc() > 0) v.dMhc = s.dMhc[size_t(i)];
    if (model.nl() > 0) v.dMLh = s.dMLh[size_t(i)];
    out.push_back(std::move(v));
  }
  return out;
}

ASE_INLINE Eigen::VectorXd initial_design(const DesignProblem& p) {
  Eigen::VectorXd v(Eigen::Index(p.variables.size()));
  for (size_t i = 0; i < p.variables.size(); ++i) v(Eigen::Index(i)) = p.variables[i].initial;
  return v;
}

ASE_INLINE void check(const DesignProblem& p) {
  const char* where = "ase::design::check";
  const Eigen::Index nh = p.analysis.structure.Mhh.rows(), nc = p.analysis.structure.Mhc.cols(),
                     nl = p.analysis.structure.MLh.rows();
  ASE_THROW_UNLESS(!p.variables.empty(), where << ": argument 'problem.variables' must hold at least one design "
                                                  "variable; found none");
  for (size_t i = 0; i < p.variables.size(); ++i) {
    const Variable& v = p.variables[i];
    const std::string arg = "problem.variables[" + std::to_string(i) + "] ('" + v.name + "')";
    ASE_THROW_UNLESS(std::isfinite(v.initial), where << ": argument '" << arg << ".initial' must be finite; found "
                                                     << v.initial);
    ASE_THROW_UNLESS(!(v.lower > v.upper), where << ": argument '" << arg << "' must have lower <= upper; found "
                                                 << v.lower << " > " << v.upper);
    ASE_THROW_UNLESS(v.initial >= v.lower && v.initial <= v.upper,
                     where << ": argument '" << arg << ".initial' must lie within its bounds [" << v.lower << ", "
                           << v.upper << "]; found " << v.initial);
    if (v.kind == VariableKind::structural) {
      for (const Eigen::MatrixXd* m : {&v.dK, &v.dM, &v.dB})
        ASE_THROW_UNLESS(m->size() == 0 || (m->rows() == nh && m->cols() == nh),
                         where << ": argument '" << arg << "' must have n_h x n_h (" << nh << " x " << nh
                               << ") dK, dM, dB (or empty); found " << m->rows() << " x " << m->cols());
      ASE_THROW_UNLESS(v.dMhc.size() == 0 || (v.dMhc.rows() == nh && v.dMhc.cols() == nc),
                       where << ": argument '" << arg << ".dMhc' must be n_h x n_c (" << nh << " x " << nc
                             << ", as structure.Mhc) or empty; found " << v.dMhc.rows() << " x " << v.dMhc.cols());
      ASE_THROW_UNLESS(v.dMLh.size() == 0 || (v.dMLh.rows() == nl && v.dMLh.cols() == nh),
                       where << ": argument '" << arg << ".dMLh' must be n_L x n_h (" << nl << " x " << nh
                             << ", as structure.MLh) or empty; found " << v.dMLh.rows() << " x " << v.dMLh.cols());
    } else if (v.kind == VariableKind::control) {
      const std::vector<statespace::ControlElement>& els = p.analysis.control;
      size_t k = 0;
      while (k < els.size() && els[k].name != v.element) ++k;
      std::string names;
      for (const statespace::ControlElement& el : els) names += (names.empty() ? "'" : ", '") + el.name + "'";
      ASE_THROW_UNLESS(k < els.size(), where << ": argument '" << arg << ".element' must name a control element ("
                                             << (names.empty() ? std::string("the problem has none") : names)
                                             << "); found '" << v.element << "'");
      const statespace::ControlElement& el = els[k];
      const Eigen::MatrixXd& X = v.matrix == ElementMatrix::A   ? el.A
                                 : v.matrix == ElementMatrix::B ? el.B
                                 : v.matrix == ElementMatrix::C ? el.C
                                                                : el.D;
      ASE_THROW_UNLESS(v.row >= 0 && v.row < X.rows() && v.col >= 0 && v.col < X.cols(),
                       where << ": argument '" << arg << "' must name an entry of the " << X.rows() << " x " << X.cols()
                             << " matrix " << to_string(v.matrix) << " of control element '" << v.element
                             << "'; found (" << v.row << ", " << v.col << ")");
    } else {
      const Eigen::MatrixXd& G = p.analysis.gains;
      ASE_THROW_UNLESS(G.size() > 0, where << ": argument '" << arg
                                           << "' is a gain variable; the problem must have gains (problem.analysis.gains); "
                                              "found none");
      ASE_THROW_UNLESS(v.row >= 0 && v.row < G.rows() && v.col >= 0 && v.col < G.cols(),
                       where << ": argument '" << arg << "' must name an entry of the " << G.rows() << " x " << G.cols()
                             << " gain matrix; found (" << v.row << ", " << v.col << ")");
    }
  }
  const bool has_gains = p.analysis.gains.size() > 0;
  for (size_t k = 0; k < p.constraints.size(); ++k) {
    const Constraint& c = p.constraints[k];
    const std::string arg = "problem.constraints[" + std::to_string(k) + "] (" + to_string(c.kind) + ")";
    switch (c.kind) {
      case ConstraintKind::flutter_damping:
        ASE_THROW_UNLESS(!c.velocities.empty(), where << ": argument '" << arg << ".velocities' must hold at least one "
                                                                                   "velocity; found none");
        for (double V : c.velocities)
          ASE_THROW_UNLESS(std::isfinite(V) && V > 0, where << ": argument '" << arg
                                                            << ".velocities' must be positive; found " << V);
        ASE_THROW_UNLESS(c.gfact > 0, where << ": argument '" << arg << ".gfact' must be positive; found " << c.gfact);
        ASE_THROW_UNLESS(c.roots >= 0, where << ": argument '" << arg << ".roots' must be >= 0 (0: KS aggregate); found "
                                             << c.roots);
        ASE_THROW_UNLESS(c.ks_rho > 0, where << ": argument '" << arg << ".ks_rho' must be positive; found " << c.ks_rho);
        ASE_THROW_UNLESS(!c.closed || has_gains, where << ": argument '" << arg
                                                       << ".closed' needs gains (problem.analysis.gains); found none");
        break;
      case ConstraintKind::flutter_velocity:
        ASE_THROW_UNLESS(c.required_velocity > 0, where << ": argument '" << arg
                                                        << ".required_velocity' must be positive; found "
                                                        << c.required_velocity);
        ASE_THROW_UNLESS(!c.closed || has_gains, where << ": argument '" << arg
                                                       << ".closed' needs gains (problem.analysis.gains); found none");
        ASE_THROW_UNLESS(p.analysis.velocities.size() >= 2,
                         where << ": argument '" << arg
                               << "' needs a sweep: problem.analysis.velocities must hold at least 2 velocities; found "
                               << p.analysis.velocities.size());
        break;
      case ConstraintKind::gain_margin:
      case ConstraintKind::phase_margin:
      case ConstraintKind::sigma_min:
        ASE_THROW_UNLESS(has_gains, where << ": argument '" << arg << "' needs gains (problem.analysis.gains); found none");
        ASE_THROW_UNLESS(c.velocity > 0, where << ": argument '" << arg << ".velocity' must be positive; found "
                                               << c.velocity);
        ASE_THROW_UNLESS(c.required > 0, where << ": argument '" << arg << ".required' must be positive; found "
                                               << c.required);
        if (c.kind != ConstraintKind::sigma_min)
          ASE_THROW_UNLESS(c.input >= 0 && c.input < p.analysis.gains.rows() && c.output >= 0 &&
                               c.output < p.analysis.gains.cols(),
                           where << ": argument '" << arg << "' must open the loop at an entry of the "
                                 << p.analysis.gains.rows() << " x " << p.analysis.gains.cols() << " gain matrix; found ("
                                 << c.input << ", " << c.output << ")");
        break;
      case ConstraintKind::gust_rms:
        ASE_THROW_UNLESS(p.analysis.gust.has_value(), where << ": argument '" << arg
                                                            << "' needs the gust request (problem.analysis.gust); found none");
        ASE_THROW_UNLESS(c.allowable > 0, where << ": argument '" << arg << ".allowable' must be positive; found "
                                                << c.allowable);
        break;
      case ConstraintKind::frequency:
        ASE_THROW_UNLESS(c.mode >= 0 && c.mode < nh, where << ": argument '" << arg << ".mode' must be in [0, " << nh
                                                           << "); found " << c.mode);
        ASE_THROW_UNLESS(c.lower > 0 || c.upper > 0, where << ": argument '" << arg
                                                           << "' must have a lower or an upper bound (> 0); found none");
        ASE_THROW_UNLESS(!(c.lower > 0 && c.upper > 0 && c.lower >= c.upper),
                         where << ": argument '" << arg << "' must have lower < upper; found " << c.lower << ", " << c.upper);
        break;
    }
  }
}

}  // namespace ase::design
