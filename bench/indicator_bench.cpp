// Cost of the inside/outside indicator (core/indicator.h), for doc/viscosity_contrast.rst:
//  1. one 613-vertex cell at an effective radius of 8.7 lattice spacings, updated in a new
//     random pose every step (clear its previous runs, cast, write), per update and per vertex;
//  2. the paper's phi = 0.4 box: 208 such cells in 128 x 128 x 80 nodes, one whole update, on
//     one block and per block of 2-block splits along x and along y (what each of 2 ranks pays).
// Both are set against the fluid step of the same box timed in the same run (core Lattice:
// periodic Lees-Edwards halo fill + fused stream-collide, one thread), so that a loaded machine
// shifts both alike; the 12.5 ns per node quoted for a quiet machine is printed beside.
// Not a test: it prints numbers. Run: build/indicator_bench
#include "indicator.h"
#include "lattice.h"
#include "lees_edwards.h"
#include "rbc_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <time.h>
#include <vector>

using namespace bloodlb;

namespace {

void random_rotation(std::mt19937_64 &rng, double R[9])
{
  std::normal_distribution<double> N(0, 1);
  double q[4], n = 0;
  for (double &v : q) {
    v = N(rng);
    n += v * v;
  }
  n = std::sqrt(n);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                       2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                       2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)};
  std::copy(r, r + 9, R);
}

void place(const mesh::TriMesh &m, const double R[9], const double at[3], double *out)
{
  for (int v = 0; v < m.nv(); ++v) {
    const double *p = m.pos(v);
    for (int i = 0; i < 3; ++i) out[3 * v + i] = at[i] + R[3 * i] * p[0] + R[3 * i + 1] * p[1] + R[3 * i + 2] * p[2];
  }
}

struct Scene {
  std::vector<double> x;
  std::vector<int> tri, id;
  CellMeshes view() const
  {
    CellMeshes c;
    c.x = x.data();
    c.nv = (int) x.size() / 3;
    c.tri = tri.data();
    c.tri_cell = id.data();
    c.nt = (int) tri.size() / 3;
    return c;
  }
};

// CPU time of this thread: the machine is shared, and wall time would count the other jobs
double seconds()
{
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// the least of many short trials: on a shared machine the others' load only ever adds
double least(const std::vector<double> &v) { return *std::min_element(v.begin(), v.end()); }

}    // namespace

// CPU ns per node and step of the fluid on the paper's box
double fluid_ns_per_node()
{
  Lattice L(128, 128, 80);
  Forcing fc;
  fc.omega = 1.0 / 0.8;
  std::vector<double> scratch;
  std::vector<double> t;
  for (int trial = 0; trial < 9; ++trial) {
    const double t0 = seconds();
    exchange_periodic_le(L, 3.7, 0.01, scratch);
    L.stream_collide(fc);
    t.push_back((seconds() - t0) * 1e9 / (128.0 * 128 * 80));
  }
  return least(t);
}

