#pragma once
/// \file term_solver.hpp
/// \brief The least-squares kernel of chapter 3 shared by Roger's fit, the minimum-state E
/// and D steps and the load rows: Eq. (3.8) in its real form for a set of terms that share
/// one unknown lag vector, with each term's constraints imposed by its rule (constraints.hpp),
/// solved by the reduction (3.13)-(3.16) or by the dense normal equations (3.9).
///
/// In the minimum-state E step the unknowns are \f$A_{0j}, A_{1j}, A_{2j}\f$ and \f$E_j\f$
/// (3.11); in the D step \f$A_{0i}^T, A_{1i}^T, A_{2i}^T\f$ and \f$D_i^T\f$ (3.12). The two are
/// the same problem with the roles of D and E exchanged, because
/// \f$D_i K E_j = \sum_n D_{in} K_n E_{nj}\f$, so one kernel serves both: "terms" sharing an
/// unknown vector x, each with its partner vector d.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>

#include "ase/core/aero_table.hpp"
#include "ase/core/config.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/rfa/approximation.hpp"
#include "ase/rfa/constraints.hpp"
#include "ase/rfa/options.hpp"

namespace ase::rfa::detail {

/// A term (i, j) of the merged matrix.
struct Term {
  Eigen::Index i, j;
};

/// \brief The least-squares kernel shared by Roger, the E step and the D step.
///
/// For a set of terms sharing the unknown vector x (length n), each term with a
/// partner vector d (column t of `partners`), it builds Eq. (3.8) with the
/// constraints applied and solves either by the reduction (3.13)-(3.16) or by
/// the dense normal equations (3.9).
/// \tparam Scalar double or dual
/// \tparam NLag compile-time length of x (lag count) or Dynamic
template <class Scalar, int NLag>
class TermSolver {
 public:
  using V = Eigen::Matrix<Scalar, NLag, 1>;
  using RowV = Eigen::Matrix<Scalar, 1, NLag>;
  using M = Eigen::Matrix<Scalar, NLag, NLag>;
  using Partners = Eigen::Matrix<Scalar, NLag, Eigen::Dynamic>;
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  TermSolver(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W, const ConstraintGrid& g,
             const Eigen::Matrix<Scalar, NLag, 1>& r)
      : t_(t), W_(W), g_(g), r_(r), n_(r.size()) {
    K_.resize(t.size(), n_);
    for (Eigen::Index l = 0; l < t.size(); ++l)
      for (Eigen::Index n = 0; n < n_; ++n) {
        const Scalar den = Scalar(t.k(l) * t.k(l)) + r(n) * r(n);
        K_(l, n) = Scalar(1.0) / den;
      }
    uR_.resize(n_);
    uI_.resize(n_);
  }

  Eigen::Index n() const { return n_; }

  /// Coefficients of the real and imaginary equations of term (i, j) at k_l, with the
  /// term's constraint imposed (ResolvedConstraint::impose):
  /// real: cA0 A0 + cA2 A2 + (d o uR) x = bR ; imag: cA1 A1 + (d o uI) x = bI.
  void equation(const ResolvedConstraint& c, Eigen::Index i, Eigen::Index j, Eigen::Index l,
                double& cA0, double& cA2, double& bR, double& cA1, double& bI) {
    c.impose(t_, i, j, l, K_, r_, cA0, cA2, bR, cA1, bI, uR_, uI_);
  }

  /// \brief Size of the partner-free block of one term (see build()).
  Eigen::Index stride() const { return n_ * (n_ + 1) / 2 + 4 * n_ + 8; }

