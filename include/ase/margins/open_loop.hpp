#pragma once
/// \file open_loop.hpp
/// \brief The SISO "open-closed" loop of a MIMO control system, Eqs. (6.2)-(6.7),
/// and the closed-loop matrix of Eq. (4.33) with its stability test. Both close
/// their loops with the library's one kernel, ase::statespace::closed_loop (statespace/closed_loop.hpp).
///
/// Convention (Eq. (4.30)): positive feedback \f$ u_v = G_v y_v \f$. Opening the
/// loop at the gain \f$ G_v(i,j) \f$ (which feeds output j into input i) gives
/// \f$ T(s) = c_{oc} (sI - A_{oc})^{-1} b_{oc} + d_{oc} \f$; closing it again with
/// a multiplier k gives the closed loop with \f$ G_v(i,j) \to k\,G_v(i,j) \f$, whose
/// characteristic equation is \f$ 1 - k\,T(s) = 0 \f$: gain margins sit at the
/// 0-degree phase crossings (Eq. (6.10)).

#include <complex>
#include <limits>
#include <string>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/types.hpp"
#include "ase/core/validate.hpp"
#include "ase/linalg/eigen_solver.hpp"
#include "ase/linalg/dual_solve.hpp"
#include "ase/statespace/closed_loop.hpp"
#include "ase/statespace/state_space.hpp"

namespace ase::margins {

/// \brief The SISO open-closed loop of Eqs. (6.4)-(6.5): the loop opened at
/// \f$ G_v(i,j) \f$, all other gains closed.
/// \tparam Scalar double or ase::dual
template <class Scalar>
struct OpenLoop {
  using scalar_type = Scalar;  ///< scalar of the matrices
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> A;  ///< \f$ A_{oc} \f$
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> b;               ///< \f$ b_{oc_i} \f$
  Eigen::Matrix<Scalar, 1, Eigen::Dynamic> c;               ///< \f$ c_{oc_j} \f$ (includes \f$ \bar G_{v,ij} \f$)
  Scalar d = Scalar(0);                                     ///< \f$ d_{oc_{j,i}} \f$
  Scalar gain = Scalar(0);  ///< nominal \f$ \bar G_v(i,j) \f$
  Index input = 0;          ///< i: the vehicle input the gain drives
  Index output = 0;         ///< j: the vehicle output the gain reads
  Status status = Status::ok;  ///< ill_posed when \f$ I - D_v G_v^{(i,j)=0} \f$ is singular
  std::string message;         ///< details when status != ok

  /// States n_v.
  Index states() const { return A.rows(); }
  /// \brief The same loop in another scalar.
  /// \tparam New target scalar
  template <class New>
  OpenLoop<New> cast() const {
    OpenLoop<New> o;
    o.A = A.unaryExpr([](const Scalar& x) { return scalar_cast<New>(x); });
    o.b = b.unaryExpr([](const Scalar& x) { return scalar_cast<New>(x); });
    o.c = c.unaryExpr([](const Scalar& x) { return scalar_cast<New>(x); });
    o.d = scalar_cast<New>(d);
    o.gain = scalar_cast<New>(gain);
    o.input = input;
    o.output = output;
    o.status = status;
    o.message = message;
    return o;
  }
};

namespace detail {

/// Value part of any Eigen matrix as a dynamic double matrix. (Works on row
/// vectors too; ase::value_of builds a column-major 1 x N type there.)
template <class Derived>
Eigen::MatrixXd to_double(const Eigen::MatrixBase<Derived>& M) {
  Eigen::MatrixXd out(M.rows(), M.cols());
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i) out(i, j) = double(value_of(M.derived().coeff(i, j)));
  return out;
}

template <class S, int NX, int NU, int NY>
void validate_vehicle(const char* where, const statespace::StateSpace<S, NX, NU, NY>& v) {
  validate::square(where, "vehicle.A", v.A);
  validate::shape(where, "vehicle.B", v.B, v.A.rows(), -1);
  validate::shape(where, "vehicle.C", v.C, -1, v.A.rows());
  validate::shape(where, "vehicle.D", v.D, v.C.rows(), v.B.cols());
  validate::finite(where, "vehicle.A", v.A);
  validate::finite(where, "vehicle.B", v.B);
  validate::finite(where, "vehicle.C", v.C);
  validate::finite(where, "vehicle.D", v.D);
}

template <class S, int NX, int NU, int NY, class DG>
void validate_gain(const char* where, const statespace::StateSpace<S, NX, NU, NY>& v,
                   const Eigen::MatrixBase<DG>& G) {
  validate::shape(where, "Gv", G, v.B.cols(), v.C.rows());
  validate::finite(where, "Gv", G);
}

}  // namespace detail

