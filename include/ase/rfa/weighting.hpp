#pragma once
/// \file weighting.hpp
/// \brief Data-weighting policies of section 3.5 for the weighted least-squares
/// error (3.7): uniform, data normalization, given weights, and the physical
/// weighting of Eqs. (3.31)-(3.40); the mode-importance measures (3.41).
///
/// A weighting policy is any type with
/// `std::vector<Eigen::MatrixXd> weights(const ase::AeroTable&) const`
/// returning one (nh+nL) x (nh+nc+nG) matrix of non-negative weights
/// \f$W_{ij\ell}\f$ per tabulated k. Weights are plain doubles: they are data
/// of the fit, not differentiated.

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

#include "ase/core/actuator.hpp"
#include "ase/core/aero_table.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/dependent.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/core/flight_condition.hpp"

namespace ase::rfa {

/// \brief A run-time choice of the data weighting of a fit (section 3.5), as a model
/// file's "flutter.validation.weighting" names it (analysis::validated_flutter).
enum class WeightingChoice {
  automatic,      ///< uniform first, then physical (3.31)-(3.40) at the design velocity
  uniform,        ///< W = 1
  normalization,  ///< rfa::NormalizationWeighting (round-off terms not up-weighted)
  physical        ///< rfa::PhysicalWeighting at the design velocity
};

/// \brief Short name of a WeightingChoice.
inline const char* to_string(WeightingChoice w) noexcept {
  switch (w) {
    case WeightingChoice::automatic: return "automatic";
    case WeightingChoice::uniform: return "uniform";
    case WeightingChoice::normalization: return "normalization";
    case WeightingChoice::physical: return "physical";
  }
  return "unknown";
}

/// \brief All weights 1 (section 3.5: "uniform, with all W_ijl = 1").
struct UniformWeighting {
  /// \brief One matrix of ones per tabulated k.
  template <class Defer = void>
  std::vector<Eigen::MatrixXd> weights(const AeroTable& t) const {
    using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
    return std::vector<MatrixXd>(std::size_t(t.size()),
                                        MatrixXd::Ones(t.rows(), t.cols()));
  }
};

namespace detail {

/// \brief Terms that are zero or round-off relative to the scale of their block.
///
/// The blocks are the row groups [h], [L] times the column groups [h], [c], [G]
/// (their units differ). Term (i, j) is null when
/// \f$\max_\ell |Q_{ij}(ik_\ell)| \le \text{tol} \cdot \max_{\ell, (i,j) \in \text{block}} |Q_{ij}(ik_\ell)|\f$:
/// NASTRAN tables carry ~1e-16 round-off in the rows and columns of modes without
/// aerodynamic coupling, and weighting such a term by the inverse of its own size
/// (normalization, the upscale of (3.38)) fits noise with weights ~1e16 larger than
/// the rest, which makes the least-squares problems singular.
/// \param mx per-term maximum |Q| over k; \param block_max per-term maximum over its block
template <class Defer = void>
void term_scales(const AeroTable& t, Eigen::MatrixXd& mx, Eigen::MatrixXd& block_max) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  mx = MatrixXd::Zero(t.rows(), t.cols());
  for (Eigen::Index l = 0; l < t.size(); ++l)
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i)
        mx(i, j) = std::max(mx(i, j), std::abs(t.Q[std::size_t(l)](i, j)));
  block_max = MatrixXd::Zero(t.rows(), t.cols());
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

/// \brief Data normalization: \f$W_{ij\ell} = 1 / \max_\ell |Q_{ij}(ik_\ell)|\f$, so
/// every term is fitted in relative terms (the limit n_wd = n_k, W_cut = 1 of
/// Eq. (3.38)).
///
/// Terms that are zero or round-off relative to their block (null terms,
/// detail::term_scales with `null_tolerance`) are not up-weighted: they get the
/// weight of the block's largest term, 1 / max_block |Q|, so they are fitted in
/// the absolute terms of their block (to about zero). A block that is zero
/// altogether gets weight 1.
struct NormalizationWeighting {
  double null_tolerance = 1e-9;  ///< relative size below which a term is null (round-off)

