#pragma once
/// \file nastran_aero-inl.hpp
/// \brief Definitions of <ase/io/nastran_aero.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/io/nastran_aero.hpp"

#include <utility>

namespace ase::io {

ASE_INLINE AeroTable split_aero_table(const Op4Matrix& q, const Eigen::VectorXd& k, double semichord,
                                      const AeroPartition& part) {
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

ASE_INLINE AeroTable aero_table_from_list(std::vector<Eigen::MatrixXcd> blocks, const Eigen::VectorXd& k, double semichord,
                                          const AeroPartition& part) {
  const char* where = "ase::io::aero_table_from_list";
  ASE_THROW_UNLESS(Eigen::Index(blocks.size()) == k.size(),
                   where << ": argument 'blocks' must hold one matrix per reduced frequency (" << k.size()
                         << "); found " << blocks.size());
  ASE_THROW_UNLESS(!blocks.empty(), where << ": argument 'blocks' is empty");
  AeroTable t;
  t.nc = part.nc;
  t.ng = part.ng;
  t.nl = part.nl;
  t.nh = part.nh >= 0 ? part.nh : blocks[0].rows() - part.nl;
  t.k = k;
  t.semichord = semichord;
  if (part.nastran_sign)
    for (Eigen::MatrixXcd& b : blocks) b *= -1.0;
  t.Q = std::move(blocks);
  t.validate(where);
  return t;
}

ASE_INLINE AeroTable aero_table_from_list(const std::vector<const Op4Matrix*>& blocks, const Eigen::VectorXd& k,
                                          double semichord, const AeroPartition& part) {
  const char* where = "ase::io::aero_table_from_list";
  ASE_THROW_UNLESS(Eigen::Index(blocks.size()) == k.size(),
                   where << ": argument 'blocks' must hold one matrix per reduced frequency (" << k.size()
                         << "); found " << blocks.size());
  ASE_THROW_UNLESS(!blocks.empty() && blocks[0] != nullptr, where << ": argument 'blocks' is empty");
  std::vector<Eigen::MatrixXcd> copies;
  copies.reserve(blocks.size());
  for (const Op4Matrix* b : blocks) {
    ASE_THROW_UNLESS(b != nullptr, where << ": argument 'blocks' holds a null pointer");
    copies.push_back(b->values);
  }
  return aero_table_from_list(std::move(copies), k, semichord, part);
}

}  // namespace ase::io
