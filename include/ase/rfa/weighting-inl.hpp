#pragma once
/// \file weighting-inl.hpp
/// \brief Definitions of <ase/rfa/weighting.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/rfa/weighting.hpp"

namespace ase::rfa {
namespace detail {

ASE_INLINE void term_scales(const AeroTable& t, Eigen::MatrixXd& mx, Eigen::MatrixXd& block_max) {
  mx = Eigen::MatrixXd::Zero(t.rows(), t.cols());
  for (Eigen::Index l = 0; l < t.size(); ++l)
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i)
        mx(i, j) = std::max(mx(i, j), std::abs(t.Q[std::size_t(l)](i, j)));
  block_max = Eigen::MatrixXd::Zero(t.rows(), t.cols());
  const Eigen::Index rg[3] = {0, t.nh, t.rows()};
  const Eigen::Index cg[4] = {0, t.nh, t.nh + t.nc, t.cols()};
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 3; ++b) {
      double m = 0;
      for (Eigen::Index j = cg[b]; j < cg[b + 1]; ++j)
        for (Eigen::Index i = rg[a]; i < rg[a + 1]; ++i) m = std::max(m, mx(i, j));
      for (Eigen::Index j = cg[b]; j < cg[b + 1]; ++j)
        for (Eigen::Index i = rg[a]; i < rg[a + 1]; ++i) block_max(i, j) = m;
    }
}

}  // namespace detail

ASE_INLINE std::vector<Eigen::MatrixXd> UniformWeighting::weights(const AeroTable& t) const {
  return std::vector<Eigen::MatrixXd>(std::size_t(t.size()),
                                      Eigen::MatrixXd::Ones(t.rows(), t.cols()));
}

ASE_INLINE std::vector<Eigen::MatrixXd> NormalizationWeighting::weights(const AeroTable& t) const {
  Eigen::MatrixXd mx, bm;
  detail::term_scales(t, mx, bm);
  Eigen::MatrixXd w(t.rows(), t.cols());
  for (Eigen::Index j = 0; j < t.cols(); ++j)
    for (Eigen::Index i = 0; i < t.rows(); ++i) {
      if (!(bm(i, j) > 0)) w(i, j) = 1.0;
      else if (mx(i, j) <= null_tolerance * bm(i, j)) w(i, j) = 1.0 / bm(i, j);
      else w(i, j) = 1.0 / mx(i, j);
    }
  return std::vector<Eigen::MatrixXd>(std::size_t(t.size()), w);
}

ASE_INLINE Eigen::MatrixXcd PhysicalWeighting::flutter_matrix(const AeroTable& t, Eigen::Index l) const {
  const double V = flight.velocity, b = flight.semichord, q = flight.dynamic_pressure();
  const double k = t.k(l);
  const Eigen::Index nh = t.nh;
  Eigen::VectorXd wh(nh);
  for (Eigen::Index i = 0; i < nh; ++i)
    wh(i) = structure.omega2.size() == nh ? std::sqrt(std::max(0.0, structure.omega2(i)))
                                          : std::sqrt(structure.Khh(i, i) / structure.Mhh(i, i));
  const std::complex<double> I(0, 1);
  Eigen::MatrixXcd C = (-(k * k * V * V / (b * b)) * structure.Mhh).cast<std::complex<double>>();
  C += (I * (k * V * g / b)) * (wh.asDiagonal() * structure.Mhh).cast<std::complex<double>>();
  C += structure.Khh.cast<std::complex<double>>();
  C += q * t.Qhh(l);
  return C;
}

