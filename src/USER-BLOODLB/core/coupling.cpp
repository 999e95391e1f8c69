#include "coupling.h"

#include "lattice.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace bloodlb {
namespace coupling {

void velocity_at_runs(const Lattice &lat, const Forcing &fc, const int *runs, std::size_t nruns, int xshift,
                      double scale, double *origin, std::ptrdiff_t sy, std::ptrdiff_t sz)
{
  // sparse rows cost a miss per population array each: a few rows' misses in flight (raw
  // addresses in FP64 storage only)
  constexpr std::size_t AHEAD = 4;
  const bool raw = lat.precision() == Precision::FP64;
  for (std::size_t r = 0; r < nruns; ++r) {
    if (raw && r + AHEAD < nruns) {
      const int *a = runs + 4 * (r + AHEAD);
      const std::size_t id = lat.idx(std::max(a[0] - xshift, 0), a[2], a[3]);
      for (int q = 0; q < Lattice::Q; ++q) __builtin_prefetch(lat.f(q) + id);
    }
    const int *run = runs + 4 * r;
    const int j = run[2], k = run[3];
    for (int i = std::max(run[0] - xshift, 0); i < std::min(run[1] - xshift, lat.nx()); ++i) {
      double F[3];
      for (int c = 0; c < 3; ++c) F[c] = node_force(fc, lat, c, i, j, k);
      lat.velocity_from_moments(lat.idx(i, j, k), F, scale, origin + 3 * ((i + xshift) + j * sy + k * sz));
    }
  }
}

int kernel_width(Kernel k)
{
  switch (k) {
    case Kernel::TRILINEAR: return 2;
    case Kernel::ROMA3: return 3;
    default: return 4;
  }
}

int kernel_halo(Kernel k) { return kernel_width(k) / 2 + 1; }

double kernel_phi(Kernel k, double r)
{
  r = std::fabs(r);
  switch (k) {
    case Kernel::TRILINEAR: return r < 1.0 ? 1.0 - r : 0.0;
    case Kernel::ROMA3:
      if (r <= 0.5) return (1.0 + std::sqrt(1.0 - 3.0 * r * r)) / 3.0;
      if (r < 1.5) return (5.0 - 3.0 * r - std::sqrt(1.0 - 3.0 * (1.0 - r) * (1.0 - r))) / 6.0;
      return 0.0;
    case Kernel::PESKIN4:
      if (r <= 1.0) return (3.0 - 2.0 * r + std::sqrt(1.0 + 4.0 * r - 4.0 * r * r)) / 8.0;
      if (r < 2.0) return (5.0 - 2.0 * r - std::sqrt(-7.0 + 12.0 * r - 4.0 * r * r)) / 8.0;
      return 0.0;
    case Kernel::COSINE4: return r < 2.0 ? 0.25 * (1.0 + std::cos(0.5 * M_PI * r)) : 0.0;
  }
  return 0.0;
}

AxisStencil axis_stencil(Kernel k, const double s[3])
{
  AxisStencil st;
  st.n = kernel_width(k);
  for (int d = 0; d < 3; ++d) {
    if (k == Kernel::TRILINEAR) {
      // the 2-point weights as the cell fraction, not through phi: 1 - (1 - w) need not be w
      const double f = std::floor(s[d]);
      st.lo[d] = (int) f;
      st.w[d][1] = s[d] - f;
      st.w[d][0] = 1.0 - st.w[d][1];
      continue;
    }
    // the first node within half the kernel's width below s
    st.lo[d] = (int) std::floor(s[d] - 0.5 * (st.n - 2));
    for (int a = 0; a < st.n; ++a) st.w[d][a] = kernel_phi(k, s[d] - (st.lo[d] + a));
  }
  return st;
}

void interpolate(const AxisStencil &st, const double *origin, std::ptrdiff_t sy, std::ptrdiff_t sz, double u[3])
{
  const int n = st.n;
  const double *base = origin + 3 * (st.lo[0] + st.lo[1] * sy + st.lo[2] * sz);
  for (int c = 0; c < 3; ++c) {
    double s = 0.0;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j) {
        const double wjk = st.w[1][j], wk = st.w[2][k];
        const double *row = base + 3 * (j * sy + k * sz) + c;
        for (int i = 0; i < n; ++i) s += st.w[0][i] * wjk * wk * row[3 * i];
      }
    u[c] = s;
  }
}

void spread(const AxisStencil &st, double *origin, std::ptrdiff_t sy, std::ptrdiff_t sz, const double f[3])
{
  const int n = st.n;
  double *base = origin + 3 * (st.lo[0] + st.lo[1] * sy + st.lo[2] * sz);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j) {
      double *row = base + 3 * (j * sy + k * sz);
      for (int i = 0; i < n; ++i) {
        const double w = st.w[0][i] * st.w[1][j] * st.w[2][k];
        for (int c = 0; c < 3; ++c) row[3 * i + c] += w * f[c];
      }
    }
}

