#pragma once
/// \file plant.hpp
/// \brief The aeroelastic plant of Eqs. (4.1)-(4.9) with the gust extension
/// (7.2)-(7.6), third-order actuators (4.10)-(4.13) and the augmented plant
/// (4.14)-(4.15), (7.7).
///
/// \code
///   ase::FlightCondition fc{V, rho, b};
///   std::vector<ase::Sensor> sensors{{ase::SensorKind::acceleration, phi_y, "nz"}};
///   auto ae = ase::statespace::aeroelastic_plant(structure, approximation, fc, sensors);
///   auto p  = ase::statespace::augmented_plant(ae, {ase::Actuator{a1, a2, a3, "flap"}});
///   // p.ss is (4.14)-(4.15): inputs [u_ac; w_G; w_G'] , outputs the sensors
/// \endcode
///
/// The second row partition of the plant, rows n_h..2n_h-1 of [A_ae B_ae B_aw],
/// is kept as the block `Ap2` = -M̄⁻¹ Ã_p^(2) of Eq. (4.35) together with the
/// factorization of M̄, because it is the only part a structural design change
/// touches (Sec. 4.5).

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/actuator.hpp"
#include "ase/core/dims.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/sensor.hpp"
#include "ase/core/validate.hpp"
#include "ase/modal/generalized.hpp"
#include "ase/core/approximation.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/flight_condition.hpp"
#include "ase/statespace/state_space.hpp"

namespace ase::statespace {

// ase::Sensor and ase::SensorKind, Eqs. (4.6)-(4.8), are defined in ase/core/sensor.hpp
// (the model reader returns them).

// ase::Actuator, the third-order actuator of Eq. (4.10) {a1 (s²), a2 (s), a3}, is
// defined in ase/core/actuator.hpp (shared with rfa's physical weighting).

/// \brief Options of aeroelastic_plant().
struct PlantOptions {
  /// Fill state/input/output names. Turn off for an allocation-free build of a
  /// fixed-size plant (names are std::strings in std::vectors).
  bool names = true;
  /// Apply the modal update (4.2) with `structure.psi` (skipped when psi is empty).
  bool apply_psi = true;
  /// A_hG2 must vanish, Sec. 7.1: largest |A_hG2| allowed relative to max |A_n|.
  double gust_A2_rel_tol = 1e-12;
};

/// \brief The open-loop aeroelastic plant (4.5) with sensors (4.9) and gust
/// inputs (7.4)-(7.6), and the blocks its derivatives need.
///
/// `ss` has states [ξ; ξ̇; x_a] (2n_h + n_a), inputs [δ; δ̇; δ̈; w_G; ẇ_G]
/// (3n_c + 2n_G) and one output per sensor: A = A_ae, B = [B_ae B_aw],
/// C = C_ae, D = [D_ae C_aG].
/// \tparam Scalar double or ase::dual (the scalar of the structural matrices)
/// \tparam NH modes, \tparam NC control surfaces, \tparam NA aerodynamic lag
///         states, \tparam NG gust columns, \tparam NS sensors (each fixed or Dynamic)
template <class Scalar, int NH = Eigen::Dynamic, int NC = Eigen::Dynamic,
          int NA = Eigen::Dynamic, int NG = Eigen::Dynamic, int NS = Eigen::Dynamic>
struct AeroelasticPlant {
  using scalar_type = Scalar;
  /// states 2n_h + n_a
  static constexpr int NX = dim_sum<dim_scale<2, NH>, NA>;
  /// control inputs 3 n_c ([δ; δ̇; δ̈])
  static constexpr int NUC = dim_scale<3, NC>;
  /// gust inputs 2 n_G ([w_G; ẇ_G])
  static constexpr int NUG = dim_scale<2, NG>;
  /// all inputs
  static constexpr int NU = dim_sum<NUC, NUG>;
  /// columns of the second row partition [A_ae B_ae B_aw]
  static constexpr int NT = dim_sum<NX, NU>;
  using System = StateSpace<Scalar, NX, NU, NS>;
  using Square = Eigen::Matrix<Scalar, NH, NH>;

