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

#include <complex>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"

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
/// A term policy: `static void apply(TermConstraint&)` (overload detection: the first
/// overload is viable only when the call is well formed).
template <class P>
auto term_policy_test(int) -> decltype(P::apply(std::declval<TermConstraint&>()), std::true_type{});
template <class P>
std::false_type term_policy_test(...);
template <class P>
using is_term_policy = decltype(term_policy_test<P>(0));
}  // namespace detail

/// \brief A term constraint with its match frequencies resolved to table indices: the rule
/// that imposes itself on the term's equations (impose) and recovers the coefficients it
/// removed (recover).
struct ResolvedConstraint {
  bool steady = false;
  ImagRule imag = ImagRule::free;
  RealRule real = RealRule::free;
  Eigen::Index lg = -1, lf = -1;  ///< table indices of k_g, k_f
  double kg = 0.0, kf = 0.0;

  /// Unknowns among (A0, A1, A2) the rule leaves free.
  int free_locals() const noexcept {
    return int(!steady) + int(imag == ImagRule::free) + int(real == RealRule::free);
  }
  /// Whether the real (imaginary) equation of the term at table index l carries information:
  /// not the constraint itself (k_0 of the steady match, k_f of a real match; k = 0, k_g of
  /// an imaginary match).
  bool real_equation(Eigen::Index l) const {
    return !(steady && l == 0) && !(real == RealRule::match && l == lf);
  }
  bool imag_equation(const AeroTable& t, Eigen::Index l) const {
    return t.k(l) != 0.0 && !(imag == ImagRule::match && l == lg);
  }

  /// \brief The equations (3.5)-(3.6) of term (i, j) at table index l with the rule imposed,
  /// Eqs. (3.22)-(3.28): real \f$c_{A0} A_0 + c_{A2} A_2 + (d \circ u_R)^T x = b_R\f$, imaginary
  /// \f$c_{A1} A_1 + (d \circ u_I)^T x = b_I\f$, x the lag unknowns with partner vector d.
  /// \param K \f$1 / (k_\ell^2 + r_n^2)\f$, nk x n; \param r the n lag roots
  template <class Scalar, int N>
  void impose(const AeroTable& t, Eigen::Index i, Eigen::Index j, Eigen::Index l,
              const Eigen::Matrix<Scalar, Eigen::Dynamic, N>& K, const Eigen::Matrix<Scalar, N, 1>& r, double& cA0,
              double& cA2, double& bR, double& cA1, double& bI, Eigen::Matrix<Scalar, N, 1>& uR,
              Eigen::Matrix<Scalar, N, 1>& uI) const {
    const double k = t.k(l), k2 = k * k;
    const std::complex<double> q = t.Q[std::size_t(l)](i, j);
    const double rf = real == RealRule::match ? k2 / (kf * kf) : 0.0;
    cA0 = steady ? 0.0 : 1.0 - rf;  // (3.28)
    cA2 = real == RealRule::free ? -k2 : 0.0;
    bR = q.real();
    if (steady) bR -= t.Q[0](i, j).real() * (1.0 - rf);  // (3.22), (3.26)
    if (real == RealRule::match) bR -= rf * t.Q[std::size_t(lf)](i, j).real();  // (3.27)
    cA1 = imag == ImagRule::free ? k : 0.0;
    bI = q.imag();
    if (imag == ImagRule::match) bI -= k / kg * t.Q[std::size_t(lg)](i, j).imag();  // (3.24)
    const Eigen::Index n_lags = r.size();
    for (Eigen::Index n = 0; n < n_lags; ++n) {
      Scalar kr = K(l, n), ki = K(l, n);
      if (real == RealRule::match) kr -= K(lf, n);  // K_f (3.25)
      if (imag == ImagRule::match) ki -= K(lg, n);  // K_g (3.23)
      uR(n) = k2 * kr;
      uI(n) = -k * r(n) * ki;
    }
    if (steady && l == 0) {  // the real equation at the steady point is the constraint itself
      cA2 = 0.0;
      bR = 0.0;
      for (Eigen::Index n = 0; n < n_lags; ++n) uR(n) = Scalar(0);
    }
  }

