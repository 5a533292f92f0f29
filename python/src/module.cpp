// The Python module ase._core (pybind11): the library's problem, fit, analysis and
// state-space export on numpy arrays. The pure-Python package ase (python/ase/__init__.py)
// re-exports it and turns the results JSON into attribute objects (docs/python.md).
//
// Conventions: matrices come in as numpy arrays (float64, complex128 for Q) and go out as
// numpy arrays; Eigen::Ref parameters read a float64, Fortran- or C-ordered array in place
// where its layout allows (pybind11 copies otherwise). Bad input is ase.InvalidInput (a
// ValueError) carrying the library's message; long computations release the GIL and
// report progress through an optional Python callable.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <complex>
#include <exception>
#include <mutex>
#include <string>
#include <vector>

#include <ase/analysis/pipeline.hpp>
#include <ase/io/results_json.hpp>
#include <ase/core/config.hpp>
#include <ase/io/file.hpp>  // write_error
#include <ase/io/model.hpp>

namespace py = pybind11;
using ase::analysis::Problem;

namespace {

using RefMat = Eigen::Ref<const Eigen::MatrixXd>;
using RefVec = Eigen::Ref<const Eigen::VectorXd>;
using CArray = py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast>;

/// Q as a complex array [n_k, rows, cols] from the table.
CArray q_array(const ase::AeroTable& t) {
  const py::ssize_t nk = py::ssize_t(t.Q.size()), r = py::ssize_t(t.rows()), c = py::ssize_t(t.cols());
  CArray a({nk, r, c});
  auto m = a.mutable_unchecked<3>();
  for (py::ssize_t l = 0; l < nk; ++l)
    for (py::ssize_t i = 0; i < r; ++i)
      for (py::ssize_t j = 0; j < c; ++j) m(l, i, j) = t.Q[size_t(l)](i, j);
  return a;
}

/// A table from k, Q [n_k, rows, cols], the semichord and the partition (nl: rows - nh).
ase::AeroTable make_table(const RefVec& k, const CArray& Q, double semichord, Eigen::Index nh, Eigen::Index nc,
                          Eigen::Index ng) {
  const char* w = "ase.AeroTable";
  ASE_THROW_UNLESS(Q.ndim() == 3, w << ": argument 'Q' must be a complex array [n_k, rows, cols]; found "
                                    << Q.ndim() << " dimensions");
  ASE_THROW_UNLESS(Q.shape(0) == k.size(), w << ": argument 'Q' must hold one matrix per k (" << k.size()
                                             << "); found " << Q.shape(0));
  ASE_THROW_UNLESS(nh >= 1 && nc >= 0 && ng >= 0, w << ": arguments 'nh', 'nc', 'ng' must be >= 1, >= 0, >= 0; found "
                                                    << nh << ", " << nc << ", " << ng);
  ASE_THROW_UNLESS(Q.shape(2) == nh + nc + ng && Q.shape(1) >= nh,
                   w << ": argument 'Q' must be [n_k, nh + nl, nh + nc + ng] = [" << k.size() << ", >= " << nh << ", "
                     << nh + nc + ng << "]; found [" << Q.shape(0) << ", " << Q.shape(1) << ", " << Q.shape(2) << "]");
  ase::AeroTable t;
  t.k = k;
  t.nh = nh;
  t.nc = nc;
  t.ng = ng;
  t.nl = Eigen::Index(Q.shape(1)) - nh;
  t.semichord = semichord;
  auto q = Q.unchecked<3>();
  for (py::ssize_t l = 0; l < Q.shape(0); ++l) {
    Eigen::MatrixXcd m(Q.shape(1), Q.shape(2));
    for (py::ssize_t i = 0; i < Q.shape(1); ++i)
      for (py::ssize_t j = 0; j < Q.shape(2); ++j) m(i, j) = q(l, i, j);
    t.Q.push_back(std::move(m));
  }
  t.validate(w);
  return t;
}

ase::SensorKind sensor_kind(const std::string& s) {
  if (s == "displacement") return ase::SensorKind::displacement;
  if (s == "velocity") return ase::SensorKind::velocity;
  if (s == "acceleration") return ase::SensorKind::acceleration;
  ASE_THROW_UNLESS(false, "ase.Sensor: argument 'kind' must be \"displacement\", \"velocity\" or \"acceleration\"; found \""
                              << s << "\"");
  return {};
}
const char* sensor_kind_name(ase::SensorKind k) {
  return k == ase::SensorKind::velocity ? "velocity" : k == ase::SensorKind::acceleration ? "acceleration" : "displacement";
}

/// The problem's method by name; a minimum-state method keeps its options, a new one gets
/// the problem's iteration limit (max_iterations).
void set_fit_method(Problem& p, const std::string& s) {
  ASE_THROW_UNLESS(s == "minimum_state" || s == "roger",
                   "ase.Problem: argument 'fit_method' must be \"minimum_state\" or \"roger\"; found \"" << s << "\"");
  if (s == "roger") {
    p.fit.method = ase::rfa::Roger{};
  } else if (!p.fit.method.minimum_state()) {
    ase::rfa::MinimumStateOptions o;
    o.max_iterations = p.validation.max_iterations;
    p.fit.method = ase::rfa::MinimumState<>(o);
  }
}

/// The problem from numpy arrays (what io::read_model returns for a model file).
Problem make_problem(const RefMat& M, const RefMat& K, const RefVec& k, const CArray& Q, double semichord,
                     const RefVec& velocities, double density, std::optional<Eigen::MatrixXd> B,
                     std::optional<Eigen::MatrixXd> Mhc, Eigen::Index ng, std::vector<ase::Sensor> sensors,
                     std::vector<ase::Actuator> actuators, std::optional<Eigen::MatrixXd> gains, int n_dev,
                     std::string name, double mach) {
  const char* w = "ase.Problem";
  const Eigen::Index nh = M.rows();
  ASE_THROW_UNLESS(M.rows() == M.cols() && nh >= 1, w << ": argument 'M' must be a square matrix; found " << M.rows()
                                                      << " x " << M.cols());
  ASE_THROW_UNLESS(K.rows() == nh && K.cols() == nh,
                   w << ": argument 'K' must be " << nh << " x " << nh << "; found " << K.rows() << " x " << K.cols());
  const Eigen::Index nc = Mhc ? Mhc->cols() : Eigen::Index(actuators.size());
  if (Mhc)
    ASE_THROW_UNLESS(Mhc->rows() == nh, w << ": argument 'Mhc' must be " << nh << " x nc; found " << Mhc->rows()
                                          << " x " << Mhc->cols());
  if (B)
    ASE_THROW_UNLESS(B->rows() == nh && B->cols() == nh,
                     w << ": argument 'B' must be " << nh << " x " << nh << "; found " << B->rows() << " x " << B->cols());
  Problem p;
  p.name = std::move(name);
  p.table = make_table(k, Q, semichord, nh, nc, ng);
  auto& s = p.structure;
  s.Mhh = M;
  s.Khh = K;
  s.Bhh = B ? *B : Eigen::MatrixXd::Zero(nh, nh);
  s.Mhc = Mhc ? *Mhc : Eigen::MatrixXd::Zero(nh, nc);
  s.MLh = Eigen::MatrixXd::Zero(p.table.nl, nh);
  s.MLc = Eigen::MatrixXd::Zero(p.table.nl, nc);
  s.psi = Eigen::MatrixXd::Identity(nh, nh);
  p.sensors = std::move(sensors);
  p.actuators = std::move(actuators);
  if (gains) p.gains = *gains;
  p.velocities = velocities;
  p.n_dev = n_dev;
  p.density = density;
  p.mach = mach;
  return p;
}

/// Forwards progress events to a Python callable (GIL held while it runs). An exception
/// the callable raises is kept and raised again when the computation returns; later
/// events are then dropped.
struct PyProgress {
  py::object fn;
  std::mutex mutex;
  std::exception_ptr error;
  void operator()(const ase::analysis::ProgressEvent& e) {
    std::lock_guard<std::mutex> lock(mutex);
    if (error) return;
    py::gil_scoped_acquire gil;
    try {
      const char* kind = e.kind == ase::analysis::ProgressEvent::Kind::begin  ? "begin"
                         : e.kind == ase::analysis::ProgressEvent::Kind::step ? "step"
                                                                                : "end";
      fn(e.stage, e.fraction, e.message, kind, e.step, e.total);
    } catch (py::error_already_set& ex) {
      error = std::current_exception();
    }
  }
};

/// The analysis as the results JSON text (docs/results-format.md) with the result's
/// name, status, message, findings and sizes; the Python side parses it.
std::string analyze_json(const Problem& p, bool flutter, bool margins, bool gust, int threads, bool plot_data,
                         double max_sweep_gib, py::object progress) {
  ase::analysis::AnalysisOptions o;
  o.flutter = flutter;
  o.margins = margins;
  o.gust = gust;
  o.threads = threads;
  o.plot_data = plot_data;
  o.max_sweep_gib = max_sweep_gib;
  PyProgress pp{progress};
  ase::analysis::ProgressCallback cb;
  if (!progress.is_none()) cb = [&pp](const ase::analysis::ProgressEvent& e) { pp(e); };
  nlohmann::ordered_json j;
  {
    py::gil_scoped_release release;
    const ase::analysis::AnalysisResult r = ase::analysis::analyze(p, o, cb);
    j["name"] = r.name;
    j["status"] = ase::to_string(r.status);
    j["message"] = r.message;
    j["sizes"] = {{"nh", r.nh}, {"nc", r.nc}, {"ng", r.ng}, {"nl", r.nl}, {"k", r.k}};
    nlohmann::ordered_json fs = nlohmann::ordered_json::array();
    for (const auto& f : r.findings)
      fs.push_back({{"kind", f.kind == ase::analysis::Finding::Kind::requirement ? "requirement" : "numerical"},
                    {"status", ase::to_string(f.status)},
                    {"text", f.text}});
    j["findings"] = fs;
    const nlohmann::ordered_json analyses = ase::io::to_json(r);  // named: the loop must not outlive it
    for (const auto& item : analyses.items()) j[item.key()] = item.value();
  }
  if (pp.error) std::rethrow_exception(pp.error);
  return j.dump();
}

/// The problem's "rfa" fit (minimum state or Roger as the problem asks), GIL released.
ase::rfa::FitResult<double> fit_problem(const Problem& p) {
  py::gil_scoped_release release;
  return ase::analysis::fit_problem(p);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "ase: aeroservoelastic modeling and analysis (C++ library, pybind11 bindings)";
  m.attr("__version__") = ase::version();
#ifdef ASE_COMPILED
  m.attr("compiled") = true;  // linked to the compiled library (CMake)
#else
  m.attr("compiled") = false;  // header-only (pip)
#endif

  // the library's errors as Python exceptions carrying its message
  py::register_exception<ase::invalid_input>(m, "InvalidInput", PyExc_ValueError);
  py::register_exception<ase::io::write_error>(m, "WriteError", PyExc_OSError);

  py::class_<ase::Sensor>(m, "Sensor", "A sensor (4.6)-(4.8): y = phi xi, phi xi', or phi xi''.")
      .def(py::init([](std::string name, const std::string& kind, const Eigen::RowVectorXd& phi) {
             ase::Sensor s;
             s.name = std::move(name);
             s.kind = sensor_kind(kind);
             s.phi_y = phi;
             return s;
           }),
           py::arg("name"), py::arg("kind"), py::arg("phi"))
      .def_readwrite("name", &ase::Sensor::name)
      .def_property("kind", [](const ase::Sensor& s) { return sensor_kind_name(s.kind); },
                    [](ase::Sensor& s, const std::string& k) { s.kind = sensor_kind(k); })
      .def_readwrite("phi", &ase::Sensor::phi_y)
      .def("__repr__", [](const ase::Sensor& s) {
        return "ase.Sensor('" + s.name + "', '" + sensor_kind_name(s.kind) + "', " + std::to_string(s.phi_y.size()) +
               " modes)";
      });

  py::class_<ase::Actuator>(m, "Actuator", "A third-order actuator (4.10): a3 / (s^3 + a1 s^2 + a2 s + a3).")
      .def(py::init([](std::string name, double a1, double a2, double a3) {
             ase::Actuator a;
             a.name = std::move(name);
             a.a1 = a1;
             a.a2 = a2;
             a.a3 = a3;
             return a;
           }),
           py::arg("name"), py::arg("a1"), py::arg("a2"), py::arg("a3"))
      .def_static("from_poles", &ase::Actuator::from_poles, py::arg("p"), py::arg("omega"), py::arg("zeta"),
                  py::arg("name") = std::string())
      .def_readwrite("name", &ase::Actuator::name)
      .def_readwrite("a1", &ase::Actuator::a1)
      .def_readwrite("a2", &ase::Actuator::a2)
      .def_readwrite("a3", &ase::Actuator::a3);

  py::class_<ase::margins::Request>(m, "MarginRequest", "A margin request: the loop of gain (i, j) at a velocity.")
      .def(py::init([](Eigen::Index i, Eigen::Index j, double velocity, bool mimo) {
             ase::margins::Request r;
             r.i = i;
             r.j = j;
             r.velocity = velocity;
             r.mimo = mimo;
             return r;
           }),
           py::arg("i") = 0, py::arg("j") = 0, py::arg("velocity"), py::arg("mimo") = false)
      .def_readwrite("i", &ase::margins::Request::i)
      .def_readwrite("j", &ase::margins::Request::j)
      .def_readwrite("velocity", &ase::margins::Request::velocity)
      .def_readwrite("mimo", &ase::margins::Request::mimo);

  py::class_<ase::gust::Request>(m, "GustRequest", "A continuous-gust request (ch. 7).")
      .def(py::init([](double scale_length, double velocity, double rms, const std::string& model,
                       std::vector<std::string> outputs, std::vector<Eigen::Index> delete_modes,
                       Eigen::Index zero_root_mode, double lowpass) {
             ase::gust::Request g;
             ASE_THROW_UNLESS(model == "dryden" || model == "von_karman",
                              "ase.GustRequest: argument 'model' must be \"dryden\" or \"von_karman\"; found \""
                                  << model << "\"");
             g.filter = model == "dryden" ? ase::gust::FilterKind::dryden : ase::gust::FilterKind::von_karman_4;
             g.scale_length = scale_length;
             g.velocity = velocity;
             g.sigma = rms;
             g.outputs = std::move(outputs);
             g.delete_modes = std::move(delete_modes);
             g.zero_root_mode = zero_root_mode;
             g.lowpass = lowpass;
             return g;
           }),
           py::arg("scale_length"), py::arg("velocity"), py::arg("rms") = 1.0, py::arg("model") = "dryden",
           py::arg("outputs") = std::vector<std::string>(), py::arg("delete_modes") = std::vector<Eigen::Index>(),
           py::arg("zero_root_mode") = -1, py::arg("lowpass") = 0.0)
      .def_readwrite("scale_length", &ase::gust::Request::scale_length)
      .def_readwrite("velocity", &ase::gust::Request::velocity)
      .def_readwrite("rms", &ase::gust::Request::sigma)
      .def_readwrite("outputs", &ase::gust::Request::outputs)
      .def_readwrite("delete_modes", &ase::gust::Request::delete_modes)
      .def_readwrite("zero_root_mode", &ase::gust::Request::zero_root_mode)
      .def_readwrite("lowpass", &ase::gust::Request::lowpass);

  py::class_<ase::AeroTable>(m, "AeroTable", "Tabulated Q(ik) in ase's sign (P = -q Q xi, Eq. 2.38).")
      .def(py::init(&make_table), py::arg("k"), py::arg("Q"), py::arg("semichord"), py::arg("nh"), py::arg("nc") = 0,
           py::arg("ng") = 0)
      .def_property_readonly("k", [](const ase::AeroTable& t) { return t.k; })
      .def_property_readonly("Q", &q_array, "complex array [n_k, nh + nl, nh + nc + ng]")
      .def_readonly("semichord", &ase::AeroTable::semichord)
      .def_readonly("nh", &ase::AeroTable::nh)
      .def_readonly("nc", &ase::AeroTable::nc)
      .def_readonly("ng", &ase::AeroTable::ng)
      .def_readonly("nl", &ase::AeroTable::nl)
      .def_readonly("row_names", &ase::AeroTable::row_names)
      .def_readonly("column_names", &ase::AeroTable::column_names);

  using Fit = ase::rfa::FitResult<double>;
  py::class_<Fit>(m, "FitResult", "A rational approximation (3.2): Q~(p) = A0 + A1 p + A2 p^2 + D (p I - R)^-1 E p.")
      .def_property_readonly("A0", [](const Fit& f) { return f.approximation.A0; })
      .def_property_readonly("A1", [](const Fit& f) { return f.approximation.A1; })
      .def_property_readonly("A2", [](const Fit& f) { return f.approximation.A2; })
      .def_property_readonly("D", [](const Fit& f) { return f.approximation.D; })
      .def_property_readonly("E", [](const Fit& f) { return f.approximation.E; })
      .def_property_readonly("R", [](const Fit& f) { return f.approximation.R; }, "diagonal of the root matrix")
      .def_readonly("lag_roots", &Fit::lag_roots)
      .def_property_readonly("status", [](const Fit& f) { return ase::to_string(f.status); })
      .def_readonly("message", &Fit::message)
      .def_readonly("error", &Fit::error)
      .def_readonly("relative_error", &Fit::relative_error)
      .def_readonly("error_per_term", &Fit::error_per_term)
      .def_readonly("error_per_k", &Fit::error_per_k)
      .def_readonly("iterations", &Fit::iterations)
      .def_readonly("history", &Fit::history)
      .def_property_readonly("aero_states", &Fit::aero_states)
      .def(
          "evaluate",
          [](const Fit& f, const RefVec& k) {
            const auto& a = f.approximation;
            CArray out({py::ssize_t(k.size()), py::ssize_t(a.rows()), py::ssize_t(a.cols())});
            auto o = out.mutable_unchecked<3>();
            for (Eigen::Index l = 0; l < k.size(); ++l) {
              const Eigen::MatrixXcd q = f.evaluate(std::complex<double>(0.0, k(l)));
              for (Eigen::Index i = 0; i < q.rows(); ++i)
                for (Eigen::Index j = 0; j < q.cols(); ++j) o(l, i, j) = q(i, j);
            }
            return out;
          },
          py::arg("k"), "Q~(ik) at reduced frequencies k: complex array [n_k, rows, cols]");

  py::class_<Problem>(m, "Problem", "Everything one analysis needs (ase::analysis::Problem).")
      .def(py::init(&make_problem), py::arg("M"), py::arg("K"), py::arg("k"), py::arg("Q"), py::arg("semichord"),
           py::arg("velocities"), py::arg("density"), py::arg("B") = py::none(), py::arg("Mhc") = py::none(),
           py::arg("ng") = 0, py::arg("sensors") = std::vector<ase::Sensor>(),
           py::arg("actuators") = std::vector<ase::Actuator>(), py::arg("gains") = py::none(), py::arg("n_dev") = 4,
           py::arg("name") = std::string(), py::arg("mach") = 0.0)
      .def_readwrite("name", &Problem::name)
      .def_property_readonly("M", [](const Problem& p) { return p.structure.Mhh; })
      .def_property_readonly("K", [](const Problem& p) { return p.structure.Khh; })
      .def_property_readonly("B", [](const Problem& p) { return p.structure.Bhh; })
      .def_property_readonly("Mhc", [](const Problem& p) { return p.structure.Mhc; })
      .def_readwrite("table", &Problem::table)
      .def_property_readonly("k", [](const Problem& p) { return p.table.k; })
      .def_property_readonly("Q", [](const Problem& p) { return q_array(p.table); })
      .def_property_readonly("semichord", [](const Problem& p) { return p.table.semichord; })
      .def_readwrite("sensors", &Problem::sensors)
      .def_readwrite("actuators", &Problem::actuators)
      .def_readwrite("gains", &Problem::gains)
      .def_readwrite("velocities", &Problem::velocities)
      .def_readwrite("n_dev", &Problem::n_dev)
      .def_readwrite("density", &Problem::density)
      .def_readwrite("mach", &Problem::mach)
      .def_readwrite("required_flutter_velocity", &Problem::required_flutter_velocity)
      .def_readwrite("margins", &Problem::margins)
      .def_readwrite("gust", &Problem::gust)
      .def_property("fit_method", [](const Problem& p) { return std::string(p.fit.method.name()); }, &set_fit_method)
      .def_property("lag_count", [](const Problem& p) { return p.fit.lag_count; },
                    [](Problem& p, Eigen::Index n) { p.fit.lag_count = n; })
      .def_property("lag_roots", [](const Problem& p) { return p.fit.roots; },
                    [](Problem& p, const Eigen::VectorXd& r) { p.fit.roots = r; })
      .def_property("steady_match", [](const Problem& p) { return p.fit.steady_match; },
                    [](Problem& p, bool b) { p.fit.steady_match = b; })
      .def_property(  // as the model file's "rfa.max_iterations": the fit's (minimum state) and the validation's
          "max_iterations", [](const Problem& p) { return p.validation.max_iterations; },
          &ase::analysis::set_max_iterations)
      .def_property("validate_flutter", [](const Problem& p) { return p.validation.enabled; },
                    [](Problem& p, bool b) { p.validation.enabled = b; })
      .def_property_readonly("nh", [](const Problem& p) { return p.table.nh; })
      .def_property_readonly("nc", [](const Problem& p) { return p.table.nc; })
      .def_property_readonly("ng", [](const Problem& p) { return p.table.ng; })
      .def_property_readonly("nl", [](const Problem& p) { return p.table.nl; })
      .def("__repr__", [](const Problem& p) {
        return "ase.Problem('" + p.name + "', nh=" + std::to_string(p.table.nh) + ", nc=" +
               std::to_string(p.table.nc) + ", ng=" + std::to_string(p.table.ng) + ", " +
               std::to_string(p.table.k.size()) + " k)";
      });

  m.def(
      "read_model",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return ase::io::read_model(path);
      },
      py::arg("path"), "A model file (docs/model-format.md) as a Problem; OP4 paths relative to the file.");

