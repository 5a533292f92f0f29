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
#include "ase/core/config.hpp"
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
ASE_INLINE std::complex<double> ytdax(const VehicleDerivative& dv, const Eigen::MatrixXcd& B,
                           const Eigen::MatrixXcd& C,
                           const Eigen::MatrixXcd& M,
                           const Eigen::VectorXcd& X,
                           const Eigen::VectorXcd& Y);

ASE_INLINE void validate_derivs(const char* where, const statespace::StateSpace<double>& v,
                     const std::vector<VehicleDerivative>& dv);

/// Eigen-sensitivity of a crossing: returns false when Y^T X or the denominator vanishes.
/// `mult` is the complex multiplier on G_v(i,j) that puts j omega on the closed loop;
/// `Nk` is Y^T (dA/d parameter) X of the margin parameter itself.
ASE_INLINE bool crossing_sensitivity(const statespace::StateSpace<double>& v, const Eigen::MatrixXd& G, Index i,
                          Index j, std::complex<double> mult, const Eigen::VectorXcd& X,
                          const Eigen::VectorXcd& Y,
                          std::complex<double> Nk,
                          const std::vector<VehicleDerivative>& dv, Eigen::VectorXd& out_v,
                          Eigen::MatrixXd& out_G);

}  // namespace detail

/// \brief Sensitivities of every crossing and of the four SISO margins (Eqs. (6.21)-(6.33)).
/// \param vehicle gain-open vehicle (4.28), double
/// \param Gv gain matrix (4.30); \param margins the result of siso_margins for this loop
/// \param derivatives one VehicleDerivative per structural design variable (may be empty)
/// \return per-crossing and per-margin derivatives; status copies the margins' status when
/// that is not ok (then nothing is computed).
ASE_INLINE SisoSensitivities siso_margin_sensitivities(const statespace::StateSpace<double>& vehicle,
                                            const Eigen::MatrixXd& Gv,
                                            const SisoMargins<double>& margins,
                                            const std::vector<VehicleDerivative>& derivatives = {});

}  // namespace ase::margins

#if !ASE_COMPILED
#include "ase/margins/siso_sensitivity-inl.hpp"
#endif
