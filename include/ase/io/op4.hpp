#pragma once
/// \file op4.hpp
/// \brief NASTRAN OUTPUT4 (`.op4`) matrices: reader, writer, and the split of a
/// tabulated aerodynamic matrix (QHHL, or one QHH per k) into an ase::AeroTable.
///
/// Every variant OUTPUT4 writes is read:
///  - ASCII (formatted, the Fortran format string on the header line, e.g.
///    `1P,5E16.9`; `D` exponents and exponent-only fields such as `1.0-300` too)
///    and binary (Fortran unformatted sequential records, each framed by a 4-byte
///    byte count before and after);
///  - binary in either byte order (detected from the first record marker) and
///    with 32- or 64-bit record keys (header record of 24 or 48 bytes);
///  - dense columns (ICOL, IROW = first row, NW, values) and sparse columns
///    (IROW = 0, then strings); non-BIGMAT strings carry one header word
///    IS = IROW + 65536 (L + 1), BIGMAT strings (NROW < 0 in the header, or
///    NROW >= 65536) carry two words L + 1, IROW; L is the string's length in
///    words;
///  - types 1 (real single), 2 (real double), 3 (complex single), 4 (complex double).
///
/// Word counts. In binary files a word is 4 bytes with 32-bit keys (a double is
/// two words) and 8 bytes with 64-bit keys (every real is one 8-byte word). In
/// ASCII files the NW of a dense column counts numbers (a complex entry is two),
/// while sparse NW and string lengths L count words as in binary with 32-bit keys.
/// Each matrix ends with the dummy column record ICOL = NCOL + 1.
///
/// Matrices keep the order of the file and repeated names are kept: NASTRAN
/// writes one QHH per Mach number and reduced frequency under the same name.
/// Malformed input (truncated records, inconsistent record lengths, indices out
/// of range, non-finite values, bad headers) throws ase::invalid_input naming the
/// source, the matrix and the position; the reader never reads out of bounds.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ase/core/aero_table.hpp"
#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/io/file.hpp"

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
  Eigen::MatrixXd real(const char* where = "ase::io::Op4Matrix::real") const {
    ASE_THROW_UNLESS(!is_complex(), where << ": matrix '" << name
                                          << "' must be real (type 1 or 2); found type " << type);
    return values.real();
  }

  /// \brief A real matrix of type 2 (or 1 if `single`); form 6 if square and
  /// exactly symmetric, 1 if square, else 2.
  static Op4Matrix from_real(std::string name, const Eigen::MatrixXd& m, bool single = false) {
    Op4Matrix r;
    r.name = std::move(name);
    r.type = single ? 1 : 2;
    r.values = m.cast<std::complex<double>>();
    r.form = m.rows() == m.cols() ? ((m - m.transpose()).isZero(0.0) ? 6 : 1) : 2;
    return r;
  }
  /// \brief A complex matrix of type 4 (or 3 if `single`), form 1 if square else 2.
  static Op4Matrix from_complex(std::string name, const Eigen::MatrixXcd& m, bool single = false) {
    Op4Matrix r;
    r.name = std::move(name);
    r.type = single ? 3 : 4;
    r.values = m;
    r.form = m.rows() == m.cols() ? 1 : 2;
    return r;
  }
};

/// \brief The contents of one OUTPUT4 file, in file order.
struct Op4File {
  std::vector<Op4Matrix> matrices;  ///< every matrix, repeated names kept
  std::string source;               ///< file name (or a label), for messages
  bool binary = false;              ///< binary (unformatted) or ASCII
  bool big_endian = false;          ///< byte order of a binary file
  bool key64 = false;               ///< 64-bit record keys (binary only)

  /// \brief Names in file order (with repeats).
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const Op4Matrix& m : matrices) n.push_back(m.name);
    return n;
  }
  /// \brief All matrices named `name` (case-insensitive), in file order.
  std::vector<const Op4Matrix*> find(const std::string& name) const {
    std::vector<const Op4Matrix*> r;
    for (const Op4Matrix& m : matrices)
      if (equal_names(m.name, name)) r.push_back(&m);
    return r;
  }
  /// \brief How many matrices are named `name`.
  Eigen::Index count(const std::string& name) const { return Eigen::Index(find(name).size()); }
  /// \brief The `occurrence`-th matrix named `name` (0-based); throws
  /// ase::invalid_input listing the names present when there is none.
  const Op4Matrix& get(const std::string& name, Eigen::Index occurrence = 0) const {
    const std::vector<const Op4Matrix*> f = find(name);
    if (occurrence < 0 || occurrence >= Eigen::Index(f.size())) {
      std::ostringstream os;
      for (size_t i = 0; i < matrices.size(); ++i) os << (i ? ", " : "") << matrices[i].name;
      ASE_THROW_UNLESS(false, "ase::io::Op4File::get: " << source << ": matrix '" << name << "'"
                                  << (occurrence ? " occurrence " + std::to_string(occurrence) : std::string())
                                  << " not found; the file holds " << f.size() << " of that name"
                                  << " among [" << os.str() << "]");
    }
    return *f[size_t(occurrence)];
  }

  static bool equal_names(const std::string& a, const std::string& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
      if (std::toupper(static_cast<unsigned char>(a[i])) != std::toupper(static_cast<unsigned char>(b[i])))
        return false;
    return true;
  }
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

