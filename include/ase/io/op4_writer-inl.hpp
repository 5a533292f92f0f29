#pragma once
/// \file op4_writer-inl.hpp
/// \brief Definitions of <ase/io/op4_writer.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/io/op4_writer.hpp"

#include <algorithm>
#include <cerrno>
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


ASE_INLINE void write_op4(std::ostream& os, const std::vector<Op4Matrix>& matrices, const Op4WriteOptions& options) {
  detail::op4::Writer w(os, options);
  for (const Op4Matrix& m : matrices) w.matrix(m);
}

ASE_INLINE std::string write_op4_string(const std::vector<Op4Matrix>& matrices, const Op4WriteOptions& options) {
  std::ostringstream os(std::ios::binary);
  write_op4(os, matrices, options);
  return os.str();
}

ASE_INLINE void write_op4(const std::string& path, const std::vector<Op4Matrix>& matrices,
                          const Op4WriteOptions& options) {
  check_path("ase::io::write_op4", path);
  const std::string bytes = write_op4_string(matrices, options);  // invalid matrices throw before the file is touched
  errno = 0;
  std::ofstream out(path, std::ios::binary);
  if (!out) throw write_error("ase::io::write_op4: cannot open '" + path + "' for writing: " + std::strerror(errno));
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.close();
  if (out.fail()) throw write_error("ase::io::write_op4: writing '" + path + "' failed: " + std::strerror(errno));
}

}  // namespace ase::io
