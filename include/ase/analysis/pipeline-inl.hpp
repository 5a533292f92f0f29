#pragma once
/// \file pipeline-inl.hpp
/// \brief Definitions of <ase/analysis/pipeline.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/analysis/pipeline.hpp"

namespace ase::analysis::detail {

ASE_INLINE void check_problem(const Problem& p, const AnalysisOptions& o) {
  constexpr const char* where = "ase::analysis::analyze";
  ASE_THROW_UNLESS(o.threads >= 1, where << ": argument 'options.threads' must be >= 1; found " << o.threads);
  ASE_THROW_UNLESS(o.max_sweep_gib > 0, where << ": argument 'options.max_sweep_gib' must be positive; found "
                                              << o.max_sweep_gib);
  const Eigen::Index nh = p.structure.Mhh.rows();
  ASE_THROW_UNLESS(nh > 0, where << ": argument 'problem.structure.Mhh' must be a non-empty square matrix; found "
                                 << p.structure.Mhh.rows() << " x " << p.structure.Mhh.cols());
  ASE_THROW_UNLESS(p.table.size() > 0 && p.table.nh == nh,
                   where << ": argument 'problem.table' must hold Q(ik) for the " << nh
                         << " structural modes; found " << p.table.size() << " reduced frequencies, nh = "
                         << p.table.nh);
  ASE_THROW_UNLESS(p.velocities.size() >= 1,
                   where << ": argument 'problem.velocities' must hold at least one velocity; found none");
  ASE_THROW_UNLESS(p.density > 0, where << ": argument 'problem.density' must be positive; found " << p.density);
  ASE_THROW_UNLESS(p.n_dev >= 1, where << ": argument 'problem.n_dev' must be >= 1; found " << p.n_dev);
  if (p.gains.size() > 0) {
    ASE_THROW_UNLESS(p.gains.rows() == Eigen::Index(p.actuators.size()),
                     where << ": argument 'problem.gains' must have one row per actuator (" << p.actuators.size()
                           << "); found " << p.gains.rows());
  }
  (void)control_wiring(p);  // the control elements: shapes, the sensors they read
  for (size_t i = 0; i < p.design_variables.size(); ++i) {
    const DesignVariable& d = p.design_variables[i];
    for (const MatrixXd* m : {&d.dK, &d.dM, &d.dB})
      ASE_THROW_UNLESS(m->size() == 0 || (m->rows() == nh && m->cols() == nh),
                       where << ": argument 'problem.design_variables[" << i << "]' ('" << d.name
                             << "') must have nh x nh (" << nh << " x " << nh << ") matrices; found "
                             << m->rows() << " x " << m->cols());
    // the central-difference step: the perturbation h max|dX| / max|X| it makes in the
    // structure must lie in [1e-10, 0.25] (below, the differences are round-off; above,
    // they are not derivatives)
    const double h = d.difference_step();
    ASE_THROW_UNLESS(std::isfinite(h) && h > 0, where << ": argument 'problem.design_variables[" << i << "].step' ('"
                                                      << d.name << "') must be positive and finite; found " << h);
    const double ks = p.structure.Khh.size() ? p.structure.Khh.cwiseAbs().maxCoeff() : 0.0;
    const double ms = p.structure.Mhh.size() ? p.structure.Mhh.cwiseAbs().maxCoeff() : 0.0;
    const double bs = std::max(p.structure.Bhh.size() ? p.structure.Bhh.cwiseAbs().maxCoeff() : 0.0, std::sqrt(ks * ms));
    double rel = -1.0;
    const std::pair<const MatrixXd*, double> parts[] = {{&d.dK, ks}, {&d.dM, ms}, {&d.dB, bs}};
    for (const auto& part : parts)
      if (part.first->size() && part.second > 0 && part.first->cwiseAbs().maxCoeff() > 0)
        rel = std::max(rel, h * part.first->cwiseAbs().maxCoeff() / part.second);
    ASE_THROW_UNLESS(rel < 0 || (rel >= 1e-10 && rel <= 0.25),
                     where << ": argument 'problem.design_variables[" << i << "].step' ('" << d.name << "') = "
                           << h << (d.step > 0 ? "" : " (the default 1e-3 max(1, |value|))")
                           << " perturbs the structure by " << rel
                           << " (h max|dX| / max|X|); expected between 1e-10 and 0.25, where central differences "
                              "are derivatives");
  }
}

ASE_INLINE SweepPair sweeps(const Problem& p, const rfa::FitResult<double>& fit, const modal::GeneralizedMatrices<double>& g,
                 const AnalysisOptions& opt, const ProgressCallback& progress, const std::string& tag,
                 bool closed_only) {
  SweepPair out;
  flutter::SweepCase sc = sweep_case(p);
  flutter::SweepOptions so;
  so.threads = opt.threads;
  const long points = long(flutter::sweep_velocities(sc.velocities, sc.n_dev).size());
  const FlightCondition c0 = condition(p, sc.velocities(0));
  if (!closed_only) {
    check_sweep_memory(points, plant_at(p, g, fit, c0).ss.A.rows(), opt.max_sweep_gib, "open-loop");
    Stage bar(progress, "flutter open loop" + tag, points);
    sc.loop = flutter::Loop::open;
    out.open = flutter::flutter_sweep(
        [&](const FlightCondition& fc) {
          bar.tick();
          return MatrixXd(plant_at(p, g, fit, fc).ss.A);
        },
        sc, so);
  }
  if (p.gains.size() > 0) {
    const Eigen::Index nc = Eigen::Index(p.actuators.size());
    check_sweep_memory(points, vehicle_at(p, g, fit, c0).A.rows(), opt.max_sweep_gib, "closed-loop");
    Stage bar(progress, "flutter closed loop" + tag, points);
    out.closed = closed_loop_sweep([&](const FlightCondition& fc) { return vehicle_at(p, g, fit, fc); }, p.gains, nc,
                                   sc, [&](double V) { return condition(p, V); }, [&] { bar.tick(); }, so);
    out.has_closed = true;
  }
  return out;
}

}  // namespace ase::analysis::detail

