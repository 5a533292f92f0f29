#pragma once
/// \file control.hpp
/// \brief Control-system elements and their assembly, Sec. 4.3: SISO transfer
/// functions in controller canonical form (4.16)-(4.18), MIMO state-space
/// elements (4.19), zero-order junctions (4.20), the assembled element model
/// (4.21) and its fixed connections (4.22)-(4.25), all by name.
///
/// \code
///   ase::statespace::ControlSystem cs;
///   cs.add_transfer_function("notch", {1, 0.4, 400}, {1, 8, 400})   // ports notch.u, notch.y
///     .add_transfer_function("lag", {10}, {1, 10})
///     .add_junction("sum", Eigen::RowVector2d(1, -1))                // ports sum.u0, sum.u1, sum.y
///     .connect("notch.y", "lag.u");
///   ase::statespace::StateSpaceX<double> control = cs.assemble();  // (4.24), named ports
/// \endcode
///
/// Port names: `<element>.<name>` when a MIMO element brings its own input/output
/// names; otherwise `<element>.u` / `<element>.y` for a single port and
/// `<element>.u0`, `<element>.u1`, ... for several. A bare element name refers
/// to its only input or output.

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/statespace/operations.hpp"
#include "ase/statespace/state_space.hpp"

namespace ase::statespace {

/// \brief Realizes the proper SISO transfer function (4.16) in the controller
/// canonical form (4.17)-(4.18).
///
/// \param num numerator coefficients b₀ sᵐ + ... + b_m, highest power first
/// \param den denominator coefficients, highest power first (need not be monic;
///        the realization divides by its leading coefficient)
/// Leading zero coefficients of either polynomial are dropped first; the number of
/// states is the degree n of the denominator (n = 0 gives a pure gain).
/// \throws ase::invalid_input if a coefficient is not finite, the denominator is
///         all zero, or the transfer function is improper (deg num > deg den).
ASE_INLINE StateSpaceX<double> transfer_function(const std::vector<double>& num,
                                                 const std::vector<double>& den);

/// \brief A control element as a model names it: a linear state-space element (4.19)
/// x' = A x + B u, y = C x + D u whose inputs are signals named by `inputs` (sensor
/// outputs) and whose outputs are named by `outputs` (the gain-loop outputs it gives).
/// The analysis pipeline turns a list of them into a ControlSystem, one MIMO element each,
/// with splitting junctions for shared sensors (analysis::control_wiring); io::read_model
/// returns them.
struct ControlElement {
  std::string name;
  Eigen::MatrixXd A, B, C, D;
  std::vector<std::string> inputs;   ///< signal (sensor) names, one per column of B/D
  std::vector<std::string> outputs;  ///< output names, one per row of C/D
};

/// \brief Builder of the control system of Sec. 4.3: named elements, fixed
/// connections by port name, assembled into the state-space model (4.24).
class ControlSystem {
 public:
  /// Kind of a control element (Sec. 4.3.1).
  enum class Kind { siso = 0, mimo = 1, junction = 2 };

  /// \brief Adds a SISO element given by its transfer function (4.16), realized by (4.18).
  ControlSystem& add_transfer_function(const std::string& name, const std::vector<double>& num,
                                       const std::vector<double>& den) {
    StateSpaceX<double> s = transfer_function(num, den);
    s.input_names.clear();
    s.output_names.clear();
    return add(name, Kind::siso, std::move(s));
  }

  /// \brief Adds a MIMO state-space element (4.19). Its input/output names, when
  /// complete, become the port names `<name>.<port>`.
  ControlSystem& add_state_space(const std::string& name, const StateSpaceX<double>& sys) {
    detail::check_system("ase::statespace::ControlSystem::add_state_space", "sys", sys);
    validate::finite("ase::statespace::ControlSystem::add_state_space", "sys.A", sys.A);
    validate::finite("ase::statespace::ControlSystem::add_state_space", "sys.B", sys.B);
    validate::finite("ase::statespace::ControlSystem::add_state_space", "sys.C", sys.C);
    validate::finite("ase::statespace::ControlSystem::add_state_space", "sys.D", sys.D);
    return add(name, Kind::mimo, sys);
  }

