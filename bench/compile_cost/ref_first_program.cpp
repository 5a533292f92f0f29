// Reference TU of the compile-cost benchmark for the README's first program
// (examples/example_first_program.cpp): the Eigen decompositions and products that the
// first program's call graph instantiates (minimum-state fit, plant, state-space sweep,
// k-method reference), called directly on run-time matrices. A header-only library can
// hardly compile the first program faster than this; the target is within 2x.
#include <Eigen/Dense>

#include <complex>
#include <iostream>

int main(int argc, char**) {
  const Eigen::Index n = 4 + argc;
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXcd Z = Eigen::MatrixXcd::Random(n, n);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  const Eigen::VectorXcd bz = Eigen::VectorXcd::Random(n);
  double s = 0.0;
  // least squares of the fit (3.11)-(3.14)
  s += Eigen::LDLT<Eigen::MatrixXd>(A * A.transpose()).solve(b).sum();
  // the fit's start vector (leading eigenvector of L L^T) and input checks
  s += Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A * A.transpose()).eigenvectors().sum();
  // plant (4.5): M-bar inverse
  s += Eigen::PartialPivLU<Eigen::MatrixXd>(A).solve(A).sum();
  // state-space sweep: eigenvalues and eigenvectors
  Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  s += es.eigenvalues().real().sum() + es.eigenvectors().real().sum();
  // k-method reference on complex matrices
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ces(Z);
  s += ces.eigenvalues().real().sum() + ces.eigenvectors().real().sum();
  s += Eigen::PartialPivLU<Eigen::MatrixXcd>(Z).solve(bz).real().sum();
  Eigen::JacobiSVD<Eigen::MatrixXcd, Eigen::NoQRPreconditioner> svd(Z, Eigen::ComputeFullV);
  s += svd.singularValues().sum() + svd.matrixV().real().sum();
  s += (Z * Z).real().sum() + (A * A).sum();
  std::cout << s << "\n";
  return 0;
}
