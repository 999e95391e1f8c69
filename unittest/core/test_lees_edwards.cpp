// Lees-Edwards geometry: shift arithmetic, the boost's conservation contract, the interpolated
// image, the exact steady Couette profile and the lattice form of the LE conservation law.
#include "lattice.h"
#include "lees_edwards.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>
#include <vector>

using namespace bloodlb;
using namespace bloodlb::d3q19;

TEST(LeShift, WrapsIntoOnePeriod)
{
  LeShift a = le_shift(3.25, 8);
  EXPECT_EQ(a.n, 3);
  EXPECT_DOUBLE_EQ(a.s, 0.25);
  LeShift b = le_shift(-0.25, 8);
  EXPECT_EQ(b.n, 7);
  EXPECT_DOUBLE_EQ(b.s, 0.75);
  LeShift c2 = le_shift(16.0, 8);
  EXPECT_EQ(c2.n, 0);
  EXPECT_EQ(c2.s, 0.0);
  LeShift d = le_shift(-8.0 + 1e-17, 8);
  EXPECT_GE(d.n, 0);
  EXPECT_LT(d.n, 8);
  EXPECT_GE(d.s, 0.0);
  EXPECT_LT(d.s, 1.0);
}

TEST(LeBoost, ConservesMassAndShiftsMomentumByVTimesMass)
{
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    double f[Q];
    const double u[3] = {0.05 * U(gen), 0.05 * U(gen), 0.05 * U(gen)};
    Lattice::equilibrium(1.0 + 0.1 * U(gen), u, f);
    for (int q = 0; q < Q; ++q) f[q] += 1e-3 * U(gen);    // arbitrary non-equilibrium part
    for (int sign = -1; sign <= 1; sign += 2) {
      const double V = 0.04 * U(gen);
      double out[5];
      le_boost(f, sign, V, out);
      const Crossing cr = crossing(1, sign);
      double m0 = 0, m1 = 0, p0[3] = {}, p1[3] = {};
      for (int a = 0; a < 5; ++a) {
        m0 += f[cr.q[a]];
        m1 += out[a];
        for (int d = 0; d < 3; ++d) {
          p0[d] += c[cr.q[a]][d] * f[cr.q[a]];
          p1[d] += c[cr.q[a]][d] * out[a];
        }
      }
      EXPECT_NEAR(m1, m0, 1e-15);
      EXPECT_NEAR(p1[0] - p0[0], V * m0, 1e-15);
      EXPECT_NEAR(p1[1], p0[1], 1e-15);
      EXPECT_NEAR(p1[2], p0[2], 1e-15);
    }
  }
}

TEST(LeBoost, MapsEquilibriumToBoostedEquilibrium)
{
  // with no flow across the boundary (u_y = 0) the boost is the Galilean map feq(u) -> feq(u+V)
  const double rho = 1.03, u[3] = {0.02, 0.0, -0.01}, V = -0.03;
  double f[Q], g[Q];
  Lattice::equilibrium(rho, u, f);
  const double ub[3] = {u[0] + V, u[1], u[2]};
  Lattice::equilibrium(rho, ub, g);
  for (int sign = -1; sign <= 1; sign += 2) {
    double out[5];
    le_boost(f, sign, V, out);
    const Crossing cr = crossing(1, sign);
    for (int a = 0; a < 5; ++a) EXPECT_NEAR(out[a], g[cr.q[a]], 1e-16);
  }
}

// Post-collision populations of a node with velocity u under a force F (Guo): J* = rho u + F/2.
// h carries the F/2 and no mass; with F_y = 0 it carries no mass across y either.
static void forced_node(double rho, const double u[3], const double F[3], double f[Q], double h[Q])
{
  Lattice::equilibrium(rho, u, f);
  for (int q = 0; q < Q; ++q) {
    h[q] = 1.5 * w[q] * (c[q][0] * F[0] + c[q][1] * F[1] + c[q][2] * F[2]);
    f[q] += h[q];
  }
}

