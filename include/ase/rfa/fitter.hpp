#pragma once
/// \file fitter.hpp
/// \brief The rational-approximation fitter of chapter 3 as three orthogonal policies:
/// method (Roger (3.3)-(3.4), (3.10) or minimum-state (3.11)-(3.16)), weighting (section
/// 3.5) and constraints (section 3.4); the run-time method AnyMethod and the settings of
/// an analysis' fit, FitSettings.
///
/// \code
/// using Fit = ase::rfa::Fitter<double, ase::rfa::MinimumState<>, ase::rfa::UniformWeighting,
///                              ase::rfa::Constraints<ase::rfa::SteadyMatch, ase::rfa::ImagMatchAt>>;
/// ase::rfa::FitOptions o; o.lag_count = 4;             // shared: roots, constraints, load rows
/// ase::rfa::MinimumStateOptions ms; ms.max_iterations = 100;  // the method's own options
/// ase::rfa::FitResult<double> r = Fit(o, ase::rfa::MinimumState<>(ms)).fit(table);
/// Eigen::MatrixXcd q = r.approximation.evaluate({0.0, 0.3});   // Q~(p) at p = 0.3 i
/// \endcode
///
/// The three policy kinds are concepts (docs/rfa.md, "Policies"): a type is a Method, a
/// Weighting or a ConstraintPolicy when it provides the members below; the Fitter checks
/// them with a static_assert that names what is missing. A run-time front end (a model
/// file, a script) uses one Fitter, `Fitter<double, AnyMethod, AnyWeighting, AnyConstraints>`,
/// whose policies hold the choice as a value.

#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/rfa/approximation.hpp"
#include "ase/rfa/constraints.hpp"
#include "ase/rfa/minimum_state.hpp"
#include "ase/rfa/options.hpp"
#include "ase/rfa/roger.hpp"
#include "ase/rfa/term_solver.hpp"
#include "ase/rfa/weighting.hpp"

namespace ase::rfa {

/// \brief The run-time Method policy: one of the built-in methods, chosen at run time.
///
/// `Fitter<double, AnyMethod, ...>` is one type for every method: the choice is the value
/// (`AnyMethod(Roger{})`, `AnyMethod(MinimumState<>(ms))`), dispatched once per fit.
class AnyMethod {
 public:
  using Variant = std::variant<MinimumState<>, Roger>;  ///< the built-in methods
  /// \brief The minimum-state method with default options.
  AnyMethod() = default;
  /// \brief The minimum-state method with its options.
  AnyMethod(MinimumState<> m) : v_(std::move(m)) {}  // NOLINT(google-explicit-constructor): a policy value
  /// \brief Roger's method.
  AnyMethod(Roger m) : v_(m) {}  // NOLINT(google-explicit-constructor)

  /// \brief The method held.
  const Variant& value() const noexcept { return v_; }
  /// \brief The minimum-state method held (its options), or null.
  const MinimumState<>* minimum_state() const noexcept { return std::get_if<MinimumState<>>(&v_); }
  /// \brief The minimum-state method held (its options, to change), or null.
  MinimumState<>* minimum_state() noexcept { return std::get_if<MinimumState<>>(&v_); }
  /// \brief The name of the method held: "minimum_state" or "roger".
  const char* name() const noexcept {
    return std::visit([](const auto& m) { return m.name(); }, v_);
  }

  /// \brief Run the method held (the Method concept).
  template <class Scalar>
  FitResult<Scalar> run(const char* where, const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                        const ConstraintGrid& g, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& r,
                        const FitOptions& o) const {
    return std::visit([&](const auto& m) { return m.template run<Scalar>(where, t, W, g, r, o); }, v_);
  }

