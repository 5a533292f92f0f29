// Tests of ase/io/model.hpp: valid models (typical section, inline matrices,
// OP4 references) and errors that name the JSON path.
#include <ase/io/model.hpp>
#include <ase/io/op4_writer.hpp>

#include <cstdio>
#include <fstream>
#include <type_traits>

#include "support/catch.hpp"

namespace {
const char* typical = R"({
  "format": "ase-model-1",
  "name": "3-DOF section",
  "structure": {"typical_section": {"a": -0.2, "mu": 20, "flap": "control", "gust": true}},
  "aero": {"k": [0, 0.1, 0.3, 0.6, 1.0]},
  "rfa": {"method": "minimum_state", "lag_count": 3},
  "actuators": [{"name": "flap", "a1": 60, "a2": 1200, "a3": 8000}],
  "sensors": [{"name": "pitch", "kind": "displacement", "phi": [0, 1]},
              {"name": "plunge_rate", "kind": "velocity", "phi": [1, 0]}],
  "gains": [[0.5, 0.0]],
  "flight": {"velocities": [0.5, 1, 2, 3], "density": 1.0, "n_dev": 3},
  "flutter": {"required_velocity": 2.5},
  "margins": [{"gain": [0, 0], "velocity": 1.5}],
  "gust": {"model": "dryden", "scale_length": 100, "rms": 0.1, "velocity": 1.5, "outputs": ["pitch"]}
})";

std::string with(const std::string& base, const std::string& from, const std::string& to) {
  std::string s = base;
  const size_t p = s.find(from);
  REQUIRE(p != std::string::npos);
  s.replace(p, from.size(), to);
  return s;
}
}  // namespace

TEST_CASE("model: a typical-section model with control, margins and gust", "[model]") {
  const ase::analysis::Problem m = ase::io::parse_model(typical);
  REQUIRE(m.typical_section.has_value());
  // library types, each string parsed once in io
  CHECK(m.typical_section->flap == ase::models::FlapKind::control);
  CHECK(m.typical_section->gust);
  CHECK(m.table.k.size() == 5);
  CHECK(m.fit.lag_count == 3);
  REQUIRE(m.actuators.size() == 1);
  // the library's actuator (4.10), read as written: {"name": "flap", "a1": 60, "a2": 1200, "a3": 8000}
  const ase::Actuator& ac = m.actuators[0];
  CHECK(ac.name == "flap");
  CHECK(ac.a1 == 60.0);
  CHECK(ac.a2 == 1200.0);
  CHECK(ac.a3 == 8000.0);
  CHECK(m.sensors[1].kind == ase::SensorKind::velocity);
  CHECK(m.sensors[1].phi_y.size() == 2);
  CHECK(std::string(m.fit.method.name()) == "minimum_state");
  CHECK(m.gust->filter == ase::gust::FilterKind::dryden);
  CHECK(m.gains.rows() == 1);
  CHECK(m.gains.cols() == 2);
  CHECK(m.n_dev == 3);
  CHECK(m.margins[0].velocity == 1.5);
  CHECK(m.gust->outputs == std::vector<std::string>{"pitch"});
  CHECK(m.required_flutter_velocity == 2.5);
}

TEST_CASE("model: the reader returns library types (enums parsed once, in io)", "[model]") {
  std::string t = with(typical, "\"method\": \"minimum_state\", \"lag_count\": 3", "\"method\": \"roger\", \"lag_count\": 3");
  t = with(t, "\"model\": \"dryden\"", "\"model\": \"von_karman\"");
  t = with(t, "\"kind\": \"displacement\"", "\"kind\": \"acceleration\"");
  t = with(t, "\"gains\": [[0.5, 0.0]]",
           "\"control\": [{\"name\": \"lag.1\", \"inputs\": [\"pitch\", \"plunge_rate\", \"pitch\"], "
           "\"outputs\": [\"u\"], \"A\": [[-2]], \"B\": [[1, 0, 1]], \"C\": [[3]], \"D\": [[0, 0.5, 0]]}], "
           "\"gains\": [[0.5]]");
  const ase::analysis::Problem m = ase::io::parse_model(t);
  CHECK(std::string(m.fit.method.name()) == "roger");
  CHECK(m.fit.method.minimum_state() == nullptr);
  CHECK(m.gust->filter == ase::gust::FilterKind::von_karman_4);
  CHECK(m.sensors[0].kind == ase::SensorKind::acceleration);
  CHECK(m.typical_section->mu == 20.0);
  REQUIRE(m.control.size() == 1);
  const ase::statespace::ControlElement& e = m.control[0];
  CHECK(e.name == "lag.1");
  CHECK(e.inputs == std::vector<std::string>{"pitch", "plunge_rate", "pitch"});
  CHECK(e.B.cols() == 3);
  CHECK(e.D(0, 1) == 0.5);
}

