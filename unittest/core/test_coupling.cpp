// Point coupling kernels: the trilinear stencil, and the lattice self-mobility of a point force.
#include "coupling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

using namespace bloodlb::coupling;

TEST(Coupling, StencilWeightsSumToOneAndInterpolateLinearFieldsExactly)
{
  const double s[3] = {2.3, -0.75, 7.999};
  const AxisStencil st = axis_stencil(Kernel::TRILINEAR, s);
  EXPECT_EQ(st.lo[0], 2);
  EXPECT_EQ(st.lo[1], -1);
  EXPECT_EQ(st.lo[2], 7);
  double sum = 0.0, lin = 0.0;
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const double w = st.w[0][di] * st.w[1][dj] * st.w[2][dk];
        EXPECT_GE(w, 0.0);
        sum += w;
        // a linear field a.x + b is reproduced at the point
        lin += w * (0.5 * (st.lo[0] + di) - 2.0 * (st.lo[1] + dj) + 3.0 * (st.lo[2] + dk) + 1.0);
      }
  EXPECT_NEAR(sum, 1.0, 1e-15);
  EXPECT_NEAR(lin, 0.5 * s[0] - 2.0 * s[1] + 3.0 * s[2] + 1.0, 1e-12);
}

TEST(Coupling, PointMobilityFollowsHasimotoWithBoxSize)
{
  // Independent of the constant g itself: the finite-size shift between two boxes must be
  // Hasimoto's 2.837/(6 pi eta L) difference (to its O(L^-3) remainder).
  const double tau = 1.0, eta = (tau - 0.5) / 3.0;
  const PointMobility a = point_mobility(tau, 12), b = point_mobility(tau, 24);
  const double want = hasimoto_mobility_shift(eta, 12) - hasimoto_mobility_shift(eta, 24);
  EXPECT_NEAR(b.mean - a.mean, want, 0.03 * want);
  // the lattice's response is largest on a node and smallest between nodes
  EXPECT_GT(b.at_node, b.mean);
  EXPECT_LT(b.at_centre, b.mean);
}

namespace {
// The same steady point-force response, computed without the code's lattice: the linearised
// steady BGK D3Q19 equations with Guo forcing, solved mode by mode in Fourier space. With the
// pre-collision populations f_q(x) = f*_q(x - c_q) and f* = f - omega (f - feq) + S,
//   (e^{i k.c_q} - 1 + omega) f_q - omega w_q (rho + 3 c_q.(J + F/2)) = 3 w_q c_q.F
// for each wave vector k != 0 (the k = 0 part is the balancing body force), and
// u = J + F/2. A unit x force on node 0 has F(k) = e_x / L^3.
std::vector<double> fourier_response(double tau, int L, int R = 1)
{
  static const int cv[19][3] = {{0, 0, 0},  {1, 0, 0},  {-1, 0, 0}, {0, 1, 0},  {0, -1, 0}, {0, 0, 1},  {0, 0, -1},
                                {1, 1, 0},  {-1, -1, 0}, {1, -1, 0}, {-1, 1, 0}, {1, 0, 1},  {-1, 0, -1}, {1, 0, -1},
                                {-1, 0, 1}, {0, 1, 1},  {0, -1, -1}, {0, 1, -1}, {0, -1, 1}};
  double wq[19];
  for (int q = 0; q < 19; ++q) {
    const int n = std::abs(cv[q][0]) + std::abs(cv[q][1]) + std::abs(cv[q][2]);
    wq[q] = n == 0 ? 1.0 / 3.0 : n == 1 ? 1.0 / 18.0 : 1.0 / 36.0;
  }
  using C = std::complex<double>;
  const double omega = 1.0 / tau, N = double(L) * L * L;
  const int D = 2 * R + 1;
  std::vector<double> G(D * D * D, 0.0);    // u_x at node offsets {-R..R}^3, same order as the code
  for (int a = 0; a < L; ++a)
    for (int b = 0; b < L; ++b)
      for (int e = 0; e < L; ++e) {
        if (a == 0 && b == 0 && e == 0) continue;
        const double k[3] = {2 * M_PI * a / L, 2 * M_PI * b / L, 2 * M_PI * e / L};
        C A[19][20];
        for (int q = 0; q < 19; ++q) {
          const double kc = k[0] * cv[q][0] + k[1] * cv[q][1] + k[2] * cv[q][2];
          for (int p = 0; p < 19; ++p) {
            const double cc = cv[q][0] * cv[p][0] + cv[q][1] * cv[p][1] + cv[q][2] * cv[p][2];
            A[q][p] = -omega * wq[q] * (1.0 + 3.0 * cc);
          }
          A[q][q] += std::exp(C(0.0, kc)) - 1.0 + omega;
          // right-hand side: S = (1 - omega/2) 3 w c.F plus the omega 3 w c.F/2 of feq
          A[q][19] = 3.0 * wq[q] * cv[q][0] / N;
        }
        // Gaussian elimination with partial pivoting
        for (int c = 0; c < 19; ++c) {
          int piv = c;
          for (int r = c + 1; r < 19; ++r)
            if (std::abs(A[r][c]) > std::abs(A[piv][c])) piv = r;
          if (piv != c)
            for (int m = 0; m < 20; ++m) std::swap(A[c][m], A[piv][m]);
          for (int r = c + 1; r < 19; ++r) {
            const C f = A[r][c] / A[c][c];
            for (int m = c; m < 20; ++m) A[r][m] -= f * A[c][m];
          }
        }
        C f[19];
        for (int r = 18; r >= 0; --r) {
          C v = A[r][19];
          for (int m = r + 1; m < 19; ++m) v -= A[r][m] * f[m];
          f[r] = v / A[r][r];
        }
        C ux = 0.5 / N;
        for (int q = 0; q < 19; ++q) ux += double(cv[q][0]) * f[q];
        int m = 0;
        for (int dk = -R; dk <= R; ++dk)
          for (int dj = -R; dj <= R; ++dj)
            for (int di = -R; di <= R; ++di, ++m)
              G[m] += (ux * std::exp(C(0.0, k[0] * di + k[1] * dj + k[2] * dk))).real();
      }
  return G;
}

// g from that response: the trilinear weights of a point uniform in its cell give, per axis,
// int (1-s)^2 + s^2 ds = 2/3 for equal nodes and int s (1-s) ds = 1/6 for neighbours
double fourier_g(double tau, int L)
{
  const std::vector<double> G = fourier_response(tau, L);
  const double c1[3] = {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0};
  double mean = 0.0;
  int m = 0;
  for (int dk = 0; dk < 3; ++dk)
    for (int dj = 0; dj < 3; ++dj)
      for (int di = 0; di < 3; ++di, ++m) mean += c1[di] * c1[dj] * c1[dk] * G[m];
  const double eta = (tau - 0.5) / 3.0;
  return 1.0 / (eta * (mean + 2.837297 / (6.0 * M_PI * eta * L)));
}

// g for any kernel from the Fourier response: the per-axis pair weights averaged over positions
// in the cell by sampling (the code integrates phi(r) phi(r - d) instead)
double fourier_g(double tau, int L, Kernel kernel)
{
  const int W = kernel_width(kernel), R = W - 1, D = 2 * R + 1;
  const std::vector<double> G = fourier_response(tau, L, R);
  std::vector<double> A(D, 0.0);
  const int n = 20000;
  for (int t = 0; t < n; ++t) {
    const double s[3] = {(t + 0.5) / n, 0.0, 0.0};
    const AxisStencil st = axis_stencil(kernel, s);
    for (int a = 0; a < W; ++a)
      for (int b = 0; b < W; ++b) A[a - b + R] += st.w[0][a] * st.w[0][b] / n;
  }
  double mean = 0.0;
  int m = 0;
  for (int dk = 0; dk < D; ++dk)
    for (int dj = 0; dj < D; ++dj)
      for (int di = 0; di < D; ++di, ++m) mean += A[di] * A[dj] * A[dk] * G[m];
  const double eta = (tau - 0.5) / 3.0;
  return 1.0 / (eta * (mean + 2.837297 / (6.0 * M_PI * eta * L)));
}
}    // namespace

