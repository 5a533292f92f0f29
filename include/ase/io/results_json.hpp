#pragma once
/// \file results_json.hpp
/// \brief The results JSON (docs/results-format.md), written from an analysis::AnalysisResult
/// in one place (needs nlohmann/json, target ase::io).
///
/// \code
/// const ase::analysis::Problem p = ase::io::read_model("model.json");
/// const ase::analysis::AnalysisResult r = ase::analysis::analyze(p, {});
/// std::cout << ase::io::to_json(r).dump(2) << "\n";   // "rfa", "flutter", "margins", "gust"
/// \endcode

#include <string>
#include <vector>

#include <nlohmann/json.hpp>  // the functions return ordered_json; RunInfo holds one

#include "ase/core/config.hpp"

// The results are named by reference only: a translation unit that has a result has its
// header (analysis/results.hpp, analysis/vehicle.hpp), and one that includes this header
// does not pay for every analysis's declarations.
namespace ase::analysis {
struct AnalysisResult;
struct VehicleExport;
}  // namespace ase::analysis

namespace ase::io {

/// \brief The analyses of a result as JSON, in the order of the results file:
/// "rfa", then "flutter", "margins", "gust" where computed (docs/results-format.md).
ASE_INLINE nlohmann::ordered_json to_json(const analysis::AnalysisResult& r);

/// \brief What the results file holds besides the analyses (the program's run).
struct RunInfo {
  std::string model;                  ///< model name (or file)
  std::string command;                ///< run, fit, flutter, margins, gust
  std::vector<std::string> warnings;  ///< from the model reader
  nlohmann::ordered_json state_space; ///< the export summary (null: none)
  std::vector<std::string> plots;     ///< files written
  int exit_code = 0;
  std::vector<std::string> exit_reasons;
};

/// \brief The whole results file (format ase-results-1, docs/results-format.md).
ASE_INLINE nlohmann::ordered_json results_document(const analysis::AnalysisResult& r, const RunInfo& run);

/// \brief The exported vehicle (format ase-state-space-1) at V, with density and semichord.
ASE_INLINE nlohmann::ordered_json state_space_json(const analysis::VehicleExport& e, double V, double density,
                                                  double semichord);

}  // namespace ase::io

#if !ASE_COMPILED
#include "ase/io/results_json-inl.hpp"
#endif
