#pragma once
/// \file model-inl.hpp
/// \brief Definitions of <ase/io/model.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/io/model.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "ase/analysis/problem.hpp"
#include "ase/core/actuator.hpp"
#include "ase/core/aero_table.hpp"
#include "ase/core/decompositions.hpp"
#include "ase/core/types.hpp"
#include "ase/core/error.hpp"
#include "ase/core/sensor.hpp"
#include "ase/flutter/validation.hpp"
#include "ase/gust/request.hpp"
#include "ase/gust/spectrum.hpp"
#include "ase/io/file.hpp"
#include "ase/io/nastran_aero.hpp"
#include "ase/io/op4_reader.hpp"
#include "ase/margins/request.hpp"
#include "ase/modal/design_variable.hpp"
#include "ase/models/typical_section.hpp"
#include "ase/rfa/fitter.hpp"
#include "ase/rfa/weighting.hpp"
#include "ase/statespace/control.hpp"

namespace ase::io {

namespace detail::model {

using json = nlohmann::json;

[[noreturn]] inline void fail(const std::string& path, const std::string& msg) {
  ASE_THROW_UNLESS(false, path << ": " << msg);
  throw 0;
}

inline std::string type_name(const json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return j.get<bool>() ? "true" : "false";
  if (j.is_number()) return format_number(j.get<double>());
  if (j.is_string()) return "the string \"" + j.get<std::string>().substr(0, 40) + "\"";
  if (j.is_array()) return "an array of " + std::to_string(j.size());
  if (j.is_binary() && j.get_binary().subtype() == 2) return "a matrix";  // CompactDom's dense Q block
  if (j.is_binary()) return "an array of " + std::to_string(j.get_binary().size() / (j.get_binary().subtype() == 1 ? 16 : 8));
  return "an object";
}

/// A JSON object with its path; remembers which keys were read so unknown ones are errors.
class Obj {
 public:
  Obj(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j.is_object()) fail(path_, "expected an object, found " + type_name(j));
  }
  const std::string& path() const { return path_; }
  bool has(const std::string& key) {
    allowed_.insert(key);
    return j_.contains(key);
  }
  const json& at(const std::string& key) {
    allowed_.insert(key);
    if (!j_.contains(key)) fail(path_, "missing required key \"" + key + "\"");
    return j_.at(key);
  }
  std::string sub(const std::string& key) const { return path_ + "." + key; }
  void allow(const std::string& key) { allowed_.insert(key); }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!allowed_.count(it.key())) {
        std::string known;
        for (const std::string& a : allowed_) known += (known.empty() ? "" : ", ") + a;
        fail(path_ + "." + it.key(), "unknown key (known here: " + known + ")");
      }
  }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> allowed_;
};

enum class Sign { any, positive, nonnegative };

inline double number(const json& j, const std::string& path, Sign s = Sign::any) {
  const char* what = s == Sign::positive ? "a positive number" : s == Sign::nonnegative ? "a non-negative number"
                                                                                        : "a finite number";
  if (!j.is_number()) fail(path, std::string("expected ") + what + ", found " + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v) || (s == Sign::positive && !(v > 0)) || (s == Sign::nonnegative && !(v >= 0)))
    fail(path, std::string("expected ") + what + ", found " + type_name(j));
  return v;
}
inline Eigen::Index integer(const json& j, const std::string& path, Eigen::Index lo, Eigen::Index hi) {
  if (!j.is_number_integer() && !j.is_number_unsigned())
    fail(path, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found " +
                   type_name(j));
  const long long v = j.get<long long>();
  if (v < lo || v > hi)
    fail(path, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found " +
                   std::to_string(v));
  return Eigen::Index(v);
}
inline std::string string(const json& j, const std::string& path, const std::vector<std::string>& choices = {}) {
  if (!j.is_string()) fail(path, "expected a string, found " + type_name(j));
  const std::string s = j.get<std::string>();
  if (!choices.empty()) {
    std::string list;
    for (const std::string& c : choices) {
      if (c == s) return s;
      list += (list.empty() ? "" : ", ") + c;
    }
    fail(path, "expected one of " + list + ", found \"" + s + "\"");
  }
  return s;
}
inline bool boolean(const json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, "expected true or false, found " + type_name(j));
  return j.get<bool>();
}
inline Eigen::VectorXd vector(const json& j, const std::string& path, Sign s = Sign::any) {
  if (!j.is_array()) fail(path, "expected an array of numbers, found " + type_name(j));
  Eigen::VectorXd v(Eigen::Index(j.size()));
  for (size_t i = 0; i < j.size(); ++i) v(Eigen::Index(i)) = number(j[i], path + "[" + std::to_string(i) + "]", s);
  return v;
}
inline std::vector<std::string> strings(const json& j, const std::string& path) {
  if (!j.is_array()) fail(path, "expected an array of strings, found " + type_name(j));
  std::vector<std::string> r;
  for (size_t i = 0; i < j.size(); ++i) r.push_back(string(j[i], path + "[" + std::to_string(i) + "]"));
  return r;
}

/// Loads OP4 files once per model.
struct Op4Cache {
  std::string directory;
  Op4ReadOptions options;
  std::map<std::string, Op4File> files;
  std::vector<std::string>* warnings = nullptr;  ///< the model's (a matrix name found more than once)
  const Op4File& get(const std::string& file, const std::string& path) {
    if (file.find('\0') != std::string::npos)
      fail(path, "expected a file name; found one with a NUL character (\\u0000) after \"" +
                     file.substr(0, file.find('\0')) + "\"");
    if (file.empty()) fail(path, "expected a file name; found an empty string");
    const std::string full = file[0] == '/' || directory.empty() ? file : directory + "/" + file;
    auto it = files.find(full);
    if (it != files.end()) return it->second;
    try {
      return files.emplace(full, read_op4(full, options)).first->second;
    } catch (const invalid_input& e) {
      // the whole file is read at its first reference: the line named may belong to another matrix
      fail(path, std::string("reading the OUTPUT4 file \"") + file + "\" (first referenced here; the error names its "
                 "line and matrix): " + e.what());
    }
  }
};

/// One pass over the JSON text (nlohmann's SAX interface) before the document is
/// built: duplicate keys (which the document would silently collapse to the last
/// one) and nesting deeper than the limit are errors naming their JSON path.
class JsonPrecheck {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  JsonPrecheck(std::string source, int max_depth) : source_(std::move(source)), max_depth_(max_depth) {}

