#pragma once
/// \file siso_sensitivity.hpp
/// \brief Analytic sensitivities of SISO gain and phase margins, Eqs. (6.21)-(6.33),
/// with respect to structural design variables (given \f$ \partial A_v/\partial v \f$,
/// \f$ \partial B_v/\partial v \f$, \f$ \partial C_v/\partial v \f$, \f$ \partial D_v/\partial v \f$)
/// and to every entry of \f$ G_v \f$.
///
/// At a phase crossover with \f$ k = GM = 1/T(j\omega) \f$ the matrix
/// \f$ A_{GM} = A_{oc} + \frac{k}{1 - d k} b c \f$ (6.24) has the eigenvalue
/// \f$ j\omega \f$; it is the closed loop (4.33) with \f$ G_v(i,j) \to k\,G_v(i,j) \f$, so
/// \f$ \partial A_{GM}/\partial v \f$ is the derivative of (4.33) at that gain (4.34),
/// extended to \f$ B_v \f$, \f$ D_v \f$ and \f$ G_v \f$:
/// \f$ d\bar A = dA + dB\,M C + B M\,dC + B\,dM\,C \f$ with \f$ M = G (I - D G)^{-1} \f$ and
/// \f$ dM = (I - G D)^{-1} dG (I - D G)^{-1} + M\,dD\,M \f$.
/// Keeping the eigenvalue on the imaginary axis, \f$ \mathrm{Re}\,d\lambda = 0 \f$, gives
/// \f$ \partial GM/\partial v = -\mathrm{Re}(Y^T A_{GM,v} X / Y^T X) / \mathrm{Re}(Y^T A_{GM,k} X / Y^T X) \f$.
/// Note the minus sign: it is printed in (6.30) but missing in (6.25) of the manual;
/// the tests confirm the signed form against dual numbers and central differences.
/// The eigenvectors (6.26)-(6.27) are \f$ X = (j\omega I - A_{oc})^{-1} b_{oc} \f$ and
/// \f$ Y^T = c_{oc} (j\omega I - A_{oc})^{-1} \f$ (a rank-one closed loop has them in closed form).
/// Phase margins use \f$ A_{PM} = A_{oc} + b c / (e^{j PM} - d) \f$ (6.29), (6.33) likewise.

#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/margins/frequency_response.hpp"
#include "ase/margins/open_loop.hpp"
#include "ase/margins/siso.hpp"