TEST_CASE("model: SISO and MIMO margin requests", "[model]") {
  using ase::io::parse_model;
  CHECK_FALSE(parse_model(typical).margins[0].mimo);  // default type: siso
  const std::string both = with(typical, "[{\"gain\": [0, 0], \"velocity\": 1.5}]",
                                "[{\"type\": \"siso\", \"gain\": [0, 1], \"velocity\": 1.5}, "
                                "{\"type\": \"mimo\", \"velocity\": 2.0}]");
  const ase::analysis::Problem m = parse_model(both);
  REQUIRE(m.margins.size() == 2);
  CHECK_FALSE(m.margins[0].mimo);
  CHECK(m.margins[0].j == 1);
  CHECK(m.margins[1].mimo);
  CHECK(m.margins[1].velocity == 2.0);
  REQUIRE_THROWS_WITH(parse_model(with(both, "\"type\": \"mimo\",", "\"type\": \"mimo\", \"gain\": [0, 0],")),
                      ASE_CONTAINS("model.margins[1].gain: a \"mimo\" request breaks every loop at once and takes no \"gain\""));
  REQUIRE_THROWS_WITH(parse_model(with(both, "\"type\": \"mimo\"", "\"type\": \"hinf\"")),
                      ASE_CONTAINS("model.margins[1].type: expected one of siso, mimo"));
  REQUIRE_THROWS_WITH(parse_model(with(both, "{\"type\": \"siso\", \"gain\": [0, 1], ", "{")),
                      ASE_CONTAINS("model.margins[0]: missing required key \"gain\""));
}

TEST_CASE("model: the optional gust low-pass", "[model]") {
  using ase::io::parse_model;
  CHECK(parse_model(typical).gust->lowpass == 0.0);  // absent: the program's default (10 x highest mode)
  const std::string lp = with(typical, "\"velocity\": 1.5, \"outputs\"", "\"velocity\": 1.5, \"lowpass\": 25, \"outputs\"");
  CHECK(parse_model(lp).gust->lowpass == 25.0);
  REQUIRE_THROWS_WITH(parse_model(with(lp, "\"lowpass\": 25", "\"lowpass\": -1")),
                      ASE_CONTAINS("model.gust.lowpass: expected a positive number, found -1"));
  REQUIRE_THROWS_WITH(parse_model(with(lp, "\"lowpass\": 25", "\"lowpass\": 0")),
                      ASE_CONTAINS("model.gust.lowpass: expected a positive number, found 0"));
  REQUIRE_THROWS_WITH(parse_model(with(lp, "\"lowpass\": 25", "\"low_pass\": 25")),
                      ASE_CONTAINS("model.gust.low_pass: unknown key"));
}

TEST_CASE("model: inline Q blocks built while parsing hold the values written", "[model]") {
  // Q[0] rows of [re, im] (built while parsing), Q[1] real rows of two numbers (built too),
  // Q[2] rows that mix numbers and pairs (read from the document)
  const std::string inl = R"({
    "structure": {"Mhh": [[1, 0], [0, 2]], "Khh": [[4, 0], [0, 9]]},
    "aero": {"k": [0, 0.5, 1], "semichord": 2,
             "Q": [[[[1, 0.5], [-0.0, 2]], [[3, -1e-300], [0.1, 0.2]]], [[5, 6], [7, 8]], [[[1, 2], 3], [4, [5, 6]]]]},
    "flight": {"velocities": [1, 2], "density": 0.1}
  })";
  const ase::analysis::Problem m = ase::io::parse_model(inl);
  REQUIRE(m.table.size() == 3);
  using c = std::complex<double>;
  CHECK(m.table.Q[0](0, 0) == c(1, 0.5));
  CHECK(std::signbit(m.table.Q[0](0, 1).real()));  // -0.0 kept
  CHECK(m.table.Q[0](1, 0) == c(3, -1e-300));
  CHECK(m.table.Q[0](1, 1) == c(0.1, 0.2));
  CHECK(m.table.Q[1] == (Eigen::MatrixXcd(2, 2) << c(5, 0), c(6, 0), c(7, 0), c(8, 0)).finished());
  CHECK(m.table.Q[2] == (Eigen::MatrixXcd(2, 2) << c(1, 2), c(3, 0), c(4, 0), c(5, 6)).finished());
  // rows of unequal length or the wrong shape keep their messages
  REQUIRE_THROWS_WITH(ase::io::parse_model(with(inl, "[[5, 6], [7, 8]]", "[[5, 6], [7]]")),
                      ASE_CONTAINS("model.aero.Q[1][1]: expected 2 entries like row 0, found 1"));
  REQUIRE_THROWS_WITH(ase::io::parse_model(with(inl, "[[5, 6], [7, 8]]", "[[5, 6, 7], [7, 8, 9]]")),
                      ASE_CONTAINS("model.aero.Q[1]: expected a 2 x 2 matrix (nh+nl rows, nh+nc+ng columns), "
                                   "found 2 x 3"));
}