namespace detail::op4 {

inline constexpr const char* where_read = "ase::io::read_op4";

[[noreturn]] inline void fail(const std::string& source, const std::string& msg) {
  ASE_THROW_UNLESS(false, where_read << ": " << source << ": " << msg);
  throw 0;  // unreachable
}

inline std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\0' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\0' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

/// Header values common to both encodings, checked.
struct Header {
  std::int64_t ncol = 0, nrow = 0, form = 0, type = 0;
  std::string name;
  bool bigmat = false;
};

/// Dense entries committed so far in one file, against the file's size (Op4ReadOptions).
struct Budget {
  std::int64_t file_bytes = 0, committed = 0;
};

inline void check_header(const std::string& src, Header& h, const Op4ReadOptions& opt, const std::string& at,
                         Budget& budget) {
  if (h.name.empty()) h.name = "(unnamed)";
  for (char c : h.name)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126)
      fail(src, at + ": matrix name must be printable text; found byte " +
                    std::to_string(int(static_cast<unsigned char>(c))));
  const std::string m = at + ": matrix '" + h.name + "': ";
  if (h.ncol < 0) fail(src, m + "NCOL must be >= 0; found " + std::to_string(h.ncol));
  if (h.nrow == std::numeric_limits<std::int64_t>::min())
    fail(src, m + "NROW out of range");
  if (h.nrow < 0) {
    h.bigmat = true;
    h.nrow = -h.nrow;
  }
  if (h.nrow >= 65536) h.bigmat = true;
  if (h.type < 1 || h.type > 4)
    fail(src, m + "NTYPE must be 1, 2, 3 or 4; found " + std::to_string(h.type));
  if (h.form < 1 || h.form > 9)
    fail(src, m + "form NF must be 1..9; found " + std::to_string(h.form));
  if (h.nrow > std::int64_t(1) << 31 || h.ncol > std::int64_t(1) << 31 ||
      (h.nrow > 0 && h.ncol > opt.max_entries / h.nrow))
    fail(src, m + "size " + std::to_string(h.nrow) + " x " + std::to_string(h.ncol) +
                  " exceeds the reader limit of " + std::to_string(opt.max_entries) +
                  " entries (Op4ReadOptions::max_entries)");
  const std::int64_t entries = h.nrow * h.ncol;
  const std::int64_t allowed = budget.file_bytes + std::int64_t(opt.max_unbacked_entries);
  if (entries > allowed - budget.committed)
    fail(src, m + "size " + std::to_string(h.nrow) + " x " + std::to_string(h.ncol) + " (" +
                  std::to_string(entries) + " entries, with " + std::to_string(budget.committed) +
                  " already read) is not backed by the file: a file of " + std::to_string(budget.file_bytes) +
                  " bytes may hold at most " + std::to_string(allowed) +
                  " dense entries (its size + Op4ReadOptions::max_unbacked_entries = " +
                  std::to_string(opt.max_unbacked_entries) + ")");
  budget.committed += entries;
}

inline void store(const std::string& src, const Header& h, Op4Matrix& M, std::int64_t col, std::int64_t row0,
                  const std::vector<double>& reals, const Op4ReadOptions& opt, const std::string& at) {
  const bool cplx = h.type >= 3;
  const std::int64_t n = cplx ? std::int64_t(reals.size() / 2) : std::int64_t(reals.size());
  if (cplx && reals.size() % 2 != 0)
    fail(src, at + ": matrix '" + h.name + "' column " + std::to_string(col) +
                  ": a complex string must hold an even number of reals; found " + std::to_string(reals.size()));
  if (row0 < 1 || row0 > h.nrow || n > h.nrow - row0 + 1)
    fail(src, at + ": matrix '" + h.name + "' column " + std::to_string(col) + ": rows " + std::to_string(row0) +
                  ".." + std::to_string(row0 + n - 1) + " outside 1.." + std::to_string(h.nrow));
  for (std::int64_t i = 0; i < n; ++i) {
    const double re = cplx ? reals[size_t(2 * i)] : reals[size_t(i)];
    const double im = cplx ? reals[size_t(2 * i + 1)] : 0.0;
    if (!opt.allow_non_finite && !(std::isfinite(re) && std::isfinite(im)))
      fail(src, at + ": matrix '" + h.name + "' has a non-finite value at row " + std::to_string(row0 + i) +
                    ", column " + std::to_string(col));
    M.values(Eigen::Index(row0 - 1 + i), Eigen::Index(col - 1)) = std::complex<double>(re, im);
  }
}

/// Strings of a sparse column must not overlap or go back (a later one would overwrite).
inline void check_string_order(const std::string& src, const Header& h, std::int64_t col, std::int64_t row0,
                               std::int64_t last_row, const std::string& at) {
  if (row0 <= last_row)
    fail(src, at + ": matrix '" + h.name + "' column " + std::to_string(col) + ": a string starts at row " +
                  std::to_string(row0) + ", at or before row " + std::to_string(last_row) +
                  " of the previous string; strings must be in increasing row order without overlap");
}

// ---------------------------------------------------------------- binary ----
class BinaryReader {
 public:
  BinaryReader(const std::string& data, const std::string& src, const Op4ReadOptions& opt)
      : d_(reinterpret_cast<const unsigned char*>(data.data())), n_(data.size()), src_(src), opt_(opt) {
    budget_.file_bytes = std::int64_t(data.size());
  }

  void read(Op4File& out) {
    const std::uint32_t le = u32(0, false), be = u32(0, true);
    big_ = !(le == 24 || le == 48);
    if (big_ && !(be == 24 || be == 48)) fail(src_, "first record marker is neither 24 nor 48 bytes");
    key64_ = (big_ ? be : le) == 48;
    out.binary = true;
    out.big_endian = big_;
    out.key64 = key64_;
    while (pos_ < n_) {
      if (n_ - pos_ < 4) fail(src_, at() + ": " + std::to_string(n_ - pos_) + " stray bytes after the last record");
      out.matrices.push_back(read_matrix());
    }
  }

 private:
  const unsigned char* d_;
  size_t n_;
  size_t pos_ = 0;
  std::string src_;
  Op4ReadOptions opt_;
  Budget budget_;
  bool big_ = false, key64_ = false;

  std::string at() const { return "byte " + std::to_string(pos_); }

