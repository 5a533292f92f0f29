// Reference TU of the compile-cost benchmark for the demo (examples/demo.cpp): the Eigen
// decompositions and products the demo's call graph instantiates (fits, plants, sweeps,
// p-k, SISO and MIMO margins, gust covariance by Lyapunov), called directly.
#include <Eigen/Dense>

#include <complex>
#include <iostream>

int main(int argc, char**) {
  const Eigen::Index n = 4 + argc;
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXcd Z = Eigen::MatrixXcd::Random(n, n);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  const Eigen::VectorXcd bz = Eigen::VectorXcd::Random(n);
  double s = 0.0;
  s += Eigen::LDLT<Eigen::MatrixXd>(A * A.transpose()).solve(b).sum();
  // the fit's start vector (leading eigenvector of L L^T) and input checks
  s += Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A * A.transpose()).eigenvectors().sum();
  s += Eigen::PartialPivLU<Eigen::MatrixXd>(A).solve(A).sum();
  s += Eigen::FullPivLU<Eigen::MatrixXd>(A).solve(b).sum();
  s += Eigen::FullPivLU<Eigen::MatrixXcd>(Z).solve(bz).real().sum();
  s += Eigen::HouseholderQR<Eigen::MatrixXd>(A).solve(b).sum();
  Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  s += es.eigenvalues().real().sum() + es.eigenvectors().real().sum();
  Eigen::RealQZ<Eigen::MatrixXd> qz(A, B, false);  // SISO phase crossovers (6.8)
  s += qz.matrixS().sum() + qz.matrixT().sum();
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ces(Z);
  s += ces.eigenvalues().real().sum() + ces.eigenvectors().real().sum();
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu(Z);
  s += lu.solve(bz).real().sum() + lu.rcond();
  Eigen::JacobiSVD<Eigen::MatrixXcd, Eigen::NoQRPreconditioner> svd(Z, Eigen::ComputeFullU | Eigen::ComputeFullV);
  s += svd.singularValues().sum() + svd.matrixV().real().sum() + svd.matrixU().real().sum();
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(A);
  s += hd.matrixH().sum() + Eigen::MatrixXd(hd.matrixQ()).sum();
  Eigen::RealSchur<Eigen::MatrixXd> rs(A);
  s += rs.matrixT().sum() + rs.matrixU().sum();
  s += (Z * Z).real().sum() + (A * B).sum() + (A.transpose() * B).sum();
  std::cout << s << "\n";
  return 0;
}
