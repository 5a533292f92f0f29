// Tests of ase/models/theodorsen_laplace.hpp: K0, K1 of complex argument against
// reference values, Theodorsen's function on the imaginary axis against theodorsen(k),
// its continuation across the cut, and the exact Laplace-domain roots of the typical
// section (fixed and free plunge) against the k-method flutter answer.
#include "support/catch.hpp"

#include <cmath>
#include <complex>

#include <Eigen/Dense>

#include "ase/flutter/k_method.hpp"
#include "ase/models/theodorsen_laplace.hpp"

using cd = std::complex<double>;
namespace md = ase::models;

// Reference values: mpmath 1.3.0, mp.dps = 40, besselk(0, z) and besselk(1, z), rounded
// to 17 digits (python3 -c "import mpmath as mp; mp.mp.dps=40; print(mp.besselk(0, z))").
// The points cover the three methods of bessel_k01: the series (|z| <= 2, and near the
// negative real axis up to |z| = 17), the trapezoidal integral and the asymptotic expansion.
static const double k_reference[][6] = {
    {0.1, 0.0, 2.4270690247020166, 0.0, 9.8538447808706056, 0.0},
{0.5, 0.3, 0.76067977866595654, -0.43410456982107325, 1.0955258713956809, -0.94472266890989855},
{1.9, -1.2, 0.013320337521770963, 0.11916286758113684, 0.0033603780193264036, 0.14175572493311694},
{-0.3, 0.4, 0.64384645041666543, -2.2810559316202415, -1.4674786630124903, -2.1832173707337793},
{-1.5, 0.2, -0.40771522297999198, -5.0565535324292901, -0.88445843719566197, -3.1145607983963143},
{-1.5, 0.001, 0.21072136763797772, -5.1730545291291355, -0.28050480291364794, -3.0843935826137073},
{2.5, 0.0, 0.062347553200366186, 0.0, 0.073890816347747064, 0.0},
{3.0, 4.0, -0.007239051213570155, 0.026510418350267677, -0.0056734204013233075, 0.028666936579007819},
{-2.0, 3.0, -3.0611474434183993, 3.896637516747624, -2.364409914921838, 4.0005534107601028},
{-3.5, 1.0, -16.926295001363857, -14.963668334772016, -15.22828889607875, -12.054808382098691},
{-3.0, 0.01, -0.089460012038705709, -15.332500906040275, -0.1520868559441607, -12.419856636799491},
{0.2, 5.0, 0.3916548175292138, 0.23588544403293733, 0.41828259576752662, 0.19930284478585754},
{-0.2, 5.0, 0.59889256629569292, 0.32910210593894712, 0.63206859070777182, 0.26989709153732628},
{0.01, 0.8, 0.14205332515213873, -1.3140111844672661, -0.56155720428024448, -1.5302592549180203},
{10.0, 10.0, -8.5995322049402432e-6, 1.2334791571650979e-5, -8.5132483984864228e-6, 1.285270896727941e-5},
{-8.0, 6.0, 686.7442548603896, -976.11918027707027, 628.5009549925354, -958.30947843009108},
{-12.0, 2.0, -55625.957227412874, 19976.773696912581, -53181.301434151357, 19542.870664491153},
{-20.0, 1.0, -113168476.25054722, -76777195.243905039, -110407645.50100975, -74692533.094629528},
{-25.0, 0.5, -8535254848.5725549, -16005924216.026203, -8369376381.4519764, -15679114493.767308},
{0.0, 30.0, 0.18424770448213161, 0.13566651136177991, 0.18653373296118207, 0.13261537628303555},
{-0.05, 30.0, 0.19381424872352533, 0.14246175210505581, 0.19620950592680312, 0.13924812630064344},
{0.0, 0.7, 0.29949577065178877, -1.3841871189929111, -0.51678530234228775, -1.7329808463294508},
{6.0, -0.1, 0.0012366620571425887, 0.0001341211621517718, 0.0013357989497924406, 0.00014649280975708225},
{0.0001, 0.0001, 8.9796983012816132, -0.78539811349895682, 4999.9994867451779, -5000.0004347150078},
{0.0, 3.0, -0.59195461148071114, 0.40848865553578915, -0.53259256661944419, 0.50999739386720532},
{-0.001, 3.0, -0.59248741507142365, 0.40899894603843025, -0.53301466116552758, 0.51058371045455811},
};

