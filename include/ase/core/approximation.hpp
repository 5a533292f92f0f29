#pragma once
/// \file core/approximation.hpp
/// \brief ase::rfa::Approximation: the rational approximation of Eq. (3.2),
/// the output of chapter 3 and an input of chapter 4.
///
/// \f[ \tilde Q(p) = A_0 + A_1 p + A_2 p^2 + D (pI - R)^{-1} E p, \quad p = s b / V \f]
/// with all coefficient matrices real. Rows are [h; L] (nh + nL), columns are
/// [h c G] (nh + nc + nG), exactly the partition of ase::AeroTable. R is diagonal
/// with distinct negative entries for minimum-state, repeated roots for Roger
/// cast into this form by Eq. (3.4).

#include <complex>
#include <type_traits>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"

namespace ase::rfa {

/// \brief Coefficients of the rational approximation (3.2).
/// \tparam Scalar double or ase::dual (entries of the coefficient matrices)
template <class Scalar>
struct Approximation {
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  Mat A0, A1, A2;  ///< (nh+nL) x (nh+nc+nG)
  Mat D;           ///< (nh+nL) x na
  Mat E;           ///< na x (nh+nc+nG)
  Vec R;           ///< diagonal of the root matrix R (na entries, negative)
  /// Partition, as in ase::AeroTable: modes, control and gust columns, and `nl` the
  /// section-load rows n_L. `nl` is never the lag count: that is the manual's n_l, called
  /// `n_lags` in the code (MinimumState<NLag>, FitOptions::lag_count, lag_roots.size()).
  Eigen::Index nh = 0, nc = 0, ng = 0, nl = 0;

  /// Number of aerodynamic states n_a (order of R).
  Eigen::Index aero_states() const noexcept { return R.size(); }
  Eigen::Index rows() const noexcept { return nh + nl; }
  Eigen::Index cols() const noexcept { return nh + nc + ng; }

  /// Term n (0, 1, 2) restricted to rows [h] and columns [h], [c], [G].
  Mat A(int n) const { return n == 0 ? A0 : (n == 1 ? A1 : A2); }
  Mat Ahh(int n) const { return A(n).topLeftCorner(nh, nh); }
  Mat Ahc(int n) const { return A(n).block(0, nh, nh, nc); }
  Mat AhG(int n) const { return A(n).block(0, nh + nc, nh, ng); }
  Mat ALh(int n) const { return A(n).block(nh, 0, nl, nh); }
  Mat ALc(int n) const { return A(n).block(nh, nh, nl, nc); }
  Mat ALG(int n) const { return A(n).block(nh, nh + nc, nl, ng); }
  Mat Dh() const { return D.topRows(nh); }
  Mat DL() const { return D.bottomRows(nl); }
  Mat Eh() const { return E.leftCols(nh); }
  Mat Ec() const { return E.middleCols(nh, nc); }
  Mat EG() const { return E.rightCols(ng); }

  /// \brief Real and imaginary parts of Q̃(ik), Eqs. (3.5)-(3.6), in Scalar.
  template <class K>
  void evaluate_ik(const K& k, Mat& re, Mat& im) const {
    const Eigen::Index na = R.size();
    // (ik - r)^{-1} ik = (k^2 - i k r) / (k^2 + r^2)
    Vec kre(na), kim(na);
    for (Eigen::Index j = 0; j < na; ++j) {
      const Scalar den = k * k + R(j) * R(j);
      kre(j) = k * k / den;
      kim(j) = -k * R(j) / den;
    }
    re = A0 - (k * k) * A2 + D * kre.asDiagonal() * E;
    im = k * A1 + D * kim.asDiagonal() * E;
  }

  /// \brief Q̃(p) at a complex nondimensional Laplace variable p (double only).
  Eigen::MatrixXcd evaluate(std::complex<double> p) const;

  /// \brief The same approximation in another scalar type.
  template <class NewScalar>
  Approximation<NewScalar> cast() const {
    Approximation<NewScalar> out;
    auto cv = [](const auto& m) { return matrix_cast<NewScalar>(m); };
    out.A0 = cv(A0); out.A1 = cv(A1); out.A2 = cv(A2);
    out.D = cv(D); out.E = cv(E); out.R = cv(R);
    out.nh = nh; out.nc = nc; out.ng = ng; out.nl = nl;
    return out;
  }
};

// Defined outside the class so that it is not inline: the double instantiation below is
// then compiled once, in the library, however many inline callers a translation unit has.
template <class Scalar>
Eigen::MatrixXcd Approximation<Scalar>::evaluate(std::complex<double> p) const {
  static_assert(!is_dual_v<Scalar>, "Approximation::evaluate(p) needs a non-dual scalar; "
                                    "use evaluate_ik or value_of() the coefficients first");
  const Eigen::Index na = R.size();
  Eigen::VectorXcd w(na);
  for (Eigen::Index j = 0; j < na; ++j) w(j) = p / (p - std::complex<double>(R(j)));
  Eigen::MatrixXcd out = A0.template cast<std::complex<double>>() +
                         p * A1.template cast<std::complex<double>>() +
                         (p * p) * A2.template cast<std::complex<double>>();
  out += D.template cast<std::complex<double>>() * w.asDiagonal() *
         E.template cast<std::complex<double>>();
  return out;
}

}  // namespace ase::rfa

// ---- explicit instantiations (core/config.hpp, ASE_COMPILED) ----
#define ASE_INSTANTIATION_UNIT ASE_INSTANTIATE_CORE_APPROXIMATION
#include "ase/core/instantiation.hpp"
#ifdef ASE_INST_
namespace ase::rfa {
ASE_INST_ Eigen::MatrixXcd Approximation<double>::evaluate(std::complex<double>) const;
}  // namespace ase::rfa
#undef ASE_INST_
#endif
