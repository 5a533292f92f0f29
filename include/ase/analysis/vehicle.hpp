#pragma once
/// \file vehicle.hpp
/// \brief The problem's plant (4.5), its control wiring (Sec. 4.3, (4.27)), the gain-open
/// vehicle (4.28)-(4.29) with its gust columns (7.8), the closed loop (4.33) and its flutter
/// sweep, and the vehicle the program exports (with the section-load rows (7.22)).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/analysis/problem.hpp"
#include "ase/flutter/boundary.hpp"
#include "ase/gust/response.hpp"
#include "ase/statespace/closed_loop.hpp"
#include "ase/statespace/control.hpp"
#include "ase/statespace/derivatives.hpp"
#include "ase/statespace/plant.hpp"

namespace ase::analysis {

/// \brief The open-loop plant (4.5) at `fc` on structure `g` with the problem's sensors.
ASE_INLINE statespace::AeroelasticPlant<double> plant_at(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                                  const rfa::FitResult<double>& fit, const FlightCondition& fc);

/// \brief The problem's control elements as the chapter-4 control system (Sec. 4.3) and
/// its fixed connections to the plant (4.27), what gain_open_vehicle() takes.
///
/// Each element is a MIMO element (4.19) of a ControlSystem; each sensor an element reads
/// drives a splitting junction (4.20) (D = a column of ones) whose outputs feed the element
/// inputs that name it, so one sensor may be read by several elements or twice by one; the
/// fixed connections join each such sensor to its junction. The gain-loop outputs y_v
/// (VehicleOptions::outputs) are the element outputs; without elements, every sensor.
/// Element and junction names inside the control system are `control#k` (problem.control[k])
/// and `sensor#r` (problem.sensors[r]): a model's element names need not be port names.
struct ControlWiring {
  statespace::StateSpaceX<double> control;      ///< ControlSystem::assemble(): states the elements' in order
  std::vector<statespace::Connection> fixed;    ///< sensor -> its splitting junction, in sensor order
  statespace::VehicleOptions options;           ///< y_v: the element outputs (unset: no elements)
};

/// \brief The ControlWiring of the problem (see there).
/// \throws ase::invalid_input naming `problem.control[k]` for inconsistent element matrices
///         or an input that names no sensor.
ASE_INLINE ControlWiring control_wiring(const Problem& p);

namespace detail {
// the problem's names on a vehicle: element outputs as in the model, element states <name>.x1, ...
inline void name_problem_vehicle(const Problem& p, statespace::Vehicle<double>& v) {
  if (p.control.empty()) return;
  const size_t np1 = v.yp1.size(), nxp = size_t(v.nxp);
  size_t o = np1, x = nxp;
  for (const statespace::ControlElement& e : p.control) {
    for (const std::string& n : e.outputs) v.ss.output_names[o++] = n;
    for (Eigen::Index q = 0; q < e.A.rows(); ++q) v.ss.state_names[x++] = e.name + ".x" + std::to_string(q + 1);
  }
}
}  // namespace detail

/// \brief The gain-open vehicle (4.28)-(4.29), (7.8) of the problem: gain_open_vehicle()
/// with the problem's ControlWiring on its augmented plant (inputs u_v the actuator
/// commands) or, for a problem without actuators, on its aeroelastic plant (inputs u_v the
/// surface motions [δ; δ̇; δ̈], none without control surfaces). States [plant; element
/// states in element order], outputs y_v the element outputs (or the sensors when there are
/// no elements, named as the model names them); the gust columns in Bw, Cw.
/// \tparam Plant AugmentedPlant<double> or AeroelasticPlant<double>
template <class Plant>
statespace::Vehicle<double> problem_vehicle(const Problem& p, const Plant& plant) {
  const ControlWiring w = control_wiring(p);
  statespace::Vehicle<double> v = statespace::gain_open_vehicle(plant, w.control, w.fixed, w.options);
  detail::name_problem_vehicle(p, v);
  return v;
}

namespace detail {
// [A, [Bu Bw]; C, [Du Dw]] with nu command columns; an empty Bu / Du stands for zeros
// (the command columns of a derivative that does not depend on the structure)
ASE_INLINE statespace::StateSpace<double> with_gust_columns(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                                     const Eigen::MatrixXd& Bw, const Eigen::MatrixXd& C,
                                     const Eigen::MatrixXd& Du, const Eigen::MatrixXd& Dw, Eigen::Index nu);
}  // namespace detail

/// \brief A vehicle as one system with its gust inputs: inputs [u_v; w_G; ẇ_G],
/// B = [B_v B_vw], D = [D_v C_Gv] (7.8).
ASE_INLINE statespace::StateSpace<double> vehicle_system(const statespace::Vehicle<double>& v);

/// \brief vehicle_system() of a vehicle derivative (statespace/derivatives.hpp): ∂A_v,
/// [∂B_v ∂B_vw], ∂C_v, [∂D_v ∂C_Gv] (∂B_v = ∂D_v = 0 on the augmented plant).
ASE_INLINE statespace::StateSpace<double> vehicle_system(const statespace::Vehicle<double>& v, const statespace::VehicleDerivative<double>& d);

/// \brief The plant's derivative as a system with the plant's inputs [commands; w_G; ẇ_G]
/// (the plant part of vehicle_derivative(): every sensor row).
ASE_INLINE statespace::StateSpace<double> plant_derivative_system(const statespace::Vehicle<double>& v, const statespace::VehicleDerivative<double>& d);

/// \brief The vehicle (plant + actuators (4.14) + control elements) at `fc` on structure
/// `g` as one system with its gust inputs: vehicle_system(problem_vehicle(...)).
ASE_INLINE statespace::StateSpace<double> vehicle_at(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                              const rfa::FitResult<double>& fit, const FlightCondition& fc);

/// \brief Positive-feedback closed loop (4.33) of a vehicle on its first nc inputs (the
/// actuator commands; the gust columns stay open): the library kernel ase::statespace::closed_loop,
/// status ill_posed (every matrix empty) when I - D G fails its well-posedness test.
ASE_INLINE statespace::ClosedLoop<double> vehicle_closed_loop(const statespace::StateSpace<double>& v, const Eigen::MatrixXd& G, Eigen::Index nc);

/// \brief The closed-loop flutter sweep: the vehicle `vehicle_at(fc)` closed by `gains` on
/// its first nc inputs at every sweep velocity. An ill-posed closed loop is never swept, nor
/// the open loop in its place: status ill_posed with the (lowest) velocity where the kernel
/// said so and its message, the sweep conditions, no roots and no crossings.
/// `vehicle_at` must be safe to call from several threads when options.threads > 1.
/// \param condition flight condition of a velocity; \param tick progress, once per evaluation
template <class VehicleAt, class Condition, class Tick>
flutter::FlutterSweep closed_loop_sweep(VehicleAt&& vehicle_at, const Eigen::MatrixXd& gains, Eigen::Index nc,
                                        flutter::SweepCase sc, Condition&& condition, Tick&& tick,
                                        const flutter::SweepOptions& options = {}) {
  sc.loop = flutter::Loop::closed;
  const VectorXd V = flutter::sweep_velocities(sc.velocities, sc.n_dev);
  double ill_at = 0.0;  // lowest velocity where the loop is ill posed (0: none)
  std::string why;
  std::mutex mutex;
  const statespace::ClosedLoop<double> cl0 = vehicle_closed_loop(vehicle_at(condition(V(0))), gains, nc);
  flutter::FlutterSweep out;
  if (!cl0.ok()) {
    ill_at = V(0);
    why = cl0.message;
  } else {
    const Eigen::Index n = cl0.A.rows();
    out = flutter::flutter_sweep(
        [&](const FlightCondition& fc) {
          tick();
          statespace::ClosedLoop<double> cl = vehicle_closed_loop(vehicle_at(fc), gains, nc);
          if (cl.ok()) return MatrixXd(std::move(cl.A));
          {
            std::lock_guard<std::mutex> lock(mutex);
            if (ill_at == 0.0 || fc.velocity < ill_at) {
              ill_at = fc.velocity;
              why = cl.message;
            }
          }
          // not finite: the sweep marks this point and does not eigen-solve it
          return MatrixXd(MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN()));
        },
        sc, options);
  }
  if (ill_at > 0.0) {
    flutter::FlutterSweep ill;
    ill.loop = flutter::Loop::closed;
    for (Eigen::Index k = 0; k < V.size(); ++k) ill.conditions.push_back(condition(V(k)));
    ill.status = Status::ill_posed;
    ill.message = "the closed loop is ill posed at V = " + detail::number(ill_at) + ", not swept: " + why;
    return ill;
  }
  return out;
}

/// \brief The vehicle at V with the section-load rows (7.22) the gust results report
/// appended to its outputs (w_G, w_G' are inputs here): what the program exports.
struct VehicleExport {
  statespace::StateSpace<double> vehicle;            ///< C, D: the rows the gains read, then the load rows
  std::vector<std::string> output_names;  ///< feedback outputs, then the loads
  Eigen::Index feedback_outputs = 0;
  Eigen::Index load_outputs = 0;
};

/// \brief The vehicle of the problem at velocity V with the section-load rows (7.22) the
/// gust results report (w_G, w_G' are inputs: x_1 = [x; inputs], A_1 = [A B; 0 0]).
ASE_INLINE VehicleExport vehicle_export(const Problem& p, const rfa::FitResult<double>& fit, double V);

}  // namespace ase::analysis

#if !ASE_COMPILED
#include "ase/analysis/vehicle-inl.hpp"
#endif
