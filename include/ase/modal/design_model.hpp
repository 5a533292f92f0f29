#pragma once
/// \file design_model.hpp
/// \brief The baseline modal design model of chapter 2: baseline i-set matrices,
/// the design-variable coefficient matrices DGKV_i, DGMV_i, DGMVC_i, DGMVLI_i,
/// DGMVLC_i (Eqs. (2.7), (2.9), (2.13), (2.35)), the direct-input matrices
/// K², M², B² in the i-set, the damping options (2.26) and the baseline design
/// values; the assembly of K_ii, M_ii, M_ic, M_Li, M_Lc at a design v
/// (Eqs. (2.10), (2.11), (2.14), (2.35)); and the projection of g-set
/// finite-element data onto the baseline modes (Eqs. (2.4)-(2.9), (2.12)-(2.13), (2.34)).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/damping.hpp"

namespace ase::modal {

/// \brief Baseline modal model with linear design-variable contributions.
/// \tparam Scalar double or ase::dual
/// \tparam NI number of baseline modes n_i (= n_h; or Eigen::Dynamic)
/// \tparam NC number of control surfaces n_c (or Eigen::Dynamic)
///
/// Matrices with the "b" suffix are evaluated at the baseline design values vb;
/// the coefficient lists hold one matrix per design variable. Empty DGMVC,
/// DGMVLI, DGMVLC lists mean zero contributions. Load rows n_L may be 0.
template <class Scalar, int NI = Eigen::Dynamic, int NC = Eigen::Dynamic>
struct DesignModel {
  using Square = Eigen::Matrix<Scalar, NI, NI>;                    ///< n_i x n_i
  using Coupling = Eigen::Matrix<Scalar, NI, NC>;                  ///< n_i x n_c
  using LoadModal = Eigen::Matrix<Scalar, Eigen::Dynamic, NI>;     ///< n_L x n_i
  using LoadControl = Eigen::Matrix<Scalar, Eigen::Dynamic, NC>;   ///< n_L x n_c
  using DesignVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;   ///< n_dv

  Square Kb;          ///< [K_ii]_b, baseline generalized stiffness (diagonal for true baseline modes)
  Square Mb;          ///< [M_ii]_b, baseline generalized mass (diagonal, SPD)
  Coupling Micb;      ///< [M_ic]_b (2.12)
  LoadModal MLib;     ///< [M_Li]_b (2.34), without the ψ of (2.36)
  LoadControl MLcb;   ///< [M_Lc]_b (2.34)
  std::vector<Square> DGKV;         ///< [DGKV]_i (2.7), one per design variable
  std::vector<Square> DGMV;         ///< [DGMV]_i (2.9)
  std::vector<Coupling> DGMVC;      ///< [DGMVC]_i (2.13) (empty = zero)
  std::vector<LoadModal> DGMVLI;    ///< [DGMVLI]_i (2.35) (empty = zero)
  std::vector<LoadControl> DGMVLC;  ///< [DGMVLC]_i (2.35) (empty = zero)
  DesignVector vb;    ///< baseline design values v_b
  Square K2;          ///< K²_ii = φ_giᵀ K²_gg φ_gi (direct input, not in the eigen analysis)
  Square M2;          ///< M²_ii
  Square B2;          ///< B²_ii
  Coupling M2ic;      ///< M²_ic = φ_giᵀ M²_gg φ_gc (2.29)
  DampingOptions damping;  ///< g, ω3, modal damping table (2.26)

  Eigen::Index ni() const noexcept { return Kb.rows(); }          ///< number of modes
  Eigen::Index nc() const noexcept { return Micb.cols(); }        ///< control surfaces
  Eigen::Index nl() const noexcept { return MLib.rows(); }        ///< load rows
  Eigen::Index ndv() const noexcept { return vb.size(); }         ///< design variables

