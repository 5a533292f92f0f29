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