TEST_CASE("model: inline matrices and complex Q; OP4 references", "[model]") {
  const std::string inl = R"({
    "structure": {"Mhh": [[1, 0], [0, 2]], "Khh": [[4, 0], [0, 9]]},
    "aero": {"k": [0, 0.5], "semichord": 2,
             "Q": [[[1, 0], [0, 1]], [[[1, 0.5], 0], [0, [1, -0.25]]]]},
    "flight": {"velocities": [1, 2], "density": 0.1}
  })";
  const ase::analysis::Problem m = ase::io::parse_model(inl);
  CHECK(m.structure.Khh(1, 1) == 9.0);
  CHECK(m.structure.Bhh.isZero());
  REQUIRE(m.table.size() == 2);
  CHECK(m.table.Q[1](1, 1) == std::complex<double>(1, -0.25));
  CHECK(m.table.semichord == 2.0);

  // the same through an OP4 file next to the model
  const std::string dir = ".";
  const std::string file = "test_model_tmp.op4";
  Eigen::MatrixXcd qhhl(2, 4);
  using C = std::complex<double>;
  qhhl << 1, 0, C(1.0, 0.5), 0, 0, 1, 0, C(1.0, -0.25);
  ase::io::write_op4(dir + "/" + file,
                     {ase::io::Op4Matrix::from_real("MHH", m.structure.Mhh), ase::io::Op4Matrix::from_real("KHH", m.structure.Khh),
                      ase::io::Op4Matrix::from_complex("QHHL", qhhl)});
  const std::string viaop4 = R"({
    "structure": {"Mhh": {"op4": "test_model_tmp.op4", "name": "MHH"}, "Khh": {"op4": "test_model_tmp.op4", "name": "KHH"}},
    "aero": {"k": [0, 0.5], "semichord": 2, "op4": {"file": "test_model_tmp.op4", "name": "QHHL", "sign": "ase"}},
    "flight": {"velocities": [1, 2], "density": 0.1}
  })";
  const ase::analysis::Problem n = ase::io::parse_model(viaop4, dir);
  CHECK(n.structure.Mhh == m.structure.Mhh);
  CHECK(n.table.Q[1] == m.table.Q[1]);
  REQUIRE_THROWS_WITH(ase::io::parse_model(with(viaop4, "\"QHHL\"", "\"QXX\""), dir),
                      ASE_CONTAINS("model.aero.op4.name: ase::io::Op4File::get"));
  REQUIRE_THROWS_WITH(ase::io::parse_model(with(viaop4, "\"MHH\"", "\"QHHL\""), dir),
                      ASE_CONTAINS("model.structure.Mhh: expected a real matrix"));
  std::remove(file.c_str());
  REQUIRE_THROWS_WITH(ase::io::parse_model(viaop4, dir), ASE_CONTAINS("cannot open"));
}

TEST_CASE("model: errors name the JSON path", "[model]") {
  using ase::io::parse_model;
  REQUIRE_THROWS_WITH(parse_model(with(typical, "[0.5, 1, 2, 3]", "[0.5, 1, 2, -1]")),
                      ASE_CONTAINS("model.flight.velocities[3]: expected a positive number, found -1"));
  REQUIRE_THROWS_WITH(parse_model(with(typical, "\"n_dev\": 3", "\"n_dev\": 3, \"speed\": 1")),
                      ASE_CONTAINS("model.flight.speed: unknown key"));
  REQUIRE_THROWS_WITH(parse_model(with(typical, "\"phi\": [0, 1]", "\"phi\": [0, 1, 2]")),
                      ASE_CONTAINS("model.sensors[0].phi: expected 2 modal entries"));
  REQUIRE_THROWS_WITH(parse_model(with(typical, "[[0.5, 0.0]]", "[[0.5]]")),
                      ASE_CONTAINS("model.gains: expected a 1 x 2 matrix, found 1 x 1"));
  REQUIRE_THROWS_WITH(parse_model(with(typical, "\"control\"", "\"aileron\"")),
                      ASE_CONTAINS("model.structure.typical_section.flap: expected one of none, control, structural"));
  REQUIRE_THROWS_WITH(parse_model(with(typical, "[0, 0.1, 0.3", "[0, 0.3, 0.1")),
                      ASE_CONTAINS("model.aero.k[2]: expected reduced frequencies in increasing order"));
  REQUIRE_THROWS_WITH(parse_model(with(typical, "\"outputs\": [\"pitch\"]", "\"outputs\": [\"yaw\"]")),
                      ASE_CONTAINS("model.gust.outputs[0]"));
  REQUIRE_THROWS_WITH(parse_model(with(typical, "\"gain\": [0, 0]", "\"gain\": [0, 5]")),
                      ASE_CONTAINS("model.margins[0].gain[1]: expected an integer in [0, 1], found 5"));
  REQUIRE_THROWS_WITH(parse_model(with(typical, "\"a3\": 8000", "\"a3\": \"fast\"")),
                      ASE_CONTAINS("model.actuators[0].a3: expected a positive number, found the string \"fast\""));
  REQUIRE_THROWS_WITH(parse_model("{\"structure\": 3}"), ASE_CONTAINS("model.structure: expected an object, found 3"));
  REQUIRE_THROWS_WITH(parse_model("{ bad json"), ASE_CONTAINS("model: invalid JSON"));
  REQUIRE_THROWS_WITH(parse_model("[]"), ASE_CONTAINS("model: expected an object"));
  REQUIRE_THROWS_WITH(parse_model("{}"), ASE_CONTAINS("model: missing required key \"structure\""));
  const std::string ragged = R"({"structure": {"Mhh": [[1, 0], [0]], "Khh": [[1]]}, "aero": {"k": [0]}, "flight": {}})";
  REQUIRE_THROWS_WITH(parse_model(ragged), ASE_CONTAINS("model.structure.Mhh[1]: expected 2 entries like row 0, found 1"));
  const std::string nanq = R"({"structure": {"Mhh": [[1]], "Khh": [[1]]}, "aero": {"k": [0], "semichord": 1, "Q": [[[null]]]}, "flight": {"velocities": [1, 2], "density": 1}})";
  REQUIRE_THROWS_WITH(parse_model(nanq), ASE_CONTAINS("model.aero.Q[0][0][0]: expected a finite number, found null"));
  REQUIRE_THROWS_WITH(ase::io::read_model("/nonexistent/model.json"), ASE_CONTAINS("cannot open"));
}

