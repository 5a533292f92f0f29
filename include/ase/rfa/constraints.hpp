#pragma once
/// \file constraints.hpp
/// \brief Approximation constraints of section 3.4, Eqs. (3.17)-(3.30): the
/// per-term rule set, the compile-time policies that build the default set, and
/// the run-time overrides per column and per term.
///
/// A constraint removes an unknown from the least-squares problem (3.8) and
/// changes its equations; the removed coefficient is recovered afterwards:
/// - steady match (3.17): \f$A_{0ij} = F_{ij}(0)\f$ (needs k = 0 in the table, or a
///   small lowest k that stands for it, ConstraintOptions::steady_k_max);
/// - imaginary part: free, \f$A_{1ij} = 0\f$ (3.19), or match at a tabulated
///   \f$k_g\f$ (3.18);
/// - real part: free, \f$A_{2ij} = 0\f$ (3.21), or match at a tabulated
///   \f$k_f\f$ (3.20).

#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/error.hpp"

namespace ase::rfa {

/// \brief Treatment of \f$A_{1ij}\f$: free, zero (3.19) or imaginary-part match at k_g (3.18).
enum class ImagRule { free, zero, match };
/// \brief Treatment of \f$A_{2ij}\f$: free, zero (3.21) or real-part match at k_f (3.20).
enum class RealRule { free, zero, match };

/// \brief The constraints applied to one aerodynamic term (i, j), section 3.4.
///
/// Match frequencies must be tabulated, nonzero reduced frequencies. A value of
/// 0 for `kg` means "the smallest nonzero tabulated k" (the usual choice: it fixes
/// the quasi-steady damping slope); `kf` has no default.
struct TermConstraint {
  bool steady = false;             ///< Eq. (3.17): A0 = F(0)
  ImagRule imag = ImagRule::free;  ///< Eqs. (3.18)/(3.19)
  double kg = 0.0;                 ///< k_g of Eq. (3.18)
  RealRule real = RealRule::free;  ///< Eqs. (3.20)/(3.21)
  double kf = 0.0;                 ///< k_f of Eq. (3.20)
};

/// \brief Policy: no constraint (the unconstrained problem of section 3.3).
struct Unconstrained {
  static void apply(TermConstraint&) {}
};
/// \brief Policy: steady-aerodynamics match, Eq. (3.17).
struct SteadyMatch {
  static void apply(TermConstraint& c) { c.steady = true; }
};
/// \brief Policy: imaginary-part match at k_g, Eq. (3.18) (k_g from ConstraintOptions).
struct ImagMatchAt {
  static void apply(TermConstraint& c) { c.imag = ImagRule::match; }
};
/// \brief Policy: A1 = 0, Eq. (3.19).
struct ImagZero {
  static void apply(TermConstraint& c) { c.imag = ImagRule::zero; }
};
/// \brief Policy: real-part match at k_f, Eq. (3.20) (k_f from ConstraintOptions).
struct RealMatchAt {
  static void apply(TermConstraint& c) { c.real = RealRule::match; }
};
/// \brief Policy: A2 = 0, Eq. (3.21).
struct RealZero {
  static void apply(TermConstraint& c) { c.real = RealRule::zero; }
};

/// \brief Run-time constraint data: match frequencies of the default set, an
/// optional replacement of the default set, and overrides per column and per term
/// (section 3.4: "other constraint sets that replace the default set can be
/// assigned to selected columns of [Q_h] and [Q_L]").
struct ConstraintOptions {
  double kg = 0.0;  ///< k_g for ImagMatchAt (0: smallest nonzero tabulated k)
  double kf = 0.0;  ///< k_f for RealMatchAt (required when used)
  std::optional<TermConstraint> default_set;        ///< replaces the policy's default set
  std::map<Eigen::Index, TermConstraint> columns;   ///< per merged column j (h, c or G)
  std::map<std::pair<Eigen::Index, Eigen::Index>, TermConstraint> terms;  ///< per (row, col)
  /// Force A2 = 0 on the gust columns (Eq. (3.21)); chapter 7 needs it.
  bool gust_A2_zero = true;
  /// The steady match (3.17) needs Q(0). NASTRAN tables never hold k = 0 exactly
  /// (k = 0.001 is the usual quasi-steady entry): when the lowest tabulated k is
  /// positive but <= steady_k_max, it stands for k = 0 (A0 = Re Q(ik_0); the error
  /// this makes is O(k_0^2 / r_min^2) of the lag terms) and the fit result reports
  /// it (FitResult::steady_k and a note in its message). Larger k_0: invalid_input.
  double steady_k_max = 0.01;
};

namespace detail {
/// A term policy: `static void apply(TermConstraint&)`.
template <class P, class = void>
struct is_term_policy : std::false_type {};
template <class P>
struct is_term_policy<P, std::void_t<decltype(P::apply(std::declval<TermConstraint&>()))>> : std::true_type {};
/// Whether a constraint policy fixes the default set at compile time (its
/// `fixes_default_set`; a user policy without that member does not).
template <class P, class = void>
struct fixes_default_set : std::false_type {};
template <class P>
struct fixes_default_set<P, std::void_t<decltype(P::fixes_default_set)>>
    : std::bool_constant<bool(P::fixes_default_set)> {};
}  // namespace detail

/// \brief Compile-time default constraint set: the listed policies applied in order.
///
/// The default set is either this compile-time policy or a run-time value, never both:
/// `Constraints<>` (no policy) takes the run-time ConstraintOptions::default_set (none:
/// unconstrained); a non-empty list fixes the set, and a run-time default_set next to it
/// is an input error (the Fitter throws ase::invalid_input). Per-column and per-term
/// overrides (ConstraintOptions::columns, ::terms) apply on top of either.
/// \tparam Policies any of Unconstrained, SteadyMatch, ImagMatchAt, ImagZero,
///         RealMatchAt, RealZero (each with `static void apply(TermConstraint&)`)
template <class... Policies>
struct Constraints {
  static_assert((detail::is_term_policy<Policies>::value && ...),
                "ase::rfa::Constraints<Policies...>: every policy must provide "
                "static void apply(ase::rfa::TermConstraint&), e.g. SteadyMatch, ImagMatchAt, RealZero");
  /// A non-empty policy list fixes the default set at compile time.
  static constexpr bool fixes_default_set = sizeof...(Policies) > 0;
  /// \brief The default set of the policy list, with match frequencies from `o`.
  static TermConstraint default_set(const ConstraintOptions& o) {
    TermConstraint c;
    (Policies::apply(c), ...);
    c.kg = o.kg;
    c.kf = o.kf;
    return c;
  }
};

namespace detail {

/// A term constraint with its match frequencies resolved to table indices.
struct ResolvedConstraint {
  bool steady = false;
  ImagRule imag = ImagRule::free;
  RealRule real = RealRule::free;
  Eigen::Index lg = -1, lf = -1;  ///< table indices of k_g, k_f
  double kg = 0.0, kf = 0.0;
};

/// The rule "a compile-time policy or a run-time default set, not both" (Constraints).
template <class ConstraintPolicy>
void check_default_set(const char* where, const ConstraintOptions& o) {
  ASE_THROW_UNLESS(!(fixes_default_set<ConstraintPolicy>::value && o.default_set),
                   where << ": argument 'constraints.default_set' must be empty when the ConstraintPolicy "
                            "fixes the default set at compile time (Constraints<...> with policies); found a "
                            "run-time set too: use Constraints<> with the run-time set, or the policy alone");
}

/// Constraint of every term of the merged matrix, column-major.
struct ConstraintGrid {
  Eigen::Index rows = 0, cols = 0;
  double steady_k = -1.0;  ///< k of the table entry used as Q(0) by a steady match; -1 if none
  std::vector<ResolvedConstraint> c;
  const ResolvedConstraint& operator()(Eigen::Index i, Eigen::Index j) const {
    return c[std::size_t(i + j * rows)];
  }
  /// Unknowns among (A0, A1, A2) of term (i, j).
  int free_locals(Eigen::Index i, Eigen::Index j) const {
    const ResolvedConstraint& r = (*this)(i, j);
    return int(!r.steady) + int(r.imag == ImagRule::free) + int(r.real == RealRule::free);
  }
};

inline Eigen::Index find_k(const AeroTable& t, double k) {
  for (Eigen::Index l = 0; l < t.size(); ++l)
    if (std::abs(t.k(l) - k) <= 1e-9 * std::max(1.0, std::abs(k))) return l;
  return -1;
}

inline std::string term_name(Eigen::Index i, Eigen::Index j) {
  std::ostringstream os;
  os << "(" << i << ", " << j << ")";
  return os.str();
}

/// \brief Resolve and validate the constraint of every term.
inline ConstraintGrid resolve_constraints(const char* where, const AeroTable& t,
                                          const TermConstraint& policy_default,
                                          const ConstraintOptions& o) {
  ConstraintGrid g;
  g.rows = t.rows();
  g.cols = t.cols();
  g.c.resize(std::size_t(g.rows * g.cols));
  const TermConstraint base = o.default_set ? *o.default_set : policy_default;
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
                               << term_name(i, j) << "; found k[0] = " << t.k(0));
        g.steady_k = t.k(0);
      }
      if (c.imag == ImagRule::match) {
        const double kg = c.kg > 0 ? c.kg : kmin_nz;
        ASE_THROW_UNLESS(kg > 0, where << ": argument 'kg' must be a nonzero tabulated reduced "
                                          "frequency for term "
                                       << term_name(i, j) << "; found " << c.kg
                                       << " and no nonzero k in the table");
        r.lg = find_k(t, kg);
        ASE_THROW_UNLESS(r.lg >= 0, where << ": argument 'kg' must be a nonzero tabulated "
                                             "reduced frequency (Eq. 3.18) for term "
                                          << term_name(i, j) << "; found " << kg
                                          << ", which is not in the table");
        r.kg = t.k(r.lg);
      }
      if (c.real == RealRule::match) {
        ASE_THROW_UNLESS(c.kf > 0, where << ": argument 'kf' must be a nonzero tabulated "
                                            "reduced frequency (Eq. 3.20) for term "
                                         << term_name(i, j) << "; found " << c.kf);
        r.lf = find_k(t, c.kf);
        ASE_THROW_UNLESS(r.lf >= 0, where << ": argument 'kf' must be a nonzero tabulated "
                                             "reduced frequency (Eq. 3.20) for term "
                                          << term_name(i, j) << "; found " << c.kf
                                          << ", which is not in the table");
        r.kf = t.k(r.lf);
      }
      g.c[std::size_t(i + j * g.rows)] = r;
    }
  return g;
}

}  // namespace detail
}  // namespace ase::rfa