  /// \brief The normalization weights, one matrix per tabulated k.
  template <class Defer = void>
  std::vector<Eigen::MatrixXd> weights(const AeroTable& t) const {
    using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
    MatrixXd mx, bm;
    detail::term_scales(t, mx, bm);
    MatrixXd w(t.rows(), t.cols());
    for (Eigen::Index j = 0; j < t.cols(); ++j)
      for (Eigen::Index i = 0; i < t.rows(); ++i) {
        if (!(bm(i, j) > 0)) w(i, j) = 1.0;
        else if (mx(i, j) <= null_tolerance * bm(i, j)) w(i, j) = 1.0 / bm(i, j);
        else w(i, j) = 1.0 / mx(i, j);
      }
    return std::vector<MatrixXd>(std::size_t(t.size()), w);
  }
};

/// \brief A user-given weight set (e.g. computed elsewhere), one matrix per k.
struct GivenWeighting {
  std::vector<Eigen::MatrixXd> W;  ///< one (nh+nL) x (nh+nc+nG) matrix per k
  /// \brief The stored weights (checked for shape by the fitter).
  std::vector<Eigen::MatrixXd> weights(const AeroTable&) const { return W; }
};

/// \brief The former actuator type of the physical weights, \f$T(s) = a_0 / (s^3 + a_2 s^2
/// + a_1 s + a_0)\f$ (coefficients in the opposite order of Eq. (4.10)); deprecated, kept one
/// release: PhysicalWeighting::actuator is now an ase::Actuator (core/actuator.hpp,
/// {a1 (s²), a2 (s), a3} as Eq. (4.10) and the augmented plant). A ThirdOrderActuator
/// converts to it (a1 = a2_old, a2 = a1_old, a3 = a0), so `pw.actuator =
/// ThirdOrderActuator::from_poles(...)` still compiles and gives the same weights;
/// code that set `pw.actuator.a0` no longer compiles (set a3, and note the order).
struct [[deprecated("use ase::Actuator (core/actuator.hpp): a1 is the s^2 coefficient, a3 the constant")]]
ThirdOrderActuator {
  double a0 = 0, a1 = 0, a2 = 0;  ///< denominator coefficients (s in rad/s)

  /// \brief From a real pole p and a second-order pair (omega, zeta), as Actuator::from_poles.
  static ThirdOrderActuator from_poles(double p, double omega, double zeta) {
    const Actuator n = Actuator::from_poles(p, omega, zeta);
    ThirdOrderActuator a;
    a.a2 = n.a1;
    a.a1 = n.a2;
    a.a0 = n.a3;
    return a;
  }
  /// \brief T(s) at a complex s.
  std::complex<double> operator()(std::complex<double> s) const {
    return a0 / (s * s * s + a2 * s * s + a1 * s + a0);
  }
  /// \brief The same actuator in the one convention of Eq. (4.10).
  operator Actuator() const { return Actuator{a2, a1, a0, {}}; }
};

/// \brief Physical weighting, Eqs. (3.31)-(3.40): each term of Q_h weighted by
/// the sensitivity of a representative aeroelastic property to it -- the flutter
/// determinant for Q_hh (3.32), the open-loop Nyquist signal of a third-order
/// actuator times a gain for Q_hc (3.34), the gust-response PSD for Q_hG (3.36) --
/// moderated by peak widening (n_wd cycles) and the upscale W_cut (3.38)-(3.39).
///
/// Load rows Q_L are not in the equation of motion (section 3.5); they get the
/// data-normalization weights of NormalizationWeighting.
struct PhysicalWeighting {
  modal::GeneralizedMatrices<double> structure;  ///< Khh, Mhh (unit generalized mass advised), omega2
  FlightCondition flight;        ///< design V, rho, b at which the open loop is stable
  double g = 0.02;               ///< modal damping g of (3.31)
  Actuator actuator;             ///< third-order actuator (4.10) of the control columns (required if nc > 0)
  Eigen::VectorXd control_gain;  ///< gain per control column (nc; empty: 1)
  Eigen::MatrixXd phi_sh;        ///< sensor modal deflections, nc x nh, one sensor per actuator (3.33)
  Eigen::MatrixXd phi_zh;        ///< response-point modal displacements, nG x nh (3.35)
  Eigen::VectorXd gust_sigma;    ///< gust RMS velocity per gust column (nG; empty: 1)
  double gust_length = 1.0;      ///< gust characteristic length L_g (units of b)
  int n_wd = 2;                  ///< peak-widening cycles (recommended 2)
  double W_cut = 0.01;           ///< upscale parameter (recommended 0.01)
  /// Terms whose largest |Q| is below null_tolerance times the largest of their
  /// block are round-off (uncoupled modes of a NASTRAN table): no upscale (3.38).
  double null_tolerance = 1e-9;
  /// Singular values of C_hh below singular_floor * sigma_max are raised to it when
  /// C_hh is inverted for (3.32)-(3.36): with rigid-body modes (omega = 0, K singular)
  /// the flutter matrix is singular at k = 0 and nearly so at the smallest k.
  double singular_floor = 1e-6;

