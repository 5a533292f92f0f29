#pragma once
/// \file derivatives.hpp
/// \brief ase::testing::check_derivatives: compares an analytic Jacobian with
/// forward-mode dual numbers and with central differences, and prints the three
/// side by side when they disagree.
///
/// \code
///   auto f = [&](const auto& v) {           // generic in the scalar of v
///     using S = typename std::decay_t<decltype(v)>::Scalar;
///     Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> out = ...;  // any shape
///     return out;
///   };
///   auto chk = ase::testing::check_derivatives(f, v0, analytic_per_variable);
///   INFO(chk.report);
///   REQUIRE(chk.ok());
/// \endcode

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "ase/core/dual.hpp"
#include "ase/core/error.hpp"

namespace ase::testing {

/// Tolerances of check_derivatives.
struct DerivativeCheckOptions {
  double step = 1e-6;          ///< central-difference step, relative: h_i = step * max(1, |x_i|)
  double rel_tol_dual = 1e-8;  ///< analytic vs dual, relative to the largest |derivative|
  double rel_tol_fd = 1e-5;    ///< analytic vs central differences, same scale
  double abs_floor = 1e-12;    ///< scale floor, so all-zero derivatives compare absolutely
  int report_rows = 12;        ///< worst entries printed in the report
};

/// Outcome of check_derivatives.
struct DerivativeCheck {
  double scale = 0;        ///< max |analytic entry| (floored)
  double err_dual = 0;     ///< max |analytic - dual| / scale
  double err_fd = 0;       ///< max |analytic - central difference| / scale
  double tol_dual = 0;     ///< tolerances used
  double tol_fd = 0;
  Eigen::MatrixXd analytic, dual, central;  ///< n_out x n_in Jacobians
  std::string report;      ///< side-by-side table of the worst entries
  bool ok() const { return err_dual <= tol_dual && err_fd <= tol_fd; }
};

namespace detail {
template <class T>
auto flatten(const T& x) {
  if constexpr (std::is_base_of_v<Eigen::EigenBase<T>, T>) {
    using S = typename T::Scalar;
    const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> m = x;
    Eigen::Matrix<S, Eigen::Dynamic, 1> v(m.size());
    Eigen::Index c = 0;
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      for (Eigen::Index i = 0; i < m.rows(); ++i) v(c++) = m(i, j);
    return v;
  } else {
    Eigen::Matrix<T, Eigen::Dynamic, 1> v(1);
    v(0) = x;
    return v;
  }
}
}  // namespace detail

/// \brief Check `analytic` (n_out x n_in, column j = d f / d x_j with f's output
/// flattened column-major) against dual numbers and central differences at x0.
/// \param f generic callable: Eigen::Matrix<S, Dynamic, 1> -> S or an Eigen matrix of S,
///          instantiated with S = double and S = ase::dual<double>.
template <class F>
DerivativeCheck check_derivatives(F&& f, const Eigen::VectorXd& x0, const Eigen::MatrixXd& analytic,
                                  const DerivativeCheckOptions& opt = {}) {
  using D = ase::dual<double, Eigen::Dynamic>;
  const Eigen::Index n = x0.size();
  const Eigen::VectorXd f0 = detail::flatten(f(Eigen::VectorXd(x0)));
  const Eigen::Index m = f0.size();
  ASE_THROW_UNLESS(analytic.rows() == m && analytic.cols() == n,
                   "ase::testing::check_derivatives: argument 'analytic' must be " << m << " x "
                                                                                  << n << "; found "
                                                                                  << analytic.rows()
                                                                                  << " x "
                                                                                  << analytic.cols());
  DerivativeCheck out;
  out.analytic = analytic;
  out.dual.resize(m, n);
  out.central.resize(m, n);

  // dual numbers: all n directions in one pass
  Eigen::Matrix<D, Eigen::Dynamic, 1> xd(n);
  for (Eigen::Index i = 0; i < n; ++i) xd(i) = D::variable(x0(i), i, n);
  const auto fd = detail::flatten(f(xd));
  ASE_THROW_UNLESS(fd.size() == m, "ase::testing::check_derivatives: f returned "
                                       << fd.size() << " entries in dual numbers and " << m
                                       << " in double");
  for (Eigen::Index r = 0; r < m; ++r)
    for (Eigen::Index i = 0; i < n; ++i) out.dual(r, i) = fd(r).derivative(i);

  // central differences
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = opt.step * std::max(1.0, std::abs(x0(i)));
    Eigen::VectorXd xp = x0, xm = x0;
    xp(i) += h;
    xm(i) -= h;
    const Eigen::VectorXd fp = detail::flatten(f(xp));
    const Eigen::VectorXd fm = detail::flatten(f(xm));
    out.central.col(i) = (fp - fm) / (2 * h);
  }

