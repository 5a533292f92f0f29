#pragma once
/// \file control-inl.hpp
/// \brief Definitions of <ase/statespace/control.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/statespace/control.hpp"

namespace ase::statespace {

ASE_INLINE StateSpaceX<double> ControlSystem::unconnected() const {
  StateSpaceX<double> all;
  all.A.resize(0, 0);
  all.B.resize(0, 0);
  all.C.resize(0, 0);
  all.D.resize(0, 0);
  for (int k = 0; k < 3; ++k)
    for (const Element& e : elements_)
      if (int(e.kind) == k) {
        StateSpaceX<double> named = e.sys;
        named.input_names = port_names(e, false);
        named.output_names = port_names(e, true);
        named.state_names.clear();
        for (Eigen::Index i = 0; i < e.sys.states(); ++i)
          named.state_names.push_back(e.name + ".x" + std::to_string(i));
        all = append(all, named);
      }
  return all;
}

ASE_INLINE StateSpaceX<double> ControlSystem::assemble() const {
  constexpr const char* where = "ase::statespace::ControlSystem::assemble";
  const StateSpaceX<double> all = unconnected();
  ConnectOptions opt;
  for (int k = 0; k < 3; ++k)
    for (std::size_t e = 0; e < elements_.size(); ++e)
      if (int(elements_[e].kind) == k) {
        for (Eigen::Index i = 0; i < elements_[e].sys.inputs(); ++i)
          opt.input_element.push_back(Eigen::Index(e));
        for (Eigen::Index i = 0; i < elements_[e].sys.outputs(); ++i)
          opt.output_element.push_back(Eigen::Index(e));
      }
  std::vector<IndexConnection> idx;
  for (std::size_t k = 0; k < connections_.size(); ++k) {
    const Connection& c = connections_[k];
    const Eigen::Index o = resolve(all.output_names, c.from, true);
    const Eigen::Index i = resolve(all.input_names, c.to, false);
    ASE_THROW_UNLESS(o >= 0, where << ": connection #" << k << " ('" << c.from << "' -> '"
                                   << c.to << "'): no output named '" << c.from
                                   << "'" << (o == -2 ? " (ambiguous: element has several outputs)" : ""));
    ASE_THROW_UNLESS(i >= 0, where << ": connection #" << k << " ('" << c.from << "' -> '"
                                   << c.to << "'): no input named '" << c.to
                                   << "'" << (i == -2 ? " (ambiguous: element has several inputs)" : ""));
    idx.push_back({o, i});
  }
  return ase::statespace::connect(all, idx, opt);
}

}  // namespace ase::statespace

namespace ase::statespace {

ASE_INLINE StateSpaceX<double> transfer_function(const std::vector<double>& num,
                                                 const std::vector<double>& den) {
  constexpr const char* where = "ase::statespace::transfer_function";
  for (std::size_t i = 0; i < num.size(); ++i)
    ASE_THROW_UNLESS(std::isfinite(num[i]), where << ": argument 'num' must have finite "
                                                     "coefficients; found "
                                                  << num[i] << " at position " << i);
  for (std::size_t i = 0; i < den.size(); ++i)
    ASE_THROW_UNLESS(std::isfinite(den[i]), where << ": argument 'den' must have finite "
                                                     "coefficients; found "
                                                  << den[i] << " at position " << i);
  std::size_t i0 = 0, j0 = 0;
  while (i0 < num.size() && num[i0] == 0.0) ++i0;
  while (j0 < den.size() && den[j0] == 0.0) ++j0;
  ASE_THROW_UNLESS(j0 < den.size(), where << ": argument 'den' must have a nonzero "
                                             "coefficient; found "
                                          << (den.empty() ? "no coefficients" : "all zeros"));
  const Eigen::Index n = Eigen::Index(den.size() - j0) - 1;  // denominator degree
  const Eigen::Index mdeg = i0 < num.size() ? Eigen::Index(num.size() - i0) - 1 : -1;
  ASE_THROW_UNLESS(mdeg <= n, where << ": the transfer function must be proper (numerator "
                                       "degree <= denominator degree, Eq. 4.16); found "
                                       "numerator degree "
                                    << mdeg << " > denominator degree " << n);
  const double lead = den[j0];
  // monic a_1..a_n and b_0..b_n (numerator padded with leading zeros)
  Eigen::VectorXd a(n + 1), b = Eigen::VectorXd::Zero(n + 1);
  for (Eigen::Index k = 0; k <= n; ++k) a(k) = den[j0 + std::size_t(k)] / lead;
  for (Eigen::Index k = 0; k <= mdeg; ++k)
    b(n - mdeg + k) = num[i0 + std::size_t(k)] / lead;
  StateSpaceX<double> s;
  s.A = Eigen::MatrixXd::Zero(n, n);
  s.B = Eigen::MatrixXd::Zero(n, 1);
  s.C = Eigen::MatrixXd::Zero(1, n);
  s.D = Eigen::MatrixXd::Constant(1, 1, b(0));
  if (n > 0) {
    s.A.topRightCorner(n - 1, n - 1).setIdentity();
    for (Eigen::Index k = 0; k < n; ++k) {
      // state k multiplies s^k: last row [-a_n ... -a_1], C = [b_n - b0 a_n ... b_1 - b0 a_1]
      s.A(n - 1, k) = -a(n - k);
      s.C(0, k) = b(n - k) - b(0) * a(n - k);
    }
    s.B(n - 1, 0) = 1.0;
  }
  return s;
}

}  // namespace ase::statespace
