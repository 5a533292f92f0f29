#pragma once
/// \file constraints-inl.hpp
/// \brief Definitions of <ase/rfa/constraints.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/rfa/constraints.hpp"

namespace ase::rfa {
namespace detail {

ASE_INLINE Eigen::Index find_k(const AeroTable& t, double k) {
  for (Eigen::Index l = 0; l < t.size(); ++l)
    if (std::abs(t.k(l) - k) <= 1e-9 * std::max(1.0, std::abs(k))) return l;
  return -1;
}

ASE_INLINE std::string term_name(Eigen::Index i, Eigen::Index j) {
  std::ostringstream os;
  os << "(" << i << ", " << j << ")";
  return os.str();
}

}  // namespace detail

ASE_INLINE ConstraintGrid resolve_constraints(const char* where, const AeroTable& t,
                                              const TermConstraint& default_set, const ConstraintOptions& o) {
  ConstraintGrid g;
  g.rows = t.rows();
  g.cols = t.cols();
  g.c.resize(std::size_t(g.rows * g.cols));
  const TermConstraint base = o.default_set ? *o.default_set : default_set;
  double kmin_nz = -1.0;
  for (Eigen::Index l = 0; l < t.size(); ++l)
    if (t.k(l) > 0) { kmin_nz = t.k(l); break; }
  for (const auto& kv : o.columns)
    validate::index(where, "constraints.columns (column index)", kv.first, g.cols);
  for (const auto& kv : o.terms) {
    validate::index(where, "constraints.terms (row index)", kv.first.first, g.rows);
    validate::index(where, "constraints.terms (column index)", kv.first.second, g.cols);
  }
  for (Eigen::Index j = 0; j < g.cols; ++j)
    for (Eigen::Index i = 0; i < g.rows; ++i) {
      TermConstraint c = base;
      if (auto it = o.columns.find(j); it != o.columns.end()) c = it->second;
      if (auto it = o.terms.find({i, j}); it != o.terms.end()) c = it->second;
      if (o.gust_A2_zero && j >= t.nh + t.nc) c.real = RealRule::zero;
      ResolvedConstraint r;
      r.steady = c.steady;
      r.imag = c.imag;
      r.real = c.real;
      if (c.steady) {
        ASE_THROW_UNLESS(t.k(0) == 0.0 || t.k(0) <= o.steady_k_max,
                         where << ": argument 'table.k' must contain k = 0 (or a lowest k <= "
                                  "steady_k_max = " << o.steady_k_max
                               << ") because the steady constraint (3.17) is applied to term "
                               << detail::term_name(i, j) << "; found k[0] = " << t.k(0));
        g.steady_k = t.k(0);
      }
      if (c.imag == ImagRule::match) {
        const double kg = c.kg > 0 ? c.kg : kmin_nz;
        ASE_THROW_UNLESS(kg > 0, where << ": argument 'kg' must be a nonzero tabulated reduced "
                                          "frequency for term "
                                       << detail::term_name(i, j) << "; found " << c.kg
                                       << " and no nonzero k in the table");
        r.lg = detail::find_k(t, kg);
        ASE_THROW_UNLESS(r.lg >= 0, where << ": argument 'kg' must be a nonzero tabulated "
                                             "reduced frequency (Eq. 3.18) for term "
                                          << detail::term_name(i, j) << "; found " << kg
                                          << ", which is not in the table");
        r.kg = t.k(r.lg);
      }
      if (c.real == RealRule::match) {
        ASE_THROW_UNLESS(c.kf > 0, where << ": argument 'kf' must be a nonzero tabulated "
                                            "reduced frequency (Eq. 3.20) for term "
                                         << detail::term_name(i, j) << "; found " << c.kf);
        r.lf = detail::find_k(t, c.kf);
        ASE_THROW_UNLESS(r.lf >= 0, where << ": argument 'kf' must be a nonzero tabulated "
                                             "reduced frequency (Eq. 3.20) for term "
                                          << detail::term_name(i, j) << "; found " << c.kf
                                          << ", which is not in the table");
        r.kf = t.k(r.lf);
      }
      g.c[std::size_t(i + j * g.rows)] = r;
    }
  return g;
}


}  // namespace ase::rfa