namespace ase::analysis::detail {

ASE_INLINE FitSummary fit_stage(const Problem& p, const ProgressCallback& progress) {
  Stage bar(progress, std::string("fitting the aerodynamics (") + p.fit.method.name() + ")");
  FitSummary f;
  f.method = p.fit.method.name();
  f.steady_match = p.fit.steady_match;
  f.optimized_roots = p.fit.optimize_roots;
  f.result = fit_problem(p, [&bar](int, double) { bar.tick(); });
  f.status = f.result.status;
  f.message = f.result.message;
  bar.done(std::to_string(f.result.iterations) + " iterations, error " + number(f.result.relative_error));
  return f;
}

ASE_INLINE std::optional<ValidatedFlutterResult> model_stage(const Problem& p, const AnalysisOptions& opt,
                                                           const ProgressCallback& progress, AnalysisResult& res) {
  std::vector<Finding>& findings = res.findings;
  const bool validate = p.validation.enabled;
  const bool wants_model = detail::wants_model(p, opt);
  std::optional<ValidatedFlutterResult> validation;
  if (validate && wants_model) {
    // the "rfa" fit is the first candidate; its status is then only a warning: the model is
    // the fit that passes the validation
    if (res.fit.status != Status::ok)
      findings.push_back({Finding::Kind::warning, res.fit.status,
                          status_text("rfa", res.fit.status, res.fit.message) +
                              " (the model is the validated fit, see model)"});
    const flutter::SweepCase sc = sweep_case(p);
    check_sweep_memory(long(flutter::sweep_velocities(sc.velocities, sc.n_dev).size()),
                               2 * p.table.nh + std::max<Eigen::Index>(p.validation.max_lags, res.fit.result.aero_states()),
                               opt.max_sweep_gib, "open-loop");
    Stage bar(progress, "model: p-k and the validated state space");
    ValidatedFlutterOptions vo = validation_options(p, opt.threads);
    if (res.fit.status == Status::ok || res.fit.status == Status::not_converged) vo.candidates.push_back(res.fit.result);
    vo.band_k_max = analysis_band(p, opt);
    // p-k steps on the progress line: a step per velocity, a note (a line of its own off a
    // terminal, so a log gets one line, not one per velocity) when p-k is done
    vo.pk.on_progress = [&bar](long done, long total) {
      if (done < total)
        bar.tick();
      else
        bar.tick("p-k: " + std::to_string(total) + " velocities");
    };
    vo.on_attempt = [&bar](const FitAttempt& a) {  // each attempt on the progress line
      std::ostringstream os;
      os << "attempt: " << (a.supplied ? "the model's rfa fit, " : "") << a.lags << " lags, "
         << a.weighting << (a.optimized_roots ? ", optimized roots" : "") << ": "
         << (a.accepted ? "accepted" : a.note.empty() ? std::string("rejected") : a.note);
      bar.tick(os.str());
    };
    validation = validated_flutter(p.structure, p.table, sc, vo);
    ModelSummary& m = res.model;
    // no attempt could be fitted at all: the "rfa" fit stays the model, not validated
    m.fit = validation->attempts.empty() || validation->fit.approximation.A0.size() == 0 ? res.fit.result
                                                                                        : validation->fit;
    m.validated = validation->validated;
    m.status = validation->validated ? Status::ok : Status::not_converged;
    m.source = "validation";
    for (const FitAttempt& a : validation->attempts)
      if (a.accepted && a.supplied) m.source = "rfa";
    m.message = validation->message;
    bar.done(validation->validated ? "validated, " + std::to_string(validation->aero_states()) + " aerodynamic states"
                                   : "not validated (" + std::string(to_string(validation->status)) + ")");
    if (m.validated && !validation->band_met)
      findings.push_back({Finding::Kind::warning, Status::ok,
                          "model: validated against p-k, but in the band of the margin and gust analyses "
                          "it reproduces Q(ik) less well than flutter.validation asks (see flutter.validation)"});
    if (!m.validated)
      findings.push_back({Finding::Kind::numerical, validation->status,
                          std::string("flutter.validation: status ") + to_string(validation->status) + ": " +
                              validation->message + " (this best attempt is the model of every analysis)"});
  } else {
    res.model.fit = res.fit.result;
    res.model.status = res.fit.status;
    res.model.message = validate ? "no analysis needs the model" : "flutter.validation is off: the \"rfa\" fit, not checked against p-k";
    if (res.fit.status != Status::ok)
      findings.push_back({Finding::Kind::numerical, res.fit.status, status_text("rfa", res.fit.status, res.fit.message)});
  }
  return validation;
}

ASE_INLINE FlutterResult flutter_stage(const Problem& p, const AnalysisOptions& opt, const ProgressCallback& progress,
                                     const rfa::FitResult<double>& fit, std::optional<ValidatedFlutterResult> validation,
                                     std::vector<Finding>& findings) {
  FlutterResult fl;
  fl.validation_spec = p.validation;
  fl.reference_speed = p.reference_speed;
  const rfa::FitResult<double>* ff = &fit;  // the fit the sweeps use: the model's
  SweepPair s;
  if (validation) {
    fl.validation = std::move(*validation);
    s = sweeps(p, *ff, p.structure, opt, progress, "", /*closed_only=*/true);
    s.open = fl.validation->state_space;
  } else {
    s = sweeps(p, fit, p.structure, opt, progress, "");
  }
  // the first flutter onset of the open loop: never a spurious one (validation)
  std::optional<double> vf_open;
  std::optional<double> wf_open;
  if (fl.validation) {
    const ValidatedFlutterResult& vr = *fl.validation;
    if (vr.first >= 0) {
      vf_open = vr.flutter_speed;
      wf_open = vr.flutter_frequency;
    }
  } else {
    vf_open = first_speed(s.open);
    wf_open = first_frequency(s.open);
  }
  fl.open_loop = loop_result(s.open, "open_loop", findings, vf_open, wf_open);
  if (s.has_closed)
    fl.closed_loop = loop_result(s.closed, "closed_loop", findings, first_speed(s.closed),
                                         first_frequency(s.closed));
  if (fl.validation) {
    fl.pk.sweep = fl.validation->pk;  // (a validation that failed is a finding of the model above)
  } else {
    flutter::SweepCase sc = sweep_case(p);
    sc.loop = flutter::Loop::open;
    Stage bar(progress, "p-k open loop", long(flutter::sweep_velocities(sc.velocities, sc.n_dev).size()));
    flutter::PkOptions po;
    po.threads = opt.threads;
    po.on_progress = [&bar](long, long) { bar.tick(); };  // one step per velocity
    fl.pk.sweep = flutter::pk_sweep(p.structure, p.table, sc, po);
  }
  {
    PkResult& pk = fl.pk;
    pk.status = pk.sweep.status;
    pk.message = pk.sweep.message;
    // modes already unstable at the first velocity: as the state-space loops, a status (the
    // first flutter velocity of the crossings is not the first flutter velocity then)
    pk.initial = flutter::initial_instability(pk.sweep);
    if (pk.initial.unstable && (pk.status == Status::ok || pk.status == Status::no_crossing)) {
      pk.status = Status::unstable;
      pk.message = unstable_range_text(pk.initial, "mode") + (pk.message.empty() ? "" : "; " + pk.message);
    }
    // roots beyond the table (extrapolated) are worth knowing; the answers stand
    for (const std::string& w : pk.sweep.warnings) findings.push_back({Finding::Kind::warning, Status::ok, "flutter.pk: " + w});
    const Eigen::Index j = pk.sweep.first(flutter::CrossingKind::flutter);
    if (j >= 0 && vf_open) {
      const double vss = *vf_open, wss = or_nan(wf_open);
      const double vp = pk.sweep.crossings[size_t(j)].speed(), wp = pk.sweep.crossings[size_t(j)].omega();
      pk.comparison = PkComparison{vss, vp, (vss - vp) / vp, wss, wp, wp != 0 ? (wss - wp) / wp : 0.0};
    }
    if (pk.status != Status::ok && pk.status != Status::no_crossing)
      findings.push_back({Finding::Kind::numerical, pk.status, status_text("flutter.pk", pk.status, pk.message)});
  }
  if (p.required_flutter_velocity > 0) {
    const flutter::FlutterSweep& sw = s.has_closed ? s.closed : s.open;
    const double vf = s.has_closed ? or_nan(first_speed(sw)) : or_nan(vf_open);
    const flutter::InitialInstability u = flutter::initial_instability(sw);
    const double vr = p.required_flutter_velocity;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double v_lo = sw.conditions.empty() ? nan : sw.conditions.front().velocity;
    const double v_hi = sw.conditions.empty() ? nan : sw.conditions.back().velocity;
    // met only when the sweep covers it: stable from a first velocity at or below the
    // required one, and either an onset above it or stable up to a velocity at or above it
    const bool unstable_start = u.unstable && u.velocity <= vr;
    const bool onset_below = !unstable_start && !u.unstable && vf <= vr;
    const bool violated = unstable_start || onset_below;
    const bool covered = v_lo <= vr && !u.unstable && (vf > vr || v_hi >= vr);
    // an ill-posed closed loop was not swept: the requirement is undecided, not met
    const bool undecided = sw.status == Status::ill_posed;
    RequirementResult rq;
    rq.required_velocity = vr;
    rq.closed = s.has_closed;
    if (!sw.conditions.empty()) rq.covered_velocity_range = std::make_pair(v_lo, v_hi);
    const std::string loop = std::string(" (") + (s.has_closed ? "closed" : "open") + " loop)";
    std::string why;  // why not verified
    if (undecided) {
      rq.status = "undecided";
      rq.message = "not decided: the closed loop is ill posed";
    } else if (violated) {
      rq.status = "not_met";
      rq.met = false;
    } else if (covered) {
      rq.status = "met";
      rq.met = true;
    } else {
      rq.status = "not_verified";
      why = "the sweep covers " + number(v_lo) + " to " + number(v_hi) +
                   (u.unstable ? ", unstable from its first velocity " + number(u.velocity) +
                                     " (above the required velocity; below it nothing was computed)"
                    : v_lo > vr ? ", stable from its first velocity " + number(v_lo) +
                                      " (above the required velocity; below it nothing was computed)"
                                : ", stable throughout without reaching the required velocity") +
                   "; required " + number(vr) + ": extend flight.velocities";
      rq.message = "not verified: " + why;
    }
    if (unstable_start)
      rq.unstable_velocity_range = std::make_pair(u.velocity, u.to_end ? std::nullopt : std::optional<double>(u.until));
    if (violated && !undecided)
      findings.push_back({Finding::Kind::requirement, Status::unstable,
                          "flutter.requirement: not met" + loop + ": " +
                              (unstable_start ? "unstable from the first velocity " + number(u.velocity)
                                              : "flutter onset at " + number(vf)) +
                              ", required " + number(vr)});
    else if (rq.status == "not_verified")
      findings.push_back({Finding::Kind::requirement, Status::no_crossing, "flutter.requirement: not verified" + loop + ": " + why});
    fl.requirement = rq;
  }
  // sensitivities of the first flutter speed: central differences over the sweeps with the
  // fit held fixed (with validation: the onset of the perturbed model nearest to the
  // validated one, so a spurious onset is never used)
  if (!p.design_variables.empty()) {
    const Eigen::Index nv = Eigen::Index(p.design_variables.size());
    const double wf_closed = s.has_closed ? or_nan(first_frequency(s.closed))
                                          : std::numeric_limits<double>::quiet_NaN();
    const double wfo = or_nan(wf_open);
    auto onset = [&](const flutter::FlutterSweep& sw, bool open, double w0) {
      const double v0 = open ? or_nan(vf_open) : or_nan(first_speed(s.closed));
      if (!std::isfinite(v0)) return std::numeric_limits<double>::quiet_NaN();
      return fl.validation ? nearest_onset_speed(sw, v0, w0) : or_nan(first_speed(sw));
    };
    // the nominal onsets (validated: the first non-spurious one) for the analytic derivative
    const flutter::Crossing* open_onset = nullptr;
    const flutter::Crossing* closed_onset = nullptr;
    if (fl.validation) {
      if (fl.validation->first >= 0) open_onset = &fl.validation->comparison[size_t(fl.validation->first)].state_space;
    } else if (s.open.first(flutter::CrossingKind::flutter) >= 0) {
      open_onset = &s.open.crossings[size_t(s.open.first(flutter::CrossingKind::flutter))];
    }
    if (s.has_closed && s.closed.first(flutter::CrossingKind::flutter) >= 0)
      closed_onset = &s.closed.crossings[size_t(s.closed.first(flutter::CrossingKind::flutter))];
    for (Eigen::Index i = 0; i < nv; ++i) {
      const DesignVariable& d = p.design_variables[size_t(i)];
      const double h = d.difference_step();
      VectorXd e = VectorXd::Zero(nv);
      e(i) = h;
      const SweepPair sp = sweeps(p, *ff, perturbed(p, e), opt, progress, " +" + d.name);
      const SweepPair sm = sweeps(p, *ff, perturbed(p, -e), opt, progress, " -" + d.name);
      FlutterSensitivity one;
      one.design_variable = d.name;
      one.value = d.value;
      one.step = h;
      one.d_open_loop = finite_or_empty((onset(sp.open, true, wfo) - onset(sm.open, true, wfo)) / (2 * h));
      one.has_closed_loop = s.has_closed;
      if (s.has_closed)
        one.d_closed_loop =
            finite_or_empty((onset(sp.closed, false, wf_closed) - onset(sm.closed, false, wf_closed)) / (2 * h));
      if (open_onset) one.d_open_loop_analytic = flutter_speed_derivative(p, *ff, *open_onset, false, d);
      if (closed_onset) one.d_closed_loop_analytic = flutter_speed_derivative(p, *ff, *closed_onset, true, d);
      fl.sensitivities.push_back(one);
    }
  }
  // the status of the flutter result: the first non-ok part (open loop, closed loop, validation, p-k)
  fl.status = Status::ok;
  for (const Finding& x : findings)
    if (x.kind == Finding::Kind::numerical && x.text.rfind("flutter.", 0) == 0) {
      fl.status = x.status;
      fl.message = x.text;
      break;
    }
  return fl;
}

ASE_INLINE std::vector<MarginResult> margin_stage(const Problem& p, const AnalysisOptions& opt,
                                                 const ProgressCallback& progress, const rfa::FitResult<double>& fit,
                                                 std::vector<Finding>& findings) {
  std::vector<MarginResult> out;
  Stage bar(progress, "margins", long(p.margins.size()));
  int idx = 0;
  for (const margins::Request& r : p.margins) {
    const statespace::StateSpace<double> v = vehicle_at(p, p.structure, fit, condition(p, r.velocity));
    const Eigen::Index nc = Eigen::Index(p.actuators.size());
    statespace::StateSpace<double> vu;
    vu.A = v.A;
    vu.B = v.B.leftCols(nc);
    vu.C = v.C;
    vu.D = v.D.leftCols(nc);
    MarginResult mr;
    mr.request = r;
    if (r.mimo) {
      // singular-value margins (6.36)-(6.37) at the plant input and output
      mr.mimo = margins::mimo_margins(vu, p.gains);
      mr.status = mr.mimo->status;
      mr.message = mr.mimo->message;
    } else {
      mr.siso = margins::siso_margins(vu, p.gains, r.i, r.j);
      mr.status = mr.siso->status;
      mr.message = mr.siso->message;
      if (opt.plot_data && mr.status == Status::ok) {
        const margins::OpenLoop<double> ol = margins::open_loop(vu, p.gains, r.i, r.j);
        const margins::SisoResponse resp(ol.A, ol.b, ol.c, double(ol.d));
        mr.nyquist = margins::nyquist(resp, margins::log_grid(1e-3, 1e3, 3000));
      }
    }
    if (mr.status != Status::ok)
      findings.push_back({Finding::Kind::numerical, mr.status,
                          status_text(("margins[" + std::to_string(idx) + "]").c_str(), mr.status, mr.message)});
    out.push_back(std::move(mr));
    ++idx;
    bar.tick();
  }
  bar.done();
  return out;
}

ASE_INLINE GustResult gust_stage(const Problem& p, const AnalysisOptions& opt, const ProgressCallback& progress,
                               const rfa::FitResult<double>& gfit, bool gust_on_rfa, const std::string& source,
                               std::vector<Finding>& findings) {
  Stage bar(progress, "gust response");
  const GustSetup u = gust_setup(p);
  GustResult g;
  g.velocity = p.gust->velocity;
  g.filter = u.kind;
  g.params = u.params;
  g.lowpass_from_problem = p.gust->lowpass > 0;
  g.closed = p.gains.size() > 0;
  g.rigid_body_modes = rigid_body_mode_count(p.structure);
  g.fit = source;
  if (gust_on_rfa)
    findings.push_back({Finding::Kind::warning, Status::ok,
                        "gust: computed with the model's own rfa fit, not the validated state-space model (the "
                        "gust band reaches beyond what the validation checks; docs/gust.md, \"Which fit\")"});
  const GustEval e = gust_eval(p, gfit, p.structure, u);
  g.status = e.status;
  g.message = e.message;
  g.max_real_eigenvalue = finite_or_empty(e.resp.max_real_eigenvalue);
  g.names = u.names;
  if (e.status != Status::ok) {
    findings.push_back({Finding::Kind::numerical, e.status, status_text("gust", e.status, e.message)});
  } else {
    g.lyapunov_residual = e.resp.residual;
    {
      const VectorXcd& ev = e.resp.lyapunov.eigenvalues();
      double slow = std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < ev.size(); ++i) slow = std::min(slow, std::abs(ev(i)));
      g.slowest_root = ev.size() ? slow : 0.0;
    }
    if (g.rigid_body_modes > 0 && !e.reduced) {
      std::ostringstream os;
      os << "warning: the structure has " << g.rigid_body_modes
         << " rigid-body mode(s) and no rigid-body reduction was requested (gust.rigid_body, Eqs. 7.23-7.24): "
         << "the RMS holds the response of their nearly neutral roots (slowest |lambda| = " << g.slowest_root
         << " 1/s), which the reduction would remove";
      g.message = os.str();
    }
    g.states = e.analysed().states();
    g.full_states = e.sys.states();
    g.reduced = e.reduced;
    if (e.reduced) {
      g.deleted_states = p.gust->delete_modes;
      g.zero_root_eliminated = p.gust->zero_root_mode >= 0;
      g.zero_root = e.red.zero_root;
    }
    g.rms = e.resp.rms;
    if (!p.design_variables.empty()) {
      const Eigen::Index nv = Eigen::Index(p.design_variables.size());
      std::vector<MatrixXd> dA(static_cast<size_t>(nv)), dC(static_cast<size_t>(nv));
      std::vector<VectorXd> dB;
      for (Eigen::Index i = 0; i < nv; ++i)
        gust_system_derivative(p, gfit, u, e, p.design_variables[size_t(i)], dA[size_t(i)], dC[size_t(i)]);
      if (e.reduced) {  // (7.24) varies with the zero-root eigenvector v (gust::reduce_derivative)
        dB.resize(static_cast<size_t>(nv));
        for (size_t i = 0; i < size_t(nv); ++i) {
          MatrixXd a, c;
          gust::reduce_derivative(e.red, e.sys, dA[i], dC[i], a, dB[i], c);
          dA[i] = std::move(a);
          dC[i] = std::move(c);
        }
      }
      const gust::GustSensitivity sg = gust::sensitivity(e.resp, e.analysed(), dA, dC, dB);
      for (Eigen::Index i = 0; i < nv; ++i) {
        const DesignVariable& d = p.design_variables[size_t(i)];
        GustSensitivityResult one;
        one.design_variable = d.name;
        one.status = sg.status;
        for (Eigen::Index k = 0; k < sg.d_rms.rows(); ++k) one.d_rms.push_back(finite_or_empty(sg.d_rms(k, i)));
        // independent check: central differences over the whole pipeline (plant to RMS)
        const double h = d.difference_step();
        VectorXd dv = VectorXd::Zero(nv);
        dv(i) = h;
        const GustEval ep = gust_eval(p, gfit, perturbed(p, dv), u);
        const GustEval em = gust_eval(p, gfit, perturbed(p, -dv), u);
        if (ep.status == Status::ok && em.status == Status::ok) {
          one.checked = true;
          one.step = h;
          double worst_rel = 0.0;
          for (Eigen::Index k = 0; k < e.resp.rms.size(); ++k) {
            const double c = (ep.resp.rms(k) - em.resp.rms(k)) / (2 * h);
            one.d_rms_difference.push_back(c);
            const double scale = std::max({std::abs(c), std::abs(sg.d_rms(k, i)), 1e-12 * e.resp.rms(k)});
            worst_rel = std::max(worst_rel, std::abs(c - sg.d_rms(k, i)) / scale);
          }
          one.max_relative_difference = worst_rel;
          if (!(worst_rel <= gust_check_tolerance)) {
            one.check_status = Status::not_converged;
            one.check_message = "the central differences (step " + number(h) +
                                ") differ from the analytic derivatives by " + number(worst_rel) +
                                " (relative; agreement is at most " + number(gust_check_tolerance) +
                                "): check the design variable's step";
            findings.push_back({Finding::Kind::numerical, Status::not_converged,
                                "gust.sensitivities[" + d.name + "].check: status not_converged: " + one.check_message});
          }
        }
        if (sg.status != Status::ok)
          findings.push_back({Finding::Kind::numerical, sg.status,
                              "gust.sensitivities[" + d.name + "]: status " + to_string(sg.status)});
        g.sensitivities.push_back(one);
      }
    }
    if (opt.plot_data) {
      const double tau = u.params.tau();
      const double wmin = 0.1 * std::min(1.0 / tau, u.params.lowpass / 10.0), wmax = 10.0 * u.params.lowpass;
      g.psd = gust::psd_curve(e.analysed(), wmin, wmax, 400);
    }
  }
  return g;
}

}  // namespace ase::analysis::detail