namespace test_model {
// two modes, inline Q at three k
const char* inl = R"({
  "structure": {"Mhh": [[1, 0], [0, 2]], "Khh": [[4, 0], [0, 9]]},
  "aero": {"k": [0, 0.5, 1], "semichord": 2,
           "Q": [[[1, 0], [0, 1]], [[[1, 0.5], 0], [0, [1, -0.25]]], [[[1, 1], 0], [0, [1, -0.5]]]]},
  "flight": {"velocities": [1, 2], "density": 0.1}
})";
}  // namespace test_model

TEST_CASE("model: structural matrices are checked where they are read", "[model][reliability]") {
  using ase::io::parse_model;
  const std::string b = test_model::inl;
  CHECK(parse_model(b).warnings.empty());
  REQUIRE_THROWS_WITH(parse_model(with(b, "[[1, 0], [0, 2]]", "[[0, 0], [0, 0]]")),
                      ASE_CONTAINS("model.structure.Mhh: expected a positive definite mass matrix; found all entries zero"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[[1, 0], [0, 2]]", "[[1e-320, 0], [0, 1e-320]]")),
                      ASE_CONTAINS("model.structure.Mhh: expected a positive definite mass matrix; found largest entry") &&
                          ASE_CONTAINS("e-321 (below 1e-100)"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[[1, 0], [0, 2]]", "[[1, 1], [1, 1]]")),
                      ASE_CONTAINS("model.structure.Mhh: expected a positive definite mass matrix; found eigenvalues from"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[[1, 0], [0, 2]]", "[[1, 0.5], [0, 2]]")),
                      ASE_CONTAINS("model.structure.Mhh: expected a symmetric matrix; entry [1][0] = 0 but [0][1] = 0.5"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[[4, 0], [0, 9]]", "[[4, 1], [0, 9]]")),
                      ASE_CONTAINS("model.structure.Khh: expected a symmetric matrix"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[[4, 0], [0, 9]]", "[[1e308, 0], [0, 9]]")),
                      ASE_CONTAINS("model.structure.Khh: entry [0][0] has magnitude 1e+308; expected at most 1e100"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[[1, 0.5], 0]", "[[1e308, 0.5], 0]")),
                      ASE_CONTAINS("model.aero.Q[1]: entry [0][0] has magnitude 1e+308"));
  // negative stiffness is allowed (a statically unstable structure) but said
  const ase::analysis::Problem neg = parse_model(with(b, "[[4, 0], [0, 9]]", "[[-4, 0], [0, 9]]"));
  REQUIRE(neg.warnings.size() == 1);
  CHECK_THAT(neg.warnings[0], ASE_CONTAINS("model.structure.Khh: negative stiffness (smallest eigenvalue -4)"));
  CHECK_THAT(parse_model(with(b, "[[4, 0], [0, 9]]", "[[0, 0], [0, 0]]")).warnings.at(0),
             ASE_CONTAINS("every mode is a rigid-body mode"));
}

TEST_CASE("model: nonsense is refused with a message naming the JSON path", "[model][reliability]") {
  using ase::io::parse_model;
  const std::string b = test_model::inl;
  // duplicate keys would silently keep the last one
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"Khh\": [[4, 0], [0, 9]]", "\"Khh\": [[4, 0], [0, 9]], \"Khh\": [[1, 0], [0, 1]]")),
                      ASE_CONTAINS("model.structure.Khh: duplicate key \"Khh\""));
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"density\": 0.1", "\"density\": 0.1, \"density\": 0.2")),
                      ASE_CONTAINS("model.flight.density: duplicate key"));
  REQUIRE_THROWS_WITH(parse_model(std::string(100, '[') + std::string(100, ']')), ASE_CONTAINS("nesting deeper than 64"));
  // neither inline Q nor an OP4 reference
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"Q\"", "\"q\"")),
                      ASE_CONTAINS("model.aero: expected the tabulated aerodynamics: \"Q\"") && ASE_CONTAINS("or \"op4\""));
  // lag roots
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"flight\"", "\"rfa\": {\"lag_roots\": []}, \"flight\"")),
                      ASE_CONTAINS("model.rfa.lag_roots: expected at least one lag root; found an empty array"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"flight\"", "\"rfa\": {\"lag_roots\": [-0.2, -0.2]}, \"flight\"")),
                      ASE_CONTAINS("model.rfa.lag_roots[1]: expected distinct lag roots"));
  // velocities 1 ulp apart, and k printed with enough digits to differ
  REQUIRE_THROWS_WITH(parse_model(with(b, "[1, 2]", "[1, 1.0000000000000002]")),
                      ASE_CONTAINS("model.flight.velocities[1]: expected velocities at least 1e-6 (relative) apart; "
                                   "found 1.0000000000000002 after 1"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[0, 0.5, 1]", "[0, 0.1, 0.099999999999999992]")),
                      ASE_CONTAINS("found 0.09999999999999999 after 0.1"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[1, 2]", "[1, 1e300]")),
                      ASE_CONTAINS("model.flight.velocities[1]: expected a velocity between 1e-30 and 1e+30, found 1e+300"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[1, 2]", "[1e-300, 2e-300]")),
                      ASE_CONTAINS("model.flight.velocities[0]: expected a velocity between 1e-30 and 1e+30, found 1e-300"));
  // sweep size: refused before anything is computed, with the limit named
  const std::string dense = with(b, "\"density\": 0.1", "\"density\": 0.1, \"n_dev\": 10000");
  CHECK(parse_model(dense).n_dev == 10000);
  ase::io::ModelLimits lim;
  lim.max_sweep_points = 5000;
  REQUIRE_THROWS_WITH(parse_model(dense, "", "model", lim),
                      ASE_CONTAINS("model.flight: the sweep has 10001 points") &&
                          ASE_CONTAINS("the limit is 5000 (ModelLimits::max_sweep_points)"));
  // an analysis without its section
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"flight\"", "\"analyses\": [\"fit\", \"gust\"], \"flight\"")),
                      ASE_CONTAINS("model.analyses[1]: \"gust\" needs a \"gust\" section"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"flight\"", "\"analyses\": [\"margins\"], \"flight\"")),
                      ASE_CONTAINS("model.analyses[0]: \"margins\" needs at least one margin request"));
  // a NUL in a file name
  const std::string nul = R"({"structure": {"Mhh": {"op4": "a.op4\u0000b", "name": "M"}, "Khh": [[1]]}})";
  REQUIRE_THROWS_WITH(parse_model(nul), ASE_CONTAINS("model.structure.Mhh: expected a file name; found one with a NUL"));
}