  /// \brief Adds a zero-order junction y = D u (4.20): summing (one row),
  /// splitting (one column) or any weighted mix.
  template <class Derived>
  ControlSystem& add_junction(const std::string& name, const Eigen::MatrixBase<Derived>& D) {
    validate::finite("ase::statespace::ControlSystem::add_junction", "D", D);
    StateSpaceX<double> s;
    s.D = D.template cast<double>();
    s.A.resize(0, 0);
    s.B.resize(0, s.D.cols());
    s.C.resize(s.D.rows(), 0);
    return add(name, Kind::junction, std::move(s));
  }

  /// \brief A fixed connection: input `to` is driven by output `from` (Eq. 4.23).
  /// Checked by assemble().
  ControlSystem& connect(const std::string& from, const std::string& to) {
    connections_.push_back({from, to});
    return *this;
  }

  /// \brief Number of elements added.
  Eigen::Index elements() const noexcept { return Eigen::Index(elements_.size()); }

  /// \brief The element model (4.21) before connections: SISO elements first, then
  /// MIMO, then junctions (each in the order added), block diagonal.
  ASE_INLINE StateSpaceX<double> unconnected() const;

  /// \brief The control system (4.24)-(4.25): the element model (4.21) with all
  /// fixed connections closed; the remaining ports keep their names.
  /// \throws ase::invalid_input for an unknown or ambiguous port, a port in two
  ///         connections, an element output driving its own input, or an
  ///         ill-posed algebraic loop — each naming the connection.
  ASE_INLINE StateSpaceX<double> assemble() const;

 private:
  struct Element {
    std::string name;
    Kind kind;
    StateSpaceX<double> sys;
  };

  ControlSystem& add(const std::string& name, Kind kind, StateSpaceX<double> sys) {
    ASE_THROW_UNLESS(!name.empty() && name.find('.') == std::string::npos,
                     "ase::statespace::ControlSystem: argument 'name' must be non-empty without '.'; found '"
                         << name << "'");
    for (const Element& e : elements_)
      ASE_THROW_UNLESS(e.name != name, "ase::statespace::ControlSystem: argument 'name' must be unique; "
                                       "found a second element named '"
                                           << name << "'");
    elements_.push_back({name, kind, std::move(sys)});
    return *this;
  }

  static std::vector<std::string> port_names(const Element& e, bool output) {
    const Eigen::Index n = output ? e.sys.outputs() : e.sys.inputs();
    const std::vector<std::string>& own = output ? e.sys.output_names : e.sys.input_names;
    std::vector<std::string> out;
    const char* base = output ? "y" : "u";
    for (Eigen::Index i = 0; i < n; ++i) {
      if (Eigen::Index(own.size()) == n)
        out.push_back(e.name + "." + own[std::size_t(i)]);
      else if (n == 1)
        out.push_back(e.name + "." + base);
      else
        out.push_back(e.name + "." + base + std::to_string(i));
    }
    return out;
  }

  // index of a port; a bare element name matches its only port; -1 unknown, -2 ambiguous
  static Eigen::Index resolve(const std::vector<std::string>& names, const std::string& n,
                              bool) {
    const Eigen::Index exact = detail::find_name(names, n);
    if (exact >= 0) return exact;
    Eigen::Index hit = -1, count = 0;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i].compare(0, n.size() + 1, n + ".") == 0) {
        hit = Eigen::Index(i);
        ++count;
      }
    return count == 1 ? hit : (count > 1 ? -2 : -1);
  }

  std::vector<Element> elements_;
  std::vector<Connection> connections_;
};

}  // namespace ase::statespace

#if !ASE_COMPILED
#include "ase/statespace/control-inl.hpp"
#endif