  /// \brief The reduced pieces (3.13)-(3.16) of term (i, j) without its partner vector.
  ///
  /// Every lag coefficient of the term's equations is its partner entry d_n times a
  /// coefficient that does not depend on d (D_i K E_j = sum_n D_in K_n E_nj), and the
  /// local block (A0, A2 | A1) does not involve d at all. So the Schur complement of
  /// the local block is diag(d) Ct diag(d), its right-hand side d o bt, and the local
  /// unknowns are Lr^-1 (br - P (d o x)), with Ct, bt, P, Lr fixed by the table, the
  /// weights, the constraints and the roots. A solve only scales and sums these blocks;
  /// with cache_terms() they are built once and shared by the D and E steps of every
  /// iteration. Layout of the stride() scalars at s: Ct (lower triangle packed by
  /// columns, n(n+1)/2), bt (n), P0 and P2 (the A0 and A2 rows of the real equations'
  /// lag coupling, n each), Pi (imaginary, n), Lr^-1 (2x2 by columns), br (2), Li, bi.
  /// Returns false when the local block is numerically singular.
  bool build(Eigen::Index i, Eigen::Index j, Scalar* s) {
    const ResolvedConstraint& c = g_(i, j);
    const Eigen::Index tri = n_ * (n_ + 1) / 2;
    Scalar* Ct = s;
    Scalar* bt = s + tri;
    Scalar* P0 = bt + n_;
    Scalar* P2 = P0 + n_;
    Scalar* Pi = P2 + n_;
    Scalar* tail = Pi + n_;
    for (Eigen::Index q = 0; q < stride(); ++q) s[q] = Scalar(0);
    Scalar L00(0), L01(0), L11(0), br0(0), br1(0), Li(0), bi(0);
    double cA0, cA2, bR, cA1, bI;
    for (Eigen::Index l = 0; l < t_.size(); ++l) {
      const double w = W_[std::size_t(l)](i, j);
      const double w2 = w * w;
      if (w2 == 0.0) continue;
      equation(c, i, j, l, cA0, cA2, bR, cA1, bI);
      L00 += w2 * cA0 * cA0;
      L01 += w2 * cA0 * cA2;
      L11 += w2 * cA2 * cA2;
      br0 += w2 * cA0 * bR;
      br1 += w2 * cA2 * bR;
      Li += w2 * cA1 * cA1;
      bi += w2 * cA1 * bI;
      const double a0 = w2 * cA0, a2 = w2 * cA2, a1 = w2 * cA1;
      Eigen::Index q = 0;
      for (Eigen::Index n = 0; n < n_; ++n) {
        P0[n] += a0 * uR_(n);
        P2[n] += a2 * uR_(n);
        Pi[n] += a1 * uI_(n);
        const Scalar sr = w2 * uR_(n), si = w2 * uI_(n);
        for (Eigen::Index m = n; m < n_; ++m, ++q) Ct[q] += sr * uR_(m) + si * uI_(m);
        bt[n] += sr * bR + si * bI;
      }
    }
    // Constrained slots have zero coefficients: give them a unit pivot so the
    // slot solves to 0 and the rest is untouched (elimination of the unknown).
    if (c.steady) L00 = Scalar(1);
    if (c.real != RealRule::free) L11 = Scalar(1);
    if (c.imag != ImagRule::free) Li = Scalar(1);
    Eigen::Matrix<Scalar, 2, 2> Lr, Lri;
    Lr << L00, L01, L01, L11;
    if (!inv2(Lr, Lri) || !(double(value_of(Li)) > 0)) return false;
    // (3.14)-(3.16): C~ = C44 - C14^T C11^-1 C14 ..., here with the 2x2 (A0, A2) block
    // (the order of the operations is that of the partner-scaled form used before the
    // blocks were kept, so that a unit partner, as in the Roger fit, gives the same bits)
    const Scalar tb0 = Lri(0, 0) * br0 + Lri(0, 1) * br1, tb1 = Lri(1, 0) * br0 + Lri(1, 1) * br1;
    Eigen::Index q = 0;
    for (Eigen::Index n = 0; n < n_; ++n) {
      const Scalar T0 = Lri(0, 0) * P0[n] + Lri(0, 1) * P2[n];
      const Scalar T1 = Lri(1, 0) * P0[n] + Lri(1, 1) * P2[n];
      for (Eigen::Index m = n; m < n_; ++m, ++q)
        Ct[q] = Ct[q] - P0[m] * T0 - P2[m] * T1 - Pi[m] * Pi[n] / Li;
      bt[n] = bt[n] - P0[n] * tb0 - P2[n] * tb1 - Pi[n] * bi / Li;
    }
    tail[0] = Lri(0, 0); tail[1] = Lri(1, 0); tail[2] = Lri(0, 1); tail[3] = Lri(1, 1);
    tail[4] = br0; tail[5] = br1; tail[6] = Li; tail[7] = bi;
    return true;
  }

