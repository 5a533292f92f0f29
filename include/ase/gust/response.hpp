#pragma once
/// \file response.hpp
/// \brief Continuous gust response, Section 7.3-7.4: the augmented system
/// (7.20)-(7.21), removal of rigid-body zero roots (7.23)-(7.24), the covariance
/// from the Lyapunov equation (7.26), RMS outputs (7.27)-(7.28), output PSDs, and
/// the sensitivities (7.29)-(7.30) on the same Schur form.
///
/// \code
///   auto filt = ase::gust::gust_filter(ase::gust::FilterKind::dryden, g);       // (7.17)
///   auto sys  = ase::gust::augment(Abar_v, Bbar_vw, C_pR, C_GaR, filt);          // (7.20)-(7.21)
///   auto red  = ase::gust::reduce(sys, {{0, 1}, true});                          // (7.23)-(7.24)
///   auto resp = ase::gust::analyze(red.system);                                  // (7.26)-(7.28)
///   if (resp.status == ase::Status::ok) use(resp.rms);
///   auto sens = ase::gust::sensitivity(resp, red.system, dA, dC);                // (7.29)-(7.30)
/// \endcode

#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>

#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/validate.hpp"
#include "ase/gust/spectrum.hpp"
#include "ase/linalg/lyapunov.hpp"
#include "ase/core/approximation.hpp"
#include "ase/core/config.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/statespace/state_space.hpp"

