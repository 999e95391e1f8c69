// Membrane mechanics: every force against a central finite difference of its energy, the
// invariances of an isolated cell, the dihedral sign convention, and the parameter mapping
// against moduli measured on a spring network built from the same functions.
#include "membrane.h"
#include "rbc_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <random>
#include <vector>

using namespace bloodlb;
using namespace bloodlb::membrane;

namespace {
constexpr double PI = 3.14159265358979323846;
// micro units (um, us, pg): kBT at 310 K and the healthy shear modulus of formulas.md
constexpr double KBT = 4.280e-6, MU0 = 6.3e-3, X0 = 1.0 / 2.2;

using Vec = std::vector<double>;
using Energy = std::function<double(const Vec &)>;

// max_k |F_k + dU/dx_k| / max_k |F_k| with dU/dx from central differences of step h
double fd_error(const Energy &U, const Vec &x, const Vec &f, double h)
{
  Vec y = x;
  double err = 0.0, fmax = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    y[k] = x[k] + h;
    const double up = U(y);
    y[k] = x[k] - h;
    const double um = U(y);
    y[k] = x[k];
    err = std::max(err, std::fabs(f[k] + (up - um) / (2.0 * h)));
    fmax = std::max(fmax, std::fabs(f[k]));
  }
  return err / fmax;
}

void report(const char *what, double v) { std::printf("[ measured ] %-56s %.3e\n", what, v); }

MembraneParams healthy(double l0)
{
  MembraneInput in;
  in.mu0 = MU0;
  in.kBT = KBT;
  in.x0 = X0;
  in.m = 2.0;
  in.l0 = l0;
  in.k_c = 2.4e-4;    // 2.4e-19 J
  in.k_a = 50.0 * MU0;
  in.k_d = 1.0 * MU0;
  in.k_v = 0.5;
  return map_parameters(in);
}

WlcPow random_bond(std::mt19937 &g)
{
  std::uniform_real_distribution<double> U(0.5, 2.0);
  WlcPow b;
  b.l_max = U(g);
  b.p = 0.01 * U(g);
  b.kBT = U(g);
  b.m = (g() % 3) + 1.0;    // 1, 2, 3: the log branch and two powers
  b.k_p = 0.05 * U(g);
  return b;
}
}    // namespace

// ---------------------------------------------------------------------------------------------
TEST(Bond, ForceIsMinusEnergyDerivative)
{
  std::mt19937 g(1);
  std::uniform_real_distribution<double> X(0.05, 0.95);
  double worst = 0.0, worst_k = 0.0;
  for (int s = 0; s < 300; ++s) {
    const WlcPow b = random_bond(g);
    const double l = X(g) * b.l_max, h = 1e-6 * b.l_max;
    const double fd = -(wlc_pow_energy(b, l + h) - wlc_pow_energy(b, l - h)) / (2 * h);
    const double f = wlc_pow_force(b, l);
    worst = std::max(worst, std::fabs(f - fd) / std::fabs(f));
    const double kd = -(wlc_pow_force(b, l + h) - wlc_pow_force(b, l - h)) / (2 * h);
    worst_k = std::max(worst_k, std::fabs(wlc_pow_stiffness(b, l) - kd) / std::fabs(kd));
  }
  report("bond: scalar force vs -dU/dl (max rel err)", worst);
  report("bond: stiffness vs -dF/dl (max rel err)", worst_k);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_k, 1e-6);
}

