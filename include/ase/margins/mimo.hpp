#pragma once
/// \file mimo.hpp
/// \brief MIMO stability margins, Eqs. (6.34)-(6.39): minimum singular values of the
/// return difference \f$ I - L \f$ and of \f$ I - L^{-1} \f$ over frequency, at the plant
/// input (\f$ L = G_v P_v \f$) and output (\f$ L = P_v G_v \f$), the guaranteed gain and
/// phase margins they imply, and their sensitivities (6.38).
///
/// Inverting (6.36) with \f$ \alpha = \underline\sigma(I - L) \f$: gain alone
/// (\f$ \phi = 0 \f$) is guaranteed for \f$ 1/(1+\alpha) < g < 1/(1-\alpha) \f$ and phase
/// alone (\f$ g = 1 \f$) for \f$ |\phi| < 2 \arcsin(\alpha/2) \f$. Inverting (6.37) with
/// \f$ \beta = \underline\sigma(I - L^{-1}) \f$: \f$ 1 - \beta < g < 1 + \beta \f$ and
/// \f$ |\phi| < 2 \arcsin(\beta/2) \f$. Both conditions are sufficient, so the
/// `combined` margins take the wider of the two.
///
/// \f$ \underline\sigma(I - L^{-1}) \f$ is evaluated as \f$ 1/\bar\sigma(L (I - L)^{-1}) \f$,
/// which stays finite where L is singular (e.g. at high frequency, where \f$ P_v \to D_v \f$).

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "ase/core/decompositions.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/minimize.hpp"
#include "ase/core/validate.hpp"
#include "ase/margins/frequency_response.hpp"
#include "ase/margins/open_loop.hpp"
#include "ase/margins/siso_sensitivity.hpp"

