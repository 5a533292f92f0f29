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
// y = Cv x + Dc G y + Dvw w  =>  y = L^-1 (Cv x + Dvw w),  L = I - Dc G,  and with K = G L^-1:
//   Abar   = A  + Bc  K Cv        Bbar_w = Bw  + Bc  K Dvw      (4.33 with the gust input)
//   C_R    = Cz + Dzc K Cv        C_GR   = Dzw + Dzc K Dvw
// Derivatives (dL = -dDc G, so d(L^-1) = L^-1 dDc G L^-1 and dK = K dDc K):
//   dAbar = dA + dBc K Cv + Bc dK Cv + Bc K dCv, and alike for the other three.
#include <limits>
#include <string>

#include <Eigen/Dense>

namespace ase_cli {

/// One linear system with the split inputs [u (nc columns); w (2 columns)].
struct GustPlantMatrices {
  Eigen::MatrixXd A, B;    ///< n x n, n x (nc + 2)
  Eigen::MatrixXd Cv, Dv;  ///< rows read by the gains (ny x n, ny x (nc + 2))
  Eigen::MatrixXd Cz, Dz;  ///< response rows (nz x n, nz x (nc + 2))
};

/// The system the gust filter drives: x' = A x + Bw [w; w'], z = C x + CG [w; w'].
struct GustLoop {
  Eigen::MatrixXd A, Bw, C, CG;
  Eigen::MatrixXd K;  ///< G (I - Dc G)^-1, empty for the open loop
  bool closed = false;
  bool ill_posed = false;  ///< I - Dc G singular
};

/// Closes u = G y (G empty: open loop, u = 0). nc = number of u columns.
inline GustLoop gust_loop(const GustPlantMatrices& m, const Eigen::MatrixXd& G, Eigen::Index nc) {
  GustLoop r;
  const Eigen::Index nw = m.B.cols() - nc;
  r.A = m.A;
  r.Bw = m.B.rightCols(nw);
  r.C = m.Cz;
  r.CG = m.Dz.rightCols(nw);
  if (G.size() == 0) return r;
  r.closed = true;
  const Eigen::Index ny = m.Cv.rows();
  const Eigen::MatrixXd L = Eigen::MatrixXd::Identity(ny, ny) - m.Dv.leftCols(nc) * G;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(L);
  if (ny > 0 && !(lu.rcond() > 1e3 * std::numeric_limits<double>::epsilon())) {
    r.ill_posed = true;
    return r;
  }
  // K = G L^-1  <=>  K^T = L^-T G^T
  const Eigen::PartialPivLU<Eigen::MatrixXd> lut(Eigen::MatrixXd(L.transpose()));
  r.K = lut.solve(Eigen::MatrixXd(G.transpose())).transpose();
  const Eigen::MatrixXd KC = r.K * m.Cv, KD = r.K * m.Dv.rightCols(nw);
  r.A.noalias() += m.B.leftCols(nc) * KC;
  r.Bw.noalias() += m.B.leftCols(nc) * KD;
  r.C.noalias() += m.Dz.leftCols(nc) * KC;
  r.CG.noalias() += m.Dz.leftCols(nc) * KD;
  return r;
}

/// Derivative of gust_loop() in the direction d (same shapes as m).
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
  const Eigen::MatrixXd dK = K * d.Dv.leftCols(nc) * K;
  const Eigen::MatrixXd Cv = m.Cv, Dw = m.Dv.rightCols(nw), dCv = d.Cv, dDw = d.Dv.rightCols(nw);
  const Eigen::MatrixXd KC = K * Cv, KD = K * Dw;
  const Eigen::MatrixXd dKC = dK * Cv + K * dCv, dKD = dK * Dw + K * dDw;
  r.A.noalias() += d.B.leftCols(nc) * KC + m.B.leftCols(nc) * dKC;
  r.Bw.noalias() += d.B.leftCols(nc) * KD + m.B.leftCols(nc) * dKD;
  r.C.noalias() += d.Dz.leftCols(nc) * KC + m.Dz.leftCols(nc) * dKC;
  r.CG.noalias() += d.Dz.leftCols(nc) * KD + m.Dz.leftCols(nc) * dKD;
  r.closed = true;
  return r;
}

}  // namespace ase_cli
