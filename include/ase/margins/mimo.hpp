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
#include "ase/core/dependent.hpp"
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
};

/// \brief Guaranteed margins implied by a singular-value bound (inverting (6.36)/(6.37)).
struct GuaranteedMargins {
  double gm_upper_db = 0;  ///< guaranteed upper gain margin [dB] (+inf if unbounded)
  double gm_lower_db = 0;  ///< guaranteed lower gain margin [dB] (-inf if unbounded)
  double pm_deg = 0;       ///< guaranteed phase margin, +- [deg]
};

/// \brief From \f$ \alpha = \underline\sigma(I - L) \f$: Eq. (6.36) inverted.
inline GuaranteedMargins margins_from_return_difference(double alpha) {
  GuaranteedMargins g;
  const double inf = std::numeric_limits<double>::infinity();
  g.gm_upper_db = alpha < 1 ? -20 * std::log10(1 - alpha) : inf;
  g.gm_lower_db = -20 * std::log10(1 + alpha);
  g.pm_deg = alpha < 2 ? 2 * std::asin(alpha / 2) * 180 / constants<double>::pi() : 180.0;
  return g;
}
/// \brief From \f$ \beta = \underline\sigma(I - L^{-1}) \f$: Eq. (6.37) inverted.
inline GuaranteedMargins margins_from_inverse_return_difference(double beta) {
  GuaranteedMargins g;
  const double inf = std::numeric_limits<double>::infinity();
  g.gm_upper_db = 20 * std::log10(1 + beta);
  g.gm_lower_db = beta < 1 ? 20 * std::log10(1 - beta) : -inf;
  g.pm_deg = beta < 2 ? 2 * std::asin(beta / 2) * 180 / constants<double>::pi() : 180.0;
  return g;
}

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
template <class Defer = void>
bool loop_matrix(const MimoResponse& P, const ase::detail::dependent<Defer, Eigen::MatrixXd>& D,
                 const ase::detail::dependent<Defer, Eigen::MatrixXd>& G,
                 LoopPoint pt, double w, Eigen::MatrixXcd& L) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  MatrixXcd Pw;
  if (std::isinf(w)) {
    Pw = D.template cast<std::complex<double>>();
  } else if (!P.evaluate(w, Pw)) {
    return false;
  }
  L = pt == LoopPoint::input ? MatrixXcd(G.template cast<std::complex<double>>() * Pw)
                             : MatrixXcd(Pw * G.template cast<std::complex<double>>());
  return true;
}

/// sigma_min of H (and its singular vectors) for H = I - L or I - L^{-1}.
/// Both matrices are square, so the one-sided Jacobi SVD needs no QR preconditioner
/// (JacobiSVD runs it only for rectangular input: same results, fewer kernels).
template <class Defer = void>
bool sigma_of(const ase::detail::dependent<Defer, Eigen::MatrixXcd>& L, ReturnMatrix which,
              double& sigma,
              Eigen::VectorXcd* u = nullptr, Eigen::VectorXcd* v = nullptr) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using Svd = Eigen::JacobiSVD<MatrixXcd, Eigen::NoQRPreconditioner>;
  const Index m = L.rows();
  const MatrixXcd I = MatrixXcd::Identity(m, m);
  if (m == 0) {
    sigma = std::numeric_limits<double>::infinity();
    return true;
  }
  const unsigned opts = (u || v) ? (Eigen::ComputeFullU | Eigen::ComputeFullV) : 0u;
  if (which == ReturnMatrix::return_difference) {
    Svd svd(I - L, opts);
    sigma = svd.singularValues()(m - 1);
    if (u) *u = svd.matrixU().col(m - 1);
    if (v) *v = svd.matrixV().col(m - 1);
    return std::isfinite(sigma);
  }
  // I - L^{-1} = -(L (I - L)^{-1})^{-1}: its smallest singular value is 1 / sigma_max(Tc)
  const Eigen::PartialPivLU<MatrixXcd> lu((I - L).transpose());
  const MatrixXcd Tc = lu.solve(L.transpose()).transpose();  // L (I - L)^{-1}
  Svd svd(Tc, opts);
  const double smax = svd.singularValues()(0);
  if (!std::isfinite(smax)) return false;
  sigma = smax > 0 ? 1 / smax : std::numeric_limits<double>::infinity();
  // Tc = U S V^*  =>  H = -V S^{-1} U^*: H U e0 = -V e0 / smax
  if (u) *u = -svd.matrixV().col(0);
  if (v) *v = svd.matrixU().col(0);
  return true;
}

