// Sparse per-node force (ForceChunks, ChunkedForce): the sweep with the force held in chunks
// gives bitwise the populations and velocity output of the sweep with the same force as a dense
// per-node field, in every variant (storage precision, streaming stores, uniform force, the
// contrast's per-node rate, a row tail, more than 64 chunks per row), and the builder keeps,
// clears and reports what it was given; and the velocity output in the halo field's layout.
#include "force_chunks.h"
#include "coupling.h"
#include "lattice.h"
#include "lattice_totals.h"
#include "lees_edwards.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

using namespace bloodlb;

namespace {
struct Point {
  int i, j, k;
  double f[3];
};

// a few point forces (some at x = 0 and nx-1, some in one chunk, one exactly zero), as spread
// by particles
std::vector<Point> points(int nx, int ny, int nz, unsigned seed)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1e-3, 1e-3);
  std::vector<Point> p;
  for (int n = 0; n < 12; ++n)
    p.push_back({(int) (gen() % nx), (int) (gen() % ny), (int) (gen() % nz), {U(gen), U(gen), U(gen)}});
  p.push_back({0, 0, 0, {U(gen), U(gen), U(gen)}});
  p.push_back({nx - 1, ny - 1, nz - 1, {U(gen), U(gen), U(gen)}});
  p.push_back({nx - 2, ny - 1, nz - 1, {U(gen), U(gen), U(gen)}});
  p.push_back({1, 1, 1, {0.0, 0.0, 0.0}});
  return p;
}
}    // namespace

