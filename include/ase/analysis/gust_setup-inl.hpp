#pragma once
/// \file gust_setup-inl.hpp
/// \brief Definitions of <ase/analysis/gust_setup.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/analysis/gust_setup.hpp"

namespace ase::analysis {

ASE_INLINE GustLoop gust_loop(const GustPlantMatrices& m, const Eigen::MatrixXd& G, Eigen::Index nc) {
  GustLoop r;
  const Eigen::Index nw = m.B.cols() - nc;
  r.A = m.A;
  r.Bw = m.B.rightCols(nw);
  r.C = m.Cz;
  r.CG = m.Dz.rightCols(nw);
  if (G.size() == 0) return r;
  r.closed = true;
  r.loop = statespace::closed_loop(m.A, m.B.leftCols(nc), m.Cv, m.Dv.leftCols(nc), G);
  if (!r.loop.ok()) {  // never hand back the open loop in its place
    r.ill_posed = true;
    r.message = r.loop.message;
    r.A.resize(0, 0);
    r.Bw.resize(0, 0);
    r.C.resize(0, 0);
    r.CG.resize(0, 0);
    return r;
  }
  r.K = r.loop.K;
  const MatrixXd KC = r.K * m.Cv, KD = r.K * m.Dv.rightCols(nw);
  r.A = r.loop.A;
  r.Bw.noalias() += r.loop.BGL * m.Dv.rightCols(nw);
  r.C.noalias() += m.Dz.leftCols(nc) * KC;
  r.CG.noalias() += m.Dz.leftCols(nc) * KD;
  return r;
}

ASE_INLINE GustLoop gust_loop_derivative(const GustPlantMatrices& m, const GustLoop& loop, const GustPlantMatrices& d,
                              Eigen::Index nc) {
  GustLoop r;
  const Eigen::Index nw = m.B.cols() - nc;
  r.A = d.A;
  r.Bw = d.B.rightCols(nw);
  r.C = d.Cz;
  r.CG = d.Dz.rightCols(nw);
  if (!loop.closed) return r;
  const MatrixXd& K = loop.K;
  const MatrixXd dDc = d.Dv.leftCols(nc);
  const MatrixXd dK = statespace::closed_loop_gain_factor_derivative(loop.loop, dDc, MatrixXd());
  const MatrixXd Cv = m.Cv, Dw = m.Dv.rightCols(nw), dCv = d.Cv, dDw = d.Dv.rightCols(nw);
  const MatrixXd KC = K * Cv, KD = K * Dw;
  const MatrixXd dKC = dK * Cv + K * dCv, dKD = dK * Dw + K * dDw;
  r.A = statespace::closed_loop_matrix_derivative(loop.loop, d.A, MatrixXd(d.B.leftCols(nc)), dCv, dDc,
                                      MatrixXd());
  r.Bw.noalias() += d.B.leftCols(nc) * KD + m.B.leftCols(nc) * dKD;
  r.C.noalias() += d.Dz.leftCols(nc) * KC + m.Dz.leftCols(nc) * dKC;
  r.CG.noalias() += d.Dz.leftCols(nc) * KD + m.Dz.leftCols(nc) * dKD;
  r.closed = true;
  return r;
}

}  // namespace ase::analysis