TEST(LeBoost, UsesTheNodeVelocityUnderAForce)
{
  // the boost is feq(u) -> feq(u + V) at the node's velocity u = (J* - F/2)/rho, leaving the
  // force's share of J* alone; taking u = J*/rho instead is off by O(V F)
  const double rho = 0.98, u[3] = {0.02, 0.0, -0.01}, F[3] = {0.01, 0.0, 0.006}, V = -0.03;
  double f[Q], h[Q], g[Q];
  forced_node(rho, u, F, f, h);
  const double ub[3] = {u[0] + V, u[1], u[2]};
  Lattice::equilibrium(rho, ub, g);
  for (int sign = -1; sign <= 1; sign += 2) {
    double out[5], unforced[5];
    le_boost(f, sign, V, out, F);
    le_boost(f, sign, V, unforced);
    const Crossing cr = crossing(1, sign);
    double worst = 0.0;
    for (int a = 0; a < 5; ++a) {
      EXPECT_NEAR(out[a], g[cr.q[a]] + h[cr.q[a]], 1e-16);
      worst = std::max(worst, std::fabs(unforced[a] - out[a]));
    }
    EXPECT_GT(worst, 1e-6);    // the force matters at this size: the test can tell the two apart
  }
}

TEST(LePack, TakesEachNodesForce)
{
  // le_pack boosts every node of the layer with the uniform force plus that node's own force
  const int nx = 5, ny = 3, nz = 2;
  Lattice L(nx, ny, nz);
  const std::size_t n = L.nodes_with_halo();
  std::vector<double> field(3 * n, 0.0);
  Forcing fc;
  fc.g[0] = 2e-3;
  fc.g[2] = -1e-3;
  for (int d = 0; d < 3; ++d) fc.field[d] = field.data() + d * n;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t id = L.idx(i, j, k);
        field[id] = 1e-3 * (i + 2 * k);
        field[2 * n + id] = -2e-3 * (i - k);
        const double u[3] = {0.01 * i, 0.0, -0.005 * k};
        const double F[3] = {fc.g[0] + field[id], 0.0, fc.g[2] + field[2 * n + id]};
        double f[Q], h[Q];
        forced_node(1.0 + 0.01 * j, u, F, f, h);
        for (int q = 0; q < Q; ++q) L.f(q)[id] = f[q];
      }
  const double V = 0.04;
  for (int side = 0; side <= 1; ++side) {
    std::vector<double> out((std::size_t) nx * nz * 5);
    le_pack(L, side, V, 0, nx, out.data(), &fc);
    const int j = side ? ny - 1 : 0;
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        const std::size_t id = L.idx(i, j, k);
        double fn[Q], ref[5];
        for (int q = 0; q < Q; ++q) fn[q] = L.f(q)[id];
        const double F[3] = {fc.g[0] + field[id], 0.0, fc.g[2] + field[2 * n + id]};
        le_boost(fn, side ? 1 : -1, V, ref, F);
        for (int a = 0; a < 5; ++a) EXPECT_EQ(out[((std::size_t) k * nx + i) * 5 + a], ref[a]);
      }
  }
}