  std::uint64_t uint(size_t p, int bytes, bool big) const {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
      const std::uint64_t b = d_[p + size_t(big ? i : bytes - 1 - i)];
      v = (v << 8) | b;
    }
    return v;
  }
  std::uint32_t u32(size_t p, bool big) const { return n_ >= p + 4 ? std::uint32_t(uint(p, 4, big)) : 0u; }
  std::int64_t key(size_t p) const {
    if (key64_) return static_cast<std::int64_t>(uint(p, 8, big_));
    return static_cast<std::int32_t>(std::uint32_t(uint(p, 4, big_)));
  }
  double real(size_t p, int bytes) const {
    if (bytes == 4) {
      const std::uint32_t u = std::uint32_t(uint(p, 4, big_));
      float f;
      std::memcpy(&f, &u, 4);
      return double(f);
    }
    const std::uint64_t u = uint(p, 8, big_);
    double x;
    std::memcpy(&x, &u, 8);
    return x;
  }

  /// Next record: returns [begin, length) of its payload and advances past it.
  std::pair<size_t, size_t> record(const std::string& what) {
    if (n_ - pos_ < 4) fail(src_, at() + ": file truncated before " + what);
    const std::uint32_t len = u32(pos_, big_);
    const size_t begin = pos_ + 4;
    if (size_t(len) > n_ - begin || n_ - begin - size_t(len) < 4)
      fail(src_, at() + ": file truncated inside " + what + " (record of " + std::to_string(len) +
                     " bytes, " + std::to_string(n_ - begin) + " bytes left)");
    const std::uint32_t tail = u32(begin + len, big_);
    if (tail != len)
      fail(src_, at() + ": record length markers of " + what + " disagree (" + std::to_string(len) + " before, " +
                     std::to_string(tail) + " after)");
    pos_ = begin + len + 4;
    return {begin, size_t(len)};
  }

  Op4Matrix read_matrix() {
    const std::string hat = at();
    const size_t kb = key64_ ? 8 : 4;
    const std::pair<size_t, size_t> hr = record("a matrix header record");
    const size_t name_bytes = key64_ ? 16 : 8;
    if (hr.second != 4 * kb + name_bytes)
      fail(src_, hat + ": matrix header record must be " + std::to_string(4 * kb + name_bytes) +
                     " bytes; found " + std::to_string(hr.second));
    Header h;
    h.ncol = key(hr.first);
    h.nrow = key(hr.first + kb);
    h.form = key(hr.first + 2 * kb);
    h.type = key(hr.first + 3 * kb);
    h.name = trim(std::string(reinterpret_cast<const char*>(d_ + hr.first + 4 * kb), name_bytes));
    check_header(src_, h, opt_, hat, budget_);
    Op4Matrix M;
    M.name = h.name;
    M.form = int(h.form);
    M.type = int(h.type);
    M.values = Eigen::MatrixXcd::Zero(Eigen::Index(h.nrow), Eigen::Index(h.ncol));

    const bool single = (h.type == 1 || h.type == 3);
    const int real_bytes = key64_ ? 8 : (single ? 4 : 8);
    const std::int64_t wpr = std::int64_t(real_bytes) / std::int64_t(kb);  // words per real
    const std::string mname = "matrix '" + h.name + "'";
    std::vector<double> reals;
    std::int64_t last_col = 0;
    for (;;) {
      const std::string cat = at();
      const std::pair<size_t, size_t> cr = record("a column record of " + mname);
      if (cr.second < 3 * kb) fail(src_, cat + ": column record of " + mname + " shorter than its 3 keys");
      const std::int64_t icol = key(cr.first), irow = key(cr.first + kb), nw = key(cr.first + 2 * kb);
      const size_t payload = cr.second - 3 * kb;
      if (icol > h.ncol) break;  // the dummy column NCOL + 1 ends the matrix
      if (icol < 1) fail(src_, cat + ": " + mname + ": column index ICOL must be >= 1; found " + std::to_string(icol));
      if (icol <= last_col)
        fail(src_, cat + ": " + mname + ": column record ICOL = " + std::to_string(icol) +
                       (icol == last_col ? " repeats the previous one" : " comes after column " + std::to_string(last_col)) +
                       "; columns must be in increasing order (a repeated column would overwrite the first)");
      last_col = icol;
      // (found by fuzzing: compare by division, a huge NW times the word size wraps around)
      if (nw < 0 || payload % kb != 0 || std::uint64_t(nw) != payload / kb)
        fail(src_, cat + ": " + mname + " column " + std::to_string(icol) + ": NW = " + std::to_string(nw) +
                       " words disagrees with the record's " + std::to_string(payload) + " data bytes");
      size_t p = cr.first + 3 * kb;
      const size_t end = cr.first + cr.second;
      if (irow > 0) {  // dense
        if (nw % wpr != 0) fail(src_, cat + ": " + mname + ": NW is not a whole number of reals");
        reals.resize(size_t(nw / wpr));
        for (double& x : reals) { x = real(p, real_bytes); p += size_t(real_bytes); }
        store(src_, h, M, icol, irow, reals, opt_, cat);
      } else if (irow == 0) {  // sparse strings
        std::int64_t last_row = 0;
        while (p < end) {
          std::int64_t row0 = 0, lw = 0;
          if (h.bigmat) {
            if (end - p < 2 * kb) fail(src_, cat + ": " + mname + ": truncated BIGMAT string header");
            lw = key(p) - 1;
            row0 = key(p + kb);
            p += 2 * kb;
          } else {
            if (end - p < kb) fail(src_, cat + ": " + mname + ": truncated string header");
            const std::int64_t is = key(p);
            p += kb;
            if (is < 65536) fail(src_, cat + ": " + mname + ": string header IS = " + std::to_string(is) + " too small");
            lw = is / 65536 - 1;
            row0 = is - 65536 * (lw + 1);
          }
          if (lw < 0 || lw % wpr != 0 || std::uint64_t(lw) > (end - p) / kb)
            fail(src_, cat + ": " + mname + " column " + std::to_string(icol) + ": string of " + std::to_string(lw) +
                           " words does not fit its record");
          reals.resize(size_t(lw / wpr));
          for (double& x : reals) { x = real(p, real_bytes); p += size_t(real_bytes); }
          check_string_order(src_, h, icol, row0, last_row, cat);
          store(src_, h, M, icol, row0, reals, opt_, cat);
          last_row = row0 + std::int64_t(reals.size()) / (h.type >= 3 ? 2 : 1) - 1;
        }
      } else {
        fail(src_, cat + ": " + mname + ": IROW must be >= 0; found " + std::to_string(irow));
      }
    }
    return M;
  }
};

// ----------------------------------------------------------------- ASCII ----
class AsciiReader {
 public:
  // Lines are streamed from the data (a cursor and a line number), never
  // indexed: memory is the data itself, time is linear in its size.
  AsciiReader(const std::string& data, const std::string& src, const Op4ReadOptions& opt)
      : data_(data), src_(src), opt_(opt) {
    budget_.file_bytes = std::int64_t(data.size());
    // trailing blank lines and spaces are not part of the content (found once, from the end)
    end_ = data.size();
    while (end_ > 0 && (data[end_ - 1] == '\n' || data[end_ - 1] == '\r' || data[end_ - 1] == ' ' ||
                        data[end_ - 1] == '\t'))
      --end_;
    find_line_end();
  }

