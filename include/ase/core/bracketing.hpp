#pragma once
/// \file bracketing.hpp
/// \brief The crossing scan and the bracketing root finder shared by every sweep of
/// the library: walk a sampled function, find its sign changes (sign_changes), and
/// refine each bracketed root by the Illinois variant of regula falsi (illinois_root).
///
/// Callers: the k-method (flutter/k_method.hpp, damping g(k)), the state-space flutter
/// sweep (flutter/boundary.hpp, Re λ(V) of a tracked branch), the p-k sweep
/// (flutter/pk.hpp, Re s(V)) and the reference margin sweep (margins/sweep.hpp,
/// Im T/|T| and log|T| over ω). Plain scalar code, no Eigen kernels.
///
/// The Illinois method: regula falsi on the bracket [a, b] (f(a) f(b) < 0); when the
/// same end is replaced twice in a row the function value kept at the other end is
/// halved, which turns the one-sided (linear) convergence of plain regula falsi into
/// superlinear convergence (order about 1.44) on a smooth simple root.

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "ase/core/error.hpp"
#include "ase/core/scalar.hpp"
#include "ase/core/types.hpp"

namespace ase {

// ---------------------------------------------------------------- crossing scan

/// \brief Sign of one sample of a scanned function.
enum class SampleSign : int {
  negative = -1,  ///< definitely below zero
  neutral = 0,    ///< zero, or within the caller's neutral band (no sign)
  positive = 1,   ///< definitely above zero
  invalid = 2     ///< NaN or infinite: no information
};

/// \brief Sign of a sample value: neutral while |f| <= neutral_tol (so an exact zero
/// is neutral), invalid for NaN and ±inf.
/// \tparam Real an ordered scalar (branches use value_of, so dual numbers work)
template <class Real>
SampleSign sample_sign(const Real& f, double neutral_tol = 0.0) {
  using std::abs;
  using std::isfinite;
  const auto v = value_of(f);
  if (!isfinite(v)) return SampleSign::invalid;
  if (abs(v) <= neutral_tol) return SampleSign::neutral;
  return v > 0 ? SampleSign::positive : SampleSign::negative;
}

/// \brief How the scan treats neutral samples between two definite ones.
enum class NeutralSamples {
  bridge,  ///< skipped: a change from the last definite sign brackets across them
  split    ///< break the scan like an invalid sample: only adjacent definite samples bracket
};

/// \brief One sign change of a scanned function: the root lies between samples
/// `lo` < `hi`, the last definite sample before it and the first after it.
struct SignChange {
  Index lo = 0;         ///< index of the last definite sample before the change
  Index hi = 0;         ///< index of the first definite sample after it (hi > lo)
  bool rising = true;   ///< negative -> positive (in sample order); false: positive -> negative
};

/// \brief Result of sign_changes().
struct SignScan {
  std::vector<SignChange> changes;  ///< in sample order
  Index invalid = 0;          ///< number of invalid (NaN/inf) samples; each breaks the scan
  Index first_invalid = -1;   ///< index of the first invalid sample, -1: none
  Status status = Status::ok; ///< not_finite if some sample was invalid (the changes found are kept)
  std::string message;        ///< why the status is not ok (empty when ok)
};

/// \brief The sign changes of a sampled function, given the sign of every sample.
///
/// Conventions (the same for every sweep of the library):
/// - a change is reported between the last definite (positive/negative) sample and the
///   next definite sample of the other sign;
/// - neutral samples (an exact zero, or a caller's band of round-off) have no sign:
///   with NeutralSamples::bridge the change brackets across them, so a function that
///   passes through zero at a sample gives one change [i-1, i+1] and one that only
///   touches zero there (same sign on both sides) gives none; with
///   NeutralSamples::split a neutral sample breaks the scan (no change across it);
/// - an invalid sample (NaN/inf) always breaks the scan and sets status not_finite.
/// \param n number of samples (>= 0)
/// \param sign_of callable `Index -> SampleSign`, called once per sample in order
/// \param neutral NeutralSamples::bridge or ::split
/// \tparam SignOf the callable's type
template <class SignOf>
SignScan sign_changes(Index n, SignOf&& sign_of, NeutralSamples neutral = NeutralSamples::bridge) {
  SignScan out;
  SampleSign last = SampleSign::neutral;
  Index last_i = -1;
  for (Index i = 0; i < n; ++i) {
    const SampleSign s = sign_of(i);
    if (s == SampleSign::invalid) {
      ++out.invalid;
      if (out.first_invalid < 0) out.first_invalid = i;
      out.status = Status::not_finite;
      last = SampleSign::neutral;
      last_i = -1;
      continue;
    }
    if (s == SampleSign::neutral) {
      if (neutral == NeutralSamples::split) {
        last = SampleSign::neutral;
        last_i = -1;
      }
      continue;
    }
    if (last != SampleSign::neutral && s != last)
      out.changes.push_back(SignChange{last_i, i, s == SampleSign::positive});
    last = s;
    last_i = i;
  }
  if (out.invalid > 0)
    out.message = "ase::sign_changes: " + std::to_string(out.invalid) + " invalid (NaN/inf) sample(s), the first at " +
                  std::to_string(out.first_invalid) + "; the scan breaks at each";
  return out;
}

/// \brief The sign changes of the samples f_0 .. f_{n-1} (any container with size()
/// and operator[]), each sample's sign by sample_sign(f_i, neutral_tol).
/// \tparam Values a vector-like container of scalars
template <class Values>
SignScan sign_changes(const Values& f, double neutral_tol = 0.0,
                      NeutralSamples neutral = NeutralSamples::bridge) {
  return sign_changes(
      Index(f.size()), [&](Index i) { return sample_sign(f[i], neutral_tol); }, neutral);
}

// ---------------------------------------------------------------- root finder

/// \brief Termination rules of illinois_root().
///
/// Converged when |f(x)| <= f_tol at a trial point (f_tol = 0: an exact zero), or when
/// the bracket, after the trial point replaced one end, is no wider than
/// abs_tol + rel_tol * max(|a|, |b|). Not converged after max_iter evaluations.
struct BracketOptions {
  double rel_tol = 1e-12;  ///< bracket width relative to the larger end
  double abs_tol = 0.0;    ///< absolute bracket width
  double f_tol = 0.0;      ///< |f| accepted as a root
  int max_iter = 100;      ///< function evaluations (>= 1)
};

/// \brief Result of illinois_root().
/// \tparam Real the scalar of the abscissa and of the function values
template <class Real>
struct BracketRoot {
  Real x{};          ///< the last trial point (the root if status == ok)
  Real fx{};         ///< f(x)
  Real a{}, b{};     ///< the final bracket (a and b keep their roles: f(a) has the sign of f(a0))
  int iterations = 0;          ///< function evaluations made
  Status status = Status::not_converged;  ///< ok; not_converged (max_iter reached); not_finite (f returned NaN/inf)
  std::string message;         ///< why the status is not ok (empty when ok)
};

/// \brief Which end of the bracket a trial point replaced.
enum class BracketEnd { a, b };

/// The callback of illinois_root() when the caller keeps nothing per end.
struct NoBracketUpdate {
  /// Does nothing.
  void operator()(BracketEnd) const noexcept {}
};

/// \brief Per-end data of a bracket, kept in step with illinois_root() as its on_update
/// callback: the abscissa and a payload (e.g. the root of a tracked branch) at each end.
///
/// The caller's function records its trial point in `x` and the payload found there in
/// `at_x`; when the step replaces an end, that end takes both.
/// \tparam Real the abscissa's scalar; \tparam Payload any copyable type
template <class Real, class Payload>
struct BracketEnds {
  Real a{}, b{};           ///< the bracket ends, equal to illinois_root's
  Payload at_a{}, at_b{};  ///< the payload at each end
  Real x{};                ///< the last trial point (set by the caller's function)
  Payload at_x{};          ///< the payload there (set by the caller's function)
  /// on_update: the end that moved takes the last trial point and its payload.
  void operator()(BracketEnd e) {
    if (e == BracketEnd::a) {
      a = x;
      at_a = at_x;
    } else {
      b = x;
      at_b = at_x;
    }
  }
};

/// \brief Root of f in the bracket [a, b] (either order) by the Illinois variant of
/// regula falsi.
///
/// Each step evaluates f at the regula falsi point of the bracket (the bisection point
/// when that point is not strictly inside, which only happens through round-off), then
/// replaces the end whose value has the sign of f there; when one end is replaced twice
/// in a row, the value kept at the other end is halved (Illinois). An end with f = 0 is
/// returned at once (0 iterations).
/// \param f callable `Real -> Real`
/// \param a, b the bracket ends; \param fa, fb f at them: finite, of opposite signs or zero
/// \param opt termination rules (BracketOptions)
/// \param on_update callable `BracketEnd -> void`, told after every step which end the
///        trial point replaced (for callers that carry data per end, e.g. the root of a
///        tracked branch at each end of a velocity bracket); not called on the
///        converging step when f(x) is within f_tol
/// \tparam F, Real, OnUpdate the callable's, the scalar's and the callback's types
template <class F, class Real, class OnUpdate = NoBracketUpdate>
BracketRoot<Real> illinois_root(F&& f, Real a, Real b, Real fa, Real fb,
                                const BracketOptions& opt = {}, OnUpdate&& on_update = {}) {
  using std::abs;
  using std::isfinite;
  const char* where = "ase::illinois_root";
  ASE_THROW_UNLESS(opt.max_iter >= 1,
                   where << ": argument 'opt.max_iter' must be >= 1; found " << opt.max_iter);
  ASE_THROW_UNLESS(isfinite(value_of(a)) && isfinite(value_of(b)),
                   where << ": arguments 'a', 'b' must be finite; found a = " << value_of(a)
                         << ", b = " << value_of(b));
  ASE_THROW_UNLESS(isfinite(value_of(fa)) && isfinite(value_of(fb)) &&
                       !((value_of(fa) > 0 && value_of(fb) > 0) || (value_of(fa) < 0 && value_of(fb) < 0)),
                   where << ": arguments 'fa', 'fb' must be finite and of opposite signs (a bracket); "
                            "found fa = "
                         << value_of(fa) << ", fb = " << value_of(fb));
  BracketRoot<Real> r;
  r.a = a;
  r.b = b;
  if (value_of(fa) == 0 || value_of(fb) == 0) {
    const bool at_a = value_of(fa) == 0;
    r.x = at_a ? a : b;
    r.fx = at_a ? fa : fb;
    r.status = Status::ok;
    return r;
  }
  int side = 0;  // +1: b was replaced last, -1: a was
  for (int it = 0; it < opt.max_iter; ++it) {
    const auto lo = std::min(value_of(a), value_of(b)), hi = std::max(value_of(a), value_of(b));
    Real x = (a * fb - b * fa) / (fb - fa);
    if (!(value_of(x) > lo && value_of(x) < hi)) x = Real(0.5) * (a + b);
    const Real fx = f(x);
    ++r.iterations;
    r.x = x;
    r.fx = fx;
    if (!isfinite(value_of(fx))) {
      r.status = Status::not_finite;
      r.message = std::string(where) + ": f(x) is not finite at x = " + std::to_string(double(value_of(x))) +
                  " (iteration " + std::to_string(r.iterations) + ")";
      break;
    }
    if (abs(value_of(fx)) <= opt.f_tol) {
      r.status = Status::ok;
      break;
    }
    if ((value_of(fx) > 0) == (value_of(fb) > 0)) {
      b = x;
      fb = fx;
      if (side == 1) fa *= Real(0.5);
      side = 1;
      on_update(BracketEnd::b);
    } else {
      a = x;
      fa = fx;
      if (side == -1) fb *= Real(0.5);
      side = -1;
      on_update(BracketEnd::a);
    }
    r.a = a;
    r.b = b;
    if (abs(value_of(b) - value_of(a)) <=
        opt.abs_tol + opt.rel_tol * std::max(abs(value_of(a)), abs(value_of(b)))) {
      r.status = Status::ok;
      break;
    }
  }
  if (r.status == Status::not_converged)
    r.message = std::string(where) + ": the bracket [" + std::to_string(double(value_of(r.a))) + ", " +
                std::to_string(double(value_of(r.b))) + "] did not meet the tolerances in opt.max_iter = " +
                std::to_string(opt.max_iter) + " evaluations";
  return r;
}

}  // namespace ase
