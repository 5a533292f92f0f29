// The `ase` program's answer in a few lines of C++: read a model file, analyze, print
// the flutter speed and the gust RMS (README, "The analysis in one call").
//   ase_analyze_model MODEL.json      (default: examples/models/typical-section-3dof-control.json)
#include <ase/analysis/pipeline.hpp>
#include <ase/io/model.hpp>  // read_model (needs ase::io)

#include <cstdio>
#include <iostream>
#include <string>

int main(int argc, char** argv) try {
  const std::string file = argc > 1 ? argv[1] : ASE_EXAMPLE_MODEL;
  const ase::analysis::Problem problem = ase::io::read_model(file);
  ase::analysis::AnalysisOptions options;  // everything the model asks for, one thread
  const ase::analysis::AnalysisResult r = ase::analysis::analyze(problem, options);

  if (r.flutter && r.flutter->open_loop.first_flutter_velocity)
    std::cout << "open-loop flutter speed " << *r.flutter->open_loop.first_flutter_velocity << " ("
              << (r.flutter->validation && r.flutter->validation->validated ? "validated against p-k" : "not validated")
              << ")\n";
  if (r.flutter && r.flutter->closed_loop && r.flutter->closed_loop->first_flutter_velocity)
    std::cout << "closed-loop flutter speed " << *r.flutter->closed_loop->first_flutter_velocity << "\n";
  if (r.gust && r.gust->status == ase::Status::ok)
    for (Eigen::Index i = 0; i < r.gust->rms.size(); ++i)
      std::cout << "gust RMS of " << r.gust->names[size_t(i)] << ": " << r.gust->rms(i) << "\n";
  for (const ase::analysis::Finding& f : r.findings) std::cout << "note: " << f.text << "\n";
  return r.status == ase::Status::ok ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "analyze_model: %s\n", e.what());
  return 2;
}