namespace ase::analysis {

ASE_INLINE AnalysisResult analyze(const Problem& p, const AnalysisOptions& opt, const ProgressCallback& progress) {
  detail::check_problem(p, opt);
  AnalysisResult res;
  res.name = p.name;
  res.nh = p.table.nh;
  res.nc = p.table.nc;
  res.ng = p.table.ng;
  res.nl = p.table.nl;
  res.k = p.table.size();
  // the "rfa" fit (ch. 3), then the model every analysis uses: with flutter.validation on, the
  // state space validated against p-k (ch. 5), the rfa fit its first candidate
  res.fit = detail::fit_stage(p, progress);
  std::optional<ValidatedFlutterResult> validation = detail::model_stage(p, opt, progress, res);
  const rfa::FitResult<double>& model = res.model.fit;
  // flutter of the open and closed loops, p-k, the requirement, dV_f/dv (ch. 5)
  if (opt.flutter && (p.validation.enabled || model.status != Status::not_finite))
    res.flutter = detail::flutter_stage(p, opt, progress, model, std::move(validation), res.findings);
  // SISO and MIMO margins (ch. 6)
  if (opt.margins && !p.margins.empty()) {
    res.has_margins = true;
    res.margins = detail::margin_stage(p, opt, progress, model, res.findings);
  }
  // the gust RMS and its sensitivities (ch. 7)
  // The gust response uses the model's own "rfa" fit when there is one, not the validated
  // model: the RMS of accelerations is set by Q(ik) up to the gust low-pass (10 times the
  // highest natural frequency, beyond most tables), where the validation checks nothing;
  // measured on the typical section with exact aerodynamics, the validated flutter fits put
  // the plunge-acceleration RMS 20-370 % off the exact frequency-domain answer, the "rfa" fit
  // within 6 % (docs/gust.md, "Which fit")
  const bool validation_ran = p.validation.enabled && detail::wants_model(p, opt);
  const bool gust_on_rfa = validation_ran && (res.fit.status == Status::ok || res.fit.status == Status::not_converged);
  const rfa::FitResult<double>& gfit = gust_on_rfa ? res.fit.result : model;
  if (opt.gust && p.gust && gfit.status != Status::not_finite)
    res.gust = detail::gust_stage(p, opt, progress, gfit, gust_on_rfa, gust_on_rfa ? "rfa" : res.model.source, res.findings);
  // the first finding: a numerical status, or unstable for a violated flutter requirement
  for (const Finding& x : res.findings)
    if (x.kind != Finding::Kind::warning) {
      res.status = x.status;
      res.message = x.text;
      break;
    }
  return res;
}

ASE_INLINE ModelSummary state_space_model(const Problem& p, const AnalysisOptions& options,
                                          const ProgressCallback& progress) {
  detail::check_problem(p, options);
  AnalysisResult res;
  res.fit = detail::fit_stage(p, progress);
  AnalysisOptions o = options;
  o.flutter = true;  // the model is wanted, whatever else is
  (void)detail::model_stage(p, o, progress, res);
  return res.model;
}

}  // namespace ase::analysis