ASE_INLINE std::vector<Eigen::MatrixXd> PhysicalWeighting::raw_weights(const AeroTable& t) const {
  check(t);
  const double V = flight.velocity, b = flight.semichord, q = flight.dynamic_pressure();
  const Eigen::Index nh = t.nh, nc = t.nc, ng = t.ng;
  std::vector<Eigen::MatrixXd> Wb(std::size_t(t.size()));
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    const double k = t.k(l);
    const Eigen::MatrixXcd C = flutter_matrix(t, l);
    // C^-1 by the SVD with the small singular values floored: finite weights where
    // C_hh is singular (rigid-body modes at k -> 0), C^-1 exactly elsewhere. Divide and
    // conquer (BDCSVD, which runs the Jacobi SVD itself below 16 columns): the Jacobi SVD
    // costs ten times as much at 100 modes, and the floor makes its relative accuracy of the
    // small singular values moot. The Jacobi SVD again should BDCSVD not return finite factors.
    Eigen::MatrixXcd Cu, Cv;
    Eigen::VectorXd sv;
    {
      const Eigen::BDCSVD<Eigen::MatrixXcd> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
      sv = svd.singularValues();
      Cu = svd.matrixU();
      Cv = svd.matrixV();
    }
    if (!(sv.allFinite() && Cu.allFinite() && Cv.allFinite())) {
      const Eigen::JacobiSVD<Eigen::MatrixXcd, Eigen::NoQRPreconditioner> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
      sv = svd.singularValues();
      Cu = svd.matrixU();
      Cv = svd.matrixV();
    }
    ASE_THROW_UNLESS(sv.size() == 0 || (std::isfinite(sv(0)) && sv(0) > 0),
                     "ase::rfa::PhysicalWeighting: argument 'flight' must give a nonzero flutter "
                     "matrix C_hh(ik) of Eq. (3.31); found C_hh = 0 at k = " << k);
    Eigen::VectorXd inv_sv(sv.size());
    for (Eigen::Index n = 0; n < sv.size(); ++n) inv_sv(n) = 1.0 / std::max(sv(n), singular_floor * sv(0));
    const Eigen::MatrixXcd Ci = Cv * inv_sv.cast<std::complex<double>>().asDiagonal() * Cu.adjoint();
    Eigen::MatrixXd W(nh, t.cols());
    W.leftCols(nh) = q * Ci.cwiseAbs().transpose();  // (3.32)
    if (nc > 0) {
      const std::complex<double> s(0, k * V / b);
      Eigen::VectorXcd T(nc);
      for (Eigen::Index j = 0; j < nc; ++j)
        T(j) = (control_gain.size() ? control_gain(j) : 1.0) * actuator(s);
      const Eigen::MatrixXcd TPC = T.asDiagonal() * (phi_sh.cast<std::complex<double>>() * Ci);
      W.middleCols(nh, nc) = q * TPC.cwiseAbs().transpose();  // (3.34)
    }
    if (ng > 0) {
      const Eigen::MatrixXcd PC = phi_zh.cast<std::complex<double>>() * Ci;
      Eigen::VectorXd sq(ng);
      for (Eigen::Index j = 0; j < ng; ++j) {
        const double sig = gust_sigma.size() ? gust_sigma(j) : 1.0;
        const double x = k * gust_length / b;
        const double psd = sig * sig * gust_length / (constants<double>::pi() * V) *
                           (1 + 3 * x * x) / ((1 + x * x) * (1 + x * x));
        sq(j) = std::sqrt(psd);
      }
      W.rightCols(ng) = (k * k * q * V / (b * b)) * PC.cwiseAbs().transpose() * sq.asDiagonal();  // (3.36)
    }
    Wb[std::size_t(l)] = W;
  }
  return Wb;
}

ASE_INLINE void PhysicalWeighting::widen(std::vector<Eigen::MatrixXd>& W, int cycles) {
  const std::size_t nk = W.size();
  for (int c = 0; c < cycles; ++c) {
    const std::vector<Eigen::MatrixXd> prev = W;
    for (std::size_t l = 0; l < nk; ++l) {
      if (l > 0) W[l] = W[l].cwiseMax(prev[l - 1]);
      if (l + 1 < nk) W[l] = W[l].cwiseMax(prev[l + 1]);
    }
  }
}

ASE_INLINE void PhysicalWeighting::scale(const AeroTable& t, std::vector<Eigen::MatrixXd>& W, double W_cut,
                                         double null_tolerance, bool fill_zero) {
  Eigen::MatrixXd mq, bq;
  detail::term_scales(t, mq, bq);
  const Eigen::Index groups[4] = {0, t.nh, t.nh + t.nc, t.cols()};
  for (int gi = 0; gi < 3; ++gi) {
    const Eigen::Index c0 = groups[gi], nc = groups[gi + 1] - groups[gi];
    if (nc == 0) continue;
    Eigen::MatrixXd Wt = Eigen::MatrixXd::Zero(t.nh, nc);  // (3.39)
    for (Eigen::Index l = 0; l < t.size(); ++l)
      Wt = Wt.cwiseMax(t.Q[std::size_t(l)].block(0, c0, t.nh, nc).cwiseAbs().cwiseProduct(
          W[std::size_t(l)].middleCols(c0, nc)));
    const double mx = Wt.maxCoeff();
    Eigen::MatrixXd f(t.nh, nc);
    for (Eigen::Index j = 0; j < nc; ++j)
      for (Eigen::Index i = 0; i < t.nh; ++i) {
        const bool null = mq(i, c0 + j) <= null_tolerance * bq(i, c0 + j);
        f(i, j) = mx > 0 ? (Wt(i, j) > 0 && !null ? std::max(1.0 / mx, W_cut / Wt(i, j)) : 1.0 / mx) : 1.0;
      }
    for (Eigen::Index l = 0; l < t.size(); ++l)
      W[std::size_t(l)].middleCols(c0, nc) = W[std::size_t(l)].middleCols(c0, nc).cwiseProduct(f);  // (3.38)
    if (!fill_zero) continue;
    for (Eigen::Index j = 0; j < nc; ++j)
      for (Eigen::Index i = 0; i < t.nh; ++i) {
        double wmax = 0;
        for (Eigen::Index l = 0; l < t.size(); ++l) wmax = std::max(wmax, W[std::size_t(l)](i, c0 + j));
        if (wmax > 0) continue;
        const bool null = mq(i, c0 + j) <= null_tolerance * bq(i, c0 + j);
        const double ref = null ? bq(i, c0 + j) : mq(i, c0 + j);
        const double w = ref > 0 ? std::max(W_cut, 1e-6) / ref : 1.0;
        for (Eigen::Index l = 0; l < t.size(); ++l) W[std::size_t(l)](i, c0 + j) = w;
      }
  }
}