  System ss;                        ///< (4.5), (4.9), (7.4), (7.6)
  FlightCondition flight;           ///< flight condition the plant was built at
  double q = 0.0;                   ///< dynamic pressure ρV²/2
  Eigen::Index nh = 0, nc = 0, na = 0, ng = 0;  ///< partition sizes
  Square Mbar;                      ///< M̄ = M_hh + q b²/V² A_hh2, Eq. (4.5)
  Eigen::PartialPivLU<Square> Mbar_lu;  ///< factorization of M̄
  Eigen::Matrix<Scalar, NH, NT> At2;    ///< Ã_p^(2) of (4.35), with gust columns q/V A_hG0, qb/V² A_hG1
  Eigen::Matrix<Scalar, NH, NT> Ap2;    ///< A_p^(2) = -M̄⁻¹ Ã_p^(2), Eq. (4.35)
  Eigen::Matrix<Scalar, NS, NH> phi;    ///< sensor rows φ_y
  Eigen::Matrix<int, NS, 1> kind;       ///< int(SensorKind) per sensor

  Eigen::Index states() const noexcept { return ss.states(); }
  Eigen::Index sensors() const noexcept { return ss.outputs(); }
  /// True if sensor i is an accelerometer (its C and D rows depend on the design).
  bool is_acceleration(Eigen::Index i) const { return kind(i) == int(SensorKind::acceleration); }
};

namespace detail {

template <class S, class SA>
inline constexpr bool plant_scalars_ok = std::is_same_v<S, SA> || std::is_arithmetic_v<SA>;

// Allocation-free pre-checks: the std::string argument names of ase::validate
// are only built when a check fails (keeps fixed-size builds off the heap).
template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  using std::isfinite;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!isfinite(double(value_of(m.derived().coeff(i, j))))) return false;
  return true;
}
template <class Derived>
void check_matrix(const char* where, const char* arg, const Eigen::MatrixBase<Derived>& m,
                  Eigen::Index rows, Eigen::Index cols) {
  if ((rows >= 0 && m.rows() != rows) || (cols >= 0 && m.cols() != cols))
    validate::shape(where, arg, m, rows, cols);
  if (!all_finite(m)) validate::finite(where, arg, m);
}

inline std::string indexed(const char* base, Eigen::Index i) {
  return std::string(base) + "[" + std::to_string(i) + "]";
}

}  // namespace detail

/// \brief Builds the open-loop aeroelastic plant, Eqs. (4.1)-(4.9), with the gust
/// inputs of Eqs. (7.2)-(7.6) when the approximation has gust columns.
///
/// The approximation holds the coefficients of (3.2) in the baseline modes; when
/// `options.apply_psi` and `structure.psi` is set they are updated by (4.2):
/// A_hh = ψᵀA_iiψ, A_hc = ψᵀA_ic, A_hG = ψᵀA_iG, D_h = ψᵀD_i, E_h = E_iψ.
/// \tparam NA, NG, NS compile-time aerodynamic states, gust columns and sensors
///         (Dynamic, or fixed and then checked against the data)
/// \param structure h-set matrices M_hh K_hh B_hh M_hc of Eqs. (2.23)-(2.29)
/// \param approximation rational approximation (3.2); rows [h; L], columns [h c G]
/// \param fc flight condition: V, ρ (q = ρV²/2) and the semichord b of the approximation
/// \param sensors zero or more sensors (4.6)-(4.8), φ_y of length n_h
/// \throws ase::invalid_input on inconsistent sizes, non-finite entries, a
///         non-negative lag root, A_hG2 ≠ 0 or a singular M̄.
template <int NA = Eigen::Dynamic, int NG = Eigen::Dynamic, int NS = Eigen::Dynamic, class S,
          int NH, int NC, class SA>
