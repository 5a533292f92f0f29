#pragma once
/// \file vehicle-inl.hpp
/// \brief Definitions of <ase/analysis/vehicle.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/analysis/vehicle.hpp"

namespace ase::analysis {

ASE_INLINE statespace::AeroelasticPlant<double> plant_at(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                                  const rfa::FitResult<double>& fit, const FlightCondition& fc) {
  return statespace::aeroelastic_plant(g, fit.approximation, fc, p.sensors);
}

ASE_INLINE ControlWiring control_wiring(const Problem& p) {
  constexpr const char* where = "ase::analysis::control_wiring";
  ControlWiring w;
  if (p.control.empty()) return w;
  statespace::ControlSystem cs;
  std::vector<std::vector<std::string>> readers(p.sensors.size());  // element inputs per sensor
  std::vector<std::string> outputs;
  for (size_t k = 0; k < p.control.size(); ++k) {
    const statespace::ControlElement& e = p.control[k];
    const std::string arg = "problem.control[" + std::to_string(k) + "]";
    const Eigen::Index nx = e.A.rows(), ni = Eigen::Index(e.inputs.size()), no = Eigen::Index(e.outputs.size());
    ASE_THROW_UNLESS(e.A.cols() == nx && e.B.rows() == nx && e.B.cols() == ni && e.C.rows() == no &&
                         e.C.cols() == nx && e.D.rows() == no && e.D.cols() == ni,
                     where << ": argument '" << arg << "' ('" << e.name << "') must have A n x n, B n x "
                           << ni << " (one column per input), C " << no << " x n (one row per output), D "
                           << no << " x " << ni << "; found A " << e.A.rows() << " x " << e.A.cols() << ", B "
                           << e.B.rows() << " x " << e.B.cols() << ", C " << e.C.rows() << " x " << e.C.cols()
                           << ", D " << e.D.rows() << " x " << e.D.cols());
    const std::string name = "control#" + std::to_string(k);
    statespace::StateSpaceX<double> s;
    s.A = e.A;
    s.B = e.B;
    s.C = e.C;
    s.D = e.D;
    for (Eigen::Index q = 0; q < ni; ++q) s.input_names.push_back("u" + std::to_string(q));
    for (Eigen::Index o = 0; o < no; ++o) s.output_names.push_back("y" + std::to_string(o));
    cs.add_state_space(name, s);
    for (Eigen::Index q = 0; q < ni; ++q) {
      const std::string& sensor = e.inputs[size_t(q)];
      size_t r = 0;
      while (r < p.sensors.size() && p.sensors[r].name != sensor) ++r;
      ASE_THROW_UNLESS(r < p.sensors.size(), where << ": argument '" << arg << ".inputs[" << q
                                                   << "]' must name a sensor; found '" << sensor << "'");
      readers[r].push_back(name + ".u" + std::to_string(q));
    }
    for (Eigen::Index o = 0; o < no; ++o) outputs.push_back(name + ".y" + std::to_string(o));
  }
  for (size_t r = 0; r < p.sensors.size(); ++r) {
    const size_t n = readers[r].size();
    if (n == 0) continue;
    const std::string split = "sensor#" + std::to_string(r);
    cs.add_junction(split, VectorXd::Ones(Eigen::Index(n)));
    for (size_t i = 0; i < n; ++i) cs.connect(n == 1 ? split + ".y" : split + ".y" + std::to_string(i), readers[r][i]);
    // the plant's output name of sensor r (aeroelastic_plant names an unnamed sensor y[r])
    const std::string from = p.sensors[r].name.empty() ? ase::statespace::detail::indexed("y", Eigen::Index(r)) : p.sensors[r].name;
    w.fixed.push_back({from, split + ".u"});
  }
  w.control = cs.assemble();
  w.options.outputs = outputs;
  return w;
}

}  // namespace ase::analysis

namespace ase::analysis::detail {

ASE_INLINE statespace::StateSpace<double> with_gust_columns(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Bu,
                                     const Eigen::MatrixXd& Bw, const Eigen::MatrixXd& C,
                                     const Eigen::MatrixXd& Du, const Eigen::MatrixXd& Dw, Eigen::Index nu) {
  statespace::StateSpace<double> s;
  s.A = A;
  s.B.setZero(A.rows(), nu + Bw.cols());
  if (Bu.size() > 0) s.B.leftCols(nu) = Bu;
  if (Bw.size() > 0) s.B.rightCols(Bw.cols()) = Bw;
  s.C = C;
  s.D.setZero(C.rows(), nu + Dw.cols());
  if (Du.size() > 0) s.D.leftCols(nu) = Du;
  if (Dw.size() > 0) s.D.rightCols(Dw.cols()) = Dw;
  return s;
}

}  // namespace ase::analysis::detail

