#pragma once
/// \file derivatives.hpp
/// \brief System-matrix derivatives of Sec. 4.5-4.6: ∂A_p^(2)/∂v (4.35)-(4.37),
/// the resulting ∂A_v, ∂C_v (4.38), ∂Ā_v (4.34), the actuator effectiveness
/// G_p(0) (4.39) and its sensitivity (4.40).
///
/// \code
///   // per design variable i, from the chapter-2 design model (any source of plain matrices):
///   auto dAp2 = ase::statespace::plant_derivative(plant, dKhh[i], dMhh[i], dMhc[i], dBhh[i]);  // (4.36)
///   auto dv   = ase::statespace::vehicle_derivative(vehicle, dAp2);                              // ∂A_v, ∂C_v
///   auto dcl  = ase::statespace::closed_loop_derivative(cl, dv);                                 // (4.34)
/// \endcode
///
/// Only rows n_h..2n_h-1 of the plant depend on the structure (the second row
/// partition A_p^(2) = -M̄⁻¹ Ã_p^(2)), so a derivative is carried as the n_h-row
/// block ∂A_p^(2) and expanded where it enters.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/statespace/closed_loop.hpp"
#include "ase/statespace/plant.hpp"

namespace ase::statespace {

/// \brief ∂A_p^(2)/∂v_i of Eq. (4.36), extended by the damping derivative:
/// \f[ \partial A_p^{(2)} = -\bar M^{-1}\left(\partial M_{hh} A_p^{(2)} +
///     [\partial K_{hh}\; \partial B_{hh}\; 0\; 0\; 0\; \partial M_{hc}\; 0_G]\right) \f]
/// (Ā_p^(2) columns: ξ, ξ̇, x_a, δ, δ̇, δ̈, w_G, ẇ_G). M̄'s aerodynamic part does not
/// depend on the structure, so ∂M̄ = ∂M_hh (4.37).
/// \param dKhh, dMhh, dBhh n_h x n_h (dBhh may be empty = zero)
/// \param dMhc n_h x n_c (may be empty = zero)
/// \return n_h x (2n_h + n_a + 3n_c + 2n_G)
template <class S, int NH, int NC, int NA, int NG, int NS, class DK, class DM, class DC, class DB>
Eigen::Matrix<S, NH, AeroelasticPlant<S, NH, NC, NA, NG, NS>::NT> plant_derivative(
    const AeroelasticPlant<S, NH, NC, NA, NG, NS>& plant, const Eigen::MatrixBase<DK>& dKhh,
    const Eigen::MatrixBase<DM>& dMhh, const Eigen::MatrixBase<DC>& dMhc,
    const Eigen::MatrixBase<DB>& dBhh) {
  constexpr const char* where = "ase::statespace::plant_derivative";
  const Eigen::Index nh = plant.nh, nc = plant.nc, nx = plant.ss.states();
  validate::shape(where, "dKhh", dKhh, nh, nh);
  validate::shape(where, "dMhh", dMhh, nh, nh);
  if (dBhh.size() > 0) validate::shape(where, "dBhh", dBhh, nh, nh);
  if (dMhc.size() > 0) validate::shape(where, "dMhc", dMhc, nh, nc);
  validate::finite(where, "dKhh", dKhh);
  validate::finite(where, "dMhh", dMhh);
  validate::finite(where, "dBhh", dBhh);
  validate::finite(where, "dMhc", dMhc);
  using Out = Eigen::Matrix<S, NH, AeroelasticPlant<S, NH, NC, NA, NG, NS>::NT>;
  Out rhs = dMhh.template cast<S>() * plant.Ap2;
  rhs.block(0, 0, nh, nh) += dKhh.template cast<S>();
  if (dBhh.size() > 0) rhs.block(0, nh, nh, nh) += dBhh.template cast<S>();
  if (dMhc.size() > 0 && nc > 0) rhs.block(0, nx + 2 * nc, nh, nc) += dMhc.template cast<S>();
  Out d = -plant.Mbar_lu.solve(rhs);
  return d;
}

/// \brief plant_derivative() on the augmented plant's aeroelastic part.
template <class S, int NH, int NC, int NA, int NG, int NS, class DK, class DM, class DC, class DB>
Eigen::Matrix<S, NH, AeroelasticPlant<S, NH, NC, NA, NG, NS>::NT> plant_derivative(
    const AugmentedPlant<S, NH, NC, NA, NG, NS>& plant, const Eigen::MatrixBase<DK>& dKhh,
    const Eigen::MatrixBase<DM>& dMhh, const Eigen::MatrixBase<DC>& dMhc,
    const Eigen::MatrixBase<DB>& dBhh) {
  return plant_derivative(plant.ae, dKhh, dMhh, dMhc, dBhh);
}

/// \brief Derivatives of the augmented plant matrices (4.14)-(4.15), (7.7).
template <class S>
struct PlantDerivative {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  Mat dA;   ///< ∂A_p: nonzero only in rows n_h..2n_h-1
  Mat dBw;  ///< ∂B_pw (gust columns): nonzero only in rows n_h..2n_h-1
  Mat dC;   ///< ∂C_p: nonzero only in acceleration-sensor rows, φ_y ∂A_p^(2) (Eq. 4.38)
  Mat dCw;  ///< ∂C_Ga: acceleration rows of the gust feed-through
  /// ∂B_p, ∂D_p of the command inputs [δ; δ̇; δ̈] of an aeroelastic plant without actuators
  /// (rows n_h..2n_h-1, acceleration rows); empty (zero) for the augmented plant.
  Mat dB, dD;
};

namespace detail {

// nu_ae: command columns of dAp2 that are plant inputs (3 n_c without actuators, else 0)
template <class S, class DA, class Phi>
PlantDerivative<S> expand_plant_derivative(Eigen::Index nh, Eigen::Index nxp, Eigen::Index ng,
                                           const Phi& phi, const std::vector<int>& kind,
                                           const DA& dAp2, Eigen::Index nu_ae = 0) {
  using Mat = typename PlantDerivative<S>::Mat;
  const Eigen::Index ns = Eigen::Index(kind.size());
  PlantDerivative<S> d;
  d.dA = Mat::Zero(nxp, nxp);
  d.dA.middleRows(nh, nh) = dAp2.leftCols(nxp);
  d.dBw = Mat::Zero(nxp, 2 * ng);
  d.dBw.middleRows(nh, nh) = dAp2.rightCols(2 * ng);
  d.dC = Mat::Zero(ns, nxp);
  d.dCw = Mat::Zero(ns, 2 * ng);
  for (Eigen::Index i = 0; i < ns; ++i)
    if (kind[std::size_t(i)] == int(SensorKind::acceleration)) {
      d.dC.row(i) = phi.row(i) * dAp2.leftCols(nxp);
      d.dCw.row(i) = phi.row(i) * dAp2.rightCols(2 * ng);
    }
  if (nu_ae > 0) {
    d.dB = Mat::Zero(nxp, nu_ae);
    d.dB.middleRows(nh, nh) = dAp2.middleCols(nxp, nu_ae);
    d.dD = Mat::Zero(ns, nu_ae);
    for (Eigen::Index i = 0; i < ns; ++i)
      if (kind[std::size_t(i)] == int(SensorKind::acceleration)) d.dD.row(i) = phi.row(i) * dAp2.middleCols(nxp, nu_ae);
  }
  return d;
}

}  // namespace detail

/// \brief ∂A_p, ∂B_pw, ∂C_p, ∂C_Ga of the augmented plant from ∂A_p^(2).
template <class S, int NH, int NC, int NA, int NG, int NS, class DA>
PlantDerivative<S> augmented_plant_derivative(const AugmentedPlant<S, NH, NC, NA, NG, NS>& plant,
                                              const Eigen::MatrixBase<DA>& dAp2) {
  const Eigen::Index nxp = plant.ss.states(), ng = plant.ng(), nh = plant.nh();
  validate::shape("ase::statespace::augmented_plant_derivative", "dAp2", dAp2, nh, nxp + 2 * ng);
  std::vector<int> kind(std::size_t(plant.ae.kind.size()));
  for (Eigen::Index i = 0; i < plant.ae.kind.size(); ++i) kind[std::size_t(i)] = plant.ae.kind(i);
  const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> phi = plant.ae.phi;
  return detail::expand_plant_derivative<S>(nh, nxp, ng, phi, kind, dAp2.derived());
}

/// \brief Derivatives of the gain-open vehicle (4.29) and its gust matrices (7.8).
template <class S>
struct VehicleDerivative {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  Mat dA;   ///< ∂A_v
  Mat dC;   ///< ∂C_v, Eq. (4.38) (zero unless acceleration sensors are used)
  Mat dBw;  ///< ∂B_vw
  Mat dCw;  ///< ∂C_Gv
  /// ∂B_v, ∂D_v: empty (zero) on the augmented plant; on an aeroelastic plant without
  /// actuators the columns of [δ; δ̇; δ̈] (Vehicle::nu_ae > 0)
  Mat dB, dD;
  PlantDerivative<S> plant;  ///< the plant's derivative it was formed from (every sensor row)
};

/// \brief ∂A_v and ∂C_v (4.38) (and the gust matrices) from ∂A_p^(2) of (4.36).
///
/// With fixed connections in connection order (I_pc = I_cp = I):
/// ∂A_v = [∂A_p + B_p2 D_c22 ∂C_p2, 0; B_c2 ∂C_p2, 0], ∂C_v = [∂C_p1, 0; D_c12 ∂C_p2, 0].
/// The terms with ∂C_p2 appear when an accelerometer is fixed-connected to the
/// control system; the manual's remark after (4.37) assumes none is.
/// On an aeroelastic plant without actuators (v.nu_ae > 0) also
/// ∂B_v = [∂B_p1; B_c2 ∂D_p2], ∂D_v = [∂D_p11; D_c12 ∂D_p21] for the inputs [δ; δ̇; δ̈].
/// \param dAp2 n_h x (n_xp + nu_ae + 2 n_G): plant_derivative() of the plant the vehicle was built on
template <class S, class DA>
VehicleDerivative<S> vehicle_derivative(const Vehicle<S>& v, const Eigen::MatrixBase<DA>& dAp2) {
  using Mat = typename Vehicle<S>::Mat;
  validate::shape("ase::statespace::vehicle_derivative", "dAp2", dAp2, v.nh, v.nxp + v.nu_ae + 2 * v.ng);
  const PlantDerivative<S> dp =
      detail::expand_plant_derivative<S>(v.nh, v.nxp, v.ng, v.phi, v.kind, dAp2.derived(), v.nu_ae);
  const Mat dCp1 = detail::pick_rows<Mat>(dp.dC, v.yp1), dCp2 = detail::pick_rows<Mat>(dp.dC, v.yp2);
  const Mat dCG1 = detail::pick_rows<Mat>(dp.dCw, v.yp1), dCG2 = detail::pick_rows<Mat>(dp.dCw, v.yp2);
  const Mat Dc22 = v.Dc22.template cast<S>(), Bc2 = v.Bc2.template cast<S>(),
            Dc12 = v.Dc12.template cast<S>();
  const Eigen::Index nx = v.nxp + v.nxc, ny = v.outputs(), np1 = Eigen::Index(v.yp1.size());
  VehicleDerivative<S> d;
  d.dA = Mat::Zero(nx, nx);
  if (detail::has_entries(d.dA)) {
    d.dA.topLeftCorner(v.nxp, v.nxp) = dp.dA + v.Bp2 * (Dc22 * dCp2);
    d.dA.bottomLeftCorner(v.nxc, v.nxp) = Bc2 * dCp2;
  }
  d.dC = Mat::Zero(ny, nx);
  if (detail::has_entries(d.dC)) {
    d.dC.topLeftCorner(np1, v.nxp) = dCp1;
    d.dC.bottomLeftCorner(ny - np1, v.nxp) = Dc12 * dCp2;
  }
  d.dBw = Mat::Zero(nx, 2 * v.ng);
  if (detail::has_entries(d.dBw)) {
    d.dBw.topRows(v.nxp) = dp.dBw + v.Bp2 * (Dc22 * dCG2);
    d.dBw.bottomRows(v.nxc) = Bc2 * dCG2;
  }
  d.dCw = Mat::Zero(ny, 2 * v.ng);
  if (detail::has_entries(d.dCw)) {
    d.dCw.topRows(np1) = dCG1;
    d.dCw.bottomRows(ny - np1) = Dc12 * dCG2;
  }
  if (v.nu_ae > 0) {
    const Eigen::Index nu = v.inputs(), nu1 = Eigen::Index(v.up1.size());
    const Mat dDu1 = detail::pick_cols<Mat>(dp.dD, v.up1);
    const Mat dDp1 = detail::pick_rows<Mat>(dDu1, v.yp1), dDp2 = detail::pick_rows<Mat>(dDu1, v.yp2);
    d.dB = Mat::Zero(nx, nu);
    if (detail::has_entries(d.dB)) {
      d.dB.topLeftCorner(v.nxp, nu1) = detail::pick_cols<Mat>(dp.dB, v.up1);
      d.dB.bottomLeftCorner(v.nxc, nu1) = Bc2 * dDp2;
    }
    d.dD = Mat::Zero(ny, nu);
    if (detail::has_entries(d.dD)) {
      d.dD.topLeftCorner(np1, nu1) = dDp1;
      d.dD.bottomLeftCorner(ny - np1, nu1) = Dc12 * dDp2;
    }
  }
  d.plant = dp;
  return d;
}

/// \brief Derivatives of the closed loop.
template <class S>
struct ClosedLoopDerivative {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  Mat dA;   ///< ∂Ā_v = ∂A_v + B_v G_v (I - D_v G_v)⁻¹ ∂C_v, Eq. (4.34)
  Mat dBw;  ///< ∂B̄_vw = ∂B_vw + B_v G_v (I - D_v G_v)⁻¹ ∂C_Gv
};

/// \brief Eq. (4.34): the closed-loop derivative from the vehicle derivative
/// (B_v, D_v and G_v do not depend on the structure), through the kernel's
/// closed_loop_matrix_derivative (statespace/closed_loop.hpp).
template <class S>
ClosedLoopDerivative<S> closed_loop_derivative(const ClosedLoop<S>& cl,
                                               const VehicleDerivative<S>& dv) {
  ASE_THROW_UNLESS(cl.status == Status::ok, "ase::statespace::closed_loop_derivative: argument 'cl' must be "
                                            "well posed; found status "
                                                << to_string(cl.status));
  ASE_THROW_UNLESS(dv.dB.size() == 0 && dv.dD.size() == 0,
                   "ase::statespace::closed_loop_derivative: argument 'dv' must have ∂B_v = ∂D_v = 0 (a vehicle on the "
                   "augmented plant, Eq. 4.34); found the derivative of a vehicle on a plant without "
                   "actuators, whose [δ; δ̇; δ̈] columns depend on the structure (use "
                   "ase::statespace::closed_loop_matrix_derivative with dv.dB, dv.dD)");
  ClosedLoopDerivative<S> d;
  using Mat = typename ClosedLoopDerivative<S>::Mat;
  // the kernel's derivative of (4.33) with ∂B_v = ∂D_v = ∂G_v = 0: ∂A_v + B_v K ∂C_v
  d.dA = closed_loop_matrix_derivative(cl, dv.dA, Mat(), dv.dC, Mat(), Mat());
  d.dBw = dv.dBw + cl.BGL * dv.dCw;
  return d;
}

/// \brief Actuator effectiveness G_p(0) = -C_p A_p⁻¹ B_p of Eq. (4.39) on the plant
/// without its rigid-body modes, and the factors of its sensitivity (4.40).
template <class S>
struct ActuatorEffectiveness {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  Mat G;                            ///< n_s x n_c DC gain from actuator commands to sensors
  Status status = Status::ok;       ///< singular if the reduced A_p (or M̄_ff) is singular
  std::string message;              ///< which, when status != ok
  double rcond = 1.0;               ///< reciprocal condition estimate of the reduced A_p
  std::vector<Eigen::Index> kept;   ///< augmented-plant states kept (rigid ξ_r, ξ̇_r removed)
  std::vector<Eigen::Index> flexible_modes;  ///< modes kept
  std::vector<Eigen::Index> velocity_rows;   ///< position of ξ̇_f in `kept`, per flexible mode
  Eigen::PartialPivLU<Mat> Mff_lu;  ///< M̄ restricted to the flexible modes
  Mat Ap2;  ///< -M̄_ff⁻¹ Ã_p^(2)(f, kept): second row partition of the flexible plant
  Mat X;    ///< A_r⁻¹ B_r
  Mat Y;    ///< C_r A_r⁻¹
};

/// \brief Eq. (4.39) on the plant with the rigid-body modes truncated: their
/// rows and columns are removed from K_hh, M_hh, B_hh, M_hc, from the
/// aerodynamic h-h and h-c blocks and from D_h and E_h, i.e. the flexible plant
/// has A_p^(2) = -M̄_ff⁻¹ Ã_p^(2)(f, kept) and the states ξ_r, ξ̇_r are deleted.
/// At s = 0 this is the restrained static aeroelastic solution
/// (K + qA_0)_ff ξ_f = -q A_hc0,f δ, read by the sensors (accelerations vanish).
/// \param rigid_modes indices of the rigid-body modes (each in [0, n_h), no repeats)
template <class S, int NH, int NC, int NA, int NG, int NS>
ActuatorEffectiveness<S> actuator_effectiveness(const AugmentedPlant<S, NH, NC, NA, NG, NS>& plant,
                                                const std::vector<Eigen::Index>& rigid_modes = {}) {
  constexpr const char* where = "ase::statespace::actuator_effectiveness";
  using Mat = typename ActuatorEffectiveness<S>::Mat;
  const Eigen::Index nh = plant.nh(), nx = plant.ss.states(), nc = plant.nc();
  std::vector<char> rigid(std::size_t(nh), 0);
  for (std::size_t k = 0; k < rigid_modes.size(); ++k) {
    validate::index(where, "rigid_modes[" + std::to_string(k) + "]", rigid_modes[k], nh);
    ASE_THROW_UNLESS(!rigid[std::size_t(rigid_modes[k])],
                     where << ": argument 'rigid_modes' must not repeat a mode; found mode "
                           << rigid_modes[k] << " twice");
    rigid[std::size_t(rigid_modes[k])] = 1;
  }
  ActuatorEffectiveness<S> e;
  for (Eigen::Index j = 0; j < nh; ++j)
    if (!rigid[std::size_t(j)]) e.flexible_modes.push_back(j);
  for (Eigen::Index i = 0; i < nx; ++i)
    if (i >= 2 * nh || !rigid[std::size_t(i % nh)]) e.kept.push_back(i);
  const Eigen::Index nk = Eigen::Index(e.kept.size()), nf = Eigen::Index(e.flexible_modes.size());
  for (Eigen::Index m : e.flexible_modes)
    for (Eigen::Index j = 0; j < nk; ++j)
      if (e.kept[std::size_t(j)] == nh + m) e.velocity_rows.push_back(j);
  // flexible second row partition
  Mat Mff(nf, nf), Atf(nf, nk);
  for (Eigen::Index a = 0; a < nf; ++a) {
    const Eigen::Index m = e.flexible_modes[std::size_t(a)];
    for (Eigen::Index b = 0; b < nf; ++b) Mff(a, b) = plant.ae.Mbar(m, e.flexible_modes[std::size_t(b)]);
    for (Eigen::Index j = 0; j < nk; ++j) Atf(a, j) = plant.ae.At2(m, e.kept[std::size_t(j)]);
  }
  e.Mff_lu.compute(Mff);
  if (!(detail::lu_rcond(e.Mff_lu) > 1e3 * constants<double>::epsilon())) {
    e.status = Status::singular;
    e.message = "ase::statespace::actuator_effectiveness: the flexible-mode mass matrix M_ff is singular";
    e.rcond = 0.0;
    return e;
  }
  e.Ap2 = -e.Mff_lu.solve(Atf);
  const Mat A = plant.ss.A, B = plant.ss.B.leftCols(nc), C = plant.ss.C;
  Mat Ar(nk, nk), Br(nk, nc), Cr(C.rows(), nk);
  for (Eigen::Index i = 0; i < nk; ++i) {
    for (Eigen::Index j = 0; j < nk; ++j) Ar(i, j) = A(e.kept[std::size_t(i)], e.kept[std::size_t(j)]);
    Br.row(i) = B.row(e.kept[std::size_t(i)]);
    Cr.col(i) = C.col(e.kept[std::size_t(i)]);
  }
  for (Eigen::Index a = 0; a < nf; ++a) Ar.row(e.velocity_rows[std::size_t(a)]) = e.Ap2.row(a);
  Mat phif(C.rows(), nf);
  for (Eigen::Index a = 0; a < nf; ++a) phif.col(a) = plant.ae.phi.col(e.flexible_modes[std::size_t(a)]);
  for (Eigen::Index i = 0; i < C.rows(); ++i)
    if (plant.ae.kind(i) == int(SensorKind::acceleration)) Cr.row(i) = phif.row(i) * e.Ap2;
  const Eigen::PartialPivLU<Mat> lu(Ar);
  e.rcond = detail::lu_rcond(lu);
  if (!(e.rcond > 1e3 * constants<double>::epsilon())) {
    e.status = Status::singular;
    e.message = "ase::statespace::actuator_effectiveness: the plant without its rigid-body modes has an eigenvalue "
                "at 0 (rcond = " + std::to_string(e.rcond) + ")";
    return e;
  }
  e.X = lu.solve(Br);
  const Eigen::PartialPivLU<Mat> lut(Mat(Ar.transpose()));
  e.Y = lut.solve(Mat(Cr.transpose())).transpose();
  e.G = -Cr * e.X;
  // Velocity and acceleration outputs vanish at s = 0 exactly (ξ̇ = ξ̈ = 0 in steady
  // state: the ξ rows of A_r X = B_r give X(ξ̇) = 0); set them so rather than
  // keep the round-off of -C A⁻¹ B.
  for (Eigen::Index i = 0; i < C.rows(); ++i)
    if (plant.ae.kind(i) != int(SensorKind::displacement)) e.G.row(i).setZero();
  return e;
}

/// \brief Eq. (4.40): ∂G_p(0)/∂v_i = (C_p A_p⁻¹ ∂A_p - ∂C_p) A_p⁻¹ B_p on the
/// flexible plant, where only the flexible velocity rows of ∂A_p and the
/// accelerometer rows of ∂C_p are nonzero:
/// ∂A_p^(2)_f = -M̄_ff⁻¹ (∂M_ff A_p^(2)_f + [∂K ∂B 0 0 0 ∂M_hc](f, kept)).
/// \param dKhh, dMhh, dBhh n_h x n_h (dBhh may be empty), \param dMhc n_h x n_c (may be empty)
template <class S, int NH, int NC, int NA, int NG, int NS, class DK, class DM, class DC, class DB>
typename ActuatorEffectiveness<S>::Mat actuator_effectiveness_derivative(
    const ActuatorEffectiveness<S>& eff, const AugmentedPlant<S, NH, NC, NA, NG, NS>& plant,
    const Eigen::MatrixBase<DK>& dKhh, const Eigen::MatrixBase<DM>& dMhh,
    const Eigen::MatrixBase<DC>& dMhc, const Eigen::MatrixBase<DB>& dBhh) {
  constexpr const char* where = "ase::statespace::actuator_effectiveness_derivative";
  using Mat = typename ActuatorEffectiveness<S>::Mat;
  ASE_THROW_UNLESS(eff.status == Status::ok,
                   where << ": argument 'eff' must have status ok; found " << to_string(eff.status));
  const Eigen::Index nh = plant.nh(), nc = plant.nc(), nxae = plant.ae.ss.states();
  validate::shape(where, "dKhh", dKhh, nh, nh);
  validate::shape(where, "dMhh", dMhh, nh, nh);
  if (dBhh.size() > 0) validate::shape(where, "dBhh", dBhh, nh, nh);
  if (dMhc.size() > 0) validate::shape(where, "dMhc", dMhc, nh, nc);
  const Eigen::Index nk = Eigen::Index(eff.kept.size()), nf = Eigen::Index(eff.flexible_modes.size());
  // ∂Ã_p^(2) over the plant states: [∂K ∂B 0 | 0 ∂M_hc at δ̈]
  Mat dAt = Mat::Zero(nh, plant.ss.states());
  dAt.leftCols(nh) = dKhh.template cast<S>();
  if (dBhh.size() > 0) dAt.middleCols(nh, nh) = dBhh.template cast<S>();
  if (dMhc.size() > 0 && nc > 0) dAt.middleCols(nxae + 2 * nc, nc) = dMhc.template cast<S>();
  Mat rhs(nf, nk);
  for (Eigen::Index a = 0; a < nf; ++a) {
    const Eigen::Index m = eff.flexible_modes[std::size_t(a)];
    for (Eigen::Index j = 0; j < nk; ++j) {
      S acc = dAt(m, eff.kept[std::size_t(j)]);
      for (Eigen::Index b = 0; b < nf; ++b)
        acc += S(dMhh(m, eff.flexible_modes[std::size_t(b)])) * eff.Ap2(b, j);
      rhs(a, j) = acc;
    }
  }
  const Mat dAp2 = -eff.Mff_lu.solve(rhs);
  Mat Yv(eff.Y.rows(), nf);
  for (Eigen::Index a = 0; a < nf; ++a) Yv.col(a) = eff.Y.col(eff.velocity_rows[std::size_t(a)]);
  const Eigen::Index ns = plant.ss.outputs();
  Mat dCr = Mat::Zero(ns, nk);
  for (Eigen::Index i = 0; i < ns; ++i)
    if (plant.ae.kind(i) == int(SensorKind::acceleration))
      for (Eigen::Index a = 0; a < nf; ++a)
        dCr.row(i) += plant.ae.phi(i, eff.flexible_modes[std::size_t(a)]) * dAp2.row(a);
  Mat out = (Yv * dAp2 - dCr) * eff.X;
  for (Eigen::Index i = 0; i < ns; ++i)
    if (plant.ae.kind(i) != int(SensorKind::displacement)) out.row(i).setZero();
  return out;
}

}  // namespace ase::statespace