AeroelasticPlant<S, NH, NC, NA, NG, NS> aeroelastic_plant(
    const modal::GeneralizedMatrices<S, NH, NC>& structure,
    const rfa::Approximation<SA>& approximation, const FlightCondition& fc,
    const std::vector<Sensor>& sensors = {}, const PlantOptions& options = {}) {
  static_assert(detail::plant_scalars_ok<S, SA>,
                "ase::statespace::aeroelastic_plant: the approximation's scalar must be the structure's "
                "scalar or a plain floating type");
  constexpr const char* where = "ase::statespace::aeroelastic_plant";
  using Plant = AeroelasticPlant<S, NH, NC, NA, NG, NS>;
  using Sq = Eigen::Matrix<S, NH, NH>;
  using std::abs;
  fc.validate(where);
  const rfa::Approximation<SA>& ap = approximation;

  // ---- sizes and validation --------------------------------------------------
  const Eigen::Index nh = structure.Khh.rows();
  const Eigen::Index nc = structure.Mhc.cols();
  detail::check_matrix(where, "structure.Khh", structure.Khh, nh, nh);
  detail::check_matrix(where, "structure.Mhh", structure.Mhh, nh, nh);
  detail::check_matrix(where, "structure.Bhh", structure.Bhh, nh, nh);
  detail::check_matrix(where, "structure.Mhc", structure.Mhc, nh, nc);
  ASE_THROW_UNLESS(ap.nh == nh, where << ": argument 'approximation' must have nh = " << nh
                                      << " (the structure's modes); found nh = " << ap.nh);
  ASE_THROW_UNLESS(ap.nc == nc, where << ": argument 'approximation' must have nc = " << nc
                                      << " (the structure's control surfaces); found nc = "
                                      << ap.nc);
  ASE_THROW_UNLESS(ap.ng >= 0 && ap.nl >= 0,
                   where << ": argument 'approximation' must have ng, nl >= 0; found ng = "
                         << ap.ng << ", nl = " << ap.nl);
  const Eigen::Index ng = ap.ng, na = ap.aero_states();
  const Eigen::Index rows = ap.nh + ap.nl, cols = ap.nh + ap.nc + ap.ng;
  detail::check_matrix(where, "approximation.A0", ap.A0, rows, cols);
  detail::check_matrix(where, "approximation.A1", ap.A1, rows, cols);
  detail::check_matrix(where, "approximation.A2", ap.A2, rows, cols);
  detail::check_matrix(where, "approximation.D", ap.D, rows, na);
  detail::check_matrix(where, "approximation.E", ap.E, na, cols);
  detail::check_matrix(where, "approximation.R", ap.R, na, 1);
  for (Eigen::Index j = 0; j < na; ++j)
    ASE_THROW_UNLESS(value_of(ap.R(j)) < 0,
                     where << ": argument 'approximation.R' must have negative entries (stable "
                              "lag roots); found R["
                           << j << "] = " << value_of(ap.R(j)));
  ASE_THROW_UNLESS(NA == Eigen::Dynamic || na == NA,
                   where << ": template argument NA = " << NA
                         << " must equal the approximation's aerodynamic states; found " << na);
  ASE_THROW_UNLESS(NG == Eigen::Dynamic || ng == NG,
                   where << ": template argument NG = " << NG
                         << " must equal the approximation's gust columns; found " << ng);
  const Eigen::Index ns = Eigen::Index(sensors.size());
  ASE_THROW_UNLESS(NS == Eigen::Dynamic || ns == NS,
                   where << ": template argument NS = " << NS
                         << " must equal the number of sensors; found " << ns);
  for (Eigen::Index i = 0; i < ns; ++i) {
    const Sensor& sn = sensors[std::size_t(i)];
    ASE_THROW_UNLESS(sn.phi_y.size() == nh, where << ": argument 'sensors[" << i << "].phi_y' ("
                                                  << sn.name << ") must have " << nh
                                                  << " entries (one per mode); found "
                                                  << sn.phi_y.size());
    detail::check_matrix(where, "sensors.phi_y", sn.phi_y, 1, nh);
    const int k = int(sn.kind);
    ASE_THROW_UNLESS(k >= 0 && k <= 2, where << ": argument 'sensors[" << i
                                             << "].kind' must be displacement, velocity or "
                                                "acceleration; found "
                                             << k);
  }
  if (ng > 0) {
    double scale = 1.0, worst = 0.0;
    for (Eigen::Index j = 0; j < cols; ++j)
      for (Eigen::Index i = 0; i < rows; ++i) {
        scale = std::max({scale, double(abs(value_of(ap.A0(i, j)))),
                          double(abs(value_of(ap.A1(i, j)))), double(abs(value_of(ap.A2(i, j))))});
      }
    for (Eigen::Index j = nh + nc; j < cols; ++j)
      for (Eigen::Index i = 0; i < nh; ++i)
        worst = std::max(worst, double(abs(value_of(ap.A2(i, j)))));
    ASE_THROW_UNLESS(worst <= options.gust_A2_rel_tol * scale,
                     where << ": argument 'approximation' must have A_hG2 = 0 (constrain the "
                              "gust columns, Sec. 7.1); found max |A_hG2| = "
                           << worst);
  }
  const bool psi_on = options.apply_psi && structure.psi.size() > 0;
  if (psi_on) {
    detail::check_matrix(where, "structure.psi", structure.psi, nh, nh);
  }

  // ---- coefficient blocks in the h-set modes, Eq. (4.2) ------------------------
  const double V = fc.velocity, b = fc.semichord, q = fc.dynamic_pressure();
  const double bV = b / V, bV2 = bV * bV;
  auto hh = [&](const auto& M) {
    Sq a = M.block(0, 0, nh, nh).template cast<S>();
    if (psi_on) {
      const Sq t = structure.psi.transpose() * a;
      a.noalias() = t * structure.psi;
    }
    return a;
  };
  auto hc = [&](const auto& M, Eigen::Index c0, Eigen::Index n) {
    Eigen::Matrix<S, NH, Eigen::Dynamic, (NH == 1 ? Eigen::RowMajor : Eigen::ColMajor), NH,
                  dim_max<NC, NG>>
        a =
        M.block(0, c0, nh, n).template cast<S>();
    if (psi_on) {
      const decltype(a) t = structure.psi.transpose() * a;
      a = t;
    }
    return a;
  };

  Plant p;
  p.flight = fc;
  p.q = q;
  p.nh = nh;
  p.nc = nc;
  p.na = na;
  p.ng = ng;
  const Eigen::Index nx = 2 * nh + na, nuc = 3 * nc, nu = nuc + 2 * ng, nt = nx + nu;

  // Ã_p^(2), Eq. (4.35), extended by the gust columns of (7.4)
  p.At2.setZero(nh, nt);
  p.At2.block(0, 0, nh, nh) = structure.Khh + q * hh(ap.A0);
  p.At2.block(0, nh, nh, nh) = structure.Bhh + (q * bV) * hh(ap.A1);
  {
    Eigen::Matrix<S, NH, NA> dh = ap.D.block(0, 0, nh, na).template cast<S>();
    if (psi_on) {
      const Eigen::Matrix<S, NH, NA> t = structure.psi.transpose() * dh;
      dh = t;
    }
    p.At2.block(0, 2 * nh, nh, na) = q * dh;
  }
  if (nc > 0) {
    p.At2.block(0, nx, nh, nc) = q * hc(ap.A0, nh, nc);
    p.At2.block(0, nx + nc, nh, nc) = (q * bV) * hc(ap.A1, nh, nc);
    p.At2.block(0, nx + 2 * nc, nh, nc) = structure.Mhc + (q * bV2) * hc(ap.A2, nh, nc);
  }
  if (ng > 0) {
    p.At2.block(0, nx + nuc, nh, ng) = (q / V) * hc(ap.A0, nh + nc, ng);
    p.At2.block(0, nx + nuc + ng, nh, ng) = (q * b / (V * V)) * hc(ap.A1, nh + nc, ng);
  }
  p.Mbar = structure.Mhh + (q * bV2) * hh(ap.A2);
  p.Mbar_lu.compute(p.Mbar);
  {
    double rc = 1.0;
    for (Eigen::Index i = 0; i < nh; ++i) {
      const double d = double(value_of(p.Mbar_lu.matrixLU()(i, i)));
      if (d == 0.0 || !std::isfinite(d)) rc = 0.0;
    }
    if (rc > 0.0 && nh > 0) rc = double(value_of(p.Mbar_lu.rcond()));
    ASE_THROW_UNLESS(rc > 1e3 * constants<double>::epsilon(),
                     where << ": argument 'structure.Mhh' must make M̄ = M_hh + q b²/V² A_hh2 "
                              "invertible (Eq. 4.5); found reciprocal condition "
                           << rc);
  }
  p.Ap2 = -p.Mbar_lu.solve(p.At2);

  // ---- (4.5) and (7.4) ---------------------------------------------------------
  typename Plant::System& ss = p.ss;
  ss.A.setZero(nx, nx);
  ss.B.setZero(nx, nu);
  ss.A.block(0, nh, nh, nh).setIdentity();
  ss.A.block(nh, 0, nh, nx) = p.Ap2.block(0, 0, nh, nx);
  // no input columns: B is empty (null data), and a block of it at a nonzero offset is
  // undefined pointer arithmetic (UBSan: "applying non-zero offset to null pointer")
  if (nu > 0) ss.B.block(nh, 0, nh, nu) = p.Ap2.block(0, nx, nh, nu);
  {
    Eigen::Matrix<S, NA, NH> eh = ap.E.block(0, 0, na, nh).template cast<S>();
    if (psi_on) {
      const Eigen::Matrix<S, NA, NH> t = eh * structure.psi;
      eh = t;
    }
    ss.A.block(2 * nh, nh, na, nh) = eh;
  }
  for (Eigen::Index j = 0; j < na; ++j) ss.A(2 * nh + j, 2 * nh + j) = S(ap.R(j)) / bV;
  if (nc > 0) ss.B.block(2 * nh, nc, na, nc) = ap.E.block(0, nh, na, nc).template cast<S>();
  if (ng > 0)
    ss.B.block(2 * nh, nuc + ng, na, ng) = ap.E.block(0, nh + nc, na, ng).template cast<S>() / V;

  // ---- sensors (4.6)-(4.9), (7.5)-(7.6) ------------------------------------------
  p.phi.resize(ns, nh);
  p.kind.resize(ns);
  ss.C.setZero(ns, nx);
  ss.D.setZero(ns, nu);
  for (Eigen::Index i = 0; i < ns; ++i) {
    const Sensor& sn = sensors[std::size_t(i)];
    for (Eigen::Index j = 0; j < nh; ++j) p.phi(i, j) = S(sn.phi_y(j));
    p.kind(i) = int(sn.kind);
    switch (sn.kind) {
      case SensorKind::displacement: ss.C.block(i, 0, 1, nh) = p.phi.row(i); break;
      case SensorKind::velocity: ss.C.block(i, nh, 1, nh) = p.phi.row(i); break;
      case SensorKind::acceleration:
        ss.C.row(i).noalias() = p.phi.row(i) * p.Ap2.block(0, 0, nh, nx);
        if (nu > 0) ss.D.row(i).noalias() = p.phi.row(i) * p.Ap2.block(0, nx, nh, nu);
        break;
    }
  }

  if (options.names) {
    ss.state_names.clear();
    for (Eigen::Index j = 0; j < nh; ++j) ss.state_names.push_back(detail::indexed("xi", j));
    for (Eigen::Index j = 0; j < nh; ++j) ss.state_names.push_back(detail::indexed("xi_dot", j));
    for (Eigen::Index j = 0; j < na; ++j) ss.state_names.push_back(detail::indexed("xa", j));
    ss.input_names.clear();
    for (const char* base : {"delta", "delta_dot", "delta_ddot"})
      for (Eigen::Index j = 0; j < nc; ++j) ss.input_names.push_back(detail::indexed(base, j));
    for (const char* base : {"wG", "wG_dot"})
      for (Eigen::Index j = 0; j < ng; ++j) ss.input_names.push_back(detail::indexed(base, j));
    ss.output_names.clear();
    for (Eigen::Index i = 0; i < ns; ++i) {
      const std::string& nm = sensors[std::size_t(i)].name;
      ss.output_names.push_back(nm.empty() ? detail::indexed("y", i) : nm);
    }
  }
  return p;
}