  /// \brief Keep the blocks of build() for up to `max_terms` terms between solves.
  ///
  /// The minimum-state iteration solves every term twice per iteration with the same
  /// block; Roger and the load rows solve each term once and leave this off. The
  /// cache holds max_terms * stride() scalars; above 512 MB it stays off (the blocks
  /// are then rebuilt in every solve, the same arithmetic).
  void cache_terms(Eigen::Index max_terms) {
    const double bytes = double(max_terms) * double(stride()) * double(sizeof(Scalar));
    if (max_terms <= 0 || bytes > 512e6) return;
    slot_.assign(std::size_t(t_.rows() * t_.cols()), -1);
    store_.clear();
    store_.reserve(std::size_t(max_terms * stride()));
    ok_.clear();
    cache_limit_ = max_terms;
  }

  /// Invert the 2x2 local block; false when numerically singular.
  static bool inv2(const Eigen::Matrix<Scalar, 2, 2>& A, Eigen::Matrix<Scalar, 2, 2>& Ai) {
    const Scalar det = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
    using std::abs;
    const double scale = double(value_of(abs(A(0, 0) * A(1, 1))) + value_of(abs(A(0, 1) * A(1, 0))));
    if (!(double(value_of(abs(det))) > 1e-13 * scale)) return false;
    Ai(0, 0) = A(1, 1) / det;
    Ai(1, 1) = A(0, 0) / det;
    Ai(0, 1) = -A(0, 1) / det;
    Ai(1, 0) = -A(1, 0) / det;
    return true;
  }

  /// Write the coefficients of term (i, j) from its solved local slots and x, the
  /// constrained ones recovered by the term's rule (ResolvedConstraint::recover).
  void finish(Eigen::Index i, Eigen::Index j, const Scalar* d, const V& x, Scalar s0, Scalar s1,
              Scalar s2, Mat& A0, Mat& A1, Mat& A2) const {
    g_(i, j).recover(t_, i, j, d, x, K_, r_, s0, s1, s2, A0(i, j), A1(i, j), A2(i, j));
  }

  /// \brief Reduced solve (3.13)-(3.16): eliminate each term's A0, A1, A2
  /// (2x2 and 1x1 blocks, "term by term"), solve the n x n system for x, recover.
  Status solve_reduced(const std::vector<Term>& terms, const Partners& P, V& x, Mat& A0, Mat& A1,
                       Mat& A2) {
    const std::size_t nt = terms.size();
    const Eigen::Index tri = n_ * (n_ + 1) / 2, st = stride();
    // Scratch for the blocks that are not (and will not be) cached, sized before any
    // pointer into it is taken.
    std::size_t scratch = nt;
    if (!slot_.empty()) {
      scratch = 0;
      Eigen::Index room = cache_limit_ - Eigen::Index(ok_.size());
      for (const Term& tm : terms) {
        if (slot_[std::size_t(tm.i * t_.cols() + tm.j)] >= 0) continue;
        if (room > 0) --room;
        else ++scratch;
      }
    }
    if (work_.size() < scratch * std::size_t(st)) work_.resize(scratch * std::size_t(st));
    blocks_.resize(nt);
    C_.setZero(n_, n_);
    b_.setZero(n_);
    std::size_t used = 0;
    for (std::size_t tt = 0; tt < nt; ++tt) {
      const Eigen::Index i = terms[tt].i, j = terms[tt].j;
      const Scalar* s = nullptr;
      bool ok = true;
      if (!slot_.empty()) {
        int& sl = slot_[std::size_t(i * t_.cols() + j)];
        if (sl < 0 && Eigen::Index(ok_.size()) < cache_limit_) {
          sl = int(ok_.size());
          store_.resize(store_.size() + std::size_t(st));  // within the reserved capacity
          ok_.push_back(build(i, j, &store_[std::size_t(sl) * std::size_t(st)]) ? 1 : 0);
        }
        if (sl >= 0) {
          s = &store_[std::size_t(sl) * std::size_t(st)];
          ok = ok_[std::size_t(sl)] != 0;
        }
      }
      if (!s) {
        Scalar* w = &work_[used++ * std::size_t(st)];
        ok = build(i, j, w);
        s = w;
      }
      if (!ok) return Status::singular;
      blocks_[tt] = s;
      const Scalar* d = P.col(Eigen::Index(tt)).data();
      const Scalar* Ct = s;
      const Scalar* bt = s + tri;
      Eigen::Index q = 0;
      for (Eigen::Index n = 0; n < n_; ++n) {
        const Scalar dn = d[n];
        for (Eigen::Index m = n; m < n_; ++m, ++q) C_(m, n) += (dn * d[m]) * Ct[q];
        b_(n) += dn * bt[n];
      }
    }
    for (Eigen::Index n = 0; n < n_; ++n)
      for (Eigen::Index m = n + 1; m < n_; ++m) C_(n, m) = C_(m, n);
    Status s = solve_spd(C_, b_, x);
    if constexpr (std::is_same_v<Scalar, double>) {
      if (s == Status::singular && min_norm_) s = solve_minimum_norm(terms, P, x);
    }
    if (s != Status::ok) return s;
    for (std::size_t tt = 0; tt < nt; ++tt) {
      const Scalar* d = P.col(Eigen::Index(tt)).data();
      const Scalar* P0 = blocks_[tt] + tri + n_;
      const Scalar* P2 = P0 + n_;
      const Scalar* Pi = P2 + n_;
      const Scalar* tail = Pi + n_;
      Scalar r0 = tail[4], r2 = tail[5], ri = tail[7];
      for (Eigen::Index n = 0; n < n_; ++n) {  // (3.14)-(3.15): br - P (d o x)
        const Scalar y = d[n] * x(n);
        r0 -= P0[n] * y;
        r2 -= P2[n] * y;
        ri -= Pi[n] * y;
      }
      finish(terms[tt].i, terms[tt].j, d, x, tail[0] * r0 + tail[2] * r2, ri / tail[6],
             tail[1] * r0 + tail[3] * r2, A0, A1, A2);
    }
    return Status::ok;
  }