  m.def("_analyze_json", &analyze_json, py::arg("problem"), py::arg("flutter") = true, py::arg("margins") = true,
        py::arg("gust") = true, py::arg("threads") = 1, py::arg("plot_data") = false, py::arg("max_sweep_gib") = 2.0,
        py::arg("progress") = py::none());

  m.def("fit", &fit_problem, py::arg("problem"), "The problem's own rational fit (its fit_method, lag_count, ...).");

  m.def(
      "fit_minimum_state",
      [](const ase::AeroTable& t, py::object roots, bool steady_match, int max_iterations) {
        ase::rfa::FitOptions o;
        ase::rfa::MinimumStateOptions ms;
        ms.max_iterations = max_iterations;
        ase::rfa::TermConstraint c;  // every column; steady: A0 = Q(0) (3.17), the lowest k standing for 0
        c.steady = steady_match;
        o.constraints.default_set = c;
        Eigen::VectorXd r;
        Eigen::Index n = 0;
        if (py::isinstance<py::int_>(roots)) n = roots.cast<Eigen::Index>();
        else r = roots.cast<Eigen::VectorXd>();
        py::gil_scoped_release release;
        return n > 0 || r.size() == 0 ? ase::rfa::fit_minimum_state(t, n > 0 ? n : 4, o, ms)
                                      : ase::rfa::fit_minimum_state(t, r, o, ms);
      },
      py::arg("table"), py::arg("roots") = 4, py::arg("steady_match") = true, py::arg("max_iterations") = 50,
      "Minimum-state fit (3.11)-(3.16): roots is the number of lags (default roots) or the lag roots.");

  m.def(
      "fit_roger",
      [](const ase::AeroTable& t, const Eigen::VectorXd& roots, bool steady_match) {
        ase::rfa::FitOptions o;
        ase::rfa::TermConstraint c;  // every column; steady: A0 = Q(0) (3.17), the lowest k standing for 0
        c.steady = steady_match;
        o.constraints.default_set = c;
        py::gil_scoped_release release;
        return ase::rfa::fit_roger(t, roots, o);
      },
      py::arg("table"), py::arg("roots"), py::arg("steady_match") = true, "Roger's fit (3.2) with the given lag roots.");

  m.def(
      "_state_space",
      [](const Problem& p, double velocity, const Fit* fit) {
        py::gil_scoped_release release;
        const Fit f = fit ? *fit : ase::analysis::state_space_model(p).fit;
        const ase::analysis::VehicleExport e = ase::analysis::vehicle_export(p, f, velocity);
        return std::make_tuple(e.vehicle.A, e.vehicle.B, e.vehicle.C, e.vehicle.D, e.vehicle.state_names,
                               e.vehicle.input_names, e.output_names, e.feedback_outputs, e.load_outputs);
      },
      py::arg("problem"), py::arg("velocity"), py::arg("fit") = nullptr);
}
