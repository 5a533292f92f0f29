#pragma once
/// \file margins.hpp
/// \brief Module umbrella for ase/margins/ : chapter 6, stability margins.
#include "ase/core.hpp"
#include "ase/margins/frequency_response.hpp"
#include "ase/margins/mimo.hpp"
#include "ase/margins/open_loop.hpp"
#include "ase/margins/request.hpp"
#include "ase/margins/siso.hpp"
#include "ase/margins/siso_sensitivity.hpp"
#include "ase/margins/sweep.hpp"