TEST_CASE("bessel_k01: K0 and K1 of complex z to 1e-14 of mpmath", "[models][laplace]") {
  double worst = 0;
  for (const auto& r : k_reference) {
    cd k0, k1;
    md::bessel_k01(cd(r[0], r[1]), k0, k1);
    const cd e0(r[2], r[3]), e1(r[4], r[5]);
    CAPTURE(r[0], r[1]);
    CHECK(std::abs(k0 - e0) <= 1e-14 * std::abs(e0));
    CHECK(std::abs(k1 - e1) <= 1e-14 * std::abs(e1));
    worst = std::max({worst, std::abs(k0 - e0) / std::abs(e0), std::abs(k1 - e1) / std::abs(e1)});
  }
  CHECK(worst < 1e-14);
  // the Wronskian I0 K1 + I1 K0 = 1/z where the I series is accurate
  for (const cd z : {cd(0.3, 0.2), cd(1.5, -1.0), cd(-2.5, 0.3), cd(3.0, 0.5)}) {
    cd k0, k1, i0, i1;
    md::bessel_k01(z, k0, k1);
    md::bessel_i01(z, i0, i1);
    CHECK(std::abs((i0 * k1 + i1 * k0) * z - 1.0) < 1e-13);
  }
  cd a, b;
  REQUIRE_THROWS_WITH(md::bessel_k01(cd(0.0, 0.0), a, b), ASE_CONTAINS("argument 'z'"));
}

TEST_CASE("theodorsen_laplace: C(ik) is theodorsen(k); values off the axis; the continuation across the cut",
          "[models][laplace]") {
  for (double k = 1e-3; k < 20; k *= 1.37) {
    CAPTURE(k);
    CHECK(std::abs(md::theodorsen_laplace(cd(0.0, k)) - md::theodorsen(k)) < 1e-13);
  }
  CHECK(md::theodorsen_laplace(cd(0.0, 0.0)) == cd(1.0, 0.0));
  // mpmath (as above): C = K1/(K0 + K1)
  const double ref[][4] = {{-0.1, 0.5, 0.58040342816845448, -0.1718644560872761},
                           {-0.3, 0.05, 0.48003644257358091, -0.54265432558502325},
                           {0.2, 1.5, 0.52820732734202427, -0.068283847994617262},
                           {-1.0, 2.0, 0.48603184622985453, -0.056673483704432599},
                           {-0.05, 0.01, 1.0962806600648224, -0.22474645914219144}};
  for (const auto& r : ref) {
    const cd c = md::theodorsen_laplace(cd(r[0], r[1])), e(r[2], r[3]);
    CHECK(std::abs(c - e) < 1e-13 * std::abs(e));
  }
  // conjugate symmetry of the principal branch; the upper continuation is continuous
  // across the negative real axis and differs from the principal value below it
  const cd z(-0.4, 0.3);
  CHECK(std::abs(md::theodorsen_laplace(std::conj(z)) - std::conj(md::theodorsen_laplace(z))) < 1e-14);
  const cd above = md::theodorsen_laplace_upper(cd(-0.4, 1e-9)), below = md::theodorsen_laplace_upper(cd(-0.4, -1e-9));
  CHECK(std::abs(above - below) < 1e-7);
  CHECK(std::abs(md::theodorsen_laplace(cd(-0.4, -1e-9)) - below) > 0.1);
  REQUIRE_THROWS_WITH(md::theodorsen_laplace(cd(std::nan(""), 0)), ASE_CONTAINS("argument 'pbar'"));
}

TEST_CASE("typical_section_q_laplace: Q(ik) of typical_section() on the imaginary axis", "[models][laplace]") {
  for (const md::FlapKind f : {md::FlapKind::none, md::FlapKind::structural}) {
    md::TypicalSectionParams p;
    p.flap = f;
    p.omega_beta_ratio = 1.5;
    const Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(7, 0.05, 3.0);
    const md::ModelData m = md::typical_section(p, k);
    for (Eigen::Index i = 0; i < k.size(); ++i) {
      const Eigen::MatrixXcd q = md::typical_section_q_laplace(p, cd(0.0, k(i)));
      const Eigen::MatrixXcd e = m.table.Q[size_t(i)].topLeftCorner(q.rows(), q.cols());
      CHECK((q - e).norm() <= 1e-13 * e.norm());
    }
  }
}

