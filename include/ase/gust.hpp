#pragma once
/// \file gust.hpp
/// \brief Module umbrella for ase/gust/ : chapter 7, gust response.
#include "ase/core.hpp"
#include "ase/gust/request.hpp"
#include "ase/gust/response.hpp"
#include "ase/gust/spectrum.hpp"