template <class Defer = void>
SigmaMinimum minimize_sigma(const MimoResponse& P, const ase::detail::dependent<Defer,
                            Eigen::MatrixXd>& D,
                            const ase::detail::dependent<Defer, Eigen::MatrixXd>& G, LoopPoint pt,
                            ReturnMatrix which,
                            const ase::detail::dependent<Defer, Eigen::VectorXd>& grid,
                            const MimoOptions& opt) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  const double inf = std::numeric_limits<double>::infinity();
  const auto f = [&](double w) {
    MatrixXcd L;
    double s = inf;
    if (!loop_matrix(P, D, G, pt, w, L) || !sigma_of(L, which, s)) return inf;
    return s;
  };
  const Index N = grid.size();
  VectorXd s(N);
  for (Index k = 0; k < N; ++k) s(k) = f(grid(k));
  SigmaMinimum best;
  best.sigma = inf;
  best.omega = 0;
  const double s0 = f(0.0), sinf = f(inf);
  if (s0 < best.sigma) { best.sigma = s0; best.omega = 0; }
  if (sinf < best.sigma) { best.sigma = sinf; best.omega = inf; }
  bool all_converged = true;
  for (Index k = 0; k < N; ++k) {
    const bool left = k == 0 || s(k) <= s(k - 1), right = k == N - 1 || s(k) <= s(k + 1);
    if (!(left && right) || !std::isfinite(s(k))) continue;
    const double a = k == 0 ? 0.0 : grid(k - 1), b = k == N - 1 ? grid(k) * 2 : grid(k + 1);
    double fm = 0;
    bool conv = false;
    const double w = ase::brent_min(f, a, b, opt.rel_tol, opt.max_iter, fm, conv);
    if (fm < best.sigma) {
      best.sigma = fm;
      best.omega = w;
      all_converged = conv;
    }
  }
  MatrixXcd L;
  if (loop_matrix(P, D, G, pt, best.omega, L)) sigma_of(L, which, best.sigma, &best.u, &best.v);
  if (!all_converged) {
    best.status = Status::not_converged;
    best.message = "ase::margins: Brent's minimization of the singular value did not converge in "
                   "max_iter = " + std::to_string(opt.max_iter) + " iterations near omega = " +
                   std::to_string(best.omega);
  }
  return best;
}

inline GuaranteedMargins wider(const GuaranteedMargins& a, const GuaranteedMargins& b) {
  GuaranteedMargins g;
  g.gm_upper_db = std::max(a.gm_upper_db, b.gm_upper_db);
  g.gm_lower_db = std::min(a.gm_lower_db, b.gm_lower_db);
  g.pm_deg = std::max(a.pm_deg, b.pm_deg);
  return g;
}

}  // namespace detail

/// \brief Automatic search grid: log-spaced over the vehicle's eigenvalue magnitudes
/// (from /100 to *100) merged with each eigenvalue's |Im|.
template <class Defer = void>
Eigen::VectorXd mimo_default_grid(const Eigen::MatrixXd& A, Index points) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  double lo = 1e-2, hi = 1e2;
  std::vector<double> w;
  if (A.rows() > 0) {
    Eigen::EigenSolver<MatrixXd> es(A, false);
    double mn = std::numeric_limits<double>::infinity(), mx = 0;
    for (Index k = 0; k < es.eigenvalues().size(); ++k) {
      const double m = std::abs(es.eigenvalues()(k));
      if (m > 0) { mn = std::min(mn, m); mx = std::max(mx, m); }
      if (std::abs(es.eigenvalues()(k).imag()) > 0) w.push_back(std::abs(es.eigenvalues()(k).imag()));
    }
    if (mx > 0) { lo = mn / 100; hi = mx * 100; }
  }
  const VectorXd g = log_grid(lo, hi, std::max<Index>(points, 2));
  for (Index k = 0; k < g.size(); ++k) w.push_back(g(k));
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return Eigen::Map<const VectorXd>(w.data(), Index(w.size()));
}