TEST_CASE("model: one Mach number of a multi-Mach OP4 list by occurrences", "[model][op4]") {
  using C = std::complex<double>;
  // two Mach numbers x three k of QHH (2 x 2), in file order as a SOL 145 run writes them
  std::vector<ase::io::Op4Matrix> mats = {ase::io::Op4Matrix::from_real("MHH", Eigen::MatrixXd::Identity(2, 2)),
                                          ase::io::Op4Matrix::from_real("KHH", Eigen::MatrixXd::Identity(2, 2) * 4)};
  for (int mach = 0; mach < 2; ++mach)
    for (int l = 0; l < 3; ++l) {
      Eigen::MatrixXcd q(2, 2);
      q << C(1 + mach, 0.1 * l), 0, 0, C(10 * (mach + 1), -0.2 * l);
      mats.push_back(ase::io::Op4Matrix::from_complex("QHH", q));
    }
  const std::string file = "test_model_mach_tmp.op4";
  ase::io::write_op4(file, mats);
  const std::string base = R"({
    "structure": {"Mhh": {"op4": "test_model_mach_tmp.op4", "name": "MHH"}, "Khh": {"op4": "test_model_mach_tmp.op4", "name": "KHH"}},
    "aero": {"k": [0.001, 0.5, 1], "semichord": 2, "op4": {"file": "test_model_mach_tmp.op4", "name": "QHH", "layout": "list", "sign": "ase"SEL}},
    "flight": {"velocities": [1, 2], "density": 0.1}
  })";
  using ase::io::parse_model;
  const ase::analysis::Problem m2 = parse_model(with(base, "SEL", ", \"occurrences\": {\"first\": 3, \"count\": 3}"), ".");
  REQUIRE(m2.table.size() == 3);
  for (int l = 0; l < 3; ++l) CHECK(m2.table.Q[size_t(l)] == mats[size_t(2 + 3 + l)].values);
  const ase::analysis::Problem m1 = parse_model(with(base, "SEL", ", \"occurrences\": [0, 1, 2]"), ".");
  for (int l = 0; l < 3; ++l) CHECK(m1.table.Q[size_t(l)] == mats[size_t(2 + l)].values);
  REQUIRE_THROWS_WITH(parse_model(with(base, "SEL", ""), "."),
                      ASE_CONTAINS("model.aero.op4: expected one matrix 'QHH' per reduced frequency (3 in model.aero.k); "
                                   "the file holds 6 (several Mach numbers?"));
  REQUIRE_THROWS_WITH(parse_model(with(base, "SEL", ", \"occurrences\": [0, 1, 1]"), "."),
                      ASE_CONTAINS("model.aero.op4.occurrences[2]: occurrence 1 is listed twice"));
  REQUIRE_THROWS_WITH(parse_model(with(base, "SEL", ", \"occurrences\": {\"first\": 4, \"count\": 3}"), "."),
                      ASE_CONTAINS("model.aero.op4.occurrences.count: expected an integer in [1, 2], found 3"));
  REQUIRE_THROWS_WITH(parse_model(with(base, "SEL", ", \"occurrences\": [0, 1, 6]"), "."),
                      ASE_CONTAINS("model.aero.op4.occurrences[2]: expected an integer in [0, 5], found 6"));
  // a location is named once, not repeated by each layer
  try {
    (void)parse_model(with(with(base, "SEL", ""), "\"name\": \"MHH\"", "\"name\": \"QHH\""), ".");
    FAIL("expected an error");
  } catch (const ase::invalid_input& e) {
    const std::string w = e.what();
    CHECK_THAT(w, ASE_CONTAINS("model.structure.Mhh: expected a real matrix"));
    CHECK(w.find("model.structure.Mhh", 1) == std::string::npos);
  }
  std::remove(file.c_str());
}

