#include "lattice.h"

#include <cstdint>
#include <cstdlib>
#include <algorithm>
#include <cstring>
#include <sys/mman.h>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include <immintrin.h>

namespace bloodlb {

using namespace d3q19;

void AlignedFree::operator()(double *p) const { std::free(p); }

AlignedArray aligned_alloc_doubles(std::size_t n)
{
  // Large arrays (the populations, the coupled fields) go on 2 MB pages where the kernel allows
  // it (transparent huge pages in madvise mode): fewer TLB misses for the sweep's 38 streams.
  constexpr std::size_t huge = std::size_t(2) << 20;
  const bool big = n * sizeof(double) >= 2 * huge;
  const std::size_t align = big ? huge : 64;
  std::size_t bytes = ((n * sizeof(double) + align - 1) / align) * align;
  void *p = std::aligned_alloc(align, bytes ? bytes : 64);
  if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  if (big) madvise(p, bytes, MADV_HUGEPAGE);    // advice only: failure changes nothing
#endif
  std::memset(p, 0, bytes);    // first touch: the pages are allocated here
  return AlignedArray(static_cast<double *>(p));
}

Lattice::Lattice(int nx, int ny, int nz, Precision precision) : n_{nx, ny, nz}, prec_(precision)
{
  if (nx < 1 || ny < 1 || nz < 1) throw std::invalid_argument("lattice block needs >= 1 node per direction");
  // rows padded so every interior row starts on a 64-byte line (x halo at xpad_ - 1): 8 values
  // in FP64, 16 in the float storages (one 64-byte vector store per line), 32 in FP16
  xpad_ = (int) (64 / bytes_per_value(prec_));
  const std::size_t line = (std::size_t) xpad_;
  sy_ = (((std::size_t) nx + line + 1 + line - 1) / line) * line;
  sz_ = sy_ * ((std::size_t) ny + 2);
  total_ = sz_ * ((std::size_t) nz + 2);
  // one extra line between population arrays so the 19 streams do not share cache sets
  stride_ = total_ + line;
  // streaming stores pay off once the two arrays no longer fit in the caches (the threshold is
  // in bytes, so the same for every precision; doc/benchmarks.rst has the measurements)
  const std::size_t bytes = stride_ * Q * bytes_per_value(prec_);
  nt_ = 2.0 * bytes > 8.0 * 1024 * 1024;
  f_ = aligned_alloc_doubles((bytes + sizeof(double) - 1) / sizeof(double));
  fnew_ = aligned_alloc_doubles((bytes + sizeof(double) - 1) / sizeof(double));
  const double u0[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) set_equilibrium(i, j, k, 1.0, u0);
}

void Lattice::equilibrium(double rho, const double u[3], double feq[Q])
{
  const double u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  for (int q = 0; q < Q; ++q) {
    const double cu = c[q][0] * u[0] + c[q][1] * u[1] + c[q][2] * u[2];
    feq[q] = w[q] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * u2);
  }
}

void Lattice::set_equilibrium(int i, int j, int k, double rho, const double u[3])
{
  double feq[Q];
  equilibrium(rho, u, feq);
  const std::size_t id = idx(i, j, k);
  for (int q = 0; q < Q; ++q) set_population(q, id, feq[q]);
}

double *Lattice::f64(int q) const
{
  if (prec_ != Precision::FP64) throw std::logic_error("raw FP64 population arrays of a reduced-precision lattice");
  return fs<double>(q);
}

template <class Fn> decltype(auto) Lattice::with_storage(Fn &&fn) const
{
  switch (prec_) {
    case Precision::FP64: return fn(double{});
    case Precision::FP16: return fn(_Float16{});
    default: return fn(float{});
  }
}

double Lattice::population(int q, std::size_t id) const
{
  return with_storage([&](auto t) { return Storage<decltype(t)>::to_f(fs<decltype(t)>(q)[id], w[q]); });
}

void Lattice::set_halo_population(int q, std::size_t id, double v)
{
  with_storage([&](auto t) { fs<decltype(t)>(q)[id] = Storage<decltype(t)>::from_f(v, w[q]); });
}

void Lattice::set_population(int q, std::size_t id, double v)
{
  xhalo_current_ = false;
  xcap_current_ = false;
  set_halo_population(q, id, v);
}

namespace {
// a double holding a stored value -> that value; via float for binary16 (exact for a value that
// came from one, and one hardware conversion each instead of a library call)
template <class S> inline S from_stored(double v)
{
  if constexpr (std::is_same_v<S, _Float16>)
    return (S) (float) v;
  else
    return (S) v;
}
template <class S> inline double as_stored(S s)
{
  if constexpr (std::is_same_v<S, _Float16>)
    return (double) Storage<S>::widen(s);
  else
    return (double) s;
}
}    // namespace

double Lattice::stored(int q, std::size_t id) const
{
  return with_storage([&](auto t) { return as_stored(fs<decltype(t)>(q)[id]); });
}

void Lattice::set_stored(int q, std::size_t id, double v)
{
  xhalo_current_ = false;
  xcap_current_ = false;
  set_halo_stored(q, id, v);
}

void Lattice::set_halo_stored(int q, std::size_t id, double v)
{
  with_storage([&](auto t) { fs<decltype(t)>(q)[id] = from_stored<decltype(t)>(v); });
}

void Lattice::moments(std::size_t id, double &rho, double j[3]) const
{
  rho = 0.0;
  j[0] = j[1] = j[2] = 0.0;
  for (int q = 0; q < Q; ++q) {
    const double v = population(q, id);
    rho += v;
    j[0] += c[q][0] * v;
    j[1] += c[q][1] * v;
    j[2] += c[q][2] * v;
  }
}