  /// \brief A model of the given sizes with every matrix zero (M_b = I) and no design variables' effect.
  static DesignModel zeros(Eigen::Index ni, Eigen::Index nc, Eigen::Index nl, Eigen::Index ndv) {
    ASE_THROW_UNLESS(ni >= 0 && (NI == Eigen::Dynamic || ni == NI),
                     "ase::modal::DesignModel::zeros: argument 'ni' must be "
                         << (NI == Eigen::Dynamic ? std::string(">= 0") : std::to_string(NI)) << "; found " << ni);
    ASE_THROW_UNLESS(nc >= 0 && (NC == Eigen::Dynamic || nc == NC),
                     "ase::modal::DesignModel::zeros: argument 'nc' must be "
                         << (NC == Eigen::Dynamic ? std::string(">= 0") : std::to_string(NC)) << "; found " << nc);
    ASE_THROW_UNLESS(nl >= 0 && ndv >= 0, "ase::modal::DesignModel::zeros: arguments 'nl', 'ndv' must be >= 0; found "
                                              << nl << ", " << ndv);
    DesignModel m;
    m.Kb = Square::Zero(ni, ni);
    m.Mb = Square::Identity(ni, ni);
    m.Micb = Coupling::Zero(ni, nc);
    m.MLib = LoadModal::Zero(nl, ni);
    m.MLcb = LoadControl::Zero(nl, nc);
    m.DGKV.assign(size_t(ndv), Square::Zero(ni, ni));
    m.DGMV.assign(size_t(ndv), Square::Zero(ni, ni));
    m.vb = DesignVector::Zero(ndv);
    m.K2 = Square::Zero(ni, ni);
    m.M2 = Square::Zero(ni, ni);
    m.B2 = Square::Zero(ni, ni);
    m.M2ic = Coupling::Zero(ni, nc);
    return m;
  }

  /// \brief Throws ase::invalid_input unless every matrix has its shape, is finite,
  /// K_b, DGKV_i, DGMV_i, K², M², B² are symmetric, M_b is SPD, K_b is PSD (rigid-body
  /// modes allowed) and the damping options are valid.
  void validate(const char* where = "ase::modal::DesignModel") const {
    const Eigen::Index n = ni(), c = nc(), l = nl(), d = ndv();
    ASE_THROW_UNLESS(NI == Eigen::Dynamic || n == NI,
                     where << ": argument 'Kb' must be " << NI << " x " << NI << "; found " << n);
    validate::shape(where, "Kb", Kb, n, n);
    validate::shape(where, "Mb", Mb, n, n);
    validate::shape(where, "Micb", Micb, n, c);
    validate::shape(where, "MLib", MLib, l, n);
    validate::shape(where, "MLcb", MLcb, l, c);
    validate::shape(where, "K2", K2, n, n);
    validate::shape(where, "M2", M2, n, n);
    validate::shape(where, "B2", B2, n, n);
    validate::shape(where, "M2ic", M2ic, n, c);
    validate::finite(where, "vb", vb);
    validate::spd(where, "Mb", Mb);
    validate::spsd(where, "Kb", Kb, 1e-10);
    validate::finite(where, "Micb", Micb);
    validate::finite(where, "MLib", MLib);
    validate::finite(where, "MLcb", MLcb);
    validate::symmetric(where, "K2", K2);
    validate::symmetric(where, "M2", M2);
    validate::symmetric(where, "B2", B2);
    validate::finite(where, "K2", K2);
    validate::finite(where, "M2", M2);
    validate::finite(where, "B2", B2);
    validate::finite(where, "M2ic", M2ic);
    validate::size(where, "DGKV (number of design variables)", Eigen::Index(DGKV.size()), d);
    validate::size(where, "DGMV (number of design variables)", Eigen::Index(DGMV.size()), d);
    ASE_THROW_UNLESS(DGMVC.empty() || Eigen::Index(DGMVC.size()) == d,
                     where << ": argument 'DGMVC' must hold " << d << " matrices or none; found " << DGMVC.size());
    ASE_THROW_UNLESS(DGMVLI.empty() || Eigen::Index(DGMVLI.size()) == d,
                     where << ": argument 'DGMVLI' must hold " << d << " matrices or none; found " << DGMVLI.size());
    ASE_THROW_UNLESS(DGMVLC.empty() || Eigen::Index(DGMVLC.size()) == d,
                     where << ": argument 'DGMVLC' must hold " << d << " matrices or none; found " << DGMVLC.size());
    for (Eigen::Index i = 0; i < d; ++i) {
      const std::string s = "[" + std::to_string(i) + "]";
      validate::shape(where, "DGKV" + s, DGKV[size_t(i)], n, n);
      validate::shape(where, "DGMV" + s, DGMV[size_t(i)], n, n);
      validate::symmetric(where, "DGKV" + s, DGKV[size_t(i)]);
      validate::symmetric(where, "DGMV" + s, DGMV[size_t(i)]);
      validate::finite(where, "DGKV" + s, DGKV[size_t(i)]);
      validate::finite(where, "DGMV" + s, DGMV[size_t(i)]);
      if (!DGMVC.empty()) {
        validate::shape(where, "DGMVC" + s, DGMVC[size_t(i)], n, c);
        validate::finite(where, "DGMVC" + s, DGMVC[size_t(i)]);
      }
      if (!DGMVLI.empty()) {
        validate::shape(where, "DGMVLI" + s, DGMVLI[size_t(i)], l, n);
        validate::finite(where, "DGMVLI" + s, DGMVLI[size_t(i)]);
      }
      if (!DGMVLC.empty()) {
        validate::shape(where, "DGMVLC" + s, DGMVLC[size_t(i)], l, c);
        validate::finite(where, "DGMVLC" + s, DGMVLC[size_t(i)]);
      }
    }
    damping.validate(where);
  }