 private:
  Variant v_;
};

/// \brief The fit an analysis asks for (model file "rfa": docs/model-format.md), what io
/// returns in analysis::Problem::fit: the method with its own options, the lag roots, the
/// steady match and whether the roots are optimized. Each option has one place: the
/// minimum-state iteration limit is `method.minimum_state()->options.max_iterations`.
struct FitSettings {
  AnyMethod method;              ///< ("method", "max_iterations") the method and its options
  Eigen::VectorXd roots;         ///< ("lag_roots") empty: default_roots of lag_count
  Eigen::Index lag_count = 4;    ///< ("lag_count") lags when `roots` is empty
  bool steady_match = true;      ///< ("steady_match") match Q(0) on every term (3.17)
  bool optimize_roots = false;   ///< ("optimize_roots") minimum state: lag roots by rfa::optimize_roots
};

namespace detail {
// The policy concepts, detected by overload: the `int` overload is viable only when the
// member call is well formed; it yields whether the call returns the type the concept names.
template <class T>
auto weighting_test(int) -> std::is_same<decltype(std::declval<const T&>().weights(std::declval<const AeroTable&>())),
                                         std::vector<Eigen::MatrixXd>>;
template <class T>
std::false_type weighting_test(...);
template <class T>
using is_weighting = decltype(weighting_test<T>(0));

template <class M, class S>
auto fit_method_test(int)
    -> std::is_same<decltype(std::declval<const M&>().template run<S>(
                        std::declval<const char*>(), std::declval<const AeroTable&>(),
                        std::declval<const std::vector<Eigen::MatrixXd>&>(), std::declval<const ConstraintGrid&>(),
                        std::declval<const Eigen::Matrix<S, Eigen::Dynamic, 1>&>(), std::declval<const FitOptions&>())),
                    FitResult<S>>;
template <class M, class S>
std::false_type fit_method_test(...);
template <class M, class S>
using is_fit_method = decltype(fit_method_test<M, S>(0));

template <class T>
auto constraint_policy_test(int)
    -> std::is_same<decltype(std::declval<const T&>().resolve(std::declval<const char*>(),
                                                              std::declval<const AeroTable&>(),
                                                              std::declval<const ConstraintOptions&>())),
                    ConstraintGrid>;
template <class T>
std::false_type constraint_policy_test(...);
template <class T>
using is_constraint_policy = decltype(constraint_policy_test<T>(0));

/// Common validation of a fit request: the table, and one non-negative finite weight
/// matrix of the table's shape per tabulated k.
ASE_INLINE void validate_request(const char* where, const AeroTable& t, const std::vector<Eigen::MatrixXd>& W);
/// The notes every fit reports: the steady match at a small lowest k (steady_k), and
/// Status::degenerate when the fit reproduces none of the weighted data.
ASE_INLINE void finish_result(const ConstraintGrid& g, double& steady_k, Status& status, std::string& message,
                              double relative_error);
}  // namespace detail

/// \brief The fitter: method x weighting x constraints.
/// \tparam Scalar double or ase::dual (coefficients; derivatives w.r.t. roots)
/// \tparam Method a Method (docs/rfa.md, "Method policies"): Roger, MinimumState<NLag>,
///         AnyMethod, or a user type with `template <class S> FitResult<S> run(const char*
///         where, const AeroTable&, const std::vector<Eigen::MatrixXd>& weights, const
///         ConstraintGrid&, const Eigen::Matrix<S, Eigen::Dynamic, 1>& roots, const FitOptions&)
///         const` (or static), a value that carries its own options
/// \tparam Weighting a Weighting (docs/rfa.md, "Weighting policies"): UniformWeighting,
///         NormalizationWeighting, PhysicalWeighting, GivenWeighting, AnyWeighting, or a user
///         type with `std::vector<Eigen::MatrixXd> weights(const AeroTable&) const`
/// \tparam ConstraintPolicy a ConstraintPolicy (docs/rfa.md, "Constraint policies"):
///         Constraints<...>, AnyConstraints, or a user type with `ConstraintGrid resolve(const
///         char* where, const AeroTable&, const ConstraintOptions&) const` (or static)
template <class Scalar, class Method = MinimumState<>, class Weighting = UniformWeighting,
          class ConstraintPolicy = Constraints<>>
class Fitter {
  static_assert(detail::is_fit_method<Method, Scalar>::value,
                "ase::rfa::Fitter: the Method policy must provide template <class S> "
                "FitResult<S> run(const char*, const AeroTable&, const std::vector<Eigen::MatrixXd>&, "
                "const ConstraintGrid&, const Eigen::Matrix<S, Eigen::Dynamic, 1>&, const FitOptions&) "
                "const (or static), e.g. Roger, MinimumState<> or AnyMethod");
  static_assert(detail::is_weighting<Weighting>::value,
                "ase::rfa::Fitter: the Weighting policy must provide "
                "std::vector<Eigen::MatrixXd> weights(const ase::AeroTable&) const");
  static_assert(detail::is_constraint_policy<ConstraintPolicy>::value,
                "ase::rfa::Fitter: the ConstraintPolicy must provide ConstraintGrid resolve(const char*, "
                "const AeroTable&, const ConstraintOptions&) const (or static), e.g. Constraints<SteadyMatch>");

