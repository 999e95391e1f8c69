// The immersed-boundary kernels of core/coupling: the moment conditions each one is built on,
// its symmetry and continuity, exact interpolation of linear fields where the kernel promises
// it, and spreading as the exact adjoint of interpolation.
#include "coupling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace bloodlb::coupling;

namespace {
const Kernel ALL[] = {Kernel::TRILINEAR, Kernel::ROMA3, Kernel::PESKIN4, Kernel::COSINE4};
const char *name(Kernel k)
{
  switch (k) {
    case Kernel::TRILINEAR: return "2";
    case Kernel::ROMA3: return "3";
    case Kernel::PESKIN4: return "4";
    default: return "cos";
  }
}
// positions in and around a cell, including nodes, half-nodes and the breakpoints' neighbourhood
std::vector<double> positions()
{
  std::vector<double> s = {0.0, 0.5, 1.0, -1.0, 1e-12, 0.5 - 1e-12, 0.5 + 1e-12, 1.0 - 1e-12, 3.25, -7.75};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int i = 0; i < 200; ++i) s.push_back(u(rng));
  return s;
}
AxisStencil at(Kernel k, double s0)
{
  const double s[3] = {s0, s0, s0};
  return axis_stencil(k, s);
}
}    // namespace

TEST(Stencils, WidthAndNodesCoverTheSupport)
{
  for (Kernel k : ALL) {
    const int W = kernel_width(k);
    EXPECT_EQ(W, k == Kernel::TRILINEAR ? 2 : k == Kernel::ROMA3 ? 3 : 4);
    for (double s : positions()) {
      const AxisStencil st = at(k, s);
      ASSERT_EQ(st.n, W);
      // every node with a non-zero weight is in the stencil: the nodes just outside have none
      EXPECT_EQ(kernel_phi(k, s - (st.lo[0] - 1)), 0.0) << name(k) << " s " << s;
      EXPECT_EQ(kernel_phi(k, s - (st.lo[0] + W)), 0.0) << name(k) << " s " << s;
      for (int a = 0; a < W; ++a) EXPECT_GE(st.w[0][a], 0.0);
    }
    // a halo of kernel_halo layers holds the stencil of a point one spacing beyond the block
    const int H = kernel_halo(k);
    for (double s : {-1.5, -1.5 + 1e-9, 9.5 - 1e-9}) {    // block of 10 nodes: s in [-0.5, 9.5) +- 1
      const AxisStencil st = at(k, s);
      EXPECT_GE(st.lo[0], -H) << name(k);
      EXPECT_LE(st.lo[0] + W - 1, 10 + H - 1) << name(k);
    }
  }
}

TEST(Stencils, PartitionOfUnityAndFirstMoment)
{
  for (Kernel k : ALL) {
    double worst_first = 0.0;
    for (double s : positions()) {
      const AxisStencil st = at(k, s);
      double sum = 0.0, first = 0.0;
      for (int a = 0; a < st.n; ++a) {
        sum += st.w[0][a];
        first += (st.lo[0] + a - s) * st.w[0][a];
      }
      EXPECT_NEAR(sum, 1.0, 1e-14) << name(k) << " s " << s;
      if (k != Kernel::COSINE4) {
        EXPECT_NEAR(first, 0.0, 1e-13) << name(k) << " s " << s;
      }
      worst_first = std::max(worst_first, std::fabs(first));
    }
    // the cosine kernel is the one without a zero first moment: it must show
    if (k == Kernel::COSINE4) {
      EXPECT_GT(worst_first, 1e-3);
    }
  }
}

TEST(Stencils, EvenOddAndSumOfSquares)
{
  for (Kernel k : ALL) {
    double sq_min = 1e9, sq_max = -1e9;
    for (double s : positions()) {
      const AxisStencil st = at(k, s);
      double even = 0.0, odd = 0.0, sq = 0.0;
      for (int a = 0; a < st.n; ++a) {
        const int node = st.lo[0] + a;
        ((node % 2 + 2) % 2 ? odd : even) += st.w[0][a];
        sq += st.w[0][a] * st.w[0][a];
      }
      if (k == Kernel::PESKIN4 || k == Kernel::COSINE4) {
        EXPECT_NEAR(even, 0.5, 1e-14) << name(k) << " s " << s;
        EXPECT_NEAR(odd, 0.5, 1e-14) << name(k) << " s " << s;
      }
      sq_min = std::min(sq_min, sq);
      sq_max = std::max(sq_max, sq);
    }
    if (k == Kernel::ROMA3) {
      EXPECT_NEAR(sq_min, 0.5, 1e-14);
      EXPECT_NEAR(sq_max, 0.5, 1e-14);
    } else if (k != Kernel::TRILINEAR) {
      EXPECT_NEAR(sq_min, 0.375, 1e-14) << name(k);
      EXPECT_NEAR(sq_max, 0.375, 1e-14) << name(k);
    } else {
      EXPECT_NEAR(sq_min, 0.5, 1e-12);    // between nodes
      EXPECT_NEAR(sq_max, 1.0, 1e-12);    // on a node
    }
  }
}