TEST(ForceChunks, SweepEqualsDenseFieldBitwise)
{
  // nx 13: vector body and a tail; 16: whole chunks; 600: more than 64 chunks of 8 in a row.
  // FP32X's vectors hold two chunks each (either, both or neither flagged) and its tail whole
  // chunks too.
  for (int nx : {13, 16, 600})
    for (Precision prec : {Precision::FP64, Precision::FP32, Precision::FP32X, Precision::FP16})
      for (int variant = 0; variant < 4; ++variant) {
        const bool uniform = variant & 1, phase = variant & 2;
        const int ny = nx == 600 ? 3 : 5, nz = 4;
        Lattice A(nx, ny, nz, prec), B(nx, ny, nz, prec);
        A.set_streaming_stores(variant == 1);
        B.set_streaming_stores(variant == 1);
        randomise_nonequilibrium(A, 7 + nx);
        randomise_nonequilibrium(B, 7 + nx);
        Forcing fa, fb;
        fa.omega = fb.omega = 1.0 / 0.83;
        fa.omega_in = fb.omega_in = 1.0 / 2.3;
        if (uniform) {
          fa.g[0] = fb.g[0] = 3e-5;
          fa.g[2] = fb.g[2] = -1e-5;
        }
        std::vector<unsigned char> ph(A.nodes_with_halo(), 0);
        if (phase) {
          for (std::size_t n = 0; n < ph.size(); n += 3) ph[n] = 1;
          fa.phase = fb.phase = ph.data();
        }
        std::vector<double> dense[3];
        for (auto &v : dense) v.assign(A.nodes_with_halo(), 0.0);
        ChunkedForce cf;
        cf.reset(nx, ny, nz);
        const auto pts = points(nx, ny, nz, 3 + variant);
        for (const auto &p : pts) cf.mark(p.i, p.i + 1, p.j, p.k);
        cf.mark(nx - 3, nx + 5, 0, 0);    // a run past the row's end is clipped
        cf.commit();
        for (const auto &p : pts) {
          cf.set(p.i, p.j, p.k, p.f);
          for (int d = 0; d < 3; ++d) dense[d][A.idx(p.i, p.j, p.k)] = p.f[d];
        }
        for (int d = 0; d < 3; ++d) fa.field[d] = dense[d].data();
        fb.chunks = cf.view();
        ASSERT_NE(fb.chunks.mask, nullptr);
        for (const auto &p : pts)
          for (int d = 0; d < 3; ++d) {
            ASSERT_EQ(node_force(fb, B, d, p.i, p.j, p.k), node_force(fa, A, d, p.i, p.j, p.k));
            ASSERT_EQ(cf.get(d, p.i, p.j, p.k), dense[d][A.idx(p.i, p.j, p.k)]);
          }
        ASSERT_EQ(node_force(fb, B, 0, 2, 2, 2), fb.g[0]);
        // velocity output into the halo field's layout (components of a node together)
        const std::size_t sy = 3 * (nx + 4), sz = sy * (ny + 2), nu = sz * (nz + 2);
        std::vector<double> ua(nu, std::nan("")), ub(nu, std::nan(""));
        VelocityOut va, vb;
        for (int c = 0; c < 3; ++c) {
          va.u[c] = ua.data() + 3 + c;
          vb.u[c] = ub.data() + 3 + c;
        }
        va.sx = vb.sx = 3;
        va.sy = vb.sy = sy;
        va.sz = vb.sz = sz;
        std::vector<double> s1, s2;
        for (int step = 0; step < 2; ++step) {    // the second step streams the forced nodes' effect
          // sheared images: the Lees-Edwards boost reads the last sweep's per-node force too
          exchange_periodic_le(A, 2.3, 0.01, s1, &fa);
          exchange_periodic_le(B, 2.3, 0.01, s2, &fb);
          A.stream_collide(fa, &va);
          B.stream_collide(fb, &vb);
        }
        for (int k = 0; k < nz; ++k)
          for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
              for (int q = 0; q < Lattice::Q; ++q)
                ASSERT_EQ(A.stored(q, A.idx(i, j, k)), B.stored(q, B.idx(i, j, k)))
                    << "nx=" << nx << " prec=" << (int) prec << " variant=" << variant << " node " << i << "," << j
                    << "," << k << " q=" << q;
        for (std::size_t n = 0; n < nu; ++n)
          ASSERT_TRUE(ua[n] == ub[n] || (std::isnan(ua[n]) && std::isnan(ub[n]))) << "velocity entry " << n;
        // and the force acted: without it the state differs
        Lattice C(nx, ny, nz, prec);
        randomise_nonequilibrium(C, 7 + nx);
        Forcing fc = fb;
        fc.chunks = ForceChunks();
        std::vector<double> s3;
        for (int step = 0; step < 2; ++step) {
          exchange_periodic_le(C, 0.0, 0.0, s3);
          C.stream_collide(fc);
        }
        const auto &p = pts[0];
        EXPECT_NE(C.stored(1, C.idx(p.i, p.j, p.k)), B.stored(1, B.idx(p.i, p.j, p.k)));
      }
}

TEST(ForceChunks, BuilderKeepsClearsAndRejects)
{
  const int W = Lattice::chunk_width();
  ChunkedForce cf;
  cf.reset(37, 4, 3);
  EXPECT_TRUE(cf.empty());
  cf.commit();
  EXPECT_EQ(cf.view().mask, nullptr);    // nothing marked: no per-node force at all
  cf.clear();
  cf.mark(2, 4, 1, 2);     // one or two chunks, depending on W
  cf.mark(3, 4, 1, 2);     // overlap
  cf.mark(36, 37, 3, 2);   // the row's last node, another row
  cf.mark(0, 1, 4, 0);     // j out of range: ignored
  cf.commit();
  const std::size_t expect = (std::size_t) ((3 / W) - (2 / W) + 1) + 1;
  EXPECT_EQ(cf.chunks(), expect);
  const double f[3] = {1.0, 2.0, 3.0};
  cf.set(3, 1, 2, f);
  EXPECT_EQ(cf.get(1, 3, 1, 2), 2.0);
  EXPECT_EQ(cf.get(1, 2, 1, 2), 0.0);    // in a marked run, not set
  EXPECT_THROW(cf.set(20, 0, 0, f), std::logic_error);    // not marked
  EXPECT_THROW(cf.mark(0, 1, 0, 0), std::logic_error);    // after commit
  cf.clear();
  EXPECT_TRUE(cf.empty());
  cf.commit();
  EXPECT_EQ(cf.view().mask, nullptr);
  EXPECT_EQ(cf.get(1, 3, 1, 2), 0.0);
  // a second build after the clear holds only its own chunks
  cf.clear();
  cf.mark(30, 31, 0, 0);
  cf.commit();
  EXPECT_EQ(cf.chunks(), 1u);
  EXPECT_EQ(cf.get(1, 3, 1, 2), 0.0);
}

