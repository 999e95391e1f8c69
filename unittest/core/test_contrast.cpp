// Viscosity contrast in the core kernel: a phase byte per node picks one of two BGK rates
// (doc/viscosity_contrast.rst). Bitwise equivalences with the one-rate kernel, conservation
// with a random phase field, and the two-viscosity Couette flow against its analytic profile.
#include "lattice.h"
#include "lattice_totals.h"
#include "lees_edwards.h"
#include "stress.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

using namespace bloodlb;
using namespace bloodlb::d3q19;

namespace {

bool same_bits(const Lattice &A, const Lattice &B)
{
  for (int q = 0; q < Q; ++q)
    for (int k = 0; k < A.nz(); ++k)
      for (int j = 0; j < A.ny(); ++j)
        for (int i = 0; i < A.nx(); ++i) {
          const double a = A.f(q)[A.idx(i, j, k)], b = B.f(q)[B.idx(i, j, k)];
          if (std::memcmp(&a, &b, sizeof a) != 0) return false;
        }
  return true;
}

// the three forcing modes of the kernel: none, uniform, per node
struct Forces {
  std::vector<double> f[3];
  void setup(Forcing &fc, int mode, std::size_t n, unsigned seed)
  {
    if (mode == 1) {
      fc.g[0] = 2e-5;
      fc.g[1] = -1e-5;
      fc.g[2] = 3e-6;
    } else if (mode == 2) {
      std::mt19937 gen(seed);
      std::uniform_real_distribution<double> U(-1e-5, 1e-5);
      for (int c = 0; c < 3; ++c) {
        f[c].resize(n);
        for (double &v : f[c]) v = U(gen);
        fc.field[c] = f[c].data();
      }
    }
  }
};

// nx = 19: the vector body and the scalar tail of every row
constexpr int NX = 19, NY = 5, NZ = 4;

}    // namespace

TEST(Contrast, AllInsideEqualsTauInBitwise)
{
  for (int mode = 0; mode < 3; ++mode)
    for (int nt = 0; nt < 2; ++nt)
      for (int vout = 0; vout < 2; ++vout) {
        Lattice A(NX, NY, NZ), B(NX, NY, NZ);
        A.set_streaming_stores(nt);
        B.set_streaming_stores(nt);
        randomise_nonequilibrium(A, 11);
        randomise_nonequilibrium(B, 11);
        Forcing fa, fb;
        Forces ffa, ffb;
        ffa.setup(fa, mode, A.nodes_with_halo(), 5);
        ffb.setup(fb, mode, B.nodes_with_halo(), 5);
        fa.omega = 1.0 / 3.0;    // tau_in = 3: the package's lambda = 5 at tau_out = 1
        fb.omega = 1.0;
        fb.omega_in = 1.0 / 3.0;
        std::vector<unsigned char> ones(B.nodes_with_halo(), 1);
        fb.phase = ones.data();
        std::vector<double> ua(3 * A.nodes_with_halo()), ub(3 * B.nodes_with_halo());
        VelocityOut va, vb;
        for (int c = 0; c < 3; ++c) {
          va.u[c] = ua.data() + c * A.nodes_with_halo();
          vb.u[c] = ub.data() + c * B.nodes_with_halo();
        }
        va.sy = vb.sy = NX;
        va.sz = vb.sz = NX * NY;
        std::vector<double> s1, s2;
        for (int s = 0; s < 10; ++s) {
          exchange_periodic_le(A, 0.3 * s, 0.01, s1, &fa);
          exchange_periodic_le(B, 0.3 * s, 0.01, s2, &fb);
          A.stream_collide(fa, vout ? &va : nullptr);
          B.stream_collide(fb, vout ? &vb : nullptr);
        }
        EXPECT_TRUE(same_bits(A, B)) << "forcing mode " << mode << " streaming " << nt << " vout " << vout;
        if (vout) {
          EXPECT_EQ(0, std::memcmp(ua.data(), ub.data(), ua.size() * sizeof(double)));
        }
      }
}

