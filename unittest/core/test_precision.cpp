// Reduced-precision population storage: the conversion f <-> stored value, and one FP32, FP32X
// and FP16 step against FP64 from the same state.
#include "lattice.h"
#include "lees_edwards.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace bloodlb;
using namespace bloodlb::d3q19;

namespace {
// a state near rest with a non-equilibrium part, as a sheared, forced flow has
void randomise(Lattice &L, unsigned seed)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < L.nz(); ++k)
    for (int j = 0; j < L.ny(); ++j)
      for (int i = 0; i < L.nx(); ++i) {
        const double u[3] = {0.05 * U(gen), 0.05 * U(gen), 0.05 * U(gen)};
        L.set_equilibrium(i, j, k, 1.0 + 0.02 * U(gen), u);
        const std::size_t id = L.idx(i, j, k);
        const double e = 1e-3 * U(gen);
        for (int q : {7, 8}) L.set_population(q, id, L.population(q, id) + e);
        for (int q : {9, 10}) L.set_population(q, id, L.population(q, id) - e);
      }
}

void fill_periodic(Lattice &L)
{
  for (int d : {1, 0, 2}) L.periodic_self(d);
}

// Through a lattice: stored values are exact both ways (restart files, halo messages), and a
// stored value is the deviation f - w times the storage's scale.
void stored_round_trip(Precision p, unsigned seed, double scale)
{
  Lattice L(5, 4, 3, p), M(5, 4, 3, p);
  randomise(L, seed);
  for (int q = 0; q < Q; ++q)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 5; ++i) M.set_stored(q, M.idx(i, j, k), L.stored(q, L.idx(i, j, k)));
  for (int q = 0; q < Q; ++q)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 5; ++i) {
          const std::size_t id = L.idx(i, j, k);
          EXPECT_EQ(M.stored(q, id), L.stored(q, id));
          EXPECT_EQ(M.population(q, id), L.population(q, id));
          EXPECT_EQ(L.population(q, id), w[q] + L.stored(q, id) / scale);
        }
}
}    // namespace

TEST(Precision, BytesPerUpdate)
{
  EXPECT_EQ(Lattice(4, 4, 4).bytes_per_update(), 304u);
  EXPECT_EQ(Lattice(4, 4, 4, Precision::FP32).bytes_per_update(), 152u);
  EXPECT_THROW(Lattice(4, 4, 4, Precision::FP32).f(0), std::logic_error);
  EXPECT_EQ(Lattice(4, 4, 4, Precision::FP16).bytes_per_update(), 76u);
  EXPECT_THROW(Lattice(4, 4, 4, Precision::FP16).f(0), std::logic_error);
}

// binary16 holds 2^15 (f - w): every deviation from 2^-29 (the scaled normals' start) up to 2
// comes back within the half's and the float's relative rounding, 2^-11 + 2^-24 of itself; below
// that the half's subnormal spacing, 2^-24 scaled back, 2^-39 absolute. Without the scale every
// deviation below 6e-5 would be subnormal, rounded to 6e-8 absolute: the bound below would fail.
TEST(Precision, HalfStorageConversion)
{
  using H = Storage<_Float16>;
  const double rel = std::ldexp(1.0, -11) + std::ldexp(1.0, -24), abs_sub = std::ldexp(1.0, -40);
  std::mt19937 gen(4);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int q = 0; q < Q; ++q) {
    EXPECT_EQ((float) H::from_f(w[q], w[q]), 0.0f);
    EXPECT_EQ(H::to_f((_Float16) 0.0f, w[q]), w[q]);
    for (int n = 0; n < 2000; ++n) {
      const double dev = std::pow(10.0, -10.0 * std::fabs(U(gen))) * U(gen);    // 1e-10 .. 1
      const double f = w[q] + dev;
      const double back = H::to_f(H::from_f(f, w[q]), w[q]);
      const double bound = rel * std::fabs(f - w[q]) + abs_sub + 0.5 * DBL_EPSILON * std::fabs(f);
      ASSERT_LE(std::fabs(back - f), bound) << "q " << q << " f - w " << dev;
      // the float arithmetic's deviation comes back the same way, and from_dev is from_f's rounding
      const float a = (float) (f - w[q]);
      EXPECT_EQ((float) H::from_dev(a), (float) H::from_f(f, w[q]));
      EXPECT_EQ((double) H::dev(H::from_dev(a)) + w[q], H::to_f(H::from_dev(a), w[q]));
    }
  }
  stored_round_trip(Precision::FP16, 12, 32768.0);
}

