#pragma once
/// \file closed_loop.hpp
/// \brief The ASE interconnection of Sec. 4.4: fixed plant-control connections
/// (4.26)-(4.27), the gain-open vehicle (4.28)-(4.29) with its gust input
/// matrices (7.8), and the variable-gain closed loop (4.30)-(4.33), (7.9).
///
/// Home of the library's one closed-loop kernel: `closed_loop(A, B, C, D, G)` closes
/// u = G y on any system (double, complex, dual), with one well-posedness test
/// (closed_loop_rcond_tol) and a status; `closed_loop_matrix_derivative` and
/// `closed_loop_gain_factor_derivative` differentiate it. margins/, flutter/ and the
/// `ase` program call it (docs/architecture.md, "closed loop: one kernel").
///
/// \code
///   auto plant   = ase::statespace::augmented_plant(ase::statespace::aeroelastic_plant(structure, rfa, fc, sensors), actuators);
///   auto control = cs.assemble();                                    // (4.24)
///   auto veh     = ase::statespace::gain_open_vehicle(plant, control,
///                      {{"pitch_rate", "filter.u"}, {"servo.y", "flap"}});   // (4.27)
///   Eigen::MatrixXd G = veh.zero_gain();
///   G(veh.input_index("servo.u"), veh.output_index("filter.y")) = 1.0;      // (4.31)
///   auto cl = ase::statespace::closed_loop(veh, G);   // cl.A = Ā_v, cl.status = ok / ill_posed
/// \endcode
///
/// Sign convention: u_v = +G_v y_v (positive feedback, Eq. 4.30).
/// Fixed connections are in connection order, so I_pc and I_cp of (4.27) are
/// identities. A design change rebuilds only the plant blocks: update_plant().
/// A sensor read by several control inputs goes through a splitting junction of the
/// control system (ControlSystem::add_junction, Sec. 4.3.2); VehicleOptions::outputs
/// selects which of the remaining outputs form y_v (a selection matrix on (4.28)).

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/linalg/dual_solve.hpp"
#include "ase/statespace/operations.hpp"
#include "ase/statespace/plant.hpp"
#include "ase/statespace/state_space.hpp"

namespace ase::statespace {

/// \brief The gain-open vehicle (4.28)-(4.29) and everything needed to rebuild it
/// after a design change or to differentiate it.
/// \tparam Scalar scalar of the plant (double or ase::dual); the control system is double
template <class Scalar>
struct Vehicle {
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  StateSpaceX<Scalar> ss;  ///< A_v B_v C_v D_v; states [x_p; x_c], inputs [u_p1; u_c1], outputs [y_p1; y_c1]
  Mat Bw;                  ///< B_vw of (7.8): gust input [w_G; ẇ_G] (0 columns without gust)
  Mat Cw;                  ///< C_Gv of (7.8): gust feed-through to y_v

  Eigen::Index nxp = 0, nxc = 0;  ///< plant and control states
  /// plant partition: modes, aeroelastic states, plant command inputs (the actuator commands
  /// u_ac of an augmented plant, or [δ; δ̇; δ̈] = 3 n_c inputs of an aeroelastic plant), gusts
  Eigen::Index nh = 0, nxae = 0, nc = 0, ng = 0;
  /// Command columns of A_p^(2) that are plant inputs: 3 n_c for a vehicle on an aeroelastic
  /// plant without actuators (their B and D columns depend on the structure), 0 on the
  /// augmented plant (4.14), whose δ, δ̇, δ̈ are states.
  Eigen::Index nu_ae = 0;
  std::vector<std::string> gust_input_names;  ///< names of the columns of Bw, Cw
  /// plant inputs (actuator commands) / sensor outputs / control inputs / control outputs in
  /// the gain loop (1) and in fixed connections (2); index k of up2 is driven by yc2[k], and
  /// uc2[k] by yp2[k] (connection order)
  std::vector<Eigen::Index> up1, up2, yp1, yp2, uc1, uc2, yc1, yc2;
  Eigen::MatrixXd Ac, Bc1, Bc2, Cc1, Cc2, Dc11, Dc12, Dc21, Dc22;  ///< control partitions (4.26)
  Mat Bp2;                  ///< B_p columns of the fixed-connected actuators (design independent)
  Mat phi;                  ///< plant sensor rows φ_y (n_s x n_h)
  std::vector<int> kind;    ///< int(SensorKind) per plant sensor

