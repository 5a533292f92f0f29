#pragma once
/// \file response-inl.hpp
/// \brief Definitions of <ase/gust/response.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/gust/response.hpp"

namespace ase::gust {

ASE_INLINE GustSensitivity sensitivity(const GustResponse<double>& resp, const GustSystem<double>& sys,
                                       const std::vector<Eigen::MatrixXd>& dA,
                                       const std::vector<Eigen::MatrixXd>& dC,
                                       const std::vector<Eigen::VectorXd>& dB) {
  static constexpr const char* where = "ase::gust::sensitivity";
  ASE_THROW_UNLESS(resp.status == Status::ok,
                   where << ": argument 'resp' must have status ok; found " << to_string(resp.status));
  const Eigen::Index n = sys.states(), ny = sys.outputs(), nv = Eigen::Index(dA.size());
  ASE_THROW_UNLESS(dC.empty() || Eigen::Index(dC.size()) == nv,
                   where << ": argument 'dC' must be empty or hold " << nv << " matrices; found "
                         << dC.size());
  ASE_THROW_UNLESS(dB.empty() || Eigen::Index(dB.size()) == nv,
                   where << ": argument 'dB' must be empty or hold " << nv << " vectors; found "
                         << dB.size());
  GustSensitivity s;
  s.d_mean_square.resize(ny, nv);
  s.d_rms.resize(ny, nv);
  // X itself, from the kept Schur form, when analyze() formed only the output covariance
  Eigen::MatrixXd Xs;
  if (resp.X.size() == 0 && n > 0 && nv > 0) {
    const auto sol = resp.lyapunov.solve(Eigen::MatrixXd(sys.Bw * sys.Bw.transpose()));
    if (sol.status != Status::ok) {
      s.status = sol.status;
      s.message = sol.message;
      return s;
    }
    Xs = sol.X;
  }
  const Eigen::MatrixXd& X = resp.X.size() == 0 ? Xs : resp.X;
  for (Eigen::Index k = 0; k < nv; ++k) {
    validate::shape(where, "dA[k]", dA[std::size_t(k)], n, n);
    Eigen::MatrixXd rhs = dA[std::size_t(k)] * X;
    rhs += rhs.transpose().eval();
    if (!dB.empty()) {
      validate::shape(where, "dB[k]", dB[std::size_t(k)], n, 1);
      const Eigen::MatrixXd t = dB[std::size_t(k)] * sys.Bw.transpose();
      rhs += t + t.transpose();
    }
    const auto dX = resp.lyapunov.solve(rhs);  // (7.30), same Schur form
    if (dX.status != Status::ok) {
      s.status = dX.status;
      s.message = dX.message;
      return s;
    }
    s.max_residual = std::max(s.max_residual, dX.residual);
    Eigen::VectorXd d = (sys.C * dX.X * sys.C.transpose()).diagonal();
    if (!dC.empty()) {
      validate::shape(where, "dC[k]", dC[std::size_t(k)], ny, n);
      d += 2.0 * (dC[std::size_t(k)] * X * sys.C.transpose()).diagonal();
    }
    s.d_mean_square.col(k) = d;
    for (Eigen::Index i = 0; i < ny; ++i)
      s.d_rms(i, k) = resp.rms(i) > 0 ? d(i) / (2.0 * resp.rms(i))
                                      : std::numeric_limits<double>::quiet_NaN();
  }
  return s;
}

ASE_INLINE void reduce_derivative(const ReducedSystem<double>& red, const GustSystem<double>& full,
                                  const Eigen::MatrixXd& dA1, const Eigen::MatrixXd& dC1,
                                  Eigen::MatrixXd& dA, Eigen::VectorXd& dB, Eigen::MatrixXd& dC) {
  static constexpr const char* where = "ase::gust::reduce_derivative";
  const Eigen::Index n = full.states(), m = Eigen::Index(red.kept.size()), ny = full.outputs();
  validate::shape(where, "dA1", dA1, n, n);
  if (dC1.size() != 0) validate::shape(where, "dC1", dC1, ny, n);
  Eigen::MatrixXd A(m, m), dAk(m, m), dCk = Eigen::MatrixXd::Zero(ny, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < m; ++i) {
      A(i, j) = full.A(red.kept[i], red.kept[j]);
      dAk(i, j) = dA1(red.kept[i], red.kept[j]);
    }
    if (dC1.size() != 0) dCk.col(j) = dC1.col(red.kept[j]);
  }
  if (red.v.size() == 0) {
    dA = dAk;
    dB = Eigen::VectorXd::Zero(m);
    dC = dCk;
    return;
  }
  Eigen::VectorXd B(m);
  for (Eigen::Index j = 0; j < m; ++j) B(j) = full.Bw(red.kept[j]);
  const Eigen::VectorXd& v = red.v;
  // (A - λ0 I) ∂v - ∂λ0 v = -∂A v with ∂v(0) = 0: unknowns [∂w; ∂λ0] (λ0 = 0 and
  // ∂λ0 = 0 for an exact rigid-body zero root)
  Eigen::MatrixXd J(m, m);
  J.leftCols(m - 1) = A.rightCols(m - 1);
  for (Eigen::Index i = 1; i < m; ++i) J(i, i - 1) -= red.zero_root;
  J.col(m - 1) = -v;
  const Eigen::VectorXd sol = J.householderQr().solve(Eigen::VectorXd(-(dAk * v)));
  const Eigen::VectorXd dw = sol.head(m - 1);
  const Eigen::VectorXd vr = v.tail(m - 1);
  dA = dAk.bottomRightCorner(m - 1, m - 1) - dw * A.row(0).tail(m - 1) -
       vr * dAk.row(0).tail(m - 1);
  dB = -dw * B(0);  // B_1w does not depend on the design (B_g constant)
  dC = dCk.rightCols(m - 1);
}