TEST(Precision, StorageConversion)
{
  // the rest state is stored as exact zeros, and any f comes back within half a float ulp of
  // its deviation f - w: the shift keeps the digits of small deviations
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int q = 0; q < Q; ++q) {
    EXPECT_EQ(Storage<float>::from_f(w[q], w[q]), 0.0f);
    EXPECT_EQ(Storage<float>::to_f(0.0f, w[q]), w[q]);
    for (int n = 0; n < 1000; ++n) {
      const double dev = w[q] * std::pow(10.0, -8.0 * std::fabs(U(gen))) * U(gen);
      const double f = w[q] + dev;
      const double back = Storage<float>::to_f(Storage<float>::from_f(f, w[q]), w[q]);
      // rounding f - w (exact in double here: f is w + dev rounded) to float, then w + that
      // rounds once more in double
      const double bound = 0.5 * FLT_EPSILON * std::fabs(f - w[q]) + 0.5 * DBL_EPSILON * std::fabs(f);
      EXPECT_LE(std::fabs(back - f), bound) << "q " << q << " f - w " << dev;
    }
  }
  stored_round_trip(Precision::FP32, 11, 1.0);
}

namespace {
// The per-node inputs of a test step, filled by coordinates into each lattice's own layout (the
// float storages pad rows to 16 values, FP64 to 8)
struct StepInputs {
  std::vector<double> field;
  std::vector<unsigned char> phase;
  Forcing fc;
  StepInputs(const Lattice &L, int fmode)
  {
    fc.omega = 1.0 / 0.8;
    const std::size_t n = L.nodes_with_halo();
    field.assign(3 * n, 0.0);
    phase.assign(n, 0);
    if (fmode >= 1) fc.g[0] = 1e-5, fc.g[2] = -2e-5;
    std::mt19937 gen(9);
    std::uniform_real_distribution<double> U(-1e-4, 1e-4);
    for (int k = 0; k < L.nz(); ++k)
      for (int j = 0; j < L.ny(); ++j)
        for (int i = 0; i < L.nx(); ++i) {
          const std::size_t id = L.idx(i, j, k);
          for (int d = 0; d < 3; ++d) field[d * n + id] = U(gen);
          phase[id] = ((i + 7 * j + 13 * k) % 3) == 0;
        }
    if (fmode >= 2)
      for (int d = 0; d < 3; ++d) fc.field[d] = field.data() + d * n;
    if (fmode == 3) {
      fc.phase = phase.data();
      fc.omega_in = 1.0 / 2.5;
    }
  }
};

void copy_populations(const Lattice &from, Lattice &to)
{
  for (int q = 0; q < Q; ++q)
    for (int k = 0; k < from.nz(); ++k)
      for (int j = 0; j < from.ny(); ++j)
        for (int i = 0; i < from.nx(); ++i) to.set_population(q, to.idx(i, j, k), from.population(q, from.idx(i, j, k)));
}
}    // namespace

// One fused step in FP32 and in FP64 from the same populations (the FP32 lattice's values, exact
// in double) and the same force: the arithmetic is double in both, so the FP32 result is the
// FP64 result rounded once to its storage, f32 = w + float(f64 - w), bit for bit; and so within
// half a float ulp of the deviation, the bound the fluid's tests and docs build on.
TEST(Precision, StepMatchesFP64RoundedOnce)
{
  // fmode 0-2: no, uniform, per-node force; 3: per-node force and a viscosity-contrast phase
  for (int fmode = 0; fmode < 4; ++fmode) {
    const int nx = 13, ny = 6, nz = 5;    // nx not a multiple of the vector width: the tail too
    Lattice L32(nx, ny, nz, Precision::FP32), L64(nx, ny, nz);
    randomise(L32, 5 + fmode);
    copy_populations(L32, L64);
    fill_periodic(L32);
    fill_periodic(L64);
    StepInputs in32(L32, fmode), in64(L64, fmode);
    L32.stream_collide(in32.fc);
    L64.stream_collide(in64.fc);
    double worst = 0.0;
    for (int q = 0; q < Q; ++q)
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const double f64 = L64.population(q, L64.idx(i, j, k)), f32 = L32.population(q, L32.idx(i, j, k));
            ASSERT_EQ(f32, Storage<float>::to_f(Storage<float>::from_f(f64, w[q]), w[q]))
                << "fmode " << fmode << " q " << q << " node " << i << " " << j << " " << k;
            const double bound = 0.5 * FLT_EPSILON * std::fabs(f64 - w[q]) + 0.5 * DBL_EPSILON * std::fabs(f64);
            EXPECT_LE(std::fabs(f32 - f64), bound);
            worst = std::max(worst, std::fabs(f32 - f64));
          }
    EXPECT_GT(worst, 0.0) << "FP32 storage rounded nothing: the test would not see a wrong type";
  }
}