  void read(Op4File& out) {
    out.binary = false;
    while (!eof()) {
      if (trim_view(line()).empty()) { advance(); continue; }
      out.matrices.push_back(read_matrix());
    }
  }

 private:
  const std::string& data_;
  size_t pos_ = 0, eol_ = 0, end_ = 0;  // current line is [pos_, eol_)
  size_t line_no_ = 0;                  // 0-based number of the current line
  std::string src_;
  Op4ReadOptions opt_;
  Budget budget_;
  int perline_ = 5, width_ = 16;

  bool eof() const { return pos_ >= end_; }
  void find_line_end() {
    if (pos_ >= end_) { eol_ = pos_; return; }
    const size_t nl = data_.find('\n', pos_);
    eol_ = nl == std::string::npos || nl > end_ ? end_ : nl;
  }
  std::string_view line() const {
    if (eof()) return {};
    size_t e = eol_;
    if (e > pos_ && data_[e - 1] == '\r') --e;
    return std::string_view(data_.data() + pos_, e - pos_);
  }
  void advance() {
    if (eof()) return;
    pos_ = eol_ + 1;
    ++line_no_;
    find_line_end();
  }
  static std::string_view trim_view(std::string_view s) {
    size_t a = 0, b = s.size();
    while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\0' || s[a] == '\r')) ++a;
    while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\0' || s[b - 1] == '\r')) --b;
    return s.substr(a, b - a);
  }
  static std::string_view sub(std::string_view l, size_t c0, size_t w) {
    return l.size() > c0 ? l.substr(c0, w) : std::string_view();
  }

  std::string at(size_t line) const { return "line " + std::to_string(line + 1); }
  std::string here() const { return at(line_no_); }

  static bool parse_int(std::string_view s, std::int64_t& v) {
    const std::string_view t = trim_view(s);
    if (t.empty() || t.size() > 18) return false;
    size_t i = 0;
    bool neg = false;
    if (t[0] == '-' || t[0] == '+') { neg = t[0] == '-'; i = 1; }
    if (i == t.size()) return false;
    std::int64_t r = 0;
    for (; i < t.size(); ++i) {
      if (t[i] < '0' || t[i] > '9') return false;
      r = r * 10 + (t[i] - '0');
    }
    v = neg ? -r : r;
    return true;
  }
  /// The integer in columns [col0, col0 + w) of the current line.
  std::int64_t field_int(size_t col0, size_t w, const char* what) {
    const std::string_view l = line();
    std::int64_t v = 0;
    if (l.size() <= col0 || !parse_int(l.substr(col0, w), v))
      fail(src_, here() + ": expected the integer " + std::string(what) + " in columns " + std::to_string(col0 + 1) +
                     "-" + std::to_string(col0 + w) + "; found '" + std::string(sub(l, col0, w)) + "'");
    return v;
  }
  /// Free-format integers on the current line.
  std::vector<std::int64_t> ints(size_t expected, const std::string& what) {
    const std::string_view l = line();
    std::vector<std::int64_t> r;
    size_t i = 0;
    while (i < l.size()) {
      while (i < l.size() && (l[i] == ' ' || l[i] == '\t')) ++i;
      if (i == l.size()) break;
      size_t j = i;
      while (j < l.size() && l[j] != ' ' && l[j] != '\t') ++j;
      if (r.size() == expected)
        fail(src_, here() + ": " + what + ": expected " + std::to_string(expected) + " integers; found more");
      std::int64_t v = 0;
      if (!parse_int(l.substr(i, j - i), v))
        fail(src_, here() + ": " + what + ": expected integers; found '" +
                       std::string(l.substr(i, std::min<size_t>(j - i, 40))) + "'");
      r.push_back(v);
      i = j;
    }
    if (r.size() != expected)
      fail(src_, here() + ": " + what + ": expected " + std::to_string(expected) + " integers; found " +
                     std::to_string(r.size()));
    return r;
  }

  static bool parse_real(std::string_view fv, double& x) {
    std::string f(trim_view(fv));
    if (f.empty() || f.size() > 40) return false;
    for (char& c : f)
      if (c == 'D' || c == 'd') c = 'E';
    if (f.find_first_of("Ee") == std::string::npos) {  // Fortran drops the E of 3-digit exponents
      const size_t s = f.find_first_of("+-", 1);
      if (s != std::string::npos) f.insert(s, 1, 'E');
    }
    for (char c : f)
      if (!((c >= '0' && c <= '9') || c == '.' || c == 'E' || c == 'e' || c == '+' || c == '-')) return false;
    char* endp = nullptr;
    x = std::strtod(f.c_str(), &endp);
    return endp == f.c_str() + f.size();
  }

  void parse_format(std::string_view fmt) {
    perline_ = 5;
    width_ = 16;
    std::string f;
    for (char c : fmt)
      if (c != ' ') f.push_back(char(std::toupper(static_cast<unsigned char>(c))));
    if (f.empty()) return;
    const size_t p = f.find_last_of(',');
    std::string g = p == std::string::npos ? f : f.substr(p + 1);
    if (g.size() > 2 && g.compare(0, 2, "1P") == 0) g = g.substr(2);
    const size_t e = g.find_first_of("ED");
    bool ok = e != std::string::npos && e > 0;
    std::int64_t r = 0, w = 0;
    if (ok) {
      const size_t dot = g.find('.', e);
      ok = parse_int(g.substr(0, e), r) &&
           parse_int(g.substr(e + 1, dot == std::string::npos ? std::string::npos : dot - e - 1), w);
    }
    if (!ok || r < 1 || r > 100 || w < 2 || w > 40)
      fail(src_, here() + ": unrecognized number format '" + std::string(fmt.substr(0, 60)) +
                     "' (expected e.g. 1P,5E16.9)");
    perline_ = int(r);
    width_ = int(w);
  }