TEST_CASE("model: flutter.validation and rfa.optimize_roots", "[model]") {
  using ase::io::parse_model;
  const std::string b = test_model::inl;
  const std::string at = "\"flight\"";
  // defaults: validation on, the documented tolerances and lag range
  const ase::analysis::Problem d = parse_model(b);
  CHECK(d.validation.enabled);
  CHECK(d.validation.speed_tolerance == 1e-3);
  CHECK(d.validation.frequency_tolerance == 5e-3);
  CHECK(d.validation.min_lags == 2);
  CHECK(d.validation.max_lags == 8);
  CHECK(d.validation.optimize_roots);
  CHECK(d.validation.match_at_flutter);
  CHECK(!d.validation.weighting.has_value());  // automatic
  CHECK(!d.fit.optimize_roots);
  // every key
  const ase::analysis::Problem v = parse_model(with(b, at,
      "\"flutter\": {\"validation\": {\"enabled\": true, \"speed_tolerance\": 0.002, \"frequency_tolerance\": 0.01, "
      "\"min_lags\": 3, \"max_lags\": 5, \"optimize_roots\": false, \"match_at_flutter\": false, "
      "\"weighting\": \"physical\", \"design_fraction\": 0.8}}, \"flight\""));
  CHECK(v.validation.speed_tolerance == 0.002);
  CHECK(v.validation.frequency_tolerance == 0.01);
  CHECK(v.validation.min_lags == 3);
  CHECK(v.validation.max_lags == 5);
  CHECK(!v.validation.optimize_roots);
  CHECK(!v.validation.match_at_flutter);
  REQUIRE(v.validation.weighting.has_value());
  CHECK(std::string(v.validation.weighting->name()) == "physical");
  CHECK(v.validation.design_fraction == 0.8);
  // the short form switches it off
  CHECK(!parse_model(with(b, at, "\"flutter\": {\"validation\": false}, \"flight\"")).validation.enabled);
  CHECK(!parse_model(with(b, at, "\"flutter\": {\"validation\": {\"enabled\": false}}, \"flight\"")).validation.enabled);
  // bad values name the key
  REQUIRE_THROWS_WITH(parse_model(with(b, at, "\"flutter\": {\"validation\": {\"min_lags\": 4, \"max_lags\": 3}}, \"flight\"")),
                      ASE_CONTAINS("model.flutter.validation.max_lags: expected max_lags >= min_lags = 4, found 3"));
  REQUIRE_THROWS_WITH(parse_model(with(b, at, "\"flutter\": {\"validation\": {\"speed_tolerance\": 0.5}}, \"flight\"")),
                      ASE_CONTAINS("model.flutter.validation.speed_tolerance: expected a value below 0.5, found 0.5"));
  REQUIRE_THROWS_WITH(parse_model(with(b, at, "\"flutter\": {\"validation\": {\"speed_tolerance\": -1}}, \"flight\"")),
                      ASE_CONTAINS("model.flutter.validation.speed_tolerance"));
  REQUIRE_THROWS_WITH(parse_model(with(b, at, "\"flutter\": {\"validation\": {\"design_fraction\": 1}}, \"flight\"")),
                      ASE_CONTAINS("model.flutter.validation.design_fraction: expected a value below 1, found 1"));
  REQUIRE_THROWS_WITH(parse_model(with(b, at, "\"flutter\": {\"validation\": {\"weighting\": \"heavy\"}}, \"flight\"")),
                      ASE_CONTAINS("model.flutter.validation.weighting"));
  REQUIRE_THROWS_WITH(parse_model(with(b, at, "\"flutter\": {\"validation\": {\"max_lag\": 3}}, \"flight\"")),
                      ASE_CONTAINS("model.flutter.validation") && ASE_CONTAINS("max_lag"));
  REQUIRE_THROWS_WITH(parse_model(with(b, at, "\"flutter\": {\"validation\": 1}, \"flight\"")),
                      ASE_CONTAINS("model.flutter.validation: expected an object"));
  // root optimization from the model file (minimum state only)
  CHECK(parse_model(with(b, at, "\"rfa\": {\"optimize_roots\": true}, \"flight\"")).fit.optimize_roots);
  REQUIRE_THROWS_WITH(parse_model(with(b, at, "\"rfa\": {\"method\": \"roger\", \"optimize_roots\": true}, \"flight\"")),
                      ASE_CONTAINS("model.rfa.optimize_roots: root optimization is for the minimum-state method"));
  // the iteration limit: the minimum-state method's own option, and that of the validation fits
  const ase::analysis::Problem it = parse_model(with(b, at, "\"rfa\": {\"max_iterations\": 120}, \"flight\""));
  REQUIRE(it.fit.method.minimum_state() != nullptr);
  CHECK(it.fit.method.minimum_state()->options.max_iterations == 120);
  CHECK(it.validation.max_iterations == 120);
  const ase::analysis::Problem ir =
      parse_model(with(b, at, "\"rfa\": {\"method\": \"roger\", \"max_iterations\": 20}, \"flight\""));
  CHECK(ir.fit.method.minimum_state() == nullptr);  // Roger's method has no iterations
  CHECK(ir.validation.max_iterations == 20);
}