  /// \brief The coefficients A0, A1, A2 of term (i, j) from its solved free unknowns (s0, s1,
  /// s2) and lag vector x with partner d, the removed ones recovered by (3.17)-(3.21).
  template <class Scalar, int N, class XV>
  void recover(const AeroTable& t, Eigen::Index i, Eigen::Index j, const Scalar* d, const XV& x,
               const Eigen::Matrix<Scalar, Eigen::Dynamic, N>& K, const Eigen::Matrix<Scalar, N, 1>& r, Scalar s0,
               Scalar s1, Scalar s2, Scalar& a0, Scalar& a1, Scalar& a2) const {
    const Eigen::Index n_lags = r.size();
    a0 = steady ? Scalar(t.Q[0](i, j).real()) : s0;
    a1 = s1;
    a2 = s2;
    if (imag == ImagRule::zero) a1 = Scalar(0);
    if (imag == ImagRule::match) {
      Scalar s = Scalar(t.Q[std::size_t(lg)](i, j).imag() / kg);
      for (Eigen::Index n = 0; n < n_lags; ++n) s += d[n] * K(lg, n) * r(n) * x(n);  // (3.18)
      a1 = s;
    }
    if (real == RealRule::zero) a2 = Scalar(0);
    if (real == RealRule::match) {
      Scalar s = (a0 - t.Q[std::size_t(lf)](i, j).real()) / (kf * kf);
      for (Eigen::Index n = 0; n < n_lags; ++n) s += d[n] * K(lf, n) * x(n);  // (3.20)
      a2 = s;
    }
  }
};

/// \brief The constraint of every term of the merged matrix, column-major: what a
/// ConstraintPolicy returns and every Method imposes (docs/rfa.md, "Constraint policies").
struct ConstraintGrid {
  Eigen::Index rows = 0, cols = 0;
  double steady_k = -1.0;  ///< k of the table entry used as Q(0) by a steady match; -1 if none
  std::vector<ResolvedConstraint> c;
  const ResolvedConstraint& operator()(Eigen::Index i, Eigen::Index j) const {
    return c[std::size_t(i + j * rows)];
  }
  /// Unknowns among (A0, A1, A2) of term (i, j).
  int free_locals(Eigen::Index i, Eigen::Index j) const { return (*this)(i, j).free_locals(); }
};

/// \brief Resolve and validate the constraint of every term of `t`: `default_set` (replaced
/// by `o.default_set` when that is set), then the per-column and per-term overrides of `o`,
/// A2 = 0 on the gust columns (`o.gust_A2_zero`); match frequencies to table indices.
/// Throws ase::invalid_input (naming `where`) for a steady match without k = 0 (or a small
/// lowest k) and for match frequencies that are not tabulated.
ASE_INLINE ConstraintGrid resolve_constraints(const char* where, const AeroTable& t,
                                              const TermConstraint& default_set, const ConstraintOptions& o);

/// \brief Compile-time default constraint set: the listed policies applied in order.
///
/// A ConstraintPolicy (docs/rfa.md, "Constraint policies"): `resolve` gives every term its
/// rule. The default set is either this compile-time list or a run-time value, never both:
/// `Constraints<>` (no policy; alias AnyConstraints, the run-time constraint policy) takes
/// ConstraintOptions::default_set (none: unconstrained); a non-empty list fixes the set, and a
/// run-time default_set next to it is an input error (ase::invalid_input). Per-column and
/// per-term overrides (ConstraintOptions::columns, ::terms) apply on top of either.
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
  /// \brief The rule of every term: the default set (the list's, or the run-time one for an
  /// empty list) with the overrides of `o`.
  static ConstraintGrid resolve(const char* where, const AeroTable& t, const ConstraintOptions& o) {
    ASE_THROW_UNLESS(!(fixes_default_set && o.default_set),
                     where << ": argument 'constraints.default_set' must be empty when the ConstraintPolicy "
                              "fixes the default set at compile time (Constraints<...> with policies); found a "
                              "run-time set too: use Constraints<> with the run-time set, or the policy alone");
    return resolve_constraints(where, t, default_set(o), o);
  }
};

/// \brief The run-time constraint policy: the default set is the value
/// ConstraintOptions::default_set.
using AnyConstraints = Constraints<>;

namespace detail {
/// Index of the tabulated reduced frequency k (relative tolerance 1e-9), -1 if none.
ASE_INLINE Eigen::Index find_k(const AeroTable& t, double k);
/// "(i, j)", the name of a term in messages.
ASE_INLINE std::string term_name(Eigen::Index i, Eigen::Index j);
}  // namespace detail
}  // namespace ase::rfa

#if !ASE_COMPILED
#include "ase/rfa/constraints-inl.hpp"
#endif