  /// \brief Checks a design vector: size n_dv and finite.
  template <class Derived>
  void check_design(const char* where, const Eigen::MatrixBase<Derived>& v) const {
    validate::size(where, "v", v.size(), ndv());
    validate::finite(where, "v", v);
  }

  /// \brief K_ii at design v, Eq. (2.10).
  Square Kii(const DesignVector& v) const {
    check_design("ase::modal::DesignModel::Kii", v);
    Square K = Kb;
    for (Eigen::Index i = 0; i < ndv(); ++i) K += (v(i) - vb(i)) * DGKV[size_t(i)];
    return K;
  }
  /// \brief M_ii at design v, Eq. (2.11).
  Square Mii(const DesignVector& v) const {
    check_design("ase::modal::DesignModel::Mii", v);
    Square M = Mb;
    for (Eigen::Index i = 0; i < ndv(); ++i) M += (v(i) - vb(i)) * DGMV[size_t(i)];
    return M;
  }
  /// \brief M_ic at design v, Eq. (2.14).
  Coupling Mic(const DesignVector& v) const {
    check_design("ase::modal::DesignModel::Mic", v);
    Coupling M = Micb;
    if (!DGMVC.empty())
      for (Eigen::Index i = 0; i < ndv(); ++i) M += (v(i) - vb(i)) * DGMVC[size_t(i)];
    return M;
  }
  /// \brief M_Li at design v, Eq. (2.35).
  LoadModal MLi(const DesignVector& v) const {
    check_design("ase::modal::DesignModel::MLi", v);
    LoadModal M = MLib;
    if (!DGMVLI.empty())
      for (Eigen::Index i = 0; i < ndv(); ++i) M += (v(i) - vb(i)) * DGMVLI[size_t(i)];
    return M;
  }
  /// \brief M_Lc at design v, Eq. (2.35).
  LoadControl MLc(const DesignVector& v) const {
    check_design("ase::modal::DesignModel::MLc", v);
    LoadControl M = MLcb;
    if (!DGMVLC.empty())
      for (Eigen::Index i = 0; i < ndv(); ++i) M += (v(i) - vb(i)) * DGMVLC[size_t(i)];
    return M;
  }

