#pragma once
/// \file mimo-inl.hpp
/// \brief Definitions of <ase/margins/mimo.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/margins/mimo.hpp"
#include "ase/linalg/eigen_solver.hpp"

namespace ase::margins {

namespace detail {

ASE_INLINE bool loop_matrix(const MimoResponse& P, const Eigen::MatrixXd& D,
                 const Eigen::MatrixXd& G,
                 LoopPoint pt, double w, Eigen::MatrixXcd& L) {
  Eigen::MatrixXcd Pw;
  if (std::isinf(w)) {
    Pw = D.cast<std::complex<double>>();
  } else if (!P.evaluate(w, Pw)) {
    return false;
  }
  L = pt == LoopPoint::input ? Eigen::MatrixXcd(G.cast<std::complex<double>>() * Pw)
                             : Eigen::MatrixXcd(Pw * G.cast<std::complex<double>>());
  return true;
}

ASE_INLINE bool sigma_of(const Eigen::MatrixXcd& L, ReturnMatrix which,
              double& sigma,
              Eigen::VectorXcd* u, Eigen::VectorXcd* v) {
  using Svd = Eigen::JacobiSVD<Eigen::MatrixXcd, Eigen::NoQRPreconditioner>;
  const Index m = L.rows();
  const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(m, m);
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
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu((I - L).transpose());
  const Eigen::MatrixXcd Tc = lu.solve(L.transpose()).transpose();  // L (I - L)^{-1}
  Svd svd(Tc, opts);
  const double smax = svd.singularValues()(0);
  if (!std::isfinite(smax)) return false;
  sigma = smax > 0 ? 1 / smax : std::numeric_limits<double>::infinity();
  // Tc = U S V^*  =>  H = -V S^{-1} U^*: H U e0 = -V e0 / smax
  if (u) *u = -svd.matrixV().col(0);
  if (v) *v = svd.matrixU().col(0);
  return true;
}

ASE_INLINE SigmaMinimum minimize_sigma(const MimoResponse& P, const Eigen::MatrixXd& D,
                            const Eigen::MatrixXd& G, LoopPoint pt,
                            ReturnMatrix which,
                            const Eigen::VectorXd& grid,
                            const MimoOptions& opt) {
  const double inf = std::numeric_limits<double>::infinity();
  const auto f = [&](double w) {
    Eigen::MatrixXcd L;
    double s = inf;
    if (!loop_matrix(P, D, G, pt, w, L) || !sigma_of(L, which, s)) return inf;
    return s;
  };
  const Index N = grid.size();
  Eigen::VectorXd s(N);
  for (Index k = 0; k < N; ++k) s(k) = f(grid(k));
  SigmaMinimum best;
  best.sigma = inf;
  best.omega = 0;
  const double s0 = f(0.0), sinf = f(inf);
  std::vector<std::pair<double, double>> minima = {{0.0, s0}, {inf, sinf}};  // (omega, sigma)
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
    minima.push_back({w, fm});
    if (fm < best.sigma) {
      best.sigma = fm;
      best.omega = w;
      all_converged = conv;
    }
  }
  // the runner-up: another minimum with a grid value above both between them (a ridge)
  for (const auto& m : minima) {
    if (!(m.second < best.runner_up)) continue;
    const double lo = std::min(m.first, best.omega), hi = std::max(m.first, best.omega);
    bool ridge = false;
    for (Index k = 0; k < N && !ridge; ++k)
      ridge = grid(k) > lo && grid(k) < hi && s(k) > std::max(m.second, best.sigma);
    if (ridge) {
      best.runner_up = m.second;
      best.runner_up_omega = m.first;
    }
  }
  Eigen::MatrixXcd L;
  if (loop_matrix(P, D, G, pt, best.omega, L)) sigma_of(L, which, best.sigma, &best.u, &best.v);
  if (!all_converged) {
    best.status = Status::not_converged;
    best.message = "ase::margins: Brent's minimization of the singular value did not converge in "
                   "max_iter = " + std::to_string(opt.max_iter) + " iterations near omega = " +
                   std::to_string(best.omega);
  }
  return best;
}

}  // namespace detail