ASE_INLINE std::vector<Eigen::MatrixXd> PhysicalWeighting::weights(const AeroTable& t) const {
  std::vector<Eigen::MatrixXd> Wh = raw_weights(t);
  widen(Wh, n_wd);
  scale(t, Wh, W_cut, null_tolerance);
  const std::vector<Eigen::MatrixXd> Wn = NormalizationWeighting{null_tolerance}.weights(t);
  std::vector<Eigen::MatrixXd> W(std::size_t(t.size()));
  for (std::size_t l = 0; l < W.size(); ++l) {
    W[l].resize(t.rows(), t.cols());
    W[l].topRows(t.nh) = Wh[l];
    W[l].bottomRows(t.nl) = Wn[l].bottomRows(t.nl);
  }
  return W;
}

ASE_INLINE void PhysicalWeighting::check(const AeroTable& t) const {
  const char* where = "ase::rfa::PhysicalWeighting";
  t.validate(where);
  flight.validate(where);
  validate::shape(where, "structure.Khh", structure.Khh, t.nh, t.nh);
  validate::shape(where, "structure.Mhh", structure.Mhh, t.nh, t.nh);
  validate::finite(where, "structure.Khh", structure.Khh);
  validate::spd(where, "structure.Mhh", structure.Mhh);
  if (structure.omega2.size() != t.nh)
    for (Eigen::Index i = 0; i < t.nh; ++i)
      ASE_THROW_UNLESS(structure.Khh(i, i) >= 0, where << ": argument 'structure.Khh' must have a "
                                                          "non-negative diagonal when omega2 is empty; found Khh("
                                                       << i << "," << i << ") = " << structure.Khh(i, i));
  validate::nonnegative(where, "g", g);
  ASE_THROW_UNLESS(n_wd >= 0, where << ": argument 'n_wd' must be >= 0; found " << n_wd);
  ASE_THROW_UNLESS(W_cut >= 0 && W_cut <= 1, where << ": argument 'W_cut' must be in [0, 1]; found " << W_cut);
  ASE_THROW_UNLESS(null_tolerance >= 0 && null_tolerance < 1,
                   where << ": argument 'null_tolerance' must be in [0, 1); found " << null_tolerance);
  ASE_THROW_UNLESS(singular_floor > 0 && singular_floor < 1,
                   where << ": argument 'singular_floor' must be in (0, 1); found " << singular_floor);
  if (t.nc > 0) {
    validate::shape(where, "phi_sh", phi_sh, t.nc, t.nh);
    validate::finite(where, "phi_sh", phi_sh);
    ASE_THROW_UNLESS(actuator.a3 > 0, where << ": argument 'actuator' must be set (a3 > 0) when the "
                                               "table has control columns; found a3 = " << actuator.a3);
    if (control_gain.size()) validate::size(where, "control_gain", control_gain.size(), t.nc);
  }
  if (t.ng > 0) {
    validate::shape(where, "phi_zh", phi_zh, t.ng, t.nh);
    validate::finite(where, "phi_zh", phi_zh);
    validate::positive(where, "gust_length", gust_length);
    if (gust_sigma.size()) validate::size(where, "gust_sigma", gust_sigma.size(), t.ng);
  }
}

ASE_INLINE ModeImportance mode_importance(const AeroTable& t, const PhysicalWeighting& pw) {
  std::vector<Eigen::MatrixXd> W = pw.raw_weights(t);
  PhysicalWeighting::scale(t, W, 0.0, pw.null_tolerance, false);
  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(t.nh, t.cols());
  for (Eigen::Index l = 0; l < t.size(); ++l)
    Qbar = Qbar.cwiseMax(W[std::size_t(l)].cwiseProduct(t.Q[std::size_t(l)].topRows(t.nh).cwiseAbs()));  // (3.40)
  ModeImportance m;
  m.Qh = Qbar.leftCols(t.nh).rowwise().maxCoeff();
  if (t.nc > 0) m.Qc = Qbar.middleCols(t.nh, t.nc).rowwise().maxCoeff();
  if (t.ng > 0) m.Qg = Qbar.rightCols(t.ng).rowwise().maxCoeff();
  return m;
}

ASE_INLINE std::vector<Eigen::MatrixXd> AnyWeighting::weights(const AeroTable& t) const {
  return std::visit([&](const auto& w) { return w.weights(t); }, v_);
}

}  // namespace ase::rfa
