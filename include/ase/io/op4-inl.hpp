#pragma once
/// \file op4-inl.hpp
/// \brief Definitions of <ase/io/op4.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/io/op4.hpp"

#include <cctype>
#include <complex>
#include <sstream>
#include <utility>

#include "ase/core/error.hpp"

namespace ase::io {

ASE_INLINE Eigen::MatrixXd Op4Matrix::real(const char* where) const {
  ASE_THROW_UNLESS(!is_complex(), where << ": matrix '" << name
                                        << "' must be real (type 1 or 2); found type " << type);
  return values.real();
}

ASE_INLINE Op4Matrix Op4Matrix::from_real(std::string name, const Eigen::MatrixXd& m, bool single) {
  Op4Matrix r;
  r.name = std::move(name);
  r.type = single ? 1 : 2;
  r.values = m.cast<std::complex<double>>();
  r.form = m.rows() == m.cols() ? ((m - m.transpose()).isZero(0.0) ? 6 : 1) : 2;
  return r;
}

ASE_INLINE Op4Matrix Op4Matrix::from_complex(std::string name, const Eigen::MatrixXcd& m, bool single) {
  Op4Matrix r;
  r.name = std::move(name);
  r.type = single ? 3 : 4;
  r.values = m;
  r.form = m.rows() == m.cols() ? 1 : 2;
  return r;
}

ASE_INLINE std::vector<std::string> Op4File::names() const {
  std::vector<std::string> n;
  for (const Op4Matrix& m : matrices) n.push_back(m.name);
  return n;
}

ASE_INLINE std::vector<const Op4Matrix*> Op4File::find(const std::string& name) const {
  std::vector<const Op4Matrix*> r;
  for (const Op4Matrix& m : matrices)
    if (equal_names(m.name, name)) r.push_back(&m);
  return r;
}

ASE_INLINE const Op4Matrix& Op4File::get(const std::string& name, Eigen::Index occurrence) const {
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

ASE_INLINE bool Op4File::equal_names(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::toupper(static_cast<unsigned char>(a[i])) != std::toupper(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

}  // namespace ase::io