namespace ase::analysis {

ASE_INLINE statespace::StateSpace<double> vehicle_system(const statespace::Vehicle<double>& v) {
  statespace::StateSpace<double> s = detail::with_gust_columns(v.ss.A, v.ss.B, v.Bw, v.ss.C, v.ss.D, v.Cw, v.ss.B.cols());
  s.state_names = v.ss.state_names;
  s.input_names = v.ss.input_names;
  for (const std::string& n : v.gust_input_names) s.input_names.push_back(n);
  s.output_names = v.ss.output_names;
  return s;
}

ASE_INLINE statespace::StateSpace<double> vehicle_system(const statespace::Vehicle<double>& v, const statespace::VehicleDerivative<double>& d) {
  return detail::with_gust_columns(d.dA, d.dB, d.dBw, d.dC, d.dD, d.dCw, v.ss.B.cols());
}

ASE_INLINE statespace::StateSpace<double> plant_derivative_system(const statespace::Vehicle<double>& v, const statespace::VehicleDerivative<double>& d) {
  const statespace::PlantDerivative<double>& p = d.plant;
  return detail::with_gust_columns(p.dA, p.dB, p.dBw, p.dC, p.dD, p.dCw, v.nc);
}

ASE_INLINE statespace::StateSpace<double> vehicle_at(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                              const rfa::FitResult<double>& fit, const FlightCondition& fc) {
  const statespace::AeroelasticPlant<double> pl = plant_at(p, g, fit, fc);
  if (p.actuators.empty()) return vehicle_system(problem_vehicle(p, pl));
  return vehicle_system(problem_vehicle(p, statespace::augmented_plant(pl, p.actuators)));
}

ASE_INLINE statespace::ClosedLoop<double> vehicle_closed_loop(const statespace::StateSpace<double>& v, const Eigen::MatrixXd& G, Eigen::Index nc) {
  return statespace::closed_loop(v.A, v.B.leftCols(nc), v.C, v.D.leftCols(nc), G);
}

ASE_INLINE VehicleExport vehicle_export(const Problem& p, const rfa::FitResult<double>& fit, double V) {
  ASE_THROW_UNLESS(std::isfinite(V) && V > 0,
                   "ase::analysis::vehicle_export: argument 'V' must be a positive velocity; found " << V);
  const FlightCondition fc = condition(p, V);
  const statespace::StateSpace<double> v = vehicle_at(p, p.structure, fit, fc);
  VehicleExport out;
  out.output_names = v.output_names;
  MatrixXd CL(0, v.A.rows()), DL(0, v.B.cols());
  if (p.section_loads && p.table.nl > 0) {
    const statespace::AeroelasticPlant<double> pl = plant_at(p, p.structure, fit, fc);
    const Eigen::Index n = v.A.rows(), m = v.B.cols(), nh = pl.nh;
    MatrixXd Z = MatrixXd::Zero(n + m, n + m);
    Z.topLeftCorner(n, n) = v.A;
    Z.topRightCorner(n, m) = v.B;
    gust::LoadLayout lay;
    lay.xi = 0;
    lay.xi_dot = nh;
    lay.xa = 2 * nh;
    lay.delta = !p.actuators.empty() && pl.nc > 0 ? pl.ss.states() : -1;
    lay.xg = n + m - 2 * pl.ng;  // the last inputs are w_G, w_G' (ng = 1) or absent
    const MatrixXd Cg = pl.ng > 0 ? MatrixXd(MatrixXd::Identity(2, 2)) : MatrixXd();
    const MatrixXd L = gust::section_load_rows(fit.approximation, p.structure.MLh, p.structure.MLc,
                                                      fc.dynamic_pressure(), fc.velocity, fc.semichord, lay, Z, Cg);
    CL = L.leftCols(n);
    DL = L.rightCols(m);
    for (Eigen::Index l = 0; l < p.table.nl; ++l) {
      const size_t r = size_t(p.table.nh + l);
      out.output_names.push_back(r < p.table.row_names.size() ? p.table.row_names[r] : "load" + std::to_string(l));
    }
  }
  out.feedback_outputs = v.C.rows();
  out.load_outputs = CL.rows();
  out.vehicle = v;
  out.vehicle.C.resize(v.C.rows() + CL.rows(), v.A.rows());
  out.vehicle.D.resize(v.C.rows() + CL.rows(), v.B.cols());
  out.vehicle.C << v.C, CL;
  out.vehicle.D << v.D, DL;
  out.vehicle.output_names = out.output_names;
  return out;
}

}  // namespace ase::analysis