  /// Rows of G_v (4.30): number of gain-loop inputs u_v.
  Eigen::Index inputs() const noexcept { return ss.inputs(); }
  /// Columns of G_v: number of gain-loop outputs y_v.
  Eigen::Index outputs() const noexcept { return ss.outputs(); }
  /// A zero gain matrix of the right shape (n_u x n_y).
  Mat zero_gain() const { return Mat::Zero(inputs(), outputs()); }
  /// \brief Row of G_v for the gain-loop input named `name` (throws if unknown).
  Eigen::Index input_index(const std::string& name) const {
    const Eigen::Index i = detail::find_name(ss.input_names, name);
    ASE_THROW_UNLESS(i >= 0, "ase::statespace::Vehicle::input_index: argument 'name' must be a gain-loop "
                             "input; found '"
                                 << name << "'");
    return i;
  }
  /// \brief Column of G_v for the gain-loop output named `name` (throws if unknown).
  Eigen::Index output_index(const std::string& name) const {
    const Eigen::Index i = detail::find_name(ss.output_names, name);
    ASE_THROW_UNLESS(i >= 0, "ase::statespace::Vehicle::output_index: argument 'name' must be a gain-loop "
                             "output; found '"
                                 << name << "'");
    return i;
  }
};

namespace detail {

inline std::vector<std::string> complete_names(const std::vector<std::string>& names,
                                               Eigen::Index n, const char* base) {
  if (Eigen::Index(names.size()) >= n) return {names.begin(), names.begin() + n};
  std::vector<std::string> out;
  for (Eigen::Index i = 0; i < n; ++i) out.push_back(indexed(base, i));
  return out;
}

/// Eigen forms a block's data pointer as data() + offset also for a matrix without
/// entries, whose data() is null: undefined behaviour (UBSan: "applying non-zero offset
/// to null pointer"), e.g. bottomRows of the n x 0 gust columns of a model without gust.
/// Every block of such a matrix is empty, so the block assignments below are skipped.
template <class M>
bool has_entries(const M& m) noexcept {
  return m.size() > 0;
}

template <class Mat, class Src>
Mat pick_rows(const Src& m, const std::vector<Eigen::Index>& r) {
  Mat out(Eigen::Index(r.size()), m.cols());
  if (!has_entries(out)) return out;
  for (std::size_t i = 0; i < r.size(); ++i) out.row(Eigen::Index(i)) = m.row(r[i]);
  return out;
}
template <class Mat, class Src>
Mat pick_cols(const Src& m, const std::vector<Eigen::Index>& c) {
  Mat out(m.rows(), Eigen::Index(c.size()));
  if (!has_entries(out)) return out;
  for (std::size_t j = 0; j < c.size(); ++j) out.col(Eigen::Index(j)) = m.col(c[j]);
  return out;
}
template <class Src>
Eigen::MatrixXd pick(const Src& m, const std::vector<Eigen::Index>& r,
                     const std::vector<Eigen::Index>& c) {
  Eigen::MatrixXd out(Eigen::Index(r.size()), Eigen::Index(c.size()));
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t j = 0; j < c.size(); ++j) out(Eigen::Index(i), Eigen::Index(j)) = m(r[i], c[j]);
  return out;
}

// The plant-dependent blocks of (4.29) and (7.8); control-only blocks stay.
template <class S, class PSS>
void assemble_vehicle_plant(Vehicle<S>& v, const PSS& p) {
  using Mat = typename Vehicle<S>::Mat;
  const Eigen::Index nxp = v.nxp, nxc = v.nxc;
  const Mat Ap = p.A, Bp = p.B, Cp = p.C, Dp = p.D;
  const Mat Bpu = Bp.leftCols(v.nc), Bpw = Bp.rightCols(2 * v.ng);
  const Mat Dpw = Dp.rightCols(2 * v.ng);
  const Mat Bp1 = pick_cols<Mat>(Bpu, v.up1);
  v.Bp2 = pick_cols<Mat>(Bpu, v.up2);
  const Mat Cp1 = pick_rows<Mat>(Cp, v.yp1), Cp2 = pick_rows<Mat>(Cp, v.yp2);
  const Mat CG1 = pick_rows<Mat>(Dpw, v.yp1), CG2 = pick_rows<Mat>(Dpw, v.yp2);
  const Mat Dc22 = v.Dc22.template cast<S>(), Bc2 = v.Bc2.template cast<S>(),
            Dc12 = v.Dc12.template cast<S>(), Cc2 = v.Cc2.template cast<S>(),
            Dc21 = v.Dc21.template cast<S>();
  const Eigen::Index np1 = Eigen::Index(v.yp1.size()), nu1 = Eigen::Index(v.up1.size());
  if (has_entries(v.ss.A)) {
    v.ss.A.topLeftCorner(nxp, nxp) = Ap + v.Bp2 * (Dc22 * Cp2);
    v.ss.A.topRightCorner(nxp, nxc) = v.Bp2 * Cc2;
    v.ss.A.bottomLeftCorner(nxc, nxp) = Bc2 * Cp2;
  }
  if (has_entries(v.ss.B)) {
    v.ss.B.topLeftCorner(nxp, nu1) = Bp1;
    v.ss.B.topRightCorner(nxp, v.ss.B.cols() - nu1) = v.Bp2 * Dc21;
  }
  if (has_entries(v.ss.C)) {
    v.ss.C.topLeftCorner(np1, nxp) = Cp1;
    v.ss.C.bottomLeftCorner(v.ss.C.rows() - np1, nxp) = Dc12 * Cp2;
  }
  v.Bw.resize(nxp + nxc, 2 * v.ng);
  if (has_entries(v.Bw)) {
    v.Bw.topRows(nxp) = Bpw + v.Bp2 * (Dc22 * CG2);
    v.Bw.bottomRows(nxc) = Bc2 * CG2;
  }
  v.Cw.resize(v.ss.C.rows(), 2 * v.ng);
  if (has_entries(v.Cw)) {
    v.Cw.topRows(np1) = CG1;
    v.Cw.bottomRows(v.ss.C.rows() - np1) = Dc12 * CG2;
  }
  if (v.nu_ae > 0) {
    // an aeroelastic plant's feed-through from [δ; δ̇; δ̈] (accelerometers, Eq. 4.8); no
    // control output drives these inputs (checked), so no algebraic loop closes through it
    const Mat Dpu = Dp.leftCols(v.nc);
    const Mat Dp1 = pick_cols<Mat>(pick_rows<Mat>(Dpu, v.yp1), v.up1);
    const Mat Dp2 = pick_cols<Mat>(pick_rows<Mat>(Dpu, v.yp2), v.up1);
    if (has_entries(v.ss.B)) v.ss.B.bottomLeftCorner(nxc, nu1) = Bc2 * Dp2;
    if (has_entries(v.ss.D)) {
      v.ss.D.topLeftCorner(np1, nu1) = Dp1;
      v.ss.D.bottomLeftCorner(v.ss.C.rows() - np1, nu1) = Dc12 * Dp2;
    }
  }
}

}  // namespace detail

