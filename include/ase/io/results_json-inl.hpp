#pragma once
/// \file results_json-inl.hpp
/// \brief Definitions of <ase/io/results_json.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/io/results_json.hpp"

#include <cmath>
#include <optional>

#include <Eigen/Core>

#include "ase/analysis/results.hpp"
#include "ase/analysis/validated_flutter.hpp"
#include "ase/analysis/vehicle.hpp"

namespace ase::io {

// ============================================================================
// analysis::AnalysisResult -> results JSON (docs/results-format.md)
// ============================================================================

namespace json_detail {

using json = nlohmann::ordered_json;

/// Finite-or-null (JSON has no infinities): margins that do not exist are null.
inline json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
inline json opt_or_null(const std::optional<double>& x) { return x ? num_or_null(*x) : json(nullptr); }

inline json fit_json(const analysis::FitSummary& f) {
  const rfa::FitResult<double>& r = f.result;
  json roots = json::array();
  for (Eigen::Index i = 0; i < r.lag_roots.size(); ++i) roots.push_back(r.lag_roots(i));
  json out = {{"method", f.method},
              {"status", ase::to_string(r.status)},
              {"aero_states", r.aero_states()},
              {"lag_roots", roots},
              {"fit_error", r.relative_error},
              {"error", r.error},
              {"error_h", r.error_h},
              {"iterations", r.iterations},
              {"steady_match", f.steady_match},
              {"optimized_roots", f.optimized_roots}};
  if (r.steady_k > 0) out["steady_k"] = r.steady_k;
  if (!r.message.empty()) out["message"] = r.message;
  return out;
}

/// The crossings of a sweep; with `cmp` each is marked spurious or not.
inline json crossings_json(const flutter::FlutterSweep& s, const std::vector<analysis::CrossingComparison>* cmp = nullptr) {
  json a = json::array();
  for (size_t i = 0; i < s.crossings.size(); ++i) {
    const flutter::Crossing& c = s.crossings[i];
    a.push_back({{"velocity", c.speed()},
                 {"frequency", c.omega()},
                 {"branch", c.branch},
                 {"kind", flutter::to_string(c.kind)},
                 {"onset", c.onset},
                 {"loop", flutter::to_string(c.loop)},
                 {"refined", c.refine_status == Status::ok},
                 {"velocity_interpolated", c.velocity},
                 {"frequency_interpolated", c.frequency}});
    if (cmp && i < cmp->size()) a.back()["spurious"] = (*cmp)[i].spurious;
  }
  return a;
}

/// "unstable_at_first_velocity" of a sweep: its unstable branches (`key` "branch", state
/// space) or modes ("mode", p-k) at the first velocity.
inline json initial_instability_json(const flutter::InitialInstability& u, const char* key, const char* list) {
  json b = json::array();
  for (size_t i = 0; i < u.branches.size(); ++i)
    b.push_back({{key, u.branches[i]},
                 {"real_part", u.roots[i].real()},
                 {"frequency", std::abs(u.roots[i].imag())},
                 {"stable_from", u.stable_from[i] > 0 ? json(u.stable_from[i]) : json(nullptr)}});
  return {{"velocity", u.velocity}, {"until", u.to_end ? json(nullptr) : json(u.until)}, {list, b}};
}

inline json loop_json(const analysis::LoopFlutter& l) {
  const flutter::InitialInstability& u = l.initial;
  json j = {{"status", ase::to_string(l.status)},
            {"first_flutter_velocity", opt_or_null(l.first_flutter_velocity)},
            {"points", l.sweep.conditions.size()}};
  if (!l.message.empty()) j["message"] = l.message;
  if (u.unstable) j["unstable_at_first_velocity"] = initial_instability_json(u, "branch", "branches");
  return j;
}

inline json complex_json(std::complex<double> z) { return json::array({z.real(), z.imag()}); }

/// The root-locus comparison of the validated fit: the rule, per mode the worst error, the
/// spurious unstable roots, and every matched pair.
inline json root_comparison_json(const analysis::RootLocusComparison& c) {
  json j = {{"compared", c.compared},
            {"within", c.within},
            {"worst_excess", c.worst_excess},
            {"fit_pk_roots", c.fit_pk_roots}};
  if (!c.note.empty()) j["note"] = c.note;
  json modes = json::array();
  for (const analysis::ModeRootError& m : c.modes) {
    modes.push_back({{"mode", m.mode},
                     {"worst_error", num_or_null(m.worst_error)},
                     {"worst_excess", num_or_null(m.worst_excess)},
                     {"velocity", m.velocity},
                     {"pk", complex_json(m.pk)},
                     {"state_space", complex_json(m.state_space)},
                     {"rule", to_string(m.rule)},
                     {"error", num_or_null(m.error)},
                     {"tolerance", num_or_null(m.tolerance)},
                     {"by_fit", m.by_fit},
                     {"extrapolated", m.extrapolated},
                     {"within", m.within}});
    // p-k on the fit's Q~(ik) at the worst point (analysis::RootMatch::by_fit)
    if (m.by_fit) {
      modes.back()["pk_fit"] = complex_json(m.pk_fit);
      modes.back()["fit_error"] = num_or_null(m.fit_error);
      modes.back()["pk_error"] = num_or_null(m.pk_error);
    }
  }
  j["modes"] = modes;
  json sp = json::array();
  for (const analysis::SpuriousRoot& x : c.spurious)
    sp.push_back({{"velocity", x.velocity}, {"branch", x.branch}, {"root", complex_json(x.root)}});
  j["spurious_unstable_roots"] = sp;
  json mt = json::array();
  for (const analysis::RootMatch& x : c.matches) {
    mt.push_back({{"mode", x.mode},
                  {"second", x.second},
                  {"velocity", x.velocity},
                  {"pk", complex_json(x.pk)},
                  {"state_space", complex_json(x.state_space)},
                  {"branch", x.branch},
                  {"error", num_or_null(x.error)},
                  {"tolerance", x.tolerance},
                  {"rule", to_string(x.rule)},
                  {"by_fit", x.by_fit},
                  {"within", x.within}});
    // p-k on the fit's Q~(ik), where it was solved (analysis::RootMatch::by_fit)
    if (x.by_fit) {
      mt.back()["pk_fit"] = complex_json(x.pk_fit);
      mt.back()["fit_error"] = num_or_null(x.fit_error);
      mt.back()["pk_error"] = num_or_null(x.pk_error);
    }
    if (x.pk_fit_failed) mt.back()["pk_fit_failed"] = true;
  }
  j["matches"] = mt;
  return j;
}

/// Root loci of a state-space sweep: per point V and every root (Re, Im) by branch.
inline json state_space_loci_json(const flutter::FlutterSweep& s) {
  json pts = json::array();
  for (Eigen::Index k = 0; k < s.roots.cols(); ++k) {
    json roots = json::array();
    for (Eigen::Index i = 0; i < s.roots.rows(); ++i) roots.push_back(complex_json(s.roots(i, k)));
    pts.push_back({{"velocity", s.conditions[size_t(k)].velocity}, {"roots", roots}});
  }
  return pts;
}

/// p-k roots per mode and velocity, as NASTRAN's FLUTTER SUMMARY prints them: k, V, the
/// structural damping g = 2 Re λ / |Im λ| (null for real roots), f = |Im λ| / 2π (Hz), λ;
/// where the mode's pair has split on the real axis also its second real root.
inline json pk_loci_json(const flutter::PkSweep& pk) {
  json modes = json::array();
  for (Eigen::Index j = 0; j < pk.roots.rows(); ++j) {
    json pts = json::array();
    for (Eigen::Index k = 0; k < pk.roots.cols(); ++k) {
      const std::complex<double> l = pk.roots(j, k);
      pts.push_back({{"velocity", pk.conditions[size_t(k)].velocity},
                     {"k", pk.k(j, k)},
                     {"g", l.imag() != 0.0 ? json(2 * l.real() / std::abs(l.imag())) : json(nullptr)},
                     {"frequency_hz", std::abs(l.imag()) / (2 * 3.14159265358979323846)},
                     {"root", complex_json(l)}});
      // the second real root of the mode's pair (flutter::PkSweep::second_roots)
      if (std::isfinite(pk.second_root(j, k))) pts.back()["second_root"] = pk.second_root(j, k);
    }
    modes.push_back({{"mode", j}, {"points", pts}});
  }
  return modes;
}

inline json validation_json(const analysis::ValidatedFlutterResult& r, const analysis::FlutterValidation& v) {
  const rfa::FitResult<double>& fr = r.fit;
  json roots = json::array();
  for (Eigen::Index i = 0; i < fr.lag_roots.size(); ++i) roots.push_back(fr.lag_roots(i));
  json j = {{"method", "state space checked against p-k on the same tabulated data, fit adapted "
                       "(analysis/validated_flutter.hpp)"},
            {"status", ase::to_string(r.status)},
            {"validated", r.validated},
            {"message", r.message},
            {"speed_tolerance", v.speed_tolerance},
            {"frequency_tolerance", v.frequency_tolerance},
            {"lag_range", {v.min_lags, v.max_lags}},
            {"first_flutter_velocity", r.first >= 0 ? json(r.flutter_speed) : json(nullptr)},
            {"first_flutter_frequency", r.first >= 0 ? json(r.flutter_frequency) : json(nullptr)},
            {"pk_first_flutter_velocity", r.pk_flutter_speed > 0 ? json(r.pk_flutter_speed) : json(nullptr)},
            {"pk_first_flutter_frequency", r.pk_flutter_speed > 0 ? json(r.pk_flutter_frequency) : json(nullptr)},
            {"pk_flutter_k", r.pk_flutter_k > 0 ? json(r.pk_flutter_k) : json(nullptr)},
            {"speed_difference", num_or_null(r.speed_difference)},
            {"frequency_difference", num_or_null(r.frequency_difference)}};
  // the attempt whose fit is the answer (with a band: the validated fit nearest it)
  const analysis::FitAttempt* used =
      r.validated && r.attempt >= 0 && r.attempt < Eigen::Index(r.attempts.size()) ? &r.attempts[std::size_t(r.attempt)] : nullptr;
  j["fit"] = {{"method", "minimum_state"},
              {"status", ase::to_string(fr.status)},
              {"aero_states", fr.aero_states()},
              {"lag_roots", roots},
              {"fit_error", fr.relative_error},
              {"weighting", used ? used->weighting : std::string("best attempt")},
              {"optimized_roots", used ? used->optimized_roots : false},
              {"matched_at_flutter_k", v.match_at_flutter && r.pk_flutter_k > 0},
              {"design_velocity", r.design_velocity > 0 ? json(r.design_velocity) : json(nullptr)}};
  json cmp = json::array();
  for (const analysis::CrossingComparison& x : r.comparison) {
    json c = {{"velocity", x.state_space.speed()},
              {"frequency", x.state_space.omega()},
              {"kind", flutter::to_string(x.state_space.kind)},
              {"onset", x.state_space.onset},
              {"branch", x.state_space.branch},
              {"matched", x.matched},
              {"spurious", x.spurious}};
    if (x.matched) {
      c["pk_velocity"] = x.pk_speed;
      c["pk_frequency"] = x.pk_frequency;
      c["speed_difference"] = x.speed_difference;
      c["frequency_difference"] = x.frequency_difference;
    }
    cmp.push_back(c);
  }
  j["crossings"] = cmp;
  json missed = json::array();
  for (Eigen::Index i : r.pk_missed) {
    const flutter::Crossing& c = r.pk.crossings[size_t(i)];
    missed.push_back(
        {{"velocity", c.speed()}, {"frequency", c.omega()}, {"kind", flutter::to_string(c.kind)}, {"onset", c.onset}});
  }
  j["pk_without_state_space_counterpart"] = missed;
  json at = json::array();
  for (const analysis::FitAttempt& a : r.attempts) {
    json x = {{"lags", a.lags},
              {"weighting", a.weighting},
              {"optimized_roots", a.optimized_roots},
              {"fit_status", ase::to_string(a.fit_status)},
              {"fit_error", a.fit_error},
              {"speed_difference", num_or_null(a.speed_difference)},
              {"frequency_difference", num_or_null(a.frequency_difference)},
              {"spurious_onsets", a.spurious},
              {"unstable_at_start", a.unstable_at_start},
              {"root_excess", num_or_null(a.root_excess)},
              {"modes_outside_root_tolerance", a.modes_outside},
              {"spurious_unstable_roots", a.spurious_roots},
              {"band_error", num_or_null(a.band_error)},
              {"supplied", a.supplied},
              {"swept", a.swept},
              {"accepted", a.accepted}};
    if (!a.note.empty()) x["note"] = a.note;
    at.push_back(x);
  }
  j["attempts"] = at;
  j["root_loci"] = root_comparison_json(r.roots);
  return j;
}

inline json pk_json(const analysis::PkResult& r) {
  const flutter::PkSweep& pk = r.sweep;
  json out = {{"method", "p-k on the tabulated Q_hh(ik), cubic spline in k (flutter/pk.hpp)"},
              {"loop", "open"},
              {"status", ase::to_string(r.status)}};
  if (!r.message.empty()) out["message"] = r.message;
  if (r.initial.unstable) out["unstable_at_first_velocity"] = initial_instability_json(r.initial, "mode", "modes");
  json cr = json::array();
  for (const flutter::Crossing& c : pk.crossings)
    cr.push_back({{"velocity", c.speed()},
                  {"frequency", c.omega()},
                  {"mode", c.branch},
                  {"kind", flutter::to_string(c.kind)},
                  {"onset", c.onset},
                  {"refined", c.refine_status == Status::ok}});
  out["crossings"] = cr;
  const Eigen::Index j = pk.first(flutter::CrossingKind::flutter);
  out["first_flutter_velocity"] = j < 0 ? json(nullptr) : json(pk.crossings[size_t(j)].speed());
  out["first_flutter_frequency"] = j < 0 ? json(nullptr) : json(pk.crossings[size_t(j)].omega());
  out["extrapolated"] = pk.any_extrapolated();
  if (!pk.warnings.empty()) out["warnings"] = pk.warnings;
  if (r.comparison) {
    const analysis::PkComparison& c = *r.comparison;
    out["comparison"] = {{"velocity_state_space", c.velocity_state_space},
                         {"velocity_pk", c.velocity_pk},
                         {"relative_difference", c.relative_difference},
                         {"frequency_state_space", c.frequency_state_space},
                         {"frequency_pk", c.frequency_pk},
                         {"frequency_relative_difference", c.frequency_relative_difference}};
  } else {
    out["comparison"] = nullptr;
  }
  return out;
}

inline json flutter_json(const analysis::FlutterResult& f) {
  json fl;
  json all = crossings_json(f.open_loop.sweep, f.validation ? &f.validation->comparison : nullptr);
  if (f.closed_loop)
    for (const json& c : crossings_json(f.closed_loop->sweep)) all.push_back(c);
  fl["crossings"] = all;
  fl["open_loop"] = loop_json(f.open_loop);
  if (f.closed_loop) fl["closed_loop"] = loop_json(*f.closed_loop);
  if (f.validation) {
    fl["validation"] = validation_json(*f.validation, f.validation_spec);
  } else {
    fl["validation"] = {{"status", "off"},
                        {"validated", false},
                        {"message", "flutter.validation is off: the state-space answer is not checked against p-k"}};
  }
  fl["pk"] = pk_json(f.pk);
  fl["pk"]["roots"] = pk_loci_json(f.pk.sweep);
  fl["open_loop"]["root_loci"] = state_space_loci_json(f.open_loop.sweep);
  if (f.closed_loop) fl["closed_loop"]["root_loci"] = state_space_loci_json(f.closed_loop->sweep);
  if (f.reference_speed > 0) fl["reference_speed"] = f.reference_speed;
  if (f.requirement) {
    const analysis::RequirementResult& r = *f.requirement;
    fl["requirement"] = {{"required_velocity", r.required_velocity},
                         {"loop", r.closed ? "closed" : "open"},
                         {"met", r.met ? json(*r.met) : json(nullptr)}};
    if (!r.status.empty()) fl["requirement"]["status"] = r.status;
    if (r.covered_velocity_range)
      fl["requirement"]["covered_velocity_range"] = {r.covered_velocity_range->first, r.covered_velocity_range->second};
    if (!r.message.empty()) fl["requirement"]["message"] = r.message;
    if (r.unstable_velocity_range)
      fl["requirement"]["unstable_velocity_range"] = {
          r.unstable_velocity_range->first,
          r.unstable_velocity_range->second ? json(*r.unstable_velocity_range->second) : json(nullptr)};
  }
  if (!f.sensitivities.empty()) {
    json sens = json::array();
    for (const analysis::FlutterSensitivity& s : f.sensitivities) {
      json one = {{"design_variable", s.design_variable}, {"value", s.value}, {"step", s.step}, {"method", s.method}};
      one["d_open_loop_flutter_velocity"] = opt_or_null(s.d_open_loop);
      if (s.has_closed_loop) one["d_closed_loop_flutter_velocity"] = opt_or_null(s.d_closed_loop);
      json an = {{"method", "analytic: -Re(dlambda/dv) / Re(dlambda/dV) at the onset root, Eqs. 4.36, 4.34, 5.18"},
                 {"d_open_loop_flutter_velocity", opt_or_null(s.d_open_loop_analytic)}};
      if (s.has_closed_loop) an["d_closed_loop_flutter_velocity"] = opt_or_null(s.d_closed_loop_analytic);
      one["analytic"] = an;
      sens.push_back(one);
    }
    fl["sensitivities"] = sens;
  }
  return fl;
}

inline json sigma_json(const margins::SigmaMinimum& x) {
  json o = {{"sigma_min", num_or_null(x.sigma)}, {"omega", num_or_null(x.omega)}};
  if (std::isinf(x.omega)) o["at_infinity"] = true;
  if (x.status != Status::ok) o["status"] = ase::to_string(x.status);
  return o;
}
inline json guaranteed_json(const margins::GuaranteedMargins& g) {
  return json{{"gain_margin_db", {{"upper", num_or_null(g.gm_upper_db)}, {"lower", num_or_null(g.gm_lower_db)}}},
              {"phase_margin_deg", num_or_null(g.pm_deg)}};
}
inline json point_json(const margins::MimoPointMargins& p) {
  return json{{"return_difference", sigma_json(p.return_difference)},
              {"inverse_return_difference", sigma_json(p.inverse_return_difference)},
              {"guaranteed", guaranteed_json(p.combined)},
              {"guaranteed_from_return_difference", guaranteed_json(p.from_return_difference)},
              {"guaranteed_from_inverse_return_difference", guaranteed_json(p.from_inverse_return_difference)}};
}

inline json margin_json(const analysis::MarginResult& mr) {
  const margins::Request& r = mr.request;
  if (mr.mimo) {
    const margins::MimoMargins& mm = *mr.mimo;
    json one = {{"type", "mimo"},
                {"velocity", r.velocity},
                {"status", ase::to_string(mm.status)},
                {"method", "singular values of I - L and I - L^-1 (Eqs. 6.36-6.37, margins/mimo.hpp)"},
                {"closed_loop_abscissa", mm.closed_loop_abscissa}};
    if (mm.status == Status::ok) {
      one["input"] = point_json(mm.input);
      one["output"] = point_json(mm.output);
    }
    if (!mm.message.empty()) one["message"] = mm.message;
    return one;
  }
  const margins::SisoMargins<double>& m = *mr.siso;
  json cr = json::array();
  // a phase crossover is a gain margin only where T > 0 (positive feedback, critical
  // point +1, Eq. 6.10); where T < 0 no real gain factor reaches +1, so no dB value
  for (const auto& pc : m.phase_crossovers) {
    json one = {{"type", "phase"},
                {"omega", num_or_null(pc.omega)},
                {"value", pc.value},
                {"margin", pc.positive()},
                {"gain_margin_db", pc.positive() ? num_or_null(pc.gain_margin_db) : json(nullptr)}};
    if (pc.at_zero) one["at_zero"] = true;
    if (pc.at_infinity) one["at_infinity"] = true;
    if (pc.status != Status::ok) one["status"] = ase::to_string(pc.status);
    cr.push_back(one);
  }
  for (const auto& gc : m.gain_crossovers) {
    json one = {{"type", "gain"}, {"omega", num_or_null(gc.omega)}, {"phase_deg", num_or_null(gc.phase_deg)}};
    if (gc.at_zero) one["at_zero"] = true;
    if (gc.at_infinity) one["at_infinity"] = true;
    if (gc.status != Status::ok) one["status"] = ase::to_string(gc.status);
    cr.push_back(one);
  }
  json one = {{"type", "siso"},
              {"gain", {r.i, r.j}},
              {"velocity", r.velocity},
              {"status", ase::to_string(m.status)},
              {"gain_margin_db",
               {{"upper", num_or_null(m.gm_upper_db)},
                {"lower", num_or_null(m.gm_lower_db)},
                {"upper_crossing", m.gm_upper_index < 0 ? json(nullptr) : json(m.gm_upper_index)},
                {"lower_crossing", m.gm_lower_index < 0 ? json(nullptr) : json(m.gm_lower_index)}}},
              {"phase_margin_deg", {{"upper", num_or_null(m.pm_upper_deg)}, {"lower", num_or_null(m.pm_lower_deg)}}},
              {"closed_loop_abscissa", m.closed_loop_abscissa},
              {"crossings", cr}};
  if (!m.message.empty()) one["message"] = m.message;
  return one;
}

inline json gust_json(const analysis::GustResult& g) {
  const bool dryden = g.filter == gust::FilterKind::dryden;
  json out = json::object();
  out["status"] = ase::to_string(g.status);
  out["fit"] = g.fit;  // "rfa": the model's own fit (docs/gust.md, "Which fit")
  out["velocity"] = g.velocity;
  out["model"] = dryden ? "dryden" : "von_karman";
  out["filter"] = dryden ? "dryden (Eq. 7.17, 3 states)" : "von_karman_4 (Eq. 7.19, 5 states)";
  out["sigma"] = g.params.sigma;
  out["scale_length"] = g.params.scale_length;
  out["lowpass"] = g.params.lowpass;
  out["lowpass_source"] = g.lowpass_from_problem ? "model" : "default: 10 x highest natural frequency";
  out["loop"] = g.closed ? "closed" : "open";
  if (!g.message.empty()) out["message"] = g.message;
  out["max_real_eigenvalue"] = opt_or_null(g.max_real_eigenvalue);
  if (g.status != Status::ok) {
    out["lyapunov_residual"] = nullptr;
    out["outputs"] = json::array();
    return out;
  }
  out["lyapunov_residual"] = g.lyapunov_residual ? json(*g.lyapunov_residual) : json(nullptr);
  out["states"] = g.states;
  out["rigid_body_modes"] = g.rigid_body_modes;
  out["slowest_root"] = g.slowest_root;
  if (g.reduced)
    out["rigid_body_reduction"] = {{"equations", "7.23-7.24"},
                                   {"deleted_states", g.deleted_states},
                                   {"zero_root_eliminated", g.zero_root_eliminated},
                                   {"zero_root", g.zero_root},
                                   {"full_states", g.full_states}};
  json outs = json::array();
  for (Eigen::Index i = 0; i < g.rms.size(); ++i) outs.push_back({{"name", g.names[size_t(i)]}, {"rms", g.rms(i)}});
  out["outputs"] = outs;
  if (!g.sensitivities.empty()) {
    json sens = json::array();
    for (const analysis::GustSensitivityResult& s : g.sensitivities) {
      json one = {{"design_variable", s.design_variable},
                  {"method", "analytic (Eqs. 4.36, 7.29-7.30)"},
                  {"status", ase::to_string(s.status)}};
      json an = json::array();
      for (const std::optional<double>& x : s.d_rms) an.push_back(opt_or_null(x));
      one["d_rms"] = an;
      if (s.checked)
        one["check"] = {{"method", "central difference over the pipeline"},
                        {"step", s.step},
                        {"d_rms", s.d_rms_difference},
                        {"max_relative_difference", s.max_relative_difference},
                        {"status", ase::to_string(s.check_status)}};
      if (s.checked && !s.check_message.empty()) one["check"]["message"] = s.check_message;
      sens.push_back(one);
    }
    out["sensitivities"] = sens;
  }
  return out;
}

}  // namespace json_detail

ASE_INLINE nlohmann::ordered_json to_json(const analysis::AnalysisResult& r) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["rfa"] = json_detail::fit_json(r.fit);
  j["state_space_model"] = {{"status", ase::to_string(r.model.status)},
                {"validated", r.model.validated},
                {"source", r.model.source},
                {"aero_states", r.model.fit.aero_states()},
                {"fit_error", r.model.fit.relative_error},
                {"message", r.model.message}};
  {
    nlohmann::ordered_json w = nlohmann::ordered_json::array();
    for (const analysis::Finding& f : r.findings)
      if (f.kind == analysis::Finding::Kind::warning) w.push_back(f.text);
    if (!w.empty()) j["warnings"] = w;
  }
  if (r.flutter) j["flutter"] = json_detail::flutter_json(*r.flutter);
  if (r.has_margins) {
    nlohmann::ordered_json ms = nlohmann::ordered_json::array();
    for (const analysis::MarginResult& m : r.margins) ms.push_back(json_detail::margin_json(m));
    j["margins"] = ms;
  }
  if (r.gust) j["gust"] = json_detail::gust_json(*r.gust);
  return j;
}