TEST(LeImage, HaloIsBoostedShiftedLinearInterpolation)
{
  const int nx = 7, ny = 3, nz = 2;
  Lattice L(nx, ny, nz);
  std::mt19937 gen(9);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double u[3] = {0.05 * U(gen), 0.05 * U(gen), 0.05 * U(gen)};
        L.set_equilibrium(i, j, k, 1.0 + 0.05 * U(gen), u);
      }
  const double offset = 2.3, Ul = 0.02;
  std::vector<double> scratch;
  exchange_periodic_le(L, offset, Ul, scratch);
  const int n = 2;
  const double s = 0.3;
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      auto boosted = [&](int j, int ii, int sign, double V, double out[5]) {
        double f[Q];
        for (int q = 0; q < Q; ++q) f[q] = L.f(q)[L.idx(ii, j, k)];
        le_boost(f, sign, V, out);
      };
      double a[5], b[5];
      // bottom halo: top layer at x + offset, moving with -U
      boosted(ny - 1, (i + n) % nx, 1, -Ul, a);
      boosted(ny - 1, (i + n + 1) % nx, 1, -Ul, b);
      const Crossing up = crossing(1, 1);
      for (int m = 0; m < 5; ++m)
        EXPECT_NEAR(L.f(up.q[m])[L.idx(i, -1, k)], (1 - s) * a[m] + s * b[m], 1e-15);
      // top halo: bottom layer at x - offset, moving with +U
      boosted(0, ((i - n) % nx + nx) % nx, -1, Ul, a);
      boosted(0, ((i - n - 1) % nx + nx) % nx, -1, Ul, b);
      const Crossing dn = crossing(1, -1);
      for (int m = 0; m < 5; ++m)
        EXPECT_NEAR(L.f(dn.q[m])[L.idx(i, ny, k)], (1 - s) * a[m] + s * b[m], 1e-15);
    }
}

TEST(LeCouette, SteadyProfileIsLinearToRoundOff)
{
  // BGK's steady simple shear is exact on the lattice: u(y) = U (y/L - 1/2) with y at node centres
  const int ny = 16;
  Lattice L(3, ny, 2);
  Forcing fc;
  fc.omega = 1.0;
  const double Ul = 0.02;
  std::vector<double> scratch;
  for (int s = 0; s < 3000; ++s) {
    exchange_periodic_le(L, 0.37 + s * Ul, Ul, scratch);    // offset grows with the shear
    L.stream_collide(fc);
  }
  double maxerr = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < 3; ++i) {
      double rho, jj[3];
      L.moments(L.idx(i, j, 1), rho, jj);
      const double exact = Ul * ((j + 0.5) / ny - 0.5);
      maxerr = std::fmax(maxerr, std::fabs(jj[0] / rho - exact));
    }
  EXPECT_LT(maxerr, 1e-10 * Ul);
}

TEST(LeConservation, LatticeInvariantHoldsToRoundOff)
{
  // Mass is exact. Across the sheared boundary x momentum changes by U times the net mass carried,
  // so I = P_x - gdot * sum(rho y) + gdot * t * P_y is exact (gdot = U/Ny per step).
  const int nx = 6, ny = 8, nz = 4;
  Lattice L(nx, ny, nz);
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> R(-1, 1);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double u[3] = {0.03 * R(gen), 0.03 * R(gen), 0.03 * R(gen)};
        L.set_equilibrium(i, j, k, 1.0 + 0.05 * R(gen), u);
      }
  const double Ul = 0.03, gdot = Ul / ny;
  auto sums = [&](double &m, double p[3], double &ym) {
    m = ym = p[0] = p[1] = p[2] = 0;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          double rho, jj[3];
          L.moments(L.idx(i, j, k), rho, jj);
          m += rho;
          ym += rho * j;
          for (int d = 0; d < 3; ++d) p[d] += jj[d];
        }
  };
  double m0, p0[3], y0;
  sums(m0, p0, y0);
  Forcing fc;
  fc.omega = 1.0 / 0.8;
  std::vector<double> scratch;
  const int steps = 2000;
  for (int s = 0; s < steps; ++s) {
    exchange_periodic_le(L, 1.7 + s * Ul, Ul, scratch);
    L.stream_collide(fc);
  }
  double m, p[3], ym;
  sums(m, p, ym);
  EXPECT_NEAR(m / m0, 1.0, 1e-13);
  EXPECT_NEAR(p[1], p0[1], 1e-13 * m0);
  EXPECT_NEAR(p[2], p0[2], 1e-13 * m0);
  const double I0 = p0[0] - gdot * y0, I = p[0] - gdot * ym + gdot * steps * p0[1];
  EXPECT_NEAR(I, I0, 1e-12 * m0 * Ul);
  // and the invariant is not trivially satisfied: x momentum itself did change
  EXPECT_GT(std::fabs(p[0] - p0[0]), 1e-6 * m0 * Ul);
}