TEST(ForceChunks, BuildFromFieldEqualsMarkAndSet)
{
  // build() from a spread field (three components per node, rows padded, x offset as a halo
  // field's owned block) must give the chunks and values that marking and setting each node
  // with a non-zero force gives: the same mask, row starts and values, bit for bit; it zeroes
  // the runs' nodes and nothing else.
  for (int nx : {13, 16, 600}) {
    const int ny = 5, nz = 4, xshift = 37, pad = 6;
    const std::ptrdiff_t sy = nx + 2 * pad, sz = sy * (ny + 2);
    std::vector<double> field(3 * (std::size_t) sz * (nz + 2), 0.0);
    double *origin = field.data() + 3 * (pad + sy + sz);    // node (0,0,0); halo rows around
    auto at = [&](int i, int j, int k) { return origin + 3 * (i + j * sy + k * sz); };
    std::mt19937 gen(11 + nx);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    std::vector<int> runs;
    for (int n = 0; n < 40; ++n) {
      const int i = (int) (gen() % nx), j = (int) (gen() % ny), k = (int) (gen() % nz), len = 1 + (int) (gen() % 5);
      runs.insert(runs.end(), {i + xshift, i + len + xshift, j, k});    // may run past the row's end
      for (int a = i; a < std::min(i + len, nx); ++a)
        if (gen() % 3)    // some nodes of a run stay zero
          for (int c = 0; c < 3; ++c) at(a, j, k)[c] = gen() % 4 ? U(gen) : 0.0;
    }
    runs.insert(runs.end(), {runs[0], runs[1], runs[2], runs[3]});    // an overlap
    at(runs[4] - xshift, runs[6], runs[7])[1] = -0.0;                 // a zero of either sign
    at(0, ny - 1, nz - 1)[2] = 5.0;    // outside every run: not read, not zeroed
    const std::vector<double> before = field;
    const double scale = 0.37;
    ChunkedForce ref, got;
    ref.reset(nx, ny, nz);
    got.reset(nx, ny, nz);
    got.mark(0, 1, 0, 0);    // a previous step's chunks are dropped
    got.commit();
    auto nonzero = [&](const double *v) { return v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0; };
    for (std::size_t r = 0; r < runs.size(); r += 4)
      for (int i = runs[r] - xshift; i < std::min(runs[r + 1] - xshift, nx); ++i)
        if (nonzero(at(i, runs[r + 2], runs[r + 3]))) ref.mark(i, i + 1, runs[r + 2], runs[r + 3]);
    ref.commit();
    for (std::size_t r = 0; r < runs.size(); r += 4)
      for (int i = runs[r] - xshift; i < std::min(runs[r + 1] - xshift, nx); ++i) {
        const double *v = at(i, runs[r + 2], runs[r + 3]);
        const double f[3] = {v[0] * scale, v[1] * scale, v[2] * scale};
        if (nonzero(v)) ref.set(i, runs[r + 2], runs[r + 3], f);
      }
    got.build(origin, sy, sz, runs, xshift, scale);
    ASSERT_EQ(got.chunks(), ref.chunks()) << "nx=" << nx;
    ASSERT_GT(got.chunks(), 0u);
    const ForceChunks a = got.view(), b = ref.view();
    ASSERT_EQ(a.words, b.words);
    for (std::size_t w = 0; w < (std::size_t) ny * nz * a.words; ++w) ASSERT_EQ(a.mask[w], b.mask[w]) << "word " << w;
    for (std::size_t r = 0; r <= (std::size_t) ny * nz; ++r) ASSERT_EQ(a.start[r], b.start[r]) << "row " << r;
    const std::size_t nv = 3 * (std::size_t) Lattice::chunk_width() * got.chunks();
    for (std::size_t v = 0; v < nv; ++v)
      ASSERT_EQ(std::memcmp(&a.value[v], &b.value[v], sizeof(double)), 0) << "value " << v;
    for (std::size_t n = 0; n < field.size(); ++n) {
      const std::ptrdiff_t node = (std::ptrdiff_t) n / 3 - (origin - field.data()) / 3;
      const int k = (int) std::floor((double) node / sz), j = (int) std::floor((double) (node - k * sz) / sy),
                i = (int) (node - k * sz - j * sy);
      bool in_run = false;
      for (std::size_t r = 0; r < runs.size(); r += 4)
        in_run = in_run || (runs[r + 2] == j && runs[r + 3] == k && i >= runs[r] - xshift &&
                            i < std::min(runs[r + 1] - xshift, nx) && i >= 0);
      if (in_run)
        ASSERT_EQ(field[n], 0.0) << "node " << i << "," << j << "," << k << " of a run not zeroed";
      else
        ASSERT_EQ(std::memcmp(&field[n], &before[n], sizeof(double)), 0) << "entry " << n << " outside the runs changed";
    }
  }
}