ASE_INLINE Eigen::VectorXd mimo_default_grid(const Eigen::MatrixXd& A, Index points) {
  double lo = 1e-2, hi = 1e2;
  std::vector<double> w;
  if (A.rows() > 0) {
    ase::linalg::RealEigenSolver es;
    es.compute(A, false);
    double mn = std::numeric_limits<double>::infinity(), mx = 0;
    for (Index k = 0; k < es.eigenvalues().size(); ++k) {
      const double m = std::abs(es.eigenvalues()(k));
      if (m > 0) { mn = std::min(mn, m); mx = std::max(mx, m); }
      if (std::abs(es.eigenvalues()(k).imag()) > 0) w.push_back(std::abs(es.eigenvalues()(k).imag()));
    }
    if (mx > 0) { lo = mn / 100; hi = mx * 100; }
  }
  const Eigen::VectorXd g = log_grid(lo, hi, std::max<Index>(points, 2));
  for (Index k = 0; k < g.size(); ++k) w.push_back(g(k));
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return Eigen::Map<const Eigen::VectorXd>(w.data(), Index(w.size()));
}

ASE_INLINE detail::MimoSetup detail::mimo_setup(const statespace::StateSpace<double>& vehicle, const Eigen::MatrixXd& Gv,
                                                const MimoOptions& opt) {
  MimoSetup out;
  const auto cl = closed_loop_matrix(vehicle, Gv);
  if (cl.status != Status::ok) {
    out.status = cl.status;
    out.message = "I - D_v G_v is singular (Eq. (4.33))";
    return out;
  }
  out.closed_loop_abscissa = spectral_abscissa(cl.A);
  if (!(out.closed_loop_abscissa < 0)) {
    out.status = Status::unstable;
    out.message = "the nominal closed loop is not asymptotically stable; margins are undefined";
    return out;
  }
  out.grid = opt.omega.size() ? opt.omega : mimo_default_grid(vehicle.A, opt.grid_points);
  out.response = MimoResponse(vehicle.A, vehicle.B, vehicle.C, vehicle.D);
  return out;
}

