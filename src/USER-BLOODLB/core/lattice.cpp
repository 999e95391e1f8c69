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
  // rows padded so every interior row starts on a 64-byte line (x halo at XPAD - 1)
  sy_ = (((std::size_t) nx + XPAD + 1 + 7) / 8) * 8;
  sz_ = sy_ * ((std::size_t) ny + 2);
  total_ = sz_ * ((std::size_t) nz + 2);
  // one extra line between population arrays so the 19 streams do not share cache sets
  stride_ = total_ + 8;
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

double Lattice::population(int q, std::size_t id) const
{
  if (prec_ == Precision::FP32) return Storage<float>::to_f(fs<float>(q)[id], w[q]);
  return fs<double>(q)[id];
}

void Lattice::set_halo_population(int q, std::size_t id, double v)
{
  if (prec_ == Precision::FP32)
    fs<float>(q)[id] = Storage<float>::from_f(v, w[q]);
  else
    fs<double>(q)[id] = v;
}

void Lattice::set_population(int q, std::size_t id, double v)
{
  xhalo_current_ = false;
  xcap_current_ = false;
  set_halo_population(q, id, v);
}

double Lattice::stored(int q, std::size_t id) const
{
  return prec_ == Precision::FP32 ? (double) fs<float>(q)[id] : fs<double>(q)[id];
}

void Lattice::set_stored(int q, std::size_t id, double v)
{
  xhalo_current_ = false;
  xcap_current_ = false;
  set_halo_stored(q, id, v);
}

