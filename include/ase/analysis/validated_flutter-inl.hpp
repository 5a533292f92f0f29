#pragma once
/// \file validated_flutter-inl.hpp
/// \brief Definitions of <ase/analysis/validated_flutter.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/analysis/validated_flutter.hpp"

namespace ase::analysis {

ASE_INLINE Eigen::VectorXd flutter_roots(Eigen::Index count, double k_lo, double k_hi) {
  const char* where = "ase::analysis::flutter_roots";
  ASE_THROW_UNLESS(count >= 1, where << ": argument 'count' must be >= 1; found " << count);
  ASE_THROW_UNLESS(std::isfinite(k_lo) && std::isfinite(k_hi) && k_lo > 0 && k_hi > k_lo,
                   where << ": arguments 'k_lo', 'k_hi' must satisfy 0 < k_lo < k_hi; found "
                         << k_lo << ", " << k_hi);
  VectorXd r(count);
  if (count == 1) {
    r(0) = -std::sqrt(k_lo * k_hi);
    return r;
  }
  for (Eigen::Index n = 0; n < count; ++n)
    r(n) = -k_lo * std::pow(k_hi / k_lo, double(n) / double(count - 1));
  return r;
}

ASE_INLINE AeroTable with_point(const AeroTable& t, double k) {
  if (rfa::detail::find_k(t, k) >= 0) return t;
  // A square padded table makes QhhSpline interpolate every entry of the merged matrix
  // with the same arithmetic (entrywise) as on the Q_hh block.
  const Eigen::Index n = std::max(t.rows(), t.cols());
  AeroTable sq;
  sq.k = t.k;
  sq.nh = n;
  sq.semichord = t.semichord;
  for (const MatrixXcd& q : t.Q) {
    MatrixXcd m = MatrixXcd::Zero(n, n);
    m.topLeftCorner(t.rows(), t.cols()) = q;
    sq.Q.push_back(m);
  }
  const flutter::QhhSpline spline(sq);
  const MatrixXcd qk = spline.value(k).topLeftCorner(t.rows(), t.cols());
  AeroTable out = t;
  out.Q.clear();
  VectorXd kk(t.size() + 1);
  Eigen::Index c = 0;
  bool done = false;
  for (Eigen::Index l = 0; l < t.size(); ++l) {
    if (!done && k < t.k(l)) {
      kk(c++) = k;
      out.Q.push_back(qk);
      done = true;
    }
    kk(c++) = t.k(l);
    out.Q.push_back(t.Q[std::size_t(l)]);
  }
  if (!done) {
    kk(c++) = k;
    out.Q.push_back(qk);
  }
  out.k = kk;
  return out;
}

}  // namespace ase::analysis

namespace ase::analysis::detail {

ASE_INLINE void compare_crossings(const flutter::FlutterSweep& ss, const flutter::PkSweep& pk,
                       const ValidatedFlutterOptions& o, std::vector<CrossingComparison>& cmp,
                       std::vector<Eigen::Index>& missed) {
  cmp.clear();
  missed.clear();
  for (const flutter::Crossing& c : ss.crossings) {
    CrossingComparison x;
    x.state_space = c;
    cmp.push_back(x);
  }
  struct Pair {
    double d;
    std::size_t i, j;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < ss.crossings.size(); ++i)
    for (std::size_t j = 0; j < pk.crossings.size(); ++j) {
      const flutter::Crossing &a = ss.crossings[i], &b = pk.crossings[j];
      if (a.kind != b.kind || a.onset != b.onset) continue;
      const double dv = std::abs(a.speed() - b.speed()) / b.speed();
      if (!(dv <= o.match_speed)) continue;
      double dw = 0;
      if (a.kind == flutter::CrossingKind::flutter) {
        dw = std::abs(a.omega() - b.omega()) / std::max(b.omega(), 1e-300);
        if (!(dw <= o.match_frequency)) continue;
      }
      pairs.push_back({dv + dw, i, j});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<bool> used_ss(ss.crossings.size(), false), used_pk(pk.crossings.size(), false);
  for (const Pair& p : pairs) {
    if (used_ss[p.i] || used_pk[p.j]) continue;
    used_ss[p.i] = used_pk[p.j] = true;
    CrossingComparison& x = cmp[p.i];
    const flutter::Crossing& b = pk.crossings[p.j];
    x.matched = true;
    x.pk_index = Eigen::Index(p.j);
    x.pk_speed = b.speed();
    x.pk_frequency = b.omega();
    x.speed_difference = (x.state_space.speed() - b.speed()) / b.speed();
    x.frequency_difference =
        b.omega() > 0 ? (x.state_space.omega() - b.omega()) / b.omega() : 0.0;
  }
  for (CrossingComparison& x : cmp) x.spurious = !x.matched && x.state_space.onset;
  for (std::size_t j = 0; j < pk.crossings.size(); ++j)
    if (!used_pk[j]) missed.push_back(Eigen::Index(j));
}

}  // namespace ase::analysis::detail