namespace ase::margins {

/// \brief Derivatives of the gain-open vehicle matrices (4.28) with respect to one
/// design variable. An empty (0 x 0) matrix stands for zero (e.g. only \f$ A_v \f$
/// and \f$ C_v \f$ depend on structural variables, Eq. (4.34)).
struct VehicleDerivative {
  Eigen::MatrixXd dA;  ///< \f$ \partial A_v / \partial v \f$
  Eigen::MatrixXd dB;  ///< \f$ \partial B_v / \partial v \f$
  Eigen::MatrixXd dC;  ///< \f$ \partial C_v / \partial v \f$
  Eigen::MatrixXd dD;  ///< \f$ \partial D_v / \partial v \f$
};

/// \brief Margin sensitivities: one entry per crossing of the SisoMargins they
/// belong to, plus the four margins (empty vectors/matrices when a margin does not exist).
///
/// Phase-crossover entries are derivatives of `gain_margin_db` (Eq. (6.21));
/// gain-crossover entries are derivatives of `phase_deg` (Eq. (6.30)).
/// `*_dG` matrices are n_u x n_y: entry (p, q) is the derivative with respect to \f$ G_v(p,q) \f$.
struct SisoSensitivities {
  Status status = Status::ok;  ///< not ok when the margins themselves are not ok
  std::string message;         ///< details
  std::vector<Eigen::VectorXd> phase_crossover_dv;  ///< d GM[dB] / dv per phase crossover
  std::vector<Eigen::MatrixXd> phase_crossover_dG;  ///< d GM[dB] / dG_v per phase crossover
  std::vector<Status> phase_crossover_status;       ///< singular: eigenvector pair degenerate
  std::vector<Eigen::VectorXd> gain_crossover_dv;   ///< d PM[deg] / dv per gain crossover
  std::vector<Eigen::MatrixXd> gain_crossover_dG;   ///< d PM[deg] / dG_v per gain crossover
  std::vector<Status> gain_crossover_status;        ///< degenerate at omega = infinity
  Eigen::VectorXd gm_upper_db_dv, gm_lower_db_dv, pm_upper_deg_dv, pm_lower_deg_dv;  ///< margins
  Eigen::MatrixXd gm_upper_db_dG, gm_lower_db_dG, pm_upper_deg_dG, pm_lower_deg_dG;  ///< margins
};

namespace detail {

/// Y^T dAbar X for one vehicle derivative at gain G (complex), Eq. (4.34) extended.
template <class Defer = void>
std::complex<double> ytdax(const VehicleDerivative& dv, const ase::detail::dependent<Defer,
                           Eigen::MatrixXcd>& B,
                           const ase::detail::dependent<Defer, Eigen::MatrixXcd>& C,
                           const ase::detail::dependent<Defer, Eigen::MatrixXcd>& M,
                           const ase::detail::dependent<Defer, Eigen::VectorXcd>& X,
                           const ase::detail::dependent<Defer, Eigen::VectorXcd>& Y) {
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using RowVectorXcd = ase::detail::dependent<Defer, Eigen::RowVectorXcd>;
  using cd = std::complex<double>;
  cd s = 0;
  const VectorXcd MCX = M * (C * X);                              // n_u
  const RowVectorXcd YBM = (Y.transpose() * B) * M;               // 1 x n_y
  if (dv.dA.size()) s += (Y.transpose() * dv.dA.template cast<cd>() * X)(0);
  if (dv.dB.size()) s += (Y.transpose() * dv.dB.template cast<cd>() * MCX)(0);
  if (dv.dC.size()) s += (YBM * dv.dC.template cast<cd>() * X)(0);
  if (dv.dD.size()) s += (YBM * dv.dD.template cast<cd>() * MCX)(0);
  return s;
}

template <class = void>
void validate_derivs(const char* where, const StateSpace<double>& v,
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

/// Eigen-sensitivity of a crossing: returns false when Y^T X or the denominator vanishes.
/// `mult` is the complex multiplier on G_v(i,j) that puts j omega on the closed loop;
/// `Nk` is Y^T (dA/d parameter) X of the margin parameter itself.
template <class Defer = void>
bool crossing_sensitivity(const StateSpace<double>& v, const ase::detail::dependent<Defer,
                          Eigen::MatrixXd>& G, Index i,
                          Index j, std::complex<double> mult, const ase::detail::dependent<Defer,
                          Eigen::VectorXcd>& X,
                          const ase::detail::dependent<Defer, Eigen::VectorXcd>& Y,
                          std::complex<double> Nk,
                          const std::vector<VehicleDerivative>& dv, Eigen::VectorXd& out_v,
                          Eigen::MatrixXd& out_G) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using RowVectorXcd = ase::detail::dependent<Defer, Eigen::RowVectorXcd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using cd = std::complex<double>;
  const Index nu = v.B.cols(), ny = v.C.rows();
  MatrixXcd Gm = G.template cast<cd>();
  Gm(i, j) *= mult;
  const MatrixXcd D = v.D.template cast<cd>();
  const MatrixXcd Wy = (MatrixXcd::Identity(ny, ny) - D * Gm).inverse();
  const MatrixXcd Wu = (MatrixXcd::Identity(nu, nu) - Gm * D).inverse();
  const MatrixXcd M = Gm * Wy;
  const MatrixXcd B = v.B.template cast<cd>(), C = v.C.template cast<cd>();
  const cd yx = (Y.transpose() * X)(0);
  const double den = (Nk / yx).real();
  if (!(std::abs(yx) > 0) || !(std::abs(den) > 0) || !std::isfinite(den)) return false;
  out_v.resize(Index(dv.size()));
  for (std::size_t k = 0; k < dv.size(); ++k)
    out_v(Index(k)) = -(ytdax(dv[k], B, C, M, X, Y) / yx).real() / den;
  // dAbar/dG_pq = B Wu E_pq Wy C (chain factor `mult` on the (i, j) entry)
  const RowVectorXcd a = Y.transpose() * B * Wu;  // 1 x n_u
  const VectorXcd b = Wy * (C * X);                 // n_y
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

/// \brief Sensitivities of every crossing and of the four SISO margins (Eqs. (6.21)-(6.33)).
/// \param vehicle gain-open vehicle (4.28), double
/// \param Gv gain matrix (4.30); \param margins the result of siso_margins for this loop
/// \param derivatives one VehicleDerivative per structural design variable (may be empty)
/// \return per-crossing and per-margin derivatives; status copies the margins' status when
/// that is not ok (then nothing is computed).
template <class Defer = void>
SisoSensitivities siso_margin_sensitivities(const StateSpace<double>& vehicle,
                                            const Eigen::MatrixXd& Gv,
                                            const SisoMargins<double>& margins,
                                            const std::vector<VehicleDerivative>& derivatives = {}) {
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using RowVectorXd = ase::detail::dependent<Defer, Eigen::RowVectorXd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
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
    VectorXd dv = VectorXd::Zero(nv);
    MatrixXd dG = MatrixXd::Zero(nu, ny);
    Status st = Status::ok;
    const double k = 1.0 / p.value;
    if (p.at_infinity) {
      // GM = 1/d_oc, d_oc = G_ij e_j^T W0 D e_i with W0 = (I - D G0)^{-1}
      MatrixXd G0 = Gv;
      G0(i, j) = 0;
      const MatrixXd W0 = (MatrixXd::Identity(ny, ny) - vehicle.D * G0).inverse();
      const RowVectorXd ejW = W0.row(j);
      const VectorXd rhs = G0 * W0 * vehicle.D.col(i) + VectorXd::Unit(nu, i);
      for (Index s = 0; s < nv; ++s) {
        const VehicleDerivative& D = derivatives[std::size_t(s)];
        const double dd = D.dD.size() ? Gv(i, j) * (ejW * D.dD * rhs)(0) : 0.0;
        dv(s) = -20.0 / ln10 * dd / d;
      }
      const RowVectorXd a = ejW * vehicle.D;  // (e_j^T W0 D)_p
      const VectorXd b = W0 * vehicle.D.col(i);
      for (Index q = 0; q < ny; ++q)
        for (Index pp = 0; pp < nu; ++pp) {
          const double dd = (pp == i && q == j) ? d / Gv(i, j) : Gv(i, j) * a(pp) * b(q);
          dG(pp, q) = -20.0 / ln10 * dd / d;
        }
    } else {
      VectorXcd X, Y;
      const double w = p.omega;
      if (!loop_eigenvectors(ol.A, ol.b, ol.c, w, X, Y)) {
        st = Status::singular;
      } else {
        // dA_GM/dk = b c / (1 - d k)^2   (6.28)
        const cd Nk = (Y.transpose() * ol.b.template cast<cd>())(0) * (ol.c.template cast<cd>() * X)(0) /
                      ((1 - d * k) * (1 - d * k));
        VectorXd kv;
        MatrixXd kG;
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
    VectorXd dv = VectorXd::Zero(nv);
    MatrixXd dG = MatrixXd::Zero(nu, ny);
    Status st = Status::ok;
    if (g.at_infinity) {
      st = Status::degenerate;  // |d| = 1 is not differentiable as a crossing
    } else {
      VectorXcd X, Y;
      const double phi = g.phase_deg / rad2deg;
      if (!loop_eigenvectors(ol.A, ol.b, ol.c, g.omega, X, Y)) {
        st = Status::singular;
      } else {
        const cd e = std::exp(cd(0, phi));
        // dA_PM/dPM = -j e^{jPM} / (e^{jPM} - d)^2 b c   (6.33)
        const cd Nk = cd(0, -1) * e / ((e - d) * (e - d)) *
                      (Y.transpose() * ol.b.template cast<cd>())(0) * (ol.c.template cast<cd>() * X)(0);
        VectorXd pv;
        MatrixXd pG;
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
  const auto pick = [](const auto& vs, int idx, VectorXd& o) {
    if (idx >= 0) o = vs[std::size_t(idx)];
  };
  const auto pickG = [](const auto& vs, int idx, MatrixXd& o) {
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