void Lattice::set_halo_stored(int q, std::size_t id, double v)
{
  if (prec_ == Precision::FP32)
    fs<float>(q)[id] = (float) v;
  else
    fs<double>(q)[id] = v;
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
// 19 directions, branches on the constant c[q]), so the x loop is straight-line arithmetic that
// the compiler vectorises.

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

// One node (T = double) or one vector of nodes (T = GCC vector of doubles): moments, BGK with
// Guo forcing. Returns the post-collision populations in out[], and rho and u^2 for the watch.
// Forced inline: GCC leaves the per-node-force variant out of line otherwise, and then passes
// the 19 vectors through memory.
// O (the rate and the prefactor) is double for one rate per sweep, T for a rate per node.
template <typename T, int FMODE, typename O, std::size_t... QS>
[[gnu::always_inline]] inline void collide_node(const T (&fq)[Q], T (&out)[Q], T &rho_o, T &u2_o, O omega, O pref,
                         T gx, T gy, T gz, std::index_sequence<QS...>)
{
  const T rho = (fq[QS] + ...);
  T jx{}, jy{}, jz{};
  (add_momentum<QS>(fq[QS], jx, jy, jz), ...);
  const T inv = 1.0 / rho;
  T ux, uy, uz;
  if constexpr (FMODE == 0) {
    ux = jx * inv;
    uy = jy * inv;
    uz = jz * inv;
  } else {
    ux = (jx + 0.5 * gx) * inv;
    uy = (jy + 0.5 * gy) * inv;
    uz = (jz + 0.5 * gz) * inv;
  }
  const T u2 = ux * ux + uy * uy + uz * uz;
  const T base = rho * (1.0 - 1.5 * u2);
  if constexpr (FMODE == 0) {
    // f + omega (feq - f), not (1-omega) f + omega feq: the latter's mass is off by
    // (1-omega) + omega - 1, a systematic rounding whenever that is not exactly 0
    ((out[QS] = fq[QS] +
         omega * (w[QS] * (base + rho * cdot<QS>(ux, uy, uz) * (3.0 + 4.5 * cdot<QS>(ux, uy, uz))) - fq[QS])),
     ...);
  } else {
    const T uF = ux * gx + uy * gy + uz * gz;
    ((out[QS] = fq[QS] +
         omega * (w[QS] * (base + rho * cdot<QS>(ux, uy, uz) * (3.0 + 4.5 * cdot<QS>(ux, uy, uz))) - fq[QS]) +
         w[QS] * pref * (3.0 * (cdot<QS>(gx, gy, gz) - uF) + 9.0 * cdot<QS>(ux, uy, uz) * cdot<QS>(gx, gy, gz))),
     ...);
  }
  rho_o = rho;
  u2_o = u2;
}

// The collision under force mode FMODE: 0 none, 1 uniform, 2 per-node field; 3 chunks: the
// Guo body where `guo` (a chunk that holds force, or any node under a uniform force), the
// force-free one elsewhere. Where the force is zero both bodies give the same bits (every Guo
// term is a product with a zero component), so the chunks change the cost, not the result.
template <int FMODE, typename T, typename O>
[[gnu::always_inline]] inline void collide_mode(bool guo, const T (&fq)[Q], T (&out)[Q], T &rho, T &u2, O omega,
                                                O pref, T gx, T gy, T gz)
{
  const auto seq = std::make_index_sequence<Q>{};
  if constexpr (FMODE == 3) {
    if (guo)
      collide_node<T, 1>(fq, out, rho, u2, omega, pref, gx, gy, gz, seq);
    else
      collide_node<T, 0>(fq, out, rho, u2, omega, pref, gx, gy, gz, seq);
  } else {
    (void) guo;
    collide_node<T, FMODE>(fq, out, rho, u2, omega, pref, gx, gy, gz, seq);
  }
}

// Moments of the post-collision populations for the velocity output, summed in the order of
// Lattice::moments (q = 0..18, left to right) so that both give the same bits.
template <typename T, std::size_t... QS>
[[gnu::always_inline]] inline void post_moments(const T (&f)[Q], T &rho, T &jx, T &jy, T &jz, std::index_sequence<QS...>)
{
  rho = (... + f[QS]);
  jx = jy = jz = T{};
  (add_momentum<QS>(f[QS], jx, jy, jz), ...);
}

constexpr std::ptrdiff_t pull_offset(int q, std::ptrdiff_t sy, std::ptrdiff_t sz)
{
  return -(c[q][0] + c[q][1] * sy + c[q][2] * sz);
}

// vf: the W lanes of a vd in float, for FP32 storage (converted on load and store)
#if defined(__AVX512F__)
constexpr int W = 8;
typedef double vd __attribute__((vector_size(64)));
typedef float vf __attribute__((vector_size(32)));
inline void store_nt(double *p, vd v) { _mm512_stream_pd(p, (__m512d) v); }
inline void store_nt(float *p, vf v) { _mm256_stream_ps(p, (__m256) v); }
#elif defined(__AVX__)
constexpr int W = 4;
typedef double vd __attribute__((vector_size(32)));
typedef float vf __attribute__((vector_size(16)));
inline void store_nt(double *p, vd v) { _mm256_stream_pd(p, (__m256d) v); }
inline void store_nt(float *p, vf v) { _mm_stream_ps(p, (__m128) v); }
#else
constexpr int W = 1;
typedef double vd;
typedef float vf;
inline void store_nt(double *p, vd v) { *p = v; }
inline void store_nt(float *p, vf v) { *p = v; }
#endif
inline vd load(const double *p)
{
  vd v;
  std::memcpy(&v, p, sizeof(vd));
  return v;
}
inline void store(double *p, vd v) { std::memcpy(p, &v, sizeof(vd)); }
inline void store(float *p, vf v) { std::memcpy(p, &v, sizeof(vf)); }
// Block B (0, 1, 2) of the W nodes' (x, y, z) interleaved node by node: the velocity output
// with a node's components together is written as three whole vectors, not 3W scalars.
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
template <int B> inline vd interleave3(vd x, vd, vd) { return x; }
#endif

// the storage type's vector, and conversions that round exactly like Storage<S> per lane
template <class S> using vstore = std::conditional_t<std::is_same_v<S, double>, vd, vf>;
template <class S> inline vd to_double(vstore<S> v)
{
  if constexpr (std::is_same_v<S, double> || W == 1)
    return (vd) v;
  else
    return __builtin_convertvector(v, vd);
}
template <class S> inline vstore<S> to_storage(vd v)
{
  if constexpr (std::is_same_v<S, double> || W == 1)
    return (vstore<S>) v;
  else
    return __builtin_convertvector(v, vf);
}
// population q of W nodes from storage: w_q + s when shifted
template <class S, int q> inline vd load_f(const S *p)
{
  vstore<S> v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (Storage<S>::shifted)
    return w[q] + to_double<S>(v);
  else
    return to_double<S>(v);
}
template <class S, int q> inline vstore<S> store_value(vd f)
{
  if constexpr (Storage<S>::shifted)
    return to_storage<S>(f - w[q]);
  else
    return to_storage<S>(f);
}
template <class S, int q> inline vd stored_f(vstore<S> v)
{
  if constexpr (Storage<S>::shifted)
    return w[q] + to_double<S>(v);
  else
    return to_double<S>(v);
}
inline double lane0(vd v)
{
  double d;
  std::memcpy(&d, &v, sizeof d);
  return d;
}
// W phase bytes to a lane mask and the lanes' rate: a select, so a node of phase 1 gets
// omega_in's exact bits (a blend omega + p (omega_in - omega) would not)
template <typename V> inline V phase_omega(const unsigned char *p, V om_out, V om_in)
{
  V ph;
  for (int l = 0; l < W; ++l) ph[l] = p[l];
  return ph != 0.0 ? om_in : om_out;
}

template <class S, std::size_t... QS>
inline void load_all(const S *const *src, std::size_t i, vd (&fq)[Q], std::index_sequence<QS...>)
{
  ((fq[QS] = load_f<S, QS>(src[QS] + i)), ...);
}
// the post-collision populations in the storage type, and (for the velocity output) the
// populations those stored values stand for
template <class S, std::size_t... QS>
inline void to_store_all(const vd (&out)[Q], vstore<S> (&sv)[Q], std::index_sequence<QS...>)
{
  ((sv[QS] = store_value<S, QS>(out[QS])), ...);
}
template <class S, std::size_t... QS>
inline void from_store_all(const vstore<S> (&sv)[Q], vd (&f)[Q], std::index_sequence<QS...>)
{
  ((f[QS] = stored_f<S, QS>(sv[QS])), ...);
}

// Periodic x halo from inside the sweep: node 0's c_x = -1 populations are what node nx-1 pulls
// from x = nx, node nx-1's c_x = +1 populations what node 0 pulls from x = -1.
template <int SIGN, class S, class V> inline void wrap_store(S *const *dst, int at, const V (&sv)[Q], int lane)
{
  constexpr Crossing cr = crossing(0, SIGN);
  for (int q : cr.q) dst[q][at] = sv[q][lane];
}
template <int SIGN, class S> inline void wrap_store_scalar(S *const *dst, int at, const S (&sv)[Q])
{
  constexpr Crossing cr = crossing(0, SIGN);
  for (int q : cr.q) dst[q][at] = sv[q];
}
// The same (stored) values captured into an x face message instead (several ranks along x).
template <int SIGN, class V> inline void capture_store(double *buf, const V (&sv)[Q], int lane)
{
  constexpr Crossing cr = crossing(0, SIGN);
  for (int a = 0; a < 5; ++a) buf[a] = sv[cr.q[a]][lane];
}
template <int SIGN, class S> inline void capture_store_scalar(double *buf, const S (&sv)[Q])
{
  constexpr Crossing cr = crossing(0, SIGN);
  for (int a = 0; a < 5; ++a) buf[a] = sv[cr.q[a]];
}

}    // namespace