// FP32X computes the collision in float on the deviations a_q = f_q - w_q. With u = eps32/2 the
// unit roundoff and D = sum_q |a_q| + |F| of the node (l1 norms of the inputs), the worst cases of
// the operations are: the density and momentum sums, 18 u D each (a sum of 19 terms); the
// velocity (one division and the force term) and u^2, a few u |u|, with |u| <= D / rho; the
// equilibrium w_q (base + rho cu (3 + 4.5 cu)) carries the density's error times w_q <= 1/3 and
// a few u of its own; a + omega (feq - a) adds 3 u of omega |feq - a| <= 2 D (omega < 2); the
// Guo term w_q (1 - omega/2) (...) a few u |F|; the final rounding to storage u |a_out|. Summed
// with omega < 2: at most (2 * 18/3 + 2 * 18 + 3 * 2 + 8) u D = 62 u D; the test uses 64 u D.
// It also checks that the result is not FP32's (float arithmetic is really used).
TEST(Precision, FloatArithmeticWithinRoundingBound)
{
  const double u = 0.5 * FLT_EPSILON;
  for (int fmode = 0; fmode < 4; ++fmode) {
    const int nx = 37, ny = 6, nz = 5;    // two 16-lane vectors and a tail of 5 per row
    Lattice LX(nx, ny, nz, Precision::FP32X), L32(nx, ny, nz, Precision::FP32), L64(nx, ny, nz);
    randomise(LX, 31 + fmode);
    copy_populations(LX, L32);
    copy_populations(LX, L64);
    std::vector<double> D((std::size_t) nx * ny * nz, 0.0);
    StepInputs inx(LX, fmode), in32(L32, fmode), in64(L64, fmode);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          // pull stencil: the deviations the node reads come from its neighbours (periodic)
          double s = 0.0;
          for (int q = 0; q < Q; ++q) {
            const int a = (i - c[q][0] + nx) % nx, b = (j - c[q][1] + ny) % ny, e = (k - c[q][2] + nz) % nz;
            s += std::fabs(LX.population(q, LX.idx(a, b, e)) - w[q]);
          }
          for (int d = 0; d < 3; ++d)
            s += std::fabs(in64.fc.g[d] + (in64.fc.field[d] ? in64.fc.field[d][L64.idx(i, j, k)] : 0.0));
          D[((std::size_t) k * ny + j) * nx + i] = s;
        }
    fill_periodic(LX);
    fill_periodic(L32);
    fill_periodic(L64);
    LX.stream_collide(inx.fc);
    L32.stream_collide(in32.fc);
    L64.stream_collide(in64.fc);
    double worst = 0.0, differs = 0.0;
    for (int q = 0; q < Q; ++q)
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const double f64 = L64.population(q, L64.idx(i, j, k)), fx = LX.population(q, LX.idx(i, j, k));
            const double bound = 64 * u * D[((std::size_t) k * ny + j) * nx + i];
            ASSERT_LE(std::fabs(fx - f64), bound)
                << "fmode " << fmode << " q " << q << " node " << i << " " << j << " " << k;
            worst = std::max(worst, std::fabs(fx - f64) / bound);
            differs = std::max(differs, std::fabs(fx - L32.population(q, L32.idx(i, j, k))));
          }
    EXPECT_GT(differs, 0.0) << "FP32X gave FP32's bits: its arithmetic is not float";
    std::printf("[ measured ] fmode %d: worst FP32X error / bound %.3f\n", fmode, worst);
  }
}