  /// Reads `count` reals laid out `perline_` per line of fields `width_` wide.
  /// `what` names the matrix and column (without a line: each message gives its own).
  void values(std::int64_t count, std::vector<double>& out, const std::string& what) {
    out.clear();
    if (count < 0) fail(src_, here() + ": " + what + ": negative value count");
    // each value takes at least one byte of the file: a count the rest of the file
    // cannot hold is refused before memory is reserved for it
    if (std::uint64_t(count) > std::uint64_t(end_ - std::min(pos_, end_)))
      fail(src_, here() + ": file truncated inside " + what + " (" + std::to_string(count) +
                     " values expected, " + std::to_string(end_ - std::min(pos_, end_)) + " bytes left)");
    const std::int64_t nlines = (count + perline_ - 1) / perline_;
    out.reserve(size_t(count));
    for (std::int64_t l = 0; l < nlines; ++l) {
      if (eof())
        fail(src_, here() + ": file truncated inside " + what + " (" + std::to_string(count) +
                       " values expected, " + std::to_string(out.size()) + " found)");
      const std::string_view ln = line();
      const std::int64_t n_here = std::min<std::int64_t>(perline_, count - l * perline_);
      for (std::int64_t j = 0; j < n_here; ++j) {
        const size_t c0 = size_t(j * width_);
        // a number wider than its field runs into the next one: the field after it
        // starts with a digit or a point right after a non-blank column
        if (j > 0 && c0 < ln.size() && ln[c0 - 1] != ' ' && ln[c0] != ' ' && ln[c0] != '-' && ln[c0] != '+')
          fail(src_, here() + ": " + what + ": the number in columns " + std::to_string(c0 - size_t(width_) + 1) +
                         "-" + std::to_string(c0) + " runs into column " + std::to_string(c0 + 1) +
                         " (a number wider than its " + std::to_string(width_) + "-column field is not allowed)");
        double x = 0;
        if (ln.size() <= c0 || !parse_real(ln.substr(c0, size_t(width_)), x))
          fail(src_, here() + ": " + what + ": expected a number in columns " + std::to_string(c0 + 1) + "-" +
                         std::to_string(c0 + size_t(width_)) + "; found '" + std::string(sub(ln, c0, size_t(width_))) +
                         "'");
        out.push_back(x);
      }
      // nothing after the last field of a line: a longer number or an extra value would be dropped
      const size_t used = size_t(n_here) * size_t(width_);
      if (ln.size() > used && ln.substr(used).find_first_not_of(" \t\r") != std::string_view::npos)
        fail(src_, here() + ": " + what + ": unexpected characters after column " + std::to_string(used) + " ('" +
                       std::string(sub(ln, used, 40)) + "'): " + std::to_string(n_here) + " number(s) of " +
                       std::to_string(width_) + " columns expected on this line (a number wider than its field, or "
                       "an extra number)");
      advance();
    }
  }

  Op4Matrix read_matrix() {
    const size_t hl = line_no_;
    const std::string_view hline = line();
    Header h;
    h.ncol = field_int(0, 8, "NCOL");
    h.nrow = field_int(8, 8, "NROW");
    h.form = field_int(16, 8, "NF (form)");
    h.type = field_int(24, 8, "NTYPE");
    h.name = hline.size() > 32 ? trim(std::string(hline.substr(32, 8))) : std::string();
    check_header(src_, h, opt_, at(hl), budget_);
    parse_format(hline.size() > 40 ? hline.substr(40) : std::string_view());
    advance();
    Op4Matrix M;
    M.name = h.name;
    M.form = int(h.form);
    M.type = int(h.type);
    M.values = Eigen::MatrixXcd::Zero(Eigen::Index(h.nrow), Eigen::Index(h.ncol));
    const std::int64_t wpr = (h.type == 1 || h.type == 3) ? 1 : 2;  // sparse word counts
    const std::string mname = "matrix '" + h.name + "'";
    std::vector<double> reals;
    std::int64_t last_col = 0;
    for (;;) {
      if (eof())
        fail(src_, here() + ": file truncated: " + mname + " ends before its terminating column record NCOL+1");
      const size_t cl = line_no_;
      const std::int64_t icol = field_int(0, 8, "ICOL"), irow = field_int(8, 8, "IROW"), nw = field_int(16, 8, "NW");
      advance();
      const std::string what = mname + " column " + std::to_string(icol);
      if (nw < 0 || nw > std::int64_t(1) << 40)
        fail(src_, at(cl) + ": " + what + ": NW must be >= 0; found " + std::to_string(nw));
      if (icol > h.ncol) {  // dummy column: skip its values (tolerate their absence at the end)
        const std::int64_t nlines = (nw + perline_ - 1) / perline_;
        for (std::int64_t l = 0; l < nlines && !eof(); ++l) advance();
        break;
      }
      if (icol < 1) fail(src_, at(cl) + ": " + what + ": ICOL must be >= 1");
      if (icol <= last_col)
        fail(src_, at(cl) + ": " + mname + ": column record ICOL = " + std::to_string(icol) +
                       (icol == last_col ? " repeats the previous one" : " comes after column " + std::to_string(last_col)) +
                       "; columns must be in increasing order (a repeated column would overwrite the first)");
      last_col = icol;
      if (irow > 0) {
        values(nw, reals, what);
        store(src_, h, M, icol, irow, reals, opt_, at(cl));
      } else if (irow == 0) {
        std::int64_t left = nw, last_row = 0;
        while (left > 0) {
          if (eof()) fail(src_, here() + ": " + what + ": file truncated before a string header");
          const size_t sl = line_no_;
          std::int64_t row0 = 0, lw = 0;
          if (h.bigmat) {
            const std::vector<std::int64_t> v = ints(2, mname + " BIGMAT string header (L+1, IROW)");
            lw = v[0] - 1;
            row0 = v[1];
            left -= lw + 2;
          } else {
            const std::int64_t is = ints(1, mname + " string header IS")[0];
            if (is < 65536) fail(src_, at(sl) + ": " + mname + ": string header IS = " + std::to_string(is) + " too small");
            lw = is / 65536 - 1;
            row0 = is - 65536 * (lw + 1);
            left -= lw + 1;
          }
          advance();
          if (lw < 0 || lw % wpr != 0 || left < 0)
            fail(src_, at(sl) + ": " + mname + " column " + std::to_string(icol) + ": string length L = " +
                           std::to_string(lw) + " words inconsistent with NW = " + std::to_string(nw));
          values(lw / wpr, reals, what);
          check_string_order(src_, h, icol, row0, last_row, at(sl));
          store(src_, h, M, icol, row0, reals, opt_, at(sl));
          last_row = row0 + std::int64_t(reals.size()) / (h.type >= 3 ? 2 : 1) - 1;
        }
      } else {
        fail(src_, at(cl) + ": " + what + ": IROW must be >= 0; found " + std::to_string(irow));
      }
    }
    return M;
  }
};

