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

ASE_INLINE RootLocusComparison compare_root_loci(const flutter::FlutterSweep& ss, const flutter::PkSweep& pk,
                                                 const flutter::SweepCase& sweep, double k_max,
                                                 const ValidatedFlutterOptions& o, double v_limit, const PkOnFit& fit,
                                                 bool first_point_only) {
  using cd = std::complex<double>;
  RootLocusComparison r;
  const Eigen::Index np = pk.roots.cols(), nh = pk.roots.rows(), n = ss.roots.rows();
  if (np == 0 || nh == 0 || ss.roots.cols() != (first_point_only ? 1 : np) ||
      Eigen::Index(pk.conditions.size()) != np)
    return r;
  r.compared = true;
  const double b = sweep.semichord;
  for (Eigen::Index kpt = 0; kpt < np; kpt += std::max(1, sweep.n_dev)) r.points.push_back(kpt);
  if (r.points.back() != np - 1) r.points.push_back(np - 1);
  if (first_point_only) r.points.resize(1);
  // up to the velocity limit (the first point always)
  if (v_limit > 0)
    while (r.points.size() > 1 && pk.conditions[std::size_t(r.points.back())].velocity > v_limit) r.points.pop_back();
  // p-k on the fit's Q~(ik): the fit tabulated at the k of the table p-k ran on and splined
  // like it (the same interpolation on both sides), built at the first root that needs it
  const bool on_fit = fit.fit != nullptr && fit.table != nullptr;
  std::optional<flutter::QhhSpline> fit_spline;
  auto spline_of_fit = [&]() -> const flutter::QhhSpline& {
    if (!fit_spline) {
      AeroTable t;
      t.k = fit.table->k;
      t.nh = fit.table->nh;
      t.semichord = fit.table->semichord;
      for (Eigen::Index l = 0; l < t.size(); ++l)
        t.Q.push_back(fit.fit->evaluate(cd(0.0, t.k(l))).topLeftCorner(t.nh, t.nh));
      fit_spline.emplace(t);
    }
    return *fit_spline;
  };
  r.modes.resize(std::size_t(nh));
  for (Eigen::Index j = 0; j < nh; ++j) r.modes[std::size_t(j)].mode = j;
  for (const Eigen::Index kpt : r.points) {
    const double V = pk.conditions[std::size_t(kpt)].velocity;
    const double floor = o.root_floor * V / b;
    double scale = 0;
    for (Eigen::Index i = 0; i < n; ++i) scale = std::max(scale, std::abs(ss.roots(i, kpt)));
    // the state-space roots with Im >= 0 (a real root once, a complex pair once)
    const double real_band = o.sweep.real_tol * std::max(scale, 1e-300);
    std::vector<Eigen::Index> cand;
    for (Eigen::Index i = 0; i < n; ++i)
      if (ss.roots(i, kpt).imag() >= -real_band) cand.push_back(i);
    // the p-k roots: every mode's root, then the second real roots of split pairs
    std::vector<Eigen::Index> pm;
    std::vector<bool> p2;
    std::vector<std::complex<double>> pr;
    for (Eigen::Index j = 0; j < nh; ++j) {
      pm.push_back(j);
      p2.push_back(false);
      pr.push_back(pk.roots(j, kpt));
    }
    for (Eigen::Index j = 0; j < nh; ++j)
      if (std::isfinite(pk.second_root(j, kpt))) {
        pm.push_back(j);
        p2.push_back(true);
        pr.push_back(std::complex<double>(pk.second_root(j, kpt), 0.0));
      }
    const Eigen::Index npk = Eigen::Index(pr.size());
    const Eigen::Index nc = Eigen::Index(cand.size()), m = std::max(npk, nc);
    Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(m, m);
    for (Eigen::Index j = 0; j < npk; ++j) {
      const std::complex<double> lp = pr[std::size_t(j)];
      const double den = std::max(std::abs(lp), floor);
      for (Eigen::Index c = 0; c < m; ++c) {
        if (c >= nc) {
          cost(j, c) = 1e12;
          continue;
        }
        std::complex<double> ls = ss.roots(cand[std::size_t(c)], kpt);
        ls = std::complex<double>(ls.real(), std::abs(ls.imag()));
        cost(j, c) = std::min(std::abs(ls - lp) / den, 1e6);
        // a real p-k root pairs with a root of its own stability first
        const double band = o.root_tolerance * den;
        if (lp.imag() == 0.0 && ((lp.real() < -band && ls.real() > band) || (lp.real() > band && ls.real() < -band)))
          cost(j, c) += 10.0;
      }
    }
    const std::vector<Eigen::Index> col = flutter::assignment(cost);
    std::vector<bool> taken(std::size_t(m), false);
    for (Eigen::Index p = 0; p < npk; ++p) {
      const Eigen::Index j = pm[std::size_t(p)];
      RootMatch x;
      x.mode = j;
      x.second = p2[std::size_t(p)];
      x.point = kpt;
      x.velocity = V;
      x.pk = pr[std::size_t(p)];
      const Eigen::Index c = col[std::size_t(p)];
      taken[std::size_t(c)] = true;
      x.rule = root_rule(x.pk, V, b, k_max, o, x.tolerance);
      if (c < nc) {
        x.branch = cand[std::size_t(c)];
        const std::complex<double> ls = ss.roots(x.branch, kpt);
        x.state_space = std::complex<double>(ls.real(), std::abs(ls.imag()));
        const double den = std::max(std::abs(x.pk), floor);
        x.error = std::abs(x.state_space - x.pk) / den;
        // a heavily damped root: the same stability, unless both are near the axis
        const double band = o.root_tolerance * den;
        if ((x.rule == RootRule::damped || x.rule == RootRule::real) &&
            ((x.pk.real() < -band && x.state_space.real() > 0) || (x.pk.real() > band && x.state_space.real() < 0)))
          x.stability_differs = true;
      } else {
        x.error = std::numeric_limits<double>::infinity();
      }
      // a p-k root whose iteration did not converge is no reference: reported, not judged
      x.reference_converged = x.second || pk.converged.size() == 0 || pk.converged(j, kpt);
      x.within = !x.reference_converged || (x.error <= x.tolerance && !x.stability_differs);
      // a complex root outside its plain rule: judged by what the fit changes, p-k on Q~(ik)
      if (!x.within && on_fit && x.branch >= 0 && x.pk.imag() != 0.0) {
        ++r.fit_pk_roots;
        Eigen::VectorXcd xi;
        const flutter::detail::PkRoot pf = flutter::detail::pk_newton(
            fit.M, fit.K, fit.B, spline_of_fit(), V, pk.conditions[std::size_t(kpt)].density, b, x.pk, xi, o.pk);
        if (pf.converged) {
          const double den = std::max(std::abs(x.pk), floor), band = o.root_tolerance * den;
          x.by_fit = true;
          x.pk_fit = pf.s;
          x.fit_error = std::abs(pf.s - x.pk) / den;
          x.pk_error = std::abs(x.state_space - pf.s) / den;
          x.stability_differs = (pf.s.real() < -band && x.state_space.real() > 0) ||
                                (pf.s.real() > band && x.state_space.real() < 0);
          x.within = x.fit_error <= x.tolerance && !x.stability_differs && x.pk_error <= o.damped_tolerance;
        } else {
          x.pk_fit_failed = true;
        }
      }
      ModeRootError& me = r.modes[std::size_t(j)];
      me.extrapolated = me.extrapolated || x.rule == RootRule::extrapolated;
      me.worst_error = std::max(me.worst_error, x.error);
      // the judged quantity over its tolerance: the fit's error where judged by the fit's p-k
      // (or p-k's own error over its qualitative bound, when larger)
      double excess = x.by_fit ? std::max(x.fit_error / x.tolerance, x.pk_error / o.damped_tolerance)
                               : x.error / x.tolerance;
      if (x.stability_differs) excess = std::max(excess, 10.0);
      if (!x.reference_converged) excess = 0.0;
      if (excess >= me.worst_excess) {
        me.worst_excess = excess;
        me.velocity = V;
        me.pk = x.pk;
        me.state_space = x.state_space;
        me.rule = x.rule;
        me.error = x.error;
        me.tolerance = x.tolerance;
        me.by_fit = x.by_fit;
        me.pk_fit = x.pk_fit;
        me.fit_error = x.fit_error;
        me.pk_error = x.pk_error;
      }
      me.within = me.within && x.within;
      r.matches.push_back(x);
    }
    // unstable state-space roots left over (the neutral bands of the sweep options:
    // rigid-body zero roots and round-off damping are not instabilities)
    for (Eigen::Index c = 0; c < nc; ++c) {
      if (taken[std::size_t(c)]) continue;
      const std::complex<double> l = ss.roots(cand[std::size_t(c)], kpt);
      if (std::abs(l) > o.sweep.zero_tol * scale && l.real() > o.sweep.damping_tol * std::abs(l.imag()))
        r.spurious.push_back({kpt, V, cand[std::size_t(c)], std::complex<double>(l.real(), std::abs(l.imag()))});
    }
  }
  std::ostringstream note;
  const ModeRootError* worst = nullptr;
  for (const ModeRootError& me : r.modes) {
    r.worst_excess = std::max(r.worst_excess, me.worst_excess);
    if (!me.within && (!worst || me.worst_excess > worst->worst_excess)) worst = &me;
  }
  r.within = worst == nullptr && r.spurious.empty();
  if (!r.spurious.empty()) {
    const SpuriousRoot& s = r.spurious.front();
    note << r.spurious.size() << " unstable state-space root(s) that p-k does not have, the first "
         << s.root << " 1/s at V = " << s.velocity;
  }
  if (worst) {
    if (!r.spurious.empty()) note << "; ";
    int outside = 0;
    for (const ModeRootError& me : r.modes) outside += me.within ? 0 : 1;
    note << outside << " mode(s) outside the root tolerance, worst mode " << worst->mode << ": state space "
         << worst->state_space << " vs p-k " << worst->pk << " at V = " << worst->velocity << " ("
         << to_string(worst->rule) << " rule, " << worst->worst_excess << " x its tolerance";
    if (worst->by_fit)
      note << "; judged by p-k on the fit: " << worst->pk_fit << ", the fit's error " << worst->fit_error
           << ", p-k's own " << worst->pk_error;
    note << ")";
  }
  r.note = note.str();
  return r;
}

}  // namespace ase::analysis::detail