/// \brief The plant (4.5)-(4.9) augmented by the actuators, Eqs. (4.14)-(4.15), (7.7).
///
/// `ss` has states [x_ae; x_ac] with x_ac = [δ; δ̇; δ̈], inputs [u_ac; w_G; ẇ_G]
/// (n_c + 2n_G), outputs the sensors; D = [0 C_Ga] (no feed-through from u_ac).
/// \tparam Scalar, NH, NC, NA, NG, NS as in AeroelasticPlant
template <class Scalar, int NH = Eigen::Dynamic, int NC = Eigen::Dynamic,
          int NA = Eigen::Dynamic, int NG = Eigen::Dynamic, int NS = Eigen::Dynamic>
struct AugmentedPlant {
  using scalar_type = Scalar;
  using AE = AeroelasticPlant<Scalar, NH, NC, NA, NG, NS>;
  /// states 2n_h + n_a + 3n_c
  static constexpr int NX = dim_sum<AE::NX, dim_scale<3, NC>>;
  /// inputs n_c + 2n_G
  static constexpr int NU = dim_sum<NC, AE::NUG>;
  using System = StateSpace<Scalar, NX, NU, NS>;

  AE ae;                                ///< the aeroelastic plant and its blocks
  System ss;                            ///< (4.14)-(4.15), (7.7)
  Eigen::Matrix<double, NC, 3> a;       ///< actuator coefficients [a1 a2 a3] per row