  bool null() { return value(); }
  bool boolean(bool) { return value(); }
  bool number_integer(number_integer_t) { return value(); }
  bool number_unsigned(number_unsigned_t) { return value(); }
  bool number_float(number_float_t, const string_t&) { return value(); }
  bool string(string_t&) { return value(); }
  bool binary(binary_t&) { return value(); }
  bool start_object(std::size_t) { return open(true); }
  bool key(string_t& k) {
    Level& l = stack_.back();
    if (!l.keys.insert(k).second) {
      l.key = k;
      fail(path(), "duplicate key \"" + k.substr(0, 60) + "\" (a JSON object must not repeat a key; the reader "
                   "would silently keep only one)");
    }
    l.key = k;
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(std::size_t) { return open(false); }
  bool end_array() { return close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) {
    fail(source_, std::string("invalid JSON: ") + e.what());
  }

 private:
  struct Level {
    bool object = false;
    std::size_t index = 0;  // next array element
    std::string key;        // current object key
    std::set<std::string> keys;
  };
  std::string source_;
  int max_depth_;
  std::vector<Level> stack_;

  std::string path() const {
    std::string p = "model";
    for (const Level& l : stack_)
      p += l.object ? "." + l.key : "[" + std::to_string(l.index == 0 ? 0 : l.index - 1) + "]";
    return p;
  }
  bool value() {
    if (!stack_.empty() && !stack_.back().object) ++stack_.back().index;
    return true;
  }
  bool open(bool object) {
    value();
    if (int(stack_.size()) >= max_depth_)
      fail(path(), "nesting deeper than " + std::to_string(max_depth_) + " arrays/objects (ModelLimits::max_depth)");
    stack_.push_back(Level{object, 0, {}, {}});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }
};

/// Builds the document like nlohmann's parser, but stores the rows of matrices compactly:
/// an array of numbers inside an array (a matrix row, a [re, im] pair) becomes a binary
/// value of packed doubles (subtype 0), and an array of such pairs inside an array (a
/// row of complex entries) one binary of packed (re, im) doubles (subtype 1). A complex
/// entry then costs 16 bytes instead of about 100, so the document of a large inline Q
/// is smaller than its text (docs/model-format.md, "Limits"); any_matrix() reads both forms.
/// A matrix of the inline table (model.aero.Q[i]) whose rows are packed with one length is
/// built as the dense matrix of the table when it closes (`q_blocks`) and its rows are freed;
/// the document holds its index (a binary of subtype 2, q_block_index()).
class CompactDom {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  explicit CompactDom(std::string source) : source_(std::move(source)) {}
  json root;
  std::vector<Eigen::MatrixXcd> q_blocks;  ///< the dense matrices of model.aero.Q, in file order

  bool null() { return put(json(nullptr)); }
  bool boolean(bool b) { return put(json(b)); }
  bool number_integer(number_integer_t v) { return put(json(v)); }
  bool number_unsigned(number_unsigned_t v) { return put(json(v)); }
  bool number_float(number_float_t v, const string_t&) { return put(json(v)); }
  bool string(string_t& v) { return put(json(std::move(v))); }
  bool binary(binary_t& v) { return put(json::binary(std::move(v))); }
  bool start_object(std::size_t) {
    stack_.push_back(Level{json::object(), {}});
    return true;
  }
  bool key(string_t& k) {
    stack_.back().key = std::move(k);
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(std::size_t) {
    stack_.push_back(Level{json::array(), {}});
    return true;
  }
  bool end_array() {
    if (closing_q_block() && dense(stack_.back().value)) return close();
    if (stack_.size() >= 2 && stack_[stack_.size() - 2].value.is_array()) pack(stack_.back().value);
    return close();
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) {
    fail(source_, std::string("invalid JSON: ") + e.what());
  }

 private:
  struct Level {
    json value;
    std::string key;
  };
  std::string source_;
  std::vector<Level> stack_;

  bool put(json&& v) {
    if (stack_.empty()) {
      root = std::move(v);
    } else if (stack_.back().value.is_object()) {
      stack_.back().value[stack_.back().key] = std::move(v);
    } else {
      stack_.back().value.push_back(std::move(v));
    }
    return true;
  }
  bool close() {
    json v = std::move(stack_.back().value);
    stack_.pop_back();
    return put(std::move(v));
  }
  /// The array being closed is model.aero.Q[i].
  bool closing_q_block() const {
    return stack_.size() == 4 && stack_[0].value.is_object() && stack_[0].key == "aero" &&
           stack_[1].value.is_object() && stack_[1].key == "Q" && stack_[2].value.is_array();
  }
  /// Rows packed by pack() (numbers or (re, im) pairs), all of one length, become the next
  /// dense matrix of q_blocks with the values any_matrix() reads from them; anything else
  /// (no rows, unequal rows, unpacked rows) stays for any_matrix() and its messages.
  bool dense(json& a) {
    if (a.empty()) return false;
    std::size_t cols = 0;
    for (std::size_t r = 0; r < a.size(); ++r) {
      const json& row = a[r];
      if (!row.is_binary() || row.get_binary().subtype() > 1) return false;
      const std::size_t n = row.get_binary().size() / (row.get_binary().subtype() == 1 ? 16 : 8);
      if (r == 0) cols = n;
      if (n != cols) return false;
    }
    Eigen::MatrixXcd m(Eigen::Index(a.size()), Eigen::Index(cols));
    for (std::size_t r = 0; r < a.size(); ++r) {
      const json::binary_t& row = a[r].get_binary();
      for (std::size_t c = 0; c < cols; ++c) {
        double re = 0.0, im = 0.0;
        if (row.subtype() == 1) {
          std::memcpy(&re, row.data() + 16 * c, 8);
          std::memcpy(&im, row.data() + 16 * c + 8, 8);
        } else {
          std::memcpy(&re, row.data() + 8 * c, 8);
        }
        m(Eigen::Index(r), Eigen::Index(c)) = {re, im};
      }
    }
    const std::uint64_t index = q_blocks.size();
    q_blocks.push_back(std::move(m));
    std::vector<std::uint8_t> bytes(8);
    std::memcpy(bytes.data(), &index, 8);
    a = json::binary(std::move(bytes), 2);
    return true;
  }
  static bool is_pair(const json& e) {
    return e.is_binary() && e.get_binary().subtype() == 0 && e.get_binary().size() == 16;
  }
  static void pack(json& a) {
    bool numbers = true, pairs = !a.empty();
    for (const json& e : a) {
      numbers = numbers && e.is_number();
      pairs = pairs && is_pair(e);
    }
    if (!numbers && !pairs) return;
    std::vector<std::uint8_t> bytes(a.size() * (numbers ? 8 : 16));
    std::size_t at = 0;
    for (const json& e : a) {
      if (numbers) {
        const double x = e.get<double>();
        std::memcpy(&bytes[at], &x, 8);
        at += 8;
      } else {
        std::memcpy(&bytes[at], e.get_binary().data(), 16);
        at += 16;
      }
    }
    a = json::binary(std::move(bytes), numbers ? 0 : 1);
  }
};

/// The index into CompactDom::q_blocks that the document holds for a dense Q matrix, or -1.
inline std::int64_t q_block_index(const json& j) {
  if (!j.is_binary() || j.get_binary().subtype() != 2) return -1;
  std::uint64_t index = 0;
  std::memcpy(&index, j.get_binary().data(), 8);
  return std::int64_t(index);
}

/// The packed numbers of a CompactDom binary value (subtype 0: numbers, 1: (re, im) pairs).
inline std::size_t packed_count(const json& j) {
  return j.get_binary().size() / (j.get_binary().subtype() == 1 ? 16 : 8);
}
inline double packed_number(const json& j, std::size_t i) {
  double x;
  std::memcpy(&x, j.get_binary().data() + 8 * i, 8);
  return x;
}

/// The OUTPUT4 matrix a reference {"op4": FILE, "name": NAME, "occurrence": n} names
/// (held by the cache: no copy).
inline const Op4Matrix& op4_matrix(const json& j, const std::string& path, Op4Cache& op4, bool allow_complex) {
  {
    Obj o(j, path);
    const std::string file = string(o.at("op4"), o.sub("op4"));
    const std::string name = string(o.at("name"), o.sub("name"));
    const Eigen::Index occ = o.has("occurrence") ? integer(o.at("occurrence"), o.sub("occurrence"), 0, 1 << 20) : 0;
    o.finish();
    const Op4File& f = op4.get(file, path);
    // one rule for every matrix of an OUTPUT4 file: a repeated name is a warning naming the choice
    if (!o.has("occurrence") && f.count(name) > 1 && op4.warnings)
      op4.warnings->push_back(path + ": the file holds " + std::to_string(f.count(name)) + " matrices named '" + name +
                              "'; the first is used (choose with \"occurrence\")");
    const Op4Matrix* m = nullptr;
    try {
      m = &f.get(name, occ);
    } catch (const invalid_input& e) {
      fail(path, e.what());
    }
    if (!allow_complex && m->is_complex()) fail(path, "expected a real matrix; OP4 matrix '" + name + "' is complex");
    return *m;
  }
}

/// A matrix: array of rows, or {"op4": FILE, "name": NAME, "occurrence": n}.
inline Eigen::MatrixXcd any_matrix(const json& j, const std::string& path, Op4Cache& op4, bool allow_complex) {
  if (j.is_object()) return op4_matrix(j, path, op4, allow_complex).values;
  if (j.is_binary()) {  // packed by CompactDom: a matrix inside an array (an entry of Q)
    const std::size_t n = packed_count(j);
    if (j.get_binary().subtype() == 0) {
      if (n == 0) return Eigen::MatrixXcd(0, 0);
      fail(path + "[0]", "expected a row (array of numbers), found " + format_number(packed_number(j, 0)));
    }
    // rows of two real numbers, each packed as a pair
    Eigen::MatrixXcd m(Eigen::Index(n), 2);
    for (std::size_t r = 0; r < n; ++r) {
      m(Eigen::Index(r), 0) = packed_number(j, 2 * r);
      m(Eigen::Index(r), 1) = packed_number(j, 2 * r + 1);
    }
    return m;
  }
  if (!j.is_array()) fail(path, "expected a matrix (array of rows) or {\"op4\": ..., \"name\": ...}, found " + type_name(j));
  const Eigen::Index rows = Eigen::Index(j.size());
  Eigen::Index cols = -1;
  Eigen::MatrixXcd m;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const std::string pr = path + "[" + std::to_string(r) + "]";
    const json& row = j[size_t(r)];
    const bool packed = row.is_binary();  // CompactDom: numbers (subtype 0) or (re, im) pairs (1)
    if (!row.is_array() && !packed) fail(pr, "expected a row (array of numbers), found " + type_name(row));
    const Eigen::Index n = packed ? Eigen::Index(packed_count(row)) : Eigen::Index(row.size());
    if (cols < 0) {
      cols = n;
      m.resize(rows, cols);
    }
    if (n != cols) fail(pr, "expected " + std::to_string(cols) + " entries like row 0, found " + std::to_string(n));
    if (packed) {
      const bool pairs = row.get_binary().subtype() == 1;
      if (pairs && !allow_complex && cols > 0) fail(pr + "[0]", "expected a finite number, found an array of 2");
      for (Eigen::Index c = 0; c < cols; ++c)
        m(r, c) = pairs ? std::complex<double>(packed_number(row, 2 * size_t(c)), packed_number(row, 2 * size_t(c) + 1))
                        : std::complex<double>(packed_number(row, size_t(c)), 0.0);
      continue;
    }
    for (Eigen::Index c = 0; c < cols; ++c) {
      const std::string pc = pr + "[" + std::to_string(c) + "]";
      const json& e = row[size_t(c)];
      if (e.is_binary()) {  // a packed entry of a row that mixes numbers and [re, im]
        if (!allow_complex || packed_count(e) != 2)
          fail(pc, std::string(allow_complex ? "expected a number or [re, im]" : "expected a finite number") +
                       ", found " + type_name(e));
        m(r, c) = {packed_number(e, 0), packed_number(e, 1)};
      } else if (allow_complex && e.is_array()) {
        if (e.size() != 2) fail(pc, "expected a number or [re, im], found " + type_name(e));
        m(r, c) = {number(e[0], pc + "[0]"), number(e[1], pc + "[1]")};
      } else {
        m(r, c) = number(e, pc);
      }
    }
  }
  if (rows == 0) m.resize(0, 0);
  return m;
}

/// Rows of real numbers packed by CompactDom, all of one length, read into `m` without
/// the complex matrix any_matrix() builds; false (and `m` untouched) for anything else.
inline bool packed_real_rows(const json& j, Eigen::MatrixXd& m) {
  if (!j.is_array() || j.empty()) return false;
  const std::size_t cols = j[0].is_binary() ? packed_count(j[0]) : 0;
  for (const json& row : j)
    if (!row.is_binary() || row.get_binary().subtype() != 0 || packed_count(row) != cols) return false;
  m.resize(Eigen::Index(j.size()), Eigen::Index(cols));
  for (std::size_t r = 0; r < j.size(); ++r)
    for (std::size_t c = 0; c < cols; ++c) m(Eigen::Index(r), Eigen::Index(c)) = packed_number(j[r], c);
  return true;
}

inline Eigen::MatrixXd real_matrix(const json& j, const std::string& path, Op4Cache& op4, Eigen::Index rows,
                                   Eigen::Index cols) {
  // an OUTPUT4 matrix is taken from the cache directly: its real part is the only copy;
  // packed rows of numbers are read straight into the real matrix
  Eigen::MatrixXd m;
  if (j.is_object())
    m = op4_matrix(j, path, op4, false).values.real();
  else if (!packed_real_rows(j, m))
    m = any_matrix(j, path, op4, false).real();
  if ((rows >= 0 && m.rows() != rows) || (cols >= 0 && m.cols() != cols))
    fail(path, "expected a " + (rows >= 0 ? std::to_string(rows) : std::string("n")) + " x " +
                   (cols >= 0 ? std::to_string(cols) : std::string("m")) + " matrix, found " +
                   std::to_string(m.rows()) + " x " + std::to_string(m.cols()));
  return m;
}

/// Largest magnitude accepted for any entry of a matrix or Q (products of two stay finite).
inline constexpr double max_magnitude = 1e100;

/// Entries beyond max_magnitude are refused where they are read, naming the entry:
/// later they would overflow and be blamed on another input.
template <class Derived>
void check_magnitude(const std::string& path, const Eigen::MatrixBase<Derived>& m, const std::string& what = "") {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double a = std::abs(m.derived().coeff(i, j));
      if (!(a <= max_magnitude))
        fail(path, what + "entry [" + std::to_string(i) + "][" + std::to_string(j) + "] has magnitude " +
                       format_number(a) + "; expected at most 1e100 (check the units)");
    }
}