/// \brief Options of gain_open_vehicle().
struct VehicleOptions {
  /// The gain-loop outputs y_v kept, by name: a selection of the outputs (4.28) left
  /// open by the fixed connections (sensors first, then control outputs, each in its
  /// own order; the order of this list does not matter). Unset: all of them. A control
  /// system that reads the sensors it needs gives its own outputs here, so the sensors
  /// it does not read are no gain-loop outputs either.
  std::optional<std::vector<std::string>> outputs;
};

namespace detail {

// gain_open_vehicle() on a plant system `pss` with nu command inputs (then 2 ng gust
// inputs), sensor rows `phi` and kinds `kind`; nu_ae > 0: an aeroelastic plant without
// actuators (no control output may drive a plant input).
template <class S, class PSS, class Phi, class Kind>
Vehicle<S> make_vehicle(const char* where, const PSS& pss, const Phi& phi, const Kind& kind, Eigen::Index nh,
                        Eigen::Index nxae, Eigen::Index nu, Eigen::Index ng, Eigen::Index nu_ae,
                        const StateSpaceX<double>& control, const std::vector<Connection>& fixed,
                        const VehicleOptions& options) {
  check_system(where, "control", control);
  Vehicle<S> v;
  v.nh = nh;
  v.nxae = nxae;
  v.nc = nu;
  v.ng = ng;
  v.nu_ae = nu_ae;
  v.nxp = pss.states();
  v.nxc = control.states();
  const Eigen::Index ns = pss.outputs(), nc = v.nc;
  const std::vector<std::string> pin = complete_names(pss.input_names, nc, nu_ae > 0 ? "u" : "u_ac");
  const std::vector<std::string> pout = complete_names(pss.output_names, ns, "y");
  const std::vector<std::string> gin =
      Eigen::Index(pss.input_names.size()) == pss.inputs()
          ? std::vector<std::string>(pss.input_names.begin() + nc, pss.input_names.end())
          : std::vector<std::string>{};
  v.gust_input_names = complete_names(gin, 2 * ng, "w");
  const std::vector<std::string> cin = complete_names(control.input_names, control.inputs(), "c.u");
  const std::vector<std::string> cout = complete_names(control.output_names, control.outputs(), "c.y");
  std::vector<Eigen::Index> pin_used(std::size_t(nc), -1), pout_used(std::size_t(ns), -1),
      cin_used(std::size_t(control.inputs()), -1), cout_used(std::size_t(control.outputs()), -1);
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    const Connection& c = fixed[k];
    const Eigen::Index po = find_name(pout, c.from), co = find_name(cout, c.from);
    const Eigen::Index pi = find_name(pin, c.to), ci = find_name(cin, c.to);
    std::ostringstream lab;
    lab << where << ": connection #" << k << " ('" << c.from << "' -> '" << c.to << "')";
    ASE_THROW_UNLESS(!(po >= 0 && co >= 0), lab.str() << ": output name '" << c.from
                                                      << "' is ambiguous (a plant sensor and a "
                                                         "control output)");
    ASE_THROW_UNLESS(!(pi >= 0 && ci >= 0), lab.str() << ": input name '" << c.to
                                                      << "' is ambiguous (a plant actuator and "
                                                         "a control input)");
    ASE_THROW_UNLESS(find_name(gin, c.to) < 0,
                     lab.str() << ": '" << c.to
                               << "' is a gust input, which is exogenous and cannot be connected");
    ASE_THROW_UNLESS(po >= 0 || co >= 0, lab.str() << ": no plant sensor or control output named '"
                                                   << c.from << "'");
    ASE_THROW_UNLESS(pi >= 0 || ci >= 0, lab.str() << ": no plant actuator or control input named '"
                                                   << c.to << "'");
    ASE_THROW_UNLESS(!(po >= 0 && pi >= 0),
                     lab.str() << ": plant-to-plant fixed connections are not allowed (Sec. 4.4); "
                                  "route sensor signals through the control system");
    ASE_THROW_UNLESS(!(co >= 0 && ci >= 0),
                     lab.str() << ": control-to-control connections belong in the control "
                                  "system (ase::statespace::ControlSystem::connect), Sec. 4.3.2");
    ASE_THROW_UNLESS(!(nu_ae > 0 && pi >= 0),
                     lab.str() << ": a plant without actuators has no command input a control "
                                  "output can drive (its inputs are the surface motions δ, δ̇, δ̈); "
                                  "augment it with its actuators first (ase::statespace::augmented_plant, Eq. 4.14)");
    if (po >= 0) {
      ASE_THROW_UNLESS(pout_used[std::size_t(po)] < 0, lab.str() << ": sensor '" << c.from
                                                                 << "' already appears in connection #"
                                                                 << pout_used[std::size_t(po)]
                                                                 << "; route it through a splitting "
                                                                    "junction of the control system (Sec. 4.3.2)");
      ASE_THROW_UNLESS(cin_used[std::size_t(ci)] < 0, lab.str() << ": control input '" << c.to
                                                                << "' already appears in connection #"
                                                                << cin_used[std::size_t(ci)]);
      pout_used[std::size_t(po)] = Eigen::Index(k);
      cin_used[std::size_t(ci)] = Eigen::Index(k);
      v.yp2.push_back(po);
      v.uc2.push_back(ci);
    } else {
      ASE_THROW_UNLESS(cout_used[std::size_t(co)] < 0, lab.str() << ": control output '" << c.from
                                                                 << "' already appears in connection #"
                                                                 << cout_used[std::size_t(co)]);
      ASE_THROW_UNLESS(pin_used[std::size_t(pi)] < 0, lab.str() << ": actuator input '" << c.to
                                                                << "' already appears in connection #"
                                                                << pin_used[std::size_t(pi)]);
      cout_used[std::size_t(co)] = Eigen::Index(k);
      pin_used[std::size_t(pi)] = Eigen::Index(k);
      v.yc2.push_back(co);
      v.up2.push_back(pi);
    }
  }
  for (Eigen::Index i = 0; i < nc; ++i)
    if (pin_used[std::size_t(i)] < 0) v.up1.push_back(i);
  for (Eigen::Index i = 0; i < ns; ++i)
    if (pout_used[std::size_t(i)] < 0) v.yp1.push_back(i);
  for (Eigen::Index i = 0; i < control.inputs(); ++i)
    if (cin_used[std::size_t(i)] < 0) v.uc1.push_back(i);
  for (Eigen::Index i = 0; i < control.outputs(); ++i)
    if (cout_used[std::size_t(i)] < 0) v.yc1.push_back(i);
  if (options.outputs) {
    // the selection of y_v: every name must be an open output; the others are dropped
    const std::vector<std::string>& keep = *options.outputs;
    for (std::size_t k = 0; k < keep.size(); ++k) {
      bool open = false;
      for (Eigen::Index i : v.yp1) open = open || pout[std::size_t(i)] == keep[k];
      for (Eigen::Index i : v.yc1) open = open || cout[std::size_t(i)] == keep[k];
      ASE_THROW_UNLESS(open, where << ": argument 'options.outputs[" << k << "]' must name a plant sensor or "
                                      "control output not in a fixed connection; found '"
                                   << keep[k] << "'");
    }
    auto kept = [&](const std::vector<Eigen::Index>& idx, const std::vector<std::string>& names) {
      std::vector<Eigen::Index> out;
      for (Eigen::Index i : idx)
        if (find_name(keep, names[std::size_t(i)]) >= 0) out.push_back(i);
      return out;
    };
    v.yp1 = kept(v.yp1, pout);
    v.yc1 = kept(v.yc1, cout);
  }