// ---------------------------------------------------------------- writer ----
class Writer {
 public:
  Writer(std::ostream& os, const Op4WriteOptions& o) : os_(os), o_(o) {}

  void matrix(const Op4Matrix& m) {
    const char* where = "ase::io::write_op4";
    ASE_THROW_UNLESS(m.type >= 1 && m.type <= 4,
                     where << ": matrix '" << m.name << "': type must be 1..4; found " << m.type);
    ASE_THROW_UNLESS(m.form >= 1 && m.form <= 9,
                     where << ": matrix '" << m.name << "': form must be 1..9; found " << m.form);
    ASE_THROW_UNLESS(!m.name.empty() && m.name.size() <= 8 && m.name.find(' ') == std::string::npos,
                     where << ": matrix name must be 1 to 8 characters without blanks; found '" << m.name << "'");
    validate::finite(where, "values of " + m.name, m.values);
    // the ASCII format's integers are I8 fields: a size that needs more digits would
    // shift the header (a 0 x 1275068416 matrix read from a binary file, found by fuzz_op4)
    if (!o_.binary)
      ASE_THROW_UNLESS(m.rows() <= 99999999 && m.cols() <= 99999999,
                       where << ": matrix '" << m.name << "' is " << m.rows() << " x " << m.cols()
                             << "; the ASCII format holds at most 99999999 rows and columns (8-digit fields): "
                                "write it in binary");
    if (!m.is_double())
      ASE_THROW_UNLESS(m.values.size() == 0 || (m.values.real().cwiseAbs().maxCoeff() <= double(std::numeric_limits<float>::max()) &&
                                                m.values.imag().cwiseAbs().maxCoeff() <= double(std::numeric_limits<float>::max())),
                       where << ": matrix '" << m.name << "' of single-precision type " << m.type
                             << " has values beyond the float range");
    const Op4Storage st = o_.storage == Op4Storage::sparse && m.rows() >= 65536 ? Op4Storage::bigmat : o_.storage;
    ASE_THROW_UNLESS(o_.digits >= 1 && o_.digits <= 17, where << ": option 'digits' must be 1..17; found " << o_.digits);
    cplx_ = m.is_complex();
    single_ = !m.is_double();
    kb_ = o_.key64 ? 8 : 4;
    real_bytes_ = o_.key64 ? 8 : (single_ ? 4 : 8);
    wpr_ = o_.binary ? real_bytes_ / kb_ : (single_ ? 1 : 2);
    const std::int64_t nrow = st == Op4Storage::bigmat ? -std::int64_t(m.rows()) : std::int64_t(m.rows());
    header(m, nrow);
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      std::vector<std::pair<Eigen::Index, Eigen::Index>> runs;  // [first, last] non-zero rows
      for (Eigen::Index i = 0; i < m.rows(); ++i) {
        if (m.values(i, j) == std::complex<double>(0.0, 0.0)) continue;
        if (!runs.empty() && runs.back().second == i - 1 && (st == Op4Storage::dense || i - runs.back().first < 8000))
          runs.back().second = i;
        else if (st == Op4Storage::dense && !runs.empty())
          runs.back().second = i;
        else
          runs.emplace_back(i, i);
      }
      if (runs.empty()) continue;
      if (st == Op4Storage::dense) {
        const Eigen::Index a = runs.front().first, b = runs.back().second;
        std::vector<double> r = reals(m, j, a, b);
        column(j + 1, a + 1, std::int64_t(r.size()) * (o_.binary ? wpr_ : 1), {}, {r});
      } else {
        std::vector<std::vector<std::int64_t>> heads;
        std::vector<std::vector<double>> strings;
        std::int64_t nw = 0;
        for (const auto& run : runs) {
          strings.push_back(reals(m, j, run.first, run.second));
          const std::int64_t lw = std::int64_t(strings.back().size()) * wpr_;
          if (st == Op4Storage::bigmat) {
            heads.push_back({lw + 1, std::int64_t(run.first) + 1});
            nw += lw + 2;
          } else {
            heads.push_back({std::int64_t(run.first) + 1 + 65536 * (lw + 1)});
            nw += lw + 1;
          }
        }
        column(j + 1, 0, nw, heads, strings);
      }
    }
    // dummy last column NCOL + 1 with one real
    column(std::int64_t(m.cols()) + 1, 1, o_.binary ? wpr_ : 1, {}, {std::vector<double>{1.0}});
  }

 private:
  std::ostream& os_;
  Op4WriteOptions o_;
  bool cplx_ = false, single_ = false;
  int kb_ = 4, real_bytes_ = 8;
  std::int64_t wpr_ = 2;
  int perline_ = 3, width_ = 23;

  std::vector<double> reals(const Op4Matrix& m, Eigen::Index j, Eigen::Index a, Eigen::Index b) const {
    std::vector<double> r;
    for (Eigen::Index i = a; i <= b; ++i) {
      r.push_back(m.values(i, j).real());
      if (cplx_) r.push_back(m.values(i, j).imag());
    }
    return r;
  }

  void put_uint(std::string& buf, std::uint64_t v, int bytes) const {
    for (int i = 0; i < bytes; ++i) {
      const int shift = 8 * (o_.big_endian ? bytes - 1 - i : i);
      buf.push_back(char((v >> shift) & 0xff));
    }
  }
  void put_key(std::string& buf, std::int64_t v) const { put_uint(buf, std::uint64_t(v), kb_); }
  void put_real(std::string& buf, double x) const {
    if (real_bytes_ == 4) {
      const float f = float(x);
      std::uint32_t u;
      std::memcpy(&u, &f, 4);
      put_uint(buf, u, 4);
    } else {
      std::uint64_t u;
      std::memcpy(&u, &x, 8);
      put_uint(buf, u, 8);
    }
  }
  void record(const std::string& payload) {
    std::string buf;
    put_uint(buf, payload.size(), 4);
    buf += payload;
    put_uint(buf, payload.size(), 4);
    os_.write(buf.data(), std::streamsize(buf.size()));
  }

  /// Fixed-width Fortran 1P,Ew.d field; 3-digit exponents drop the E as Fortran does.
  std::string number(double x) const {
    const int d = o_.digits;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*E", d, x);
    std::string s(buf);
    const size_t e = s.find('E');
    std::string mant = s.substr(0, e), ex = s.substr(e + 1);
    const int expo = std::atoi(ex.c_str());
    char eb[16];
    if (std::abs(expo) >= 100)
      std::snprintf(eb, sizeof eb, "%+04d", expo);
    else
      std::snprintf(eb, sizeof eb, "E%+03d", expo);
    std::string f = mant + eb;
    if (int(f.size()) < width_) f.insert(0, size_t(width_) - f.size(), ' ');
    return f;
  }
  void ascii_values(const std::vector<double>& v) {
    for (size_t i = 0; i < v.size(); ++i) {
      os_ << number(v[i]);
      if ((i + 1) % size_t(perline_) == 0 || i + 1 == v.size()) os_ << '\n';
    }
  }
  static std::string i8(std::int64_t v) {
    char b[32];
    std::snprintf(b, sizeof b, "%8lld", static_cast<long long>(v));
    return b;
  }

  void header(const Op4Matrix& m, std::int64_t nrow) {
    if (o_.binary) {
      std::string p;
      put_key(p, m.cols());
      put_key(p, nrow);
      put_key(p, m.form);
      put_key(p, m.type);
      std::string name = m.name;
      name.resize(size_t(o_.key64 ? 16 : 8), ' ');
      p += name;
      record(p);
    } else {
      width_ = o_.digits + 7;
      perline_ = std::max(1, 80 / width_);
      std::string name = m.name;
      name.resize(8, ' ');
      os_ << i8(m.cols()) << i8(nrow) << i8(m.form) << i8(m.type) << name << "1P," << perline_ << 'E' << width_
          << '.' << o_.digits << '\n';
    }
  }

  void column(std::int64_t icol, std::int64_t irow, std::int64_t nw, const std::vector<std::vector<std::int64_t>>& heads,
              const std::vector<std::vector<double>>& strings) {
    if (o_.binary) {
      std::string p;
      put_key(p, icol);
      put_key(p, irow);
      put_key(p, nw);
      for (size_t s = 0; s < strings.size(); ++s) {
        if (!heads.empty())
          for (std::int64_t h : heads[s]) put_key(p, h);
        for (double x : strings[s]) put_real(p, x);
      }
      record(p);
    } else {
      os_ << i8(icol) << i8(irow) << i8(nw) << '\n';
      for (size_t s = 0; s < strings.size(); ++s) {
        if (!heads.empty()) {
          if (heads[s].size() == 1) {
            char b[32];
            std::snprintf(b, sizeof b, "%12lld", static_cast<long long>(heads[s][0]));
            os_ << b << '\n';
          } else {
            os_ << i8(heads[s][0]) << i8(heads[s][1]) << '\n';
          }
        }
        ascii_values(strings[s]);
      }
    }
  }
};

}  // namespace detail::op4