int main()
{
  const double fluid_ns = fluid_ns_per_node();
  std::printf("fluid (core Lattice, 128 x 128 x 80, 1 thread): %.2f ns per node and step (12.5 on a quiet machine)\n",
              fluid_ns);
  const mesh::TriMesh cell = mesh::spread_biconcave(613, mesh::EvansFung());
  const double V = mesh::mesh_stats(cell).volume;
  const double reff = std::cbrt(3 * V / (4 * M_PI));
  const double dx = reff / 8.7;    // effective radius 8.7 lattice spacings
  const int nv = cell.nv(), nt = cell.nt();
  std::printf("cell: %d vertices, %d triangles, volume %.2f um^3, effective radius %.3f um = 8.7 dx, dx = %.4f um\n",
              nv, nt, V, reff, dx);

  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(0, 1);

  // 1. one cell, a new random pose per update
  {
    IndicatorGrid g;
    for (int d = 0; d < 3; ++d) g.global[d] = g.n[d] = 48;
    g.dx = dx;
    g.origin[0] = g.origin[1] = g.origin[2] = dx / 2;
    const int NP = 64;
    std::vector<Scene> poses(NP);
    for (Scene &s : poses) {
      double R[9];
      random_rotation(rng, R);
      const double at[3] = {dx * (24 + U(rng)), dx * (24 + U(rng)), dx * (24 + U(rng))};
      s.x.resize(3 * nv);
      place(cell, R, at, s.x.data());
      s.tri = cell.tri;
      s.id.assign(nt, 0);
    }
    Indicator ind(g);
    long nodes = 0;
    for (const Scene &s : poses) {
      ind.update(s.view());
      nodes += ind.count(0);
    }
    std::vector<double> t;
    const int reps = 200;
    for (int trial = 0; trial < 41; ++trial) {
      const double t0 = seconds();
      for (int r = 0; r < reps; ++r) ind.update(poses[r % NP].view());
      t.push_back((seconds() - t0) / reps * 1e9);
    }
    const double ns = least(t);
    std::printf("bench indicator-cell: ns_per_cell_update=%.0f ns_per_vertex=%.1f fluid_node_equivalents=%.0f "
                "per_vertex=%.2f inside_nodes=%.0f\n",
                ns, ns / nv, ns / fluid_ns, ns / fluid_ns / nv, (double) nodes / NP);
  }

  // 2. the paper's box at phi = 0.4: 208 cells, random orientations at 208 of 5 x 5 x 10 slots
  // (neighbours may touch or overlap; the cost per cell does not depend on it)
  {
    const int N[3] = {128, 128, 80};
    Scene s;
    std::vector<int> slots(250);
    for (int i = 0; i < 250; ++i) slots[i] = i;
    std::shuffle(slots.begin(), slots.end(), rng);
    for (int c = 0; c < 208; ++c) {
      const int q = slots[c];
      double R[9];
      random_rotation(rng, R);
      const double at[3] = {dx * N[0] * (q % 5 + 0.5) / 5, dx * N[1] * ((q / 5) % 5 + 0.5) / 5,
                            dx * N[2] * (q / 25 + 0.5) / 10};
      const int off = (int) s.x.size() / 3;
      s.x.resize(s.x.size() + 3 * nv);
      place(cell, R, at, s.x.data() + 3 * off);
      for (int v : cell.tri) s.tri.push_back(v + off);
      s.id.insert(s.id.end(), nt, c);
    }
    // a small random motion per step, so that every update moves every cell
    Scene moved = s;
    for (double &v : moved.x) v += 0.05 * dx * (U(rng) - 0.5);
    const double fluid_step = fluid_ns * N[0] * N[1] * N[2];
    struct Split {
      const char *name;
      int dim, parts;
    } splits[] = {{"1 block", 0, 1}, {"2 blocks along x", 0, 2}, {"2 blocks along y", 1, 2}};
    for (const Split &sp : splits) {
      std::vector<double> per_block;
      long flagged = 0;
      for (int b = 0; b < sp.parts; ++b) {
        IndicatorGrid g;
        for (int d = 0; d < 3; ++d) {
          g.global[d] = g.n[d] = N[d];
          g.origin[d] = dx / 2;
        }
        g.n[sp.dim] = N[sp.dim] / sp.parts;
        g.lo[sp.dim] = b * g.n[sp.dim];
        g.dx = dx;
        g.le_offset = 0.37 * N[0] * dx;
        Indicator ind(g);
        ind.compute(s.view());
        for (int c = 0; c < 208; ++c) flagged += ind.count(c);
        std::vector<double> t;
        for (int trial = 0; trial < 21; ++trial) {
          const double t0 = seconds();
          ind.update((trial % 2 ? s : moved).view());
          t.push_back((seconds() - t0) * 1e9);
        }
        per_block.push_back(least(t));
      }
      const double worst = *std::max_element(per_block.begin(), per_block.end());
      std::printf("bench indicator-box (%s): ms_per_update=%.3f (slowest block) ns_per_cell=%.0f "
                  "fraction_of_fluid_step=%.4f flagged_fraction=%.3f\n",
                  sp.name, worst * 1e-6, worst / 208, worst / (fluid_step / sp.parts),
                  (double) flagged / ((double) N[0] * N[1] * N[2]));
    }
    std::printf("fluid step of the box at %.2f ns per node: %.2f ms on one block\n", fluid_ns, fluid_step * 1e-6);

    // 3. the contrast path (fix bloodlb/contrast): the same fluid step with these cells' phase
    // bytes against the one-rate step, trials interleaved; and the pass that turns the
    // indicator's cell IDs into phase bytes
    Lattice L(N[0], N[1], N[2]);
    IndicatorGrid g;
    for (int d = 0; d < 3; ++d) {
      g.global[d] = g.n[d] = N[d];
      g.origin[d] = dx / 2;
    }
    g.dx = dx;
    g.le_offset = 0.37 * N[0] * dx;
    g.base = L.idx(0, 0, 0);
    g.sy = L.idx(0, 1, 0) - g.base;
    g.sz = L.idx(0, 0, 1) - g.base;
    g.size = L.nodes_with_halo();
    Indicator ind(g);
    ind.compute(s.view());
    std::vector<unsigned char> ph(g.size);
    std::vector<double> tp, tplain, tcontrast;
    for (int trial = 0; trial < 9; ++trial) {
      const double t0 = seconds();
      const int *cell = ind.cell();
      for (std::size_t i = 0; i < ph.size(); ++i) ph[i] = cell[i] >= 0;
      tp.push_back(seconds() - t0);
    }
    long inside = 0;
    for (unsigned char p : ph) inside += p;
    Forcing fc;
    fc.omega = 1.0 / 0.8;
    fc.omega_in = 1.0 / (0.5 + 5.0 * (0.8 - 0.5));
    std::vector<double> scratch;
    const double nodes = (double) N[0] * N[1] * N[2];
    for (int trial = 0; trial < 18; ++trial) {
      fc.phase = trial % 2 ? ph.data() : nullptr;
      const double t0 = seconds();
      exchange_periodic_le(L, 3.7, 0.01, scratch);
      L.stream_collide(fc);
      (trial % 2 ? tcontrast : tplain).push_back((seconds() - t0) * 1e9 / nodes);
    }
    const double plain = least(tplain), contrast = least(tcontrast), pass = least(tp) * 1e9 / nodes;
    std::printf("bench contrast-sweep: plain_ns_per_node=%.2f contrast_ns_per_node=%.2f ratio=%.3f "
                "phase_pass_ns_per_node=%.2f (%.3f of the plain step) inside_fraction=%.3f\n",
                plain, contrast, contrast / plain, pass, pass / plain, inside / nodes);
  }
  return 0;
}