  // control partitions of (4.26)
  std::vector<Eigen::Index> allx(std::size_t(v.nxc));
  for (Eigen::Index i = 0; i < v.nxc; ++i) allx[std::size_t(i)] = i;
  v.Ac = control.A;
  v.Bc1 = pick(control.B, allx, v.uc1);
  v.Bc2 = pick(control.B, allx, v.uc2);
  v.Cc1 = pick(control.C, v.yc1, allx);
  v.Cc2 = pick(control.C, v.yc2, allx);
  v.Dc11 = pick(control.D, v.yc1, v.uc1);
  v.Dc12 = pick(control.D, v.yc1, v.uc2);
  v.Dc21 = pick(control.D, v.yc2, v.uc1);
  v.Dc22 = pick(control.D, v.yc2, v.uc2);

  const Eigen::Index nx = v.nxp + v.nxc, nu1 = Eigen::Index(v.up1.size()),
                     nuc1 = Eigen::Index(v.uc1.size()), ny1 = Eigen::Index(v.yp1.size()),
                     nyc1 = Eigen::Index(v.yc1.size());
  using Mat = typename Vehicle<S>::Mat;
  v.ss.A = Mat::Zero(nx, nx);
  v.ss.B = Mat::Zero(nx, nu1 + nuc1);
  v.ss.C = Mat::Zero(ny1 + nyc1, nx);
  v.ss.D = Mat::Zero(ny1 + nyc1, nu1 + nuc1);
  if (has_entries(v.ss.A)) v.ss.A.bottomRightCorner(v.nxc, v.nxc) = v.Ac.template cast<S>();
  if (has_entries(v.ss.B)) v.ss.B.bottomRightCorner(v.nxc, nuc1) = v.Bc1.template cast<S>();
  if (has_entries(v.ss.C)) v.ss.C.bottomRightCorner(nyc1, v.nxc) = v.Cc1.template cast<S>();
  if (has_entries(v.ss.D)) v.ss.D.bottomRightCorner(nyc1, nuc1) = v.Dc11.template cast<S>();
  v.phi = phi;
  v.kind.resize(std::size_t(ns));
  for (Eigen::Index i = 0; i < ns; ++i) v.kind[std::size_t(i)] = kind(i);
  assemble_vehicle_plant(v, pss);

  // names
  if (Eigen::Index(pss.state_names.size()) == v.nxp) v.ss.state_names = pss.state_names;
  else
    for (Eigen::Index i = 0; i < v.nxp; ++i) v.ss.state_names.push_back(indexed("xp", i));
  for (Eigen::Index i = 0; i < v.nxc; ++i)
    v.ss.state_names.push_back(Eigen::Index(control.state_names.size()) == v.nxc
                                   ? control.state_names[std::size_t(i)]
                                   : indexed("xc", i));
  for (Eigen::Index i : v.up1) v.ss.input_names.push_back(pin[std::size_t(i)]);
  for (Eigen::Index i : v.uc1) v.ss.input_names.push_back(cin[std::size_t(i)]);
  for (Eigen::Index i : v.yp1) v.ss.output_names.push_back(pout[std::size_t(i)]);
  for (Eigen::Index i : v.yc1) v.ss.output_names.push_back(cout[std::size_t(i)]);
  return v;
}

}  // namespace detail