namespace ase::analysis::detail {

ASE_INLINE double analysis_band(const Problem& p, const AnalysisOptions& opt) {
  const double w = 1.5 * highest_natural_frequency(p.structure), b = p.table.semichord;
  double k = 0.0;
  if (opt.margins)
    for (const margins::Request& r : p.margins)
      if (r.velocity > 0) k = std::max(k, w * b / r.velocity);
  if (opt.gust && p.gust && p.gust->velocity > 0) k = std::max(k, w * b / p.gust->velocity);
  return k;
}

ASE_INLINE std::string status_text(const char* what, Status s, const std::string& msg) {
  return std::string(what) + ": status " + to_string(s) + (msg.empty() ? "" : ": " + msg);
}

ASE_INLINE void check_sweep_memory(long points, Eigen::Index states, double max_gib, const char* what) {
  const double bytes = 16.0 * double(states) * double(states) * double(points);
  if (bytes > max_gib * 1073741824.0) {
    char b[480];
    std::snprintf(b, sizeof b,
                  "model.flight: the %s sweep of %ld points with %ld states would hold %.3g GiB of roots and "
                  "eigenvectors (16 n^2 bytes per point); the limit is %g GiB (--max-sweep-memory): use fewer "
                  "velocities or a smaller n_dev, or fewer aerodynamic states",
                  what, points, long(states), bytes / 1073741824.0, max_gib);
    throw invalid_input(b);
  }
}

ASE_INLINE std::optional<double> first_speed(const flutter::FlutterSweep& s) {
  const Eigen::Index i = s.first(flutter::CrossingKind::flutter);
  if (i < 0) return std::nullopt;
  return s.crossings[size_t(i)].speed();
}

ASE_INLINE std::optional<double> first_frequency(const flutter::FlutterSweep& s) {
  const Eigen::Index i = s.first(flutter::CrossingKind::flutter);
  if (i < 0) return std::nullopt;
  return s.crossings[size_t(i)].omega();
}

ASE_INLINE ValidatedFlutterOptions validation_options(const Problem& p, int threads) {
  const FlutterValidation& v = p.validation;
  ValidatedFlutterOptions o;
  o.speed_tolerance = v.speed_tolerance;
  o.frequency_tolerance = v.frequency_tolerance;
  o.min_lags = v.min_lags;
  o.max_lags = v.max_lags;
  o.optimize_roots = v.optimize_roots;
  o.match_at_flutter = v.match_at_flutter;
  o.design_fraction = v.design_fraction;
  o.weighting = v.weighting;
  o.minimum_state.max_iterations = v.max_iterations;
  o.sweep.threads = threads;
  o.pk.threads = threads;
  // the model's steady match (3.17) holds for every column (Q_hh ones also match at k_f)
  if (p.fit.steady_match) {
    rfa::TermConstraint c;
    c.steady = true;
    o.fit.constraints.default_set = c;
  }
  return o;
}

ASE_INLINE std::string unstable_range_text(const flutter::InitialInstability& u, const char* what) {
  const std::size_t n = u.branches.size();
  return "unstable from the first velocity " + number(u.velocity) +
         (u.to_end ? std::string(" to the end of the sweep") : " up to " + number(u.until)) + " (" +
         std::to_string(n) + " unstable " + what + (n == 1 ? "" : (std::string(what) == "branch" ? "es" : "s")) + ")";
}

ASE_INLINE LoopFlutter loop_result(flutter::FlutterSweep s, const char* name, std::vector<Finding>& findings,
                                   const std::optional<double>& first, const std::optional<double>& first_frequency) {
  LoopFlutter r;
  r.initial = flutter::initial_instability(s);
  const flutter::InitialInstability& u = r.initial;
  r.status = s.status;
  r.message = s.message;
  if (u.unstable && (r.status == Status::ok || r.status == Status::no_crossing)) {
    r.status = Status::unstable;
    r.message = unstable_range_text(u, "branch") + (r.message.empty() ? "" : "; " + r.message);
  }
  r.first_flutter_velocity = first;
  r.first_flutter_frequency = first_frequency;
  r.sweep = std::move(s);
  if (r.status != Status::ok && r.status != Status::no_crossing)
    findings.push_back({Finding::Kind::numerical, r.status,
                        status_text((std::string("flutter.") + name).c_str(), r.status, r.message)});
  return r;
}

ASE_INLINE double nearest_onset_speed(const flutter::FlutterSweep& s, double V0, double w0) {
  double best = std::numeric_limits<double>::quiet_NaN(), d = std::numeric_limits<double>::infinity();
  for (const flutter::Crossing& c : s.crossings) {
    if (c.kind != flutter::CrossingKind::flutter || !c.onset) continue;
    const double e = std::abs(c.speed() - V0) / V0 + (w0 > 0 ? std::abs(c.omega() - w0) / w0 : 0.0);
    if (e < d) {
      d = e;
      best = c.speed();
    }
  }
  return best;
}

ASE_INLINE bool wants_model(const Problem& p, const AnalysisOptions& opt) {
  return opt.flutter || (opt.margins && !p.margins.empty()) || (opt.gust && p.gust);
}

}  // namespace ase::analysis::detail
