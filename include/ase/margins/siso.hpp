#pragma once
/// \file siso.hpp
/// \brief SISO gain and phase margins of a MIMO ASE loop, Eqs. (6.1)-(6.20):
/// every phase crossover from the purely imaginary generalized eigenvalues of
/// (L, N) (Eqs. (6.8)-(6.10)), every gain crossover from the Hamiltonian of
/// Eq. (6.15) (or, when \f$ \bar d = 1 - d^2 = 0 \f$, from the equivalent pencil,
/// so nothing is divided by \f$ \bar d \f$), each refined by Newton's method on the
/// loop transfer function itself.
///
/// \code
///   ase::statespace::StateSpace<double> vehicle = ...;              // (4.28)
///   Eigen::MatrixXd Gv = ...;                           // (4.30), positive feedback
///   auto m = ase::margins::siso_margins(vehicle, Gv, i, j);
///   if (m.status == ase::Status::ok) use(m.gm_upper_db, m.pm_upper_deg, m.phase_crossovers);
/// \endcode
///
/// Positive feedback (4.30): the closed loop with multiplier \f$ g e^{j\phi} \f$ on
/// \f$ G_v(i,j) \f$ has the characteristic equation \f$ 1 - g e^{j\phi} T(s) = 0 \f$,
/// so gain margins are read at the 0-degree crossings, \f$ GM = 1/T \f$
/// (Eq. (6.13)), and phase margins are \f$ \angle T \f$ where \f$ |T| = 1 \f$ (Eq. (6.19)).
/// Two crossings the generalized eigenvalues do not see are added explicitly:
/// \f$ \omega = 0 \f$ (T(0) is always real: a real root crossing the origin) and
/// \f$ \omega = \infty \f$ (T(j infinity) = d: at \f$ k = 1/d \f$ the loop is ill posed and a
/// root passes through infinity).
///
/// Works in double and in ase::dual: in dual arithmetic every crossing is computed
/// in double and then corrected by one Newton step in dual arithmetic on the
/// loop transfer function (real and imaginary parts carried separately), which
/// yields exact first derivatives of frequencies and margins (implicit-function theorem).

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "ase/core/decompositions.hpp"
#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/types.hpp"
#include "ase/margins/frequency_response.hpp"
#include "ase/margins/open_loop.hpp"