template <class S, int FMODE, bool NT, bool VOUT, bool PHASE>
StepStats Lattice::sweep(const Forcing &fc, const VelocityOut *vo)
{
  StepStats st;
  const double omega = fc.omega;
  const double pref = 1.0 - 0.5 * omega;
  const double omega_in = fc.omega_in;
  const bool uniform = fc.g[0] != 0.0 || fc.g[1] != 0.0 || fc.g[2] != 0.0;    // (FMODE 3)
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
      const std::size_t base = idx(0, j, k);    // a multiple of 8: rows start on a cache line
      for (int q = 0; q < Q; ++q) {
        src[q] = reinterpret_cast<const S *>(f_.get()) + q * stride_ + base +
                 pull_offset(q, (std::ptrdiff_t) sy_, (std::ptrdiff_t) sz_);
        dst[q] = reinterpret_cast<S *>(fnew_.get()) + q * stride_ + base;
      }
      const double *fx = FMODE == 2 ? fc.field[0] + base : nullptr;
      const double *fy = FMODE == 2 ? fc.field[1] + base : nullptr;
      const double *fz = FMODE == 2 ? fc.field[2] + base : nullptr;
      const std::size_t row = (std::size_t) k * ny + j;
      const std::uint64_t *cmask = FMODE == 3 ? fc.chunks.mask + row * fc.chunks.words : nullptr;
      const double *cval = FMODE == 3 ? fc.chunks.value + 3 * W * fc.chunks.start[row] : nullptr;
      const unsigned char *ph = PHASE ? fc.phase + base : nullptr;
      // position of row (j,k) in an x face message, whose rows run over y = -1..ny
      double *cap_lo = xcap ? xcap_[0].data() + ((std::size_t) k * (ny + 2) + j + 1) * 5 : nullptr;
      double *cap_hi = xcap ? xcap_[1].data() + ((std::size_t) k * (ny + 2) + j + 1) * 5 : nullptr;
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
      if constexpr (W > 1) {
        // explicit vectors: the compiler's own vectorisation cannot use streaming stores,
        // which save the read-for-ownership of the 19 output lines
        vd vmin = vd{} + 1e300, vmax = vd{}, vbad = vd{};
        for (; i + W <= nx; i += W) {
          vd fq[Q], out[Q], rho, u2;
          load_all(src, (std::size_t) i, fq, seq);
          vd gx = vd{} + fc.g[0], gy = vd{} + fc.g[1], gz = vd{} + fc.g[2];
          if constexpr (FMODE == 2) {
            gx += load(fx + i);
            gy += load(fy + i);
            gz += load(fz + i);
          }
          bool guo = uniform;
          if constexpr (FMODE == 3) {
            const int c = i / W;
            if ((cmask[c >> 6] >> (c & 63)) & 1) {
              gx += load(cval);
              gy += load(cval + W);
              gz += load(cval + 2 * W);
              cval += 3 * W;
              guo = true;
            }
          }
          if constexpr (PHASE) {
            const vd om = phase_omega(ph + i, vd{} + omega, vd{} + omega_in);
            collide_mode<FMODE>(guo, fq, out, rho, u2, om, 1.0 - 0.5 * om, gx, gy, gz);
          } else {
            collide_mode<FMODE>(guo, fq, out, rho, u2, omega, pref, gx, gy, gz);
          }
          vstore<S> sv[Q];
          to_store_all<S>(out, sv, seq);
          if constexpr (VOUT) {
            vd r, jx, jy, jz;
            if constexpr (Storage<S>::shifted) {
              vd fr[Q];    // what is stored, as moments() will read it
              from_store_all<S>(sv, fr, seq);
              post_moments(fr, r, jx, jy, jz, seq);
            } else {
              post_moments(out, r, jx, jy, jz, seq);
            }
            const vd s = (vd{} + vscale) / r;
            const vd vx = (jx - 0.5 * gx) * s, vy = (jy - 0.5 * gy) * s, vz = (jz - 0.5 * gz) * s;
            if (v3) {
              const vd o0 = interleave3<0>(vx, vy, vz), o1 = interleave3<1>(vx, vy, vz),
                       o2 = interleave3<2>(vx, vy, vz);
              double *p = ux + 3 * i;
              if (vnt) {
                store_nt(p, o0);
                store_nt(p + W, o1);
                store_nt(p + 2 * W, o2);
              } else {
                store(p, o0);
                store(p + W, o1);
                store(p + 2 * W, o2);
              }
            } else if (sx != 1) {
              for (int l = 0; l < W; ++l) {
                ux[(i + l) * sx] = vx[l];
                uy[(i + l) * sx] = vy[l];
                uz[(i + l) * sx] = vz[l];
              }
            } else if (vnt) {
              store_nt(ux + i, vx);
              store_nt(uy + i, vy);
              store_nt(uz + i, vz);
            } else {
              store(ux + i, vx);
              store(uy + i, vy);
              store(uz + i, vz);
            }
          }
          for (int q = 0; q < Q; ++q) {
            if constexpr (NT)
              store_nt(dst[q] + i, sv[q]);
            else
              store(dst[q] + i, sv[q]);
          }
          if (xwrap) {
            if (i == 0) wrap_store<-1>(dst, nx, sv, 0);
            if (i + W == nx) wrap_store<1>(dst, -1, sv, W - 1);
          } else if (xcap) {
            if (i == 0) capture_store<-1>(cap_lo, sv, 0);
            if (i + W == nx) capture_store<1>(cap_hi, sv, W - 1);
          }
          vmin = rho < vmin ? rho : vmin;
          vmax = u2 > vmax ? u2 : vmax;
          vbad += ((rho > 0.0) & (u2 < 1e300)) ? vd{} : vd{} + 1.0;
        }
        for (int l = 0; l < W; ++l) {
          rmin = vmin[l] < rmin ? vmin[l] : rmin;
          u2max = vmax[l] > u2max ? vmax[l] : u2max;
          nbad += (long) vbad[l];
        }
      }
      for (; i < nx; ++i) {
        // the row's last nx % W nodes go through the vector body on broadcast lanes: the
        // compiler contracts a*b+c into FMAs differently in a scalar copy of the body, and a
        // node's bits would then depend on where it falls in its row (on the x split, and on
        // whether the contrast's per-node rate is on)
        vd fq[Q], vout[Q], vrho, vu2;
        for (int q = 0; q < Q; ++q) fq[q] = vd{} + Storage<S>::to_f(src[q][i], w[q]);
        double sgx = fc.g[0], sgy = fc.g[1], sgz = fc.g[2];
        if constexpr (FMODE == 2) {
          sgx += fx[i];
          sgy += fy[i];
          sgz += fz[i];
        }
        bool guo = uniform;
        if constexpr (FMODE == 3) {
          const int c = i / W, lane = i % W;
          if ((cmask[c >> 6] >> (c & 63)) & 1) {
            sgx += cval[lane];
            sgy += cval[W + lane];
            sgz += cval[2 * W + lane];
            if (lane == W - 1 || i == nx - 1) cval += 3 * W;
            guo = true;
          }
        }
        const vd gx = vd{} + sgx, gy = vd{} + sgy, gz = vd{} + sgz;
        if constexpr (PHASE) {
          const vd om = vd{} + (ph[i] ? omega_in : omega);
          collide_mode<FMODE>(guo, fq, vout, vrho, vu2, om, 1.0 - 0.5 * om, gx, gy, gz);
        } else {
          collide_mode<FMODE>(guo, fq, vout, vrho, vu2, omega, pref, gx, gy, gz);
        }
        S out[Q];
        for (int q = 0; q < Q; ++q) out[q] = Storage<S>::from_f(lane0(vout[q]), w[q]);
        const double rho = lane0(vrho), u2 = lane0(vu2);
        if constexpr (VOUT) {
          vd r, jx, jy, jz;
          if constexpr (Storage<S>::shifted) {
            vd fr[Q];
            for (int q = 0; q < Q; ++q) fr[q] = vd{} + Storage<S>::to_f(out[q], w[q]);
            post_moments(fr, r, jx, jy, jz, seq);
          } else {
            post_moments(vout, r, jx, jy, jz, seq);
          }
          const vd sc = (vd{} + vscale) / r;
          ux[i * sx] = lane0((jx - 0.5 * gx) * sc);
          uy[i * sx] = lane0((jy - 0.5 * gy) * sc);
          uz[i * sx] = lane0((jz - 0.5 * gz) * sc);
        }
        for (int q = 0; q < Q; ++q) dst[q][i] = out[q];
        if (xwrap) {
          if (i == 0) wrap_store_scalar<-1>(dst, nx, out);
          if (i == nx - 1) wrap_store_scalar<1>(dst, -1, out);
        } else if (xcap) {
          if (i == 0) capture_store_scalar<-1>(cap_lo, out);
          if (i == nx - 1) capture_store_scalar<1>(cap_hi, out);
        }
        rmin = rho < rmin ? rho : rmin;
        u2max = u2 > u2max ? u2 : u2max;
        nbad += (!(rho > 0.0) || !(u2 < 1e300)) ? 1 : 0;
      }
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

template <class S, int FMODE, bool NT, bool PHASE>
StepStats Lattice::sweep_with(const Forcing &fc, const VelocityOut *vo)
{
  return vo ? sweep<S, FMODE, NT, true, PHASE>(fc, vo) : sweep<S, FMODE, NT, false, PHASE>(fc, nullptr);
}

// the contrast is chosen once per sweep: without a phase field the kernel is the one-rate one
template <class S, int FMODE, bool NT> StepStats Lattice::sweep_phase(const Forcing &fc, const VelocityOut *vo)
{
  return fc.phase ? sweep_with<S, FMODE, NT, true>(fc, vo) : sweep_with<S, FMODE, NT, false>(fc, vo);
}

template <class S> StepStats Lattice::sweep_precision(const Forcing &fc, const VelocityOut *vo)
{
  if (fc.chunks.mask) return nt_ ? sweep_phase<S, 3, true>(fc, vo) : sweep_phase<S, 3, false>(fc, vo);
  if (fc.field[0] || fc.field[1] || fc.field[2])
    return nt_ ? sweep_phase<S, 2, true>(fc, vo) : sweep_phase<S, 2, false>(fc, vo);
  if (fc.g[0] != 0.0 || fc.g[1] != 0.0 || fc.g[2] != 0.0)
    return nt_ ? sweep_phase<S, 1, true>(fc, vo) : sweep_phase<S, 1, false>(fc, vo);
  return nt_ ? sweep_phase<S, 0, true>(fc, vo) : sweep_phase<S, 0, false>(fc, vo);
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
    if ((m[c >> 6] >> (c & 63)) & 1) {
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
  return prec_ == Precision::FP32 ? sweep_precision<float>(fc, vo) : sweep_precision<double>(fc, vo);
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
  int lo[3], hi[3];
  face_ranges(dim, lo, hi);
  const int layer = side ? n_[dim] - 1 : 0;
  lo[dim] = layer;
  hi[dim] = layer + 1;
  const Crossing cr = crossing(dim, side ? 1 : -1);
  std::size_t m = 0;
  for (int k = lo[2]; k < hi[2]; ++k)
    for (int j = lo[1]; j < hi[1]; ++j)
      for (int i = lo[0]; i < hi[0]; ++i) {
        const std::size_t id = idx(i, j, k);
        for (int a = 0; a < 5; ++a) buf[m++] = stored(cr.q[a], id);
      }
}

void Lattice::unpack_face(int dim, int side, const double *buf)
{
  int lo[3], hi[3];
  face_ranges(dim, lo, hi);
  const int layer = side ? n_[dim] : -1;
  lo[dim] = layer;
  hi[dim] = layer + 1;
  const Crossing cr = crossing(dim, side ? -1 : 1);
  std::size_t m = 0;
  for (int k = lo[2]; k < hi[2]; ++k)
    for (int j = lo[1]; j < hi[1]; ++j)
      for (int i = lo[0]; i < hi[0]; ++i) {
        const std::size_t id = idx(i, j, k);
        for (int a = 0; a < 5; ++a) set_halo_stored(cr.q[a], id, buf[m++]);
      }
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