/// \brief Parses OUTPUT4 content held in memory (binary or ASCII, detected).
/// \param bytes  the file's bytes
/// \param source a label for messages (usually the file name)
inline Op4File parse_op4(const std::string& bytes, const std::string& source = "<memory>",
                         const Op4ReadOptions& options = {}) {
  Op4File f;
  f.source = source;
  ASE_THROW_UNLESS(!bytes.empty(), "ase::io::read_op4: " << source << ": file is empty");
  const auto u = [&](bool big) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v = (v << 8) | static_cast<unsigned char>(bytes[size_t(big ? i : 3 - i)]);
    return v;
  };
  const bool binary = bytes.size() >= 4 && (u(false) == 24 || u(false) == 48 || u(true) == 24 || u(true) == 48);
  if (binary) {
    detail::op4::BinaryReader(bytes, source, options).read(f);
  } else {
    for (unsigned char c : bytes)
      ASE_THROW_UNLESS(c == '\n' || c == '\r' || c == '\t' || (c >= 32 && c < 127),
                       "ase::io::read_op4: " << source << ": neither a binary OUTPUT4 file (first record "
                                                          "marker 24 or 48) nor ASCII text (found byte "
                                             << int(c) << ")");
    detail::op4::AsciiReader(bytes, source, options).read(f);
  }
  // found by fuzzing: a blank file is no OUTPUT4 file (and could not be written back)
  ASE_THROW_UNLESS(!f.matrices.empty(), "ase::io::read_op4: " << source << ": the file holds no matrix");
  return f;
}

/// \brief Reads an OUTPUT4 file (binary or ASCII, detected from its first bytes).
/// Only regular files are read (read_regular_file()), up to Op4ReadOptions::max_file_bytes.
inline Op4File read_op4(const std::string& path, const Op4ReadOptions& options = {}) {
  const std::string bytes =
      read_regular_file("ase::io::read_op4", path, options.max_file_bytes, "Op4ReadOptions::max_file_bytes");
  return parse_op4(bytes, path, options);
}

/// \brief Writes matrices in OUTPUT4 form (ASCII or binary as `options` say).
inline void write_op4(std::ostream& os, const std::vector<Op4Matrix>& matrices, const Op4WriteOptions& options = {}) {
  detail::op4::Writer w(os, options);
  for (const Op4Matrix& m : matrices) w.matrix(m);
}

/// \brief write_op4 into a string (binary content is returned byte for byte).
inline std::string write_op4_string(const std::vector<Op4Matrix>& matrices, const Op4WriteOptions& options = {}) {
  std::ostringstream os(std::ios::binary);
  write_op4(os, matrices, options);
  return os.str();
}

/// \brief write_op4 to a file.
inline void write_op4(const std::string& path, const std::vector<Op4Matrix>& matrices,
                      const Op4WriteOptions& options = {}) {
  check_path("ase::io::write_op4", path);
  const std::string bytes = write_op4_string(matrices, options);  // invalid matrices throw before the file is touched
  errno = 0;
  std::ofstream out(path, std::ios::binary);
  if (!out) throw write_error("ase::io::write_op4: cannot open '" + path + "' for writing: " + std::strerror(errno));
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.close();
  if (out.fail()) throw write_error("ase::io::write_op4: writing '" + path + "' failed: " + std::strerror(errno));
}

/// \brief How the tabulated Q blocks sit in one OUTPUT4 matrix.
enum class AeroLayout {
  automatic,     ///< side by side if NCOL = nk * NROW-partition columns, else stacked
  side_by_side,  ///< NCOL = nk * ncols_block: [Q(k1) Q(k2) ...] (QHHL as the BAH file holds it)
  stacked        ///< NROW = nk * nrows_block: [Q(k1); Q(k2); ...]
};

