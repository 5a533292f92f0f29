#pragma once
// The gust input carried through the positive-feedback closed loop of the
// `ase` program (Eqs. 4.30-4.33 with the gust columns of 7.7-7.9), and its
// derivative for the sensitivities (7.29)-(7.30). Plain double matrices; kept
// apart from pipeline.hpp so that a small check program can test it.
//
// Gain-open vehicle:  x' = A x + Bc u + Bw w,   y = Cv x + Dc u + Dvw w   (y: what the gains read)
// Responses:          z = Cz x + Dzc u + Dzw w                              (sensors, control outputs)
// Feedback:           u = G y   (positive, Eq. 4.30)
//
// The loop itself is closed by the library kernel ase::closed_loop (statespace/closed_loop.hpp):
// its well-posedness test and status, K and Abar; the gust columns and response rows here.
// y = Cv x + Dc G y + Dvw w  =>  y = L^-1 (Cv x + Dvw w),  L = I - Dc G,  and with K = G L^-1:
//   Abar   = A  + Bc  K Cv        Bbar_w = Bw  + Bc  K Dvw      (4.33 with the gust input)
//   C_R    = Cz + Dzc K Cv        C_GR   = Dzw + Dzc K Dvw
// Derivatives (dL = -dDc G, so d(L^-1) = L^-1 dDc G L^-1 and dK = K dDc K):
//   dAbar = dA + dBc K Cv + Bc dK Cv + Bc K dCv, and alike for the other three.
#include <limits>
#include <string>

#include <Eigen/Dense>

#include <ase/statespace/closed_loop.hpp>

namespace ase_cli {

/// One linear system with the split inputs [u (nc columns); w (2 columns)].
struct GustPlantMatrices {
  Eigen::MatrixXd A, B;    ///< n x n, n x (nc + 2)
  Eigen::MatrixXd Cv, Dv;  ///< rows read by the gains (ny x n, ny x (nc + 2))
  Eigen::MatrixXd Cz, Dz;  ///< response rows (nz x n, nz x (nc + 2))
};

/// The system the gust filter drives: x' = A x + Bw [w; w'], z = C x + CG [w; w'].
struct GustLoop {
  Eigen::MatrixXd A, Bw, C, CG;  ///< empty when ill_posed
  Eigen::MatrixXd K;  ///< G (I - Dc G)^-1, empty for the open loop
  bool closed = false;
  bool ill_posed = false;  ///< I - Dc G fails the kernel's well-posedness test
  std::string message;     ///< why, when ill_posed
  ase::ClosedLoop<double> loop;  ///< the kernel's closed loop of (A, Bc, Cv, Dc) (closed only)
};

/// Closes u = G y (G empty: open loop, u = 0) with the library kernel ase::closed_loop.
/// nc = number of u columns.
inline GustLoop gust_loop(const GustPlantMatrices& m, const Eigen::MatrixXd& G, Eigen::Index nc) {
  GustLoop r;
  const Eigen::Index nw = m.B.cols() - nc;
  r.A = m.A;
  r.Bw = m.B.rightCols(nw);
  r.C = m.Cz;
  r.CG = m.Dz.rightCols(nw);
  if (G.size() == 0) return r;
  r.closed = true;
  r.loop = ase::closed_loop(m.A, m.B.leftCols(nc), m.Cv, m.Dv.leftCols(nc), G);
  if (!r.loop.ok()) {  // never hand back the open loop in its place
    r.ill_posed = true;
    r.message = r.loop.message;
    r.A.resize(0, 0);
    r.Bw.resize(0, 0);
    r.C.resize(0, 0);
    r.CG.resize(0, 0);
    return r;
  }
  r.K = r.loop.K;
  const Eigen::MatrixXd KC = r.K * m.Cv, KD = r.K * m.Dv.rightCols(nw);
  r.A = r.loop.A;
  r.Bw.noalias() += r.loop.BGL * m.Dv.rightCols(nw);
  r.C.noalias() += m.Dz.leftCols(nc) * KC;
  r.CG.noalias() += m.Dz.leftCols(nc) * KD;
  return r;
}

/// Derivative of gust_loop() in the direction d (same shapes as m): the kernel's
/// closed_loop_matrix_derivative for Abar and closed_loop_gain_factor_derivative for dK.
inline GustLoop gust_loop_derivative(const GustPlantMatrices& m, const GustLoop& loop,
                                     const GustPlantMatrices& d, Eigen::Index nc) {
  GustLoop r;
  const Eigen::Index nw = m.B.cols() - nc;
  r.A = d.A;
  r.Bw = d.B.rightCols(nw);
  r.C = d.Cz;
  r.CG = d.Dz.rightCols(nw);
  if (!loop.closed) return r;
  const Eigen::MatrixXd& K = loop.K;
  const Eigen::MatrixXd dDc = d.Dv.leftCols(nc);
  const Eigen::MatrixXd dK = ase::closed_loop_gain_factor_derivative(loop.loop, dDc, Eigen::MatrixXd());
  const Eigen::MatrixXd Cv = m.Cv, Dw = m.Dv.rightCols(nw), dCv = d.Cv, dDw = d.Dv.rightCols(nw);
  const Eigen::MatrixXd KC = K * Cv, KD = K * Dw;
  const Eigen::MatrixXd dKC = dK * Cv + K * dCv, dKD = dK * Dw + K * dDw;
  r.A = ase::closed_loop_matrix_derivative(loop.loop, d.A, Eigen::MatrixXd(d.B.leftCols(nc)), dCv, dDc,
                                           Eigen::MatrixXd());
  r.Bw.noalias() += d.B.leftCols(nc) * KD + m.B.leftCols(nc) * dKD;
  r.C.noalias() += d.Dz.leftCols(nc) * KC + m.Dz.leftCols(nc) * dKC;
  r.CG.noalias() += d.Dz.leftCols(nc) * KD + m.Dz.leftCols(nc) * dKD;
  r.closed = true;
  return r;
}

}  // namespace ase_cli