namespace ase::margins {

/// \brief Solver of the singular pencils (L, N) of Eq. (6.8).
enum class PencilMethod { shift_invert, qz };

/// \brief Which eigenproblems give the crossing candidates.
///
/// `squared` (default): problems of size n in \f$ z = -\omega^2 \f$ (real-axis
/// eigenvalues \f$ z < 0 \f$ are the crossings). Phase crossovers: \f$ \mathrm{Im}\,T(j\omega)
/// = -\omega\, c (A^2 + \omega^2 I)^{-1} b \f$, so they are the zeros of the n-state system
/// \f$ (A^2, b, c, 0) \f$: the finite eigenvalues of the (n+1) pencil
/// \f$ \left(\begin{bmatrix} A^2 & b \\ c & 0 \end{bmatrix}, \mathrm{diag}(I_n, 0)\right) \f$
/// (QZ). Gain crossovers: \f$ |T| = 1 \f$ exactly where \f$ F = (1 + T)/(1 - T) \f$ is
/// imaginary; F has the stable nominal closed loop \f$ A_{cl} = A + b c/(1 - d) \f$ as its
/// state matrix, and \f$ \mathrm{Re}\,F(j\omega) = 0 \f$ at the eigenvalues of
/// \f$ A_{cl}^2 - (2/\bar d)\, b\, c A_{cl} \f$ (n x n, real). Used when
/// \f$ \bar d \ne 0 \f$; the \f$ \bar d = 0 \f$ gain problem keeps the `full` pencil.
/// `full`: the (2n+1) pencil (L, N) of Eq. (6.8) and the 2n Hamiltonian (6.15), as
/// written in the manual (the reference path; about 8x the flops). Both report the
/// same candidates, which Newton's method then refines on T itself.
enum class CrossingEigenproblem { squared, full };

/// \brief Options of siso_margins (plain data).
struct SisoOptions {
  /// an eigenvalue is a crossing candidate when |Re lambda| <= imag_tol * max(|lambda|, floor)
  double imag_tol = 1e-6;
  /// Newton stops when |step| <= newton_tol * omega
  double newton_tol = 1e-14;
  /// Newton iteration limit per crossing
  int newton_max_iter = 50;
  /// a refined crossing is accepted when its residual (|Im T|/|T|, or |log|T||) is below this
  double accept_tol = 1e-10;
  /// crossings closer than merge_tol * omega are one crossing
  double merge_tol = 1e-8;
  /// a phase crossover (also the one at omega = 0) with |T| <= zero_tol *
  /// SisoResponse::gain_scale() is not reported: round-off or a far asymptote
  double zero_tol = 1e-10;
  /// \f$ |\bar d| = |1 - d^2| \f$ below this counts as \f$ \bar d = 0 \f$ (Eq. (6.15) not used)
  double dbar_tol = 1e-12;
  /// how the singular pencils (L, N) are solved: the real generalized Schur (QZ)
  /// algorithm (default, validated), or shift-invert (EXPERIMENTAL: a real shift
  /// \f$ \sigma \f$, the standard eigenvalues \f$ \mu \f$ of \f$ (L - \sigma N)^{-1} N \f$,
  /// \f$ \lambda = \sigma + 1/\mu \f$, infinite eigenvalues at \f$ \mu = 0 \f$; about 3x
  /// cheaper than QZ, but it reported one extra crossing on a random n = 4 loop that
  /// QZ and the sweep do not show, not yet explained)
  PencilMethod pencil = PencilMethod::qz;
  /// the eigenproblems the candidates come from (`pencil` applies to `full` only)
  CrossingEigenproblem eigenproblem = CrossingEigenproblem::squared;
};

/// \brief A phase crossover: \f$ T(j\omega) \f$ real (Eq. (6.10)).
/// \tparam S scalar (double or ase::dual)
template <class S>
struct PhaseCrossover {
  S omega = S(0);           ///< frequency [rad/s] (0 or +inf at the ends)
  S value = S(0);           ///< \f$ T(j\omega) \f$ (real)
  S gain_margin = S(0);     ///< \f$ 1/T \f$ (Eq. (6.13)); negative for T < 0
  S gain_margin_db = S(0);  ///< \f$ -20 \log_{10} |T| \f$ (Eq. (6.14))
  bool at_zero = false;      ///< the crossing at omega = 0
  bool at_infinity = false;  ///< the crossing at omega = infinity (T = d)
  Status status = Status::ok;  ///< not_converged if Newton did not meet accept_tol
  std::string message;         ///< why, when status != ok
  /// \f$ T > 0 \f$: a gain margin candidate (Eq. (6.10))
  bool positive() const { return value_of(value) > 0; }
};

/// \brief A gain crossover: \f$ |T(j\omega)| = 1 \f$ (Eq. (6.16)).
/// \tparam S scalar (double or ase::dual)
template <class S>
struct GainCrossover {
  S omega = S(0);      ///< frequency [rad/s]
  S phase_deg = S(0);  ///< \f$ \angle T(j\omega) \f$ in (-180, 180] degrees (Eq. (6.19))
  bool at_zero = false;      ///< the crossing at omega = 0 (T(0) = -1)
  bool at_infinity = false;  ///< the crossing at omega = infinity (d = -1, \f$ \bar d = 0 \f$)
  Status status = Status::ok;  ///< not_converged if Newton did not meet accept_tol
  std::string message;         ///< why, when status != ok
};

/// \brief SISO margins of the loop opened at \f$ G_v(i,j) \f$ (Eqs. (6.11)-(6.20)).
///
/// Margin fields hold \f$ \pm\infty \f$ when no crossing defines them
/// (gm_upper_db = +inf, gm_lower_db = -inf, pm_upper_deg = +inf, pm_lower_deg = -inf),
/// and the matching `*_index` is -1. When status is unstable or ill_posed, the
/// crossing lists are empty and the margins are not defined (left at their
/// "none" values); read `status` first.
/// \tparam S scalar (double or ase::dual)
template <class S>
struct SisoMargins {
  Status status = Status::ok;  ///< ok, unstable (nominal closed loop not Hurwitz), ill_posed
  std::string message;         ///< human-readable details for any non-ok status or note
  Index input = 0;             ///< i
  Index output = 0;            ///< j
  double closed_loop_abscissa = 0;  ///< max Re of the nominal closed-loop eigenvalues
  double dbar = 1;                  ///< \f$ \bar d = 1 - d_{oc}^2 \f$ of Eq. (6.15)
  bool dbar_zero = false;           ///< \f$ \bar d = 0 \f$: gain crossover at infinity, pencil used
  std::vector<PhaseCrossover<S>> phase_crossovers;  ///< every T-real crossing, by omega
  std::vector<GainCrossover<S>> gain_crossovers;    ///< every |T| = 1 crossing, by omega
  S gm_upper = S(std::numeric_limits<double>::infinity());      ///< Eq. (6.11), factor (> 1)
  S gm_lower = S(0);                                            ///< Eq. (6.12), factor (< 1)
  S gm_upper_db = S(std::numeric_limits<double>::infinity());   ///< Eq. (6.14), dB (> 0)
  S gm_lower_db = S(-std::numeric_limits<double>::infinity());  ///< Eq. (6.14), dB (< 0)
  S pm_upper_deg = S(std::numeric_limits<double>::infinity());  ///< Eq. (6.17), degrees (>= 0)
  S pm_lower_deg = S(-std::numeric_limits<double>::infinity()); ///< Eq. (6.18), degrees (<= 0)
  int gm_upper_index = -1;  ///< index into phase_crossovers, -1 if none
  int gm_lower_index = -1;  ///< index into phase_crossovers, -1 if none
  int pm_upper_index = -1;  ///< index into gain_crossovers, -1 if none
  int pm_lower_index = -1;  ///< index into gain_crossovers, -1 if none

