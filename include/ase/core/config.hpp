#pragma once
/// \file config.hpp
/// \brief Version numbers and the overridable internal-invariant assertion.

#define ASE_VERSION_MAJOR 0
#define ASE_VERSION_MINOR 1
#define ASE_VERSION_PATCH 0
#define ASE_VERSION_STRING "0.1.0"

/// \def ASE_ASSERT(cond)
/// \brief Internal invariant check (tier 3 of the error model).
///
/// Like `eigen_assert`, it may be defined by the user before including any ase
/// header. By default it maps to `assert`, so it is compiled out with NDEBUG.
/// It is never used for user input (that is ASE_THROW_UNLESS) nor for
/// numerical outcomes (those are a Status in the result).
#ifndef ASE_ASSERT
#include <cassert>
#define ASE_ASSERT(cond) assert(cond)
#endif

/// \def ASE_COMPILED
/// \brief 1 in translation units that link the optional compiled library `ase::compiled`.
///
/// Header-only use (target `ase::ase`, the default) leaves it undefined. With `ase::compiled`
/// the heavy headers end with lists of explicit instantiation *declarations*
/// (`extern template ...`) of their double-precision entry points, so a user translation
/// unit does not instantiate those again; the library's own sources (`src/<module>_<header>.cpp`)
/// define `ASE_INSTANTIATE_<MODULE>_<HEADER>` before including the header, which turns that
/// header's list into explicit instantiation *definitions*. docs/architecture.md ("Compile
/// cost") says when to choose which mode. The instantiation-list macro of a header:
///
///     #if ASE_INSTANTIATE_RFA_FITTER
///     #define ASE_INST_ template
///     #elif ASE_COMPILED
///     #define ASE_INST_ extern template
///     #endif
///
/// Function templates of ase are never declared `inline`: an explicit instantiation
/// declaration does not suppress the instantiation of inline functions ([temp.explicit]).

namespace ase {
/// \brief The library version as a string, e.g. "0.1.0".
inline constexpr const char* version() noexcept { return ASE_VERSION_STRING; }
}  // namespace ase
