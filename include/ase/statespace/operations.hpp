#pragma once
/// \file operations.hpp
/// \brief Operations on ase::statespace::StateSpace: append (block diagonal), series,
/// parallel, frequency response at s = iω, poles, DC gain, and the
/// fixed-connection closure of Eqs. (4.22)-(4.25).
///
/// \code
///   auto g  = ase::statespace::series(actuator, plant);            // u -> actuator -> plant -> y
///   Eigen::MatrixXcd H = ase::statespace::frequency_response(g, 12.0);  // (iωI - A) X = B solved, not inverted
///   auto cl = ase::statespace::connect(ase::statespace::append(k, g), {{"plant.y", "k.u"}, {"k.y", "actuator.u"}});
/// \endcode

#include <cmath>
#include <complex>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ase/core/decompositions.hpp"
#include "ase/core/dims.hpp"
#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/linalg/eigen_solver.hpp"
#include "ase/statespace/state_space.hpp"

namespace ase::statespace {

/// Dynamic-size state-space system, the result type of size-changing operations.
template <class Scalar>
using StateSpaceX = StateSpace<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;

namespace detail {

/// Reciprocal condition estimate of an LU factorization, 0 for an exactly zero
/// or non-finite pivot (Eigen's estimator reports 1 for an exactly singular matrix).
template <class LU>
double lu_rcond(const LU& lu) {
  using std::isfinite;
  const Eigen::Index n = lu.matrixLU().rows();
  if (n == 0) return 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = double(value_of(lu.matrixLU()(i, i)));
    if (d == 0.0 || !isfinite(d)) return 0.0;
  }
  const double r = double(value_of(lu.rcond()));
  return isfinite(r) ? r : 0.0;
}

inline std::vector<std::string> concat_names(const std::vector<std::string>& a, Eigen::Index na,
                                             const std::vector<std::string>& b, Eigen::Index nb) {
  if (Eigen::Index(a.size()) != na || Eigen::Index(b.size()) != nb) return {};
  std::vector<std::string> out = a;
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

template <class SS>
void check_system(const char* where, const char* arg, const SS& s) {
  ASE_THROW_UNLESS(s.A.rows() == s.A.cols() && s.B.rows() == s.A.rows() &&
                       s.C.cols() == s.A.rows() && s.D.rows() == s.C.rows() &&
                       s.D.cols() == s.B.cols(),
                   where << ": argument '" << arg
                         << "' must have consistent A (n x n), B (n x m), C (p x n), D (p x m); "
                            "found A "
                         << s.A.rows() << "x" << s.A.cols() << ", B " << s.B.rows() << "x"
                         << s.B.cols() << ", C " << s.C.rows() << "x" << s.C.cols() << ", D "
                         << s.D.rows() << "x" << s.D.cols());
}

/// m.block(r0, c0, b.rows(), b.cols()) = b, skipped for an empty b: a block of an
/// empty matrix (null data) at a nonzero offset is undefined pointer arithmetic
/// (UBSan: "applying non-zero offset to null pointer"), e.g. C of a system without states.
template <class M, class B>
void set_block(M& m, Eigen::Index r0, Eigen::Index c0, const B& b) {
  if (b.size() > 0) m.block(r0, c0, b.rows(), b.cols()) = b;
}

}  // namespace detail

/// \brief Block-diagonal union of two systems: states, inputs and outputs
/// stacked, no interaction (the assembly step of Eqs. (4.21) and (4.26)).
/// \tparam S scalar; the sizes of both operands propagate (Dynamic if either is)
template <class S, int NX1, int NU1, int NY1, int NX2, int NU2, int NY2>
StateSpace<S, dim_sum<NX1, NX2>, dim_sum<NU1, NU2>, dim_sum<NY1, NY2>> append(
    const StateSpace<S, NX1, NU1, NY1>& a, const StateSpace<S, NX2, NU2, NY2>& b) {
  detail::check_system("ase::statespace::append", "a", a);
  detail::check_system("ase::statespace::append", "b", b);
  StateSpace<S, dim_sum<NX1, NX2>, dim_sum<NU1, NU2>, dim_sum<NY1, NY2>> r;
  const Eigen::Index n1 = a.states(), n2 = b.states(), m1 = a.inputs(), m2 = b.inputs(),
                     p1 = a.outputs(), p2 = b.outputs();
  r.A.setZero(n1 + n2, n1 + n2);
  r.B.setZero(n1 + n2, m1 + m2);
  r.C.setZero(p1 + p2, n1 + n2);
  r.D.setZero(p1 + p2, m1 + m2);
  detail::set_block(r.A, 0, 0, a.A);
  detail::set_block(r.A, n1, n1, b.A);
  detail::set_block(r.B, 0, 0, a.B);
  detail::set_block(r.B, n1, m1, b.B);
  detail::set_block(r.C, 0, 0, a.C);
  detail::set_block(r.C, p1, n1, b.C);
  detail::set_block(r.D, 0, 0, a.D);
  detail::set_block(r.D, p1, m1, b.D);
  r.state_names = detail::concat_names(a.state_names, n1, b.state_names, n2);
  r.input_names = detail::concat_names(a.input_names, m1, b.input_names, m2);
  r.output_names = detail::concat_names(a.output_names, p1, b.output_names, p2);
  return r;
}

/// \brief Series connection u → first → second → y (the outputs of `first`
/// drive the inputs of `second`); states [x_first; x_second].
template <class S, int NX1, int NU1, int NY1, int NX2, int NY2>
StateSpace<S, dim_sum<NX1, NX2>, NU1, NY2> series(const StateSpace<S, NX1, NU1, NY1>& first,
                                                 const StateSpace<S, NX2, NY1, NY2>& second) {
  detail::check_system("ase::statespace::series", "first", first);
  detail::check_system("ase::statespace::series", "second", second);
  ASE_THROW_UNLESS(first.outputs() == second.inputs(),
                   "ase::statespace::series: argument 'second' must have as many inputs as 'first' has "
                   "outputs ("
                       << first.outputs() << "); found " << second.inputs());
  const Eigen::Index n1 = first.states(), n2 = second.states();
  StateSpace<S, dim_sum<NX1, NX2>, NU1, NY2> r;
  r.A.setZero(n1 + n2, n1 + n2);
  r.A.topLeftCorner(n1, n1) = first.A;
  r.A.bottomLeftCorner(n2, n1) = second.B * first.C;
  r.A.bottomRightCorner(n2, n2) = second.A;
  r.B.resize(n1 + n2, first.inputs());
  r.B.topRows(n1) = first.B;
  r.B.bottomRows(n2) = second.B * first.D;
  r.C.resize(second.outputs(), n1 + n2);
  r.C.leftCols(n1) = second.D * first.C;
  r.C.rightCols(n2) = second.C;
  r.D = second.D * first.D;
  r.state_names = detail::concat_names(first.state_names, n1, second.state_names, n2);
  r.input_names = first.input_names;
  r.output_names = second.output_names;
  return r;
}

/// \brief Parallel connection: common inputs, outputs summed; states [x_a; x_b].
template <class S, int NX1, int NU, int NY, int NX2>
StateSpace<S, dim_sum<NX1, NX2>, NU, NY> parallel(const StateSpace<S, NX1, NU, NY>& a,
                                                 const StateSpace<S, NX2, NU, NY>& b) {
  detail::check_system("ase::statespace::parallel", "a", a);
  detail::check_system("ase::statespace::parallel", "b", b);
  ASE_THROW_UNLESS(a.inputs() == b.inputs() && a.outputs() == b.outputs(),
                   "ase::statespace::parallel: argument 'b' must have " << a.inputs() << " inputs and "
                                                            << a.outputs()
                                                            << " outputs like 'a'; found "
                                                            << b.inputs() << " and "
                                                            << b.outputs());
  const Eigen::Index n1 = a.states(), n2 = b.states();
  StateSpace<S, dim_sum<NX1, NX2>, NU, NY> r;
  r.A.setZero(n1 + n2, n1 + n2);
  r.A.topLeftCorner(n1, n1) = a.A;
  r.A.bottomRightCorner(n2, n2) = b.A;
  r.B.resize(n1 + n2, a.inputs());
  r.B.topRows(n1) = a.B;
  r.B.bottomRows(n2) = b.B;
  r.C.resize(a.outputs(), n1 + n2);
  r.C.leftCols(n1) = a.C;
  r.C.rightCols(n2) = b.C;
  r.D = a.D + b.D;
  r.state_names = detail::concat_names(a.state_names, n1, b.state_names, n2);
  r.input_names = a.input_names;
  r.output_names = a.output_names;
  return r;
}

/// \brief Transfer matrix G(s) = C (sI - A)⁻¹ B + D at a complex s, by an LU
/// solve of (sI - A) X = B (never an explicit inverse). Plain-double systems.
/// If s is an eigenvalue of A the result is not finite; check poles() first.
template <class S, int NX, int NU, int NY>
Eigen::MatrixXcd transfer_matrix(const StateSpace<S, NX, NU, NY>& sys, std::complex<double> s) {
  static_assert(!is_dual_v<S> && !is_complex_v<S>,
                "ase::statespace::transfer_matrix: needs a plain real scalar; use frequency_response_parts "
                "for dual numbers");
  using cd = std::complex<double>;
  const Eigen::Index n = sys.states();
  Eigen::MatrixXcd M = -sys.A.template cast<double>().template cast<cd>();
  M.diagonal().array() += s;
  Eigen::MatrixXcd G = sys.D.template cast<double>().template cast<cd>();
  // no states or no inputs: nothing to solve (Eigen's triangular solve on an empty
  // matrix binds a reference to its null data, undefined behaviour found by UBSan)
  if (n > 0 && sys.B.cols() > 0) {
    const Eigen::MatrixXcd X = Eigen::PartialPivLU<Eigen::MatrixXcd>(M).solve(
        sys.B.template cast<double>().template cast<cd>());
    G.noalias() += sys.C.template cast<double>().template cast<cd>() * X;
  }
  return G;
}

/// \brief Frequency response G(iω), Eq. (4.9) evaluated on the imaginary axis.
template <class S, int NX, int NU, int NY>
Eigen::MatrixXcd frequency_response(const StateSpace<S, NX, NU, NY>& sys, double omega) {
  return transfer_matrix(sys, std::complex<double>(0.0, omega));
}

/// \brief Real and imaginary parts of G(iω) in any real scalar (double or dual).
template <class S>
struct FrequencyResponseParts {
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> re;  ///< Re G(iω)
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> im;  ///< Im G(iω)
};

/// \brief G(iω) = C (iωI - A)⁻¹ B + D as real and imaginary parts, from the real
/// 2n x 2n system [-A -ωI; ωI -A][X_r; X_i] = [B; 0]; works with ase::dual
/// (where std::complex<dual> is not available).
/// \tparam S double or ase::dual
template <class S, int NX, int NU, int NY>
FrequencyResponseParts<S> frequency_response_parts(const StateSpace<S, NX, NU, NY>& sys,
                                                   double omega) {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = sys.states(), m = sys.inputs();
  Mat big = Mat::Zero(2 * n, 2 * n);
  big.topLeftCorner(n, n) = -sys.A;
  big.bottomRightCorner(n, n) = -sys.A;
  for (Eigen::Index i = 0; i < n; ++i) {
    big(i, n + i) = S(-omega);
    big(n + i, i) = S(omega);
  }
  Mat rhs = Mat::Zero(2 * n, m);
  rhs.topRows(n) = sys.B;
  FrequencyResponseParts<S> out;
  out.re = sys.D;
  out.im = Mat::Zero(sys.outputs(), m);
  if (n > 0 && m > 0) {  // an empty right-hand side: nothing to solve (see transfer_matrix)
    const Mat X = Eigen::PartialPivLU<Mat>(big).solve(rhs);
    out.re += sys.C * X.topRows(n);
    out.im += sys.C * X.bottomRows(n);
  }
  return out;
}

/// \brief Poles: eigenvalues of A (of its value for dual numbers).
template <class S, int NX, int NU, int NY>
Eigen::VectorXcd poles(const StateSpace<S, NX, NU, NY>& sys) {
  const Eigen::MatrixXd A = value_of(sys.A).template cast<double>();
  if (A.rows() == 0) return Eigen::VectorXcd();
  ase::linalg::RealEigenSolver es;
  es.compute(A, false);
  return es.eigenvalues();
}

/// \brief Result of dc_gain(): G(0) = D - C A⁻¹ B, or a status if A is singular.
template <class S, int NU, int NY>
struct DcGain {
  Eigen::Matrix<S, NY, NU> gain;  ///< G(0); meaningful only when status == ok
  Status status = Status::ok;     ///< singular if A has an eigenvalue at 0 (to round-off)
  std::string message;            ///< why, when status != ok
  double rcond = 1.0;             ///< reciprocal condition estimate of A
};

/// \brief Zero-frequency gain G(0) = D - C A⁻¹ B (e.g. the actuator
/// effectiveness (4.39) once rigid-body modes are removed).
template <class S, int NX, int NU, int NY>
DcGain<S, NU, NY> dc_gain(const StateSpace<S, NX, NU, NY>& sys) {
  DcGain<S, NU, NY> out;
  out.gain = sys.D;
  if (sys.states() == 0) return out;
  Eigen::PartialPivLU<Eigen::Matrix<S, NX, NX>> lu(sys.A);
  out.rcond = detail::lu_rcond(lu);
  if (!(out.rcond > 1e3 * constants<double>::epsilon())) {
    out.status = Status::singular;
    out.message = "ase::statespace::dc_gain: A has an eigenvalue at 0 to round-off (rcond = " + std::to_string(out.rcond) + ")";
    return out;
  }
  if (sys.B.cols() > 0) out.gain -= sys.C * lu.solve(sys.B);  // no inputs: nothing to solve
  return out;
}

/// \brief A fixed connection u_{e_i} = y_{e_j}, Eq. (4.23), by output and input name.
struct Connection {
  std::string from;  ///< name of the output y_{e_j}
  std::string to;    ///< name of the input u_{e_i}
};

/// \brief A fixed connection by index: input `input` is driven by output `output`.
struct IndexConnection {
  Eigen::Index output = 0;  ///< output index (row of C)
  Eigen::Index input = 0;   ///< input index (column of B)
};

/// \brief Extra checks of connect(): which element each input and output belongs
/// to, so that an element's output cannot drive its own input (Sec. 4.3.2).
struct ConnectOptions {
  std::vector<Eigen::Index> input_element;   ///< element id per input (empty: no check)
  std::vector<Eigen::Index> output_element;  ///< element id per output (empty: no check)
  double rcond_tol = 1e-12;                  ///< well-posedness threshold on I - D22·I2
};

namespace detail {

template <class SS>
std::string io_label(const SS& s, bool output, Eigen::Index i) {
  const std::vector<std::string>& names = output ? s.output_names : s.input_names;
  std::ostringstream os;
  os << (output ? "output " : "input ") << i;
  if (i >= 0 && i < Eigen::Index(names.size())) os << " '" << names[std::size_t(i)] << "'";
  return os.str();
}

template <class SS>
std::string connection_label(const SS& s, std::size_t k, const IndexConnection& c) {
  std::ostringstream os;
  os << "connection #" << k << " (" << io_label(s, true, c.output) << " -> "
     << io_label(s, false, c.input) << ")";
  return os.str();
}

// true if row k or column k of the square matrix M has a nonzero value
template <class Mat>
bool any_nonzero_in(const Mat& M, Eigen::Index k) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    if (value_of(M(k, j)) != 0 || value_of(M(j, k)) != 0) return true;
  return false;
}

inline Eigen::Index find_name(const std::vector<std::string>& names, const std::string& n) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return Eigen::Index(i);
  return -1;
}

}  // namespace detail

