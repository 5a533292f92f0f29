#pragma once
/// \file decompositions.hpp
/// \brief Compiled mode (ase::compiled): the Eigen decompositions the library uses, on
/// dynamic-size double and complex<double> matrices, compiled once.
///
/// Header-only use (ASE_COMPILED undefined) gets nothing from this header. With ASE_COMPILED
/// it declares the decompositions below as explicit instantiations (`extern template`), so a
/// translation unit that links ase::compiled does not instantiate, optimize and emit Eigen's
/// eigensolvers, Schur and Hessenberg reductions, LU, QR, SVD and Cholesky factorizations
/// again: the library's source src/core_decompositions.cpp defines them. They dominate what a
/// numerical translation unit costs to compile, which is why they are compiled once
/// (docs/performance.md has the measured cost). Results are bit for bit the same: the same
/// source compiled with the same flags.
///
/// What is declared: each class (its non-template members, where Eigen does the work: e.g.
/// PartialPivLU::compute(), HessenbergDecomposition::_compute, JacobiSVD::compute) and,
/// where `compute` is itself a member template defined outside the class, its instantiation
/// for the plain matrix type, the one Eigen's own constructors and `eigenvalues()`,
/// `partialPivLu()`, `inverse()` forward to. A decomposition of an expression, of a fixed-size
/// matrix or of another scalar (dual numbers, long double) is instantiated where it is used,
/// as in header-only mode. Like every explicit instantiation of ase::compiled, this requires
/// the user's translation units and the library to agree on Eigen's configuration macros
/// (EIGEN_DONT_VECTORIZE, EIGEN_MAX_ALIGN_BYTES, ...) and instruction set.

#include "ase/core/config.hpp"

#if ASE_INSTANTIATE_CORE_DECOMPOSITIONS || ASE_COMPILED
#include <Eigen/Dense>
#endif

#define ASE_INSTANTIATION_UNIT ASE_INSTANTIATE_CORE_DECOMPOSITIONS
#include "ase/core/instantiation.hpp"
#ifdef ASE_INST_
namespace Eigen {
// eigenvalue problems
ASE_INST_ class EigenSolver<MatrixXd>;
ASE_INST_ EigenSolver<MatrixXd>& EigenSolver<MatrixXd>::compute<MatrixXd>(const EigenBase<MatrixXd>&, bool);
ASE_INST_ class ComplexEigenSolver<MatrixXcd>;
ASE_INST_ ComplexEigenSolver<MatrixXcd>& ComplexEigenSolver<MatrixXcd>::compute<MatrixXcd>(const EigenBase<MatrixXcd>&,
                                                                                           bool);
ASE_INST_ class SelfAdjointEigenSolver<MatrixXd>;
ASE_INST_ SelfAdjointEigenSolver<MatrixXd>& SelfAdjointEigenSolver<MatrixXd>::compute<MatrixXd>(
    const EigenBase<MatrixXd>&, int);
ASE_INST_ class RealQZ<MatrixXd>;
// Schur and Hessenberg reductions (the Lyapunov and Sylvester solvers, the eigensolvers)
ASE_INST_ class RealSchur<MatrixXd>;
ASE_INST_ RealSchur<MatrixXd>& RealSchur<MatrixXd>::compute<MatrixXd>(const EigenBase<MatrixXd>&, bool);
ASE_INST_ class ComplexSchur<MatrixXcd>;
ASE_INST_ ComplexSchur<MatrixXcd>& ComplexSchur<MatrixXcd>::compute<MatrixXcd>(const EigenBase<MatrixXcd>&, bool);
ASE_INST_ class HessenbergDecomposition<MatrixXd>;
ASE_INST_ class HessenbergDecomposition<MatrixXcd>;
// linear systems
ASE_INST_ class PartialPivLU<MatrixXd>;
ASE_INST_ class PartialPivLU<MatrixXcd>;
ASE_INST_ class FullPivLU<MatrixXd>;
ASE_INST_ class FullPivLU<MatrixXcd>;
ASE_INST_ class LLT<MatrixXd>;
ASE_INST_ LLT<MatrixXd>& LLT<MatrixXd>::compute<MatrixXd>(const EigenBase<MatrixXd>&);
ASE_INST_ class LDLT<MatrixXd>;
ASE_INST_ LDLT<MatrixXd>& LDLT<MatrixXd>::compute<MatrixXd>(const EigenBase<MatrixXd>&);
// least squares and singular values
ASE_INST_ class HouseholderQR<MatrixXd>;
ASE_INST_ class ColPivHouseholderQR<MatrixXd>;
ASE_INST_ ColPivHouseholderQR<MatrixXd>& ColPivHouseholderQR<MatrixXd>::compute<MatrixXd>(const EigenBase<MatrixXd>&);
ASE_INST_ class JacobiSVD<MatrixXcd, NoQRPreconditioner>;
ASE_INST_ class JacobiSVD<MatrixXd>;
ASE_INST_ class CompleteOrthogonalDecomposition<MatrixXd>;
}  // namespace Eigen
#undef ASE_INST_
#endif