/// \brief The row/column partition of each Q block, Eq. (3.1): rows nh + nL,
/// columns nh + nc + nG. nh = -1 takes the block's row count minus nl.
struct AeroPartition {
  Eigen::Index nh = -1;  ///< structural modes (-1: all rows not claimed by nl)
  Eigen::Index nc = 0;   ///< control columns
  Eigen::Index ng = 0;   ///< gust columns
  Eigen::Index nl = 0;   ///< load rows
  AeroLayout layout = AeroLayout::automatic;
  /// NASTRAN's QHH enters its flutter equation as [M p² + B p + K - q Q] u = 0,
  /// i.e. the aerodynamic force is +q Q u, opposite to ase's P = -q Q ξ of
  /// Eq. (2.38): the blocks are negated on the way in. False: the file already
  /// holds Q in ase's sign (e.g. written by ase).
  bool nastran_sign = true;
};

/// \brief Splits one OUTPUT4 matrix holding nk tabulated blocks Q(i k_l) into
/// an ase::AeroTable with k and the semichord b (k = ω b / V).
///
/// NASTRAN's QHHL holds nk blocks of NROW rows side by side. A stacked layout
/// (blocks one under the other) is also accepted. The partition gives nh, nc,
/// nG, nL of each block (Eq. 3.1); with the defaults each block is square Qhh.
/// By default the blocks are negated from NASTRAN's sign to ase's (see
/// AeroPartition::nastran_sign).
inline AeroTable split_aero_table(const Op4Matrix& q, const Eigen::VectorXd& k, double semichord,
                                  const AeroPartition& part = {}) {
  const char* where = "ase::io::split_aero_table";
  const Eigen::Index nk = k.size();
  ASE_THROW_UNLESS(nk >= 1, where << ": argument 'k' must hold at least one reduced frequency; found none");
  ASE_THROW_UNLESS(part.nc >= 0 && part.ng >= 0 && part.nl >= 0,
                   where << ": partition sizes nc, ng, nl must be >= 0; found " << part.nc << ", " << part.ng << ", "
                         << part.nl);
  AeroLayout layout = part.layout;
  Eigen::Index br = 0, bc = 0;
  const bool sbs_ok = q.cols() % nk == 0, stk_ok = q.rows() % nk == 0;
  if (layout == AeroLayout::automatic) {
    // Prefer the layout whose blocks have nh + nc + ng columns for nh = rows - nl.
    if (sbs_ok && q.cols() / nk - part.nc - part.ng == q.rows() - part.nl)
      layout = AeroLayout::side_by_side;
    else if (stk_ok && q.rows() / nk - part.nl == q.cols() - part.nc - part.ng)
      layout = AeroLayout::stacked;
    else if (part.nh >= 0 && sbs_ok && q.cols() / nk == part.nh + part.nc + part.ng)
      layout = AeroLayout::side_by_side;
    else if (part.nh >= 0 && stk_ok && q.rows() / nk == part.nh + part.nl)
      layout = AeroLayout::stacked;
    else
      ASE_THROW_UNLESS(false, where << ": matrix '" << q.name << "' (" << q.rows() << " x " << q.cols()
                                    << ") cannot be split into " << nk
                                    << " blocks with nc=" << part.nc << " ng=" << part.ng << " nl=" << part.nl
                                    << "; give the layout and nh explicitly");
  }
  if (layout == AeroLayout::side_by_side) {
    ASE_THROW_UNLESS(sbs_ok, where << ": matrix '" << q.name << "' has " << q.cols()
                                   << " columns, not a multiple of the " << nk << " reduced frequencies");
    br = q.rows();
    bc = q.cols() / nk;
  } else {
    ASE_THROW_UNLESS(stk_ok, where << ": matrix '" << q.name << "' has " << q.rows()
                                   << " rows, not a multiple of the " << nk << " reduced frequencies");
    br = q.rows() / nk;
    bc = q.cols();
  }
  AeroTable t;
  t.nc = part.nc;
  t.ng = part.ng;
  t.nl = part.nl;
  t.nh = part.nh >= 0 ? part.nh : br - part.nl;
  ASE_THROW_UNLESS(t.nh >= 0 && t.nh + t.nl == br && t.nh + t.nc + t.ng == bc,
                   where << ": blocks of '" << q.name << "' are " << br << " x " << bc
                         << "; partition nh=" << t.nh << " nc=" << t.nc << " ng=" << t.ng << " nl=" << t.nl
                         << " needs " << (t.nh + t.nl) << " x " << (t.nh + t.nc + t.ng));
  t.k = k;
  t.semichord = semichord;
  const double sign = part.nastran_sign ? -1.0 : 1.0;
  for (Eigen::Index i = 0; i < nk; ++i)
    t.Q.push_back(sign * (layout == AeroLayout::side_by_side ? Eigen::MatrixXcd(q.values.middleCols(i * bc, bc))
                                                             : Eigen::MatrixXcd(q.values.middleRows(i * br, br))));
  t.validate(where);
  return t;
}

/// \brief Builds an ase::AeroTable from one OUTPUT4 matrix per reduced
/// frequency (e.g. the repeated QHH of a file, Op4File::find("QHH")).
inline AeroTable aero_table_from_list(const std::vector<const Op4Matrix*>& blocks, const Eigen::VectorXd& k,
                                      double semichord, const AeroPartition& part = {}) {
  const char* where = "ase::io::aero_table_from_list";
  ASE_THROW_UNLESS(Eigen::Index(blocks.size()) == k.size(),
                   where << ": argument 'blocks' must hold one matrix per reduced frequency (" << k.size()
                         << "); found " << blocks.size());
  ASE_THROW_UNLESS(!blocks.empty() && blocks[0] != nullptr, where << ": argument 'blocks' is empty");
  AeroTable t;
  t.nc = part.nc;
  t.ng = part.ng;
  t.nl = part.nl;
  t.nh = part.nh >= 0 ? part.nh : blocks[0]->rows() - part.nl;
  t.k = k;
  t.semichord = semichord;
  for (const Op4Matrix* b : blocks) {
    ASE_THROW_UNLESS(b != nullptr, where << ": argument 'blocks' holds a null pointer");
    t.Q.push_back((part.nastran_sign ? -1.0 : 1.0) * b->values);
  }
  t.validate(where);
  return t;
}

}  // namespace ase::io