ASE_INLINE Eigen::MatrixXd section_load_rows(const rfa::Approximation<double>& ap,
                                             const Eigen::MatrixXd& MLh, const Eigen::MatrixXd& MLc,
                                             double q, double V, double b, const LoadLayout& layout,
                                             const Eigen::MatrixXd& A1, const Eigen::MatrixXd& Cg) {
  static constexpr const char* where = "ase::gust::section_load_rows";
  const Eigen::Index nh = ap.nh, nc = ap.nc, nl = ap.nl, na = ap.aero_states(), n = A1.rows();
  validate::square(where, "A1", A1);
  validate::positive(where, "V", V);
  validate::positive(where, "b", b);
  validate::finite_scalar(where, "q", q);
  validate::shape(where, "MLh", MLh, nl, nh);
  auto in_range = [&](Eigen::Index off, Eigen::Index len, const char* arg) {
    ASE_THROW_UNLESS(off >= 0 && off + len <= n, where << ": argument 'layout." << arg
                                                       << "' must place " << len
                                                       << " states inside x_1 of size " << n
                                                       << "; found offset " << off);
  };
  in_range(layout.xi, nh, "xi");
  in_range(layout.xi_dot, nh, "xi_dot");
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(nl, n);
  P.middleCols(layout.xi, nh) += ap.ALh(0);
  P.middleCols(layout.xi_dot, nh) += (b / V) * ap.ALh(1);
  if (na > 0) {
    in_range(layout.xa, na, "xa");
    P.middleCols(layout.xa, na) += ap.DL();
  }
  if (nc > 0 && layout.delta >= 0) {
    in_range(layout.delta, 3 * nc, "delta");
    P.middleCols(layout.delta, nc) += ap.ALc(0);
    P.middleCols(layout.delta + nc, nc) += (b / V) * ap.ALc(1);
    P.middleCols(layout.delta + 2 * nc, nc) += (b * b / (V * V)) * ap.ALc(2);
  }
  if (ap.ng > 0) {
    ASE_THROW_UNLESS(ap.ng == 1, where << ": one gust column expected (a single gust pattern); found "
                                       << ap.ng);
    validate::shape(where, "Cg", Cg, 2, -1);
    in_range(layout.xg, Cg.cols(), "xg");
    P.middleCols(layout.xg, Cg.cols()) +=
        (1.0 / V) * ap.ALG(0) * Cg.row(0) + (b / (V * V)) * ap.ALG(1) * Cg.row(1);
  }
  Eigen::MatrixXd L = -q * P;
  // ξ̈ terms: aerodynamic A_Lh2 (7.22) and inertial M_Lh (2.33)
  const Eigen::MatrixXd xi_ddot = A1.middleRows(layout.xi_dot, nh);
  L.noalias() -= (q * b * b / (V * V) * ap.ALh(2) + MLh) * xi_ddot;
  if (nc > 0 && layout.delta >= 0 && MLc.size() != 0) {
    validate::shape(where, "MLc", MLc, nl, nc);
    // δ̈ is the third actuator state block
    L.middleCols(layout.delta + 2 * nc, nc) -= MLc;
  }
  return L;
}

ASE_INLINE Eigen::MatrixXd output_psd(const GustSystem<double>& sys, const Eigen::VectorXd& omega,
                                      Normalization norm) {
  static constexpr const char* where = "ase::gust::output_psd";
  validate::finite(where, "omega", omega);
  Eigen::MatrixXd out(sys.outputs(), omega.size());
  const Eigen::MatrixXcd Ac = sys.A.cast<std::complex<double>>();
  const Eigen::VectorXcd Bc = sys.Bw.cast<std::complex<double>>();
  const Eigen::MatrixXcd Cc = sys.C.cast<std::complex<double>>();
  const double f = normalization_factor(norm);
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    Eigen::MatrixXcd M = -Ac;
    M.diagonal().array() += std::complex<double>(0.0, omega(k));
    const Eigen::VectorXcd x = M.partialPivLu().solve(Bc);
    out.col(k) = f * (Cc * x).cwiseAbs2();
  }
  return out;
}

ASE_INLINE PsdCurve psd_curve(const GustSystem<double>& sys, double omega_min, double omega_max,
                              Eigen::Index count, Normalization norm) {
  static constexpr const char* where = "ase::gust::psd_curve";
  validate::positive(where, "omega_min", omega_min);
  ASE_THROW_UNLESS(omega_max > omega_min, where << ": argument 'omega_max' must exceed omega_min = "
                                                << omega_min << "; found " << omega_max);
  ASE_THROW_UNLESS(count >= 2, where << ": argument 'count' must be >= 2; found " << count);
  PsdCurve c;
  c.omega.resize(count);
  for (Eigen::Index i = 0; i < count; ++i)
    c.omega(i) = omega_min * std::pow(omega_max / omega_min, double(i) / double(count - 1));
  c.psd = output_psd(sys, c.omega, norm);
  c.names = sys.output_names;
  return c;
}

ASE_INLINE QuadratureResult mean_square_by_integration(const GustSystem<double>& sys, Eigen::Index i,
                                                       double omega_scale, double rel_tol) {
  validate::index("ase::gust::mean_square_by_integration", "i", i, sys.outputs());
  const GustSystem<double> one{sys.A, sys.Bw, sys.C.row(i), {}};
  QuadratureResult q = integrate_half_line(
      [&](double w) {
        Eigen::VectorXd om(1);
        om(0) = w;
        return output_psd(one, om)(0, 0);
      },
      omega_scale, rel_tol);
  q.value /= 3.14159265358979323846;
  q.error_estimate /= 3.14159265358979323846;
  return q;
}

}  // namespace ase::gust