 public:
  /// \brief A fitter with the shared options, a default method and a weighting policy object.
  explicit Fitter(FitOptions options = {}, Weighting weighting = {})
      : Fitter(std::move(options), Method{}, std::move(weighting)) {}

  /// \brief A fitter with the shared options, a method carrying its own options (e.g.
  /// `MinimumState<>(ms)`), a weighting and a constraint policy object.
  Fitter(FitOptions options, Method method, Weighting weighting = {}, ConstraintPolicy constraints = {})
      : method_(std::move(method)),
        options_(std::move(options)),
        weighting_(std::move(weighting)),
        constraints_(std::move(constraints)) {}

  /// The shared options (roots, lag count, constraints, load rows).
  const FitOptions& options() const { return options_; }
  /// The method and its options (`method().options`).
  const Method& method() const { return method_; }
  const Weighting& weighting() const { return weighting_; }
  const ConstraintPolicy& constraints() const { return constraints_; }

  /// \brief Fit with the roots of the options (or the default roots).
  FitResult<Scalar> fit(const AeroTable& table) const {
    const char* where = "ase::rfa::Fitter::fit";
    table.validate(where);
    Eigen::VectorXd r = options_.roots;
    if (r.size() == 0) {
      ASE_THROW_UNLESS(options_.lag_count >= 1, where << ": argument 'lag_count' must be >= 1; found "
                                                      << options_.lag_count);
      r = default_roots(options_.lag_count, table.k.maxCoeff() > 0 ? table.k.maxCoeff() : 1.0);
    }
    return fit(table, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>(r.cast<Scalar>()));
  }

  /// \brief Fit with the given lag roots (in Scalar: dual roots give the
  /// derivatives of the coefficients with respect to the roots).
  FitResult<Scalar> fit(const AeroTable& table, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& roots) const {
    const char* where = "ase::rfa::Fitter::fit";
    const std::vector<Eigen::MatrixXd> W = weighting_.weights(table);
    detail::validate_request(where, table, W);
    validate_roots(where, roots);
    const ConstraintGrid g = constraints_.resolve(where, table, options_.constraints);
    FitResult<Scalar> res = method_.template run<Scalar>(where, table, W, g, roots, options_);
    detail::finish_result(g, res.steady_k, res.status, res.message, res.relative_error);
    return res;
  }

 private:
  Method method_;
  FitOptions options_;
  Weighting weighting_;
  ConstraintPolicy constraints_;
};

/// \brief Roger fit with uniform weights and the run-time constraints of `o`, at `roots`.
ASE_INLINE FitResult<double> fit_roger(const AeroTable& table, const Eigen::VectorXd& roots, FitOptions o = {});

/// \brief Minimum-state fit with uniform weights, the run-time constraints of `o` and the
/// method's options `ms`, at `roots`.
ASE_INLINE FitResult<double> fit_minimum_state(const AeroTable& table, const Eigen::VectorXd& roots,
                                               FitOptions o = {}, MinimumStateOptions ms = {});

/// \brief Minimum-state fit with `lag_count` default roots (default_roots) and the method's
/// options `ms`.
ASE_INLINE FitResult<double> fit_minimum_state(const AeroTable& table, Eigen::Index lag_count, FitOptions o = {},
                                               MinimumStateOptions ms = {});

}  // namespace ase::rfa

#if !ASE_COMPILED
#include "ase/rfa/fitter-inl.hpp"
#endif