  /// \brief The explicit weighted equations [W*][A*] x = [W*] b of (3.8) of the terms: rows
  /// 2 (t nk + l) (real) and 2 (t nk + l) + 1 (imaginary) for term t at table index l;
  /// columns 3 t, 3 t + 1, 3 t + 2 the term's A0, A1, A2, then the n lag unknowns.
  void dense_equations(const std::vector<Term>& terms, const Partners& P, Mat& A,
                       Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& rhs) {
    const Eigen::Index nt = Eigen::Index(terms.size()), nk = t_.size();
    A = Mat::Zero(2 * nk * nt, 3 * nt + n_);
    rhs = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Zero(2 * nk * nt);
    double cA0, cA2, bR, cA1, bI;
    for (Eigen::Index tt = 0; tt < nt; ++tt) {
      const Eigen::Index i = terms[std::size_t(tt)].i, j = terms[std::size_t(tt)].j;
      const ResolvedConstraint& c = g_(i, j);
      for (Eigen::Index l = 0; l < nk; ++l) {
        const double w = W_[std::size_t(l)](i, j);
        equation(c, i, j, l, cA0, cA2, bR, cA1, bI);
        const Eigen::Index rr = 2 * (tt * nk + l), ri = rr + 1;
        A(rr, 3 * tt + 0) = w * cA0;
        A(rr, 3 * tt + 2) = w * cA2;
        A(ri, 3 * tt + 1) = w * cA1;
        for (Eigen::Index n = 0; n < n_; ++n) {
          A(rr, 3 * nt + n) = w * P(n, tt) * uR_(n);
          A(ri, 3 * nt + n) = w * P(n, tt) * uI_(n);
        }
        rhs(rr) = w * bR;
        rhs(ri) = w * bI;
      }
    }
  }

  /// \brief Dense path: the explicit weighted matrix [W*][A*] of (3.8) with all
  /// terms' A0, A1, A2 and x as unknowns, normal equations (3.9), one LDLT.
  Status solve_dense(const std::vector<Term>& terms, const Partners& P, V& x, Mat& A0, Mat& A1,
                     Mat& A2) {
    const Eigen::Index nt = Eigen::Index(terms.size());
    const Eigen::Index nu = 3 * nt + n_;
    Mat A;
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rhs;
    dense_equations(terms, P, A, rhs);
    Mat C(nu, nu);
    if constexpr (std::is_same_v<Scalar, double>) {
      C.setZero();
      C.template selfadjointView<Eigen::Lower>().rankUpdate(A.transpose());
      C.template triangularView<Eigen::StrictlyUpper>() = C.transpose();
    } else {
      C = (A.transpose() * A).eval();
    }
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> b = (A.transpose() * rhs).eval();
    for (Eigen::Index tt = 0; tt < nt; ++tt) {  // removed unknowns: a unit pivot, solved to 0
      const ResolvedConstraint& c = g_(terms[std::size_t(tt)].i, terms[std::size_t(tt)].j);
      if (c.steady) C(3 * tt, 3 * tt) = Scalar(1);
      if (c.imag != ImagRule::free) C(3 * tt + 1, 3 * tt + 1) = Scalar(1);
      if (c.real != RealRule::free) C(3 * tt + 2, 3 * tt + 2) = Scalar(1);
    }
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> sol;
    const Status s = solve_spd(C, b, sol);
    // rank-deficient and allowed: the minimum-norm lag vector of the reduced path
    if (s == Status::singular && min_norm_) return solve_reduced(terms, P, x, A0, A1, A2);
    if (s != Status::ok) return s;
    x = sol.tail(n_);
    for (Eigen::Index tt = 0; tt < nt; ++tt)
      finish(terms[std::size_t(tt)].i, terms[std::size_t(tt)].j, P.col(tt).data(), x,
             sol(3 * tt), sol(3 * tt + 1), sol(3 * tt + 2), A0, A1, A2);
    return Status::ok;
  }