/// \brief Closes fixed connections inside one system, Eqs. (4.22)-(4.25).
///
/// Each connection sets u_i = y_j. The connected inputs and outputs are removed;
/// the others keep their order (and names). With u₂ = y₂ in connection order
/// (I₂ = I), \f$ \tilde D_{22} = (I - D_{22})^{-1} \f$,
/// A_c = A + B₂ D̃₂₂ C₂, B_c = B₁ + B₂ D̃₂₂ D₂₁, C_c = C₁ + D₁₂ D̃₂₂ C₂,
/// D_c = D₁₁ + D₁₂ D̃₂₂ D₂₁.
/// \throws ase::invalid_input naming the offending connection if an index is out
///         of range, an input or output appears in two connections, an element
///         drives its own input (when `options` gives the elements), or the
///         loop is not well posed (I - D₂₂ I₂ singular).
template <class S, int NX, int NU, int NY>
StateSpaceX<S> connect(const StateSpace<S, NX, NU, NY>& sys,
                       const std::vector<IndexConnection>& connections,
                       const ConnectOptions& options = {}) {
  constexpr const char* where = "ase::statespace::connect";
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  detail::check_system(where, "sys", sys);
  const Eigen::Index n = sys.states(), m = sys.inputs(), p = sys.outputs();
  const Eigen::Index nk = Eigen::Index(connections.size());
  std::vector<Eigen::Index> in_used(std::size_t(m), -1), out_used(std::size_t(p), -1);
  const bool el_in = Eigen::Index(options.input_element.size()) == m;
  const bool el_out = Eigen::Index(options.output_element.size()) == p;
  for (std::size_t k = 0; k < connections.size(); ++k) {
    const IndexConnection& c = connections[k];
    ASE_THROW_UNLESS(c.output >= 0 && c.output < p,
                     where << ": " << detail::connection_label(sys, k, c)
                           << ": output index must be in [0, " << p << "); found " << c.output);
    ASE_THROW_UNLESS(c.input >= 0 && c.input < m,
                     where << ": " << detail::connection_label(sys, k, c)
                           << ": input index must be in [0, " << m << "); found " << c.input);
    ASE_THROW_UNLESS(out_used[std::size_t(c.output)] < 0,
                     where << ": " << detail::connection_label(sys, k, c) << ": "
                           << detail::io_label(sys, true, c.output)
                           << " already appears in connection #" << out_used[std::size_t(c.output)]
                           << "; route it through a splitting junction (Sec. 4.3.2)");
    ASE_THROW_UNLESS(in_used[std::size_t(c.input)] < 0,
                     where << ": " << detail::connection_label(sys, k, c) << ": "
                           << detail::io_label(sys, false, c.input)
                           << " already appears in connection #" << in_used[std::size_t(c.input)]
                           << "; sum the signals in a summing junction (Sec. 4.3.2)");
    if (el_in && el_out)
      ASE_THROW_UNLESS(options.input_element[std::size_t(c.input)] !=
                           options.output_element[std::size_t(c.output)],
                       where << ": " << detail::connection_label(sys, k, c)
                             << ": an element's output cannot be connected to its own input "
                                "(Sec. 4.3.2)");
    out_used[std::size_t(c.output)] = Eigen::Index(k);
    in_used[std::size_t(c.input)] = Eigen::Index(k);
  }
  std::vector<Eigen::Index> in1, out1;
  for (Eigen::Index i = 0; i < m; ++i)
    if (in_used[std::size_t(i)] < 0) in1.push_back(i);
  for (Eigen::Index i = 0; i < p; ++i)
    if (out_used[std::size_t(i)] < 0) out1.push_back(i);
  const Eigen::Index m1 = Eigen::Index(in1.size()), p1 = Eigen::Index(out1.size());

  // partitions of (4.22), u2/y2 in connection order so that I2 = I
  Mat B1(n, m1), B2(n, nk), C1(p1, n), C2(nk, n), D11(p1, m1), D12(p1, nk), D21(nk, m1),
      D22(nk, nk);
  // rows/columns of B and C are copied only when the system has states: a row of an
  // empty matrix (null data) at a nonzero index is undefined pointer arithmetic (UBSan)
  const bool has_states = sys.states() > 0;
  if (has_states)
    for (Eigen::Index j = 0; j < m1; ++j) B1.col(j) = sys.B.col(in1[std::size_t(j)]);
  for (Eigen::Index k = 0; k < nk; ++k) {
    if (has_states) {
      B2.col(k) = sys.B.col(connections[std::size_t(k)].input);
      C2.row(k) = sys.C.row(connections[std::size_t(k)].output);
    }
  }
  if (has_states)
    for (Eigen::Index i = 0; i < p1; ++i) C1.row(i) = sys.C.row(out1[std::size_t(i)]);
  for (Eigen::Index i = 0; i < p1; ++i) {
    for (Eigen::Index j = 0; j < m1; ++j) D11(i, j) = sys.D(out1[std::size_t(i)], in1[std::size_t(j)]);
    for (Eigen::Index k = 0; k < nk; ++k)
      D12(i, k) = sys.D(out1[std::size_t(i)], connections[std::size_t(k)].input);
  }
  for (Eigen::Index k = 0; k < nk; ++k) {
    for (Eigen::Index j = 0; j < m1; ++j)
      D21(k, j) = sys.D(connections[std::size_t(k)].output, in1[std::size_t(j)]);
    for (Eigen::Index l = 0; l < nk; ++l)
      D22(k, l) = sys.D(connections[std::size_t(k)].output, connections[std::size_t(l)].input);
  }

  StateSpaceX<S> r;
  if (nk > 0) {
    const Mat IminusD = Mat::Identity(nk, nk) - D22;
    const Eigen::PartialPivLU<Mat> lu(IminusD);
    const double rc = detail::lu_rcond(lu);
    if (!(rc > options.rcond_tol)) {
      std::ostringstream os;
      for (Eigen::Index k = 0; k < nk; ++k)
        if (detail::any_nonzero_in(D22, k))
          os << "\n  " << detail::connection_label(sys, std::size_t(k), connections[std::size_t(k)]);
      ASE_THROW_UNLESS(false, where << ": the fixed connections are not well posed: I - D22*I2 "
                                       "is singular (reciprocal condition "
                                    << rc << "); the algebraic loop runs through" << os.str());
    }
    // (I - D22)^-1 [C2 D21]; a side with no columns (no states, no external inputs) is
    // not solved: Eigen's triangular solve would bind a reference to its null data
    const Mat Ct2 = C2.cols() > 0 ? Mat(lu.solve(C2)) : Mat(nk, 0);
    const Mat Dt21 = D21.cols() > 0 ? Mat(lu.solve(D21)) : Mat(nk, 0);
    r.A = sys.A + B2 * Ct2;
    r.B = B1 + B2 * Dt21;
    r.C = C1 + D12 * Ct2;
    r.D = D11 + D12 * Dt21;
  } else {
    r.A = sys.A;
    r.B = B1;
    r.C = C1;
    r.D = D11;
  }
  r.state_names = sys.state_names;
  if (Eigen::Index(sys.input_names.size()) == m)
    for (Eigen::Index j : in1) r.input_names.push_back(sys.input_names[std::size_t(j)]);
  if (Eigen::Index(sys.output_names.size()) == p)
    for (Eigen::Index i : out1) r.output_names.push_back(sys.output_names[std::size_t(i)]);
  return r;
}

/// \brief connect() by names: each Connection{from, to} joins the output named
/// `from` to the input named `to` (names from sys.output_names / input_names).
template <class S, int NX, int NU, int NY>
StateSpaceX<S> connect(const StateSpace<S, NX, NU, NY>& sys,
                       const std::vector<Connection>& connections,
                       const ConnectOptions& options = {}) {
  constexpr const char* where = "ase::statespace::connect";
  std::vector<IndexConnection> idx;
  for (std::size_t k = 0; k < connections.size(); ++k) {
    const Connection& c = connections[k];
    const Eigen::Index o = detail::find_name(sys.output_names, c.from);
    const Eigen::Index i = detail::find_name(sys.input_names, c.to);
    ASE_THROW_UNLESS(o >= 0, where << ": connection #" << k << " ('" << c.from << "' -> '"
                                   << c.to << "'): no output named '" << c.from << "'");
    ASE_THROW_UNLESS(i >= 0, where << ": connection #" << k << " ('" << c.from << "' -> '"
                                   << c.to << "'): no input named '" << c.to << "'");
    idx.push_back({o, i});
  }
  return connect(sys, idx, options);
}

}  // namespace ase::statespace