  /// \brief The flutter matrix \f$C_{hh}(ik)\f$ of Eq. (3.31) at table index l.
  template <class Defer = void>
  Eigen::MatrixXcd flutter_matrix(const AeroTable& t, Eigen::Index l) const {
    using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
    using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
    const double V = flight.velocity, b = flight.semichord, q = flight.dynamic_pressure();
    const double k = t.k(l);
    const Eigen::Index nh = t.nh;
    VectorXd wh(nh);
    for (Eigen::Index i = 0; i < nh; ++i)
      wh(i) = structure.omega2.size() == nh ? std::sqrt(std::max(0.0, structure.omega2(i)))
                                            : std::sqrt(structure.Khh(i, i) / structure.Mhh(i, i));
    const std::complex<double> I(0, 1);
    MatrixXcd C = (-(k * k * V * V / (b * b)) * structure.Mhh).template cast<std::complex<double>>();
    C += (I * (k * V * g / b)) * (wh.asDiagonal() * structure.Mhh).template cast<std::complex<double>>();
    C += structure.Khh.template cast<std::complex<double>>();
    C += q * t.Qhh(l);
    return C;
  }

  /// \brief Unmodified weights \f$\bar W\f$ of Eqs. (3.32), (3.34), (3.36) for the
  /// h rows (nh x (nh+nc+nG) per k), before widening and scaling.
  template <class Defer = void>
  std::vector<Eigen::MatrixXd> raw_weights(const AeroTable& t) const {
    using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
    using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
    using VectorXd = ase::detail::dependent<Defer, Eigen::VectorXd>;
    using VectorXcd = ase::detail::dependent<Defer, Eigen::VectorXcd>;
    check(t);
    const double V = flight.velocity, b = flight.semichord, q = flight.dynamic_pressure();
    const Eigen::Index nh = t.nh, nc = t.nc, ng = t.ng;
    std::vector<MatrixXd> Wb(std::size_t(t.size()));
    for (Eigen::Index l = 0; l < t.size(); ++l) {
      const double k = t.k(l);
      const MatrixXcd C = flutter_matrix(t, l);
      // C^-1 by the SVD with the small singular values floored: finite weights where
      // C_hh is singular (rigid-body modes at k -> 0), C^-1 exactly elsewhere
      // (C is square: no QR preconditioner, which JacobiSVD runs only for rectangular input)
      Eigen::JacobiSVD<MatrixXcd, Eigen::NoQRPreconditioner> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const VectorXd sv = svd.singularValues();
      ASE_THROW_UNLESS(sv.size() == 0 || (std::isfinite(sv(0)) && sv(0) > 0),
                       "ase::rfa::PhysicalWeighting: argument 'flight' must give a nonzero flutter "
                       "matrix C_hh(ik) of Eq. (3.31); found C_hh = 0 at k = " << k);
      VectorXd inv_sv(sv.size());
      for (Eigen::Index n = 0; n < sv.size(); ++n) inv_sv(n) = 1.0 / std::max(sv(n), singular_floor * sv(0));
      const MatrixXcd Ci =
          svd.matrixV() * inv_sv.template cast<std::complex<double>>().asDiagonal() * svd.matrixU().adjoint();
      MatrixXd W(nh, t.cols());
      W.leftCols(nh) = q * Ci.cwiseAbs().transpose();  // (3.32)
      if (nc > 0) {
        const std::complex<double> s(0, k * V / b);
        VectorXcd T(nc);
        for (Eigen::Index j = 0; j < nc; ++j)
          T(j) = (control_gain.size() ? control_gain(j) : 1.0) * actuator(s);
        const MatrixXcd TPC = T.asDiagonal() * (phi_sh.template cast<std::complex<double>>() * Ci);
        W.middleCols(nh, nc) = q * TPC.cwiseAbs().transpose();  // (3.34)
      }
      if (ng > 0) {
        const MatrixXcd PC = phi_zh.template cast<std::complex<double>>() * Ci;
        VectorXd sq(ng);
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

  /// \brief Peak widening: n cycles of W(k_l) <- max(W(k_{l-1}), W(k_l), W(k_{l+1})).
  template <class Defer = void>
  static void widen(std::vector<Eigen::MatrixXd>& W, int cycles) {
    using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
    const std::size_t nk = W.size();
    for (int c = 0; c < cycles; ++c) {
      const std::vector<MatrixXd> prev = W;
      for (std::size_t l = 0; l < nk; ++l) {
        if (l > 0) W[l] = W[l].cwiseMax(prev[l - 1]);
        if (l + 1 < nk) W[l] = W[l].cwiseMax(prev[l + 1]);
      }
    }
  }

  /// \brief Scaling (3.38)-(3.39), separately for the hh, hc and hG groups.
  ///
  /// Null terms (round-off relative to their block, detail::term_scales) are not
  /// scaled up: they keep the factor 1 / max W~ of their group. With `fill_zero`, a
  /// term whose weights vanish at every k (C_hh^-1 has exact zeros between modes
  /// that do not couple) gets the constant weight W_cut / max_l |Q_ij| (W_cut / the
  /// block's max |Q| if null): every term keeps equations, so its A0, A1, A2 are
  /// determined.
  static void scale(const AeroTable& t, std::vector<Eigen::MatrixXd>& W, double W_cut,
                    double null_tolerance = 1e-9, bool fill_zero = true) {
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

  /// \brief Final weights (3.37) for all rows: physical for Q_h, normalization for Q_L.
  template <class Defer = void>
  std::vector<Eigen::MatrixXd> weights(const AeroTable& t) const {
    using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
    std::vector<MatrixXd> Wh = raw_weights(t);
    widen(Wh, n_wd);
    scale(t, Wh, W_cut, null_tolerance);
    const std::vector<MatrixXd> Wn = NormalizationWeighting{null_tolerance}.weights(t);
    std::vector<MatrixXd> W(std::size_t(t.size()));
    for (std::size_t l = 0; l < W.size(); ++l) {
      W[l].resize(t.rows(), t.cols());
      W[l].topRows(t.nh) = Wh[l];
      W[l].bottomRows(t.nl) = Wn[l].bottomRows(t.nl);
    }
    return W;
  }

  /// \brief Throws ase::invalid_input unless the weighting data fit the table.
  template <class = void>
  void check(const AeroTable& t) const {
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
};

/// \brief Modal measures of aeroelastic importance, Eq. (3.41), each on a 0..1 scale.
struct ModeImportance {
  Eigen::VectorXd Qh;  ///< influence on the open-loop roots (Q_s* of the text)
  Eigen::VectorXd Qc;  ///< role in the aeroservoelastic loop (empty if nc = 0)
  Eigen::VectorXd Qg;  ///< contribution to the gust response (empty if nG = 0)
};

/// \brief Eq. (3.41): \f$Q^*_i = \max_{j,\ell} \bar Q_{ij}(k_\ell)\f$ per group, with
/// the weighted magnitudes (3.40) computed with n_wd = 0 and W_cut = 0.
template <class Defer = void>
ModeImportance mode_importance(const AeroTable& t, const PhysicalWeighting& pw) {
  using MatrixXd = ase::detail::dependent<Defer, Eigen::MatrixXd>;
  std::vector<MatrixXd> W = pw.raw_weights(t);
  PhysicalWeighting::scale(t, W, 0.0, pw.null_tolerance, false);
  MatrixXd Qbar = MatrixXd::Zero(t.nh, t.cols());
  for (Eigen::Index l = 0; l < t.size(); ++l)
    Qbar = Qbar.cwiseMax(W[std::size_t(l)].cwiseProduct(t.Q[std::size_t(l)].topRows(t.nh).cwiseAbs()));  // (3.40)
  ModeImportance m;
  m.Qh = Qbar.leftCols(t.nh).rowwise().maxCoeff();
  if (t.nc > 0) m.Qc = Qbar.middleCols(t.nh, t.nc).rowwise().maxCoeff();
  if (t.ng > 0) m.Qg = Qbar.rightCols(t.ng).rowwise().maxCoeff();
  return m;
}

}  // namespace ase::rfa
