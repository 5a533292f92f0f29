// A consumer of ase: uses the core header and a dual-number derivative (the umbrella
// header is compiled by the C++20 check; here only the embedding is under test).
#include <ase/core.hpp>
#if ASE_CONSUMER_IO
#include <ase/analysis/results.hpp>  // the results the document is written from
#include <ase/io.hpp>
#endif

#include <cmath>
#include <iostream>

int main() {
  using D = ase::dual<double, 1>;
  const D x = D::variable(0.5, 0);
  const D y = sin(x) * exp(x);
  const double exact = std::cos(0.5) * std::exp(0.5) + std::sin(0.5) * std::exp(0.5);
  std::cout << "ase " << ase::version() << ": d/dx sin(x)e^x at 0.5 = " << y.derivative(0)
            << " (exact " << exact << ")\n";
  if (!(std::abs(y.derivative(0) - exact) < 1e-14)) return 1;
#if ASE_CONSUMER_IO
  // ase::io from the package: a model file read, an OUTPUT4 round trip, a results document
  const ase::analysis::Problem p = ase::io::read_model(ASE_CONSUMER_MODEL);
  const Eigen::MatrixXd K = p.structure.Khh;
  const ase::io::Op4File f = ase::io::parse_op4(ase::io::write_op4_string({ase::io::Op4Matrix::from_real("KHH", K)}));
  const std::string doc = ase::io::results_document(ase::analysis::AnalysisResult{}, ase::io::RunInfo{}).dump();
  std::cout << "ase::io: " << p.table.nh << " modes, " << p.table.k.size() << " k; OUTPUT4 round trip "
            << (f.get("KHH").real() == K ? "exact" : "differs") << "; results document of " << doc.size() << " bytes\n";
  if (p.table.nh != 2 || !(f.get("KHH").real() == K) || doc.find("ase-results-1") == std::string::npos) return 1;
#endif
  return 0;
}
