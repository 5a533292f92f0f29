#pragma once
// The strip-wing model and the exact k-method reference, as the fixtures of the modules
// that only use them as input (flutter, analysis, rfa); strip_wing is tested in
// tests/models, the k-method in tests/flutter/test_k_method.cpp. Both are double-only
// and compiled once: in the compiled library, or header-only in the -inl.hpp of their header.
#include <Eigen/Core>

#include "ase/flutter/k_method.hpp"
#include "ase/models/strip_wing.hpp"
