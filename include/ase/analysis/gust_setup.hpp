#pragma once
/// \file gust_setup.hpp
/// \brief The gust analysis of a problem (ch. 7): the gust loop closed with the kernel (7.9),
/// the filter and the response rows of a request, one evaluation (7.20)-(7.22), (7.26)-(7.28)
/// and its design derivative.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ase/core/config.hpp"
#include "ase/analysis/vehicle.hpp"
#include "ase/gust/request.hpp"
#include "ase/gust/response.hpp"
#include "ase/gust/spectrum.hpp"

namespace ase::analysis {

/// \brief One linear system with the split inputs [u (nc columns); w (2 columns)]: the
/// gain-open vehicle with the rows the gains read (Cv, Dv) and response rows (Cz, Dz).
struct GustPlantMatrices {
  Eigen::MatrixXd A, B;    ///< n x n, n x (nc + 2)
  Eigen::MatrixXd Cv, Dv;  ///< rows read by the gains (ny x n, ny x (nc + 2))
  Eigen::MatrixXd Cz, Dz;  ///< response rows (nz x n, nz x (nc + 2))
};

/// \brief The system the gust filter drives, x' = A x + Bw [w; w'], z = C x + CG [w; w']:
/// the loop u = G y closed by the kernel (4.33) with the gust columns (7.9):
/// Abar = A + Bc K Cv, Bbar_w = Bw + Bc K Dvw, C_R = Cz + Dzc K Cv, C_GR = Dzw + Dzc K Dvw
/// with K = G (I - Dc G)^-1.
struct GustLoop {
  Eigen::MatrixXd A, Bw, C, CG;  ///< empty when ill_posed
  Eigen::MatrixXd K;             ///< G (I - Dc G)^-1, empty for the open loop
  bool closed = false;
  bool ill_posed = false;        ///< I - Dc G fails the kernel's well-posedness test
  std::string message;           ///< why, when ill_posed
  statespace::ClosedLoop<double> loop;       ///< the kernel's closed loop of (A, Bc, Cv, Dc) (closed only)
};

/// \brief Closes u = G y (G empty: open loop) with the kernel; nc = number of u columns.
ASE_INLINE GustLoop gust_loop(const GustPlantMatrices& m, const Eigen::MatrixXd& G, Eigen::Index nc);

/// \brief Derivative of gust_loop() in the direction d (same shapes as m): the kernel's
/// closed_loop_matrix_derivative for Abar and closed_loop_gain_factor_derivative for dK.
ASE_INLINE GustLoop gust_loop_derivative(const GustPlantMatrices& m, const GustLoop& loop, const GustPlantMatrices& d,
                              Eigen::Index nc);

namespace detail {

/// What one gust evaluation needs besides the structure.
struct GustSetup {
  gust::FilterKind kind = gust::FilterKind::dryden;
  gust::GustParams params;
  statespace::StateSpace<double, Eigen::Dynamic, 1, 2> filter;
  std::vector<Eigen::Index> sensor_rows;   // selected sensors (rows of the plant)
  std::vector<Eigen::Index> control_rows;  // selected control outputs (rows of the vehicle)
  std::vector<std::string> names;          // sensors, control outputs, then section loads
  bool loads = false;
};

ASE_INLINE GustSetup gust_setup(const Problem& p);

/// Response rows [sensors; control outputs] of P (plant or augmented plant) and its vehicle v.
ASE_INLINE void response_rows(const GustSetup& u, const statespace::StateSpace<double>& P, const statespace::StateSpace<double>& v, Eigen::MatrixXd& Cz,
                   Eigen::MatrixXd& Dz);

/// The reduction (7.23)-(7.24) of a request: mode i's displacement is state i of x_1.
inline gust::Reduction rigid_body_reduction(const GustRequest& g) {
  gust::Reduction r;
  r.remove_states = g.delete_modes;
  r.eliminate_zero_root = g.zero_root_mode >= 0;
  r.zero_root_state = g.zero_root_mode;
  r.zero_root_tol = g.zero_root_tol;
  return r;
}

/// One evaluation of the gust pipeline on a structure (7.20)-(7.22), (7.26)-(7.28).
struct GustEval {
  statespace::AeroelasticPlant<double> plant;
  bool augmented = false;
  statespace::StateSpace<double> P, v;  // plant or augmented plant; gain-open vehicle with its gust columns
  statespace::Vehicle<double> vehicle;  // the gain-open vehicle (4.28)-(4.29), (7.8)
  GustPlantMatrices m;
  GustLoop loop;
  Eigen::Index ncu = 0;  // columns of u
  gust::GustSystem<double> sys;      // (7.20)-(7.22)
  gust::ReducedSystem<double> red;   // (7.24) when p.gust->reduces()
  bool reduced = false;
  gust::GustResponse<double> resp;   // of the analysed system (analysed())
  FlightCondition fc;
  /// The system whose covariance is computed: (7.24) if reduced, else (7.20)-(7.22).
  const gust::GustSystem<double>& analysed() const noexcept { return reduced ? red.system : sys; }
  Status status = Status::ok;
  std::string message;
};

ASE_INLINE GustEval gust_eval(const Problem& p, const rfa::FitResult<double>& f, const modal::GeneralizedMatrices<double>& g,
                   const GustSetup& u);

/// d[A_1] and d[C_1] of (7.20)-(7.22) for a structural design variable: d A_p^(2) (4.36)
/// expanded into the plant rows, through the vehicle and the closed loop, the gust filter
/// (constant) and the load rows.
ASE_INLINE void gust_system_derivative(const Problem& p, const rfa::FitResult<double>& f, const GustSetup& u, const GustEval& e,
                            const DesignVariable& d, Eigen::MatrixXd& dA1, Eigen::MatrixXd& dC1);

/// d[A_1] and d[C_1] of (7.20)-(7.22) from a derivative `vd` of the gain-open vehicle of `e`
/// (of the structure, or of a control element): through the closed loop, the gust filter
/// (constant) and the load rows P_L = P_L^a - M_Lh ξ̈ - M_Lc δ̈, whose ξ̈ = A_1(ξ̇ rows) x_1
/// moves with A_1 and, for `dMLh` (n_L x n_h; empty = zero), with M_Lh. `MLh`: M_Lh of e's structure.
ASE_INLINE void gust_system_derivative(const rfa::FitResult<double>& f, const GustSetup& u, const GustEval& e,
                            const statespace::VehicleDerivative<double>& vd, const Eigen::MatrixXd& MLh,
                            const Eigen::MatrixXd& dMLh, Eigen::MatrixXd& dA1, Eigen::MatrixXd& dC1);

}  // namespace detail

}  // namespace ase::analysis

#if !ASE_COMPILED
#include "ase/analysis/gust_setup-inl.hpp"
#endif