void Lattice::velocity_from_moments(std::size_t id, const double F[3], double scale, double u[3]) const
{
  double rho, j[3];
  moments(id, rho, j);
  // one division per node, as in the sweep's velocity output
  const double s = scale / rho;
  for (int d = 0; d < 3; ++d) u[d] = (j[d] - 0.5 * F[d]) * s;
}

// ---------------------------------------------------------------------------------------------
// The kernel. Everything per direction is resolved at compile time (fold expressions over the
// ---------------------------------------------------------------------------------------------
// The kernel. Everything per direction is resolved at compile time (fold expressions over the
// 19 directions, branches on the constant c[q]), so the x loop is straight-line arithmetic on
// explicit vectors. One per-node body serves every storage type S, arithmetic type A, the vector
// path and the row's tail.

namespace {

template <int q, typename T> inline T cdot(T a0, T a1, T a2)
{
  // c[q] . a with the zero components dropped at compile time
  constexpr int c0 = c[q][0], c1 = c[q][1], c2 = c[q][2];
  T r{};
  if constexpr (c0 == 1) r += a0;
  if constexpr (c0 == -1) r -= a0;
  if constexpr (c1 == 1) r += a1;
  if constexpr (c1 == -1) r -= a1;
  if constexpr (c2 == 1) r += a2;
  if constexpr (c2 == -1) r -= a2;
  return r;
}

template <int q, typename T> inline void add_momentum(T v, T &jx, T &jy, T &jz)
{
  if constexpr (c[q][0] == 1) jx += v;
  if constexpr (c[q][0] == -1) jx -= v;
  if constexpr (c[q][1] == 1) jy += v;
  if constexpr (c[q][1] == -1) jy -= v;
  if constexpr (c[q][2] == 1) jz += v;
  if constexpr (c[q][2] == -1) jz -= v;
}

constexpr std::ptrdiff_t pull_offset(int q, std::ptrdiff_t sy, std::ptrdiff_t sz)
{
  return -(c[q][0] + c[q][1] * sy + c[q][2] * sz);
}

// position of q among the five populations crossing the x face of that sign (face messages)
constexpr int crossing_pos(int sign, int q)
{
  const Crossing cr = crossing(0, sign);
  for (int a = 0; a < 5; ++a)
    if (cr.q[a] == q) return a;
  return -1;
}

// Vector types: vd holds W doubles, vfh W floats, vfw 2W floats and vdw 2W doubles (a 64-byte
// register of floats, and its lanes in double for the velocity output).
#if defined(__AVX512F__)
constexpr int W = 8;
typedef double vd __attribute__((vector_size(64)));
typedef float vfh __attribute__((vector_size(32)));
typedef float vfw __attribute__((vector_size(64)));
typedef double vdw __attribute__((vector_size(128)));
typedef _Float16 vhw __attribute__((vector_size(32)));
inline void store_nt(double *p, vd v) { _mm512_stream_pd(p, (__m512d) v); }
inline void store_nt(float *p, vfh v) { _mm256_stream_ps(p, (__m256) v); }
inline void store_nt(float *p, vfw v) { _mm512_stream_ps(p, (__m512) v); }
inline void store_nt(_Float16 *p, vhw v) { _mm256_stream_si256(reinterpret_cast<__m256i *>(p), (__m256i) v); }
// GCC 12 converts _Float16 vectors lane by lane: the AVX-512F instructions do all 16 at once
inline vfw half_to_float(vhw v) { return (vfw) _mm512_cvtph_ps((__m256i) v); }
inline vhw float_to_half(vfw v) { return (vhw) _mm512_cvtps_ph((__m512) v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
#elif defined(__AVX__)
constexpr int W = 4;
typedef double vd __attribute__((vector_size(32)));
typedef float vfh __attribute__((vector_size(16)));
typedef float vfw __attribute__((vector_size(32)));
typedef double vdw __attribute__((vector_size(64)));
typedef _Float16 vhw __attribute__((vector_size(16)));
inline void store_nt(double *p, vd v) { _mm256_stream_pd(p, (__m256d) v); }
inline void store_nt(float *p, vfh v) { _mm_stream_ps(p, (__m128) v); }
inline void store_nt(float *p, vfw v) { _mm256_stream_ps(p, (__m256) v); }
inline void store_nt(_Float16 *p, vhw v) { _mm_stream_si128(reinterpret_cast<__m128i *>(p), (__m128i) v); }
#if defined(__F16C__)
inline vfw half_to_float(vhw v) { return (vfw) _mm256_cvtph_ps((__m128i) v); }
inline vhw float_to_half(vfw v) { return (vhw) _mm256_cvtps_ph((__m256) v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
#else
inline vfw half_to_float(vhw v) { return __builtin_convertvector(v, vfw); }
inline vhw float_to_half(vfw v) { return __builtin_convertvector(v, vhw); }
#endif
#else
constexpr int W = 1;
typedef double vd;
typedef float vfh;
typedef float vfw;
typedef double vdw;
typedef _Float16 vhw;
inline void store_nt(double *p, vd v) { *p = v; }
inline void store_nt(float *p, vfh v) { *p = v; }
inline void store_nt(_Float16 *p, vhw v) { *p = v; }
inline vfw half_to_float(vhw v) { return (float) v; }
inline vhw float_to_half(vfw v) { return (_Float16) v; }
#endif

// Block B (0, 1, 2) of W nodes' (x, y, z) interleaved node by node: the velocity output with a
// node's components together is written as three whole vectors, not 3W scalars.
#if defined(__AVX__) || defined(__AVX512F__)
typedef long long vi __attribute__((vector_size(sizeof(vd))));
template <int B> inline vd interleave3(vd x, vd y, vd z)
{
  vi m1, m2;
  for (int e = 0; e < W; ++e) {
    const int p = B * W + e, n = p / 3, c = p % 3;
    m1[e] = c == 0 ? n : c == 1 ? W + n : 0;
    m2[e] = c == 2 ? W + n : e;
  }
  return __builtin_shuffle(__builtin_shuffle(x, y, m1), z, m2);
}
#else
template <int B> inline vd interleave3(vd x, vd y, vd z) { return B == 0 ? x : B == 1 ? y : z; }
#endif

// Force chunks (ForceChunks) are W nodes wide, the double vector's width, in every precision: a
// vector of L = 2W float lanes (FP32X) covers two chunks, each chosen and loaded on its own.
inline bool chunk_set(const std::uint64_t *mask, int c) { return (mask[c >> 6] >> (c & 63)) & 1; }

// values ahead of the loads that the sweep prefetches, per population stream
constexpr int PREFETCH_AHEAD = 32;

// The arithmetic type's vector (V, L lanes) and the same lanes in double (DV, velocity output).
template <class A> struct Arith {
  using V = vd;
  using DV = vd;
  static constexpr int L = W;
};
template <> struct Arith<float> {
  using V = vfw;
  using DV = vdw;
  static constexpr int L = W > 1 ? 2 * W : 1;
};
// L lanes of the storage type
template <class S> constexpr bool is_half = std::is_same_v<S, _Float16>;
template <class S, class A>
using SVec = std::conditional_t<std::is_same_v<S, double>, vd,
                                std::conditional_t<is_half<S>, vhw, std::conditional_t<std::is_same_v<A, double>, vfh, vfw>>>;

template <class To, class From> inline To convert(From v)
{
  if constexpr (W == 1 || std::is_same_v<To, From>)
    return (To) v;
  else
    return __builtin_convertvector(v, To);
}
template <class V> inline V vload(const void *p)
{
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class V> inline void vstore(void *p, const V &v) { std::memcpy(p, &v, sizeof v); }
// streaming store of any whole number of vd (the velocity output's DV)
template <class DV> inline void stream_doubles(double *p, const DV &v)
{
  constexpr int n = sizeof(DV) / sizeof(vd);
  vd part[n];
  std::memcpy(part, &v, sizeof v);
  for (int h = 0; h < n; ++h) store_nt(p + h * W, part[h]);
}
template <class V, class T> inline V splat(T s)
{
  if constexpr (W == 1)
    return s;
  else {
    V v;
    for (unsigned l = 0; l < sizeof(V) / sizeof(T); ++l) v[l] = s;
    return v;
  }
}
template <class V> inline auto lane(const V &v, int l)
{
  if constexpr (W == 1)
    return v;
  else
    return v[l];
}

// Arithmetic variables. A = double computes with the populations f themselves (FP64, and FP32
// storage converted back to f = w + s exactly as Storage<float> does); A = float computes with
// the deviations a = f - w_q as stored (FP16: unscaled, exactly), which keeps the float's digits
// for the small deviations of low-Mach flow. The body below is written once for both: only the
// density (1 + sum a) and the equilibrium's constant part differ.
template <class S, class A> constexpr bool shifted_arith = std::is_same_v<A, float>;

// population q of L nodes from storage, in the arithmetic variable
template <class S, class A, int q> inline typename Arith<A>::V load_a(const S *p)
{
  const auto v = vload<SVec<S, A>>(p);
  if constexpr (is_half<S>)
    return half_to_float(v) * (1.0f / Storage<S>::scale);
  else if constexpr (std::is_same_v<S, double> || shifted_arith<S, A>)
    return v;
  else
    return w[q] + convert<vd>(v);
}
template <class S, class A> inline A scalar_a(S s, double wq)
{
  if constexpr (is_half<S>)
    return Storage<S>::dev(s);
  else if constexpr (std::is_same_v<S, double> || shifted_arith<S, A>)
    return s;
  else
    return Storage<S>::to_f(s, wq);
}
// post-collision value (arithmetic variable) -> storage, rounded like Storage<S>::from_f
template <class S, class A, int q> inline SVec<S, A> to_store(typename Arith<A>::V o)
{
  if constexpr (is_half<S>)
    return float_to_half(o * Storage<S>::scale);
  else if constexpr (std::is_same_v<S, double> || shifted_arith<S, A>)
    return o;
  else
    return convert<vfh>(o - w[q]);
}
template <class S, class A> inline S scalar_store(A o, double wq)
{
  if constexpr (is_half<S>)
    return Storage<S>::from_dev(o);
  else if constexpr (std::is_same_v<S, double> || shifted_arith<S, A>)
    return o;
  else
    return Storage<S>::from_f(o, wq);
}
// the population (in double) a stored vector stands for, as population() reads it
template <class S, class A, int q> inline typename Arith<A>::DV stored_f(SVec<S, A> v)
{
  using DV = typename Arith<A>::DV;
  if constexpr (is_half<S>)
    return w[q] + convert<DV>(half_to_float(v)) * (1.0 / Storage<S>::scale);
  else if constexpr (Storage<S>::shifted)
    return w[q] + convert<DV>(v);
  else
    return v;
}

// W phase bytes to a lane mask and the lanes' rate: a select, so a node of phase 1 gets
// omega_in's exact bits (a blend omega + p (omega_in - omega) would not)
template <class A> inline typename Arith<A>::V phase_omega(const unsigned char *p, A om_out, A om_in)
{
  using V = typename Arith<A>::V;
  V ph;
  if constexpr (W == 1)
    ph = p[0];
  else
    for (int l = 0; l < Arith<A>::L; ++l) ph[l] = p[l];
  return ph != A(0) ? V{} + om_in : V{} + om_out;
}

// Density, velocity and the equilibrium's common part of L nodes (or one on broadcast lanes).
template <class V> struct Macro {
  V rho, ux, uy, uz, u2, base, uF;
};
template <class A, bool SHIFT, ForceMode FMODE, class V, std::size_t... QS>
[[gnu::always_inline]] inline Macro<V> macro(const V (&a)[Q], V gx, V gy, V gz, std::index_sequence<QS...>)
{
  Macro<V> m;
  const V sum = (a[QS] + ...);
  V jx{}, jy{}, jz{};
  (add_momentum<QS>(a[QS], jx, jy, jz), ...);
  if constexpr (SHIFT)
    m.rho = sum + A(1);
  else
    m.rho = sum;
  const V inv = A(1) / m.rho;
  if constexpr (FMODE == ForceMode::none) {
    m.ux = jx * inv;
    m.uy = jy * inv;
    m.uz = jz * inv;
  } else {
    m.ux = (jx + A(0.5) * gx) * inv;
    m.uy = (jy + A(0.5) * gy) * inv;
    m.uz = (jz + A(0.5) * gz) * inv;
  }
  m.u2 = m.ux * m.ux + m.uy * m.uy + m.uz * m.uz;
  // feq_q = w_q (base + rho cu (3 + 4.5 cu)), in the arithmetic variable: with f itself base is
  // rho (1 - 1.5 u^2), with f - w it is (rho - 1) - 1.5 rho u^2
  if constexpr (SHIFT)
    m.base = sum - A(1.5) * m.rho * m.u2;
  else
    m.base = m.rho * (A(1) - A(1.5) * m.u2);
  if constexpr (FMODE != ForceMode::none)
    m.uF = m.ux * gx + m.uy * gy + m.uz * gz;
  else
    m.uF = V{};
  return m;
}

// What one population's relaxation needs besides the node's variables: the row's outputs.
template <class S, class A> struct RowOut {
  using DV = typename Arith<A>::DV;
  S *const *dst;
  int i;          // first node of this vector (or the tail node)
  bool lo, hi;    // it holds node 0 / node nx - 1 (in lane 0 / lane last)
  int last;       // lane of node nx - 1
  int nx;
  bool xwrap;     // write the periodic x halo
  double *cap_lo, *cap_hi;    // or capture the x face messages (null: neither)
  DV r, jx, jy, jz;           // post-collision moments of the stored state (velocity output)
};

// Population q of the node(s): relax (BGK, Guo forcing), store, and feed the x halo and the
// velocity output. f + omega (feq - f), not (1-omega) f + omega feq: the latter's mass is off by
// (1-omega) + omega - 1, a systematic rounding whenever that is not exactly 0.
template <int q, class S, class A, ForceMode FMODE, bool NT, bool VOUT, bool TAIL, bool EDGE, class V, class O>
[[gnu::always_inline]] inline void relax_one(V aq, const Macro<V> &m, O omega, O pref, V gx, V gy, V gz,
                                             RowOut<S, A> &ro)
{
  const V cu = cdot<q>(m.ux, m.uy, m.uz);
  V o;
  if constexpr (FMODE == ForceMode::none) {
    o = aq + omega * (A(w[q]) * (m.base + m.rho * cu * (A(3) + A(4.5) * cu)) - aq);
  } else {
    const V cg = cdot<q>(gx, gy, gz);
    o = aq + omega * (A(w[q]) * (m.base + m.rho * cu * (A(3) + A(4.5) * cu)) - aq) +
        A(w[q]) * pref * (A(3) * (cg - m.uF) + A(9) * cu * cg);
  }
  S *d = ro.dst[q];
  S first, end;    // the stored values of the vector's first and last lane
  SVec<S, A> sv{};
  if constexpr (TAIL) {
    first = end = scalar_store<S, A>(lane(o, 0), w[q]);
    d[ro.i] = first;
    if constexpr (VOUT) {
      if constexpr (is_half<S>)
        sv = splat<SVec<S, A>>(first);    // (_Float16 vector arithmetic is emulated lane by lane)
      else
        sv = SVec<S, A>{} + first;
    }
  } else {
    sv = to_store<S, A, q>(o);
    if constexpr (NT)
      store_nt(d + ro.i, sv);
    else
      vstore(d + ro.i, sv);
    first = lane(sv, 0);
    end = lane(sv, ro.last);
  }
  // periodic x halo (or face message): node 0's c_x = -1 populations are what node nx-1 pulls
  // from x = nx, node nx-1's c_x = +1 populations what node 0 pulls from x = -1
  if constexpr (EDGE && c[q][0] == -1) {
    if (ro.lo) {
      if (ro.xwrap)
        d[ro.nx] = first;
      else if (ro.cap_lo)
        ro.cap_lo[crossing_pos(-1, q)] = as_stored(first);
    }
  }
  if constexpr (EDGE && c[q][0] == 1) {
    if (ro.hi) {
      if (ro.xwrap)
        d[-1] = end;
      else if (ro.cap_hi)
        ro.cap_hi[crossing_pos(1, q)] = as_stored(end);
    }
  }
  if constexpr (VOUT) {
    // moments of what is stored, summed in the order of Lattice::moments (q = 0..18)
    const auto f = stored_f<S, A, q>(sv);
    if constexpr (q == 0) {
      ro.r = f;
      ro.jx = ro.jy = ro.jz = typename RowOut<S, A>::DV{};
    } else {
      ro.r += f;
    }
    add_momentum<q>(f, ro.jx, ro.jy, ro.jz);
  }
}

// EDGE: the node(s) may hold the row's first or last node (ro.lo, ro.hi); the vectors inside a
// row go through a copy of the body without those branches
template <class S, class A, ForceMode FMODE, bool NT, bool VOUT, bool TAIL, bool EDGE, class V, class O, std::size_t... QS>
[[gnu::always_inline]] inline void relax_all(const V (&a)[Q], const Macro<V> &m, O omega, O pref, V gx, V gy,
                                             V gz, RowOut<S, A> &ro, std::index_sequence<QS...>)
{
  (relax_one<QS, S, A, FMODE, NT, VOUT, TAIL, EDGE>(a[QS], m, omega, pref, gx, gy, gz, ro), ...);
}

// ForceMode::chunks: the Guo body (ForceMode::uniform) where guo(i) (a chunk of these nodes holds
// force, or a uniform force is on), the force-free one (ForceMode::none) elsewhere. Where the force is zero both give the same bits (every Guo term is a product with a
// zero component), so the chunks change the cost, not the result. The bodies run in runs of
// steps, each a loop of its own like the other modes' one loop: with a branch per step in one
// loop, the Guo body's bits differed from the dense field's under a per-node rate (the compiler
// contracted into FMAs differently; ForceChunks.SweepEqualsDenseFieldBitwise).
template <ForceMode FMODE, class Guo, class Body>
[[gnu::always_inline]] inline void runs(int &i, int end, int step, Guo guo, Body body)
{
  if constexpr (FMODE == ForceMode::chunks) {
    while (i + step <= end) {
      if (guo(i)) {
        do {
          body(std::integral_constant<ForceMode, ForceMode::uniform>{});
          i += step;
        } while (i + step <= end && guo(i));
      } else {
        do {
          body(std::integral_constant<ForceMode, ForceMode::none>{});
          i += step;
        } while (i + step <= end && !guo(i));
      }
    }
  } else {
    for (; i + step <= end; i += step) body(std::integral_constant<ForceMode, FMODE>{});
  }
}

template <class S, class A, std::size_t... QS>
[[gnu::always_inline]] inline void load_all(const S *const *src, std::size_t i, typename Arith<A>::V (&a)[Q],
                                            std::index_sequence<QS...>)
{
  ((a[QS] = load_a<S, A, QS>(src[QS] + i)), ...);
}

}    // namespace

template <class S, class A, ForceMode FMODE, bool NT, bool VOUT, bool PHASE>
StepStats Lattice::sweep(const Forcing &fc, const VelocityOut *vo)
{
  static_assert(std::is_same_v<A, double> || Storage<S>::shifted, "float arithmetic needs shifted storage");
  using V = typename Arith<A>::V;
  using DV = typename Arith<A>::DV;
  constexpr int L = Arith<A>::L;
  constexpr bool SHIFT = shifted_arith<S, A>;
  constexpr A big = std::is_same_v<A, float> ? (A) 3.0e38 : (A) 1e300;
  StepStats st;
  const A omega = (A) fc.omega;
  const A pref = A(1) - A(0.5) * omega;
  const A omega_in = (A) fc.omega_in;
  const bool uniform = fc.g[0] != 0.0 || fc.g[1] != 0.0 || fc.g[2] != 0.0;    // (chunks)
  const int nx = n_[0], ny = n_[1], nz = n_[2];
  double rmin = 1e300, u2max = 0.0;
  long nbad = 0;
  const S *src[Q];
  S *dst[Q];
  const auto seq = std::make_index_sequence<Q>{};
  const bool xwrap = xwrap_;
  const bool xcap = xcapture_ && !xwrap;
  bool vnt = false;    // stream the velocity output as well
  bool v3 = false;     // its components of a node together (sx = 3): written as whole vectors
  if constexpr (VOUT && W > 1) {
    auto line = [](const double *p) { return reinterpret_cast<std::uintptr_t>(p) % 64 == 0; };
    v3 = vo->sx == 3 && vo->u[1] == vo->u[0] + 1 && vo->u[2] == vo->u[0] + 2;
    vnt = NT && (vo->sx == 1 || v3) && line(vo->u[0]) && (v3 || (line(vo->u[1]) && line(vo->u[2]))) &&
          vo->sy % 8 == 0 && vo->sz % 8 == 0;
  }
  if (xcap) {
    xcap_[0].resize(face_size(0));
    xcap_[1].resize(face_size(0));
  }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const std::size_t base = idx(0, j, k);    // rows start on a cache line
      for (int q = 0; q < Q; ++q) {
        src[q] = reinterpret_cast<const S *>(f_.get()) + q * stride_ + base +
                 pull_offset(q, (std::ptrdiff_t) sy_, (std::ptrdiff_t) sz_);
        dst[q] = reinterpret_cast<S *>(fnew_.get()) + q * stride_ + base;
      }
      const double *fx = FMODE == ForceMode::field ? fc.field[0] + base : nullptr;
      const double *fy = FMODE == ForceMode::field ? fc.field[1] + base : nullptr;
      const double *fz = FMODE == ForceMode::field ? fc.field[2] + base : nullptr;
      const std::size_t row = (std::size_t) k * ny + j;
      const std::uint64_t *cmask = FMODE == ForceMode::chunks ? fc.chunks.mask + row * fc.chunks.words : nullptr;
      const double *cval = FMODE == ForceMode::chunks ? fc.chunks.value + 3 * W * fc.chunks.start[row] : nullptr;
      const unsigned char *ph = PHASE ? fc.phase + base : nullptr;
      // the prefetch runs on into the next row (the next y, or the next plane's first row) rather
      // than into this row's padding and halo: on short rows (x split over ranks) the latter
      // left the first lines of every row unprefetched
      const std::ptrdiff_t pf_skip =
          (j + 1 < ny ? (std::ptrdiff_t) sy_ : (std::ptrdiff_t) (sz_ - (std::size_t) (ny - 1) * sy_)) - nx;
      RowOut<S, A> ro;
      ro.dst = dst;
      ro.nx = nx;
      ro.xwrap = xwrap;
      // position of row (j,k) in an x face message, whose rows run over y = -1..ny
      ro.cap_lo = xcap ? xcap_[0].data() + ((std::size_t) k * (ny + 2) + j + 1) * 5 : nullptr;
      ro.cap_hi = xcap ? xcap_[1].data() + ((std::size_t) k * (ny + 2) + j + 1) * 5 : nullptr;
      const bool edges = xwrap || xcap;
      double *ux = nullptr, *uy = nullptr, *uz = nullptr;
      double vscale = 0.0;
      std::size_t sx = 1;
      if constexpr (VOUT) {
        sx = vo->sx;
        const std::size_t at = (std::size_t) j * vo->sy + (std::size_t) k * vo->sz;
        ux = vo->u[0] + at;
        uy = vo->u[1] + at;
        uz = vo->u[2] + at;
        vscale = vo->scale;
      }
      int i = 0;
      if constexpr (L > 1) {
        // explicit vectors: the compiler's own vectorisation cannot use streaming stores,
        // which save the read-for-ownership of the 19 output lines
        V vmin = V{} + big, vmax = V{}, vbad = V{};
        ro.last = L - 1;
        auto vector_at = [&](auto fm) __attribute__((always_inline)) {
          constexpr ForceMode FM = decltype(fm)::value;
          (void) fm;
          V a[Q];
          // 19 read streams are more than the hardware prefetchers follow at once: ask for each
          // stream's lines a few ahead (distance measured, doc/benchmarks.rst)
          const std::ptrdiff_t pf = i + PREFETCH_AHEAD + (i + PREFETCH_AHEAD >= nx ? pf_skip : 0);
          for (int q = 0; q < Q; ++q) __builtin_prefetch(src[q] + pf, 0, 3);
          load_all<S, A>(src, (std::size_t) i, a, seq);
          // the force of these nodes, in double (the velocity output's) and in A
          DV gxd = DV{} + fc.g[0], gyd = DV{} + fc.g[1], gzd = DV{} + fc.g[2];
          if constexpr (FMODE == ForceMode::field) {
            gxd += vload<DV>(fx + i);
            gyd += vload<DV>(fy + i);
            gzd += vload<DV>(fz + i);
          }
          if constexpr (FMODE == ForceMode::chunks) {
            for (int h = 0; h < L / W; ++h)
              if (chunk_set(cmask, i / W + h)) {
                DV cx{}, cy{}, cz{};    // zero in the lanes of the other chunk
                std::memcpy(reinterpret_cast<double *>(&cx) + h * W, cval, W * sizeof(double));
                std::memcpy(reinterpret_cast<double *>(&cy) + h * W, cval + W, W * sizeof(double));
                std::memcpy(reinterpret_cast<double *>(&cz) + h * W, cval + 2 * W, W * sizeof(double));
                gxd += cx;
                gyd += cy;
                gzd += cz;
                cval += 3 * W;
              }
          }
          const V gx = convert<V>(gxd), gy = convert<V>(gyd), gz = convert<V>(gzd);
          const Macro<V> m = macro<A, SHIFT, FM>(a, gx, gy, gz, seq);
          ro.i = i;
          ro.lo = edges && i == 0;
          ro.hi = edges && i + L == nx;
          V om = V{} + omega, pr = V{} + pref;
          if constexpr (PHASE) {
            om = phase_omega<A>(ph + i, omega, omega_in);
            pr = A(1) - A(0.5) * om;
          }
          if (ro.lo || ro.hi)
            relax_all<S, A, FM, NT, VOUT, false, true>(a, m, om, pr, gx, gy, gz, ro, seq);
          else
            relax_all<S, A, FM, NT, VOUT, false, false>(a, m, om, pr, gx, gy, gz, ro, seq);
          if constexpr (VOUT) {
            const DV s = (DV{} + vscale) / ro.r;
            const DV vx = (ro.jx - 0.5 * gxd) * s, vy = (ro.jy - 0.5 * gyd) * s, vz = (ro.jz - 0.5 * gzd) * s;
            if (v3) {
              // each W-lane part of the L lanes as three interleaved vectors
              constexpr int parts = L / W;
              vd px[parts], py[parts], pz[parts];
              std::memcpy(px, &vx, sizeof vx);
              std::memcpy(py, &vy, sizeof vy);
              std::memcpy(pz, &vz, sizeof vz);
              for (int h = 0; h < parts; ++h) {
                const vd o0 = interleave3<0>(px[h], py[h], pz[h]), o1 = interleave3<1>(px[h], py[h], pz[h]),
                         o2 = interleave3<2>(px[h], py[h], pz[h]);
                double *p = ux + 3 * (i + h * W);
                if (vnt) {
                  store_nt(p, o0);
                  store_nt(p + W, o1);
                  store_nt(p + 2 * W, o2);
                } else {
                  vstore(p, o0);
                  vstore(p + W, o1);
                  vstore(p + 2 * W, o2);
                }
              }
            } else if (sx != 1) {
              for (int l = 0; l < L; ++l) {
                ux[(i + l) * sx] = vx[l];
                uy[(i + l) * sx] = vy[l];
                uz[(i + l) * sx] = vz[l];
              }
            } else if (vnt) {
              stream_doubles(ux + i, vx);
              stream_doubles(uy + i, vy);
              stream_doubles(uz + i, vz);
            } else {
              vstore(ux + i, vx);
              vstore(uy + i, vy);
              vstore(uz + i, vz);
            }
          }
          vmin = m.rho < vmin ? m.rho : vmin;
          vmax = m.u2 > vmax ? m.u2 : vmax;
          vbad += ((m.rho > A(0)) & (m.u2 < big)) ? V{} : V{} + A(1);
        };
        auto vector_guo = [&](int i0) {
          bool g = uniform;
          for (int h = 0; h < L / W; ++h) g = g || chunk_set(cmask, i0 / W + h);
          return g;
        };
        runs<FMODE>(i, nx, L, vector_guo, vector_at);
        for (int l = 0; l < L; ++l) {
          rmin = lane(vmin, l) < rmin ? lane(vmin, l) : rmin;
          u2max = lane(vmax, l) > u2max ? lane(vmax, l) : u2max;
          nbad += (long) lane(vbad, l);
        }
      }
      auto tail_at = [&](auto fm) __attribute__((always_inline)) {
        constexpr ForceMode FM = decltype(fm)::value;
          (void) fm;
        // the row's last nx % L nodes go through the same body on broadcast lanes: the
        // compiler contracts a*b+c into FMAs differently in a scalar copy of the body, and a
        // node's bits would then depend on where it falls in its row (on the x split, and on
        // whether the contrast's per-node rate is on)
        V a[Q];
        for (int q = 0; q < Q; ++q) a[q] = V{} + scalar_a<S, A>(src[q][i], w[q]);
        double sgx = fc.g[0], sgy = fc.g[1], sgz = fc.g[2];
        if constexpr (FMODE == ForceMode::field) {
          sgx += fx[i];
          sgy += fy[i];
          sgz += fz[i];
        }
        if constexpr (FMODE == ForceMode::chunks) {
          const int lane = i % W;
          if (chunk_set(cmask, i / W)) {
            sgx += cval[lane];
            sgy += cval[W + lane];
            sgz += cval[2 * W + lane];
            if (lane == W - 1 || i == nx - 1) cval += 3 * W;
          }
        }
        const V gx = V{} + (A) sgx, gy = V{} + (A) sgy, gz = V{} + (A) sgz;
        const Macro<V> m = macro<A, SHIFT, FM>(a, gx, gy, gz, seq);
        ro.i = i;
        ro.lo = edges && i == 0;
        ro.hi = edges && i == nx - 1;
        ro.last = 0;
        if constexpr (PHASE) {
          const V om = V{} + (ph[i] ? omega_in : omega);
          relax_all<S, A, FM, NT, VOUT, true, true>(a, m, om, A(1) - A(0.5) * om, gx, gy, gz, ro, seq);
        } else {
          relax_all<S, A, FM, NT, VOUT, true, true>(a, m, omega, pref, gx, gy, gz, ro, seq);
        }
        if constexpr (VOUT) {
          // in vectors like the vector path, for the same contraction into FMAs
          const DV s = (DV{} + vscale) / ro.r;
          ux[i * sx] = lane((ro.jx - 0.5 * (DV{} + sgx)) * s, 0);
          uy[i * sx] = lane((ro.jy - 0.5 * (DV{} + sgy)) * s, 0);
          uz[i * sx] = lane((ro.jz - 0.5 * (DV{} + sgz)) * s, 0);
        }
        const double rho = lane(m.rho, 0), u2 = lane(m.u2, 0);
        rmin = rho < rmin ? rho : rmin;
        u2max = u2 > u2max ? u2 : u2max;
        nbad += (!(rho > 0.0) || !(u2 < big)) ? 1 : 0;
      };
      runs<FMODE>(i, nx, 1, [&](int i0) { return uniform || chunk_set(cmask, i0 / W); }, tail_at);
    }
  if constexpr (NT && W > 1) _mm_sfence();
  std::swap(f_, fnew_);
  xhalo_current_ = xwrap;
  xcap_current_ = xcap;
  st.rho_min = rmin;
  st.u2_max = u2max;
  st.nbad = nbad;
  return st;
}

template <class S, class A, ForceMode FMODE, bool NT, bool PHASE>
StepStats Lattice::sweep_with(const Forcing &fc, const VelocityOut *vo)
{
  return vo ? sweep<S, A, FMODE, NT, true, PHASE>(fc, vo) : sweep<S, A, FMODE, NT, false, PHASE>(fc, nullptr);
}

// the contrast is chosen once per sweep: without a phase field the kernel is the one-rate one
template <class S, class A, ForceMode FMODE, bool NT>
StepStats Lattice::sweep_phase(const Forcing &fc, const VelocityOut *vo)
{
  return fc.phase ? sweep_with<S, A, FMODE, NT, true>(fc, vo) : sweep_with<S, A, FMODE, NT, false>(fc, vo);
}

template <class S, class A> StepStats Lattice::sweep_precision(const Forcing &fc, const VelocityOut *vo)
{
  if (fc.chunks.mask) return nt_ ? sweep_phase<S, A, ForceMode::chunks, true>(fc, vo) : sweep_phase<S, A, ForceMode::chunks, false>(fc, vo);
  if (fc.field[0] || fc.field[1] || fc.field[2])
    return nt_ ? sweep_phase<S, A, ForceMode::field, true>(fc, vo) : sweep_phase<S, A, ForceMode::field, false>(fc, vo);
  if (fc.g[0] != 0.0 || fc.g[1] != 0.0 || fc.g[2] != 0.0)
    return nt_ ? sweep_phase<S, A, ForceMode::uniform, true>(fc, vo) : sweep_phase<S, A, ForceMode::uniform, false>(fc, vo);
  return nt_ ? sweep_phase<S, A, ForceMode::none, true>(fc, vo) : sweep_phase<S, A, ForceMode::none, false>(fc, vo);
}

int Lattice::chunk_width() { return W; }

double node_force(const Forcing &fc, const Lattice &lat, int d, int i, int j, int k)
{
  double f = fc.g[d];
  if (fc.field[d]) f += fc.field[d][lat.idx(i, j, k)];
  const ForceChunks &ch = fc.chunks;
  if (ch.mask) {
    const int Wc = Lattice::chunk_width(), c = i / Wc;
    const std::size_t row = (std::size_t) k * lat.ny() + j;
    const std::uint64_t *m = ch.mask + row * ch.words;
    if (chunk_set(m, c)) {
      std::size_t rank = 0;    // flagged chunks of the row before c
      for (int w = 0; w < (c >> 6); ++w) rank += (std::size_t) __builtin_popcountll(m[w]);
      rank += (std::size_t) __builtin_popcountll(m[c >> 6] & ((std::uint64_t{1} << (c & 63)) - 1));
      f += ch.value[3 * Wc * (ch.start[row] + rank) + d * Wc + i % Wc];
    }
  }
  return f;
}

StepStats Lattice::stream_collide(const Forcing &fc, const VelocityOut *vo)
{
  if (vo && !(vo->u[0] && vo->u[1] && vo->u[2]))
    throw std::invalid_argument("velocity output needs all three components");
  if ((fc.field[0] || fc.field[1] || fc.field[2]) && !(fc.field[0] && fc.field[1] && fc.field[2]))
    throw std::invalid_argument("force field needs all three components");
  if (fc.chunks.mask && (fc.field[0] || !fc.chunks.start || !fc.chunks.value || fc.chunks.words < (n_[0] + 64 * W - 1) / (64 * W)))
    throw std::invalid_argument("force chunks: incomplete, or given together with a force field");
  switch (prec_) {
    case Precision::FP32: return sweep_precision<float, double>(fc, vo);
    case Precision::FP32X: return sweep_precision<float, float>(fc, vo);
    case Precision::FP16: return sweep_precision<_Float16, float>(fc, vo);
    default: return sweep_precision<double, double>(fc, vo);
  }
}

// ---------------------------------------------------------------------------------------------
// Halo faces

void Lattice::face_ranges(int dim, int lo[3], int hi[3]) const
{
  // exchange order y, x, z: see the header
  for (int d = 0; d < 3; ++d) {
    lo[d] = 0;
    hi[d] = n_[d];
  }
  if (dim == 0) {
    lo[1] = -1;
    hi[1] = n_[1] + 1;
  } else if (dim == 1 && xwrap_) {    // x halo is filled before y: see set_x_wrap()
    lo[0] = -1;
    hi[0] = n_[0] + 1;
  } else if (dim == 2) {
    lo[0] = -1;
    hi[0] = n_[0] + 1;
    lo[1] = -1;
    hi[1] = n_[1] + 1;
  }
  lo[dim] = 0;
  hi[dim] = 1;
}

std::size_t Lattice::face_size(int dim) const
{
  int lo[3], hi[3];
  face_ranges(dim, lo, hi);
  return 5 * (std::size_t) (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
}

namespace {
// Copy the five crossing populations of the nodes in [lo, hi) to or from a face message (five
// values per node, nodes in k, j, i order). One population at a time: on an x face the nodes are
// one per row, so the halo column of each array is a constant stride the hardware prefetcher
// follows, where five arrays per node (and a precision switch per value) left every store a
// separate miss.
template <bool PACK, class S>
void copy_face(S *const *arr, const int lo[3], const int hi[3], std::size_t sy, std::size_t sz, std::size_t origin,
               double *buf)
{
  for (int a = 0; a < 5; ++a) {
    S *p = arr[a] + origin;
    std::size_t m = (std::size_t) a;
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j) {
        S *row = p + (std::ptrdiff_t) j * (std::ptrdiff_t) sy + (std::ptrdiff_t) k * (std::ptrdiff_t) sz;
        for (int i = lo[0]; i < hi[0]; ++i, m += 5) {
          if constexpr (PACK)
            buf[m] = as_stored(row[i]);
          else
            row[i] = from_stored<S>(buf[m]);
        }
      }
  }
}
}    // namespace

template <bool PACK> void Lattice::face_copy(int dim, int layer, int sign, const double *in, double *out) const
{
  int lo[3], hi[3];
  face_ranges(dim, lo, hi);
  lo[dim] = layer;
  hi[dim] = layer + 1;
  const Crossing cr = crossing(dim, sign);
  const std::size_t origin = idx(0, 0, 0);
  double *buf = PACK ? out : const_cast<double *>(in);
  with_storage([&](auto t) {
    using S = decltype(t);
    S *arr[5];
    for (int a = 0; a < 5; ++a) arr[a] = fs<S>(cr.q[a]);
    copy_face<PACK>(arr, lo, hi, sy_, sz_, origin, buf);
  });
}

void Lattice::pack_face(int dim, int side, double *buf) const
{
  if (dim == 0 && xcap_current_) {
    // interior rows were captured by the sweep; only the y halo rows (filled since) remain
    const std::vector<double> &cap = xcap_[side];
    std::copy(cap.begin(), cap.end(), buf);
    const Crossing cr = crossing(0, side ? 1 : -1);
    const int i = side ? n_[0] - 1 : 0;
    for (int k = 0; k < n_[2]; ++k)
      for (int j : {-1, n_[1]}) {
        const std::size_t id = idx(i, j, k);
        double *b = buf + ((std::size_t) k * (n_[1] + 2) + j + 1) * 5;
        for (int a = 0; a < 5; ++a) b[a] = stored(cr.q[a], id);
      }
    return;
  }
  face_copy<true>(dim, side ? n_[dim] - 1 : 0, side ? 1 : -1, nullptr, buf);
}

void Lattice::unpack_face(int dim, int side, const double *buf)
{
  face_copy<false>(dim, side ? n_[dim] : -1, side ? -1 : 1, buf, nullptr);
}

void Lattice::periodic_self(int dim)
{
  // the buffer of one side is the other side's halo, so pack both before unpacking
  const std::size_t n = face_size(dim);
  if (scratch_.size() < 2 * n) scratch_.resize(2 * n);
  double *lo = scratch_.data(), *hi = scratch_.data() + n;
  pack_face(dim, 0, lo);
  pack_face(dim, 1, hi);
  unpack_face(dim, 0, hi);
  unpack_face(dim, 1, lo);
}

}    // namespace bloodlb