/// \brief Connects the augmented plant (4.14)-(4.15) and the control system
/// (4.24) through fixed connections, Eqs. (4.26)-(4.29), and the gust terms (7.8).
///
/// Each connection {from, to} joins a plant sensor output to a control input
/// (I_cp) or a control output to a plant actuator input (I_pc). All other
/// actuator inputs, sensor outputs and control ports form the gain loop u_v, y_v
/// (plant ports first, in their original order); `options.outputs` keeps only some
/// of those outputs. The gust inputs of the plant stay exogenous (Bw, Cw). A sensor
/// that drives several control inputs drives a splitting junction of the control system.
/// \throws ase::invalid_input for an unknown or ambiguous name, a plant-plant or
///         control-control connection, a port used twice, a gust input as target, or an
///         output selection that names no open output.
template <class S, int NH, int NC, int NA, int NG, int NS>
Vehicle<S> gain_open_vehicle(const AugmentedPlant<S, NH, NC, NA, NG, NS>& plant,
                             const StateSpaceX<double>& control,
                             const std::vector<Connection>& fixed, const VehicleOptions& options = {}) {
  return detail::make_vehicle<S>("ase::statespace::gain_open_vehicle", plant.ss, plant.ae.phi, plant.ae.kind, plant.nh(),
                                 plant.ae.ss.states(), plant.nc(), plant.ng(), 0, control, fixed, options);
}

/// \brief The gain-open vehicle of an aeroelastic plant without actuators (4.5): the
/// control system reads sensors (fixed connections sensor -> control input only); the
/// plant inputs [δ; δ̇; δ̈] (3 n_c, prescribed surface motions) stay inputs u_v, with
/// the accelerometers' feed-through from them (4.8) passed through the control system:
/// B_v = [B_p1; B_c2 D_p2], D_v = [D_p11; D_c12 D_p21]. Same options and checks as the
/// augmented-plant overload; a connection to a plant input is refused.
template <class S, int NH, int NC, int NA, int NG, int NS>
Vehicle<S> gain_open_vehicle(const AeroelasticPlant<S, NH, NC, NA, NG, NS>& plant,
                             const StateSpaceX<double>& control,
                             const std::vector<Connection>& fixed, const VehicleOptions& options = {}) {
  return detail::make_vehicle<S>("ase::statespace::gain_open_vehicle", plant.ss, plant.phi, plant.kind, plant.nh,
                                 plant.ss.states(), 3 * plant.nc, plant.ng, 3 * plant.nc, control, fixed,
                                 options);
}

/// \brief After a design change: the same vehicle with the plant blocks of
/// (4.29) recomputed from a new augmented plant; control blocks are reused.
/// \throws ase::invalid_input if the new plant's sizes differ.
template <class S, int NH, int NC, int NA, int NG, int NS>
Vehicle<S> update_plant(const Vehicle<S>& vehicle,
                        const AugmentedPlant<S, NH, NC, NA, NG, NS>& plant) {
  ASE_THROW_UNLESS(vehicle.nu_ae == 0 && plant.ss.states() == vehicle.nxp && plant.nc() == vehicle.nc &&
                       plant.ng() == vehicle.ng && plant.ss.outputs() == Eigen::Index(vehicle.kind.size()),
                   "ase::statespace::update_plant: argument 'plant' must have the vehicle's sizes ("
                       << vehicle.nxp << " states, " << vehicle.nc << " actuators, "
                       << vehicle.kind.size() << " sensors"
                       << (vehicle.nu_ae > 0 ? ", a plant without actuators" : "") << "); found "
                       << plant.ss.states() << ", " << plant.nc() << ", " << plant.ss.outputs());
  Vehicle<S> v = vehicle;
  v.phi = plant.ae.phi;
  detail::assemble_vehicle_plant(v, plant.ss);
  return v;
}

/// \brief update_plant() for a vehicle on an aeroelastic plant without actuators.
template <class S, int NH, int NC, int NA, int NG, int NS>
Vehicle<S> update_plant(const Vehicle<S>& vehicle, const AeroelasticPlant<S, NH, NC, NA, NG, NS>& plant) {
  ASE_THROW_UNLESS(vehicle.nu_ae == 3 * plant.nc && plant.ss.states() == vehicle.nxp &&
                       3 * plant.nc == vehicle.nc && plant.ng == vehicle.ng &&
                       plant.ss.outputs() == Eigen::Index(vehicle.kind.size()),
                   "ase::statespace::update_plant: argument 'plant' must have the vehicle's sizes ("
                       << vehicle.nxp << " states, " << vehicle.nc << " command inputs, "
                       << vehicle.kind.size() << " sensors, no actuators); found " << plant.ss.states() << ", "
                       << 3 * plant.nc << ", " << plant.ss.outputs());
  Vehicle<S> v = vehicle;
  v.phi = plant.phi;
  detail::assemble_vehicle_plant(v, plant.ss);
  return v;
}

