#pragma once
/// \file op4.hpp
/// \brief NASTRAN OUTPUT4 (`.op4`) matrices in memory: Op4Matrix, Op4File and the options of
/// the reader (io/op4_reader.hpp) and the writer (io/op4_writer.hpp). The split of a
/// tabulated aerodynamic matrix into an ase::AeroTable is io/nastran_aero.hpp.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/core/error.hpp"  // ase::invalid_input, which every reader throws

namespace ase::io {

/// \brief One OUTPUT4 matrix: its name, NASTRAN form and type, and its values.
///
/// Values are held as complex doubles whatever the type; for real types (1, 2)
/// the imaginary parts are zero. `form` is stored as read and not acted upon:
/// OUTPUT4 writes every column of a symmetric (form 6) matrix in full.
struct Op4Matrix {
  std::string name;          ///< matrix name, blanks trimmed (at most 8 characters)
  int form = 2;              ///< NASTRAN form: 1 square, 2 rectangular, 3 diagonal, 6 symmetric, ...
  int type = 2;              ///< 1 real single, 2 real double, 3 complex single, 4 complex double
  Eigen::MatrixXcd values;   ///< NROW x NCOL

  /// \brief True for types 3 and 4.
  bool is_complex() const noexcept { return type == 3 || type == 4; }
  /// \brief True for types 2 and 4.
  bool is_double() const noexcept { return type == 2 || type == 4; }
  Eigen::Index rows() const noexcept { return values.rows(); }
  Eigen::Index cols() const noexcept { return values.cols(); }

  /// \brief The real part; throws ase::invalid_input if the matrix is of a complex type.
  ASE_INLINE Eigen::MatrixXd real(const char* where = "ase::io::Op4Matrix::real") const;

  /// \brief A real matrix of type 2 (or 1 if `single`); form 6 if square and
  /// exactly symmetric, 1 if square, else 2.
  static ASE_INLINE Op4Matrix from_real(std::string name, const Eigen::MatrixXd& m, bool single = false);
  /// \brief A complex matrix of type 4 (or 3 if `single`), form 1 if square else 2.
  static ASE_INLINE Op4Matrix from_complex(std::string name, const Eigen::MatrixXcd& m, bool single = false);
};

/// \brief The contents of one OUTPUT4 file, in file order.
struct Op4File {
  std::vector<Op4Matrix> matrices;  ///< every matrix, repeated names kept
  std::string source;               ///< file name (or a label), for messages
  bool binary = false;              ///< binary (unformatted) or ASCII
  bool big_endian = false;          ///< byte order of a binary file
  bool key64 = false;               ///< 64-bit record keys (binary only)

  /// \brief Names in file order (with repeats).
  ASE_INLINE std::vector<std::string> names() const;
  /// \brief All matrices named `name` (case-insensitive), in file order.
  ASE_INLINE std::vector<const Op4Matrix*> find(const std::string& name) const;
  /// \brief How many matrices are named `name`.
  Eigen::Index count(const std::string& name) const { return Eigen::Index(find(name).size()); }
  /// \brief The `occurrence`-th matrix named `name` (0-based); throws
  /// ase::invalid_input listing the names present when there is none.
  ASE_INLINE const Op4Matrix& get(const std::string& name, Eigen::Index occurrence = 0) const;

  static ASE_INLINE bool equal_names(const std::string& a, const std::string& b);
};

/// \brief Reader limits (docs/model-format.md, "Limits").
///
/// Memory: the reader returns dense matrices (16 bytes per entry), and a header
/// claims its size before any value is read. A claim is accepted only when the
/// file backs it: all matrices of a file together may hold at most
/// (file size in bytes + `max_unbacked_entries`) entries, checked at each header
/// before memory is committed. A few bytes that claim 8192 x 8192 matrices are
/// refused at once, and the memory a file can cost is bounded by
/// 16 x (its size + `max_unbacked_entries`) bytes. Time is linear in the file
/// size (ASCII lines are streamed, not indexed).
struct Op4ReadOptions {
  /// Largest NROW * NCOL of one matrix (a header claiming more is rejected before
  /// any allocation).
  Eigen::Index max_entries = Eigen::Index(1) << 26;
  /// Entries beyond the file's size in bytes that the matrices of one file may
  /// hold together (zero entries that sparse storage leaves out); 2^22 entries
  /// are 64 MiB of dense storage.
  Eigen::Index max_unbacked_entries = Eigen::Index(1) << 22;
  /// Largest file read_op4() reads, in bytes (2 GiB).
  std::uintmax_t max_file_bytes = std::uintmax_t(1) << 31;
  /// Accept NaN/Inf values (rejected by default).
  bool allow_non_finite = false;
};

/// \brief Column storage written by write_op4.
enum class Op4Storage {
  dense,   ///< one record per non-zero column, first to last non-zero row
  sparse,  ///< non-BIGMAT strings (IS = IROW + 65536 (L+1)); needs NROW < 65536
  bigmat   ///< BIGMAT strings (L+1, IROW), NROW written negative
};

/// \brief Writer options.
struct Op4WriteOptions {
  bool binary = false;       ///< binary (unformatted) instead of ASCII
  bool big_endian = false;   ///< byte order of a binary file
  bool key64 = false;        ///< 64-bit record keys (binary only)
  Op4Storage storage = Op4Storage::dense;
  /// ASCII significant digits after the point; 16 (format 1P,3E23.16) round-trips doubles.
  int digits = 16;
};


}  // namespace ase::io

#if !ASE_COMPILED
#include "ase/io/op4-inl.hpp"
#endif