/// Refuses a matrix that is not symmetric to 1e-6 of its largest entry, naming the worst pair.
template <class Derived>
void check_symmetric(const Eigen::MatrixBase<Derived>& A, const std::string& path) {
  if (A.size() == 0) return;
  const double scale = A.cwiseAbs().maxCoeff();
  Eigen::Index bi = 0, bj = 0;
  double worst = 0.0;
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = j + 1; i < A.rows(); ++i)
      if (std::abs(A(i, j) - A(j, i)) > worst) {
        worst = std::abs(A(i, j) - A(j, i));
        bi = i;
        bj = j;
      }
  if (worst > 1e-6 * scale)
    fail(path, "expected a symmetric matrix; entry [" + std::to_string(bi) + "][" + std::to_string(bj) + "] = " +
                   format_number(A(bi, bj)) + " but [" + std::to_string(bj) + "][" + std::to_string(bi) + "] = " +
                   format_number(A(bj, bi)) + " (tolerance 1e-6 of the largest entry, " + format_number(scale) + ")");
}

/// A magnitude of the model (a velocity, a length, an RMS) within [lo, hi]: beyond, products
/// of it overflow or vanish later and the message would blame another input.
inline double bounded(double v, const std::string& path, double lo, double hi, const char* what) {
  if (!(v >= lo && v <= hi))
    fail(path, std::string("expected ") + what + " between " + format_number(lo) + " and " + format_number(hi) +
                   ", found " + format_number(v) + " (check the units)");
  return v;
}

