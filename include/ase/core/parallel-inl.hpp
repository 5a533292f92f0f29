#pragma once
/// \file parallel-inl.hpp
/// \brief Definitions of <ase/core/parallel.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/core/parallel.hpp"

namespace ase {

// one counter per process: header-only these are inline functions (one static each
// across translation units), with ase::compiled they are defined in the library

ASE_INLINE std::atomic<int>& thread_shortfall() {
  static std::atomic<int> n{0};
  return n;
}

ASE_INLINE std::atomic<int>& thread_shortfall_asked() {
  static std::atomic<int> n{0};
  return n;
}

}  // namespace ase