namespace {
// A(delta) = integral of phi(r) phi(r - delta) dr: the per-axis weight of a node pair delta
// apart averaged over positions of the point in the cell (phi is piecewise smooth between
// multiples of 1/2; Simpson per half spacing is exact to round-off for these kernels' smooth
// pieces at this resolution)
double autocorrelation(Kernel k, int delta)
{
  const int W = kernel_width(k);
  const int n = 4000;    // Simpson intervals per half spacing
  double sum = 0.0;
  for (int piece = -W; piece < W; ++piece) {
    const double a = 0.5 * piece, h = 0.5 / n;
    double p = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double r = a + i * h;
      const double v = kernel_phi(k, r) * kernel_phi(k, r - delta);
      p += (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0)) * v;
    }
    sum += p * h / 3.0;
  }
  return sum;
}
}    // namespace

PointMobility point_mobility(double tau, int L, double tol, int max_steps, Kernel kernel)
{
  if (!(tau > 0.5)) throw std::invalid_argument("point_mobility: tau must exceed 1/2");
  const int W = kernel_width(kernel), R = W - 1, D = 2 * W - 1;    // offsets -R..R between stencil nodes
  if (L < std::max(4, 2 * W)) throw std::invalid_argument("point_mobility: L must be at least 4 and twice the kernel width");
  Lattice lat(L, L, L);
  const double u0[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < L; ++k)
    for (int j = 0; j < L; ++j)
      for (int i = 0; i < L; ++i) lat.set_equilibrium(i, j, k, 1.0, u0);
  // an x force on node (0,0,0): small enough to stay linear (Mach ~ 1e-5), large enough that
  // round-off in the moments (1e-16) stays far below the convergence tolerance
  const double F = 1e-4;
  const std::size_t n = lat.nodes_with_halo();
  std::vector<double> fx(n, 0.0), fy(n, 0.0), fz(n, 0.0);
  fx[lat.idx(0, 0, 0)] = F;
  Forcing fc;
  fc.omega = 1.0 / tau;
  fc.g[0] = -F / ((double) L * L * L);
  fc.field[0] = fx.data();
  fc.field[1] = fy.data();
  fc.field[2] = fz.data();
  auto wrap = [L](int a) { return ((a % L) + L) % L; };
  // G(d) = u_x(d) / F for node offsets d in {-R..R}^3, u = (J - F/2)/rho as the coupling reads it
  const int NG = D * D * D, centre = NG / 2;
  auto response = [&](std::vector<double> &G) {
    G.resize(NG);
    int m = 0;
    for (int dk = -R; dk <= R; ++dk)
      for (int dj = -R; dj <= R; ++dj)
        for (int di = -R; di <= R; ++di, ++m) {
          const std::size_t id = lat.idx(wrap(di), wrap(dj), wrap(dk));
          double rho, J[3];
          lat.moments(id, rho, J);
          G[m] = (J[0] - 0.5 * (fc.g[0] + fx[id])) / rho / F;
        }
  };
  std::vector<double> G, Gold;
  response(Gold);
  int steps = 0;
  const int chunk = 50;
  for (;;) {
    for (int s = 0; s < chunk; ++s) {
      lat.periodic_self(1);
      lat.periodic_self(0);
      lat.periodic_self(2);
      lat.stream_collide(fc);
    }
    steps += chunk;
    response(G);
    double change = 0.0;
    for (int m = 0; m < NG; ++m) change = std::fmax(change, std::fabs(G[m] - Gold[m]));
    if (change < tol * std::fabs(G[centre])) break;
    if (steps >= max_steps)
      throw std::runtime_error("point_mobility: no steady state after " + std::to_string(steps) + " steps");
    Gold = G;
  }
  PointMobility pm;
  pm.steps = steps;
  // v = sum_{n,n'} w_n w_n' G(n - n') F, the weights products over axes, so each axis contributes
  // the sum of w_a w_b over its node pairs a - b = delta: averaged over a uniform position in
  // the cell that is the kernel's autocorrelation (2/3 and 1/6 for the trilinear kernel)
  std::vector<double> mean(D), node(D, 0.0), cell(D, 0.0);
  for (int d = 0; d < D; ++d) mean[d] = autocorrelation(kernel, d - R);
  if (kernel == Kernel::TRILINEAR) mean = {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0};
  for (int which = 0; which < 2; ++which) {    // a point on a node, and at a cell centre
    const double s[3] = {0.5 * which, 0.5 * which, 0.5 * which};
    const AxisStencil st = axis_stencil(kernel, s);
    std::vector<double> &pair = which ? cell : node;
    for (int a = 0; a < st.n; ++a)
      for (int b = 0; b < st.n; ++b) pair[a - b + R] += st.w[0][a] * st.w[0][b];
  }
  int m = 0;
  for (int dk = 0; dk < D; ++dk)
    for (int dj = 0; dj < D; ++dj)
      for (int di = 0; di < D; ++di, ++m) {
        pm.mean += mean[di] * mean[dj] * mean[dk] * G[m];
        pm.at_node += node[di] * node[dj] * node[dk] * G[m];
        pm.at_centre += cell[di] * cell[dj] * cell[dk] * G[m];
      }
  return pm;
}

double friction_g(double tau, int L, Kernel kernel)
{
  const double eta = (tau - 0.5) / 3.0;
  const PointMobility pm = point_mobility(tau, L, 1e-9, 400000, kernel);
  return 1.0 / (eta * (pm.mean + hasimoto_mobility_shift(eta, L)));
}

}    // namespace coupling
}    // namespace bloodlb