ASE_INLINE MimoMargins mimo_margins(const statespace::StateSpace<double>& vehicle, const Eigen::MatrixXd& Gv,
                         const MimoOptions& opt) {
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
  const detail::MimoSetup setup = detail::mimo_setup(vehicle, Gv, opt);
  out.closed_loop_abscissa = setup.closed_loop_abscissa;
  if (setup.status != Status::ok) {
    out.status = setup.status;
    out.message = std::string(where) + ": " + setup.message;
    return out;
  }
  const Eigen::VectorXd& grid = setup.grid;
  const MimoResponse& P = setup.response;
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

ASE_INLINE SigmaSensitivity sigma_sensitivity(const statespace::StateSpace<double>& vehicle, const Eigen::MatrixXd& Gv,
                                   const SigmaMinimum& at, LoopPoint pt, ReturnMatrix which,
                                   const std::vector<VehicleDerivative>& derivatives) {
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
  out.dv = Eigen::VectorXd::Zero(Index(derivatives.size()));
  out.dG = Eigen::MatrixXd::Zero(nu, ny);
  const bool at_inf = std::isinf(at.omega);
  Eigen::MatrixXcd RB, CR, P;
  if (at_inf) {
    RB = Eigen::MatrixXcd::Zero(n, nu);
    CR = Eigen::MatrixXcd::Zero(ny, n);
    P = vehicle.D.cast<cd>();
  } else {
    Eigen::MatrixXcd M = -vehicle.A.cast<cd>();
    M.diagonal().array() += cd(0, at.omega);
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
    RB = lu.solve(vehicle.B.cast<cd>());
    const Eigen::MatrixXcd CRt = lu.transpose().solve(vehicle.C.transpose().cast<cd>());
    CR = CRt.transpose();
    P = vehicle.C.cast<cd>() * RB + vehicle.D.cast<cd>();
  }
  const Eigen::MatrixXcd G = Gv.cast<cd>();
  const Eigen::MatrixXcd L = pt == LoopPoint::input ? Eigen::MatrixXcd(G * P) : Eigen::MatrixXcd(P * G);
  // u^* dH v for dH = -dL (return difference) or L^{-1} dL L^{-1} (inverse)
  Eigen::VectorXcd a = at.u, b = at.v;  // so that u^* dH v = s * a^* dL b
  double s = -1;
  if (which == ReturnMatrix::inverse_return_difference) {
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(L);
    if (!(m == 0 || lu.rcond() > 1e3 * std::numeric_limits<double>::epsilon())) {
      out.status = Status::singular;
      out.message = "ase::margins: the loop matrix L is singular at the minimum (omega = " +
                    std::to_string(at.omega) + "): no sensitivity of the inverse return difference";
      return out;
    }
    const Eigen::VectorXcd La = lu.adjoint().solve(at.u);  // L^{-*} u
    a = La;
    b = lu.solve(at.v);            // L^{-1} v
    s = 1;
  }
  // dL = dG P + G dP (input) or dP G + P dG (output)
  const auto dL_from_dP = [&](const Eigen::MatrixXcd& dP) {
    return pt == LoopPoint::input ? Eigen::MatrixXcd(G * dP) : Eigen::MatrixXcd(dP * G);
  };
  for (std::size_t k = 0; k < derivatives.size(); ++k) {
    const VehicleDerivative& dv = derivatives[k];
    Eigen::MatrixXcd dP = Eigen::MatrixXcd::Zero(ny, nu);
    if (!at_inf) {
      if (dv.dC.size()) dP += dv.dC.cast<cd>() * RB;
      if (dv.dA.size()) dP += CR * dv.dA.cast<cd>() * RB;
      if (dv.dB.size()) dP += CR * dv.dB.cast<cd>();
    }
    if (dv.dD.size()) dP += dv.dD.cast<cd>();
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

}  // namespace ase::margins

namespace ase::margins {

ASE_INLINE GuaranteedMargins margins_from_return_difference(double alpha) {
  GuaranteedMargins g;
  const double inf = std::numeric_limits<double>::infinity();
  g.gm_upper_db = alpha < 1 ? -20 * std::log10(1 - alpha) : inf;
  g.gm_lower_db = -20 * std::log10(1 + alpha);
  g.pm_deg = alpha < 2 ? 2 * std::asin(alpha / 2) * 180 / constants<double>::pi() : 180.0;
  return g;
}

ASE_INLINE GuaranteedMargins margins_from_inverse_return_difference(double beta) {
  GuaranteedMargins g;
  const double inf = std::numeric_limits<double>::infinity();
  g.gm_upper_db = 20 * std::log10(1 + beta);
  g.gm_lower_db = beta < 1 ? 20 * std::log10(1 - beta) : -inf;
  g.pm_deg = beta < 2 ? 2 * std::asin(beta / 2) * 180 / constants<double>::pi() : 180.0;
  return g;
}
}  // namespace ase::margins
namespace ase::margins::detail {

ASE_INLINE GuaranteedMargins wider(const GuaranteedMargins& a, const GuaranteedMargins& b) {
  GuaranteedMargins g;
  g.gm_upper_db = std::max(a.gm_upper_db, b.gm_upper_db);
  g.gm_lower_db = std::min(a.gm_lower_db, b.gm_lower_db);
  g.pm_deg = std::max(a.pm_deg, b.pm_deg);
  return g;
}

}  // namespace ase::margins::detail