  /// Whether the upper/lower gain/phase margin exists.
  bool has_gm_upper() const { return gm_upper_index >= 0; }
  bool has_gm_lower() const { return gm_lower_index >= 0; }  ///< \copydoc has_gm_upper
  bool has_pm_upper() const { return pm_upper_index >= 0; }  ///< \copydoc has_gm_upper
  bool has_pm_lower() const { return pm_lower_index >= 0; }  ///< \copydoc has_gm_upper
};

namespace detail {

/// The finite eigenvalue l = alpha / beta of a pencil: false for an infinite eigenvalue
/// (|beta| <= 1e3 eps |alpha|, or beta = 0) and for a quotient that is not finite.
ASE_INLINE bool finite_eigenvalue(std::complex<double> a, double b, std::complex<double>& l);

/// Imaginary-axis candidates (omega > 0) among eigenvalues alpha / beta.
ASE_INLINE std::vector<double> imaginary_candidates(const Eigen::VectorXcd& alpha,
                                                    const Eigen::VectorXd& beta, double scale,
                                                    double tol);

/// Newton on f(omega) = 0 for a phase crossover (f = Im T/|T|) or gain crossover
/// (f = log|T|). Returns the refined omega and the convergence status.
ASE_INLINE bool newton_crossing(const SisoResponse& r, bool phase, double w0, const SisoOptions& opt,
                     double& w_out, double& residual);

/// Sorted, merged list of refined crossings (frequency, status).
struct Refined {
  double omega;
  Status status;
};

ASE_INLINE std::vector<Refined> refine_all(const SisoResponse& r, bool phase,
                                const std::vector<double>& cand, double w_floor,
                                const SisoOptions& opt, int& dropped);

/// Real and imaginary part of T at omega in scalar S (dual-capable).
template <class S>
void loop_value(const OpenLoop<S>& ol, const S& w, S& re, S& im) {
  evaluate_real_imag<S>(ol.A, ol.b, ol.c, ol.d, w, re, im);
}

template <class S>
S log10_of(const S& x) {
  using std::log;
  return log(x) / std::log(10.0);
}

/// Margins (6.11)-(6.14), (6.17)-(6.19) from the crossing lists of `out`.
template <class S>
void select_margins(SisoMargins<S>& out) {
  for (int k = 0; k < int(out.phase_crossovers.size()); ++k) {
    const double T = double(value_of(out.phase_crossovers[std::size_t(k)].value));
    if (T > 0 && T < 1 &&
        (out.gm_upper_index < 0 || T > double(value_of(out.phase_crossovers[std::size_t(out.gm_upper_index)].value))))
      out.gm_upper_index = k;
    if (T > 1 &&
        (out.gm_lower_index < 0 || T < double(value_of(out.phase_crossovers[std::size_t(out.gm_lower_index)].value))))
      out.gm_lower_index = k;
  }
  if (out.gm_upper_index >= 0) {
    out.gm_upper = out.phase_crossovers[std::size_t(out.gm_upper_index)].gain_margin;
    out.gm_upper_db = out.phase_crossovers[std::size_t(out.gm_upper_index)].gain_margin_db;
  }
  if (out.gm_lower_index >= 0) {
    out.gm_lower = out.phase_crossovers[std::size_t(out.gm_lower_index)].gain_margin;
    out.gm_lower_db = out.phase_crossovers[std::size_t(out.gm_lower_index)].gain_margin_db;
  }
  // a phase of exactly +-180 degrees bounds both margins
  const auto sabs = [](const S& x) { return value_of(x) < 0 ? S(-x) : x; };
  for (int k = 0; k < int(out.gain_crossovers.size()); ++k) {
    const double ph = double(value_of(out.gain_crossovers[std::size_t(k)].phase_deg));
    const bool at_180 = std::abs(std::abs(ph) - 180.0) <= 1e-12;
    if ((ph >= 0 || at_180) &&
        (out.pm_upper_index < 0 ||
         std::abs(ph) < double(value_of(out.pm_upper_deg)))) {
      out.pm_upper_index = k;
      out.pm_upper_deg = sabs(out.gain_crossovers[std::size_t(k)].phase_deg);
    }
    if ((ph <= 0 || at_180) &&
        (out.pm_lower_index < 0 || -std::abs(ph) > double(value_of(out.pm_lower_deg)))) {
      out.pm_lower_index = k;
      out.pm_lower_deg = -sabs(out.gain_crossovers[std::size_t(k)].phase_deg);
    }
  }
}

}  // namespace detail

namespace detail {
/// The generalized eigenvalues alpha / beta of the real QZ form (S, T) of a pencil: a 1 x 1
/// diagonal block gives S(i,i) / T(i,i); a 2 x 2 block (S(i+1,i) != 0) the two roots of
/// det(S_b - lambda T_b) = 0, T_b upper triangular, written as (re -+ i z) / beta with
/// beta = t00 t11 (no division; beta = 0 is an infinite eigenvalue, dropped by the caller).
ASE_INLINE void qz_eigenvalues(const Eigen::MatrixXd& S, const Eigen::MatrixXd& T, Eigen::VectorXcd& alpha,
                    Eigen::VectorXd& beta);

/// Candidates omega > 0 of a pencil (L, N) with N = diag(I, 0): from the real QZ
/// decomposition (Eigen::RealQZ, eigenvalues of its diagonal blocks; PencilMethod::qz) or
/// from the standard eigenproblem of (L - sigma N)^-1 N (PencilMethod::shift_invert). Either
/// falls back to the other when it fails (QZ without convergence; no shift with a
/// well-conditioned L - sigma N); when both fail there are no candidates.
ASE_INLINE std::vector<double> pencil_candidates(const Eigen::MatrixXd& L,
                                      const Eigen::MatrixXd& N,
                                      double scale, double tol, PencilMethod method);

/// The phase-crossover pencil (6.8) of a SISO loop (A, b, c): L, (2n+1) x (2n+1), and
/// N = diag(I_2n, 0).
ASE_INLINE void phase_pencil(const Eigen::MatrixXd& A,
                  const Eigen::VectorXd& b,
                  const Eigen::RowVectorXd& c,
                  Eigen::MatrixXd& L, Eigen::MatrixXd& N);

/// The gain-crossover pencil of a SISO loop (A, b, c, d) for d-bar = 1 - d^2 near 0 (see
/// gain_crossover_candidates): L, (2n+1) x (2n+1), and N = diag(I_2n, 0).
ASE_INLINE void gain_pencil(const Eigen::MatrixXd& A,
                 const Eigen::VectorXd& b,
                 const Eigen::RowVectorXd& c, double d,
                 Eigen::MatrixXd& L, Eigen::MatrixXd& N);
}  // namespace detail

/// \brief Phase-crossover frequencies of a SISO loop from the purely imaginary
/// generalized eigenvalues of (L, N), Eqs. (6.8)-(6.9), before refinement.
/// L is (2n+1) x (2n+1); N = diag(I_{2n}, 0) is singular, so the pencil has
/// infinite eigenvalues, which the QZ algorithm deflates and which are discarded here.
ASE_INLINE std::vector<double> phase_crossover_candidates(const Eigen::MatrixXd& A,
                                               const Eigen::VectorXd& b,
                                               const Eigen::RowVectorXd& c,
                                               double imag_tol = 1e-6,
                                               PencilMethod method = PencilMethod::qz);

/// \brief Gain-crossover frequencies of a SISO loop, before refinement: the purely
/// imaginary eigenvalues of the Hamiltonian (6.15) when \f$ \bar d = 1 - d^2 \ne 0 \f$;
/// when \f$ |\bar d| \le \f$ dbar_tol, of the pencil
/// \f$ \left(\begin{bmatrix} A & 0 & b \\ -c^T c & -A^T & -d\,c^T \\ -d\,c & -b^T & \bar d \end{bmatrix},
/// \mathrm{diag}(I_{2n}, 0)\right) \f$ (zeros of \f$ 1 - T(-s) T(s) \f$), which
/// never divides by \f$ \bar d \f$.
ASE_INLINE std::vector<double> gain_crossover_candidates(const Eigen::MatrixXd& A,
                                              const Eigen::VectorXd& b,
                                              const Eigen::RowVectorXd& c, double d,
                                              double imag_tol = 1e-6,
                                              double dbar_tol = 1e-12,
                                              PencilMethod method = PencilMethod::qz);

namespace detail {
/// Candidates omega > 0 from eigenvalues z = alpha / beta in z = -omega^2: z real
/// (|Im z| <= 2 tol |z|, the image of |Re lambda| <= tol |lambda|) and below -floor^2.
ASE_INLINE std::vector<double> squared_candidates(const Eigen::VectorXcd& alpha,
                                                  const Eigen::VectorXd& beta, double scale,
                                                  double tol);
}  // namespace detail

/// \brief Phase-crossover frequencies before refinement from the zeros of the
/// n-state system \f$ (A^2, b, c, 0) \f$ in \f$ z = -\omega^2 \f$ (see
/// CrossingEigenproblem::squared): the same set as phase_crossover_candidates, from a
/// standard eigenproblem of size n - r (r: relative degree of the squared system)
/// instead of a (2n+1) pencil.
///
/// The infinite zeros are deflated by orthogonal steps, no QZ: with a reflector
/// \f$ U \f$, \f$ U b = \beta e_1 \f$, the system matrix
/// \f$ \begin{bmatrix} U M U - zI & \beta e_1 \\ c U & 0 \end{bmatrix} \f$ has the
/// determinant of \f$ \beta \f$ times that of the system \f$ (M_{22}, m_{21}, c_2, c_1) \f$ of
/// order n - 1 with feed-through \f$ c_1 = c b / \beta \f$; when \f$ c_1 \ne 0 \f$ its zeros are
/// the eigenvalues of \f$ M_{22} - m_{21} c_2 / c_1 \f$, otherwise the step repeats on
/// \f$ (M_{22}, m_{21}, c_2, 0) \f$. (Eigen's RealQZ was seen to return a wrong
/// factorization, residual 0.3, on the 3 x 3 pencil of a random n = 2 loop.)
ASE_INLINE std::vector<double> squared_phase_crossover_candidates(const Eigen::MatrixXd& A,
                                                       const Eigen::VectorXd& b,
                                                       const Eigen::RowVectorXd& c,
                                                       double imag_tol = 1e-6);

/// \brief Gain-crossover frequencies before refinement for \f$ \bar d = 1 - d^2 \ne 0 \f$
/// from the n x n matrix \f$ A_{cl}^2 - (2/\bar d)\, b\, c A_{cl} \f$,
/// \f$ A_{cl} = A + b c / (1 - d) \f$, in \f$ z = -\omega^2 \f$ (see
/// CrossingEigenproblem::squared): the same set as gain_crossover_candidates from an
/// n x n instead of a 2n x 2n eigenproblem. Requires \f$ d \ne 1 \f$ and \f$ \bar d \ne 0 \f$.
ASE_INLINE std::vector<double> squared_gain_crossover_candidates(const Eigen::MatrixXd& A,
                                                      const Eigen::VectorXd& b,
                                                      const Eigen::RowVectorXd& c, double d,
                                                      double imag_tol = 1e-6);

/// \brief Margins of an already opened SISO loop (Eqs. (6.8)-(6.20)); see siso_margins.
/// The nominal closed loop is \f$ A_{oc} + b (1 - d)^{-1} c \f$.
/// \tparam S scalar (double or ase::dual)
template <class S>
SisoMargins<S> siso_margins(const OpenLoop<S>& ol, const SisoOptions& opt = {}) {
  const char* where = "ase::margins::siso_margins";
  ASE_THROW_UNLESS(opt.imag_tol > 0 && opt.imag_tol < 1,
                   where << ": argument 'opt.imag_tol' must be in (0, 1); found " << opt.imag_tol);
  ASE_THROW_UNLESS(opt.zero_tol >= 0 && opt.zero_tol < 1,
                   where << ": argument 'opt.zero_tol' must be in [0, 1); found " << opt.zero_tol);
  ASE_THROW_UNLESS(opt.newton_max_iter >= 1, where << ": argument 'opt.newton_max_iter' must be >= 1; found "
                                                   << opt.newton_max_iter);
  using std::atan2;
  using std::log;
  using std::sqrt;
  SisoMargins<S> out;
  out.input = ol.input;
  out.output = ol.output;
  if (ol.status != Status::ok) {
    out.status = ol.status;
    out.message = ol.message;
    return out;
  }
  const Eigen::MatrixXd A = detail::to_double(ol.A);
  const Eigen::VectorXd b = detail::to_double(ol.b);
  const Eigen::RowVectorXd c = detail::to_double(ol.c);
  const double d = double(value_of(ol.d));
  if (!statespace::scalar_loop_well_posed(d)) {  // the closed-loop kernel's test (statespace/closed_loop.hpp)
    out.status = Status::ill_posed;
    out.message = "ase::margins::siso_margins: 1 - d_oc ~ 0 (|1 - d| / (1 + |d|) <= closed_loop_rcond_tol), "
                  "the nominal loop is ill posed";
    return out;
  }
  // nominal closed loop: multiplier k = 1
  const Eigen::MatrixXd Acl = A + b * c / (1 - d);
  out.closed_loop_abscissa = spectral_abscissa(Acl);
  if (!(out.closed_loop_abscissa < 0)) {
    out.status = Status::unstable;
    std::ostringstream os;
    os << "ase::margins::siso_margins: the nominal closed loop is not asymptotically stable "
          "(max Re lambda = "
       << out.closed_loop_abscissa << "); margins are undefined";
    out.message = os.str();
    return out;
  }
  out.dbar = 1 - d * d;
  out.dbar_zero = std::abs(out.dbar) <= opt.dbar_tol;
  const SisoResponse r(A, b, c, d);
  const double scale = std::max({A.norm(), b.norm() * c.norm(), 1e-300});
  const double w_floor = 1e-10 * scale;
  int dropped = 0;

  // ---- phase crossovers (6.8)-(6.10) ----
  std::vector<PhaseCrossover<S>> pcs;
  const double negligible = opt.zero_tol * r.gain_scale();
  {
    std::complex<double> T0;
    // T(0) is real for a real loop (a static loop, n = 0, has only the crossing at infinity)
    if (A.rows() > 0 && r.evaluate(0.0, T0) && std::abs(T0.real()) > negligible) {
      PhaseCrossover<S> p;
      p.at_zero = true;
      S re, im;
      detail::loop_value(ol, S(0), re, im);
      p.omega = S(0);
      p.value = re;
      pcs.push_back(p);
    }
    const std::vector<double> cand =
        opt.eigenproblem == CrossingEigenproblem::squared
            ? squared_phase_crossover_candidates(A, b, c, opt.imag_tol)
            : phase_crossover_candidates(A, b, c, opt.imag_tol, opt.pencil);
    for (const detail::Refined& x : detail::refine_all(r, true, cand, w_floor, opt, dropped)) {
      if (!(std::abs(r(x.omega)) > negligible)) continue;
      // T = d to within round-off: a far asymptote, the crossing at infinity below
      // (e.g. from a Markov parameter c A^k b that is zero but for round-off)
      if (d != 0 && !(std::abs(r(x.omega) - d) > negligible)) continue;
      PhaseCrossover<S> p;
      p.status = x.status;
      if (x.status != Status::ok)
        p.message = "ase::margins::siso_margins: Newton on Im T(j omega) = 0 did not meet accept_tol "
                    "near omega = " + std::to_string(x.omega);
      if constexpr (is_dual_v<S>) {
        // one Newton step in dual arithmetic on Im T(j omega) = 0 (implicit function)
        std::complex<double> T, dT;
        r.evaluate(x.omega, T, &dT);
        S re, im;
        detail::loop_value(ol, S(x.omega), re, im);
        const S w = S(x.omega) - im / dT.imag();
        detail::loop_value(ol, w, re, im);
        p.omega = w;
        p.value = re;
      } else {
        p.omega = x.omega;
        p.value = r(x.omega).real();
      }
      pcs.push_back(p);
    }
    if (d != 0) {
      PhaseCrossover<S> p;
      p.at_infinity = true;
      p.omega = S(std::numeric_limits<double>::infinity());
      p.value = ol.d;
      pcs.push_back(p);
    }
    for (PhaseCrossover<S>& p : pcs) {
      using std::abs;
      p.gain_margin = S(1) / p.value;
      p.gain_margin_db = -S(20) * detail::log10_of(S(abs(p.value)));
    }
  }
  out.phase_crossovers = pcs;

  // ---- gain crossovers (6.15)-(6.16) ----
  std::vector<GainCrossover<S>> gcs;
  {
    std::complex<double> T0;
    if (A.rows() > 0 && r.evaluate(0.0, T0) && std::abs(std::abs(T0) - 1) <= opt.accept_tol) {
      GainCrossover<S> g;
      g.at_zero = true;
      g.omega = S(0);
      g.phase_deg = S(T0.real() < 0 ? 180.0 : 0.0);
      gcs.push_back(g);
    }
    const std::vector<double> cand =
        opt.eigenproblem == CrossingEigenproblem::squared && !out.dbar_zero
            ? squared_gain_crossover_candidates(A, b, c, d, opt.imag_tol)
            : gain_crossover_candidates(A, b, c, d, opt.imag_tol, opt.dbar_tol, opt.pencil);
    const double rad2deg = 180.0 / constants<double>::pi();
    for (const detail::Refined& x : detail::refine_all(r, false, cand, w_floor, opt, dropped)) {
      GainCrossover<S> g;
      g.status = x.status;
      if (x.status != Status::ok)
        g.message = "ase::margins::siso_margins: Newton on |T(j omega)| = 1 did not meet accept_tol "
                    "near omega = " + std::to_string(x.omega);
      if constexpr (is_dual_v<S>) {
        // one Newton step in dual arithmetic on log|T(j omega)| = 0
        std::complex<double> T, dT;
        r.evaluate(x.omega, T, &dT);
        S re, im;
        detail::loop_value(ol, S(x.omega), re, im);
        const S f = S(0.5) * log(re * re + im * im);
        const S w = S(x.omega) - f / (dT / T).real();
        detail::loop_value(ol, w, re, im);
        g.omega = w;
        g.phase_deg = atan2(im, re) * rad2deg;
      } else {
        const std::complex<double> T = r(x.omega);
        g.omega = x.omega;
        g.phase_deg = std::atan2(T.imag(), T.real()) * rad2deg;
      }
      gcs.push_back(g);
    }
    if (out.dbar_zero) {  // |d| = 1: |T(j inf)| = 1 (d = 1 is excluded above: ill posed)
      GainCrossover<S> g;
      g.at_infinity = true;
      g.omega = S(std::numeric_limits<double>::infinity());
      g.phase_deg = S(d < 0 ? 180.0 : 0.0);
      gcs.push_back(g);
    }
  }
  out.gain_crossovers = gcs;

  detail::select_margins(out);
  bool not_conv = false;
  for (const auto& p : pcs) not_conv = not_conv || p.status != Status::ok;
  for (const auto& g : gcs) not_conv = not_conv || g.status != Status::ok;
  if (not_conv) {
    out.message = "ase::margins::siso_margins: Newton refinement stalled on at least one crossing "
                  "(its status is not_converged); it is kept at the eigenvalue estimate";
  }
  if (out.dbar_zero) {
    if (!out.message.empty()) out.message += "; ";
    out.message += "dbar = 1 - d^2 = 0: gain crossover at omega = infinity; (6.15) replaced by "
                   "its pencil form";
  }
  return out;
}

/// \brief SISO gain and phase margins of the ASE loop at gain \f$ G_v(i,j) \f$:
/// opens the loop (Eqs. (6.2)-(6.7)) and computes every phase and gain crossover
/// (Eqs. (6.8)-(6.20)).
/// \tparam S scalar (double or ase::dual); \tparam NX, NU, NY vehicle sizes; \tparam DG gain expression
/// \param vehicle gain-open vehicle (4.28); \param Gv gain matrix (4.30), n_u x n_y
/// \param i input (row of Gv); \param j output (column of Gv)
/// \return status unstable when the nominal closed loop (4.33) is not Hurwitz
/// (margins undefined), ill_posed when a feedback inverse does not exist.
template <class S, int NX, int NU, int NY, class DG>
SisoMargins<S> siso_margins(const statespace::StateSpace<S, NX, NU, NY>& vehicle,
                            const Eigen::MatrixBase<DG>& Gv, Index i, Index j,
                            const SisoOptions& opt = {}) {
  return siso_margins(open_loop(vehicle, Gv, i, j), opt);
}

}  // namespace ase::margins

// ---- ase::compiled: explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#define ASE_INSTANTIATION_UNIT ASE_INSTANTIATE_MARGINS_SISO
#include "ase/core/instantiation.hpp"
#ifdef ASE_INST_
namespace ase::margins {
ASE_INST_ SisoMargins<double> siso_margins<double>(const OpenLoop<double>&, const SisoOptions&);
}  // namespace ase::margins
#undef ASE_INST_
#endif

#if !ASE_COMPILED
#include "ase/margins/siso-inl.hpp"
#endif