/// \brief Well-posedness threshold of the closed loop (4.33): the loop u = G y is
/// ill posed when the relative reciprocal condition estimate of L = I - D G (below)
/// is at or below it.
///
/// The test: ρ = rcond₁(L) · ‖L‖₁ / (1 + ‖D G‖₁) = 1 / (‖L⁻¹‖₁ (‖I‖₁ + ‖D G‖₁)), with
/// rcond₁(L) = 1/(‖L‖₁‖L⁻¹‖₁) estimated from the LU (Hager/Higham). Why this test:
/// (I - D G)⁻¹ exists exactly when the algebraic loop through the feed-through has a
/// unique solution (well-posedness), but exact singularity or a rank decision is
/// meaningless in floating point. L is formed by cancelling I against D G, so its
/// rounding error is ε (1 + ‖D G‖), and the solves L⁻¹C, L⁻¹D lose a relative
/// ε/ρ: ρ is the relative distance of L to singularity measured against the terms it
/// is made of. Plain rcond(L) would miss a cancelled loop: for one loop (SISO) it is 1
/// for any nonzero 1 - d g, even 1e-14. ρ is scale free, costs O(n_y²) after the LU
/// the solve needs, and at ρ <= 1e-12 the closed loop keeps at most ~4 significant
/// digits (ε/1e-12 ≈ 2e-4), so eigenvalues and margins from it are not trustworthy:
/// such a loop is reported ill_posed, never returned as a matrix. D G = I (feed-through
/// gain 1 on a unit feed-through) gives ρ = 0. Dual numbers are decided on their value
/// part, complex loops on the complex LU.
inline constexpr double closed_loop_rcond_tol = 1e-12;

/// \brief The well-posedness test of closed_loop() for one loop (SISO): the loop
/// 1 - d g is well posed iff ρ = |1 - d g| / (1 + |d g|) > rcond_tol, which is
/// closed_loop()'s ρ for a 1 x 1 loop (rcond of a scalar is 1). The SISO margin
/// paths call this instead of a threshold of their own, so a loop the kernel calls
/// ill_posed is ill_posed for the margins too. NaN is not well posed.
inline bool scalar_loop_well_posed(double dg, double rcond_tol = closed_loop_rcond_tol) {
  const double rho = std::abs(1.0 - dg) / (1.0 + std::abs(dg));
  return rho > rcond_tol;
}

/// \brief The closed loop (4.30)-(4.33) of a system x' = A x + B u, y = C x + D u
/// with the gain loop u = G y + r (positive feedback, Eq. 4.30), and the factors
/// its derivatives and the exogenous inputs/outputs (7.9) need.
///
/// With L = I - D G and K = G L⁻¹ = (I - G D)⁻¹ G:
/// Ā = A + B K C (4.33); from r to y: B̄ = B (I - G D)⁻¹, C̄ = L⁻¹ C, D̄ = L⁻¹ D,
/// i.e. Y(s) = (I - P(s) G)⁻¹ P(s) R(s) with P(s) = C (sI - A)⁻¹ B + D.
/// When status is ill_posed every result matrix is empty (0 x 0; G keeps the gain used)
/// and `message` says why.
/// \tparam Scalar double, std::complex<double> or ase::dual
template <class Scalar>
struct ClosedLoop {
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Mat A;    ///< Ā = A + B G (I - D G)⁻¹ C, Eq. (4.33)
  Mat Bt;   ///< B̄ = B (I - G D)⁻¹: input r at u; ∂Ā/∂G_ij = Bt.col(i) · Ct.row(j)
  Mat Ct;   ///< C̄ = (I - D G)⁻¹ C
  Mat Dt;   ///< D̄ = (I - D G)⁻¹ D
  Mat K;    ///< G (I - D G)⁻¹ = (I - G D)⁻¹ G, so Ā = A + B K C
  Mat BGL;  ///< B G (I - D G)⁻¹ = B K, the factor of Eq. (4.34)
  Mat Bw;   ///< B̄_vw = B_vw + B K C_Gv, Eq. (7.9) (vehicle overload; else empty)
  Mat G;    ///< the gain matrix used
  Status status = Status::ok;  ///< ok, or ill_posed (rcond <= closed_loop_rcond_tol): matrices empty
  double rcond = 1.0;  ///< relative reciprocal condition estimate of I - D G (closed_loop_rcond_tol; 1 for no loop)
  std::string message;         ///< why, when status != ok

  /// Well posed (status ok).
  bool ok() const noexcept { return status == Status::ok; }
};

namespace detail {

/// Scalar of a closed loop: a complex gain makes the loop complex (Eq. 6.29); a
/// real (double) system takes the gain's scalar (dual gains); otherwise the system's.
template <class SA, class SG>
using loop_scalar_t =
    std::conditional_t<is_complex_v<SG> && !is_complex_v<SA>, SG,
                       std::conditional_t<std::is_arithmetic_v<SA>, SG, SA>>;

/// rcond of an LU in any scalar (complex pivots by modulus, duals by value); 0 for a
/// zero or non-finite pivot.
template <class LU>
double loop_lu_rcond(const LU& lu) {
  using std::abs;
  using std::isfinite;
  const Eigen::Index n = lu.matrixLU().rows();
  if (n == 0) return 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = double(abs(value_of(lu.matrixLU()(i, i))));
    if (d == 0.0 || !isfinite(d)) return 0.0;
  }
  const double r = double(value_of(lu.rcond()));
  return isfinite(r) ? r : 0.0;
}

/// ‖M‖₁ (largest column sum of |entries|, duals by value) of any scalar matrix.
template <class Mat>
double loop_norm1(const Mat& m) {
  using std::abs;
  double best = 0.0;
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    double col = 0.0;
    for (Eigen::Index i = 0; i < m.rows(); ++i) col += double(abs(value_of(m(i, j))));
    best = col > best ? col : best;
  }
  return best;
}

}  // namespace detail