// The force line of formulas.md, written out independently, against -dU_wlc/dl of its energy.
TEST(Bond, FormulasMdWlcForceMatchesEnergy)
{
  WlcPow b;
  b.l_max = 1.3;
  b.p = 0.02;
  b.kBT = 0.7;
  b.k_p = 0.0;    // WLC only
  double worst = 0.0;
  for (double x = 0.05; x < 0.96; x += 0.05) {
    const double l = x * b.l_max, h = 1e-6;
    const double fd = -(wlc_pow_energy(b, l + h) - wlc_pow_energy(b, l - h)) / (2 * h);
    const double md = -(b.kBT / b.p) * (1.0 / (4.0 * (1 - x) * (1 - x)) - 0.25 + x);
    worst = std::max(worst, std::fabs(md - fd) / std::fabs(md));
  }
  report("bond: formulas.md WLC force vs -dU/dl (max rel err)", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(Bond, VectorForces)
{
  std::mt19937 g(2);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> X(0.1, 0.9);
  double worst = 0.0;
  for (int s = 0; s < 100; ++s) {
    const WlcPow b = random_bond(g);
    double d[3] = {N(g), N(g), N(g)};
    const double dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), l = X(g) * b.l_max;
    Vec x = {N(g), N(g), N(g), 0, 0, 0};
    for (int k = 0; k < 3; ++k) x[3 + k] = x[k] + d[k] * l / dn;
    Vec f(6);
    wlc_pow_bond(b, &x[0], &x[3], &f[0], &f[3]);
    for (int k = 0; k < 3; ++k) ASSERT_DOUBLE_EQ(f[k], -f[3 + k]);
    Energy U = [&](const Vec &y) {
      double fi[3], fj[3];
      return wlc_pow_bond(b, &y[0], &y[3], fi, fj);
    };
    worst = std::max(worst, fd_error(U, x, f, 1e-6 * b.l_max));
  }
  report("bond: vector forces vs FD (max rel err)", worst);
  EXPECT_LT(worst, 1e-6);
}

// ---------------------------------------------------------------------------------------------
TEST(LocalArea, FiniteDifference)
{
  std::mt19937 g(3);
  std::normal_distribution<double> N(0.0, 1.0);
  double worst = 0.0;
  for (int s = 0; s < 200; ++s) {
    Vec x(9);
    for (double &v : x) v = N(g);
    const double A = triangle_area(&x[0], &x[3], &x[6]);
    if (A < 0.05) continue;    // nearly collinear: a gradient that FD resolves poorly
    const double A0 = A * (0.5 + std::fabs(N(g))), kd = 1.0 + std::fabs(N(g));
    Vec f(9);
    local_area(kd, A0, &x[0], &x[3], &x[6], &f[0], &f[3], &f[6]);
    Energy U = [&](const Vec &y) {
      double a[3], b[3], c[3];
      return local_area(kd, A0, &y[0], &y[3], &y[6], a, b, c);
    };
    worst = std::max(worst, fd_error(U, x, f, 1e-6));
  }
  report("local area: forces vs FD (max rel err)", worst);
  EXPECT_LT(worst, 1e-6);
}

// A perturbed octahedron: the smallest closed mesh, so A and V are a real cell's.
TEST(AreaVolume, FiniteDifferenceOnOctahedron)
{
  const int T[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                       {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  const double P[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::mt19937 g(4);
  std::normal_distribution<double> N(0.0, 1.0);
  double worst = 0.0;
  for (int s = 0; s < 50; ++s) {
    Vec x(18);
    for (int v = 0; v < 6; ++v)
      for (int d = 0; d < 3; ++d) x[3 * v + d] = P[v][d] + 0.15 * N(g);
    auto totals = [&](const Vec &y) {
      AreaVolume t;
      for (auto &tr : T) accumulate_area_volume(&y[3 * tr[0]], &y[3 * tr[1]], &y[3 * tr[2]], t);
      return t;
    };
    const AreaVolume t0 = totals(x);
    ASSERT_GT(t0.volume, 0.0);    // outward orientation
    AreaVolumeModel mdl;
    mdl.k_a = 1.0 + std::fabs(N(g));
    mdl.A0 = t0.area * (1.0 + 0.2 * N(g));
    mdl.k_v = 1.0 + std::fabs(N(g));
    mdl.V0 = t0.volume * (1.0 + 0.2 * N(g));
    const AreaVolumeCoeff c = area_volume_coeff(mdl, t0);
    Vec f(18, 0.0);
    for (auto &tr : T) {
      double fa[3][3];
      area_volume_forces(c, &x[3 * tr[0]], &x[3 * tr[1]], &x[3 * tr[2]], fa[0], fa[1], fa[2]);
      for (int n = 0; n < 3; ++n)
        for (int d = 0; d < 3; ++d) f[3 * tr[n] + d] += fa[n][d];
    }
    Energy U = [&](const Vec &y) { return area_volume_energy(mdl, totals(y)); };
    worst = std::max(worst, fd_error(U, x, f, 1e-6));
  }
  report("global area+volume: forces vs FD (max rel err)", worst);
  EXPECT_LT(worst, 1e-6);
}

// ---------------------------------------------------------------------------------------------
namespace {
// i and l on either side of the edge j-k at random folds, so theta covers (-pi, pi)
Vec random_dihedral(std::mt19937 &g)
{
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(-PI, PI), H(0.5, 1.5);
  Vec x(12);
  const double a = U(g), b = U(g), hi = H(g), hl = H(g);
  const double ti = 0.5 + 0.3 * N(g), tl = 0.5 + 0.3 * N(g);
  const double pi_[3] = {ti, hi * std::cos(a), hi * std::sin(a)};
  const double pl[3] = {tl, hl * std::cos(b), hl * std::sin(b)};
  const double pj[3] = {0, 0, 0}, pk[3] = {1.0 + 0.2 * N(g), 0, 0};
  // a random rigid rotation and shift, so no component is special
  double q[4] = {N(g), N(g), N(g), N(g)};
  const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double &v : q) v /= qn;
  const double R[3][3] = {
      {1 - 2 * (q[2] * q[2] + q[3] * q[3]), 2 * (q[1] * q[2] - q[0] * q[3]), 2 * (q[1] * q[3] + q[0] * q[2])},
      {2 * (q[1] * q[2] + q[0] * q[3]), 1 - 2 * (q[1] * q[1] + q[3] * q[3]), 2 * (q[2] * q[3] - q[0] * q[1])},
      {2 * (q[1] * q[3] - q[0] * q[2]), 2 * (q[2] * q[3] + q[0] * q[1]), 1 - 2 * (q[1] * q[1] + q[2] * q[2])}};
  const double *P[4] = {pi_, pj, pk, pl};
  const double t[3] = {N(g), N(g), N(g)};
  for (int v = 0; v < 4; ++v)
    for (int d = 0; d < 3; ++d)
      x[3 * v + d] = t[d] + R[d][0] * P[v][0] + R[d][1] * P[v][1] + R[d][2] * P[v][2];
  return x;
}

// IUPAC dihedral of the chain i-j-k-l (trans = pi), written independently of membrane.cpp
double iupac_phi(const double *xi, const double *xj, const double *xk, const double *xl)
{
  double b1[3], b2[3], b3[3];
  for (int d = 0; d < 3; ++d) {
    b1[d] = xj[d] - xi[d];
    b2[d] = xk[d] - xj[d];
    b3[d] = xl[d] - xk[d];
  }
  auto cr = [](const double *a, const double *b, double *r) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
  };
  double n1[3], n2[3];
  cr(b1, b2, n1);
  cr(b2, b3, n2);
  const double L = std::sqrt(b2[0] * b2[0] + b2[1] * b2[1] + b2[2] * b2[2]);
  const double y = L * (b1[0] * n2[0] + b1[1] * n2[1] + b1[2] * n2[2]);
  const double x = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2];
  return std::atan2(y, x);
}
}    // namespace

TEST(Bending, FiniteDifference)
{
  std::mt19937 g(5);
  std::uniform_real_distribution<double> T0(-1.0, 1.0);
  double worst = 0.0;
  for (int s = 0; s < 300; ++s) {
    const Vec x = random_dihedral(g);
    const double kb = 2.0, th0 = T0(g);
    Vec f(12);
    bending(kb, th0, &x[0], &x[3], &x[6], &x[9], &f[0], &f[3], &f[6], &f[9]);
    Energy U = [&](const Vec &y) {
      double a[3], b[3], c[3], d[3];
      return bending(kb, th0, &y[0], &y[3], &y[6], &y[9], a, b, c, d);
    };
    worst = std::max(worst, fd_error(U, x, f, 1e-6));
  }
  report("bending: forces vs FD (max rel err)", worst);
  EXPECT_LT(worst, 1e-6);
}

// The style's algebraic form (cos and sin of theta from the normals, of theta0 given) against
// the transcendental one: energy k_b (1 - cos(theta - theta0)) from atan2, forces -k_b
// sin(theta - theta0) grad theta, for angles all round the circle. (Near-degenerate wings are
// left out: their normals cancel, and the two forms then differ by the rounding of the cross
// products, which FMA contraction makes differ between inlined copies.)
TEST(Bending, AlgebraicFormMatchesAtan2)
{
  std::mt19937 g(11);
  std::uniform_real_distribution<double> T0(-PI, PI);
  double werr = 0.0, ferr = 0.0, cerr = 0.0;
  for (int s = 0; s < 500; ++s) {
    const Vec x = random_dihedral(g);
    const double kb = 1.7, th0 = T0(g);
    const double th = dihedral_theta(&x[0], &x[3], &x[6], &x[9]);
    double c, sn;
    dihedral_cos_sin(&x[0], &x[3], &x[6], &x[9], c, sn);
    cerr = std::max({cerr, std::fabs(c - std::cos(th)), std::fabs(sn - std::sin(th))});
    Vec gr(12), f(12);
    dihedral_theta_gradient(&x[0], &x[3], &x[6], &x[9], &gr[0], &gr[3], &gr[6], &gr[9]);
    const double E = bending_cs(kb, std::cos(th0), std::sin(th0), &x[0], &x[3], &x[6], &x[9],
                                &f[0], &f[3], &f[6], &f[9]);
    werr = std::max(werr, std::fabs(E - kb * (1.0 - std::cos(th - th0))) / kb);

    double fmax = 0.0, e = 0.0;
    for (int k = 0; k < 12; ++k) {
      const double want = -kb * std::sin(th - th0) * gr[k];
      fmax = std::max(fmax, std::fabs(want));
      e = std::max(e, std::fabs(f[k] - want));
    }
    if (fmax > 0.0) ferr = std::max(ferr, e / fmax);
  }
  report("bending_cs vs atan2 form: energy (rel k_b)", werr);
  report("bending_cs vs atan2 form: forces (rel max)", ferr);
  EXPECT_LT(cerr, 1e-14);
  EXPECT_LT(werr, 1e-14);
  EXPECT_LT(ferr, 1e-12);
  // degenerate pair (coincident wing and edge vertex): theta 0 as atan2(0, 0), zero force
  const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, q[3] = {0.5, 1, 0};
  double c, sn, f[12];
  dihedral_cos_sin(q, a, b, a, c, sn);
  EXPECT_EQ(c, 1.0);
  EXPECT_EQ(sn, 0.0);
  const double E = bending_cs(2.0, std::cos(0.4), std::sin(0.4), q, a, b, a, f, f + 3, f + 6, f + 9);
  EXPECT_NEAR(E, 2.0 * (1.0 - std::cos(0.4)), 1e-15);
  for (double v : f) EXPECT_EQ(v, 0.0);
}

// The tangent law (dihedral_coeff ... law tan): forces against finite differences of its energy
// for random dihedrals and rest angles (deviations up to about 160 degrees), its energy against
// the closed form 2 k_b tan^2(d/2) from atan2, the cosine law's small-angle limit k_b d^2/2 to
// O(d^4), and a restoring torque that grows monotonically towards a fold where the cosine law's
// peaks at 90 degrees.
TEST(Bending, TangentLaw)
{
  std::mt19937 g(17);
  std::uniform_real_distribution<double> T0(-1.0, 1.0);
  double worst = 0.0, werr = 0.0;
  int n = 0;
  for (int s = 0; s < 400; ++s) {
    const Vec x = random_dihedral(g);
    const double kb = 2.0, th0 = T0(g);
    const double d = std::remainder(dihedral_theta(&x[0], &x[3], &x[6], &x[9]) - th0, 2.0 * PI);
    if (std::fabs(d) > 2.8) continue;    // within 20 degrees of a fold: stiff, FD needs a smaller step
    ++n;
    Vec f(12);
    const double E = bending(kb, th0, &x[0], &x[3], &x[6], &x[9], &f[0], &f[3], &f[6], &f[9],
                             BendingLaw::tangent);
    werr = std::max(werr, std::fabs(E - 2.0 * kb * std::pow(std::tan(0.5 * d), 2)) / (kb + E));
    Energy U = [&](const Vec &y) {
      double a[3], b[3], c[3], e[3];
      return bending(kb, th0, &y[0], &y[3], &y[6], &y[9], a, b, c, e, BendingLaw::tangent);
    };
    worst = std::max(worst, fd_error(U, x, f, 1e-7));
  }
  report("bending tangent: forces vs FD (max rel err)", worst);
  report("bending tangent: energy vs 2 kb tan^2(d/2)", werr);
  EXPECT_GT(n, 300);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(werr, 1e-12);
  // same Helfrich limit as the cosine law: U_tan - U_cos = kb d^4 / 8 + O(d^6)
  for (double d : {1e-3, 1e-2, 0.1}) {
    double Ut, dUt, Uc, dUc;
    bending_law(BendingLaw::tangent, 1.0, std::cos(d), std::sin(d), Ut, dUt);
    bending_law(BendingLaw::cosine, 1.0, std::cos(d), std::sin(d), Uc, dUc);
    EXPECT_NEAR((Ut - Uc) / std::pow(d, 4), 1.0 / 8.0, 0.05) << "d " << d;
    EXPECT_NEAR(Ut / (0.5 * d * d), 1.0, d * d) << "d " << d;
  }
  // torque: the cosine law's falls beyond 90 degrees, the tangent law's keeps growing
  double prev = 0.0;
  for (int k = 1; k <= 35; ++k) {
    const double d = k * 5.0 * PI / 180.0;
    double U, dU, Uc, dUc;
    bending_law(BendingLaw::tangent, 1.0, std::cos(d), std::sin(d), U, dU);
    bending_law(BendingLaw::cosine, 1.0, std::cos(d), std::sin(d), Uc, dUc);
    EXPECT_GT(dU, prev) << "d " << d;
    EXPECT_GE(dU, dUc) << "d " << d;
    prev = dU;
  }
  double U, dU;
  bending_law(BendingLaw::tangent, 1.0, -1.0, 0.0, U, dU);    // folded flat: finite
  EXPECT_TRUE(std::isfinite(U) && std::isfinite(dU));
}

// power(l, m) is l^m: exact products for the integer exponents, pow otherwise
TEST(Bond, PowerMatchesPow)
{
  for (double m : {1.0, 2.0, 3.0, 4.0, 2.5, 6.0, 1.5})
    for (double l : {0.013, 0.4, 1.0, 2.7, 31.0})
      EXPECT_NEAR(power(l, m), std::pow(l, m), 4e-16 * std::pow(l, m)) << "l " << l << " m " << m;
}

TEST(Bending, SignConventionAndIupac)
{
  // theta = phi_IUPAC - pi (wrapped): cross-check against an independent formula
  std::mt19937 g(6);
  double worst = 0.0;
  for (int s = 0; s < 200; ++s) {
    const Vec x = random_dihedral(g);
    const double th = dihedral_theta(&x[0], &x[3], &x[6], &x[9]);
    const double phi = iupac_phi(&x[0], &x[3], &x[6], &x[9]);
    worst = std::max(worst, std::fabs(std::remainder(th - (phi - PI), 2 * PI)));
  }
  EXPECT_LT(worst, 1e-12);
  // flat pair: 0; l folded below the plane of the outward-up triangle (i,j,k): convex, > 0
  const double xi[3] = {0.5, 1, 0}, xj[3] = {0, 0, 0}, xk[3] = {1, 0, 0};
  const double flat[3] = {0.5, -1, 0}, down[3] = {0.5, -1, -0.3}, up[3] = {0.5, -1, 0.3};
  EXPECT_NEAR(dihedral_theta(xi, xj, xk, flat), 0.0, 1e-15);
  EXPECT_NEAR(dihedral_theta(xi, xj, xk, down), std::atan(0.3), 1e-14);
  EXPECT_NEAR(dihedral_theta(xi, xj, xk, up), -std::atan(0.3), 1e-14);
  // every edge of a unit icosphere is convex, with theta near the angle between the centroids
  const mesh::TriMesh sph = mesh::icosphere(6);
  double tmin = 1e9, tmax = -1e9;
  for (double t : mesh::dihedral_angles(sph)) {
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  EXPECT_GT(tmin, 0.0);
  EXPECT_LT(tmax, 0.2);
}

// k_b = 2 k_c / sqrt(3): the bending energy of a triangulated cylinder of radius R with
// theta0 = 0 per unit area must approach Helfrich's k_c / (2 R^2), for both lattice
// orientations (edges around the circumference, or along the axis).
TEST(Bending, CylinderRecoversHelfrichModulus)
{
  MembraneInput in;
  in.mu0 = MU0;
  in.kBT = KBT;
  in.l0 = 0.5;
  in.k_c = 1.0;
  const double kc = in.k_c, kb = map_parameters(in).k_b;
  const int N = 40, rows = 24;
  for (int orient = 0; orient < 2; ++orient) {
    const double a = 1.0, h = a * std::sqrt(3.0) / 2.0;
    // orient 0: rings of N sites at spacing a, rows h apart, alternate rows turned by half a
    // site; orient 1: N (even) columns h apart along the circumference, alternate columns
    // shifted by a/2 along the axis.
    const double R = orient == 0 ? a / (2 * std::sin(PI / N)) : h / (2 * std::sin(PI / N));
    const double period = orient == 0 ? h : a;    // z period of the lattice
    auto id = [&](int i, int j) { return ((i % N + N) % N) + N * j; };
    Vec x(3 * N * rows);
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < N; ++i) {
        const double phi = orient == 0 ? 2 * PI * (i + 0.5 * (j % 2)) / N : 2 * PI * i / N;
        const double z = orient == 0 ? j * h : (j + 0.5 * (i % 2)) * a;
        x[3 * id(i, j)] = R * std::cos(phi);
        x[3 * id(i, j) + 1] = R * std::sin(phi);
        x[3 * id(i, j) + 2] = z;
      }
    std::vector<std::array<int, 3>> tri;
    for (int j = 0; j + 1 < rows; ++j)
      for (int i = 0; i < N; ++i) {
        if (orient == 0) {
          const int ul = j % 2 ? i : i - 1, ur = j % 2 ? i + 1 : i;
          tri.push_back({id(i, j), id(i + 1, j), id(ur, j + 1)});
          tri.push_back({id(i, j), id(ur, j + 1), id(ul, j + 1)});
        } else if (i % 2 == 0) {
          tri.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
          tri.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
        } else {
          tri.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
          tri.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        }
      }
    // orient outwards, then pair the triangles over their shared edges
    std::map<std::pair<int, int>, int> third;
    for (auto &t : tri) {
      const double *p0 = &x[3 * t[0]], *p1 = &x[3 * t[1]], *p2 = &x[3 * t[2]];
      const double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
      const double w[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
      const double nx = u[1] * w[2] - u[2] * w[1], ny = u[2] * w[0] - u[0] * w[2];
      if (nx * (p0[0] + p1[0] + p2[0]) + ny * (p0[1] + p1[1] + p2[1]) < 0) std::swap(t[1], t[2]);
      for (int s = 0; s < 3; ++s) third[{t[s], t[(s + 1) % 3]}] = t[(s + 2) % 3];
    }
    // a window of whole z periods away from the open ends counts every element class equally
    const double z0 = 6.37 * period, z1 = z0 + 10 * period;
    double E = 0.0, A = 0.0;
    for (auto &[e, i3] : third) {
      auto other = third.find({e.second, e.first});
      if (e.first > e.second || other == third.end()) continue;
      const double zm = 0.5 * (x[3 * e.first + 2] + x[3 * e.second + 2]);
      if (zm < z0 || zm >= z1) continue;
      // (i,j,k) traverses j->k = e: j = e.first, k = e.second
      double fi[3], fj[3], fk[3], fl[3];
      E += bending(kb, 0.0, &x[3 * i3], &x[3 * e.first], &x[3 * e.second], &x[3 * other->second],
                   fi, fj, fk, fl);
    }
    for (auto &t : tri) {
      const double zc = (x[3 * t[0] + 2] + x[3 * t[1] + 2] + x[3 * t[2] + 2]) / 3.0;
      if (zc >= z0 && zc < z1) A += triangle_area(&x[3 * t[0]], &x[3 * t[1]], &x[3 * t[2]]);
    }
    const double kc_eff = 2.0 * R * R * E / A;
    char what[80];
    std::snprintf(what, sizeof what, "bending: cylinder k_c(measured)/k_c - 1, orientation %d", orient);
    report(what, kc_eff / kc - 1);
    EXPECT_NEAR(kc_eff / kc, 1.0, 0.01);
  }
}

// ---------------------------------------------------------------------------------------------
// A whole cell: a 92-vertex biconcave mesh, rest values from the unperturbed mesh, vertices
// then displaced randomly, so every term has a sizeable force.
namespace {
struct Cell {
  mesh::TriMesh m;
  MembraneParams prm;
  std::vector<double> l0, a0, th0;
  double A0 = 0, V0 = 0;
};

Cell make_cell(int n, double noise, unsigned seed)
{
  Cell c;
  mesh::EvansFung ef;
  c.m = mesh::icosphere(n);
  mesh::map_biconcave(c.m, ef);
  c.l0 = mesh::edge_lengths(c.m);
  c.a0 = mesh::triangle_areas(c.m);
  c.th0 = mesh::dihedral_angles(c.m);
  const mesh::MeshStats st = mesh::mesh_stats(c.m);
  c.A0 = st.area;
  c.V0 = st.volume;
  c.prm = healthy(st.edge_mean);
  std::mt19937 g(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  for (double &v : c.m.x) v += noise * st.edge_mean * N(g);
  for (int v = 0; v < c.m.nv(); ++v) c.m.x[3 * v] += 3.0;    // off the origin
  return c;
}

enum Term { BONDS, LOCAL_AREA, AREA_VOLUME, BENDING, NTERMS };
const char *term_name[NTERMS] = {"bonds", "local area", "global area+volume", "bending"};

// energy of one term and (if f) its forces, for positions x of the cell's mesh
double cell_term(const Cell &c, Term t, const Vec &x, Vec *f)
{
  const mesh::TriMesh &m = c.m;
  if (f) f->assign(x.size(), 0.0);
  auto add = [&](int v, const double *fv) {
    if (f)
      for (int d = 0; d < 3; ++d) (*f)[3 * v + d] += fv[d];
  };
  double E = 0.0, fa[4][3];
  if (t == BONDS) {
    for (int e = 0; e < m.ne(); ++e) {
      const int i = m.edge[2 * e], j = m.edge[2 * e + 1];
      E += wlc_pow_bond(c.prm.bond_for(c.l0[e]), &x[3 * i], &x[3 * j], fa[0], fa[1]);
      add(i, fa[0]);
      add(j, fa[1]);
    }
  } else if (t == LOCAL_AREA) {
    for (int k = 0; k < m.nt(); ++k) {
      const int *v = &m.tri[3 * k];
      E += local_area(c.prm.k_d, c.a0[k], &x[3 * v[0]], &x[3 * v[1]], &x[3 * v[2]], fa[0], fa[1], fa[2]);
      for (int s = 0; s < 3; ++s) add(v[s], fa[s]);
    }
  } else if (t == AREA_VOLUME) {
    // as a fix would: positions relative to one vertex of the cell, totals first
    Vec r(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) r[k] = x[k] - x[k % 3];
    AreaVolume tot;
    for (int k = 0; k < m.nt(); ++k) {
      const int *v = &m.tri[3 * k];
      accumulate_area_volume(&r[3 * v[0]], &r[3 * v[1]], &r[3 * v[2]], tot);
    }
    AreaVolumeModel mdl{c.prm.k_a, c.A0, c.prm.k_v, c.V0};
    const AreaVolumeCoeff cf = area_volume_coeff(mdl, tot);
    for (int k = 0; k < m.nt(); ++k) {
      const int *v = &m.tri[3 * k];
      area_volume_forces(cf, &r[3 * v[0]], &r[3 * v[1]], &r[3 * v[2]], fa[0], fa[1], fa[2]);
      for (int s = 0; s < 3; ++s) add(v[s], fa[s]);
    }
    E = area_volume_energy(mdl, tot);
  } else {
    for (int e = 0; e < m.ne(); ++e) {
      const int *q = &m.dihedral[4 * e];
      E += bending(c.prm.k_b, c.th0[e], &x[3 * q[0]], &x[3 * q[1]], &x[3 * q[2]], &x[3 * q[3]],
                   fa[0], fa[1], fa[2], fa[3]);
      for (int s = 0; s < 4; ++s) add(q[s], fa[s]);
    }
  }
  return E;
}
}    // namespace

TEST(Cell, FiniteDifferenceEveryTerm)
{
  const Cell c = make_cell(3, 0.05, 7);
  ASSERT_EQ(c.m.nv(), 92);
  for (int t = 0; t < NTERMS; ++t) {
    Vec f;
    cell_term(c, (Term) t, c.m.x, &f);
    Energy U = [&](const Vec &y) { return cell_term(c, (Term) t, y, nullptr); };
    const double err = fd_error(U, c.m.x, f, 1e-6 * c.prm.l0);
    char what[80];
    std::snprintf(what, sizeof what, "cell (92 vertices): %s forces vs FD", term_name[t]);
    report(what, err);
    EXPECT_LT(err, 1e-6) << term_name[t];
  }
}

TEST(Cell, NoNetForceOrTorque)
{
  const Cell c = make_cell(4, 0.05, 8);
  for (int t = 0; t < NTERMS; ++t) {
    Vec f;
    cell_term(c, (Term) t, c.m.x, &f);
    double F[3] = {0, 0, 0}, M[3] = {0, 0, 0}, fabs_sum = 0, mabs_sum = 0;
    for (int v = 0; v < c.m.nv(); ++v) {
      const double *x = &c.m.x[3 * v], *fv = &f[3 * v];
      const double m[3] = {x[1] * fv[2] - x[2] * fv[1], x[2] * fv[0] - x[0] * fv[2], x[0] * fv[1] - x[1] * fv[0]};
      const double fn = std::sqrt(fv[0] * fv[0] + fv[1] * fv[1] + fv[2] * fv[2]);
      for (int d = 0; d < 3; ++d) {
        F[d] += fv[d];
        M[d] += m[d];
      }
      fabs_sum += fn;
      mabs_sum += fn * std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    }
    const double rf = std::sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]) / fabs_sum;
    const double rm = std::sqrt(M[0] * M[0] + M[1] * M[1] + M[2] * M[2]) / mabs_sum;
    char what[80];
    std::snprintf(what, sizeof what, "cell: |net force|/sum|f|, %s", term_name[t]);
    report(what, rf);
    std::snprintf(what, sizeof what, "cell: |net torque|/sum|x||f|, %s", term_name[t]);
    report(what, rm);
    EXPECT_GT(fabs_sum, 0.0);
    EXPECT_LT(rf, 1e-12) << term_name[t];
    EXPECT_LT(rm, 1e-12) << term_name[t];
  }
}

// ---------------------------------------------------------------------------------------------
TEST(Mapping, ZeroForceAndShearModulus)
{
  for (double m : {1.0, 2.0, 3.0})
    for (double x0 : {1.0 / 2.2, 0.3, 0.6}) {
      MembraneInput in;
      in.mu0 = MU0;
      in.kBT = KBT;
      in.x0 = x0;
      in.m = m;
      in.l0 = 0.42;
      const MembraneParams p = map_parameters(in);
      const WlcPow b = p.bond();
      EXPECT_NEAR(b.l_max, in.l0 / x0, 1e-15);
      EXPECT_GT(p.p, 0.0);
      EXPECT_GT(p.k_p, 0.0);
      // force scale of the bond: kBT/p
      EXPECT_LT(std::fabs(wlc_pow_force(b, in.l0)), 1e-12 * KBT / p.p);
      // a longer bond pulls back, a shorter one pushes: l0 is a stable rest length
      EXPECT_LT(wlc_pow_force(b, 1.01 * in.l0), 0.0);
      EXPECT_GT(wlc_pow_force(b, 0.99 * in.l0), 0.0);
      EXPECT_NEAR(shear_modulus(b, in.l0) / MU0, 1.0, 1e-12);
      // the formula is (sqrt(3)/4) U''(l0) when the force vanishes at l0
      EXPECT_NEAR(std::sqrt(3.0) / 4.0 * wlc_pow_stiffness(b, in.l0) / MU0, 1.0, 1e-12);
      // stress-free bonds of other rest lengths
      const WlcPow bi = p.bond_for(0.7 * in.l0);
      EXPECT_LT(std::fabs(wlc_pow_force(bi, 0.7 * in.l0)), 1e-12 * KBT / p.p);
    }
  const MembraneParams p = healthy(0.5);
  std::printf("[ measured ] healthy cell, l0 = 0.5 um: p = %.4g um, l_max = %.4g um, k_p = %.4g, "
              "k_b = %.4g, K = %.4g, Y = %.4g\n",
              p.p, p.l_max, p.k_p, p.k_b, p.K, p.Y);
  EXPECT_NEAR(p.K, 2 * MU0 + 51 * MU0, 1e-15);
  EXPECT_NEAR(p.Y, 4 * p.K * MU0 / (p.K + MU0), 1e-15);
  EXPECT_NEAR(p.k_b, 2 * 2.4e-4 / std::sqrt(3.0), 1e-18);
}

// Moduli measured on a periodic flat triangular network built from the bond and area
// functions: simple shear gives mu, the (eps_x, eps_y) Hessian gives K, mu and Y. The lattice
// is a Bravais lattice, so affine deformation is exact (every site is a centre of inversion).
namespace {
struct Patch {
  int nx = 8, ny = 8;    // ny even: rows alternate their half-site offset
  double l = 0.5;
  Vec X;                 // 2 per site
  struct Bond {
    int i, j;
    double s[2];         // periodic shift of j
  };
  struct Tri {
    int v[3];
    double s[3][2];
  };
  std::vector<Bond> bonds;
  std::vector<Tri> tris;
  double area = 0;

  Patch()
  {
    const double h = l * std::sqrt(3.0) / 2.0, Lx = nx * l, Ly = ny * h;
    area = Lx * Ly;
    auto id = [&](int i, int j, double s[2]) {
      s[0] = s[1] = 0.0;
      if (i < 0) { i += nx; s[0] = -Lx; }
      if (i >= nx) { i -= nx; s[0] = Lx; }
      if (j >= ny) { j -= ny; s[1] = Ly; }
      return i + nx * j;
    };
    X.resize(2 * nx * ny);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        X[2 * (i + nx * j)] = (i + 0.5 * (j % 2)) * l;
        X[2 * (i + nx * j) + 1] = j * h;
      }
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int ul = j % 2 ? i : i - 1, ur = j % 2 ? i + 1 : i;
        double sr[2], sur[2], sul[2], z[2] = {0, 0};
        const int s0 = i + nx * j, r = id(i + 1, j, sr), a = id(ur, j + 1, sur), b = id(ul, j + 1, sul);
        bonds.push_back({s0, r, {sr[0], sr[1]}});
        bonds.push_back({s0, a, {sur[0], sur[1]}});
        bonds.push_back({s0, b, {sul[0], sul[1]}});
        tris.push_back({{s0, r, a}, {{z[0], z[1]}, {sr[0], sr[1]}, {sur[0], sur[1]}}});
        tris.push_back({{s0, a, b}, {{z[0], z[1]}, {sur[0], sur[1]}, {sul[0], sul[1]}}});
      }
  }

  // energy under the affine map F (2x2, row-major) of the reference lattice
  double energy(const double F[4], const MembraneParams &p) const
  {
    auto map = [&](int v, const double *s, double *x) {
      const double u = X[2 * v] + s[0], w = X[2 * v + 1] + s[1];
      x[0] = F[0] * u + F[1] * w;
      x[1] = F[2] * u + F[3] * w;
      x[2] = 0.0;
    };
    const WlcPow b = p.bond();
    const double z[2] = {0, 0}, A0 = std::sqrt(3.0) / 4.0 * l * l;
    double E = 0.0, xi[3], xj[3], xk[3], f1[3], f2[3], f3[3];
    for (const auto &bd : bonds) {
      map(bd.i, z, xi);
      map(bd.j, bd.s, xj);
      E += wlc_pow_bond(b, xi, xj, f1, f2);
    }
    AreaVolume tot;
    for (const auto &t : tris) {
      map(t.v[0], t.s[0], xi);
      map(t.v[1], t.s[1], xj);
      map(t.v[2], t.s[2], xk);
      E += local_area(p.k_d, A0, xi, xj, xk, f1, f2, f3);
      accumulate_area_volume(xi, xj, xk, tot);
    }
    return E + area_volume_energy({p.k_a, area, 0.0, 1.0}, tot);
  }
};
}    // namespace

