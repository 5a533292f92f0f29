#pragma once
/// \file frequency_response-inl.hpp
/// \brief Definitions of <ase/margins/frequency_response.hpp> (core/config.hpp, `ASE_INLINE`).

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ase/margins/frequency_response.hpp"

namespace ase::margins {

ASE_INLINE SisoResponse::SisoResponse(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                      const Eigen::RowVectorXd& c, double d)
    : d_(d) {
  const char* where = "ase::margins::SisoResponse";
  validate::square(where, "A", A);
  validate::shape(where, "b", b, A.rows(), 1);
  validate::shape(where, "c", c, 1, A.rows());
  validate::finite(where, "A", A);
  validate::finite(where, "b", b);
  validate::finite(where, "c", c);
  validate::finite_scalar(where, "d", d);
  if (A.rows() > 0) {
    Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(A);
    H_ = hd.matrixH();
    const Eigen::MatrixXd Q = hd.matrixQ();
    bt_ = Q.transpose() * b;
    ct_ = c * Q;
  } else {
    H_.resize(0, 0);
    bt_.resize(0);
    ct_.resize(1, 0);
  }
}

// linalg::HessenbergLU factors H - j omega I: (j omega I - H)^{-1} v = -lu.solve(v)

ASE_INLINE bool SisoResponse::evaluate(double omega, cd& T, cd* dT_domega) const {
  if (states() == 0) {
    T = d_;
    if (dT_domega) *dT_domega = 0;
    return true;
  }
  const linalg::HessenbergLU lu(H_, cd(0, omega));
  if (lu.singular()) return false;
  const Eigen::VectorXcd x = -lu.solve(bt_.cast<cd>());
  const cd Tv = (ct_.cast<cd>() * x)(0) + d_;
  if (!detail::finite(Tv)) return false;
  T = Tv;
  if (dT_domega) {
    const Eigen::VectorXcd z = -lu.solve(x);
    *dT_domega = cd(0, -1) * (ct_.cast<cd>() * z)(0);
  }
  return true;
}

ASE_INLINE double SisoResponse::magnitude_scale(double omega) const {
  if (states() == 0) return std::abs(d_);
  const linalg::HessenbergLU lu(H_, cd(0, omega));
  if (lu.singular()) return 0;
  const Eigen::VectorXcd x = lu.solve(bt_.cast<cd>());  // -x: only its norm is used
  const double s = ct_.norm() * x.norm() + std::abs(d_);
  return std::isfinite(s) ? s : 0;
}

ASE_INLINE double SisoResponse::gain_scale() const {
  double s = std::abs(d_);
  if (states() == 0) return s;
  s = std::max(s, magnitude_scale(0.0));
  const double hn = H_.norm();
  if (hn > 0) s = std::max(s, ct_.norm() * bt_.norm() / hn);
  return s;
}

ASE_INLINE SisoResponse::cd SisoResponse::operator()(double omega) const {
  cd T(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN());
  evaluate(omega, T);
  return T;
}

ASE_INLINE bool loop_eigenvectors(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                  const Eigen::RowVectorXd& c, double omega, Eigen::VectorXcd& X,
                                  Eigen::VectorXcd& Y) {
  using cd = std::complex<double>;
  const Eigen::Index n = A.rows();
  Eigen::MatrixXcd M = -A.cast<cd>();
  M.diagonal().array() += cd(0, omega);
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
  if (n > 0 && !(lu.rcond() > 10 * std::numeric_limits<double>::epsilon())) return false;
  X = lu.solve(b.cast<cd>());
  Y = lu.transpose().solve(c.transpose().cast<cd>());
  return detail::finite(X.sum()) && detail::finite(Y.sum());
}

ASE_INLINE MimoResponse::MimoResponse(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      const Eigen::MatrixXd& C, const Eigen::MatrixXd& D)
    : D_(D) {
  const char* where = "ase::margins::MimoResponse";
  validate::square(where, "A", A);
  validate::shape(where, "B", B, A.rows(), -1);
  validate::shape(where, "C", C, -1, A.rows());
  validate::shape(where, "D", D, C.rows(), B.cols());
  validate::finite(where, "A", A);
  validate::finite(where, "B", B);
  validate::finite(where, "C", C);
  validate::finite(where, "D", D);
  if (A.rows() > 0) {
    Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(A);
    H_ = hd.matrixH();
    const Eigen::MatrixXd Q = hd.matrixQ();
    Bt_ = Q.transpose() * B;
    Ct_ = C * Q;
  } else {
    H_.resize(0, 0);
    Bt_.resize(0, B.cols());
    Ct_.resize(C.rows(), 0);
  }
}

ASE_INLINE bool MimoResponse::evaluate(double omega, Eigen::MatrixXcd& P) const {
  P = D_.cast<cd>();
  if (H_.rows() == 0) return true;
  const linalg::HessenbergLU lu(H_, cd(0, omega));
  if (lu.singular()) return false;
  for (Eigen::Index k = 0; k < Bt_.cols(); ++k) {
    const Eigen::VectorXcd x = -lu.solve(Bt_.col(k).cast<cd>());
    P.col(k) += Ct_.cast<cd>() * x;
  }
  return detail::finite(P.sum());
}

ASE_INLINE NyquistData nyquist(const SisoResponse& loop, const Eigen::VectorXd& omega) {
  validate::finite("ase::margins::nyquist", "omega", omega);
  NyquistData out;
  out.omega = omega;
  out.re.resize(omega.size());
  out.im.resize(omega.size());
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    const std::complex<double> T = loop(omega(k));
    out.re(k) = T.real();
    out.im(k) = T.imag();
  }
  return out;
}

ASE_INLINE Eigen::VectorXd log_grid(double w_min, double w_max, Eigen::Index points) {
  const char* where = "ase::margins::log_grid";
  validate::positive(where, "w_min", w_min);
  validate::positive(where, "w_max", w_max);
  ASE_THROW_UNLESS(w_max > w_min, where << ": argument 'w_max' must exceed w_min = " << w_min
                                        << "; found " << w_max);
  ASE_THROW_UNLESS(points >= 2, where << ": argument 'points' must be >= 2; found " << points);
  Eigen::VectorXd w(points);
  const double a = std::log(w_min), b = std::log(w_max);
  for (Eigen::Index k = 0; k < points; ++k)
    w(k) = std::exp(a + (b - a) * double(k) / double(points - 1));
  return w;
}

}  // namespace ase::margins