  /// \brief The same model in another scalar type (e.g. double -> dual).
  template <class NewScalar>
  DesignModel<NewScalar, NI, NC> cast() const {
    DesignModel<NewScalar, NI, NC> o;
    auto cv = [](const auto& m) { return matrix_cast<NewScalar>(m); };
    auto cvl = [&](const auto& list, auto& out) {
      out.clear();
      for (const auto& m : list) out.push_back(cv(m));
    };
    o.Kb = cv(Kb); o.Mb = cv(Mb); o.Micb = cv(Micb); o.MLib = cv(MLib); o.MLcb = cv(MLcb);
    cvl(DGKV, o.DGKV); cvl(DGMV, o.DGMV); cvl(DGMVC, o.DGMVC); cvl(DGMVLI, o.DGMVLI); cvl(DGMVLC, o.DGMVLC);
    o.vb = cv(vb); o.K2 = cv(K2); o.M2 = cv(M2); o.B2 = cv(B2); o.M2ic = cv(M2ic);
    o.damping = damping;
    return o;
  }
};

/// \brief g-set finite-element data of a design model (inputs of from_gset).
/// All matrices double; n_g structural DOF, n_i baseline modes, n_c control modes, n_L load modes.
struct GsetData {
  Eigen::MatrixXd phi_gi;   ///< baseline modes φ_gi (n_g x n_i), solving (2.1) at the baseline design
  Eigen::MatrixXd phi_gc;   ///< control modes φ_gc (n_g x n_c; may have 0 columns)
  Eigen::MatrixXd phi_gL;   ///< integration load modes φ_gL (n_g x n_L; may have 0 columns)
  Eigen::MatrixXd DKV0, DMV0;            ///< [DKV]_0, [DMV]_0 (2.4), (2.5): elements not designed
  std::vector<Eigen::MatrixXd> DKV, DMV; ///< [DKV]_i, [DMV]_i, one per design variable
  Eigen::MatrixXd K2gg, M2gg, B2gg;      ///< direct-input matrices (n_g x n_g; empty = zero)
  Eigen::VectorXd vb;                    ///< baseline design values
};

/// \brief Projects g-set data onto the baseline modes: DGKV_i, DGMV_i (2.7), (2.9),
/// DGMVC_i (2.13), DGMVLI_i = φ_gLᵀ DMV_i φ_gi and DGMVLC_i = φ_gLᵀ DMV_i φ_gc (2.35),
/// the baseline K_ii, M_ii (2.6), (2.8), M_ic (2.12), [M_Li M_Lc]_b (2.34) and the
/// direct-input K², M², B², M²_ic.
/// \tparam NI, NC compile-time sizes of the result (Dynamic by default)
template <int NI = Eigen::Dynamic, int NC = Eigen::Dynamic>
DesignModel<double, NI, NC> from_gset(const GsetData& g, const DampingOptions& damping = {}) {
  const char* w = "ase::modal::from_gset";
  const Eigen::Index ng = g.phi_gi.rows(), ni = g.phi_gi.cols();
  const Eigen::Index nc = g.phi_gc.cols(), nl = g.phi_gL.cols(), nd = g.vb.size();
  ASE_THROW_UNLESS(ng >= 1 && ni >= 1, w << ": argument 'phi_gi' must be non-empty; found " << ng << " x " << ni);
  validate::finite(w, "phi_gi", g.phi_gi);
  validate::shape(w, "phi_gc", g.phi_gc, ng, -1);
  validate::shape(w, "phi_gL", g.phi_gL, ng, -1);
  validate::finite(w, "phi_gc", g.phi_gc);
  validate::finite(w, "phi_gL", g.phi_gL);
  validate::shape(w, "DKV0", g.DKV0, ng, ng);
  validate::shape(w, "DMV0", g.DMV0, ng, ng);
  validate::finite(w, "DKV0", g.DKV0);
  validate::finite(w, "DMV0", g.DMV0);
  validate::finite(w, "vb", g.vb);
  validate::size(w, "DKV (number of design variables)", Eigen::Index(g.DKV.size()), nd);
  validate::size(w, "DMV (number of design variables)", Eigen::Index(g.DMV.size()), nd);
  for (Eigen::Index i = 0; i < nd; ++i) {
    const std::string s = "[" + std::to_string(i) + "]";
    validate::shape(w, "DKV" + s, g.DKV[size_t(i)], ng, ng);
    validate::shape(w, "DMV" + s, g.DMV[size_t(i)], ng, ng);
    validate::finite(w, "DKV" + s, g.DKV[size_t(i)]);
    validate::finite(w, "DMV" + s, g.DMV[size_t(i)]);
  }
  auto direct = [&](const Eigen::MatrixXd& X, const char* name) -> Eigen::MatrixXd {
    if (X.size() == 0) return Eigen::MatrixXd::Zero(ng, ng);
    validate::shape(w, name, X, ng, ng);
    validate::finite(w, name, X);
    return X;
  };
  const Eigen::MatrixXd K2 = direct(g.K2gg, "K2gg"), M2 = direct(g.M2gg, "M2gg"), B2 = direct(g.B2gg, "B2gg");

  using DM = DesignModel<double, NI, NC>;
  DM m = DM::zeros(ni, nc, nl, nd);
  const Eigen::MatrixXd& P = g.phi_gi;
  Eigen::MatrixXd Kgg = g.DKV0, Mgg = g.DMV0;  // (2.4), (2.5) at the baseline
  for (Eigen::Index i = 0; i < nd; ++i) {
    Kgg += g.vb(i) * g.DKV[size_t(i)];
    Mgg += g.vb(i) * g.DMV[size_t(i)];
  }
  m.Kb = P.transpose() * Kgg * P;             // (2.6)
  m.Mb = P.transpose() * Mgg * P;             // (2.8)
  m.Micb = P.transpose() * Mgg * g.phi_gc;    // (2.12)
  const Eigen::MatrixXd ML = g.phi_gL.transpose() * (Mgg + M2);  // (2.34)
  m.MLib = ML * P;
  m.MLcb = ML * g.phi_gc;
  m.DGMVC.assign(size_t(nd), DM::Coupling::Zero(ni, nc));
  m.DGMVLI.assign(size_t(nd), DM::LoadModal::Zero(nl, ni));
  m.DGMVLC.assign(size_t(nd), DM::LoadControl::Zero(nl, nc));
  for (Eigen::Index i = 0; i < nd; ++i) {
    const Eigen::MatrixXd& Dk = g.DKV[size_t(i)];
    const Eigen::MatrixXd& Dm = g.DMV[size_t(i)];
    m.DGKV[size_t(i)] = P.transpose() * Dk * P;                 // (2.7)
    m.DGMV[size_t(i)] = P.transpose() * Dm * P;                 // (2.9)
    m.DGMVC[size_t(i)] = P.transpose() * Dm * g.phi_gc;         // (2.13)
    m.DGMVLI[size_t(i)] = g.phi_gL.transpose() * Dm * P;        // (2.35)
    m.DGMVLC[size_t(i)] = g.phi_gL.transpose() * Dm * g.phi_gc; // (2.35)
  }
  m.vb = g.vb;
  m.K2 = P.transpose() * K2 * P;
  m.M2 = P.transpose() * M2 * P;
  m.B2 = P.transpose() * B2 * P;
  m.M2ic = P.transpose() * M2 * g.phi_gc;
  // Exact symmetry (round-off of the triple products)
  auto sym = [](typename DM::Square& X) { X = (0.5 * (X + X.transpose())).eval(); };
  sym(m.Kb); sym(m.Mb); sym(m.K2); sym(m.M2); sym(m.B2);
  for (auto& X : m.DGKV) sym(X);
  for (auto& X : m.DGMV) sym(X);
  m.damping = damping;
  m.validate(w);
  return m;
}

}  // namespace ase::modal