namespace ase::margins {

/// \brief Where the uncertainty of Fig. 6.2 enters: plant input (\f$ L = G_v P_v \f$)
/// or plant output (\f$ L = P_v G_v \f$).
enum class LoopPoint { input, output };
/// \brief Which matrix: \f$ I - L \f$ (Eq. (6.36)) or \f$ I - L^{-1} \f$ (Eq. (6.37)).
enum class ReturnMatrix { return_difference, inverse_return_difference };

/// \brief Options of mimo_margins.
struct MimoOptions {
  /// search grid [rad/s]; empty: automatic (log grid over the vehicle's eigenvalue
  /// magnitudes / 100 .. * 100, plus every eigenvalue's imaginary part)
  Eigen::VectorXd omega;
  Index grid_points = 300;  ///< points of the automatic log grid
  double rel_tol = 1e-10;   ///< frequency tolerance of the Brent refinement (relative)
  int max_iter = 200;       ///< Brent iterations per local minimum
};

/// \brief The minimum over frequency of one singular-value function.
struct SigmaMinimum {
  double omega = 0;   ///< minimizing frequency [rad/s] (+inf: the minimum is at P = D_v)
  double sigma = 0;   ///< \f$ \underline\sigma \f$ at omega
  Eigen::VectorXcd u; ///< left singular vector of H (unit): \f$ \underline\sigma = u^* H v \f$
  Eigen::VectorXcd v; ///< right singular vector of H (unit)
  Status status = Status::ok;  ///< not_converged, or singular (L not invertible, (6.37) only)
  std::string message;         ///< why, when status != ok
  /// The smallest σ of the other local minima, those separated from this one by a grid value
  /// above both (+inf: none). Close to `sigma`, the minimum switches frequency under a small
  /// change of the loop, and its derivative is one-sided there.
  double runner_up = std::numeric_limits<double>::infinity();
  double runner_up_omega = 0;  ///< the frequency of `runner_up` [rad/s] (+inf: P = D_v)
};

/// \brief Guaranteed margins implied by a singular-value bound (inverting (6.36)/(6.37)).
struct GuaranteedMargins {
  double gm_upper_db = 0;  ///< guaranteed upper gain margin [dB] (+inf if unbounded)
  double gm_lower_db = 0;  ///< guaranteed lower gain margin [dB] (-inf if unbounded)
  double pm_deg = 0;       ///< guaranteed phase margin, +- [deg]
};

/// \brief From \f$ \alpha = \underline\sigma(I - L) \f$: Eq. (6.36) inverted.
ASE_INLINE GuaranteedMargins margins_from_return_difference(double alpha);
/// \brief From \f$ \beta = \underline\sigma(I - L^{-1}) \f$: Eq. (6.37) inverted.
ASE_INLINE GuaranteedMargins margins_from_inverse_return_difference(double beta);

/// \brief MIMO margins at one loop point.
struct MimoPointMargins {
  SigmaMinimum return_difference;          ///< \f$ \min_\omega \underline\sigma(I - L) \f$
  SigmaMinimum inverse_return_difference;  ///< \f$ \min_\omega \underline\sigma(I - L^{-1}) \f$
  GuaranteedMargins from_return_difference;          ///< Eq. (6.36) inverted
  GuaranteedMargins from_inverse_return_difference;  ///< Eq. (6.37) inverted
  GuaranteedMargins combined;  ///< the wider of the two (each is sufficient)
};

/// \brief Result of mimo_margins.
struct MimoMargins {
  Status status = Status::ok;  ///< unstable / ill_posed: nothing computed
  std::string message;         ///< details
  double closed_loop_abscissa = 0;  ///< max Re of the nominal closed-loop eigenvalues
  MimoPointMargins input;   ///< uncertainty at the plant input (\f$ L = G_v P_v \f$)
  MimoPointMargins output;  ///< uncertainty at the plant output (\f$ L = P_v G_v \f$)
};

namespace detail {

/// Loop matrix at omega (omega = +inf: P = D).
ASE_INLINE bool loop_matrix(const MimoResponse& P, const Eigen::MatrixXd& D,
                 const Eigen::MatrixXd& G,
                 LoopPoint pt, double w, Eigen::MatrixXcd& L);

/// sigma_min of H (and its singular vectors) for H = I - L or I - L^{-1}.
/// Both matrices are square, so the one-sided Jacobi SVD needs no QR preconditioner
/// (JacobiSVD runs it only for rectangular input: same results, fewer kernels).
ASE_INLINE bool sigma_of(const Eigen::MatrixXcd& L, ReturnMatrix which,
              double& sigma,
              Eigen::VectorXcd* u = nullptr, Eigen::VectorXcd* v = nullptr);

ASE_INLINE SigmaMinimum minimize_sigma(const MimoResponse& P, const Eigen::MatrixXd& D,
                            const Eigen::MatrixXd& G, LoopPoint pt,
                            ReturnMatrix which,
                            const Eigen::VectorXd& grid,
                            const MimoOptions& opt);

/// What every singular-value minimum of one loop shares: the nominal closed-loop check
/// (4.33), the search grid and the frequency response (one Hessenberg reduction). Used by
/// mimo_margins and by the design loop's σ_min rows, which search only the minima they need.
struct MimoSetup {
  Status status = Status::ok;  ///< ill_posed / unstable: grid and response not set up
  std::string message;         ///< why, without the caller's name
  double closed_loop_abscissa = 0;  ///< max Re of the nominal closed-loop eigenvalues (when well posed)
  Eigen::VectorXd grid;        ///< opt.omega, or mimo_default_grid of the vehicle
  MimoResponse response;       ///< of the vehicle
};

/// The MimoSetup of `vehicle` closed by Gv with the grid of `opt` (inputs unchecked).
ASE_INLINE MimoSetup mimo_setup(const statespace::StateSpace<double>& vehicle, const Eigen::MatrixXd& Gv,
                                const MimoOptions& opt);

ASE_INLINE GuaranteedMargins wider(const GuaranteedMargins& a, const GuaranteedMargins& b);

}  // namespace detail

/// \brief Automatic search grid: log-spaced over the vehicle's eigenvalue magnitudes
/// (from /100 to *100) merged with each eigenvalue's |Im|.
ASE_INLINE Eigen::VectorXd mimo_default_grid(const Eigen::MatrixXd& A, Index points);

/// \brief MIMO stability margins of the loop (4.30) at the plant input and output,
/// Eqs. (6.34)-(6.37).
/// \param vehicle gain-open vehicle (4.28); \param Gv gain matrix (4.30), n_u x n_y
/// \return status unstable when the nominal closed loop (4.33) is not Hurwitz.
ASE_INLINE MimoMargins mimo_margins(const statespace::StateSpace<double>& vehicle, const Eigen::MatrixXd& Gv,
                         const MimoOptions& opt = {});

/// \brief Sensitivity of one singular-value minimum, Eq. (6.38):
/// \f$ \partial\underline\sigma/\partial p = \mathrm{Re}(u^* \, \partial H/\partial p \, v) \f$,
/// with \f$ H = I - G_v P_v \f$ (6.39) (or its output / inverse variants) and
/// \f$ \partial P_v = \partial C R B + C R\,\partial A\,R B + C R\,\partial B + \partial D \f$,
/// \f$ R = (j\omega I - A_v)^{-1} \f$. At an interior minimum \f$ \partial\underline\sigma/\partial\omega = 0 \f$,
/// so no frequency term enters.
struct SigmaSensitivity {
  Status status = Status::ok;  ///< singular when L is not invertible at the minimum ((6.37) only)
  std::string message;         ///< why, when status != ok
  Eigen::VectorXd dv;  ///< \f$ \partial\underline\sigma / \partial v \f$, one per VehicleDerivative
  Eigen::MatrixXd dG;  ///< \f$ \partial\underline\sigma / \partial G_v(p,q) \f$, n_u x n_y
};

/// \brief Eq. (6.38) for the minimum `at` of the chosen matrix at the chosen loop point.
ASE_INLINE SigmaSensitivity sigma_sensitivity(const statespace::StateSpace<double>& vehicle, const Eigen::MatrixXd& Gv,
                                   const SigmaMinimum& at, LoopPoint pt, ReturnMatrix which,
                                   const std::vector<VehicleDerivative>& derivatives = {});

/// \brief \f$ \underline\sigma \f$ at a fixed minimum in any scalar (double or ase::dual):
/// \f$ \mathrm{Re}(u^* H v) \f$ with H assembled in real arithmetic (real and imaginary
/// parts), which carries exact first derivatives at a simple minimum (the singular
/// vectors and the frequency are stationary). Used to check (6.38) with dual numbers.
/// \tparam S scalar; \tparam NX, NU, NY vehicle sizes; \tparam DG gain expression
template <class S, int NX, int NU, int NY, class DG>
S sigma_at(const statespace::StateSpace<S, NX, NU, NY>& vehicle, const Eigen::MatrixBase<DG>& Gv,
           const SigmaMinimum& at, LoopPoint pt, ReturnMatrix which) {
  using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using V = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Index n = vehicle.A.rows(), nu = vehicle.B.cols(), ny = vehicle.C.rows();
  M Pr = vehicle.D.template cast<S>(), Pi = M::Zero(ny, nu);
  if (!std::isinf(at.omega) && n > 0) {
    M K = M::Zero(2 * n, 2 * n);
    K.topLeftCorner(n, n) = -vehicle.A.template cast<S>();
    K.bottomRightCorner(n, n) = -vehicle.A.template cast<S>();
    for (Index k = 0; k < n; ++k) {
      K(k, n + k) = S(-at.omega);
      K(n + k, k) = S(at.omega);
    }
    M rhs = M::Zero(2 * n, nu);
    rhs.topRows(n) = vehicle.B.template cast<S>();
    const M X = Eigen::PartialPivLU<M>(K).solve(rhs);
    Pr += vehicle.C.template cast<S>() * X.topRows(n);
    Pi += vehicle.C.template cast<S>() * X.bottomRows(n);
  }
  const M G = Gv.template cast<S>();
  const Index m = pt == LoopPoint::input ? nu : ny;
  M Lr = pt == LoopPoint::input ? M(G * Pr) : M(Pr * G);
  M Li = pt == LoopPoint::input ? M(G * Pi) : M(Pi * G);
  M Hr, Hi;
  if (which == ReturnMatrix::return_difference) {
    Hr = M::Identity(m, m) - Lr;
    Hi = -Li;
  } else {
    M Z(2 * m, 2 * m);  // complex L as a real 2m x 2m matrix
    Z << Lr, -Li, Li, Lr;
    const M Zi = Eigen::PartialPivLU<M>(Z).inverse();
    Hr = M::Identity(m, m) - Zi.topLeftCorner(m, m);
    Hi = -Zi.bottomLeftCorner(m, m);
  }
  S s = S(0);
  for (Index c = 0; c < m; ++c)
    for (Index r = 0; r < m; ++r) {
      const std::complex<double> w = std::conj(at.u(r)) * at.v(c);
      s += S(w.real()) * Hr(r, c) - S(w.imag()) * Hi(r, c);
    }
  (void)sizeof(V);
  return s;
}

}  // namespace ase::margins


#if !ASE_COMPILED
#include "ase/margins/mimo-inl.hpp"
#endif