TEST(Contrast, AllOutsideEqualsOneRateBitwise)
{
  for (int mode = 0; mode < 3; ++mode) {
    Lattice A(NX, NY, NZ), B(NX, NY, NZ);
    randomise_nonequilibrium(A, 12);
    randomise_nonequilibrium(B, 12);
    Forcing fa, fb;
    Forces ffa, ffb;
    ffa.setup(fa, mode, A.nodes_with_halo(), 6);
    ffb.setup(fb, mode, B.nodes_with_halo(), 6);
    fa.omega = fb.omega = 1.0 / 0.7;
    fb.omega_in = 1.0 / 2.5;
    std::vector<unsigned char> zeros(B.nodes_with_halo(), 0);
    fb.phase = zeros.data();
    std::vector<double> s1, s2;
    for (int s = 0; s < 10; ++s) {
      exchange_periodic_le(A, 0.0, 0.0, s1);
      exchange_periodic_le(B, 0.0, 0.0, s2);
      A.stream_collide(fa);
      B.stream_collide(fb);
    }
    EXPECT_TRUE(same_bits(A, B)) << "forcing mode " << mode;
  }
}

// The collision is local: after one sweep from the same state, a node of phase p holds
// bitwise what the one-rate kernel with that phase's rate (and Guo prefactor) gives.
TEST(Contrast, RandomPhaseSelectsRateNodeByNode)
{
  for (int mode = 0; mode < 3; ++mode) {
    Lattice A(NX, NY, NZ), B(NX, NY, NZ), C(NX, NY, NZ);
    for (Lattice *L : {&A, &B, &C}) randomise_nonequilibrium(*L, 13);
    Forcing fa, fb, fc;
    Forces ffa, ffb, ffc;
    ffa.setup(fa, mode, A.nodes_with_halo(), 7);
    ffb.setup(fb, mode, B.nodes_with_halo(), 7);
    ffc.setup(fc, mode, C.nodes_with_halo(), 7);
    const double wout = 1.0 / 0.6, win = 1.0 / 1.5;
    fa.omega = wout;
    fb.omega = win;
    fc.omega = wout;
    fc.omega_in = win;
    std::vector<unsigned char> ph(C.nodes_with_halo(), 0);
    std::mt19937 gen(99);
    for (auto &p : ph) p = gen() & 1;
    fc.phase = ph.data();
    std::vector<double> s;
    for (Lattice *L : {&A, &B, &C}) exchange_periodic_le(*L, 0.0, 0.0, s);
    A.stream_collide(fa);
    B.stream_collide(fb);
    C.stream_collide(fc);
    long bad = 0, nin = 0;
    for (int k = 0; k < NZ; ++k)
      for (int j = 0; j < NY; ++j)
        for (int i = 0; i < NX; ++i) {
          const std::size_t id = C.idx(i, j, k);
          const Lattice &R = ph[id] ? B : A;
          nin += ph[id];
          for (int q = 0; q < Q; ++q) {
            const double a = R.f(q)[id], c = C.f(q)[id];
            bad += std::memcmp(&a, &c, sizeof a) != 0;
          }
        }
    EXPECT_EQ(bad, 0) << "forcing mode " << mode;
    EXPECT_GT(nin, NX * NY * NZ / 4);
    EXPECT_LT(nin, 3 * NX * NY * NZ / 4);
  }
}