TEST(Coupling, FrictionConstantPerStencilAgreesWithFourierSolve)
{
  // the time-stepped steady state against the linear Fourier solve, for every kernel; and the
  // point of the wider kernels: the self-mobility varies less with the position in the cell
  const PointMobility tri = point_mobility(1.0, 16);
  const double spread_tri = (tri.at_node - tri.at_centre) / tri.mean;
  for (Kernel k : {Kernel::ROMA3, Kernel::PESKIN4, Kernel::COSINE4}) {
    const double g = friction_g(1.0, 16, k), gf = fourier_g(1.0, 16, k);
    std::printf("  kernel width %d: g = %.9f (time stepping), %.9f (Fourier)\n", kernel_width(k), g, gf);
    EXPECT_NEAR(g, gf, 5e-4 * gf) << "kernel width " << kernel_width(k);
    const PointMobility pm = point_mobility(1.0, 16, 1e-9, 400000, k);
    const double spread = std::fabs(pm.at_node - pm.at_centre) / pm.mean;
    std::printf("    node-to-centre spread of the self-mobility %.4f (trilinear %.4f)\n", spread, spread_tri);
    EXPECT_LT(spread, 0.2 * spread_tri) << "kernel width " << kernel_width(k);
  }
  // the trilinear kernel's Fourier g through the sampled pair weights is the analytic one's
  EXPECT_NEAR(fourier_g(1.0, 16, Kernel::TRILINEAR), fourier_g(1.0, 16), 1e-6 * 13.55);
}

TEST(Coupling, FrictionConstantPinnedAndIndependent)
{
  // doc/fix_bloodlb_np.rst's table (16^3), within 1%: the code's time-stepped steady state, and
  // the Fourier solve above, which must also agree with each other to the code's convergence
  const double taus[] = {0.51, 0.6, 0.8, 1.0, 1.5, 2.0};
  const double documented[] = {19.25, 18.48, 15.90, 13.55, 9.59, 7.28};
  for (int i = 0; i < 6; ++i) {
    const double g = friction_g(taus[i], 16), gf = fourier_g(taus[i], 16);
    std::printf("  tau %.2f: g = %.6f (time stepping), %.6f (Fourier), documented %.2f\n", taus[i], g, gf,
                documented[i]);
    EXPECT_NEAR(g, documented[i], 0.01 * documented[i]) << "tau " << taus[i];
    EXPECT_NEAR(gf, documented[i], 0.01 * documented[i]) << "tau " << taus[i];
    // 1-2e-4 apart for tau >= 0.6 (the code's run has a finite force, this solve is linear); at
    // tau = 0.51 the code's force makes u/nu ~ 0.5 at the node and the two differ by 0.34%
    EXPECT_NEAR(g, gf, (taus[i] < 0.55 ? 5e-3 : 5e-4) * gf) << "tau " << taus[i];
  }
  // a lattice property: 24^3 and 32^3 give the same g once Hasimoto's shift is removed (0.3%)
  for (int L : {24, 32}) {
    const double gL = fourier_g(1.0, L);
    EXPECT_NEAR(gL, 13.55, 0.003 * 13.55) << "L " << L;
  }
  EXPECT_NEAR(friction_g(1.0, 24), fourier_g(1.0, 24), 5e-4 * 13.55);
}