TEST(Stencils, SymmetricAndContinuous)
{
  for (Kernel k : ALL) {
    const double W = kernel_width(k);
    for (double r = 0.0; r <= 0.5 * W + 0.25; r += 0.0625) EXPECT_EQ(kernel_phi(k, r), kernel_phi(k, -r)) << name(k);
    // continuous at the breakpoints (the half and whole spacings) and zero at the support's edge
    for (double b = 0.5; b <= 0.5 * W; b += 0.5) {
      const double lo = kernel_phi(k, b - 1e-10), hi = kernel_phi(k, b + 1e-10);
      EXPECT_NEAR(lo, hi, 1e-8) << name(k) << " at " << b;
    }
    EXPECT_NEAR(kernel_phi(k, 0.5 * W - 1e-12), 0.0, 1e-5) << name(k);
    // a point at -s has the mirrored weights of the point at s
    for (double s : {0.1, 0.37, 0.5, 0.8}) {
      const AxisStencil p = at(k, s), m = at(k, -s);
      for (int a = 0; a < p.n; ++a)
        for (int b = 0; b < m.n; ++b)
          if (p.lo[0] + a == -(m.lo[0] + b)) {
            EXPECT_NEAR(p.w[0][a], m.w[0][b], 1e-15) << name(k) << " s " << s;
          }
    }
  }
}

namespace {
// a small field of three components per node, origin at node (0,0,0) with 4 nodes of margin
struct Field {
  static constexpr int M = 4, N = 12, S = N + 2 * M;
  std::vector<double> v = std::vector<double>(3 * S * S * S, 0.0);
  double *origin() { return v.data() + 3 * (M + S * (M + S * M)); }
  double &at(int i, int j, int k, int c) { return origin()[3 * (i + S * (j + S * k)) + c]; }
};
}    // namespace

TEST(Stencils, LinearFieldsInterpolatedExactlyWhereTheMomentVanishes)
{
  for (Kernel k : ALL) {
    Field f;
    const double g[3][4] = {{0.3, -1.2, 0.7, 2.0}, {-0.4, 0.25, 1.1, -3.0}, {1.5, 0.0, -0.6, 0.5}};
    for (int kk = -Field::M; kk < Field::N + Field::M; ++kk)
      for (int j = -Field::M; j < Field::N + Field::M; ++j)
        for (int i = -Field::M; i < Field::N + Field::M; ++i)
          for (int c = 0; c < 3; ++c) f.at(i, j, kk, c) = g[c][0] * i + g[c][1] * j + g[c][2] * kk + g[c][3];
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0.0, Field::N - 1.0);
    double worst = 0.0;
    for (int t = 0; t < 100; ++t) {
      const double s[3] = {u(rng), u(rng), u(rng)};
      double out[3];
      interpolate(axis_stencil(k, s), f.origin(), Field::S, (std::ptrdiff_t) Field::S * Field::S, out);
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::fabs(out[c] - (g[c][0] * s[0] + g[c][1] * s[1] + g[c][2] * s[2] + g[c][3])));
    }
    if (k == Kernel::COSINE4) {
      EXPECT_GT(worst, 1e-4) << "the cosine kernel does not promise linear fields";
    } else {
      EXPECT_LT(worst, 1e-12) << name(k);
    }
  }
}

TEST(Stencils, SpreadingIsTheAdjointOfInterpolationAndConservesForce)
{
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(-0.5, Field::N - 0.5);
  for (Kernel k : ALL) {
    Field field, spread_into;
    for (double &x : field.v) x = u(rng);
    // <u, S f> = <I u, f> over several points, and sum(S f) = sum f
    double lhs = 0.0, rhs = 0.0, total[3] = {0, 0, 0}, want[3] = {0, 0, 0};
    for (int p = 0; p < 20; ++p) {
      const double s[3] = {pos(rng), pos(rng), pos(rng)}, fp[3] = {u(rng), u(rng), u(rng)};
      const AxisStencil st = axis_stencil(k, s);
      double ui[3];
      interpolate(st, field.origin(), Field::S, (std::ptrdiff_t) Field::S * Field::S, ui);
      spread(st, spread_into.origin(), Field::S, (std::ptrdiff_t) Field::S * Field::S, fp);
      for (int c = 0; c < 3; ++c) {
        rhs += ui[c] * fp[c];
        want[c] += fp[c];
      }
    }
    for (std::size_t m = 0; m < field.v.size(); ++m) {
      lhs += field.v[m] * spread_into.v[m];
      total[m % 3] += spread_into.v[m];
    }
    EXPECT_NEAR(lhs, rhs, 1e-13 * (1.0 + std::fabs(rhs))) << name(k);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(total[c], want[c], 1e-13) << name(k);
  }
}