TEST(ForceChunks, InterleavedVelocityOutputEqualsScalarStores)
{
  // The halo field's layout (a node's three components together) is written as whole vectors,
  // streamed when its rows are on 64-byte lines; the values must be those of per-component
  // scalar stores into the same positions (three arrays with stride 3, the generic path).
  for (int nx : {13, 16, 40})
    for (Precision prec : {Precision::FP64, Precision::FP32, Precision::FP32X, Precision::FP16})
    for (int nt = 0; nt < 2; ++nt) {
      const int ny = 4, nz = 3;
      Lattice A(nx, ny, nz, prec), B(nx, ny, nz, prec);
      A.set_streaming_stores(nt);
      B.set_streaming_stores(nt);
      randomise_nonequilibrium(A, 5);
      randomise_nonequilibrium(B, 5);
      Forcing fc;
      fc.omega = 1.0 / 0.7;
      fc.g[1] = 2e-5;
      const std::size_t sy = 3 * ((nx + 7) / 8 * 8 + 8), sz = sy * (ny + 1), nu = sz * (nz + 1);
      AlignedVector ua(nu, std::nan("")), x(nu, std::nan("")), y(nu, std::nan("")), z(nu, std::nan(""));
      VelocityOut va, vb;
      for (int c = 0; c < 3; ++c) va.u[c] = ua.data() + 24 + c;    // rows on 64-byte lines
      vb.u[0] = x.data() + 24;
      vb.u[1] = y.data() + 25;
      vb.u[2] = z.data() + 26;
      va.sx = vb.sx = 3;
      va.sy = vb.sy = sy;
      va.sz = vb.sz = sz;
      va.scale = vb.scale = 0.9;
      std::vector<double> s1, s2;
      exchange_periodic_le(A, 0.0, 0.0, s1);
      exchange_periodic_le(B, 0.0, 0.0, s2);
      A.stream_collide(fc, &va);
      B.stream_collide(fc, &vb);
      std::size_t written = 0;
      for (std::size_t n = 0; n < nu; ++n) {
        const double ref = n % 3 == 0 ? x[n] : n % 3 == 1 ? y[n] : z[n];
        ASSERT_TRUE(ua[n] == ref || (std::isnan(ua[n]) && std::isnan(ref))) << "nx=" << nx << " prec=" << (int) prec << " nt=" << nt << " entry " << n;
        written += !std::isnan(ua[n]);
      }
      EXPECT_EQ(written, (std::size_t) 3 * nx * ny * nz);
    }
}

