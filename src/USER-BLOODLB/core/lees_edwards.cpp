#include "lees_edwards.h"

#include <cmath>
#include <utility>

namespace bloodlb {

using namespace d3q19;

LeShift le_shift(double offset, int nx_global)
{
  double o = std::fmod(offset, (double) nx_global);
  if (o < 0.0) o += nx_global;
  double fl = std::floor(o);
  LeShift sh{(int) fl, o - fl};
  if (sh.n >= nx_global) sh.n -= nx_global;    // o rounded up to Nx
  return sh;
}

namespace {
// The boost with the crossing set fixed at compile time: the pack loop runs it for every node of
// two boundary layers each step, so the generic loop over all 19 directions would dominate it.
// F: the force of the sweep that made f (lattice units): the node's velocity is (J* - F/2)/rho,
// as in every other use of the stored post-collision populations (Guo forcing).
template <int SIGN, std::size_t... QS>
inline void boost_t(const double *f, const double F[3], double V, double *out, std::index_sequence<QS...>)
{
  const double rho = (f[QS] + ...);
  const double jx = ((c[QS][0] * f[QS]) + ...) - 0.5 * F[0];
  const double jy = ((c[QS][1] * f[QS]) + ...) - 0.5 * F[1];
  const double jz = ((c[QS][2] * f[QS]) + ...) - 0.5 * F[2];
  const double ux = jx / rho, uy = jy / rho, uz = jz / rho;
  constexpr Crossing cr = crossing(1, SIGN);
  double mass = 0.0, px = 0.0;
  int a = 0, iplus = 0, iminus = 0;
  for (int q : cr.q) {
    const double cx = c[q][0];
    const double cu = cx * ux + c[q][1] * uy + c[q][2] * uz;
    // feq(rho, u + V ex) - feq(rho, u)
    const double d = w[q] * rho *
        (3.0 * cx * V + 4.5 * (2.0 * cu * cx * V + cx * cx * V * V) - 1.5 * (2.0 * ux * V + V * V));
    out[a] = f[q] + d;
    mass += f[q];
    px += cx * d;
    if (c[q][0] == 1) iplus = a;
    if (c[q][0] == -1) iminus = a;
    ++a;
  }
  // exchange between the c_x = +-1 members: x momentum changes by exactly V times the mass
  const double delta = V * mass - px;
  out[iplus] += 0.5 * delta;
  out[iminus] -= 0.5 * delta;
}
}    // namespace

void le_boost(const double f[Q], int sign, double V, double out[5], const double *F)
{
  const double zero[3] = {0.0, 0.0, 0.0};
  if (!F) F = zero;
  if (sign > 0)
    boost_t<1>(f, F, V, out, std::make_index_sequence<Q>{});
  else
    boost_t<-1>(f, F, V, out, std::make_index_sequence<Q>{});
}

void le_pack(const Lattice &lat, int side, double V, int i0, int i1, double *out, const Forcing *force)
{
  const int j = side ? lat.ny() - 1 : 0;
  double fn[Q], F[3] = {0.0, 0.0, 0.0};
  if (force)
    for (int d = 0; d < 3; ++d) F[d] = force->g[d];
  const bool field = force && (force->field[0] || force->field[1] || force->field[2] || force->chunks.mask);
  std::size_t m = 0;
  for (int k = 0; k < lat.nz(); ++k) {
    const std::size_t row = lat.idx(0, j, k);
    for (int i = i0; i < i1; ++i) {
      for (int q = 0; q < Q; ++q) fn[q] = lat.population(q, row + i);
      if (field)
        for (int d = 0; d < 3; ++d) F[d] = node_force(*force, lat, d, i, j, k);
      if (side)
        boost_t<1>(fn, F, V, out + m, std::make_index_sequence<Q>{});
      else
        boost_t<-1>(fn, F, V, out + m, std::make_index_sequence<Q>{});
      m += 5;
    }
  }
}

int le_source_start(int side, int gx0, LeShift sh, int nx_global)
{
  // bottom: x + offset -> nodes gx+n, gx+n+1; top: x - offset -> nodes gx-n-1, gx-n
  int s = side == 0 ? gx0 + sh.n : gx0 - sh.n - 1;
  s %= nx_global;
  if (s < 0) s += nx_global;
  return s;
}

void le_unpack(Lattice &lat, int side, const double *row, int nx_global, int gx0, LeShift sh)
{
  le_unpack(lat, side, row, nx_global, gx0, sh, lat.x_wrap());
}

void le_unpack(Lattice &lat, int side, const double *row, int nx_global, int gx0, LeShift sh, bool x_halo)
{
  const int j = side ? lat.ny() : -1;
  const Crossing cr = crossing(1, side ? -1 : 1);
  const int start = le_source_start(side, gx0, sh, nx_global);
  const double s = sh.s;
  for (int k = 0; k < lat.nz(); ++k) {
    const double *rk = row + (std::size_t) k * nx_global * 5;
    const int i0 = x_halo ? -1 : 0, i1 = x_halo ? lat.nx() + 1 : lat.nx();
    for (int i = i0; i < i1; ++i) {
      // the two neighbouring source nodes a (lower index) and b = a+1, cyclic in x
      int a = start + i;
      if (a < 0) a += nx_global;
      if (a >= nx_global) a -= nx_global;
      int b = a + 1;
      if (b >= nx_global) b -= nx_global;
      // bottom: value at gx+n+s = (1-s) f[a] + s f[b]; top: value at gx-n-s = s f[a] + (1-s) f[b]
      const double wa = side == 0 ? 1.0 - s : s;
      const double wb = 1.0 - wa;
      const std::size_t id = lat.idx(i, j, k);
      for (int m = 0; m < 5; ++m) lat.set_halo_population(cr.q[m], id, wa * rk[a * 5 + m] + wb * rk[b * 5 + m]);
    }
  }
}

void exchange_periodic_le(Lattice &lat, double offset, double U, std::vector<double> &scratch,
                          const Forcing *force)
{
  const int nx = lat.nx(), nz = lat.nz();
  const std::size_t n = (std::size_t) nx * nz * 5;
  if (scratch.size() < 2 * n) scratch.resize(2 * n);
  double *top = scratch.data(), *bot = scratch.data() + n;
  const LeShift sh = le_shift(offset, nx);
  lat.set_x_wrap(true);
  if (!lat.x_halo_current()) lat.periodic_self(0);
  le_pack(lat, 1, -U, 0, nx, top, force);    // top layer seen from below moves with -U
  le_pack(lat, 0, +U, 0, nx, bot, force);    // bottom layer seen from above moves with +U
  le_unpack(lat, 0, top, nx, 0, sh);
  le_unpack(lat, 1, bot, nx, 0, sh);
  lat.periodic_self(2);
}

}    // namespace bloodlb