  Status solve(Solver s, const std::vector<Term>& terms, const Partners& P, V& x, Mat& A0,
               Mat& A1, Mat& A2) {
    // The dense path is a double-precision reference (tests, benchmarks); other
    // scalars always take the reduced path, which keeps dual builds light.
    if constexpr (std::is_same_v<Scalar, double>) {
      if (s == Solver::dense) return solve_dense(terms, P, x, A0, A1, A2);
    }
    (void)s;
    return solve_reduced(terms, P, x, A0, A1, A2);
  }

  const Eigen::Matrix<Scalar, Eigen::Dynamic, NLag>& K() const { return K_; }

  /// Accept rank-deficient systems with the minimum-norm solution (double only);
  /// used for the load rows, whose lag part may not determine D_L uniquely.
  void allow_minimum_norm(bool on) { min_norm_ = on; }
  /// Number of systems solved in the minimum-norm sense.
  int rank_deficient() const { return rank_deficient_; }

 private:
  /// LDLT solve of the symmetric positive definite C x = b; Status::singular when C is
  /// (numerically) only semi-definite.
  template <class MC, class VB, class VX>
  static Status solve_spd(const MC& C, const VB& b, VX& x) {
    if (C.rows() == 0) { x.resize(0); return Status::ok; }
    Eigen::LDLT<MC> ldlt(C);
    double dmax = 0, dmin = std::numeric_limits<double>::infinity();
    for (Eigen::Index n = 0; n < C.rows(); ++n) {
      const double v = double(value_of(ldlt.vectorD()(n)));
      dmax = std::max(dmax, std::abs(v));
      dmin = std::min(dmin, v);
    }
    if (ldlt.info() != Eigen::Success || !(dmin > 1e-15 * dmax)) return Status::singular;
    x = ldlt.solve(b);
    for (Eigen::Index n = 0; n < x.size(); ++n)
      if (!std::isfinite(double(value_of(x(n))))) return Status::not_finite;
    return Status::ok;
  }

  /// \brief The minimum-norm least-squares lag vector x of a rank-deficient solve (double).
  ///
  /// The normal matrix of the reduced solve squares the condition number of the equations
  /// (3.8), so its rank is not decided on it: the weighted equations of each term are
  /// built again, the term's own unknowns (A0, A2 in the real rows, A1 in the imaginary
  /// rows) eliminated by projecting the rows onto the orthogonal complement of their
  /// columns (a Householder QR of at most two columns), and the stacked lag equations
  /// solved by a complete orthogonal decomposition: the x of least norm among the
  /// least-squares solutions, columns whose pivot is below 1e-12 of the largest dropped.
  /// The term's own unknowns then follow from x as in the regular solve.
  Status solve_minimum_norm(const std::vector<Term>& terms, const Partners& P, V& x) {
    const Eigen::Index nk = t_.size(), nt = Eigen::Index(terms.size());
    Mat A;
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rhs;
    dense_equations(terms, P, A, rhs);
    Eigen::MatrixXd G(2 * nk * nt, n_ + 1);  // projected [lag coefficients | right-hand side]
    Eigen::Index rows = 0;
    // rows `eq` of term tt projected onto the orthogonal complement of its free local columns
    auto project = [&](Eigen::Index tt, Eigen::Index parity, const std::vector<Eigen::Index>& locals) {
      const auto eq = Eigen::seqN(2 * tt * nk + parity, nk, 2);
      Eigen::MatrixXd E(nk, n_ + 1);
      E.leftCols(n_) = A(eq, Eigen::seqN(3 * nt, n_));
      E.col(n_) = rhs(eq);
      Eigen::MatrixXd L(nk, Eigen::Index(locals.size()));
      Eigen::Index f = 0;
      for (const Eigen::Index c : locals) L.col(f++) = A(eq, 3 * tt + c);
      if (f > 0) {
        const Eigen::HouseholderQR<Eigen::MatrixXd> qr(L);
        E.applyOnTheLeft(qr.householderQ().transpose());
      }
      G.middleRows(rows, nk - f) = E.bottomRows(nk - f);
      rows += nk - f;
    };
    for (Eigen::Index tt = 0; tt < nt; ++tt) {
      const ResolvedConstraint& c = g_(terms[std::size_t(tt)].i, terms[std::size_t(tt)].j);
      std::vector<Eigen::Index> real_locals, imag_locals;  // the free ones among A0, A2 | A1
      if (!c.steady) real_locals.push_back(0);
      if (c.real == RealRule::free) real_locals.push_back(2);
      if (c.imag == ImagRule::free) imag_locals.push_back(1);
      project(tt, 0, real_locals);
      project(tt, 1, imag_locals);
    }
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(rows, n_);
    cod.setThreshold(1e-12);
    cod.compute(G.topLeftCorner(rows, n_));
    const Eigen::VectorXd y = cod.solve(G.col(n_).head(rows));
    for (Eigen::Index n = 0; n < n_; ++n)
      if (!std::isfinite(y(n))) return Status::not_finite;
    x = y;
    ++rank_deficient_;
    return Status::ok;
  }