/// \brief The closed-loop kernel of Eq. (4.33): closes u = G y on (A, B, C, D).
///
/// The one implementation of (4.33) in the library: the vehicle overload below,
/// margins::closed_loop_matrix / open_loop, flutter::closed_loop_matrix and the `ase`
/// program call it. Well-posedness: closed_loop_rcond_tol.
/// \param A n x n, \param B n x n_u, \param C n_y x n, \param D n_y x n_u, \param G n_u x n_y
/// (any scalars: the result scalar is detail::loop_scalar_t of A's and G's)
/// \param rcond_tol ill_posed when rcond(I - D G) <= rcond_tol
/// \throws ase::invalid_input for inconsistent shapes or a non-finite G
template <class DA, class DB, class DC, class DD, class DG>
ClosedLoop<detail::loop_scalar_t<typename DA::Scalar, typename DG::Scalar>> closed_loop(
    const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
    const Eigen::MatrixBase<DD>& D, const Eigen::MatrixBase<DG>& G,
    double rcond_tol = closed_loop_rcond_tol) {
  using R = detail::loop_scalar_t<typename DA::Scalar, typename DG::Scalar>;
  using M = typename ClosedLoop<R>::Mat;
  constexpr const char* where = "ase::statespace::closed_loop";
  validate::square(where, "A", A);
  const Eigen::Index n = A.rows(), nu = B.cols(), ny = C.rows();
  validate::shape(where, "B", B, n, -1);
  validate::shape(where, "C", C, -1, n);
  validate::shape(where, "D", D, ny, nu);
  validate::shape(where, "G", G, nu, ny);
  validate::finite(where, "G", G);
  ClosedLoop<R> cl;
  cl.G = G.derived().template cast<R>();
  const M Dr = D.derived().template cast<R>();
  const M Cr = C.derived().template cast<R>();
  if (nu == 0 || ny == 0) {  // no loop: L = I
    cl.Ct = Cr;
    cl.Dt = Dr;
  } else {
    const M DGr = Dr * cl.G;
    const M L = M::Identity(ny, ny) - DGr;
    // rcond(L) relative to the terms I and D G it is formed from (closed_loop_rcond_tol)
    const double rel = detail::loop_norm1(L) / (1.0 + detail::loop_norm1(DGr));
    if constexpr (linalg::detail::is_plain_dual<R>::value) {
      // one LU of the value part decides and solves (derivatives by one more solve)
      const linalg::DualPartialPivLU<typename R::value_type, R::directions> lu(L);
      cl.rcond = lu.status() == Status::ok ? double(lu.rcond()) * rel : 0.0;
      if (cl.rcond > rcond_tol) {
        if (n > 0) cl.Ct = lu.solve(Cr);
        else cl.Ct.resize(ny, 0);
        cl.Dt = lu.solve(Dr);
      }
    } else {
      const Eigen::PartialPivLU<M> lu(L);
      cl.rcond = detail::loop_lu_rcond(lu) * rel;
      if (cl.rcond > rcond_tol) {
        if (n > 0) cl.Ct = lu.solve(Cr);
        else cl.Ct.resize(ny, 0);
        cl.Dt = lu.solve(Dr);
      }
    }
    if (!(cl.rcond > rcond_tol)) {
      std::ostringstream os;
      os << where << ": the loop u = G y is ill posed: I - D G is singular to working precision "
         << "(relative reciprocal condition estimate " << cl.rcond << " <= " << rcond_tol
         << ", Eq. 4.33)";
      cl.status = Status::ill_posed;
      cl.message = os.str();
      cl.Ct.resize(0, 0);
      cl.Dt.resize(0, 0);
      return cl;
    }
  }
  const M Br = B.derived().template cast<R>();
  // push-through: (I - G D)^-1 = I + G L^-1 D, L^-1 = I + L^-1 D G
  const M GDt = cl.G * cl.Dt;                   // G L^-1 D (n_u x n_u)
  cl.K = cl.G + GDt * cl.G;                     // G L^-1
  cl.Bt = Br + Br * GDt;                        // B (I - G D)^-1
  cl.BGL = cl.Bt * cl.G;                        // B G (I - D G)^-1
  cl.A = A.derived().template cast<R>() + Br * (cl.G * cl.Ct);
  return cl;
}

/// \brief ∂K for K = G (I - D G)⁻¹ of a closed loop: with L = I - D G,
/// ∂K = (I - G D)⁻¹ ∂G (I - D G)⁻¹ + K ∂D K = (I + G D̄) ∂G (I + D̄ G) + K ∂D K.
/// \param dD ∂D (n_y x n_u, or empty = 0), \param dG ∂G (n_u x n_y, or empty = 0)
template <class S, class DD, class DG>
typename ClosedLoop<S>::Mat closed_loop_gain_factor_derivative(const ClosedLoop<S>& cl,
                                                               const Eigen::MatrixBase<DD>& dD,
                                                               const Eigen::MatrixBase<DG>& dG) {
  using M = typename ClosedLoop<S>::Mat;
  constexpr const char* where = "ase::statespace::closed_loop_gain_factor_derivative";
  ASE_THROW_UNLESS(cl.ok(), where << ": argument 'cl' must be well posed; found status "
                                  << to_string(cl.status));
  const Eigen::Index nu = cl.K.rows(), ny = cl.K.cols();
  M dK = M::Zero(nu, ny);
  if (dD.size() > 0) {
    validate::shape(where, "dD", dD, ny, nu);
    dK += cl.K * (dD.derived().template cast<S>() * cl.K);
  }
  if (dG.size() > 0) {
    validate::shape(where, "dG", dG, nu, ny);
    const M left = M::Identity(nu, nu) + cl.G * cl.Dt;   // (I - G D)^-1
    const M right = M::Identity(ny, ny) + cl.Dt * cl.G;  // (I - D G)^-1
    dK += left * (dG.derived().template cast<S>() * right);
  }
  return dK;
}