TEST(Mapping, NetworkShearModulusMatchesMu0)
{
  const Patch P;
  const MembraneParams p = healthy(P.l);
  const double g = 1e-3, F0[4] = {1, 0, 0, 1}, Fp[4] = {1, g, 0, 1}, Fm[4] = {1, -g, 0, 1};
  const double mu = (P.energy(Fp, p) - 2 * P.energy(F0, p) + P.energy(Fm, p)) / (g * g) / P.area;
  report("network: simple-shear mu / mu0 - 1", mu / MU0 - 1);
  EXPECT_NEAR(mu / MU0, 1.0, 0.05);
}

TEST(Mapping, NetworkAreaAndYoungModuli)
{
  const Patch P;
  const MembraneParams p = healthy(P.l);
  const double e = 1e-3;
  auto E = [&](double ex, double ey) {
    const double F[4] = {1 + ex, 0, 0, 1 + ey};
    return P.energy(F, p) / P.area;
  };
  const double Hxx = (E(e, 0) - 2 * E(0, 0) + E(-e, 0)) / (e * e);
  const double Hyy = (E(0, e) - 2 * E(0, 0) + E(0, -e)) / (e * e);
  const double Hxy = (E(e, e) - E(e, -e) - E(-e, e) + E(-e, -e)) / (4 * e * e);
  // isotropic 2D solid: W = K/2 (ex+ey)^2 + mu/2 (ex-ey)^2
  const double K = 0.5 * (Hxx + Hxy), mu = 0.5 * (Hxx - Hxy), Y = Hxx - Hxy * Hxy / Hyy;
  report("network: K / (2 mu0 + k_a + k_d) - 1", K / p.K - 1);
  report("network: pure-shear mu / mu0 - 1", mu / MU0 - 1);
  report("network: uniaxial Y / (4 K mu0 / (K + mu0)) - 1", Y / p.Y - 1);
  EXPECT_NEAR(K / p.K, 1.0, 0.05);
  EXPECT_NEAR(mu / MU0, 1.0, 0.05);
  EXPECT_NEAR(Y / p.Y, 1.0, 0.05);
  EXPECT_NEAR(Hxx / Hyy, 1.0, 1e-3);    // hexagonal symmetry: isotropic in the plane
}

TEST(Mapping, MeanEdgeLengthAndSphereAngle)
{
  // l0 formula: exact for a mesh of equilateral triangles (2 nv - 4 of them)
  const double a = 0.37;
  const int nv = 500;
  EXPECT_NEAR(mean_edge_length((2 * nv - 4) * std::sqrt(3.0) / 4 * a * a, nv), a, 1e-15);
  // Fedosov's theta0 is a small positive angle that falls off as 1/sqrt(nv)
  const double t1 = sphere_theta0(642), t2 = sphere_theta0(2562);
  EXPECT_GT(t1, 0.0);
  EXPECT_NEAR(t1 / t2, std::sqrt(2560.0 / 640.0), 0.02);
}