namespace ase::analysis::detail {

ASE_INLINE GustSetup gust_setup(const Problem& p) {
  const GustRequest& gs = *p.gust;
  ASE_THROW_UNLESS(p.table.ng == 1, "model.gust: the gust analysis needs exactly one gust column in the "
                                    "aerodynamics (aero.ng = 1, or typical_section.gust = true); found ng = "
                                        << p.table.ng);
  {
    const char* where = "ase::analysis::analyze";
    const Eigen::Index nh = p.table.nh;
    std::vector<bool> seen(std::size_t(std::max<Eigen::Index>(nh, 0)), false);
    for (std::size_t i = 0; i < gs.delete_modes.size(); ++i) {
      const Eigen::Index m = gs.delete_modes[i];
      ASE_THROW_UNLESS(m >= 0 && m < nh, where << ": argument 'p.gust.delete_modes[" << i
                                               << "]' must be a mode index in [0, " << nh << "); found " << m);
      ASE_THROW_UNLESS(!seen[std::size_t(m)], where << ": argument 'p.gust.delete_modes[" << i << "]' = " << m
                                                    << " must not repeat an earlier entry");
      seen[std::size_t(m)] = true;
      // (7.23)-(7.24) delete the displacement of a mode that nothing depends on: no
      // structural stiffness and no aerodynamic stiffness (Re Q at the lowest tabulated k)
      const Eigen::MatrixXd& K = p.structure.Khh;
      const double ks = K.size() ? K.cwiseAbs().maxCoeff() : 0.0;
      if (K.rows() == nh && K.cols() == nh && ks > 0) {
        const double km = std::max(K.col(m).cwiseAbs().maxCoeff(), K.row(m).cwiseAbs().maxCoeff());
        ASE_THROW_UNLESS(km <= 1e-8 * ks, "model.gust.rigid_body.delete_modes[" << i << "] (" << where
                                              << ": argument 'p.gust.delete_modes[" << i << "]') = " << m
                                              << ": mode " << m << " has structural stiffness (largest |Khh| entry of "
                                                 "its row and column "
                                              << km << ", " << km / ks
                                              << " of the largest; at most 1e-8 for a rigid-body mode): only modes "
                                                 "without stiffness may be deleted (Eqs. 7.23-7.24)");
      }
      if (!p.table.Q.empty() && p.table.Q[0].rows() >= nh && p.table.Q[0].cols() >= nh) {
        const Eigen::MatrixXd q0 = p.table.Q[0].topLeftCorner(nh, nh).real();
        const double qs = q0.cwiseAbs().maxCoeff(), qm = q0.col(m).cwiseAbs().maxCoeff();
        ASE_THROW_UNLESS(!(qm > 1e-3 * qs), "model.gust.rigid_body.delete_modes[" << i << "] (" << where
                                                << ": argument 'p.gust.delete_modes[" << i << "]') = " << m
                                                << ": mode " << m << " has aerodynamic stiffness (largest |Re Q| of "
                                                   "its column at k = "
                                                << p.table.k(0) << ": " << qm << ", " << qm / qs
                                                << " of the largest; at most 1e-3 for a deleted mode): only modes "
                                                   "without stiffness may be deleted (Eqs. 7.23-7.24)");
      }
    }
    ASE_THROW_UNLESS(gs.zero_root_mode >= -1 && gs.zero_root_mode < nh,
                     where << ": argument 'p.gust.zero_root_mode' must be -1 (none) or a mode index in [0, " << nh
                           << "); found " << gs.zero_root_mode);
    ASE_THROW_UNLESS(gs.zero_root_mode < 0 || !seen[std::size_t(gs.zero_root_mode)],
                     where << ": argument 'p.gust.zero_root_mode' = " << gs.zero_root_mode
                           << " must not be one of p.gust.delete_modes (its displacement is the theta state kept)");
    ASE_THROW_UNLESS(std::isfinite(gs.zero_root_tol) && gs.zero_root_tol > 0,
                     where << ": argument 'p.gust.zero_root_tol' must be positive; found " << gs.zero_root_tol);
  }
  GustSetup u;
  u.kind = gs.filter;
  u.params.sigma = gs.sigma;
  u.params.scale_length = gs.scale_length;
  u.params.velocity = gs.velocity;
  u.params.lowpass = gs.lowpass;
  if (!(u.params.lowpass > 0)) {
    const double w = highest_natural_frequency(p.structure);
    // no elastic mode: fall back on the reduced frequency k = 10 at this speed
    u.params.lowpass = 10.0 * (w > 0 ? w : gs.velocity / p.table.semichord);
  }
  u.filter = gust::gust_filter(u.kind, u.params);
  auto pick = [&](const std::string& n) {
    for (size_t r = 0; r < p.sensors.size(); ++r)
      if (p.sensors[r].name == n) {
        u.sensor_rows.push_back(Eigen::Index(r));
        return;
      }
    Eigen::Index j = 0;
    for (const statespace::ControlElement& e : p.control)
      for (const std::string& o : e.outputs) {
        if (o == n) {
          u.control_rows.push_back(j);
          return;
        }
        ++j;
      }
  };
  if (gs.outputs.empty()) {
    for (const Sensor& s : p.sensors) pick(s.name);
    for (const statespace::ControlElement& e : p.control)
      for (const std::string& o : e.outputs) pick(o);
  } else {
    for (const std::string& n : gs.outputs) pick(n);
  }
  for (Eigen::Index r : u.sensor_rows) u.names.push_back(p.sensors[size_t(r)].name);
  {
    std::vector<std::string> cn;
    for (const statespace::ControlElement& e : p.control)
      for (const std::string& o : e.outputs) cn.push_back(o);
    for (Eigen::Index j : u.control_rows) u.names.push_back(cn[size_t(j)]);
  }
  u.loads = p.section_loads && p.table.nl > 0;
  if (u.loads)
    for (Eigen::Index l = 0; l < p.table.nl; ++l) {
      const size_t r = size_t(p.table.nh + l);
      u.names.push_back(r < p.table.row_names.size() ? p.table.row_names[r] : "load" + std::to_string(l));
    }
  return u;
}

ASE_INLINE void response_rows(const GustSetup& u, const statespace::StateSpace<double>& P, const statespace::StateSpace<double>& v, Eigen::MatrixXd& Cz,
                   Eigen::MatrixXd& Dz) {
  const Eigen::Index nz = Eigen::Index(u.sensor_rows.size() + u.control_rows.size());
  Cz.setZero(nz, v.A.rows());
  Dz.setZero(nz, v.B.cols());
  Eigen::Index k = 0;
  for (Eigen::Index r : u.sensor_rows) {
    Cz.row(k).head(P.A.rows()) = P.C.row(r);
    Dz.row(k++) = P.D.row(r);
  }
  for (Eigen::Index j : u.control_rows) {
    Cz.row(k) = v.C.row(j);
    Dz.row(k++) = v.D.row(j);
  }
}

ASE_INLINE GustEval gust_eval(const Problem& p, const rfa::FitResult<double>& f, const modal::GeneralizedMatrices<double>& g,
                   const GustSetup& u) {
  GustEval e;
  e.fc = condition(p, p.gust->velocity);
  e.plant = plant_at(p, g, f, e.fc);
  e.augmented = !p.actuators.empty();
  if (e.augmented) {
    const statespace::AugmentedPlant<double> a = statespace::augmented_plant(e.plant, p.actuators);
    e.P = a.ss;
    e.vehicle = problem_vehicle(p, a);
  } else {
    e.P = e.plant.ss;
    e.vehicle = problem_vehicle(p, e.plant);
  }
  e.v = vehicle_system(e.vehicle);
  e.ncu = e.v.B.cols() - 2;  // the last two inputs are w_G and its derivative
  e.m.A = e.v.A;
  e.m.B = e.v.B;
  e.m.Cv = e.v.C;
  e.m.Dv = e.v.D;
  response_rows(u, e.P, e.v, e.m.Cz, e.m.Dz);
  e.loop = gust_loop(e.m, p.gains, e.ncu);
  if (e.loop.ill_posed) {
    e.status = Status::ill_posed;
    e.message = "the closed loop is ill posed: " + e.loop.message;
    return e;
  }
  e.sys = gust::augment(e.loop.A, e.loop.Bw, e.loop.C, e.loop.CG, u.filter);
  if (u.loads) {
    gust::LoadLayout lay;
    const Eigen::Index nh = e.plant.nh;
    lay.xi = 0;
    lay.xi_dot = nh;
    lay.xa = 2 * nh;
    lay.delta = e.augmented && e.plant.nc > 0 ? e.plant.ss.states() : -1;
    lay.xg = e.v.A.rows();
    const MatrixXd L = gust::section_load_rows(f.approximation, g.MLh, g.MLc, e.fc.dynamic_pressure(),
                                                      e.fc.velocity, e.fc.semichord, lay, e.sys.A, u.filter.C);
    MatrixXd C(e.sys.C.rows() + L.rows(), e.sys.states());
    C << e.sys.C, L;
    e.sys.C = C;
  }
  e.sys.output_names = u.names;
  if (p.gust->reduces()) {
    e.red = gust::reduce(e.sys, rigid_body_reduction(*p.gust));
    e.reduced = true;
    if (e.red.status != Status::ok) {
      e.status = e.red.status;
      e.message = "the rigid-body reduction (7.23)-(7.24): " + e.red.message;
      return e;
    }
  }
  e.resp = gust::analyze(e.analysed());
  e.status = e.resp.status;
  e.message = e.resp.message;
  if (e.status == Status::unstable)
    e.message += p.gust->reduces()
                     ? " (after the rigid-body reduction 7.23-7.24: a closed loop unstable at this speed, or a "
                       "rigid-body zero root not removed, has no finite RMS)"
                     : " (no rigid-body reduction was requested, Eqs. 7.23-7.24: a model with rigid-body modes "
                       "needs gust.rigid_body, or the closed loop is unstable at this speed; no finite RMS)";
  return e;
}

ASE_INLINE void gust_system_derivative(const Problem& p, const rfa::FitResult<double>& f, const GustSetup& u, const GustEval& e,
                            const DesignVariable& d, Eigen::MatrixXd& dA1, Eigen::MatrixXd& dC1) {
  const Eigen::Index nh = e.plant.nh;
  const MatrixXd dK = d.dK.size() ? d.dK : MatrixXd::Zero(nh, nh);
  const MatrixXd dM = d.dM.size() ? d.dM : MatrixXd::Zero(nh, nh);
  const MatrixXd dAp2 = statespace::plant_derivative(e.plant, dK, dM, MatrixXd(), d.dB);
  // the library's vehicle derivative (4.36)-(4.38), (7.8), with the plant's (sensor rows)
  const statespace::VehicleDerivative<double> vd = statespace::vehicle_derivative(e.vehicle, dAp2);
  gust_system_derivative(f, u, e, vd, p.structure.MLh, MatrixXd(), dA1, dC1);
}

ASE_INLINE void gust_system_derivative(const rfa::FitResult<double>& f, const GustSetup& u, const GustEval& e,
                            const statespace::VehicleDerivative<double>& vd, const Eigen::MatrixXd& MLh,
                            const Eigen::MatrixXd& dMLh, Eigen::MatrixXd& dA1, Eigen::MatrixXd& dC1) {
  const Eigen::Index nh = e.plant.nh;
  const statespace::StateSpace<double> dP = plant_derivative_system(e.vehicle, vd);
  const statespace::StateSpace<double> dv = vehicle_system(e.vehicle, vd);
  GustPlantMatrices dm;
  dm.A = dv.A;
  dm.B = dv.B;
  dm.Cv = dv.C;
  dm.Dv = dv.D;
  response_rows(u, dP, dv, dm.Cz, dm.Dz);
  const GustLoop dl = gust_loop_derivative(e.m, e.loop, dm, e.ncu);
  const Eigen::Index n = e.v.A.rows(), n1 = e.sys.states(), nz = dl.C.rows();
  dA1.setZero(n1, n1);
  dA1.topLeftCorner(n, n) = dl.A;
  dA1.topRightCorner(n, n1 - n) = dl.Bw * u.filter.C;
  dC1.setZero(e.sys.outputs(), n1);
  dC1.topLeftCorner(nz, n) = dl.C;
  dC1.topRightCorner(nz, n1 - n) = dl.CG * u.filter.C;
  if (u.loads) {
    // (7.22): the load rows depend on the design through xi'' = A_1(xi' rows) x_1 and M_Lh
    const double q = e.fc.dynamic_pressure(), V = e.fc.velocity, bb = e.fc.semichord;
    const MatrixXd W = q * bb * bb / (V * V) * f.approximation.ALh(2) + MLh;
    dC1.bottomRows(e.sys.outputs() - nz) = -W * dA1.middleRows(nh, nh);
    if (dMLh.size()) dC1.bottomRows(e.sys.outputs() - nz) -= dMLh * e.sys.A.middleRows(nh, nh);
  }
}

}  // namespace ase::analysis::detail