  Eigen::Index nh() const noexcept { return ae.nh; }
  Eigen::Index nc() const noexcept { return ae.nc; }
  Eigen::Index na() const noexcept { return ae.na; }
  Eigen::Index ng() const noexcept { return ae.ng; }
  Eigen::Index states() const noexcept { return ss.states(); }
};

/// \brief State-space model of n_c third-order actuators, Eqs. (4.11)-(4.13):
/// states and outputs x_ac = [δ; δ̇; δ̈], inputs u_ac.
/// \tparam NC number of actuators (fixed or Dynamic)
template <int NC = Eigen::Dynamic>
StateSpace<double, dim_scale<3, NC>, NC, dim_scale<3, NC>> actuator_model(
    const std::vector<Actuator>& actuators) {
  constexpr const char* where = "ase::statespace::actuator_model";
  const Eigen::Index nc = Eigen::Index(actuators.size());
  ASE_THROW_UNLESS(NC == Eigen::Dynamic || nc == NC,
                   where << ": template argument NC = " << NC
                         << " must equal the number of actuators; found " << nc);
  StateSpace<double, dim_scale<3, NC>, NC, dim_scale<3, NC>> s;
  s.A.setZero(3 * nc, 3 * nc);
  s.B.setZero(3 * nc, nc);
  s.C.setIdentity(3 * nc, 3 * nc);
  s.D.setZero(3 * nc, nc);
  s.A.block(0, nc, 2 * nc, 2 * nc).setIdentity();
  for (Eigen::Index i = 0; i < nc; ++i) {
    const Actuator& ac = actuators[std::size_t(i)];
    ac.validate(where, i);
    s.A(2 * nc + i, i) = -ac.a3;
    s.A(2 * nc + i, nc + i) = -ac.a2;
    s.A(2 * nc + i, 2 * nc + i) = -ac.a1;
    s.B(2 * nc + i, i) = ac.a3;
  }
  return s;
}