TEST_CASE("typical_section_laplace_locus: roots on the axis at the k-method flutter speed, residuals at "
          "round-off, continuous in V; the free-plunge section",
          "[models][laplace]") {
  for (const double ratio : {0.4, 0.0}) {
    CAPTURE(ratio);
    md::TypicalSectionParams p;
    p.omega_ratio = ratio;
    const md::ModelData m = md::typical_section(p, Eigen::VectorXd::LinSpaced(5, 0.0, 2.0));
    const ase::flutter::KMethodResult kr = ase::flutter::k_method(m);
    REQUIRE(kr.status == ase::Status::ok);
    // published/exact: the default section flutters at U/(b ω_α) = 2.18 (test_typical_section)
    Eigen::VectorXd V(6);
    V << 0.5, 1.0, 1.5, 0.95 * kr.speed, kr.speed, 1.05 * kr.speed;
    const md::LaplaceLocus L = md::typical_section_laplace_locus(p, V);
    REQUIRE(L.status == ase::Status::ok);
    const Eigen::Index nr = ratio > 0 ? 2 : 3;
    REQUIRE(L.roots.rows() == nr);
    CHECK(L.residual.maxCoeff() < 1e-13);
    // the flutter root: on the imaginary axis at ω_f, stable below, unstable above
    Eigen::Index fl = -1;
    for (Eigen::Index r = 0; r < nr; ++r)
      if (!L.exact_zero[size_t(r)] && std::abs(L.roots(r, 4).real()) < 1e-10) fl = r;
    REQUIRE(fl >= 0);
    CHECK_THAT(L.roots(fl, 4).imag(), ase_test::WithinRel(kr.frequency, 1e-8));
    CHECK(L.roots(fl, 3).real() < 0);
    CHECK(L.roots(fl, 5).real() > 0);
    // every root at V < V_f is stable; continuity: a second locus on a finer grid has the same roots
    for (Eigen::Index j = 0; j < 4; ++j)
      for (Eigen::Index r = 0; r < nr; ++r)
        if (!L.exact_zero[size_t(r)]) CHECK(L.roots(r, j).real() < 0);
    const md::LaplaceLocus L2 = md::typical_section_laplace_locus(p, V, 160);
    REQUIRE(L2.status == ase::Status::ok);
    CHECK((L2.roots - L.roots).cwiseAbs().maxCoeff() < 1e-12);
    // starting from other roots at one velocity gives the same roots (no continuation)
    const md::LaplaceRoots R = md::typical_section_laplace_roots(p, V(2), L.roots.col(2) * cd(1.0, 0.01));
    REQUIRE(R.status == ase::Status::ok);
    CHECK((R.roots - L.roots.col(2)).cwiseAbs().maxCoeff() < 1e-12);
    if (ratio == 0.0) {
      // the free plunge: the exact zero root, and a heavily damped root that leaves the
      // real axis (s b / V -> -2/(μ+1) as V -> 0); the det with the plunge column / s
      CHECK(L.exact_zero[1]);
      CHECK(L.roots(1, 0) == cd(0.0, 0.0));
      const cd slow = L.roots(2, 0) * p.semichord / V(0);
      CHECK(slow.real() < 0);
      CHECK(std::abs(slow.real() + 2.0 / (p.mu + 1.0)) < 0.3 * 2.0 / (p.mu + 1.0));
    }
  }
  md::TypicalSectionParams p;
  REQUIRE_THROWS_WITH(md::typical_section_laplace_roots(p, 1.0, Eigen::VectorXcd::Zero(3)),
                      ASE_CONTAINS("argument 'starts'"));
  REQUIRE_THROWS_WITH(md::typical_section_laplace_locus(p, Eigen::VectorXd::Zero(0)),
                      ASE_CONTAINS("argument 'velocities'"));
}
