#pragma once
// `ase optimize` (optimize.cpp), called by main.cpp for the command `optimize`.
#include <string>
#include <vector>

namespace ase_cli {
/// The command `optimize`: args[0] is "optimize", then MODEL.json and its options. Returns the exit code.
int optimize_main(const std::vector<std::string>& args);
}  // namespace ase_cli
