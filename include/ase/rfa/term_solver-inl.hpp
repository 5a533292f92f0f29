#pragma once
/// \file term_solver-inl.hpp
/// \brief Definitions of <ase/rfa/term_solver.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/rfa/term_solver.hpp"

namespace ase::rfa::detail {

ASE_INLINE void check_counts(const char* where, const AeroTable& t, const std::vector<Eigen::MatrixXd>& W,
                         const ConstraintGrid& g, const std::vector<Term>& terms, Eigen::Index n,
                         const char* what) {
  Eigen::Index eq = 0, un = n;
  for (const Term& tm : terms) {
    const ResolvedConstraint& c = g(tm.i, tm.j);
    un += c.free_locals();
    for (Eigen::Index l = 0; l < t.size(); ++l) {
      if (W[std::size_t(l)](tm.i, tm.j) == 0.0) continue;
      eq += Eigen::Index(c.real_equation(l)) + Eigen::Index(c.imag_equation(t, l));
    }
  }
  ASE_THROW_UNLESS(eq >= un, where << ": the " << what << " has fewer equations than unknowns: "
                                   << eq << " nontrivial weighted equations for " << un
                                   << " unknowns (add reduced frequencies or fewer lag roots / "
                                      "constraints); expected at least "
                                   << un);
}

}  // namespace ase::rfa::detail
