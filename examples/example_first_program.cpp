// The README's first program: tabulated aerodynamics -> state-space flutter speed.
// Each module header compiles on its own; the double-precision code these calls need is
// compiled once, in the library behind ase::ase.
#include <ase/flutter/boundary.hpp>
#include <ase/flutter/k_method.hpp>
#include <ase/models/typical_section.hpp>
#include <ase/rfa/fitter.hpp>
#include <ase/statespace/plant.hpp>
#include <iostream>

int main() {
  // 2-DOF typical section, exact Theodorsen aerodynamics tabulated at 41 reduced frequencies
  const ase::models::TypicalSectionParams p;  // a=-0.2, x_a=0.1, mu=20, r_a^2=0.24, w_h/w_a=0.4
  const auto model = ase::models::typical_section(p, Eigen::VectorXd::LinSpaced(41, 0.0, 2.0));

  // minimum-state rational approximation (3.2) with 4 aerodynamic states
  Eigen::VectorXd roots(4);
  roots << -0.04, -0.15, -0.45, -1.3;
  const auto fit = ase::rfa::fit_minimum_state(model.table, roots);

  // flutter boundary of the state-space plant (4.5), with mode tracking
  ase::flutter::SweepCase sweep;
  sweep.velocities = Eigen::VectorXd::LinSpaced(11, 0.5, 3.0) * model.reference_speed;
  sweep.n_dev = 8;
  sweep.density = model.density;
  sweep.semichord = model.semichord;
  const auto ss = ase::flutter::flutter_sweep(
      [&](const ase::FlightCondition& fc) {
        return Eigen::MatrixXd(ase::statespace::aeroelastic_plant(model.structure, fit.approximation, fc).ss.A);
      },
      sweep);

  const auto exact = ase::flutter::k_method(model);  // k-method on the exact Q(ik)
  const auto& f = ss.crossings[size_t(ss.first())];
  std::cout << "state space U/(b w_a) = " << f.speed() / model.reference_speed
            << ", exact " << exact.speed / model.reference_speed << "\n";  // 2.18278 vs 2.18391
}