  out.scale = std::max(opt.abs_floor, analytic.size() ? analytic.cwiseAbs().maxCoeff() : 0.0);
  out.err_dual = (m > 0 && n > 0) ? (analytic - out.dual).cwiseAbs().maxCoeff() / out.scale : 0.0;
  out.err_fd = (m > 0 && n > 0) ? (analytic - out.central).cwiseAbs().maxCoeff() / out.scale : 0.0;
  if (!std::isfinite(out.err_dual)) out.err_dual = std::numeric_limits<double>::infinity();
  if (!std::isfinite(out.err_fd)) out.err_fd = std::numeric_limits<double>::infinity();
  out.tol_dual = opt.rel_tol_dual;
  out.tol_fd = opt.rel_tol_fd;

  // report: worst entries by max of the two discrepancies
  std::vector<std::pair<double, Eigen::Index>> worst;
  for (Eigen::Index c = 0; c < m * n; ++c) {
    const Eigen::Index r = c % m, i = c / m;
    const double e = std::max(std::abs(analytic(r, i) - out.dual(r, i)),
                              std::abs(analytic(r, i) - out.central(r, i)));
    worst.emplace_back(std::isfinite(e) ? e : 1e300, c);
  }
  std::sort(worst.begin(), worst.end(), [](auto& a, auto& b) { return a.first > b.first; });
  std::ostringstream os;
  os << "derivative check: scale " << out.scale << ", |analytic-dual|/scale = " << out.err_dual
     << " (tol " << out.tol_dual << "), |analytic-central|/scale = " << out.err_fd << " (tol "
     << out.tol_fd << ")\n"
     << std::setw(8) << "output" << std::setw(6) << "var" << std::setw(24) << "analytic"
     << std::setw(24) << "dual" << std::setw(24) << "central\n";
  os << std::setprecision(15);
  for (int w = 0; w < opt.report_rows && w < int(worst.size()); ++w) {
    const Eigen::Index c = worst[size_t(w)].second, r = c % m, i = c / m;
    os << std::setw(8) << r << std::setw(6) << i << std::setw(24) << analytic(r, i)
       << std::setw(24) << out.dual(r, i) << std::setw(24) << out.central(r, i) << '\n';
  }
  out.report = os.str();
  return out;
}

/// \brief Overload taking the analytic derivative as one matrix per variable,
/// each of the shape of f's output.
template <class F>
DerivativeCheck check_derivatives(F&& f, const Eigen::VectorXd& x0,
                                  const std::vector<Eigen::MatrixXd>& analytic_per_variable,
                                  const DerivativeCheckOptions& opt = {}) {
  const Eigen::Index n = x0.size();
  ASE_THROW_UNLESS(Eigen::Index(analytic_per_variable.size()) == n,
                   "ase::testing::check_derivatives: argument 'analytic_per_variable' must hold "
                       << n << " matrices; found " << analytic_per_variable.size());
  const Eigen::Index m = n ? analytic_per_variable[0].size() : 0;
  Eigen::MatrixXd J(m, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    ASE_THROW_UNLESS(analytic_per_variable[size_t(i)].size() == m,
                     "ase::testing::check_derivatives: analytic_per_variable[" << i << "] has "
                         << analytic_per_variable[size_t(i)].size() << " entries; expected " << m);
    J.col(i) = detail::flatten(analytic_per_variable[size_t(i)]);
  }
  return check_derivatives(std::forward<F>(f), x0, J, opt);
}

}  // namespace ase::testing