  const AeroTable& t_;
  const std::vector<Eigen::MatrixXd>& W_;
  const ConstraintGrid& g_;
  Eigen::Matrix<Scalar, NLag, 1> r_;
  Eigen::Index n_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, NLag> K_;  ///< K(k_l) of (3.5), nk x n
  Eigen::Matrix<Scalar, NLag, 1> uR_, uI_;
  M C_;   ///< reduced matrix of one solve (lower triangle summed, then mirrored)
  V b_;   ///< its right-hand side
  std::vector<int> slot_;         ///< term i * cols + j -> cached block, -1 none; empty: no cache
  std::vector<Scalar> store_;     ///< cached blocks (build()), reserved by cache_terms()
  std::vector<char> ok_;          ///< per cached block: local block regular
  Eigen::Index cache_limit_ = 0;  ///< most blocks the cache holds
  std::vector<Scalar> work_;      ///< blocks of one solve that are not cached
  std::vector<const Scalar*> blocks_;  ///< the block of each term of the current solve
  bool min_norm_ = false;
  int rank_deficient_ = 0;
};

/// Check the number of equations against the unknowns of one least-squares solve (throws
/// ase::invalid_input naming `where` and `what` when there are fewer equations).
ASE_INLINE void check_counts(const char* where, const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                             const ConstraintGrid& g, const std::vector<Term>& terms, Eigen::Index n,
                             const char* what);

/// Load rows (3.3.3): one D step per load row with the E (and R) of Q_h.
template <class Scalar, int NA>
Status fit_load_rows(const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                     const ConstraintGrid& g, Approximation<Scalar>& a, Solver solver,
                     std::string* note = nullptr) {
  if (t.nl == 0) return Status::ok;
  const Eigen::Index na = a.R.size();
  std::vector<Term> terms(static_cast<std::size_t>(t.cols()));
  const Eigen::Matrix<Scalar, NA, 1> r = a.R;
  TermSolver<Scalar, NA> ts(t, W, g, r);
  ts.allow_minimum_norm(true);
  const Eigen::Matrix<Scalar, NA, Eigen::Dynamic> P = a.E;
  Eigen::Matrix<Scalar, NA, 1> x(na);
  for (Eigen::Index i = t.nh; i < t.rows(); ++i) {
    for (Eigen::Index j = 0; j < t.cols(); ++j) terms[std::size_t(j)] = Term{i, j};
    const Status s = ts.solve(solver, terms, P, x, a.A0, a.A1, a.A2);
    if (s != Status::ok) return s;
    a.D.row(i) = x.transpose();
  }
  if (note && ts.rank_deficient() > 0)
    *note = "load rows (3.3.3): " + std::to_string(ts.rank_deficient()) +
            " rank-deficient row fit(s) (the lag part of E does not determine D_L uniquely); "
            "minimum-norm least-squares solution used";
  return Status::ok;
}

}  // namespace ase::rfa::detail

#if !ASE_COMPILED
#include "ase/rfa/term_solver-inl.hpp"
#endif
