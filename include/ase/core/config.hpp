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
/// \brief 1 in translation units that link the compiled library (`ase::ase` when it is built)
/// (and in the library's own sources).
///
/// Header-only use (target `ase::header_only`, or `ase::ase` configured with
/// `ASE_BUILD_COMPILED=OFF`) leaves it undefined. Two kinds of code are compiled once in
/// the library (exported as `ase::compiled`):
///
/// - **double-only functions** are declared in their header and defined in a companion
///   `<header>-inl.hpp` (the layout of fmt and spdlog). Header-only, the header includes
///   its `-inl.hpp` at the end and the definitions are `inline` (`ASE_INLINE`); with
///   `ASE_COMPILED` the header holds the declarations only and `src/<module>_<header>.cpp`
///   compiles the `-inl.hpp` once, with external linkage;
/// - **templates on the scalar or on sizes** stay in the header (dual numbers, fixed sizes
///   and user policies instantiate them where used); their double instantiations are listed
///   at the end of the header, as explicit instantiation *declarations* (`extern template`)
///   with `ASE_COMPILED` and as *definitions* in the one source that defines
///   `ASE_INSTANTIATE_<MODULE>_<HEADER>`. The list opens with the preamble of
///   core/instantiation.hpp:
///
///         #define ASE_INSTANTIATION_UNIT ASE_INSTANTIATE_MARGINS_SISO
///         #include "ase/core/instantiation.hpp"
///         #ifdef ASE_INST_
///         namespace ase::margins {
///         ASE_INST_ SisoMargins<double> siso_margins<double>(const OpenLoop<double>&, const SisoOptions&);
///         }
///         #undef ASE_INST_
///         #endif
///
///   Function templates of ase are never declared `inline`: an explicit instantiation
///   declaration does not suppress the instantiation of inline functions ([temp.explicit]).
///
/// docs/architecture.md ("Why the layout is what it is") says when to choose which mode.

/// \def ASE_INLINE
/// \brief The linkage of a function defined in an `-inl.hpp`: `inline` header-only, nothing
/// with `ASE_COMPILED` (the library's one definition). Written on the declaration in the
/// header and on the definition in the `-inl.hpp`.
#if ASE_COMPILED
#define ASE_INLINE
#else
#define ASE_INLINE inline
#endif

namespace ase {
/// \brief The library version as a string, e.g. "0.1.0".
inline constexpr const char* version() noexcept { return ASE_VERSION_STRING; }
}  // namespace ase
