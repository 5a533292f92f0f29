#pragma once
// The typical-section block of a model file as ase::models parameters: shared by
// the `ase` program (pipeline.hpp) and its checks (gust_check.cpp).
#include <ase/io/model.hpp>
#include <ase/models/typical_section.hpp>

namespace ase_cli {

inline ase::models::TypicalSectionParams section_params(const ase::io::TypicalSectionSpec& t) {
  ase::models::TypicalSectionParams p;
  p.a = t.a;
  p.x_alpha = t.x_alpha;
  p.r_alpha2 = t.r_alpha2;
  p.omega_ratio = t.omega_ratio;
  p.mu = t.mu;
  p.flap = t.flap == "control"      ? ase::models::FlapKind::control
           : t.flap == "structural" ? ase::models::FlapKind::structural
                                    : ase::models::FlapKind::none;
  p.c = t.c;
  p.x_beta = t.x_beta;
  p.r_beta2 = t.r_beta2;
  p.omega_beta_ratio = t.omega_beta_ratio;
  p.gust = t.gust;
  p.loads = t.loads;
  p.gust_reference = t.gust_reference;
  p.semichord = t.semichord;
  p.omega_alpha = t.omega_alpha;
  p.density = t.density;
  p.structural_damping_g = t.structural_damping_g;
  return p;
}

}  // namespace ase_cli
