// No include guard: included once before each header's list of explicit instantiations.
/// \file instantiation.hpp
/// \brief The preamble of an explicit-instantiation list (core/config.hpp, `ASE_COMPILED`).
///
/// Before including it, a header defines `ASE_INSTANTIATION_UNIT` as the name of its own
/// switch, `ASE_INSTANTIATE_<MODULE>_<HEADER>`, which only the library source of that header
/// defines (to 1). It then defines `ASE_INST_` as
/// - `template` (explicit instantiation definitions) in that source,
/// - `extern template` (declarations: the user's TU does not instantiate them) in every other
///   translation unit with `ASE_COMPILED`,
/// - nothing (no list) header-only.
/// The header ends its list with `#undef ASE_INST_`.
#undef ASE_INST_
#if ASE_INSTANTIATION_UNIT
#define ASE_INST_ template
#elif ASE_COMPILED
#define ASE_INST_ extern template
#endif
#undef ASE_INSTANTIATION_UNIT
