// ase_study: the two ends of a parameter study run as one `ase run` per case on an
// existing batch engine (docs/scale-out.md). It schedules nothing and starts no process:
//
//   ase_study generate BASE_MODEL.json STUDY.json DIR
//       writes DIR/cases/<id>.json (the base model with the study's values set), the
//       list DIR/cases.txt (one model path a line: what xargs, GNU parallel or a Slurm
//       job array reads) and DIR/cases.json (each case's id, model file and values);
//   ase_study merge DIR
//       reads DIR/cases.json and every DIR/results/<id>.json (and <id>.rc, the exit code
//       the driver recorded) and writes DIR/study-results.json (every case with its
//       values, exit code, summary and full results) and DIR/study-summary.csv; a case
//       whose `ase run` exited non-zero with a result (4: a numerical status, 6: a flutter
//       requirement violated) is a result like any other, its exit code recorded.
//
// STUDY.json: {"parameters": {"structure.typical_section.mu": [10, 20, 40], ...}} -- each
// key a dotted path into the model (a number indexes an array), each value the list of
// values it takes; the cases are the full factorial product, in the order of the keys
// (the last key varies fastest). Files are written to a temporary name and renamed, so a
// reader never sees half a file. Exit codes: 0 ok, 2 usage, 3 invalid input or output not
// writable, 4 (merge) some case has no result file.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

using nlohmann::json;

// Largest study generated: a full factorial grows fast, and each case is a file.
constexpr std::size_t max_cases = 100000;
// Largest JSON file read (model, study, results).
constexpr std::streamoff max_file_bytes = std::streamoff(256) << 20;

struct Failure : std::runtime_error {
  Failure(int code, const std::string& what) : std::runtime_error(what), code(code) {}
  int code;
};

json read_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Failure(3, "cannot open '" + path + "'");
  const std::streamoff size = in.tellg();
  if (size > max_file_bytes)
    throw Failure(3, "'" + path + "' is larger than " + std::to_string(max_file_bytes >> 20) + " MiB");
  in.seekg(0);
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw Failure(3, "'" + path + "' is not valid JSON: " + e.what());
  }
}

// Writes text to path through path.tmp and a rename: complete or absent.
void write_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Failure(3, "cannot write '" + tmp + "' (does the directory exist?)");
    out << text;
    out.flush();
    if (!out) throw Failure(3, "writing '" + tmp + "' failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Failure(3, "cannot rename '" + tmp + "' to '" + path + "'");
  }
}

std::vector<std::string> split_path(const std::string& dotted) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : dotted) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  for (const auto& p : parts)
    if (p.empty()) throw Failure(3, "study parameter '" + dotted + "': empty path segment");
  return parts;
}

bool is_index(const std::string& s) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

// The entry of `model` at the dotted path; every segment but the last must exist, the
// last may name a new key of an object.
json& entry_at(json& model, const std::string& dotted) {
  json* node = &model;
  const auto parts = split_path(dotted);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& seg = parts[i];
    const bool last = i + 1 == parts.size();
    if (node->is_array() && is_index(seg)) {
      const std::size_t k = std::stoul(seg);
      if (k >= node->size())
        throw Failure(3, "study parameter '" + dotted + "': index " + seg + " is past the end (" +
                             std::to_string(node->size()) + " entries)");
      node = &(*node)[k];
    } else if (node->is_object()) {
      if (!last && !node->contains(seg))
        throw Failure(3, "study parameter '" + dotted + "': the base model has no '" + seg + "'");
      node = &(*node)[seg];
    } else {
      throw Failure(3, "study parameter '" + dotted + "': '" + seg +
                           "' is inside a value that is neither an object nor an array");
    }
  }
  return *node;
}

std::string case_id(std::size_t i) {
  std::ostringstream os;
  os << "case-" << std::setw(5) << std::setfill('0') << (i + 1);
  return os.str();
}

int generate(const std::string& base_path, const std::string& study_path, const std::string& dir) {
  const json base = read_json(base_path);
  const json study = read_json(study_path);
  if (!base.is_object() || base.value("format", "") != "ase-model-1")
    throw Failure(3, "'" + base_path + "' is not an ase model (\"format\": \"ase-model-1\")");
  if (!study.is_object() || !study.contains("parameters") || !study["parameters"].is_object() ||
      study["parameters"].empty())
    throw Failure(3, "'" + study_path + "' must hold {\"parameters\": {\"dotted.path\": [values], ...}}");
  std::vector<std::string> keys;
  std::vector<json> values;
  std::size_t count = 1;
  for (const auto& [key, vals] : study["parameters"].items()) {
    if (!vals.is_array() || vals.empty())
      throw Failure(3, "study parameter '" + key + "': expected a non-empty list of values");
    json probe = base;
    entry_at(probe, key);  // the path must fit the base model
    if (count > max_cases / vals.size())
      throw Failure(3, "the study has more than " + std::to_string(max_cases) + " cases");
    count *= vals.size();
    keys.push_back(key);
    values.push_back(vals);
  }
  json index = json::array();
  std::string list;
  std::vector<std::size_t> digit(keys.size(), 0);
  for (std::size_t c = 0; c < count; ++c) {
    json model = base;
    json params = json::object();
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const json& v = values[k][digit[k]];
      entry_at(model, keys[k]) = v;
      params[keys[k]] = v;
    }
    const std::string id = case_id(c);
    model["name"] = model.value("name", std::string("model")) + " [" + id + "]";
    const std::string file = dir + "/cases/" + id + ".json";
    write_file(file, model.dump(2) + "\n");
    index.push_back({{"case", id}, {"model", file}, {"parameters", params}});
    list += file + "\n";
    // next combination: the last key varies fastest
    for (std::size_t k = keys.size(); k-- > 0;) {
      if (++digit[k] < values[k].size()) break;
      digit[k] = 0;
    }
  }
  write_file(dir + "/cases.json", json({{"format", "ase-study-1"}, {"base_model", base_path},
                                        {"cases", index}}).dump(2) + "\n");
  write_file(dir + "/cases.txt", list);
  std::printf("ase_study: %zu cases in %s/cases (list: %s/cases.txt)\n", count, dir.c_str(),
              dir.c_str());
  return 0;
}

