#pragma once
/// \file request.hpp
/// \brief What a continuous-gust analysis (ch. 7) is asked for: the turbulence model and
/// its parameters, the outputs, and the rigid-body reduction (7.23)-(7.24) of a free-free
/// model. One type for the model-file reader and the analysis pipeline
/// (analysis::Problem::gust, what io::read_model returns; analysis::GustRequest).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ase/gust/spectrum.hpp"

namespace ase::gust {

/// \brief A continuous-gust request (ch. 7). Model-file keys (docs/model-format.md) in
/// parentheses.
struct Request {
  FilterKind filter = FilterKind::dryden;  ///< ("model") dryden or von_karman_4
  double scale_length = 0.0;  ///< ("scale_length") L_g, units of length
  double sigma = 1.0;         ///< ("rms") RMS gust velocity σ_w
  double velocity = 0.0;      ///< ("velocity") flight velocity of the analysis
  /// ("lowpass") low-pass break frequency a of the gust filter (7.16), rad/s; 0: 10 times
  /// the highest natural frequency of the structure, \f$10\sqrt{\lambda_{max}(M_{hh}^{-1}K_{hh})}\f$.
  double lowpass = 0.0;
  std::vector<std::string> outputs;  ///< ("outputs") sensor / control-output names (empty: all)
  /// ("rigid_body.delete_modes") rigid-body reduction (7.23)-(7.24) of a free-free model
  /// before the Lyapunov solve: the displacement states of these modes (rigid X, Y, Z, θ_x
  /// without aerodynamic stiffness: zero columns of A) are deleted. Empty: no deletion.
  std::vector<Eigen::Index> delete_modes;
  /// ("rigid_body.zero_root_mode") the rigid pitch (θ_y) or yaw (θ_z) mode whose zero root
  /// θ = Ż/V (θ_z = -Ẏ/V) is eliminated by the transformation (7.23); -1: none.
  Eigen::Index zero_root_mode = -1;
  /// ("rigid_body.zero_root_tol") the eliminated root must have |λ0| <= tol |A|_F (1e-8: an
  /// exact zero root; fitted data without k = 0 leave a small real root, e.g. 1e-3).
  double zero_root_tol = 1e-8;
  /// True when a reduction is requested.
  bool reduces() const noexcept { return !delete_modes.empty() || zero_root_mode >= 0; }
};

}  // namespace ase::gust