/// \brief Closed-loop matrix \f$ \bar A_v = A_v + B_v G_v (I - D_v G_v)^{-1} C_v \f$, Eq. (4.33):
/// the kernel ase::statespace::closed_loop on the vehicle, after checking that it is finite.
/// \tparam S vehicle scalar; \tparam NX, NU, NY vehicle sizes; \tparam DG gain expression
/// (its scalar may be complex, e.g. for the phase-shifted loops of Eq. (6.29)).
/// \return status ill_posed (every matrix empty, `message` says why) when
/// \f$ I - D_v G_v \f$ fails the well-posedness test (ase::statespace::closed_loop_rcond_tol).
/// (The return type is spelled out rather than deduced, so that a call inside an
/// uninstantiated template does not instantiate this body to learn its type.)
template <class S, int NX, int NU, int NY, class DG>
ase::statespace::ClosedLoop<ase::statespace::detail::loop_scalar_t<S, typename DG::Scalar>> closed_loop_matrix(
    const statespace::StateSpace<S, NX, NU, NY>& vehicle, const Eigen::MatrixBase<DG>& Gv) {
  const char* where = "ase::margins::closed_loop_matrix";
  detail::validate_vehicle(where, vehicle);
  validate::shape(where, "Gv", Gv, vehicle.B.cols(), vehicle.C.rows());
  return ase::statespace::closed_loop(vehicle.A, vehicle.B, vehicle.C, vehicle.D, Gv);
}

/// \brief Largest real part of the eigenvalues of (the value of) A; -inf for n = 0.
template <class Derived>
double spectral_abscissa(const Eigen::MatrixBase<Derived>& A) {
  if (A.rows() == 0) return -std::numeric_limits<double>::infinity();
  using B = decltype(value_of(std::declval<typename Derived::Scalar>()));
  if constexpr (is_complex_v<B>) {
    const Eigen::MatrixXcd v = value_of(A.derived());
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(v, false);
    return es.eigenvalues().real().maxCoeff();
  } else {
    const Eigen::MatrixXd v = detail::to_double(A);
    ase::linalg::RealEigenSolver es;
    es.compute(v, false);
    return es.eigenvalues().real().maxCoeff();
  }
}

/// \brief Open the loop at gain \f$ G_v(i,j) \f$: Eqs. (6.2)-(6.5).
///
/// \f$ G_v^{(i,j)=0} \f$ equals \f$ G_v \f$ with entry (i,j) zeroed;
/// \f$ \tilde D_v = I - D_v G_v^{(i,j)=0} \f$, \f$ \tilde C_v = \tilde D_v^{-1} C_v \f$,
/// \f$ \tilde B_v = B_v G_v^{(i,j)=0} \f$, \f$ \tilde D_{v_i} = \tilde D_v^{-1} D_v e_i \f$ and
/// \f$ A_{oc} = A_v + \tilde B_v \tilde C_v \f$, \f$ b_{oc} = B_v e_i + \tilde B_v \tilde D_{v_i} \f$,
/// \f$ c_{oc} = \bar G_{v,ij} e_j^T \tilde C_v \f$, \f$ d_{oc} = \bar G_{v,ij} e_j^T \tilde D_{v_i} \f$.
/// \tparam S scalar (double or ase::dual); \tparam NX, NU, NY vehicle sizes; \tparam DG gain expression
/// \param vehicle gain-open vehicle (4.28)
/// \param Gv variable gain matrix, n_u x n_y (Eq. (4.30), positive feedback)
/// \param i input index (row of Gv), \param j output index (column of Gv)
/// \return status ill_posed (matrices empty) when \f$ \tilde D_v \f$ is singular.
template <class S, int NX, int NU, int NY, class DG>
OpenLoop<S> open_loop(const statespace::StateSpace<S, NX, NU, NY>& vehicle, const Eigen::MatrixBase<DG>& Gv,
                      Index i, Index j) {
  using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  const char* where = "ase::margins::open_loop";
  detail::validate_vehicle(where, vehicle);
  detail::validate_gain(where, vehicle, Gv);
  validate::index(where, "i", i, vehicle.B.cols());
  validate::index(where, "j", j, vehicle.C.rows());
  OpenLoop<S> out;
  out.input = i;
  out.output = j;
  M G0 = Gv.template cast<S>();
  out.gain = G0(i, j);
  G0(i, j) = S(0);
  // the loop with G_v^{(i,j)=0} closed, Eq. (6.5): A_oc = its Ā, b_oc = B̄ e_i,
  // c_oc = Ḡ_ij e_jᵀ C̄, d_oc = Ḡ_ij e_jᵀ D̄ e_i (B̄ = B_v + B_v G D̃_v⁻¹ D_v = B_v (I - G D_v)⁻¹)
  const ase::statespace::ClosedLoop<S> cl = ase::statespace::closed_loop(vehicle.A, vehicle.B, vehicle.C, vehicle.D, G0);
  if (!cl.ok()) {
    out.status = Status::ill_posed;
    out.message = "ase::margins::open_loop: I - D_v G_v^{(i,j)=0} is singular (Eq. (6.5)): " + cl.message;
    return out;
  }
  out.A = cl.A;
  out.b = cl.Bt.col(i);
  out.c = out.gain * cl.Ct.row(j);
  out.d = out.gain * cl.Dt(j, i);
  return out;
}

}  // namespace ase::margins