TEST(Contrast, RandomPhaseConservesMassAndMomentum)
{
  for (int mode = 0; mode < 2; ++mode) {
    Lattice L(NX, NY, NZ);
    randomise_nonequilibrium(L, 14);
    double m0, p0[3];
    totals(L, m0, p0);
    Forcing fc;
    Forces ff;
    ff.setup(fc, mode, L.nodes_with_halo(), 8);
    fc.omega = 1.0 / 0.6;
    fc.omega_in = 1.0 / 1.5;
    std::vector<unsigned char> ph(L.nodes_with_halo(), 0);
    std::mt19937 gen(100);
    for (auto &p : ph) p = gen() & 1;
    fc.phase = ph.data();
    std::vector<double> s;
    const int steps = 200;
    for (int t = 0; t < steps; ++t) {
      exchange_periodic_le(L, 0.0, 0.0, s);
      L.stream_collide(fc);
    }
    double m, p[3];
    totals(L, m, p);
    const double nodes = NX * NY * NZ;
    EXPECT_NEAR(m / m0, 1.0, 1e-13);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(p[d], p0[d] + steps * nodes * fc.g[d], 1e-13 * m0) << "mode " << mode;
  }
}

// Layered Couette flow under Lees-Edwards shear (velocity jump U across the periodic y length
// Ly): a slab of phase-1 nodes (viscosity lambda times the rest) between phase-0 layers. In the
// steady state the shear stress is uniform, so inside each layer the profile is linear with
// slopes s_in and s_out, mu_in s_in = mu_out s_out (slope ratio lambda), and the slopes add up
// to the jump: s_in h_in + s_out h_out = U. BGK is exact for a linear profile, so the ratio holds
// to round-off in the bulk of each layer; where the interface sits between the last node of
// one phase and the first of the other is the one thing a node field leaves open, so the
// effective slab thickness h_in = (U - s_out Ly) / (s_in - s_out) must lie within half a
// spacing of the flagged count at each of the two interfaces: |h_in - 16| <= 1.
TEST(Contrast, TwoViscosityCouetteProfile)
{
  const int nx = 4, ny = 32, nz = 1, j0 = 8, j1 = 24;    // phase 1 at j0 <= j < j1
  const double tau_out = 0.6, lambda = 5.0, tau_in = 0.5 + lambda * (tau_out - 0.5);
  const double U = 0.04;
  Lattice L(nx, ny, nz);
  Forcing fc;
  fc.omega = 1.0 / tau_out;
  fc.omega_in = 1.0 / tau_in;
  std::vector<unsigned char> ph(L.nodes_with_halo(), 0);
  for (int k = 0; k < nz; ++k)
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < nx; ++i) ph[L.idx(i, j, k)] = 1;
  fc.phase = ph.data();
  // start from the one-viscosity Couette profile: only the layered correction has to develop
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double u[3] = {U * ((j + 0.5) / ny - 0.5), 0.0, 0.0};
        L.set_equilibrium(i, j, k, 1.0, u);
      }
  std::vector<double> s;
  // the slowest mode decays as exp(-nu_out (2 pi / Ly)^2 t) at worst: 60000 steps are 74 times
  // its time at nu_out = 1/30, so nothing of the start remains at round-off level
  const int steps = 60000;
  for (int t = 0; t < steps; ++t) {
    exchange_periodic_le(L, U * (t + 0.5), U, s);
    L.stream_collide(fc);
  }
  std::vector<double> u(ny);
  for (int j = 0; j < ny; ++j) {
    double rho, J[3];
    L.moments(L.idx(0, j, 0), rho, J);
    u[j] = J[0] / rho;
    for (int i = 1; i < nx; ++i) {    // x-independent, as Couette flow is
      double r2, J2[3];
      L.moments(L.idx(i, j, 0), r2, J2);
      EXPECT_NEAR(J2[0] / r2, u[j], 1e-14);
    }
  }
  // slopes from node differences two nodes away from each interface (the inner layer runs
  // j0..j1-1, the outer layer j1..ny-1 then, across the sheared boundary, 0..j0-1 with -U added)
  auto slope = [&](int a, int b) { return (u[b] - u[a]) / (b - a); };
  const double s_in = slope(j0 + 2, j1 - 3);
  const double s_out = slope(j1 + 2, ny - 1);
  const double s_out2 = slope(2, j0 - 3);
  // linear in each layer's bulk: every node difference equals the layer's slope
  for (int j = j0 + 2; j < j1 - 3; ++j) EXPECT_NEAR(u[j + 1] - u[j], s_in, 1e-9 * U) << "j = " << j;
  for (int j = j1 + 2; j < ny - 1; ++j) EXPECT_NEAR(u[j + 1] - u[j], s_out, 1e-9 * U) << "j = " << j;
  EXPECT_NEAR(s_out2, s_out, 1e-9 * U);
  // across the sheared boundary the layer continues with the jump U taken out
  EXPECT_NEAR(u[0] + U - u[ny - 1], s_out, 1e-9 * U);
  // stress continuity: the slope ratio is lambda
  EXPECT_NEAR(s_out / s_in, lambda, 1e-6);
  const double h_in = (U - s_out * ny) / (s_in - s_out);
  EXPECT_NEAR(h_in, j1 - j0, 1.0);
  // and the one-viscosity case would have the slope U / Ly everywhere: the contrast changed it
  EXPECT_GT(s_out, 1.5 * U / ny);
  std::printf("s_out / s_in = %.12f, effective slab %.4f of %d flagged layers\n", s_out / s_in, h_in, j1 - j0);

  // The viscous stress (core/stress.h) of the collision the next step performs, with each node's
  // own rate: in each layer's bulk it is the layer's viscosity times its slope, the same in both
  // layers (the steady state carries one momentum flux), and its mean over the box is that flux.
  exchange_periodic_le(L, U * (steps + 0.5), U, s);
  const double mu_out = (tau_out - 0.5) / 3.0, mu_in = (tau_in - 0.5) / 3.0;
  const double sigma = mu_out * s_out;
  std::vector<double> sxy(ny);
  for (int j = 0; j < ny; ++j) {
    double f[Q], sg[6];
    const double F[3] = {0.0, 0.0, 0.0};
    for (int q = 0; q < Q; ++q) f[q] = L.population(q, L.idx(0 - c[q][0], j - c[q][1], 0 - c[q][2]));
    node_viscous_stress(f, ph[L.idx(0, j, 0)] ? fc.omega_in : fc.omega, F, sg);
    sxy[j] = sg[3];
  }
  for (int j = j0 + 2; j < j1 - 2; ++j) EXPECT_NEAR(sxy[j], mu_in * s_in, 1e-9 * sigma) << "j = " << j;
  for (int j = j1 + 2; j < ny + j0 - 2; ++j) EXPECT_NEAR(sxy[j % ny], sigma, 1e-9 * sigma) << "j = " << j;
  EXPECT_NEAR(mu_in * s_in, sigma, 1e-6 * sigma);
  double sum[6];
  sum_viscous_stress(L, fc, sum);
  const double mean = sum[3] / (nx * ny * nz);
  // the analytic mean stress: the two layers in series, the slab as thick as its flagged layers
  // (the profile above puts its interfaces midway between the phases' last and first nodes)
  const double series = U / ((j1 - j0) / mu_in + (ny - (j1 - j0)) / mu_out);
  std::printf("mean sigma_xy %.12g, uniform %.12g, series law %.12g\n", mean, sigma, series);
  double worst = 0.0;
  for (int j = 0; j < ny; ++j) worst = std::max(worst, std::fabs(sxy[j] / sigma - 1.0));
  std::printf("largest relative departure of a node's sigma_xy from the uniform one: %.2e\n", worst);
  // at the interface nodes too: the pulled populations carry the flux whatever the neighbours' rates
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(mean, sigma, 1e-9 * sigma);
  EXPECT_NEAR(mean, series, 1e-9 * series);
  // one rate for every node (a stress that ignores the contrast) is a third low here
  Forcing one = fc;
  one.phase = nullptr;
  sum_viscous_stress(L, one, sum);
  EXPECT_LT(sum[3] / (nx * ny * nz), 0.8 * sigma);
}
