#pragma once
/// \file op4_reader-inl.hpp
/// \brief Definitions of <ase/io/op4_reader.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/io/op4_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ase/core/error.hpp"
#include "ase/core/validate.hpp"
#include "ase/io/file.hpp"

namespace ase::io {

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


}  // namespace detail::op4


ASE_INLINE Op4File parse_op4(const std::string& bytes, const std::string& source,
                             const Op4ReadOptions& options) {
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

ASE_INLINE Op4File read_op4(const std::string& path, const Op4ReadOptions& options) {
  const std::string bytes =
      read_regular_file("ase::io::read_op4", path, options.max_file_bytes, "Op4ReadOptions::max_file_bytes");
  return parse_op4(bytes, path, options);
}

}  // namespace ase::io