/// \brief Augments the aeroelastic plant with its actuators, Eqs. (4.14)-(4.15)
/// (and (7.7) when the plant has gust inputs).
/// \param plant the output of aeroelastic_plant()
/// \param actuators one per control surface (n_c), Eq. (4.10)
/// \param options only `options.names` is used
template <class S, int NH, int NC, int NA, int NG, int NS>
AugmentedPlant<S, NH, NC, NA, NG, NS> augmented_plant(
    const AeroelasticPlant<S, NH, NC, NA, NG, NS>& plant, const std::vector<Actuator>& actuators,
    const PlantOptions& options = {}) {
  constexpr const char* where = "ase::statespace::augmented_plant";
  const Eigen::Index nc = plant.nc;
  ASE_THROW_UNLESS(Eigen::Index(actuators.size()) == nc,
                   where << ": argument 'actuators' must hold one actuator per control surface ("
                         << nc << "); found " << actuators.size());
  AugmentedPlant<S, NH, NC, NA, NG, NS> out;
  out.ae = plant;
  const Eigen::Index nxa = plant.ss.states(), ns = plant.ss.outputs();
  const Eigen::Index nuc = 3 * nc, nug = 2 * plant.ng;
  const Eigen::Index nx = nxa + nuc, nu = nc + nug;
  out.a.resize(nc, 3);
  out.ss.A.setZero(nx, nx);
  out.ss.B.setZero(nx, nu);
  out.ss.C.setZero(ns, nx);
  out.ss.D.setZero(ns, nu);
  out.ss.A.block(0, 0, nxa, nxa) = plant.ss.A;
  out.ss.A.block(0, nxa, nxa, nuc) = plant.ss.B.block(0, 0, nxa, nuc);
  out.ss.A.block(nxa, nxa + nc, 2 * nc, 2 * nc).setIdentity();
  for (Eigen::Index i = 0; i < nc; ++i) {
    const Actuator& ac = actuators[std::size_t(i)];
    ac.validate(where, i);
    out.a(i, 0) = ac.a1;
    out.a(i, 1) = ac.a2;
    out.a(i, 2) = ac.a3;
    const Eigen::Index r = nxa + 2 * nc + i;
    out.ss.A(r, nxa + i) = -ac.a3;
    out.ss.A(r, nxa + nc + i) = -ac.a2;
    out.ss.A(r, nxa + 2 * nc + i) = -ac.a1;
    out.ss.B(r, i) = ac.a3;
  }
  if (nug > 0) {
    out.ss.B.block(0, nc, nxa, nug) = plant.ss.B.block(0, nuc, nxa, nug);
    out.ss.D.block(0, nc, ns, nug) = plant.ss.D.block(0, nuc, ns, nug);
  }
  out.ss.C.block(0, 0, ns, nxa) = plant.ss.C;
  out.ss.C.block(0, nxa, ns, nuc) = plant.ss.D.block(0, 0, ns, nuc);
  if (options.names && Eigen::Index(plant.ss.state_names.size()) == nxa) {
    out.ss.state_names = plant.ss.state_names;
    for (Eigen::Index k = 0; k < nuc; ++k)
      out.ss.state_names.push_back(plant.ss.input_names[std::size_t(k)]);
    out.ss.input_names.clear();
    for (Eigen::Index i = 0; i < nc; ++i) {
      const std::string& nm = actuators[std::size_t(i)].name;
      out.ss.input_names.push_back(nm.empty() ? detail::indexed("u_ac", i) : nm);
    }
    for (Eigen::Index k = 0; k < nug; ++k)
      out.ss.input_names.push_back(plant.ss.input_names[std::size_t(nuc + k)]);
    out.ss.output_names = plant.ss.output_names;
  }
  return out;
}

}  // namespace ase::statespace

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#define ASE_INSTANTIATION_UNIT ASE_INSTANTIATE_STATESPACE_PLANT
#include "ase/core/instantiation.hpp"
#ifdef ASE_INST_
namespace ase::statespace {
ASE_INST_ AeroelasticPlant<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> aeroelastic_plant<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, double, Eigen::Dynamic, Eigen::Dynamic, double>(const modal::GeneralizedMatrices<double, Eigen::Dynamic, Eigen::Dynamic>&, const rfa::Approximation<double>&, const FlightCondition&, const std::vector<Sensor>&, const PlantOptions&);
ASE_INST_ AugmentedPlant<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> augmented_plant<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>(const AeroelasticPlant<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>&, const std::vector<Actuator>&, const PlantOptions&);
}  // namespace ase::statespace
#undef ASE_INST_
#endif