TEST_CASE("model: small silent accepts are errors", "[model][reliability]") {
  using ase::io::parse_model;
  const std::string b = test_model::inl;
  // valid JSON followed by a NUL and garbage: the JSON reader would stop at the NUL
  REQUIRE_THROWS_WITH(parse_model(b + std::string("\0garbage", 8)),
                      ASE_CONTAINS("invalid JSON: a NUL byte at offset " + std::to_string(b.size())));
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"structure\"", "\"description\": 42, \"structure\"")),
                      ASE_CONTAINS("model.description: expected a string, found 42"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"structure\"", "\"units\": {\"length\": \"m\"}, \"structure\"")),
                      ASE_CONTAINS("model.units: expected a string, found an object"));
  CHECK_NOTHROW(parse_model(with(b, "\"structure\"", "\"description\": \"d\", \"units\": \"SI\", \"structure\"")));
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"structure\"", "\"analyses\": [], \"structure\"")),
                      ASE_CONTAINS("model.analyses: expected at least one of fit"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"structure\"", "\"analyses\": [\"fit\", \"fit\"], \"structure\"")),
                      ASE_CONTAINS("model.analyses[1]: expected each analysis once"));
  // design variables: an asymmetric dK or dM (Khh and Mhh must be symmetric), a repeated name
  const std::string dv = with(b, "\"flight\"", "\"design_variables\": [{\"name\": \"k2\", \"dK\": [[0, 1], [0, 0]]}], \"flight\"");
  REQUIRE_THROWS_WITH(parse_model(dv), ASE_CONTAINS("model.design_variables[0].dK: expected a symmetric matrix; entry [1][0] = 0 but [0][1] = 1"));
  REQUIRE_THROWS_WITH(parse_model(with(dv, "\"dK\"", "\"dM\"")), ASE_CONTAINS("model.design_variables[0].dM: expected a symmetric matrix"));
  const std::string two = with(b, "\"flight\"",
                               "\"design_variables\": [{\"name\": \"k2\", \"dK\": [[0, 0], [0, 1]]}, "
                               "{\"name\": \"k2\", \"dM\": [[1, 0], [0, 0]]}], \"flight\"");
  REQUIRE_THROWS_WITH(parse_model(two), ASE_CONTAINS("model.design_variables[1].name: duplicate design-variable name \"k2\""));
  // magnitudes: where they are read, naming the key
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"semichord\": 2", "\"semichord\": 1e300")),
                      ASE_CONTAINS("model.aero.semichord: expected a semichord between 1e-30 and 1e+30, found 1e+300"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "\"semichord\": 2", "\"semichord\": 1e-300")),
                      ASE_CONTAINS("model.aero.semichord: expected a semichord between"));
  REQUIRE_THROWS_WITH(parse_model(with(b, "[0, 0.5, 1]", "[0, 0.5, 1e300]")),
                      ASE_CONTAINS("model.aero.k[2]: expected a reduced frequency between 0 and 10000"));
}

