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
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

#include "ase/core/actuator.hpp"
#include "ase/core/aero_table.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/core/flight_condition.hpp"

namespace ase::rfa {

/// \brief All weights 1 (section 3.5: "uniform, with all W_ijl = 1").
struct UniformWeighting {
  /// \brief The weighting's name in a model file and the results: "uniform".
  static const char* name() noexcept { return "uniform"; }
  /// \brief One matrix of ones per tabulated k.
  ASE_INLINE std::vector<Eigen::MatrixXd> weights(const AeroTable& t) const;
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
ASE_INLINE void term_scales(const AeroTable& t, Eigen::MatrixXd& mx, Eigen::MatrixXd& block_max);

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
  /// \brief The weighting's name in a model file and the results: "normalization".
  static const char* name() noexcept { return "normalization"; }

  /// \brief The normalization weights, one matrix per tabulated k.
  ASE_INLINE std::vector<Eigen::MatrixXd> weights(const AeroTable& t) const;
};

/// \brief A user-given weight set (e.g. computed elsewhere), one matrix per k.
struct GivenWeighting {
  std::vector<Eigen::MatrixXd> W;  ///< one (nh+nL) x (nh+nc+nG) matrix per k
  /// \brief The weighting's name in the results: "given".
  static const char* name() noexcept { return "given"; }
  /// \brief The stored weights (checked for shape by the fitter).
  std::vector<Eigen::MatrixXd> weights(const AeroTable&) const { return W; }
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

  /// \brief The weighting's name in a model file and the results: "physical".
  static const char* name() noexcept { return "physical"; }

  /// \brief The flutter matrix \f$C_{hh}(ik)\f$ of Eq. (3.31) at table index l.
  ASE_INLINE Eigen::MatrixXcd flutter_matrix(const AeroTable& t, Eigen::Index l) const;

  /// \brief Unmodified weights \f$\bar W\f$ of Eqs. (3.32), (3.34), (3.36) for the
  /// h rows (nh x (nh+nc+nG) per k), before widening and scaling.
  ASE_INLINE std::vector<Eigen::MatrixXd> raw_weights(const AeroTable& t) const;

  /// \brief Peak widening: n cycles of W(k_l) <- max(W(k_{l-1}), W(k_l), W(k_{l+1})).
  static ASE_INLINE void widen(std::vector<Eigen::MatrixXd>& W, int cycles);

  /// \brief Scaling (3.38)-(3.39), separately for the hh, hc and hG groups.
  ///
  /// Null terms (round-off relative to their block, detail::term_scales) are not
  /// scaled up: they keep the factor 1 / max W~ of their group. With `fill_zero`, a
  /// term whose weights vanish at every k (C_hh^-1 has exact zeros between modes
  /// that do not couple) gets the constant weight W_cut / max_l |Q_ij| (W_cut / the
  /// block's max |Q| if null): every term keeps equations, so its A0, A1, A2 are
  /// determined.
  static ASE_INLINE void scale(const AeroTable& t, std::vector<Eigen::MatrixXd>& W, double W_cut,
                               double null_tolerance = 1e-9, bool fill_zero = true);

  /// \brief Final weights (3.37) for all rows: physical for Q_h, normalization for Q_L.
  ASE_INLINE std::vector<Eigen::MatrixXd> weights(const AeroTable& t) const;

  /// \brief Throws ase::invalid_input unless the weighting data fit the table.
  ASE_INLINE void check(const AeroTable& t) const;
};

/// \brief Modal measures of aeroelastic importance, Eq. (3.41), each on a 0..1 scale.
struct ModeImportance {
  Eigen::VectorXd Qh;  ///< influence on the open-loop roots (Q_s* of the text)
  Eigen::VectorXd Qc;  ///< role in the aeroservoelastic loop (empty if nc = 0)
  Eigen::VectorXd Qg;  ///< contribution to the gust response (empty if nG = 0)
};

/// \brief Eq. (3.41): \f$Q^*_i = \max_{j,\ell} \bar Q_{ij}(k_\ell)\f$ per group, with
/// the weighted magnitudes (3.40) computed with n_wd = 0 and W_cut = 0.
ASE_INLINE ModeImportance mode_importance(const AeroTable& t, const PhysicalWeighting& pw);

/// \brief The run-time Weighting policy: one of the built-in weightings, chosen at run time.
///
/// `Fitter<double, Method, AnyWeighting>` is one type for every weighting: the choice is the
/// value (`AnyWeighting(PhysicalWeighting{...})`), dispatched once per fit.
class AnyWeighting {
 public:
  /// the built-in weightings
  using Variant = std::variant<UniformWeighting, NormalizationWeighting, PhysicalWeighting, GivenWeighting>;
  /// \brief Uniform weights.
  AnyWeighting() = default;
  AnyWeighting(UniformWeighting w) : v_(w) {}                // NOLINT(google-explicit-constructor): a policy value
  AnyWeighting(NormalizationWeighting w) : v_(w) {}          // NOLINT(google-explicit-constructor)
  AnyWeighting(PhysicalWeighting w) : v_(std::move(w)) {}    // NOLINT(google-explicit-constructor)
  AnyWeighting(GivenWeighting w) : v_(std::move(w)) {}       // NOLINT(google-explicit-constructor)

  /// \brief The weighting held.
  const Variant& value() const noexcept { return v_; }
  /// \brief The name of the weighting held: "uniform", "normalization", "physical" or "given".
  const char* name() const noexcept {
    return std::visit([](const auto& w) { return w.name(); }, v_);
  }
  /// \brief The weights of the weighting held (the Weighting concept).
  ASE_INLINE std::vector<Eigen::MatrixXd> weights(const AeroTable& t) const;

 private:
  Variant v_;
};

}  // namespace ase::rfa

#if !ASE_COMPILED
#include "ase/rfa/weighting-inl.hpp"
#endif