/// \brief ∂Ā of Eq. (4.33) in one direction: with K C = G C̄,
/// ∂Ā = ∂A + ∂B (K C) + B K (∂C + ∂D K C) + B̄ ∂G C̄.
/// Empty ∂B, ∂C, ∂D, ∂G mean zero (a structural design variable moves A_v and C_v only,
/// Eq. 4.34: ∂Ā = ∂A + B K ∂C; a gain ∂G = e_i e_jᵀ gives B̄ e_i e_jᵀ C̄).
template <class S, class DA, class DB, class DC, class DD, class DG>
typename ClosedLoop<S>::Mat closed_loop_matrix_derivative(
    const ClosedLoop<S>& cl, const Eigen::MatrixBase<DA>& dA, const Eigen::MatrixBase<DB>& dB,
    const Eigen::MatrixBase<DC>& dC, const Eigen::MatrixBase<DD>& dD,
    const Eigen::MatrixBase<DG>& dG) {
  using M = typename ClosedLoop<S>::Mat;
  constexpr const char* where = "ase::statespace::closed_loop_matrix_derivative";
  ASE_THROW_UNLESS(cl.ok(), where << ": argument 'cl' must be well posed; found status "
                                  << to_string(cl.status));
  const Eigen::Index n = cl.A.rows(), nu = cl.K.rows(), ny = cl.K.cols();
  validate::shape(where, "dA", dA, n, n);
  M out = dA.derived().template cast<S>();
  const bool need_kc = dB.size() > 0 || dD.size() > 0;
  const M KC = need_kc ? M(cl.G * cl.Ct) : M();
  if (dB.size() > 0) {
    validate::shape(where, "dB", dB, n, nu);
    out += dB.derived().template cast<S>() * KC;
  }
  if (dC.size() > 0 || dD.size() > 0) {
    M dCe = dC.size() > 0 ? M(dC.derived().template cast<S>()) : M(M::Zero(ny, n));
    if (dC.size() > 0) validate::shape(where, "dC", dC, ny, n);
    if (dD.size() > 0) {
      validate::shape(where, "dD", dD, ny, nu);
      dCe += dD.derived().template cast<S>() * KC;
    }
    out += cl.BGL * dCe;
  }
  if (dG.size() > 0) {
    validate::shape(where, "dG", dG, nu, ny);
    out += cl.Bt * (dG.derived().template cast<S>() * cl.Ct);
  }
  return out;
}

/// \brief Closes the variable-gain loop u_v = G_v y_v (positive feedback, Eq. 4.30)
/// of a vehicle: the kernel above on (A_v, B_v, C_v, D_v), plus the closed-loop gust
/// input B̄_vw = B_vw + B_v G_v (I - D_v G_v)⁻¹ C_Gv of Eq. (7.9).
/// \param Gv gain matrix, vehicle.inputs() x vehicle.outputs() (double or the vehicle's scalar)
/// \param rcond_tol threshold on the reciprocal condition of I - D_v G_v (closed_loop_rcond_tol)
/// \throws ase::invalid_input if Gv has the wrong shape or non-finite entries
template <class S, class Derived>
ClosedLoop<S> closed_loop(const Vehicle<S>& vehicle, const Eigen::MatrixBase<Derived>& Gv,
                          double rcond_tol = closed_loop_rcond_tol) {
  constexpr const char* where = "ase::statespace::closed_loop";
  validate::shape(where, "Gv", Gv, vehicle.inputs(), vehicle.outputs());
  validate::finite(where, "Gv", Gv);
  using Mat = typename ClosedLoop<S>::Mat;
  ClosedLoop<S> cl = closed_loop(vehicle.ss.A, vehicle.ss.B, vehicle.ss.C, vehicle.ss.D,
                                 Mat(Gv.template cast<S>()), rcond_tol);
  if (cl.ok()) cl.Bw = vehicle.Bw + cl.BGL * vehicle.Cw;
  return cl;
}

/// \brief ∂Ā_v/∂G_ij = B_v (I - G_v D_v)⁻¹ e_i e_jᵀ (I - D_v G_v)⁻¹ C_v: the
/// derivative of (4.33) with respect to one entry of the gain matrix (chapter 6);
/// closed_loop_matrix_derivative with ∂G = e_i e_jᵀ.
template <class S>
typename ClosedLoop<S>::Mat closed_loop_gain_derivative(const ClosedLoop<S>& cl, Eigen::Index i,
                                                        Eigen::Index j) {
  ASE_THROW_UNLESS(cl.status == Status::ok, "ase::statespace::closed_loop_gain_derivative: argument 'cl' "
                                            "must be well posed; found status "
                                                << to_string(cl.status));
  validate::index("ase::statespace::closed_loop_gain_derivative", "i", i, cl.G.rows());
  validate::index("ase::statespace::closed_loop_gain_derivative", "j", j, cl.G.cols());
  return cl.Bt.col(i) * cl.Ct.row(j);
}

}  // namespace ase::statespace