ASE_INLINE nlohmann::ordered_json results_document(const analysis::AnalysisResult& r, const RunInfo& run) {
  using json = nlohmann::ordered_json;
  json results;
  results["format"] = "ase-results-1";
  results["ase_version"] = ase::version();
  results["model"] = run.model;
  results["command"] = run.command;
  results["sizes"] = {{"nh", r.nh}, {"nc", r.nc}, {"ng", r.ng}, {"nl", r.nl}, {"k", r.k}};
  // the reader's warnings, then the analyses' (findings of kind warning)
  json warnings = json::array();
  for (const std::string& w : run.warnings) warnings.push_back(w);
  if (!r.findings.empty())
    for (const analysis::Finding& f : r.findings)
      if (f.kind == analysis::Finding::Kind::warning) warnings.push_back(f.text);
  if (!warnings.empty()) results["warnings"] = warnings;
  const json analyses = to_json(r);  // named: a temporary would die before the loop body
  for (const auto& item : analyses.items())
    if (item.key() != "warnings") results[item.key()] = item.value();
  if (!run.state_space.is_null()) results["state_space"] = run.state_space;
  results["plots"] = run.plots;
  results["exit_code"] = run.exit_code;
  if (!run.exit_reasons.empty()) results["exit_reasons"] = run.exit_reasons;
  return results;
}

ASE_INLINE nlohmann::ordered_json state_space_json(const analysis::VehicleExport& e, double V, double density, double semichord) {
  using json = nlohmann::ordered_json;
  auto matrix = [](const Eigen::MatrixXd& m) {
    json a = json::array();
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      json row = json::array();
      for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
      a.push_back(row);
    }
    return a;
  };
  const statespace::StateSpace<double>& v = e.vehicle;
  return json{{"format", "ase-state-space-1"}, {"velocity", V},
              {"density", density},          {"semichord", semichord},
              {"A", matrix(v.A)},            {"B", matrix(v.B)},
              {"C", matrix(v.C)},            {"D", matrix(v.D)},
              {"state_names", v.state_names}, {"input_names", v.input_names},
              {"output_names", e.output_names}, {"feedback_outputs", e.feedback_outputs},
              {"load_outputs", e.load_outputs}};
}

}  // namespace ase::io
