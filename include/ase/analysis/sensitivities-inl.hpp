#pragma once
/// \file sensitivities-inl.hpp
/// \brief Definitions of <ase/analysis/sensitivities.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/analysis/sensitivities.hpp"
#include "ase/linalg/eigen_solver.hpp"

namespace ase::analysis::detail {

ASE_INLINE Eigen::MatrixXd loop_matrix(const Problem& p, const modal::GeneralizedMatrices<double>& g,
                            const rfa::FitResult<double>& fit, double V, bool closed) {
  const FlightCondition fc = condition(p, V);
  if (!closed) return plant_at(p, g, fit, fc).ss.A;
  statespace::ClosedLoop<double> cl = vehicle_closed_loop(vehicle_at(p, g, fit, fc), p.gains, Eigen::Index(p.actuators.size()));
  return cl.ok() ? MatrixXd(std::move(cl.A)) : MatrixXd();
}

}  // namespace ase::analysis::detail

namespace ase::analysis {

ASE_INLINE Eigen::MatrixXd loop_matrix_derivative(const Problem& p, const rfa::FitResult<double>& fit, double V, bool closed,
                                       const DesignVariable& d) {
  const FlightCondition fc = condition(p, V);
  const statespace::AeroelasticPlant<double> pl = plant_at(p, p.structure, fit, fc);
  const Eigen::Index nh = pl.nh;
  const MatrixXd dK = d.dK.size() ? d.dK : MatrixXd::Zero(nh, nh);
  const MatrixXd dM = d.dM.size() ? d.dM : MatrixXd::Zero(nh, nh);
  const MatrixXd dAp2 = statespace::plant_derivative(pl, dK, dM, MatrixXd(), d.dB);
  if (!closed) {
    const Eigen::Index nx = pl.ss.A.rows();
    MatrixXd dA = MatrixXd::Zero(nx, nx);
    dA.middleRows(nh, nh) = dAp2.leftCols(nx);
    return dA;
  }
  // closed: the library's vehicle (on the augmented plant: gains need actuators), its
  // derivative (4.38) and the kernel's closed-loop derivative (4.34)
  ASE_THROW_UNLESS(p.gains.size() > 0 && !p.actuators.empty(),
                   "ase::analysis::loop_matrix_derivative: the closed loop needs 'problem.gains' and actuators; found "
                       << p.gains.rows() << " x " << p.gains.cols() << " gains, " << p.actuators.size() << " actuators");
  const statespace::Vehicle<double> v = problem_vehicle(p, statespace::augmented_plant(pl, p.actuators));
  const statespace::ClosedLoop<double> cl = statespace::closed_loop(v, p.gains);
  if (!cl.ok()) return MatrixXd();
  return statespace::closed_loop_derivative(cl, statespace::vehicle_derivative(v, dAp2)).dA;
}

ASE_INLINE std::optional<double> flutter_speed_derivative(const Problem& p, const rfa::FitResult<double>& fit,
                                               const flutter::Crossing& c, bool closed, const DesignVariable& d) {
  const double V = c.speed(), w = c.omega();
  if (!(V > 0) || !(w > 0)) return std::nullopt;
  const MatrixXd A = detail::loop_matrix(p, p.structure, fit, V, closed);
  if (A.size() == 0 || !A.allFinite()) return std::nullopt;
  ase::linalg::RealEigenSolver es;
  es.compute(A, false);
  if (es.info() != Eigen::Success) return std::nullopt;
  const VectorXcd ev = es.eigenvalues();
  Eigen::Index best = -1;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (ev(i).imag() > 0 && (best < 0 || std::abs(ev(i) - std::complex<double>(0.0, w)) <
                                             std::abs(ev(best) - std::complex<double>(0.0, w))))
      best = i;
  if (best < 0) return std::nullopt;
  const flutter::EigenPair pair = flutter::eigenvectors(A, ev(best), 0);
  if (pair.status != Status::ok) return std::nullopt;
  const double h = 1e-6 * V;
  const MatrixXd Ap = detail::loop_matrix(p, p.structure, fit, V + h, closed);
  const MatrixXd Am = detail::loop_matrix(p, p.structure, fit, V - h, closed);
  const MatrixXd dAv = loop_matrix_derivative(p, fit, V, closed, d);
  if (Ap.size() == 0 || Am.size() == 0 || dAv.size() == 0) return std::nullopt;
  const MatrixXd dAV = (Ap - Am) / (2.0 * h);
  const flutter::EigenvalueSensitivity s = flutter::eigenvalue_sensitivity(pair, {dAV, dAv});
  if (s.status != Status::ok || s.dlambda.size() != 2) return std::nullopt;
  const double den = s.dlambda(0).real();
  if (!(std::abs(den) > 0)) return std::nullopt;
  return detail::finite_or_empty(-s.dlambda(1).real() / den);
}

}  // namespace ase::analysis