/// \brief MIMO stability margins of the loop (4.30) at the plant input and output,
/// Eqs. (6.34)-(6.37).
/// \param vehicle gain-open vehicle (4.28); \param Gv gain matrix (4.30), n_u x n_y
/// \return status unstable when the nominal closed loop (4.33) is not Hurwitz.
template <class Defer = void>
MimoMargins mimo_margins(const StateSpace<double>& vehicle, const Eigen::MatrixXd& Gv,
                         const MimoOptions& opt = {}) {
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  const char* where = "ase::margins::mimo_margins";
  detail::validate_vehicle(where, vehicle);
  detail::validate_gain(where, vehicle, Gv);
  ASE_THROW_UNLESS(opt.rel_tol > 0 && opt.rel_tol < 1,
                   where << ": argument 'opt.rel_tol' must be in (0, 1); found " << opt.rel_tol);
  if (opt.omega.size()) {
    validate::finite(where, "opt.omega", opt.omega);
    validate::strictly_increasing(where, "opt.omega", opt.omega);
    ASE_THROW_UNLESS(opt.omega(0) > 0, where << ": argument 'opt.omega' must be positive; found "
                                             << opt.omega(0));
  }
  MimoMargins out;
  const auto cl = closed_loop_matrix(vehicle, Gv);
  if (cl.status != Status::ok) {
    out.status = cl.status;
    out.message = std::string(where) + ": I - D_v G_v is singular (Eq. (4.33))";
    return out;
  }
  out.closed_loop_abscissa = spectral_abscissa(cl.A);
  if (!(out.closed_loop_abscissa < 0)) {
    out.status = Status::unstable;
    out.message = std::string(where) +
                  ": the nominal closed loop is not asymptotically stable; margins are undefined";
    return out;
  }
  const VectorXd grid = opt.omega.size() ? opt.omega : mimo_default_grid(vehicle.A, opt.grid_points);
  const MimoResponse P(vehicle.A, vehicle.B, vehicle.C, vehicle.D);
  for (LoopPoint pt : {LoopPoint::input, LoopPoint::output}) {
    MimoPointMargins& m = pt == LoopPoint::input ? out.input : out.output;
    m.return_difference = detail::minimize_sigma(P, vehicle.D, Gv, pt, ReturnMatrix::return_difference, grid, opt);
    m.inverse_return_difference =
        detail::minimize_sigma(P, vehicle.D, Gv, pt, ReturnMatrix::inverse_return_difference, grid, opt);
    m.from_return_difference = margins_from_return_difference(m.return_difference.sigma);
    m.from_inverse_return_difference =
        margins_from_inverse_return_difference(m.inverse_return_difference.sigma);
    m.combined = detail::wider(m.from_return_difference, m.from_inverse_return_difference);
  }
  return out;
}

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
template <class Defer = void>
SigmaSensitivity sigma_sensitivity(const StateSpace<double>& vehicle, const Eigen::MatrixXd& Gv,
                                   const SigmaMinimum& at, LoopPoint pt, ReturnMatrix which,
                                   const std::vector<VehicleDerivative>& derivatives = {}) {
  using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
  using cd = std::complex<double>;
  const char* where = "ase::margins::sigma_sensitivity";
  detail::validate_vehicle(where, vehicle);
  detail::validate_gain(where, vehicle, Gv);
  detail::validate_derivs(where, vehicle, derivatives);
  const Index n = vehicle.A.rows(), nu = vehicle.B.cols(), ny = vehicle.C.rows();
  const Index m = pt == LoopPoint::input ? nu : ny;
  validate::size(where, "at.u", at.u.size(), m);
  validate::size(where, "at.v", at.v.size(), m);
  SigmaSensitivity out;
  out.dv = VectorXd::Zero(Index(derivatives.size()));
  out.dG = MatrixXd::Zero(nu, ny);
  const bool at_inf = std::isinf(at.omega);
  MatrixXcd RB, CR, P;
  if (at_inf) {
    RB = MatrixXcd::Zero(n, nu);
    CR = MatrixXcd::Zero(ny, n);
    P = vehicle.D.template cast<cd>();
  } else {
    MatrixXcd M = -vehicle.A.template cast<cd>();
    M.diagonal().array() += cd(0, at.omega);
    const Eigen::PartialPivLU<MatrixXcd> lu(M);
    RB = lu.solve(vehicle.B.template cast<cd>());
    const MatrixXcd CRt = lu.transpose().solve(vehicle.C.transpose().template cast<cd>());
    CR = CRt.transpose();
    P = vehicle.C.template cast<cd>() * RB + vehicle.D.template cast<cd>();
  }
  const MatrixXcd G = Gv.template cast<cd>();
  const MatrixXcd L = pt == LoopPoint::input ? MatrixXcd(G * P) : MatrixXcd(P * G);
  // u^* dH v for dH = -dL (return difference) or L^{-1} dL L^{-1} (inverse)
  VectorXcd a = at.u, b = at.v;  // so that u^* dH v = s * a^* dL b
  double s = -1;
  if (which == ReturnMatrix::inverse_return_difference) {
    const Eigen::PartialPivLU<MatrixXcd> lu(L);
    if (!(m == 0 || lu.rcond() > 1e3 * std::numeric_limits<double>::epsilon())) {
      out.status = Status::singular;
      out.message = "ase::margins: the loop matrix L is singular at the minimum (omega = " +
                    std::to_string(at.omega) + "): no sensitivity of the inverse return difference";
      return out;
    }
    const VectorXcd La = lu.adjoint().solve(at.u);  // L^{-*} u
    a = La;
    b = lu.solve(at.v);            // L^{-1} v
    s = 1;
  }
  // dL = dG P + G dP (input) or dP G + P dG (output)
  const auto dL_from_dP = [&](const MatrixXcd& dP) {
    return pt == LoopPoint::input ? MatrixXcd(G * dP) : MatrixXcd(dP * G);
  };
  for (std::size_t k = 0; k < derivatives.size(); ++k) {
    const VehicleDerivative& dv = derivatives[k];
    MatrixXcd dP = MatrixXcd::Zero(ny, nu);
    if (!at_inf) {
      if (dv.dC.size()) dP += dv.dC.template cast<cd>() * RB;
      if (dv.dA.size()) dP += CR * dv.dA.template cast<cd>() * RB;
      if (dv.dB.size()) dP += CR * dv.dB.template cast<cd>();
    }
    if (dv.dD.size()) dP += dv.dD.template cast<cd>();
    out.dv(Index(k)) = s * (a.adjoint() * dL_from_dP(dP) * b)(0).real();
  }
  for (Index q = 0; q < ny; ++q)
    for (Index p = 0; p < nu; ++p) {
      // dG = E_pq: input dL = E_pq P, output dL = P E_pq
      cd val;
      if (pt == LoopPoint::input)
        val = std::conj(a(p)) * (P.row(q) * b)(0);
      else
        val = (a.adjoint() * P.col(p))(0) * b(q);
      out.dG(p, q) = s * val.real();
    }
  return out;
}

/// \brief \f$ \underline\sigma \f$ at a fixed minimum in any scalar (double or ase::dual):
/// \f$ \mathrm{Re}(u^* H v) \f$ with H assembled in real arithmetic (real and imaginary
/// parts), which carries exact first derivatives at a simple minimum (the singular
/// vectors and the frequency are stationary). Used to check (6.38) with dual numbers.
/// \tparam S scalar; \tparam NX, NU, NY vehicle sizes; \tparam DG gain expression
template <class S, int NX, int NU, int NY, class DG>
S sigma_at(const StateSpace<S, NX, NU, NY>& vehicle, const Eigen::MatrixBase<DG>& Gv,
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

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#if ASE_INSTANTIATE_MARGINS_MIMO
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#ifdef ASE_INST_
namespace ase::margins {
ASE_INST_ MimoMargins mimo_margins<>(const StateSpace<double>&, const Eigen::MatrixXd&, const MimoOptions&);
ASE_INST_ SigmaSensitivity sigma_sensitivity<>(const StateSpace<double>&, const Eigen::MatrixXd&, const SigmaMinimum&, LoopPoint, ReturnMatrix, const std::vector<VehicleDerivative>&);
}  // namespace ase::margins
#undef ASE_INST_
#endif