namespace ase::analysis {

ASE_INLINE void flutter_k_range(const AeroTable& t, double k_f, double& k_lo, double& k_hi) {
  double kmin = 0;
  for (Eigen::Index l = 0; l < t.size(); ++l)
    if (t.k(l) > 0) { kmin = t.k(l); break; }
  const double kmax = t.k(t.size() - 1);
  if (!(kmin > 0)) kmin = 1e-3 * std::max(kmax, 1e-3);
  if (k_f > 0) {
    k_lo = std::max(k_f / 6.0, kmin);
    k_hi = std::min(5.0 * k_f, std::max(kmax, 2.0 * k_f));
  } else {
    k_lo = kmin;
    k_hi = kmax;
  }
  if (!(k_hi > 1.5 * k_lo)) k_hi = 3.0 * k_lo;
}
}  // namespace ase::analysis
namespace ase::analysis::detail {

ASE_INLINE double band_error(const rfa::Approximation<double>& ap, const AeroTable& t, double k_band) {
  const Eigen::Index groups[3][2] = {{0, t.nh}, {t.nh, t.nc}, {t.nh + t.nc, t.ng}};
  double worst = 0.0;
  for (const auto& g : groups) {
    if (g[1] == 0) continue;
    double num = 0.0, den = 0.0;
    for (Eigen::Index l = 0; l < t.size(); ++l) {
      if (t.k(l) > k_band) continue;
      const Eigen::MatrixXcd q = t.Q[std::size_t(l)].middleCols(g[0], g[1]);
      const Eigen::MatrixXcd f = ap.evaluate(std::complex<double>(0.0, t.k(l))).middleCols(g[0], g[1]);
      num = std::max(num, (f - q).norm());
      den = std::max(den, q.norm());
    }
    if (den > 0) worst = std::max(worst, num / den);
  }
  return worst;
}

ASE_INLINE RootRule root_rule(std::complex<double> l, double V, double b, double k_max,
                              const ValidatedFlutterOptions& o, double& tolerance) {
  const double zeta = std::abs(l) > 0 ? -l.real() / std::abs(l) : 0.0;
  RootRule rule = RootRule::normal;
  tolerance = o.root_tolerance + o.damping_growth * zeta * zeta;
  // a real root (rigid-body, slow, overdamped and divergent roots): p-k's aerodynamic-damping
  // form gives it from Q(0) and the slope of Q at k -> 0 only, where Q is not smooth (the
  // k log k term of Theodorsen's function), so its position is no reference; its sign is,
  // near zero, where the p-k equation is the exact static one
  if (l.imag() == 0.0) {
    tolerance = std::numeric_limits<double>::infinity();
    return RootRule::real;
  }
  // a heavily damped pair: qualitative, with the stability checked
  if (std::abs(zeta) > o.damped_ratio) {
    rule = RootRule::damped;
    tolerance = o.damped_tolerance;
  }
  if (std::abs(l.imag()) * b / V > k_max * (1 + 1e-12)) {
    rule = RootRule::extrapolated;
    tolerance = std::max(tolerance, o.extrapolated_tolerance);
  }
  return rule;
}

}  // namespace ase::analysis::detail