// FP16 computes as FP32X and rounds the result once more, to binary16: from the same deviations
// (FP32X's floats set to the halves' values, exact) one step of each, on a Lees-Edwards sheared
// block with force, must give FP16 = half(2^15 FP32X) bit for bit, vectors and tail alike. Against
// FP64 from the same populations that makes the error the FP32X bound (64 u D, u = 2^-24, see
// above) plus the half's rounding of the result, 2^-11 of |f - w| (and of that bound), plus the
// subnormal spacing 2^-40.
TEST(Precision, HalfStepIsFloatStepRoundedOnce)
{
  const double u = 0.5 * FLT_EPSILON, uh = std::ldexp(1.0, -11), sub = std::ldexp(1.0, -40);
  for (int fmode = 0; fmode < 4; ++fmode) {
    const int nx = 37, ny = 6, nz = 5;    // two 16-lane vectors and a tail of 5 per row
    Lattice LH(nx, ny, nz, Precision::FP16), LX(nx, ny, nz, Precision::FP32X), L64(nx, ny, nz);
    randomise(LH, 41 + fmode);
    // sheared: the y halos are Lees-Edwards images (offset 1.3 nodes, image velocity 0.02), made
    // once in FP16 and copied with the interior, so that all three start from the same values
    std::vector<double> scratch;
    exchange_periodic_le(LH, 1.3, 0.02, scratch);
    for (int q = 0; q < Q; ++q)
      for (int k = -1; k <= nz; ++k)
        for (int j = -1; j <= ny; ++j)
          for (int i = -1; i <= nx; ++i) {
            LX.set_stored(q, LX.idx(i, j, k), LH.stored(q, LH.idx(i, j, k)) / 32768.0);
            L64.set_population(q, L64.idx(i, j, k), LH.population(q, LH.idx(i, j, k)));
          }
    StepInputs inh(LH, fmode), inx(LX, fmode), in64(L64, fmode);
    std::vector<double> D((std::size_t) nx * ny * nz, 0.0);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          double s = 0.0;    // the pulled deviations, halos included, and the force
          for (int q = 0; q < Q; ++q)
            s += std::fabs(L64.population(q, L64.idx(i - c[q][0], j - c[q][1], k - c[q][2])) - w[q]);
          for (int d = 0; d < 3; ++d)
            s += std::fabs(in64.fc.g[d] + (in64.fc.field[d] ? in64.fc.field[d][L64.idx(i, j, k)] : 0.0));
          D[((std::size_t) k * ny + j) * nx + i] = s;
        }
    LH.stream_collide(inh.fc);
    LX.stream_collide(inx.fc);
    L64.stream_collide(in64.fc);
    double worst = 0.0;
    for (int q = 0; q < Q; ++q)
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const std::size_t ih = LH.idx(i, j, k);
            const _Float16 want = Storage<_Float16>::from_dev((float) LX.stored(q, LX.idx(i, j, k)));
            ASSERT_EQ(LH.stored(q, ih), (double) (float) want)
                << "fmode " << fmode << " q " << q << " node " << i << " " << j << " " << k;
            const double f64 = L64.population(q, L64.idx(i, j, k)), fh = LH.population(q, ih);
            const double bx = 64 * u * D[((std::size_t) k * ny + j) * nx + i];
            const double bound = bx + uh * (std::fabs(f64 - w[q]) + bx) + sub;
            ASSERT_LE(std::fabs(fh - f64), bound)
                << "fmode " << fmode << " q " << q << " node " << i << " " << j << " " << k;
            worst = std::max(worst, std::fabs(fh - f64) / bound);
          }
    EXPECT_GT(worst, 0.0) << "FP16 rounded nothing: the test would not see a wrong type";
    std::printf("[ measured ] fmode %d: worst FP16 error / bound %.3f\n", fmode, worst);
  }
}

// The sweep's velocity output is the velocity of what is stored: in FP32, FP32X and FP16, of the
// rounded values, computed in double as velocity_from_moments() does
TEST(Precision, VelocityOutputOfStoredState)
{
  for (Precision p : {Precision::FP32, Precision::FP32X, Precision::FP16}) {
    const int nx = 37, ny = 4, nz = 3;    // vectors and a tail in both
    Lattice L(nx, ny, nz, p);
    randomise(L, 21);
    fill_periodic(L);
    Forcing fc;
    fc.omega = 1.2;
    fc.g[1] = 3e-5;
    std::vector<double> u(3 * (std::size_t) nx * ny * nz);
    VelocityOut vo;
    vo.u[0] = u.data();
    vo.u[1] = u.data() + 1;
    vo.u[2] = u.data() + 2;
    vo.sx = 3;
    vo.sy = 3 * (std::size_t) nx;
    vo.sz = 3 * (std::size_t) nx * ny;
    L.stream_collide(fc, &vo);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          double v[3];
          L.velocity_from_moments(L.idx(i, j, k), fc.g, 1.0, v);
          for (int d = 0; d < 3; ++d) EXPECT_EQ(u[i * vo.sx + j * vo.sy + k * vo.sz + d], v[d]) << (int) p;
        }
  }
}
