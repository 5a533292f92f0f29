#pragma once
/// \file approximation.hpp
/// \brief ase::rfa::Approximation, the rational approximation of Eq. (3.2).
///
/// The type is defined in ase/core/approximation.hpp: it is exchanged between
/// modules (rfa produces it; modal, statespace and gust consume it), and exchange
/// types live in core so that no module includes a later one
/// (docs/architecture.md, "Layers"; checked by the ctest `layering`). This header
/// stays the documented include of chapter 3.
#include "ase/core/approximation.hpp"