/// Mhh symmetric positive definite, Khh symmetric (an indefinite Khh is a warning:
/// negative stiffness is a structure unstable without airflow), sizes and
/// magnitudes sane. Eigenvalues of the symmetric parts give the messages.
inline void check_structure(analysis::Problem& m, const std::string& P) {
  const auto symmetric = [](const MatrixXd& A, const std::string& path) { check_symmetric(A, path); };
  const std::string pm = P + ".Mhh", pk = P + ".Khh";
  check_magnitude(pm, m.structure.Mhh);
  check_magnitude(pk, m.structure.Khh);
  check_magnitude(P + ".Bhh", m.structure.Bhh);
  check_magnitude(P + ".Mhc", m.structure.Mhc);
  const Eigen::Index nh = m.structure.Mhh.rows();
  if (nh == 0) fail(pm, "expected at least one mode; found a 0 x 0 matrix");
  const double ms = m.structure.Mhh.cwiseAbs().maxCoeff();
  if (!(ms >= 1e-100))
    fail(pm, "expected a positive definite mass matrix; found " +
                 (ms == 0 ? std::string("all entries zero") : "largest entry " + format_number(ms) + " (below 1e-100)"));
  symmetric(m.structure.Mhh, pm);
  symmetric(m.structure.Khh, pk);
  const MatrixXd Ms = 0.5 * (m.structure.Mhh + m.structure.Mhh.transpose()), Ks = 0.5 * (m.structure.Khh + m.structure.Khh.transpose());
  const VectorXd em = Eigen::SelfAdjointEigenSolver<MatrixXd>(Ms, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(em(0) > 1e-12 * em(nh - 1)))
    fail(pm, "expected a positive definite mass matrix; found eigenvalues from " + format_number(em(0)) + " to " +
                 format_number(em(nh - 1)) + (em(0) > 0 ? " (numerically singular: ratio below 1e-12)" : ""));
  const double ks = m.structure.Khh.cwiseAbs().maxCoeff();
  if (ks == 0) {
    m.warnings.push_back(pk + ": all entries are zero: every mode is a rigid-body mode (no elastic stiffness)");
  } else {
    const VectorXd ek =
        Eigen::SelfAdjointEigenSolver<MatrixXd>(Ks, Eigen::EigenvaluesOnly).eigenvalues();
    if (ek(0) < -1e-9 * ks)
      m.warnings.push_back(pk + ": negative stiffness (smallest eigenvalue " + format_number(ek(0)) +
                           "): the structure is statically unstable without airflow, so every sweep velocity "
                           "is unstable");
  }
}

}  // namespace detail::model


