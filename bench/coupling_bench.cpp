// What coupled particles cost the fluid sweep (core, no MPI, no LAMMPS), the variants alternating
// in one process and timed in thread CPU time (as kernel_bench), so a shared machine's time
// slicing drops out: the sweep alone; with the velocity output in the coupled field's layout (a
// node's three components together) written component by component (the generic path) and as
// whole streamed vectors; with the spread force of N particles' trilinear stencils (2x2x2 nodes
// at random points) as a per-node field read at every node (dense) and held in chunks, spread
// and the chunks built every step as fix bloodlb/fluid does (chunk_build: that alone); and with
// no velocity output in the sweep, the velocity made afterwards at the stencils' nodes only
// (vout_sparse, and twoway_sparse with the chunks). Usage: coupling_bench nx ny nz N steps
// rounds; by hand (build/coupling_bench), numbers in doc/benchmarks.rst.
#include "coupling.h"
#include "force_chunks.h"
#include "cpu_time.h"
#include "lattice.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

using namespace bloodlb;

int main(int argc, char **argv)
{
  if (argc != 7) {
    std::fprintf(stderr, "usage: coupling_bench nx ny nz N steps rounds\n");
    return 1;
  }
  const int nx = std::atoi(argv[1]), ny = std::atoi(argv[2]), nz = std::atoi(argv[3]);
  const int np = std::atoi(argv[4]), steps = std::atoi(argv[5]), rounds = std::atoi(argv[6]);
  if (nx < 2 || ny < 2 || nz < 2 || np < 1 || steps < 1 || rounds < 1) {
    std::fprintf(stderr, "coupling_bench: positive integers expected (lattice at least 2 per axis)\n");
    return 1;
  }
  Lattice L(nx, ny, nz);
  L.set_x_wrap(true);    // one block holding the periodic x extent, as on one rank
  // the coupled field's layout: rows of a node's 3 components on 64-byte lines
  const std::size_t sy = 3 * (std::size_t) ((nx + 4 + 7) / 8 * 8), sz = sy * (ny + 4);
  AlignedVector u(sz * (nz + 4) + 64, 0.0), ux(u.size()), uy(u.size()), uz(u.size());
  VelocityOut v3, vsplit;
  for (int c = 0; c < 3; ++c) v3.u[c] = u.data() + 2 * sy + 2 * sz + c;
  // the same positions through three arrays: the generic (component by component) stores
  vsplit.u[0] = ux.data() + 2 * sy + 2 * sz;
  vsplit.u[1] = uy.data() + 2 * sy + 2 * sz + 1;
  vsplit.u[2] = uz.data() + 2 * sy + 2 * sz + 2;
  v3.sx = vsplit.sx = 3;
  v3.sy = vsplit.sy = sy;
  v3.sz = vsplit.sz = sz;
  // N trilinear stencils at random points, a force each
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  struct P {
    int i, j, k;
    double w[3], f[3];
  };
  std::vector<P> pts(np);
  for (auto &p : pts) {
    const double s[3] = {U(gen) * (nx - 1), U(gen) * (ny - 1), U(gen) * (nz - 1)};
    p.i = (int) s[0];
    p.j = (int) s[1];
    p.k = (int) s[2];
    p.w[0] = s[0] - p.i;
    p.w[1] = s[1] - p.j;
    p.w[2] = s[2] - p.k;
    for (double &f : p.f) f = 1e-6 * (U(gen) - 0.5);
  }
  // in lattice order, as LAMMPS's spatial sort of the atoms (bench/run_np.py) leaves them
  std::sort(pts.begin(), pts.end(), [](const P &a, const P &b) {
    return a.k != b.k ? a.k < b.k : a.j != b.j ? a.j < b.j : a.i < b.i;
  });
  std::vector<double> dense[3];
  for (auto &d : dense) d.assign(L.nodes_with_halo(), 0.0);
  for (const auto &p : pts)
    for (int c = 0; c < 8; ++c) {
      const int a = c & 1, b = (c >> 1) & 1, e = c >> 2;
      const double w = (a ? p.w[0] : 1 - p.w[0]) * (b ? p.w[1] : 1 - p.w[1]) * (e ? p.w[2] : 1 - p.w[2]);
      for (int d = 0; d < 3; ++d) dense[d][L.idx(p.i + a, p.j + b, p.k + e)] += w * p.f[d];
    }
  ChunkedForce chunks;
  chunks.reset(nx, ny, nz);
  // what a step of two-way coupling does besides the sweep: spread each particle's force into
  // the coupled field (a node's three components together, rows padded as the halo field's),
  // then fix bloodlb/fluid's build of the chunks from the stencils' rows (ChunkedForce::build,
  // which zeroes what it reads)
  AlignedVector spread_field(u.size(), 0.0);
  double *origin = spread_field.data() + 2 * sy + 2 * sz;
  std::vector<int> runs;
  for (const auto &p : pts)
    for (int c = 0; c < 4; ++c) runs.insert(runs.end(), {p.i, p.i + 2, p.j + (c & 1), p.k + (c >> 1)});
  auto build = [&]() {
    for (const auto &p : pts) {
      coupling::AxisStencil st;
      st.n = 2;
      st.lo[0] = p.i;
      st.lo[1] = p.j;
      st.lo[2] = p.k;
      for (int d = 0; d < 3; ++d) {
        st.w[d][1] = p.w[d];
        st.w[d][0] = 1.0 - p.w[d];
      }
      coupling::spread(st, origin, (std::ptrdiff_t) (sy / 3), (std::ptrdiff_t) (sz / 3), p.f);
    }
    chunks.build(origin, (std::ptrdiff_t) (sy / 3), (std::ptrdiff_t) (sz / 3), runs, 0, 1.0);
  };
  Forcing fc;
  fc.omega = 1.0 / 0.8;
  Forcing fdense = fc;
  for (int d = 0; d < 3; ++d) fdense.field[d] = dense[d].data();
  const char *name[] = {"fluid", "vout_split", "vout_vector", "twoway_dense", "twoway_chunks", "chunk_build",
                        "vout_sparse", "twoway_sparse"};
  constexpr int NV = 8;
  double best[NV];
  std::fill(best, best + NV, 1e300);
  for (int r = 0; r < rounds; ++r)
    for (int v = 0; v < NV; ++v) {
      L.stream_collide(fc);
      const double t0 = cpu_seconds();
      for (int s = 0; s < steps; ++s) {
        if (v != 5) {
          L.periodic_self(1);
          L.periodic_self(2);
        }
        if (v == 0) L.stream_collide(fc);
        if (v == 1) L.stream_collide(fc, &vsplit);
        if (v == 2) L.stream_collide(fc, &v3);
        if (v == 3) L.stream_collide(fdense, &vsplit);
        if (v == 5) build();
        if (v == 4 || v == 7) {
          build();
          Forcing fch = fc;
          fch.chunks = chunks.view();
          L.stream_collide(fch, v == 4 ? &v3 : nullptr);
          if (v == 7) coupling::velocity_at_runs(L, fch, runs.data(), runs.size() / 4, 0, 1.0, v3.u[0], sy / 3, sz / 3);
        }
        if (v == 6) {
          L.stream_collide(fc);
          coupling::velocity_at_runs(L, fc, runs.data(), runs.size() / 4, 0, 1.0, v3.u[0], sy / 3, sz / 3);
        }
      }
      best[v] = std::min(best[v], (cpu_seconds() - t0) / steps);
    }
  std::printf("coupling %dx%dx%d N=%d (%zu chunks of %d):", nx, ny, nz, np, chunks.chunks(), Lattice::chunk_width());
  for (int v = 0; v < NV; ++v) std::printf(" %s_ms=%.3f", name[v], 1e3 * best[v]);
  std::printf("\ncoupling shares of the fluid sweep: vout_split=%.3f vout_vector=%.3f twoway_dense=%.3f "
              "twoway_chunks=%.3f (of which spreading and the chunks' build %.3f) vout_sparse=%.3f twoway_sparse=%.3f\n",
              best[1] / best[0] - 1, best[2] / best[0] - 1, best[3] / best[0] - 1, best[4] / best[0] - 1,
              best[5] / best[0], best[6] / best[0] - 1, best[7] / best[0] - 1);
  return 0;
}
