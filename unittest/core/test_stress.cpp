// The viscous stress of BGK with Guo forcing (core/stress.h) where the answer is known exactly:
// a fluid accelerated by a uniform force in a periodic box has no stress at all (Pi_neq +
// (u F + F u)/2 decays as (1 - omega)^n with u the half-force velocity), and a linear shear profile at equilibrium plus its
// Chapman-Enskog non-equilibrium part gives mu (du_x/dy) for any rate. The layered
// two-viscosity flow is in test_contrast.cpp.
#include "lattice.h"
#include "lees_edwards.h"
#include "stress.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace bloodlb;
using namespace bloodlb::d3q19;

TEST(Stress, UniformForceHasNoStress)
{
  Lattice L(4, 4, 4);
  const double u0[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) L.set_equilibrium(i, j, k, 1.0, u0);
  Forcing fc;
  fc.omega = 1.0 / 0.8;
  fc.g[0] = 2e-5;
  fc.g[1] = -1e-5;
  fc.g[2] = 5e-6;
  std::vector<double> s;
  const int steps = 200;
  for (int t = 0; t < steps; ++t) {
    exchange_periodic_le(L, 0.0, 0.0, s);
    L.stream_collide(fc);
  }
  exchange_periodic_le(L, 0.0, 0.0, s);
  double sum[6];
  sum_viscous_stress(L, fc, sum);
  // against the momentum flux u F the acceleration leaves in sum f c c (u = steps g / rho),
  // which the stress must not contain
  const double scale = steps * 2e-5 * 2e-5;
  for (int m = 0; m < 6; ++m) EXPECT_NEAR(sum[m] / 64, 0.0, 1e-6 * scale) << "component " << m;
}

TEST(Stress, ChapmanEnskogShearGivesViscosityTimesRate)
{
  // f = feq(u) - tau w_q rho (c_x c_y / cs2^2) S_xy * 2 for u_x = s y: the first-order
  // non-equilibrium part of simple shear; the stress must be rho cs2 (tau - 1/2) s whatever tau
  for (double tau : {0.55, 1.0, 3.0}) {
    const double s = 1e-3, rho = 1.0, u[3] = {0.01, 0.0, 0.0};
    double feq[Q], f[Q];
    Lattice::equilibrium(rho, u, feq);
    for (int q = 0; q < Q; ++q) f[q] = feq[q] - tau * w[q] * rho * (c[q][0] * c[q][1]) * s / (cs2 * cs2) * cs2;
    double sg[6];
    const double zero[3] = {0.0, 0.0, 0.0};
    node_viscous_stress(f, 1.0 / tau, zero, sg);
    EXPECT_NEAR(sg[3], rho * cs2 * (tau - 0.5) * s, 1e-12 * s) << "tau " << tau;
    for (int m : {0, 1, 2, 4, 5}) EXPECT_NEAR(sg[m], 0.0, 1e-12 * s) << "tau " << tau << " component " << m;
  }
}
