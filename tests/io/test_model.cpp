// Tests of ase/io/model.hpp: valid models (typical section, inline matrices,
// OP4 references) and errors that name the JSON path.
#include <ase/io/model.hpp>

#include <cstdio>
#include <fstream>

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
  const ase::io::ModelSpec m = ase::io::parse_model(typical);
  REQUIRE(m.typical_section.has_value());
  CHECK(m.typical_section->flap == "control");
  CHECK(m.typical_section->gust);
  CHECK(m.k.size() == 5);
  CHECK(m.lag_count == 3);
  CHECK(m.actuators.size() == 1);
  CHECK(m.sensors[1].kind == "velocity");
  CHECK(m.gains.rows() == 1);
  CHECK(m.gains.cols() == 2);
  CHECK(m.n_dev == 3);
  CHECK(m.margins[0].velocity == 1.5);
  CHECK(m.gust->outputs == std::vector<std::string>{"pitch"});
  CHECK(m.required_flutter_velocity == 2.5);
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

TEST_CASE("model: inline matrices and complex Q; OP4 references", "[model]") {
  const std::string inl = R"({
    "structure": {"Mhh": [[1, 0], [0, 2]], "Khh": [[4, 0], [0, 9]]},
    "aero": {"k": [0, 0.5], "semichord": 2,
             "Q": [[[1, 0], [0, 1]], [[[1, 0.5], 0], [0, [1, -0.25]]]]},
    "flight": {"velocities": [1, 2], "density": 0.1}
  })";
  const ase::io::ModelSpec m = ase::io::parse_model(inl);
  CHECK(m.Khh(1, 1) == 9.0);
  CHECK(m.Bhh.isZero());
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
                     {ase::io::Op4Matrix::from_real("MHH", m.Mhh), ase::io::Op4Matrix::from_real("KHH", m.Khh),
                      ase::io::Op4Matrix::from_complex("QHHL", qhhl)});
  const std::string viaop4 = R"({
    "structure": {"Mhh": {"op4": "test_model_tmp.op4", "name": "MHH"}, "Khh": {"op4": "test_model_tmp.op4", "name": "KHH"}},
    "aero": {"k": [0, 0.5], "semichord": 2, "op4": {"file": "test_model_tmp.op4", "name": "QHHL", "sign": "ase"}},
    "flight": {"velocities": [1, 2], "density": 0.1}
  })";
  const ase::io::ModelSpec n = ase::io::parse_model(viaop4, dir);
  CHECK(n.Mhh == m.Mhh);
  CHECK(n.table.Q[1] == m.table.Q[1]);
  REQUIRE_THROWS_WITH(ase::io::parse_model(with(viaop4, "\"QHHL\"", "\"QXX\""), dir),
                      ASE_CONTAINS("model.aero.op4: ase::io::Op4File::get"));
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
