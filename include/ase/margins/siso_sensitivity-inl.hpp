#pragma once
/// \file siso_sensitivity-inl.hpp
/// \brief Definitions of <ase/margins/siso_sensitivity.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/margins/siso_sensitivity.hpp"

namespace ase::margins {

namespace detail {

ASE_INLINE std::complex<double> ytdax(const VehicleDerivative& dv, const Eigen::MatrixXcd& B,
                           const Eigen::MatrixXcd& C,
                           const Eigen::MatrixXcd& M,
                           const Eigen::VectorXcd& X,
                           const Eigen::VectorXcd& Y) {
  using cd = std::complex<double>;
  cd s = 0;
  const Eigen::VectorXcd MCX = M * (C * X);                              // n_u
  const Eigen::RowVectorXcd YBM = (Y.transpose() * B) * M;               // 1 x n_y
  if (dv.dA.size()) s += (Y.transpose() * dv.dA.cast<cd>() * X)(0);
  if (dv.dB.size()) s += (Y.transpose() * dv.dB.cast<cd>() * MCX)(0);
  if (dv.dC.size()) s += (YBM * dv.dC.cast<cd>() * X)(0);
  if (dv.dD.size()) s += (YBM * dv.dD.cast<cd>() * MCX)(0);
  return s;
}

ASE_INLINE void validate_derivs(const char* where, const statespace::StateSpace<double>& v,
                     const std::vector<VehicleDerivative>& dv) {
  for (std::size_t k = 0; k < dv.size(); ++k) {
    const std::string p = "derivatives[" + std::to_string(k) + "].";
    if (dv[k].dA.size()) validate::shape(where, p + "dA", dv[k].dA, v.A.rows(), v.A.cols());
    if (dv[k].dB.size()) validate::shape(where, p + "dB", dv[k].dB, v.B.rows(), v.B.cols());
    if (dv[k].dC.size()) validate::shape(where, p + "dC", dv[k].dC, v.C.rows(), v.C.cols());
    if (dv[k].dD.size()) validate::shape(where, p + "dD", dv[k].dD, v.D.rows(), v.D.cols());
    if (dv[k].dA.size()) validate::finite(where, p + "dA", dv[k].dA);
    if (dv[k].dB.size()) validate::finite(where, p + "dB", dv[k].dB);
    if (dv[k].dC.size()) validate::finite(where, p + "dC", dv[k].dC);
    if (dv[k].dD.size()) validate::finite(where, p + "dD", dv[k].dD);
  }
}

ASE_INLINE bool crossing_sensitivity(const statespace::StateSpace<double>& v, const Eigen::MatrixXd& G, Index i,
                          Index j, std::complex<double> mult, const Eigen::VectorXcd& X,
                          const Eigen::VectorXcd& Y,
                          std::complex<double> Nk,
                          const std::vector<VehicleDerivative>& dv, Eigen::VectorXd& out_v,
                          Eigen::MatrixXd& out_G) {
  using cd = std::complex<double>;
  const Index nu = v.B.cols(), ny = v.C.rows();
  Eigen::MatrixXcd Gm = G.cast<cd>();
  Gm(i, j) *= mult;
  const Eigen::MatrixXcd D = v.D.cast<cd>();
  const Eigen::MatrixXcd Wy = (Eigen::MatrixXcd::Identity(ny, ny) - D * Gm).inverse();
  const Eigen::MatrixXcd Wu = (Eigen::MatrixXcd::Identity(nu, nu) - Gm * D).inverse();
  const Eigen::MatrixXcd M = Gm * Wy;
  const Eigen::MatrixXcd B = v.B.cast<cd>(), C = v.C.cast<cd>();
  const cd yx = (Y.transpose() * X)(0);
  const double den = (Nk / yx).real();
  if (!(std::abs(yx) > 0) || !(std::abs(den) > 0) || !std::isfinite(den)) return false;
  out_v.resize(Index(dv.size()));
  for (std::size_t k = 0; k < dv.size(); ++k)
    out_v(Index(k)) = -(ytdax(dv[k], B, C, M, X, Y) / yx).real() / den;
  // dAbar/dG_pq = B Wu E_pq Wy C (chain factor `mult` on the (i, j) entry)
  const Eigen::RowVectorXcd a = Y.transpose() * B * Wu;  // 1 x n_u
  const Eigen::VectorXcd b = Wy * (C * X);                 // n_y
  out_G.resize(nu, ny);
  for (Index q = 0; q < ny; ++q)
    for (Index p = 0; p < nu; ++p) {
      cd N = a(p) * b(q);
      if (p == i && q == j) N *= mult;
      out_G(p, q) = -(N / yx).real() / den;
    }
  return true;
}

}  // namespace detail

ASE_INLINE SisoSensitivities siso_margin_sensitivities(const statespace::StateSpace<double>& vehicle,
                                            const Eigen::MatrixXd& Gv,
                                            const SisoMargins<double>& margins,
                                            const std::vector<VehicleDerivative>& derivatives) {
  using cd = std::complex<double>;
  const char* where = "ase::margins::siso_margin_sensitivities";
  detail::validate_vehicle(where, vehicle);
  detail::validate_gain(where, vehicle, Gv);
  detail::validate_derivs(where, vehicle, derivatives);
  SisoSensitivities out;
  if (margins.status != Status::ok) {
    out.status = margins.status;
    out.message = margins.message;
    return out;
  }
  const Index i = margins.input, j = margins.output;
  const Index nu = vehicle.B.cols(), ny = vehicle.C.rows(), nv = Index(derivatives.size());
  const OpenLoop<double> ol = open_loop(vehicle, Gv, i, j);
  const double d = ol.d;
  const double ln10 = std::log(10.0), rad2deg = 180.0 / constants<double>::pi();

  // ---- gain margins (6.21)-(6.28) ----
  for (const PhaseCrossover<double>& p : margins.phase_crossovers) {
    Eigen::VectorXd dv = Eigen::VectorXd::Zero(nv);
    Eigen::MatrixXd dG = Eigen::MatrixXd::Zero(nu, ny);
    Status st = Status::ok;
    const double k = 1.0 / p.value;
    if (p.at_infinity) {
      // GM = 1/d_oc, d_oc = G_ij e_j^T W0 D e_i with W0 = (I - D G0)^{-1}
      Eigen::MatrixXd G0 = Gv;
      G0(i, j) = 0;
      const Eigen::MatrixXd W0 = (Eigen::MatrixXd::Identity(ny, ny) - vehicle.D * G0).inverse();
      const Eigen::RowVectorXd ejW = W0.row(j);
      const Eigen::VectorXd rhs = G0 * W0 * vehicle.D.col(i) + Eigen::VectorXd::Unit(nu, i);
      for (Index s = 0; s < nv; ++s) {
        const VehicleDerivative& D = derivatives[std::size_t(s)];
        const double dd = D.dD.size() ? Gv(i, j) * (ejW * D.dD * rhs)(0) : 0.0;
        dv(s) = -20.0 / ln10 * dd / d;
      }
      const Eigen::RowVectorXd a = ejW * vehicle.D;  // (e_j^T W0 D)_p
      const Eigen::VectorXd b = W0 * vehicle.D.col(i);
      for (Index q = 0; q < ny; ++q)
        for (Index pp = 0; pp < nu; ++pp) {
          const double dd = (pp == i && q == j) ? d / Gv(i, j) : Gv(i, j) * a(pp) * b(q);
          dG(pp, q) = -20.0 / ln10 * dd / d;
        }
    } else {
      Eigen::VectorXcd X, Y;
      const double w = p.omega;
      if (!loop_eigenvectors(ol.A, ol.b, ol.c, w, X, Y)) {
        st = Status::singular;
      } else {
        // dA_GM/dk = b c / (1 - d k)^2   (6.28)
        const cd Nk = (Y.transpose() * ol.b.cast<cd>())(0) * (ol.c.cast<cd>() * X)(0) /
                      ((1 - d * k) * (1 - d * k));
        Eigen::VectorXd kv;
        Eigen::MatrixXd kG;
        if (!detail::crossing_sensitivity(vehicle, Gv, i, j, cd(k), X, Y, Nk, derivatives, kv, kG)) {
          st = Status::singular;
        } else {
          dv = 20.0 / (ln10 * k) * kv;  // (6.21)
          dG = 20.0 / (ln10 * k) * kG;
        }
      }
    }
    out.phase_crossover_dv.push_back(dv);
    out.phase_crossover_dG.push_back(dG);
    out.phase_crossover_status.push_back(st);
  }

  // ---- phase margins (6.29)-(6.33) ----
  for (const GainCrossover<double>& g : margins.gain_crossovers) {
    Eigen::VectorXd dv = Eigen::VectorXd::Zero(nv);
    Eigen::MatrixXd dG = Eigen::MatrixXd::Zero(nu, ny);
    Status st = Status::ok;
    if (g.at_infinity) {
      st = Status::degenerate;  // |d| = 1 is not differentiable as a crossing
    } else {
      Eigen::VectorXcd X, Y;
      const double phi = g.phase_deg / rad2deg;
      if (!loop_eigenvectors(ol.A, ol.b, ol.c, g.omega, X, Y)) {
        st = Status::singular;
      } else {
        const cd e = std::exp(cd(0, phi));
        // dA_PM/dPM = -j e^{jPM} / (e^{jPM} - d)^2 b c   (6.33)
        const cd Nk = cd(0, -1) * e / ((e - d) * (e - d)) *
                      (Y.transpose() * ol.b.cast<cd>())(0) * (ol.c.cast<cd>() * X)(0);
        Eigen::VectorXd pv;
        Eigen::MatrixXd pG;
        if (!detail::crossing_sensitivity(vehicle, Gv, i, j, std::exp(cd(0, -phi)), X, Y, Nk,
                                          derivatives, pv, pG)) {
          st = Status::singular;
        } else {
          dv = rad2deg * pv;  // (6.30)
          dG = rad2deg * pG;
        }
      }
    }
    out.gain_crossover_dv.push_back(dv);
    out.gain_crossover_dG.push_back(dG);
    out.gain_crossover_status.push_back(st);
  }
  const auto pick = [](const auto& vs, int idx, Eigen::VectorXd& o) {
    if (idx >= 0) o = vs[std::size_t(idx)];
  };
  const auto pickG = [](const auto& vs, int idx, Eigen::MatrixXd& o) {
    if (idx >= 0) o = vs[std::size_t(idx)];
  };
  pick(out.phase_crossover_dv, margins.gm_upper_index, out.gm_upper_db_dv);
  pick(out.phase_crossover_dv, margins.gm_lower_index, out.gm_lower_db_dv);
  pick(out.gain_crossover_dv, margins.pm_upper_index, out.pm_upper_deg_dv);
  pick(out.gain_crossover_dv, margins.pm_lower_index, out.pm_lower_deg_dv);
  pickG(out.phase_crossover_dG, margins.gm_upper_index, out.gm_upper_db_dG);
  pickG(out.phase_crossover_dG, margins.gm_lower_index, out.gm_lower_db_dG);
  pickG(out.gain_crossover_dG, margins.pm_upper_index, out.pm_upper_deg_dG);
  pickG(out.gain_crossover_dG, margins.pm_lower_index, out.pm_lower_deg_dG);
  for (Status s : out.phase_crossover_status)
    if (s == Status::singular) out.status = Status::singular;
  for (Status s : out.gain_crossover_status)
    if (s == Status::singular) out.status = Status::singular;
  if (out.status != Status::ok)
    out.message = "ase::margins::siso_margin_sensitivities: a crossing eigenvector pair is "
                  "singular (Y^T X = 0 or a pole on the axis); its entries are zero";
  return out;
}

}  // namespace ase::margins