TEST_CASE("model: OUTPUT4 repeats warn alike; a shared file's error says where it was read",
          "[model][reliability]") {
  const std::string file = "test_model_dup_tmp.op4";
  const Eigen::MatrixXd M = Eigen::Vector2d(1, 2).asDiagonal(), K = Eigen::Vector2d(4, 9).asDiagonal();
  ase::io::write_op4(file, {ase::io::Op4Matrix::from_real("MHH", M), ase::io::Op4Matrix::from_real("KHH", K),
                            ase::io::Op4Matrix::from_real("KHH", 2 * K)});
  const std::string model = R"({
    "structure": {"Mhh": {"op4": "test_model_dup_tmp.op4", "name": "MHH"}, "Khh": {"op4": "test_model_dup_tmp.op4", "name": "KHH"}},
    "aero": {"k": [0, 0.5], "semichord": 2, "Q": [[[1, 0], [0, 1]], [[1, 0], [0, 1]]]},
    "flight": {"velocities": [1, 2], "density": 0.1}
  })";
  const ase::analysis::Problem m = ase::io::parse_model(model, ".");
  CHECK(m.structure.Khh(1, 1) == 9.0);
  bool warned = false;
  for (const std::string& w : m.warnings)
    warned = warned || w.find("model.structure.Khh: the file holds 2 matrices named 'KHH'; the first is used") == 0;
  CHECK(warned);
  const ase::analysis::Problem second = ase::io::parse_model(with(model, "\"KHH\"}", "\"KHH\", \"occurrence\": 1}"), ".");
  CHECK(second.structure.Khh(1, 1) == 18.0);
  for (const std::string& w : second.warnings) CHECK(w.find("matrices named") == std::string::npos);
  // a bad line of KHH reported under Mhh (the first key reading the file) says so
  std::string text;
  {
    std::ifstream in(file);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const size_t last = text.rfind(" 1.8");
  REQUIRE(last != std::string::npos);
  text.insert(text.find('\n', last), " 5.0");  // an extra number on KHH's last value line
  {
    std::ofstream out(file);
    out << text;
  }
  REQUIRE_THROWS_WITH(ase::io::parse_model(model, "."),
                      ASE_CONTAINS("model.structure.Mhh: reading the OUTPUT4 file \"test_model_dup_tmp.op4\" (first "
                                   "referenced here") &&
                          ASE_CONTAINS("matrix 'KHH'") && ASE_CONTAINS("unexpected characters"));
  std::remove(file.c_str());
}

TEST_CASE("model: matrices read while parsing give the numbers of every spelling", "[model][reliability]") {
  using ase::io::parse_model;
  using C = std::complex<double>;
  // one Q spelled as rows of numbers, rows of [re, im] pairs, rows mixing both, and a
  // matrix of two-entry rows (packed as pairs while parsing): the same table
  const std::string base = R"({
    "structure": {"Mhh": [[1, 0], [0, 2]], "Khh": [[4, 0], [0, 9]]},
    "aero": {"k": [0, 0.5, 1], "semichord": 2, "Q": QQ},
    "flight": {"velocities": [1, 2], "density": 0.1}
  })";
  const std::string q_plain = "[[[1, 2], [3, 4]], [[[1, 0.5], [2, 0]], [[3, 0], [4, -0.25]]], [[1, [2, 1]], [3, 4]]]";
  const ase::analysis::Problem m = parse_model(with(base, "QQ", q_plain));
  REQUIRE(m.table.size() == 3);
  CHECK(m.table.Q[0] == (Eigen::Matrix2cd() << 1, 2, 3, 4).finished());
  CHECK(m.table.Q[1] == (Eigen::Matrix2cd() << C(1, 0.5), 2, 3, C(4, -0.25)).finished());
  CHECK(m.table.Q[2] == (Eigen::Matrix2cd() << 1, C(2, 1), 3, 4).finished());
  // integers and floats, exponents: read exactly as the document reader read them
  const ase::analysis::Problem e = parse_model(with(base, "QQ", "[[[1e0, 2.0], [3, 4]], [[1, 2], [3, 4]], [[1, 2], [3, 4.0e-0]]]"));
  CHECK(e.table.Q[0] == m.table.Q[0]);
  CHECK(e.table.Q[2](1, 1) == C(4, 0));
  // errors still name the entry
  REQUIRE_THROWS_WITH(parse_model(with(base, "QQ", "[[[1, 2], [3, 4]], [[1, 2], [3, [1, 2, 3]]], [[1, 2], [3, 4]]]")),
                      ASE_CONTAINS("model.aero.Q[1][1][1]: expected a number or [re, im], found an array of 3"));
  REQUIRE_THROWS_WITH(parse_model(with(base, "QQ", "[[[1, 2], [3, 4]], [[1, 2], [3]], [[1, 2], [3, 4]]]")),
                      ASE_CONTAINS("model.aero.Q[1][1]: expected 2 entries like row 0, found 1"));
  REQUIRE_THROWS_WITH(parse_model(with(base, "QQ", "[[1, 2], [[1, 2], [3, 4]], [[1, 2], [3, 4]]]")),
                      ASE_CONTAINS("model.aero.Q[0][0]: expected a row (array of numbers), found 1"));
  // a real matrix (Khh) with a complex entry, in a packed row of pairs and in a mixed row
  REQUIRE_THROWS_WITH(parse_model(with(with(base, "QQ", q_plain), "\"Khh\": [[4, 0], [0, 9]]", "\"Khh\": [[[4, 1], [0, 0]], [0, 9]]")),
                      ASE_CONTAINS("model.structure.Khh[0][0]: expected a finite number, found an array of 2"));
  REQUIRE_THROWS_WITH(parse_model(with(with(base, "QQ", q_plain), "\"Khh\": [[4, 0], [0, 9]]", "\"Khh\": [[4, [0, 1]], [0, 9]]")),
                      ASE_CONTAINS("model.structure.Khh[0][1]: expected a finite number, found an array of 2"));
  // an empty matrix inside Q
  REQUIRE_THROWS_WITH(parse_model(with(base, "QQ", "[[], [[1, 2], [3, 4]], [[1, 2], [3, 4]]]")),
                      ASE_CONTAINS("model.aero.Q[0]: expected a 2 x 2 matrix"));
}