bool file_exists(const std::string& path) {
  std::ifstream in(path);
  return bool(in);
}

// A number, or empty for null / absent.
std::string csv_number(const json& j, const std::vector<std::string>& path) {
  const json* node = &j;
  for (const auto& p : path) {
    if (!node->is_object() || !node->contains(p)) return "";
    node = &(*node)[p];
  }
  if (!node->is_number()) return "";
  std::ostringstream os;
  os << std::setprecision(17) << node->get<double>();
  return os.str();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

int merge(const std::string& dir) {
  const json index = read_json(dir + "/cases.json");
  if (!index.is_object() || index.value("format", "") != "ase-study-1" || !index.contains("cases"))
    throw Failure(3, "'" + dir + "/cases.json' is not an ase_study index (run 'ase_study generate')");
  json merged = json::array();
  std::vector<std::string> keys;
  if (!index["cases"].empty())
    for (const auto& [k, v] : index["cases"][0]["parameters"].items()) keys.push_back(k);
  std::string csv = "case";
  for (const auto& k : keys) csv += "," + csv_field(k);
  csv += ",exit_code,open_loop_flutter_velocity,closed_loop_flutter_velocity,status\n";
  std::size_t bad = 0, nonzero = 0;
  for (const auto& c : index["cases"]) {
    const std::string id = c.at("case").get<std::string>();
    const std::string res = dir + "/results/" + id + ".json", rc = dir + "/results/" + id + ".rc";
    json entry = c;
    int code = -1;
    if (file_exists(rc)) {
      std::ifstream in(rc);
      in >> code;
    }
    std::string status = "ok";
    if (file_exists(res)) {
      const json r = read_json(res);
      entry["results"] = r;
      if (code < 0 && r.contains("exit_code") && r["exit_code"].is_number_integer())
        code = r["exit_code"].get<int>();
      if (code != 0) status = "exit code " + std::to_string(code);
      if (code != 0) ++nonzero;
    } else {
      status = code < 0 ? "no result (not run yet?)" : "no result, exit code " + std::to_string(code);
      ++bad;
    }
    entry["exit_code"] = code < 0 ? json(nullptr) : json(code);
    entry["status"] = status;
    csv += csv_field(id);
    for (const auto& k : keys) csv += "," + csv_field(c["parameters"][k].dump());
    const json r = entry.value("results", json::object());
    csv += "," + (code < 0 ? std::string() : std::to_string(code)) + "," +
           csv_number(r, {"flutter", "open_loop", "first_flutter_velocity"}) + "," +
           csv_number(r, {"flutter", "closed_loop", "first_flutter_velocity"}) + "," +
           csv_field(status) + "\n";
    merged.push_back(entry);
  }
  write_file(dir + "/study-results.json",
             json({{"format", "ase-study-results-1"}, {"base_model", index.value("base_model", "")},
                   {"cases", merged}}).dump(2) + "\n");
  write_file(dir + "/study-summary.csv", csv);
  std::printf("ase_study: %zu cases merged into %s/study-results.json and %s/study-summary.csv; "
              "%zu with a non-zero exit code, %zu without a result\n",
              merged.size(), dir.c_str(), dir.c_str(), nonzero, bad);
  return bad == 0 ? 0 : 4;
}

const char* usage =
    "usage: ase_study generate BASE_MODEL.json STUDY.json DIR\n"
    "       ase_study merge DIR\n"
    "(docs/scale-out.md; DIR/cases and DIR/results must exist)\n";

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> a(argv + 1, argv + argc);
  try {
    if (a.size() == 4 && a[0] == "generate") return generate(a[1], a[2], a[3]);
    if (a.size() == 2 && a[0] == "merge") return merge(a[1]);
    std::fputs(usage, a.empty() || a[0] == "-h" || a[0] == "--help" ? stdout : stderr);
    return a.empty() || a[0] == "-h" || a[0] == "--help" ? 0 : 2;
  } catch (const Failure& f) {
    std::fprintf(stderr, "ase_study: %s\n", f.what());
    return f.code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ase_study: %s\n", e.what());
    return 3;
  }
}