TEST(ForceChunks, VelocityAtRunsEqualsSweepOutput)
{
  // The sweep may write no velocity, and the nodes points need are then made afterwards from
  // the stored populations and the chunked force (coupling::velocity_at_runs): the same bits as
  // the sweep's output, in every precision, at forced and force-free nodes, in the row's tail,
  // for runs that overlap or reach past the row, and nothing outside the runs.
  for (int nx : {13, 16, 600})
    for (Precision prec : {Precision::FP64, Precision::FP32, Precision::FP32X})
      for (int phase = 0; phase < 2; ++phase) {
        const int ny = nx == 600 ? 3 : 5, nz = 4, xshift = 7;    // runs in a global x, as a rank's
        Lattice A(nx, ny, nz, prec), B(nx, ny, nz, prec);
        randomise_nonequilibrium(A, 11 + nx);
        randomise_nonequilibrium(B, 11 + nx);
        Forcing fc;
        fc.omega = 1.0 / 0.83;
        fc.omega_in = 1.0 / 2.3;
        fc.g[0] = 3e-5;
        fc.g[2] = -1e-5;
        std::vector<unsigned char> ph(A.nodes_with_halo(), 0);
        if (phase) {
          for (std::size_t n = 0; n < ph.size(); n += 3) ph[n] = 1;
          fc.phase = ph.data();
        }
        ChunkedForce cf;
        cf.reset(nx, ny, nz);
        const auto pts = points(nx, ny, nz, 9);
        for (const auto &p : pts) cf.mark(p.i, p.i + 1, p.j, p.k);
        cf.commit();
        for (const auto &p : pts) cf.set(p.i, p.j, p.k, p.f);
        fc.chunks = cf.view();
        const std::size_t sy = 3 * (nx + xshift + 4), sz = sy * (ny + 2), nu = sz * (nz + 2);
        std::vector<double> ua(nu, std::nan("")), ub(nu, std::nan(""));
        // global x i of both at data() + 3 + 3 i: the sweep's output starts at xshift
        double *origin = ub.data() + 3;
        VelocityOut va;
        for (int c = 0; c < 3; ++c) va.u[c] = ua.data() + 3 + 3 * xshift + c;
        va.sx = 3;
        va.sy = sy;
        va.sz = sz;
        va.scale = 0.7;
        std::vector<double> s1, s2;
        exchange_periodic_le(A, 1.3, 0.01, s1, &fc);
        exchange_periodic_le(B, 1.3, 0.01, s2, &fc);
        A.stream_collide(fc, &va);
        B.stream_collide(fc);
        // the stencil rows of the points (two nodes each, one past the row's end), a whole row,
        // one overlapping it, and a row with no force
        std::vector<int> runs;
        for (const auto &p : pts) runs.insert(runs.end(), {p.i + xshift, p.i + xshift + 2, p.j, p.k});
        runs.insert(runs.end(), {xshift, xshift + nx, 1, 2, xshift + 3, xshift + 9, 1, 2, xshift + 2, xshift + 4, ny - 1, 0});
        coupling::velocity_at_runs(B, fc, runs.data(), runs.size() / 4, xshift, 0.7, origin, sy / 3, sz / 3);
        std::size_t forced = 0, made = 0;
        std::vector<char> in_run(nu, 0);
        for (std::size_t r = 0; r < runs.size(); r += 4)
          for (int i = runs[r]; i < std::min(runs[r + 1], xshift + nx); ++i)
            for (int c = 0; c < 3; ++c) in_run[3 + 3 * (i + runs[r + 2] * sy / 3 + runs[r + 3] * sz / 3) + c] = 1;
        for (std::size_t n = 0; n < nu; ++n) {
          if (!in_run[n]) {
            ASSERT_TRUE(std::isnan(ub[n])) << "entry " << n << " outside the runs was written";
            continue;
          }
          ++made;
          ASSERT_EQ(ub[n], ua[n]) << "nx=" << nx << " prec=" << (int) prec << " phase=" << phase << " entry " << n;
        }
        for (const auto &p : pts) forced += cf.get(0, p.i, p.j, p.k) != 0.0;
        EXPECT_GT(made, (std::size_t) 3 * nx);
        EXPECT_GT(forced, (std::size_t) 10);
      }
}
