#pragma once
/// \file dependent.hpp
/// \brief `detail::dependent<D, T>`: the type T, spelled so that it depends on D.
///
/// A function template whose body names only concrete types (a `template <class = void>`
/// entry point on `Eigen::MatrixXd`) is still analysed where it is defined: the compiler
/// resolves every expression that does not depend on a template parameter, which
/// instantiates the Eigen expression classes those expressions name, in every translation
/// unit that includes the header, called or not. Declaring the body's locals (and, where
/// needed, the parameters) through `dependent<D, ...>` makes those expressions dependent,
/// so that work is done only where the function is instantiated. `dependent<void, T>` is
/// T exactly: the instantiated code, and the explicit instantiations of compiled mode,
/// are unchanged. docs/architecture.md ("Compile cost") gives the measurements.
///
/// The convention: an entry point that was `template <class = void>` names its parameter
/// `Defer` and opens with aliases of the Eigen types its body declares,
///
///     template <class Defer = void>
///     Eigen::MatrixXd f(const Eigen::MatrixXd& A) {
///       using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
///       MatrixXd X = A.transpose() * A;   // analysed when f is instantiated
///       ...
///
/// a template on another type (`Derived`, `Scalar`) uses that parameter instead (an `int`
/// one through `std::integral_constant<int, N>`), and a spelled `Eigen::Matrix<...>` is
/// wrapped in place. Member templates called on such locals take the `template` keyword
/// (`x.template cast<C>()`). A class template (`BasicQhhSpline<>`, `BasicHessenbergLU<>`)
/// declares the aliases at class scope. The parameters of internal (`detail`) functions are
/// declared the same way, `const ase::detail::dependent<Defer, Eigen::MatrixXd>& A`: a
/// non-deduced context, so `Defer` keeps its default and calls are unchanged; public
/// signatures keep their plain types.

namespace ase::detail {

template <class D, class T>
struct dependent_type {
  using type = T;
};

/// T; dependent on D.
template <class D, class T>
using dependent = typename dependent_type<D, T>::type;

}  // namespace ase::detail