ASE_INLINE analysis::Problem parse_model(const std::string& text, const std::string& directory, const std::string& source,
                                         const ModelLimits& limits) {
  using namespace detail::model;
  {
    // the JSON reader stops at a NUL byte: what follows it would be ignored unread
    const std::size_t nul = text.find('\0');
    if (nul != std::string::npos)
      fail(source, "invalid JSON: a NUL byte at offset " + std::to_string(nul) + " (JSON text holds none)");
    JsonPrecheck check(source, limits.max_depth);
    json::sax_parse(text, &check);  // throws invalid_input on bad JSON, duplicate keys, deep nesting
  }
  json root;
  std::vector<Eigen::MatrixXcd> q_blocks;  // model.aero.Q[i], built while parsing
  {
    CompactDom dom(source);  // matrix rows packed while they are parsed
    try {
      json::sax_parse(text, &dom);
    } catch (const json::exception& e) {
      fail(source, std::string("invalid JSON: ") + e.what());
    }
    root = std::move(dom.root);
    q_blocks = std::move(dom.q_blocks);
  }
  analysis::Problem m;
  Eigen::VectorXd k_list;  // aero.k
  double semichord = 0.0;  // aero.semichord or the typical section's
  Op4Cache op4{directory, limits.op4, {}, &m.warnings};
  const std::string P = "model";
  Obj o(root, P);
  if (o.has("format")) {
    const std::string f = string(o.at("format"), o.sub("format"));
    if (f != "ase-model-1") fail(o.sub("format"), "expected \"ase-model-1\", found \"" + f + "\"");
  }
  if (o.has("name")) m.name = string(o.at("name"), o.sub("name"));
  if (o.has("description")) (void)string(o.at("description"), o.sub("description"));
  if (o.has("units")) (void)string(o.at("units"), o.sub("units"));
  std::vector<std::string> analyses;
  if (o.has("analyses")) {
    const std::vector<std::string> a = strings(o.at("analyses"), o.sub("analyses"));
    if (a.empty())
      fail(o.sub("analyses"), "expected at least one of fit, flutter, margins, gust (leave \"analyses\" out for all); "
                              "found an empty array");
    analyses = a;
    for (size_t i = 0; i < a.size(); ++i) {
      string(json(a[i]), o.sub("analyses") + "[" + std::to_string(i) + "]", {"fit", "flutter", "margins", "gust"});
      if (!m.analyses.insert(a[i]).second)
        fail(o.sub("analyses") + "[" + std::to_string(i) + "]", "expected each analysis once; found \"" + a[i] + "\" again");
    }
  }

  // ---- structure --------------------------------------------------------------
  Eigen::Index nh = -1, nc = 0;
  {
    Obj s(o.at("structure"), o.sub("structure"));
    if (s.has("typical_section")) {
      Obj t(s.at("typical_section"), s.sub("typical_section"));
      models::TypicalSectionParams ts;
      const auto num = [&](const char* key, double& v, Sign sg) {
        if (t.has(key)) v = number(t.at(key), t.sub(key), sg);
      };
      num("a", ts.a, Sign::any);
      num("x_alpha", ts.x_alpha, Sign::any);
      num("r_alpha2", ts.r_alpha2, Sign::positive);
      num("omega_ratio", ts.omega_ratio, Sign::nonnegative);
      num("mu", ts.mu, Sign::positive);
      num("c", ts.c, Sign::any);
      num("x_beta", ts.x_beta, Sign::any);
      num("r_beta2", ts.r_beta2, Sign::positive);
      num("omega_beta_ratio", ts.omega_beta_ratio, Sign::nonnegative);
      num("gust_reference", ts.gust_reference, Sign::any);
      num("semichord", ts.semichord, Sign::positive);
      bounded(ts.semichord, t.sub("semichord"), 1e-30, 1e30, "a semichord");
      num("omega_alpha", ts.omega_alpha, Sign::positive);
      num("density", ts.density, Sign::positive);
      num("structural_damping_g", ts.structural_damping_g, Sign::nonnegative);
      if (t.has("flap")) {
        const std::string f = string(t.at("flap"), t.sub("flap"), {"none", "control", "structural"});
        ts.flap = f == "control"      ? models::FlapKind::control
                  : f == "structural" ? models::FlapKind::structural
                                      : models::FlapKind::none;
      }
      if (t.has("gust")) ts.gust = boolean(t.at("gust"), t.sub("gust"));
      if (t.has("loads")) ts.loads = boolean(t.at("loads"), t.sub("loads"));
      t.finish();
      m.typical_section = ts;
      nh = ts.flap == models::FlapKind::structural ? 3 : 2;
      nc = ts.flap == models::FlapKind::control ? 1 : 0;
      semichord = ts.semichord;
      m.density = ts.density;
      for (const char* key : {"Mhh", "Khh", "Bhh", "Mhc"})
        if (s.has(key)) fail(s.sub(key), "not allowed together with \"typical_section\"");
    } else {
      m.structure.Mhh = real_matrix(s.at("Mhh"), s.sub("Mhh"), op4, -1, -1);
      nh = m.structure.Mhh.rows();
      if (m.structure.Mhh.cols() != nh) fail(s.sub("Mhh"), "expected a square matrix, found " + std::to_string(m.structure.Mhh.rows()) +
                                                     " x " + std::to_string(m.structure.Mhh.cols()));
      m.structure.Khh = real_matrix(s.at("Khh"), s.sub("Khh"), op4, nh, nh);
      m.structure.Bhh = s.has("Bhh") ? real_matrix(s.at("Bhh"), s.sub("Bhh"), op4, nh, nh) : MatrixXd::Zero(nh, nh);
      if (s.has("Mhc")) {
        m.structure.Mhc = real_matrix(s.at("Mhc"), s.sub("Mhc"), op4, nh, -1);
        nc = m.structure.Mhc.cols();
      } else {
        m.structure.Mhc.resize(nh, 0);
      }
      if (nh > limits.max_modes)
        fail(s.sub("Mhh"), "expected at most " + std::to_string(limits.max_modes) + " modes (ModelLimits::max_modes); found " +
                               std::to_string(nh));
      check_structure(m, s.path());
    }
    s.finish();
  }

  // ---- aerodynamics -----------------------------------------------------------
  {
    Obj a(o.at("aero"), o.sub("aero"));
    k_list = vector(a.at("k"), a.sub("k"), Sign::nonnegative);
    if (k_list.size() == 0) fail(a.sub("k"), "expected at least one reduced frequency, found none");
    for (Eigen::Index i = 1; i < k_list.size(); ++i)
      if (!(k_list(i) > k_list(i - 1)))
        fail(a.sub("k") + "[" + std::to_string(i) + "]",
             "expected reduced frequencies in increasing order, found " + format_number(k_list(i)) + " after " +
                 format_number(k_list(i - 1)));
    if (a.has("semichord"))
      semichord = bounded(number(a.at("semichord"), a.sub("semichord"), Sign::positive), a.sub("semichord"), 1e-30,
                            1e30, "a semichord");
    for (Eigen::Index i = 0; i < k_list.size(); ++i)
      bounded(k_list(i), a.sub("k") + "[" + std::to_string(i) + "]", 0.0, 1e4, "a reduced frequency");
    if (!m.typical_section) {
      if (!(semichord > 0)) fail(a.path(), "missing required key \"semichord\"");
      AeroPartition part;
      part.nh = nh;
      part.nc = a.has("nc") ? integer(a.at("nc"), a.sub("nc"), 0, 1 << 16) : nc;
      part.ng = a.has("ng") ? integer(a.at("ng"), a.sub("ng"), 0, 1 << 16) : 0;
      part.nl = a.has("nl") ? integer(a.at("nl"), a.sub("nl"), 0, 1 << 16) : 0;
      if (part.nc != nc)
        fail(a.sub("nc"), "expected " + std::to_string(nc) + " (the columns of structure.Mhc), found " +
                              std::to_string(part.nc));
      const bool has_q = a.has("Q"), has_op4 = a.has("op4");
      if (!has_q && !has_op4)
        fail(a.path(), "expected the tabulated aerodynamics: \"Q\" (inline matrices, one per k) or \"op4\" "
                       "(from an OUTPUT4 file); found neither");
      if (has_q) {
        const json& q = a.at("Q");
        if (!q.is_array() || Eigen::Index(q.size()) != k_list.size())
          fail(a.sub("Q"), "expected an array of " + std::to_string(k_list.size()) + " matrices (one per k), found " +
                               type_name(q));
        // the dense matrices CompactDom built move into the table: no copy of an inline Q
        std::vector<Eigen::MatrixXcd> blocks(q.size());
        for (size_t i = 0; i < q.size(); ++i) {
          const std::string pq = a.sub("Q") + "[" + std::to_string(i) + "]";
          const std::int64_t dense = q_block_index(q[i]);
          blocks[i] = dense >= 0 ? std::move(q_blocks[size_t(dense)]) : any_matrix(q[i], pq, op4, true);
          if (blocks[i].rows() != nh + part.nl || blocks[i].cols() != nh + part.nc + part.ng)
            fail(pq, "expected a " + std::to_string(nh + part.nl) + " x " + std::to_string(nh + part.nc + part.ng) +
                         " matrix (nh+nl rows, nh+nc+ng columns), found " + std::to_string(blocks[i].rows()) + " x " +
                         std::to_string(blocks[i].cols()));
        }
        AeroPartition inline_part = part;
        inline_part.nastran_sign = false;  // inline Q is in ase's sign, Eq. (2.38)
        m.table = aero_table_from_list(std::move(blocks), k_list, semichord, inline_part);
        if (a.has("op4")) fail(a.sub("op4"), "not allowed together with \"Q\"");
      } else {
        Obj q(a.at("op4"), a.sub("op4"));
        const std::string file = string(q.at("file"), q.sub("file"));
        const std::string name = string(q.at("name"), q.sub("name"));
        const std::string layout =
            q.has("layout") ? string(q.at("layout"), q.sub("layout"), {"auto", "side_by_side", "stacked", "list"})
                            : std::string("auto");
        if (q.has("sign")) part.nastran_sign = string(q.at("sign"), q.sub("sign"), {"nastran", "ase"}) == "nastran";
        const Op4File& f = op4.get(file, q.sub("file"));
        const Eigen::Index count = f.count(name);
        if (count == 0) {
          try {
            (void)f.get(name);  // the message lists the names present
          } catch (const invalid_input& e) {
            fail(q.sub("name"), e.what());
          }
        }
        if (layout == "list") {
          if (q.has("occurrence")) fail(q.sub("occurrence"), "not allowed with layout \"list\" (use \"occurrences\")");
          // which of the matrices named `name` (0-based, file order): all, a list, or a range
          std::vector<Eigen::Index> pick;
          if (q.has("occurrences")) {
            const json& oc = q.at("occurrences");
            const std::string po = q.sub("occurrences");
            if (oc.is_array()) {
              if (oc.empty()) fail(po, "expected at least one occurrence; found an empty array");
              for (size_t i = 0; i < oc.size(); ++i)
                pick.push_back(integer(oc[i], po + "[" + std::to_string(i) + "]", 0, count - 1));
            } else if (oc.is_object()) {
              Obj r(oc, po);
              const Eigen::Index first = integer(r.at("first"), r.sub("first"), 0, count - 1);
              const Eigen::Index n = integer(r.at("count"), r.sub("count"), 1, count - first);
              r.finish();
              for (Eigen::Index i = 0; i < n; ++i) pick.push_back(first + i);
            } else {
              fail(po, "expected an array of occurrence indices or {\"first\": i, \"count\": n}; found " +
                           type_name(oc));
            }
            for (size_t i = 1; i < pick.size(); ++i)
              for (size_t j = 0; j < i; ++j)
                if (pick[i] == pick[j])
                  fail(po + "[" + std::to_string(i) + "]", "occurrence " + std::to_string(pick[i]) + " is listed twice");
          } else {
            for (Eigen::Index i = 0; i < count; ++i) pick.push_back(i);
          }
          if (Eigen::Index(pick.size()) != k_list.size())
            fail(q.has("occurrences") ? q.sub("occurrences") : q.path(),
                 "expected one matrix '" + name + "' per reduced frequency (" + std::to_string(k_list.size()) +
                     " in model.aero.k); " +
                     (q.has("occurrences") ? "the selection holds " + std::to_string(pick.size())
                                           : "the file holds " + std::to_string(count) +
                                                 " (several Mach numbers? pick one with \"occurrences\": "
                                                 "{\"first\": i, \"count\": " +
                                                 std::to_string(k_list.size()) + "})"));
          std::vector<const Op4Matrix*> blocks;
          for (Eigen::Index i : pick) blocks.push_back(&f.get(name, i));
          q.finish();
          try {
            m.table = aero_table_from_list(blocks, k_list, semichord, part);
          } catch (const invalid_input& e) {
            fail(q.path(), e.what());
          }
        } else {
          if (q.has("occurrences")) fail(q.sub("occurrences"), "only with layout \"list\" (use \"occurrence\")");
          const Eigen::Index occ = q.has("occurrence") ? integer(q.at("occurrence"), q.sub("occurrence"), 0, count - 1) : 0;
          if (!q.has("occurrence") && count > 1)
            m.warnings.push_back(q.path() + ": the file holds " + std::to_string(count) + " matrices named '" + name +
                                 "'; the first is used (choose with \"occurrence\")");
          q.finish();
          part.layout = layout == "side_by_side" ? AeroLayout::side_by_side
                        : layout == "stacked"    ? AeroLayout::stacked
                                                 : AeroLayout::automatic;
          try {
            m.table = split_aero_table(f.get(name, occ), k_list, semichord, part);
          } catch (const invalid_input& e) {
            fail(q.path(), e.what());
          }
        }
      }
      for (Eigen::Index l = 0; l < m.table.size(); ++l)
        check_magnitude(m.table.Q.size() && a.has("Q") ? a.sub("Q") + "[" + std::to_string(l) + "]" : a.sub("op4"),
                        m.table.Q[size_t(l)], a.has("Q") ? "" : "Q(k = " + format_number(k_list(l)) + "): ");
    } else {
      for (const char* key : {"Q", "op4", "nc", "ng", "nl"})
        if (a.has(key)) fail(a.sub(key), "not allowed with a typical section (its aerodynamics are computed)");
    }
    a.finish();
  }

  // ---- design variables -------------------------------------------------------
  if (o.has("design_variables")) {
    const json& dv = o.at("design_variables");
    if (!dv.is_array()) fail(o.sub("design_variables"), "expected an array, found " + type_name(dv));
    for (size_t i = 0; i < dv.size(); ++i) {
      Obj d(dv[i], o.sub("design_variables") + "[" + std::to_string(i) + "]");
      modal::DesignVariable s;
      s.name = string(d.at("name"), d.sub("name"));
      s.value = d.has("value") ? number(d.at("value"), d.sub("value")) : 0.0;
      s.step = d.has("step") ? number(d.at("step"), d.sub("step"), Sign::positive) : 0.0;
      if (d.has("dK")) s.dK = real_matrix(d.at("dK"), d.sub("dK"), op4, nh, nh);
      if (d.has("dM")) s.dM = real_matrix(d.at("dM"), d.sub("dM"), op4, nh, nh);
      if (d.has("dB")) s.dB = real_matrix(d.at("dB"), d.sub("dB"), op4, nh, nh);
      for (const modal::DesignVariable& e : m.design_variables)
        if (e.name == s.name) fail(d.sub("name"), "duplicate design-variable name \"" + s.name + "\"");
      check_magnitude(d.sub("dK"), s.dK);
      check_magnitude(d.sub("dM"), s.dM);
      check_magnitude(d.sub("dB"), s.dB);
      // Khh and Mhh are symmetric: so is any change of them (an asymmetric one is refused like Khh)
      check_symmetric(s.dK, d.sub("dK"));
      check_symmetric(s.dM, d.sub("dM"));
      if (s.dK.size() + s.dM.size() + s.dB.size() == 0)
        fail(d.path(), "expected at least one coefficient matrix dK, dM or dB");
      d.finish();
      m.design_variables.push_back(std::move(s));
    }
  }

  // ---- RFA --------------------------------------------------------------------
  if (o.has("rfa")) {
    Obj r(o.at("rfa"), o.sub("rfa"));
    if (r.has("method") && string(r.at("method"), r.sub("method"), {"roger", "minimum_state"}) == "roger")
      m.fit.method = rfa::Roger{};
    if (r.has("lag_roots")) {
      m.fit.roots = vector(r.at("lag_roots"), r.sub("lag_roots"));
      if (m.fit.roots.size() == 0)
        fail(r.sub("lag_roots"), "expected at least one lag root; found an empty array (omit the key for the "
                                 "default roots of lag_count)");
      if (r.has("lag_count")) fail(r.sub("lag_count"), "not allowed together with \"lag_roots\" (their number is the count)");
      for (Eigen::Index i = 0; i < m.fit.roots.size(); ++i) {
        const std::string pr = r.sub("lag_roots") + "[" + std::to_string(i) + "]";
        if (!(m.fit.roots(i) < 0)) fail(pr, "expected a negative lag root, found " + format_number(m.fit.roots(i)));
        if (!(m.fit.roots(i) >= -1e6)) fail(pr, "expected a lag root of magnitude at most 1e6, found " + format_number(m.fit.roots(i)));
        for (Eigen::Index j = 0; j < i; ++j)
          if (std::abs(m.fit.roots(i) - m.fit.roots(j)) <= 1e-9 * std::abs(m.fit.roots(j)))
            fail(pr, "expected distinct lag roots; found " + format_number(m.fit.roots(i)) + ", equal to lag_roots[" +
                         std::to_string(j) + "] = " + format_number(m.fit.roots(j)));
      }
    }
    if (r.has("lag_count")) m.fit.lag_count = integer(r.at("lag_count"), r.sub("lag_count"), 1, 64);
    if (r.has("steady_match")) m.fit.steady_match = boolean(r.at("steady_match"), r.sub("steady_match"));
    rfa::MinimumState<>* ms = m.fit.method.minimum_state();  // null for Roger's method
    if (r.has("max_iterations"))
      analysis::set_max_iterations(m, int(integer(r.at("max_iterations"), r.sub("max_iterations"), 1, 100000)));
    if (r.has("optimize_roots")) {
      m.fit.optimize_roots = boolean(r.at("optimize_roots"), r.sub("optimize_roots"));
      if (m.fit.optimize_roots && !ms)
        fail(r.sub("optimize_roots"), "root optimization is for the minimum-state method; found method \"roger\"");
    }
    r.finish();
  }

  // ---- actuators, sensors, control ----------------------------------------------
  std::set<std::string> signal_names;
  if (o.has("actuators")) {
    const json& ac = o.at("actuators");
    if (!ac.is_array()) fail(o.sub("actuators"), "expected an array, found " + type_name(ac));
    for (size_t i = 0; i < ac.size(); ++i) {
      Obj d(ac[i], o.sub("actuators") + "[" + std::to_string(i) + "]");
      Actuator s;
      s.name = d.has("name") ? string(d.at("name"), d.sub("name")) : "actuator" + std::to_string(i + 1);
      s.a1 = number(d.at("a1"), d.sub("a1"), Sign::nonnegative);
      s.a2 = number(d.at("a2"), d.sub("a2"), Sign::nonnegative);
      s.a3 = number(d.at("a3"), d.sub("a3"), Sign::positive);
      d.finish();
      m.actuators.push_back(s);
    }
    if (Eigen::Index(m.actuators.size()) != nc)
      fail(o.sub("actuators"), "expected one actuator per control surface (" + std::to_string(nc) + "), found " +
                                   std::to_string(m.actuators.size()));
  }
  if (o.has("sensors")) {
    const json& se = o.at("sensors");
    if (!se.is_array()) fail(o.sub("sensors"), "expected an array, found " + type_name(se));
    for (size_t i = 0; i < se.size(); ++i) {
      Obj d(se[i], o.sub("sensors") + "[" + std::to_string(i) + "]");
      Sensor s;
      s.name = string(d.at("name"), d.sub("name"));
      if (!signal_names.insert(s.name).second) fail(d.sub("name"), "duplicate signal name \"" + s.name + "\"");
      if (d.has("kind")) {
        const std::string k = string(d.at("kind"), d.sub("kind"), {"displacement", "velocity", "acceleration"});
        s.kind = k == "velocity"       ? SensorKind::velocity
                 : k == "acceleration" ? SensorKind::acceleration
                                       : SensorKind::displacement;
      }
      const VectorXd phi = vector(d.at("phi"), d.sub("phi"));
      if (phi.size() != nh)
        fail(d.sub("phi"), "expected " + std::to_string(nh) + " modal entries (nh), found " + std::to_string(phi.size()));
      s.phi_y = phi.transpose();
      d.finish();
      m.sensors.push_back(s);
    }
  }
  Eigen::Index ny = Eigen::Index(m.sensors.size());
  if (o.has("control")) {
    const json& ce = o.at("control");
    if (!ce.is_array()) fail(o.sub("control"), "expected an array of control elements, found " + type_name(ce));
    ny = 0;
    for (size_t i = 0; i < ce.size(); ++i) {
      Obj d(ce[i], o.sub("control") + "[" + std::to_string(i) + "]");
      statespace::ControlElement s;
      s.name = string(d.at("name"), d.sub("name"));
      s.inputs = strings(d.at("inputs"), d.sub("inputs"));
      s.outputs = strings(d.at("outputs"), d.sub("outputs"));
      for (size_t q = 0; q < s.inputs.size(); ++q) {
        bool found = false;
        for (const Sensor& sn : m.sensors) found = found || sn.name == s.inputs[q];
        if (!found)
          fail(d.sub("inputs") + "[" + std::to_string(q) + "]", "expected the name of a sensor, found \"" +
                                                                    s.inputs[q] + "\"");
      }
      const Eigen::Index ni = Eigen::Index(s.inputs.size()), no = Eigen::Index(s.outputs.size());
      s.D = d.has("D") ? real_matrix(d.at("D"), d.sub("D"), op4, no, ni) : MatrixXd::Zero(no, ni);
      if (d.has("A")) {
        s.A = real_matrix(d.at("A"), d.sub("A"), op4, -1, -1);
        const Eigen::Index nx = s.A.rows();
        if (s.A.cols() != nx) fail(d.sub("A"), "expected a square matrix");
        s.B = real_matrix(d.at("B"), d.sub("B"), op4, nx, ni);
        s.C = real_matrix(d.at("C"), d.sub("C"), op4, no, nx);
      } else {
        s.A.resize(0, 0);
        s.B.resize(0, ni);
        s.C.resize(no, 0);
      }
      for (const std::string& out : s.outputs)
        if (!signal_names.insert(out).second) fail(d.sub("outputs"), "duplicate signal name \"" + out + "\"");
      ny += no;
      d.finish();
      m.control.push_back(std::move(s));
    }
  }
  if (o.has("gains")) {
    m.gains = real_matrix(o.at("gains"), o.sub("gains"), op4, nc, ny);
    if (m.actuators.empty()) fail(o.sub("gains"), "gains need actuators (one per control surface)");
  }

  // ---- flight, flutter, margins, gust ---------------------------------------------
  {
    Obj f(o.at("flight"), o.sub("flight"));
    const std::string pv = f.sub("velocities");
    m.velocities = vector(f.at("velocities"), pv, Sign::positive);
    if (m.velocities.size() < 2) fail(pv, "expected at least two velocities");
    for (Eigen::Index i = 0; i < m.velocities.size(); ++i)
      bounded(m.velocities(i), pv + "[" + std::to_string(i) + "]", 1e-30, 1e30, "a velocity");
    // the sweep tracks roots between neighbouring points: velocities a few ulp apart
    // leave nothing to track by (and end in a 0/0), so they are refused here
    for (Eigen::Index i = 1; i < m.velocities.size(); ++i)
      if (!(m.velocities(i) - m.velocities(i - 1) >= 1e-6 * m.velocities(i)))
        fail(pv + "[" + std::to_string(i) + "]",
             m.velocities(i) > m.velocities(i - 1)
                 ? "expected velocities at least 1e-6 (relative) apart; found " + format_number(m.velocities(i)) +
                       " after " + format_number(m.velocities(i - 1))
                 : "expected velocities in increasing order; found " + format_number(m.velocities(i)) + " after " +
                       format_number(m.velocities(i - 1)));
    if (f.has("density")) m.density = number(f.at("density"), f.sub("density"), Sign::positive);
    if (!(m.density > 0)) fail(f.path(), "missing required key \"density\"");
    if (!(m.density >= 1e-100 && m.density <= 1e100))
      fail(f.has("density") ? f.sub("density") : f.path(), "expected a density between 1e-100 and 1e100, found " + format_number(m.density));
    const double qmax = 0.5 * m.density * m.velocities.maxCoeff() * m.velocities.maxCoeff();
    if (!(qmax <= 1e200))
      fail(pv, "the dynamic pressure rho V^2 / 2 reaches " + format_number(qmax) +
                   " at the highest velocity; expected at most 1e200 (check the units)");
    if (f.has("mach")) m.mach = number(f.at("mach"), f.sub("mach"), Sign::nonnegative);
    if (f.has("n_dev")) m.n_dev = int(integer(f.at("n_dev"), f.sub("n_dev"), 1, 10000));
    const double points = double(m.velocities.size() - 1) * m.n_dev + 1;
    if (points > double(limits.max_sweep_points))
      fail(f.path(), "the sweep has " + format_number(points) + " points ((velocities - 1) x n_dev + 1 = (" +
                         std::to_string(m.velocities.size()) + " - 1) x " + std::to_string(m.n_dev) +
                         " + 1); the limit is " + std::to_string(limits.max_sweep_points) +
                         " (ModelLimits::max_sweep_points)");
    f.finish();
  }
  if (o.has("flutter")) {
    Obj f(o.at("flutter"), o.sub("flutter"));
    if (f.has("required_velocity"))
      m.required_flutter_velocity = number(f.at("required_velocity"), f.sub("required_velocity"), Sign::positive);
    if (f.has("validation")) {
      const json& vj = f.at("validation");
      flutter::ValidationSettings& v = m.validation;
      if (vj.is_boolean()) {
        v.enabled = vj.get<bool>();
      } else {
        Obj d(vj, f.sub("validation"));
        if (d.has("enabled")) v.enabled = boolean(d.at("enabled"), d.sub("enabled"));
        auto fraction = [&](const char* key, double& x, double hi) {
          if (!d.has(key)) return;
          x = number(d.at(key), d.sub(key), Sign::positive);
          if (!(x < hi)) fail(d.sub(key), "expected a value below " + format_number(hi) + ", found " + format_number(x));
        };
        fraction("speed_tolerance", v.speed_tolerance, 0.5);
        fraction("frequency_tolerance", v.frequency_tolerance, 0.5);
        fraction("design_fraction", v.design_fraction, 1.0);
        if (d.has("min_lags")) v.min_lags = int(integer(d.at("min_lags"), d.sub("min_lags"), 1, 32));
        if (d.has("max_lags")) v.max_lags = int(integer(d.at("max_lags"), d.sub("max_lags"), 1, 32));
        if (v.max_lags < v.min_lags)
          fail(d.sub("max_lags"), "expected max_lags >= min_lags = " + std::to_string(v.min_lags) + ", found " +
                                      std::to_string(v.max_lags));
        if (d.has("optimize_roots")) v.optimize_roots = boolean(d.at("optimize_roots"), d.sub("optimize_roots"));
        if (d.has("match_at_flutter")) v.match_at_flutter = boolean(d.at("match_at_flutter"), d.sub("match_at_flutter"));
        if (d.has("weighting")) {
          const std::string w =
              string(d.at("weighting"), d.sub("weighting"), {"automatic", "uniform", "normalization", "physical"});
          // "automatic": empty; the physical weighting's data are the analysis' (validated_flutter)
          if (w == "uniform") v.weighting = rfa::UniformWeighting{};
          else if (w == "normalization") v.weighting = rfa::NormalizationWeighting{};
          else if (w == "physical") v.weighting = rfa::PhysicalWeighting{};
        }
        d.finish();
      }
    }
    f.finish();
  }
  if (o.has("margins")) {
    const json& mr = o.at("margins");
    if (!mr.is_array()) fail(o.sub("margins"), "expected an array, found " + type_name(mr));
    if (!mr.empty() && m.gains.size() == 0) fail(o.sub("margins"), "margin requests need \"gains\"");
    for (size_t i = 0; i < mr.size(); ++i) {
      Obj d(mr[i], o.sub("margins") + "[" + std::to_string(i) + "]");
      margins::Request r;
      if (d.has("type")) r.mimo = string(d.at("type"), d.sub("type"), {"siso", "mimo"}) == "mimo";
      if (r.mimo) {
        if (d.has("gain"))
          fail(d.sub("gain"), "a \"mimo\" request breaks every loop at once and takes no \"gain\"; found one");
      } else {
        const json& g = d.at("gain");
        if (!g.is_array() || g.size() != 2) fail(d.sub("gain"), "expected [i, j], found " + type_name(g));
        r.i = integer(g[0], d.sub("gain") + "[0]", 0, std::max<Eigen::Index>(0, nc - 1));
        r.j = integer(g[1], d.sub("gain") + "[1]", 0, std::max<Eigen::Index>(0, ny - 1));
      }
      r.velocity = bounded(number(d.at("velocity"), d.sub("velocity"), Sign::positive), d.sub("velocity"), 1e-30, 1e30,
                           "a velocity");
      d.finish();
      m.margins.push_back(r);
    }
  }
  if (o.has("gust")) {
    Obj g(o.at("gust"), o.sub("gust"));
    gust::Request s;
    if (g.has("model"))
      s.filter = string(g.at("model"), g.sub("model"), {"dryden", "von_karman"}) == "von_karman"
                    ? gust::FilterKind::von_karman_4
                    : gust::FilterKind::dryden;
    s.scale_length = bounded(number(g.at("scale_length"), g.sub("scale_length"), Sign::positive), g.sub("scale_length"),
                             1e-30, 1e30, "a scale length");
    if (g.has("rms"))
      s.sigma = bounded(number(g.at("rms"), g.sub("rms"), Sign::positive), g.sub("rms"), 1e-30, 1e30, "a gust RMS");
    s.velocity =
        bounded(number(g.at("velocity"), g.sub("velocity"), Sign::positive), g.sub("velocity"), 1e-30, 1e30, "a velocity");
    if (g.has("lowpass"))
      s.lowpass = bounded(number(g.at("lowpass"), g.sub("lowpass"), Sign::positive), g.sub("lowpass"), 1e-30, 1e30,
                          "a low-pass frequency");
    if (g.has("rigid_body")) {
      Obj r(g.at("rigid_body"), g.sub("rigid_body"));
      if (r.has("delete_modes")) {
        const json& dm = r.at("delete_modes");
        const std::string pd = r.sub("delete_modes");
        if (!dm.is_array()) fail(pd, std::string("expected an array of mode indices, found ") + dm.type_name());
        if (Eigen::Index(dm.size()) > nh) fail(pd, "expected at most " + std::to_string(nh) + " modes; found " + std::to_string(dm.size()));
        for (size_t i = 0; i < dm.size(); ++i) {
          const std::string pi = pd + "[" + std::to_string(i) + "]";
          const Eigen::Index mode = integer(dm[i], pi, 0, nh - 1);
          for (Eigen::Index e : s.delete_modes)
            if (e == mode) fail(pi, "expected each mode once; found " + std::to_string(mode) + " again");
          s.delete_modes.push_back(mode);
        }
      }
      if (r.has("zero_root_mode")) {
        const std::string pz = r.sub("zero_root_mode");
        s.zero_root_mode = integer(r.at("zero_root_mode"), pz, 0, nh - 1);
        for (Eigen::Index e : s.delete_modes)
          if (e == s.zero_root_mode)
            fail(pz, "expected a mode not in delete_modes (its displacement is the kept theta state); found " +
                         std::to_string(e));
      }
      if (r.has("zero_root_tol")) {
        s.zero_root_tol = number(r.at("zero_root_tol"), r.sub("zero_root_tol"), Sign::positive);
        if (!(s.zero_root_tol < 1)) fail(r.sub("zero_root_tol"), "expected a relative tolerance below 1; found " + format_number(s.zero_root_tol));
        if (s.zero_root_mode < 0) fail(r.sub("zero_root_tol"), "needs \"zero_root_mode\"");
      }
      r.finish();
      if (s.delete_modes.empty() && s.zero_root_mode < 0)
        fail(g.sub("rigid_body"), "expected \"delete_modes\" or \"zero_root_mode\"; found neither");
    }
    if (g.has("outputs")) {
      s.outputs = strings(g.at("outputs"), g.sub("outputs"));
      if (s.outputs.empty())
        fail(g.sub("outputs"), "expected at least one output name (leave \"outputs\" out for all); found an empty array");
      for (size_t i = 0; i < s.outputs.size(); ++i)
        for (size_t q = 0; q < i; ++q)
          if (s.outputs[q] == s.outputs[i])
            fail(g.sub("outputs") + "[" + std::to_string(i) + "]", "expected each output once; found \"" + s.outputs[i] + "\" again");
      for (size_t i = 0; i < s.outputs.size(); ++i)
        if (!signal_names.count(s.outputs[i]))
          fail(g.sub("outputs") + "[" + std::to_string(i) + "]",
               "expected a sensor or control output name, found \"" + s.outputs[i] + "\"");
    }
    g.finish();
    m.gust = s;
  }
  for (size_t i = 0; i < analyses.size(); ++i) {
    const std::string pa = o.sub("analyses") + "[" + std::to_string(i) + "]";
    if (analyses[i] == "gust" && !m.gust) fail(pa, "\"gust\" needs a \"gust\" section (model.gust); found none");
    if (analyses[i] == "margins" && m.margins.empty())
      fail(pa, "\"margins\" needs at least one margin request (model.margins); found none");
  }
  if (m.gains.size()) check_magnitude(o.sub("gains"), m.gains);
  o.finish();
  if (m.typical_section) {  // the structure and the table of the section (models/typical_section.hpp)
    const models::ModelData md = models::typical_section(*m.typical_section, k_list);
    m.structure = md.structure;
    m.table = md.table;
    m.reference_speed = md.reference_speed;
    m.section_loads = m.table.nl > 0;
  } else {  // a matrix model: no load rows (MLh, MLc zero), modal basis the identity
    modal::GeneralizedMatrices<double>& g = m.structure;
    const Eigen::Index n = g.Mhh.rows();
    g.MLh.setZero(m.table.nl, n);
    g.MLc.setZero(m.table.nl, g.Mhc.cols());
    g.psi.setIdentity(n, n);
    g.omega2.resize(0);
  }
  return m;
}

ASE_INLINE analysis::Problem read_model(const std::string& path, const ModelLimits& limits) {
  const std::string text =
      read_regular_file("ase::io::read_model", path, limits.max_file_bytes, "ModelLimits::max_file_bytes");
  const size_t slash = path.find_last_of('/');
  return parse_model(text, slash == std::string::npos ? std::string(".") : path.substr(0, slash), path, limits);
}

}  // namespace ase::io