namespace ase::gust {

/// \brief A white-noise driven system \f$\dot x = A x + B_w w,\ y = C x\f$:
/// (7.20)-(7.21) before, (7.24) after the reduction.
/// \tparam Scalar double or ase::dual<double, N>
template <class Scalar = double>
struct GustSystem {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;  ///< matrix type
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;               ///< vector type
  Matrix A;   ///< [A_1] of (7.20) or [A] of (7.24)
  Vector Bw;  ///< {B_1w} of (7.20) or {B_w} of (7.24)
  Matrix C;   ///< [C_1] of (7.21) or [C] of (7.24)
  std::vector<std::string> output_names;  ///< optional, one per row of C
  Eigen::Index states() const { return A.rows(); }
  Eigen::Index outputs() const { return C.rows(); }
  /// The same system in another scalar.
  template <class New>
  GustSystem<New> cast() const {
    GustSystem<New> o;
    o.A = A.template cast<New>();
    o.Bw = Bw.template cast<New>();
    o.C = C.template cast<New>();
    o.output_names = output_names;
    return o;
  }
};

/// \brief The augmented system (7.20)-(7.21): the closed-loop aeroservoelastic
/// system (7.9) driven by the gust filter (7.17).
///
/// \f$A_1 = \begin{bmatrix}\bar A_v & \bar B_{vw} C_g\\ 0 & A_g\end{bmatrix}\f$,
/// \f$B_{1w} = [0;\ B_g]\f$, \f$C_1 = [C_{pR}\ \ C_{GaR} C_g]\f$.
/// \param Abar_v closed-loop (or open-loop) system matrix, n x n
/// \param Bbar_vw gust input matrix, n x 2 (columns w_G and ẇ_G), Eq. (7.9)
/// \param C_R response output rows, n_y x n, Eq. (7.10)
/// \param C_GR gust feed-through of the responses (non-zero only for accelerations
///        and loads), n_y x 2, Eq. (7.10)
/// \param filter gust filter from gust_filter(), outputs [w_G; ẇ_G]
template <class DA, class DB, class DC, class DD>
GustSystem<typename DA::Scalar> augment(const Eigen::MatrixBase<DA>& Abar_v,
                                        const Eigen::MatrixBase<DB>& Bbar_vw,
                                        const Eigen::MatrixBase<DC>& C_R,
                                        const Eigen::MatrixBase<DD>& C_GR,
                                        const statespace::StateSpace<double, Eigen::Dynamic, 1, 2>& filter) {
  using S = typename DA::Scalar;
  static constexpr const char* where = "ase::gust::augment";
  validate::square(where, "Abar_v", Abar_v);
  const Eigen::Index n = Abar_v.rows(), ny = C_R.rows(), ng = filter.A.rows();
  validate::shape(where, "Bbar_vw", Bbar_vw, n, 2);
  validate::shape(where, "C_R", C_R, -1, n);
  validate::shape(where, "C_GR", C_GR, ny, 2);
  validate::finite(where, "Abar_v", Abar_v);
  validate::finite(where, "Bbar_vw", Bbar_vw);
  validate::finite(where, "C_R", C_R);
  validate::finite(where, "C_GR", C_GR);
  validate::shape(where, "filter.C", filter.C, 2, ng);
  validate::shape(where, "filter.B", filter.B, ng, 1);
  GustSystem<S> s;
  s.A = GustSystem<S>::Matrix::Zero(n + ng, n + ng);
  s.A.topLeftCorner(n, n) = Abar_v.template cast<S>();
  s.A.topRightCorner(n, ng) = Bbar_vw.template cast<S>() * filter.C.template cast<S>();
  s.A.bottomRightCorner(ng, ng) = filter.A.template cast<S>();
  s.Bw = GustSystem<S>::Vector::Zero(n + ng);
  s.Bw.tail(ng) = filter.B.col(0).template cast<S>();
  s.C.resize(ny, n + ng);
  s.C.leftCols(n) = C_R.template cast<S>();
  s.C.rightCols(ng) = C_GR.template cast<S>() * filter.C.template cast<S>();
  return s;
}

/// \brief Which states to remove before the Lyapunov solve, Eq. (7.23)-(7.24).
struct Reduction {
  /// States (indices into x_1) of rigid-body displacement modes without
  /// aerodynamic stiffness (X, Y, Z, θ_x): their rows and columns are deleted.
  std::vector<Eigen::Index> remove_states;
  /// Eliminate the remaining zero root (θ_y = Ż/V, or θ_z = -Ẏ/V) by the
  /// transformation (7.23), on the state `zero_root_state`.
  bool eliminate_zero_root = false;
  /// The eliminated root must satisfy |λ0| <= zero_root_tol ‖A‖_F (an exact rigid-body
  /// zero root is round-off; fitted tabulated aerodynamics leave a small real root
  /// whose mode (the slow flight-path mode) the reduction then removes from the RMS).
  double zero_root_tol = 1e-8;
  /// The θ state (index into x_1) whose zero root is eliminated; -1: the first state
  /// kept by the deletion (the manual's convention, the state order of x_1). The
  /// other states keep their order after it (a permutation: the RMS do not change).
  Eigen::Index zero_root_state = -1;
};

/// \brief The reduced system (7.24) and the data of the transformation.
template <class Scalar = double>
struct ReducedSystem {
  GustSystem<Scalar> system;              ///< [A], {B_w}, [C] of (7.24)
  std::vector<Eigen::Index> kept;         ///< indices into x_1 of the states kept by the deletion, in the order of
                                          ///< the reduced x before truncation (zero_root_state first)
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> v;  ///< zero-root eigenvector, v(0) = 1 (empty if unused)
  /// The eliminated root λ0 (A v = λ0 v): 0 up to round-off for an exact rigid-body
  /// zero root; the truncated state carries the response of this mode (not in the RMS).
  Scalar zero_root = Scalar(0);
  Status status = Status::ok;             ///< degenerate when no zero root with v(0) != 0 exists
  std::string message;                    ///< reason when status != ok
};

/// \brief Deletes the rigid-body displacement states and eliminates the θ = Ż/V
/// zero root, Eqs. (7.23)-(7.24).
///
/// With the eigenvector \f$v\f$ of the zero root scaled to \f$v_0 = 1\f$ and
/// \f$T = I + (v - e_1)e_1^T\f$, \f$T^{-1}A_1T\f$ has a zero first column; truncating the
/// first row and column gives \f$A = A_{1,rr} - v_r A_{1,0r}\f$, \f$B_w = B_{1,r} - v_r B_{1,0}\f$,
/// \f$C = C_{1,:r}\f$ (r = 1..). The input transforms with \f$T^{-1}\f$ (the manual
/// prints [T]{B_1w}; \f$x_2 = T^{-1}x_1\f$ requires \f$T^{-1}\f$). Generic in the scalar,
/// so dual numbers carry the dependence of v on the design.
template <class S>
ReducedSystem<S> reduce(const GustSystem<S>& full, const Reduction& red) {
  static constexpr const char* where = "ase::gust::reduce";
  const Eigen::Index n = full.states();
  std::vector<bool> drop(std::size_t(n), false);
  for (Eigen::Index i : red.remove_states) {
    validate::index(where, "red.remove_states", i, n);
    drop[std::size_t(i)] = true;
  }
  ReducedSystem<S> r;
  if (red.eliminate_zero_root && red.zero_root_state >= 0) {
    validate::index(where, "red.zero_root_state", red.zero_root_state, n);
    ASE_THROW_UNLESS(!drop[std::size_t(red.zero_root_state)],
                     where << ": argument 'red.zero_root_state' = " << red.zero_root_state
                           << " must be a kept state; found it in red.remove_states");
    r.kept.push_back(red.zero_root_state);  // theta first: v(0) = 1 of (7.23) is its component
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (!drop[std::size_t(i)] && !(red.eliminate_zero_root && i == red.zero_root_state)) r.kept.push_back(i);
  const Eigen::Index m = Eigen::Index(r.kept.size());
  using Mat = typename GustSystem<S>::Matrix;
  using Vec = typename GustSystem<S>::Vector;
  Mat A(m, m), C(full.outputs(), m);
  Vec B(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < m; ++i) A(i, j) = full.A(r.kept[i], r.kept[j]);
    C.col(j) = full.C.col(r.kept[j]);
    B(j) = full.Bw(r.kept[j]);
  }
  r.system.output_names = full.output_names;
  if (!red.eliminate_zero_root) {
    r.system.A = A;
    r.system.Bw = B;
    r.system.C = C;
    return r;
  }
  ASE_THROW_UNLESS(m >= 2, where << ": argument 'red' leaves " << m
                                 << " states; eliminating the zero root needs at least 2");
  // The zero root λ0 and its eigenvector v = [1; w], (A - λ0 I) v = 0. λ0 is exactly 0
  // in the manual; tabulated aerodynamics (no k = 0, a fitted lag matrix) leave it at
  // round-off or fit-error size, so (w, λ0) solve the m equations A v - λ0 v = 0 by
  // Newton's method from λ0 = 0 and the least-squares w of A(:, 1:) w = -A(:, 0).
  // Generic in S: dual numbers carry dλ0 and dv.
  const Mat Ar = A.rightCols(m - 1);
  r.v.resize(m);
  r.v(0) = S(1);
  r.v.tail(m - 1) = Ar.householderQr().solve(Vec(-A.col(0)));
  S lambda = S(0);
  const Eigen::MatrixXd A0 = value_of(A);
  const double scale = A0.norm();
  bool converged = false;
  for (int it = 0; it < 40; ++it) {
    const Vec F = A * r.v - lambda * r.v;
    const double f = value_of(F).norm(), vn = value_of(r.v).norm();
    if (!(std::isfinite(f) && std::isfinite(vn))) break;
    const bool small = f <= 8 * std::numeric_limits<double>::epsilon() * scale * vn;
    if (small && converged) break;  // one step after convergence: the dual parts settle too
    converged = converged || small;
    Mat J(m, m);
    J.leftCols(m - 1) = Ar;
    for (Eigen::Index i = 1; i < m; ++i) J(i, i - 1) -= lambda;
    J.col(m - 1) = -r.v;
    const Vec d = J.householderQr().solve(Vec(-F));
    r.v.tail(m - 1) += d.head(m - 1);
    lambda += d(m - 1);
  }
  r.zero_root = lambda;
  const Eigen::VectorXd v0 = value_of(r.v);
  const double res = (A0 * v0 - value_of(lambda) * v0).norm();
  if (!converged || !(res <= 1e-10 * scale * v0.norm()) || !(std::abs(value_of(lambda)) <= red.zero_root_tol * scale)) {
    r.status = Status::degenerate;
    std::ostringstream os;
    os << where << ": no zero root with an eigenvector whose first component is non-zero";
    if (converged)
      os << " (the root nearest 0 found is " << value_of(lambda) << ", |λ| / |A| = " << std::abs(value_of(lambda)) / scale
         << " > red.zero_root_tol = " << red.zero_root_tol << ")";
    else
      os << " (Newton's method on (A - λ I) v = 0, v(0) = 1, did not converge)";
    os << "; is the theta state (red.zero_root_state, or the first kept) right?";
    r.message = os.str();
    return r;
  }
  const Vec vr = r.v.tail(m - 1);
  r.system.A = A.bottomRightCorner(m - 1, m - 1) - vr * A.row(0).tail(m - 1);
  r.system.Bw = B.tail(m - 1) - vr * B(0);
  r.system.C = C.rightCols(m - 1);
  return r;
}

/// \brief Covariance and RMS of the gust response, Eqs. (7.25)-(7.28).
/// \tparam Scalar double or ase::dual<double, N>
template <class Scalar = double>
struct GustResponse {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;  ///< matrix type
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;               ///< vector type
  Status status = Status::ok;  ///< ok, unstable, no_unique_solution, not_converged
  std::string message;         ///< reason when status != ok
  Matrix X;                    ///< state covariance (7.25)-(7.26)
  Matrix Y;                    ///< output covariance [C][X][C]^T (7.27)
  Vector mean_square;          ///< diagonal of Y, σ_y² of (7.28)
  Vector rms;                  ///< σ_y
  double residual = -1;        ///< relative residual of (7.26)
  double max_real_eigenvalue = 0;  ///< stability margin of A (must be < 0)
  linalg::Lyapunov<Scalar> lyapunov;  ///< the Schur form of A, reused by sensitivity()
};

/// \brief Which covariances analyze() forms.
enum class Covariance {
  state,       ///< the state covariance X (7.26) and the output covariance Y (7.27)
  output_only  ///< Y = (C U) Y_s (C U)^T on the Schur form, no X (GustResponse::X empty)
};

/// \brief Solves (7.26) \f$A X + X A^T = -B_w B_w^T\f$ and evaluates (7.27)-(7.28).
///
/// A system with an eigenvalue of non-negative real part (above `-stability_tol`
/// times the spectral scale) gives Status::unstable and no numbers: its RMS
/// response is unbounded.
///
/// `covariance = Covariance::output_only` (double only; dual scalars form X anyway)
/// computes the RMS without the state covariance: with \f$A = U T U^T\f$,
/// \f$[C][X][C]^T = (C U) Y_s (C U)^T\f$ where \f$T Y_s + Y_s T^T + (U^T B_w)(U^T B_w)^T = 0\f$
/// (linalg::Lyapunov::solve_output), which skips the n x n back-transformation of X;
/// the numbers equal those of Covariance::state to round-off, and sensitivity() still
/// works (it then forms X from the kept Schur form).
template <class S>
GustResponse<S> analyze(const GustSystem<S>& sys, linalg::LyapunovOptions opt = {},
                        double stability_tol = 1e-12, Covariance covariance = Covariance::state) {
  static constexpr const char* where = "ase::gust::analyze";
  validate::square(where, "sys.A", sys.A);
  validate::shape(where, "sys.Bw", sys.Bw, sys.states(), 1);
  validate::shape(where, "sys.C", sys.C, -1, sys.states());
  GustResponse<S> r;
  r.lyapunov.compute(sys.A, opt);
  double maxre = -std::numeric_limits<double>::infinity(), scale = 1.0;
  for (Eigen::Index i = 0; i < r.lyapunov.eigenvalues().size(); ++i) {
    maxre = std::max(maxre, r.lyapunov.eigenvalues()(i).real());
    scale = std::max(scale, std::abs(r.lyapunov.eigenvalues()(i)));
  }
  r.max_real_eigenvalue = maxre;
  if (r.lyapunov.status() == Status::not_converged) {
    r.status = Status::not_converged;
    r.message = r.lyapunov.message();
    return r;
  }
  if (sys.states() > 0 && maxre >= -stability_tol * scale) {
    r.status = Status::unstable;
    std::ostringstream os;
    os << where << ": the system has an eigenvalue with real part " << maxre
       << " >= 0; the RMS response is unbounded";
    r.message = os.str();
    return r;
  }
  if constexpr (std::is_same_v<S, double>) {
    if (covariance == Covariance::output_only) {
      const auto out = r.lyapunov.solve_output(sys.Bw, sys.C);
      r.status = out.status;
      r.message = out.message;
      r.residual = out.residual;
      if (out.status != Status::ok) return r;
      r.Y = out.X;
      r.mean_square = r.Y.diagonal();
      r.rms = r.mean_square.cwiseSqrt();
      return r;
    }
  }
  (void)covariance;
  const typename GustResponse<S>::Matrix Q = sys.Bw * sys.Bw.transpose();
  const auto sol = r.lyapunov.solve(Q);
  r.status = sol.status;
  r.message = sol.message;
  r.residual = sol.residual;
  if (sol.status != Status::ok) return r;
  r.X = sol.X;
  r.Y = (sys.C * r.X * sys.C.transpose()).eval();
  r.mean_square = r.Y.diagonal();
  r.rms.resize(r.mean_square.size());
  using std::sqrt;
  for (Eigen::Index i = 0; i < r.rms.size(); ++i) r.rms(i) = sqrt(r.mean_square(i));
  return r;
}

/// \brief Derivatives of the mean-square and RMS outputs, Eqs. (7.29)-(7.30).
struct GustSensitivity {
  Status status = Status::ok;  ///< status of the derivative solves
  std::string message;         ///< why, when status != ok (the Lyapunov solver's message)
  Eigen::MatrixXd d_mean_square;  ///< n_y x n_v: ∂σ_y²/∂v_i
  Eigen::MatrixXd d_rms;          ///< n_y x n_v: ∂σ_y/∂v_i = ∂σ²/(2σ)
  double max_residual = 0;        ///< worst relative residual of the (7.30) solves
};

/// \brief Sensitivities (7.29)-(7.30) of the mean-square outputs to design
/// variables or gains given the derivatives of [A] and [C] of the analysed system
/// (and optionally of {B_w}), reusing the Schur form kept in `resp`.
///
/// \f$A\,\partial X + \partial X A^T = -(\partial A\,X + X\,\partial A^T +
/// \partial B_w B_w^T + B_w \partial B_w^T)\f$, \f$\partial\sigma_y^2 = C_y\,\partial X\,C_y^T
/// + 2\,\partial C_y X C_y^T\f$.
/// \param dA one n x n matrix per variable
/// \param dC one n_y x n matrix per variable, or empty (all zero)
/// \param dB one n-vector per variable, or empty (all zero; B_g does not depend on v)
ASE_INLINE GustSensitivity sensitivity(const GustResponse<double>& resp, const GustSystem<double>& sys,
                                       const std::vector<Eigen::MatrixXd>& dA,
                                       const std::vector<Eigen::MatrixXd>& dC = {},
                                       const std::vector<Eigen::VectorXd>& dB = {});

/// \brief Derivatives of the reduced matrices (7.24) from those of (7.20)-(7.21):
/// the deletion is a selection; the zero-root transformation varies with v, whose
/// derivative solves \f$A_1 \partial v = -\partial A_1 v\f$ with \f$\partial v_0 = 0\f$.
/// \param red the reduction computed by reduce() from the same full system
/// \param full the full system (7.20)-(7.21)
/// \param dA1, dC1 derivatives of A_1 and C_1 (dC1 may be empty: zero)
/// \param dA, dB, dC outputs: derivatives of A, B_w and C of (7.24)
ASE_INLINE void reduce_derivative(const ReducedSystem<double>& red, const GustSystem<double>& full,
                                  const Eigen::MatrixXd& dA1, const Eigen::MatrixXd& dC1,
                                  Eigen::MatrixXd& dA, Eigen::VectorXd& dB, Eigen::MatrixXd& dC);

/// \brief Where the blocks of x_1 sit, for section_load_rows(); -1 = absent.
struct LoadLayout {
  Eigen::Index xi = 0;        ///< first generalized displacement ξ (n_h entries)
  Eigen::Index xi_dot = -1;   ///< first ξ̇ (n_h entries); its rows of A_1 give ξ̈
  Eigen::Index xa = -1;       ///< first aerodynamic lag state x_a (n_a entries)
  Eigen::Index delta = -1;    ///< first of [δ; δ̇; δ̈] (3 n_c entries, actuator states), or -1
  Eigen::Index xg = -1;       ///< first gust-filter state x_g
};

/// \brief Rows of [C_1] for the section loads, Eq. (7.22): the aerodynamic loads
/// of the approximation's L rows plus the inertial loads (2.33),
/// \f$P_L = P_L^a - M_{Lh}\ddot\xi - M_{Lc}\ddot\delta\f$, with
/// \f$\ddot\xi = A_1^{(\dot\xi)} x_1\f$ from the ξ̇ row partition of (7.20).
/// \param ap rational approximation with n_L load rows (columns [h c G])
/// \param MLh, MLc inertial load matrices of modal::GeneralizedMatrices (n_L x n_h, n_L x n_c;
///        MLc may be empty when n_c = 0)
/// \param q, V, b dynamic pressure, speed, semichord of the approximation
/// \param layout positions of the blocks in x_1
/// \param A1 the augmented system matrix (7.20)
/// \param Cg the gust filter's output matrix (2 x n_g), or empty when ap.ng = 0
/// \return n_L x n_x1 rows to append to C_1 (7.21); their gust feed-through is
///         contained in the x_g columns.
ASE_INLINE Eigen::MatrixXd section_load_rows(const rfa::Approximation<double>& ap,
                                             const Eigen::MatrixXd& MLh, const Eigen::MatrixXd& MLc,
                                             double q, double V, double b, const LoadLayout& layout,
                                             const Eigen::MatrixXd& A1, const Eigen::MatrixXd& Cg);

/// \brief Output PSDs \f$\Phi_{y_i}(\omega) = |C_i(i\omega I - A)^{-1}B_w|^2\f$ in the
/// requested normalization, one column per frequency (rad/s); for plots and for the
/// frequency-domain check of (7.28).
ASE_INLINE Eigen::MatrixXd output_psd(const GustSystem<double>& sys, const Eigen::VectorXd& omega,
                                      Normalization norm = Normalization::two_sided);

/// \brief Curve data for plots: log-spaced frequencies and the output PSDs.
struct PsdCurve {
  Eigen::VectorXd omega;  ///< rad/s, log spaced
  Eigen::MatrixXd psd;    ///< n_y x n_omega
  std::vector<std::string> names;  ///< output names (may be empty)
};

/// \brief PSD curves of every output at `count` log-spaced frequencies in
/// [omega_min, omega_max]; feed to ase::io's SVG writer for the docs plot.
ASE_INLINE PsdCurve psd_curve(const GustSystem<double>& sys, double omega_min, double omega_max,
                              Eigen::Index count, Normalization norm = Normalization::two_sided);

/// \brief Mean square of output i by frequency-domain integration of its PSD,
/// \f$\sigma^2 = \frac1\pi\int_0^\infty \Phi_y\,d\omega\f$ (7.12), by adaptive
/// Gauss-Kronrod in \f$\omega = c\tan\theta\f$: an independent check of (7.28).
ASE_INLINE QuadratureResult mean_square_by_integration(const GustSystem<double>& sys, Eigen::Index i,
                                                       double omega_scale, double rel_tol = 1e-12);

}  // namespace ase::gust

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#define ASE_INSTANTIATION_UNIT ASE_INSTANTIATE_GUST_RESPONSE
#include "ase/core/instantiation.hpp"
#ifdef ASE_INST_
namespace ase::gust {
ASE_INST_ GustResponse<double> analyze<double>(const GustSystem<double>&, linalg::LyapunovOptions, double, Covariance);
}  // namespace ase::gust
#undef ASE_INST_
#endif

#if !ASE_COMPILED
#include "ase/gust/response-inl.hpp"
#endif
