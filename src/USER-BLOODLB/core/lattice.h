// A block of D3Q19 lattice with a one-node halo, stored structure-of-arrays.
//
// The stored state is the post-collision population set f*(t). One time step is a fused
// pull-stream-and-collide sweep over the interior (halo -> interior read, interior write to a
// second buffer, swap), so each node reads 19 and writes 19 values once: 304 bytes per update in
// FP64, 152 in FP32, 76 in FP16. FP32 stores f - w_q (the deviation from the rest weights), which
// keeps the float's digits for the small deviations of low-Mach flow; its arithmetic is double
// (FP32) or float on those deviations (FP32X: twice the lanes per vector). FP16 stores the same
// deviation, scaled by 2^15, as IEEE binary16, with FP32X's float arithmetic.
// Halos are filled by the caller between steps (MPI neighbours, periodic self-copies or
// Lees-Edwards images): this class knows nothing of MPI or LAMMPS.
#pragma once

#include "d3q19.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <memory>
#include <vector>
#if defined(__F16C__)
#include <immintrin.h>
#endif

namespace bloodlb {

struct AlignedFree {
  void operator()(double *p) const;
};
using AlignedArray = std::unique_ptr<double[], AlignedFree>;
AlignedArray aligned_alloc_doubles(std::size_t n);
// std::vector storage on 64-byte lines, e.g. for arrays the sweep may write with streaming stores
template <class T> struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <class U> AlignedAllocator(const AlignedAllocator<U> &) {}
  T *allocate(std::size_t n)
  {
    const std::size_t bytes = ((n * sizeof(T) + 63) / 64) * 64;
    void *p = std::aligned_alloc(64, bytes ? bytes : 64);
    if (!p) throw std::bad_alloc();
    return static_cast<T *>(p);
  }
  void deallocate(T *p, std::size_t) { std::free(p); }
  template <class U> bool operator==(const AlignedAllocator<U> &) const { return true; }
  template <class U> bool operator!=(const AlignedAllocator<U> &) const { return false; }
};
using AlignedVector = std::vector<double, AlignedAllocator<double>>;

// How the populations are stored and computed with. FP64 stores f itself (the reference); FP32
// stores f - w_q as a float and computes in double from f = w_q + s; FP32X stores the same and
// computes the collision in float on the deviations f - w_q; FP16 stores 2^15 (f - w_q) as a
// binary16 and computes as FP32X.
enum class Precision { FP64 = 0, FP32 = 1, FP32X = 2, FP16 = 3 };
inline std::size_t bytes_per_value(Precision p)
{
  return p == Precision::FP64 ? 8 : p == Precision::FP16 ? 2 : 4;
}

// Stored value <-> population, the one conversion every reader and writer of populations uses.
// float(f - w) rounds once; back, w + double(s) is what the sweep computes with.
template <class S> struct Storage {
  static constexpr bool shifted = false;
  static double to_f(S s, double) { return s; }
  static S from_f(double f, double) { return f; }
};
template <> struct Storage<float> {
  static constexpr bool shifted = true;
  static double to_f(float s, double w) { return w + (double) s; }
  static float from_f(double f, double w) { return (float) (f - w); }
};
// binary16 holds 2^15 (f - w): the scale puts deviations from 2e-9 to 2 in the normal range
// (unscaled, the normals start at 6e-5 and the deviations of a flow at lattice velocity 1e-3
// would be subnormal, with a fixed spacing of 6e-8). Rounded through float, as the float
// arithmetic of the sweep rounds its results (a scaling by 2^15 is exact).
template <> struct Storage<_Float16> {
  static constexpr bool shifted = true;
  static constexpr float scale = 32768.0f;
  // exact; GCC 12 turns (double) (float) s into a library call, the F16C instruction is inline
  static float widen(_Float16 s)
  {
#if defined(__F16C__)
    unsigned short b;
    std::memcpy(&b, &s, sizeof b);
    return _cvtsh_ss(b);
#else
    return (float) s;
#endif
  }
  static double to_f(_Float16 s, double w) { return w + (double) widen(s) * (1.0 / scale); }
  static _Float16 from_f(double f, double w) { return (_Float16) (float) ((f - w) * scale); }
  // the deviation f - w in float and back: what the sweep computes with
  static float dev(_Float16 s) { return widen(s) * (1.0f / scale); }
  static _Float16 from_dev(float a) { return (_Float16) (a * scale); }
};

// A per-node force density held only where there is any (forces spread by coupled particles
// reach a few nodes each): every interior x row (j,k) is cut into chunks of
// Lattice::chunk_width() nodes (the sweep's vector width), and only the chunks that hold force
// carry values, so the sweep reads and applies a per-node force there and nowhere else. Row
// r = k*ny + j: bit c%64 of mask[r*words + c/64] is set when chunk c holds force; the row's
// flagged chunks follow each other from value + 3*W*start[r] (W = chunk_width()), each as W x
// components, then W y, then W z. Built by ChunkedForce (core/force_chunks.h).
struct ForceChunks {
  int words = 0;
  const std::uint64_t *mask = nullptr;    // nullptr: no per-node force
  const std::size_t *start = nullptr;
  const double *value = nullptr;
};

// What the collision needs besides the populations.
struct Forcing {
  double omega = 1.0;              // 1/tau
  double g[3] = {0.0, 0.0, 0.0};   // uniform force density (lattice units)
  const double *field[3] = {nullptr, nullptr, nullptr};    // optional per-node force density
  ForceChunks chunks;    // or the same held by chunks (not both)
  // Viscosity contrast (optional): a phase byte per node in the populations' layout (idx()),
  // 0 relaxes with omega, 1 with omega_in, and the Guo prefactor 1 - omega/2 follows the node's
  // rate. Without it the sweep has no per-node rate at all.
  const unsigned char *phase = nullptr;
  double omega_in = 1.0;
};

// How a sweep applies force, chosen once per sweep from its Forcing (a template parameter of the
// kernel, so the unused terms are compiled out): none; a uniform force; a per-node field; force
// chunks (the uniform body on the chunks that hold force and wherever a uniform force is on, the
// force-free body elsewhere).
enum class ForceMode { none, uniform, field, chunks };

// Optional output of the sweep: the fluid velocity of the new state at every interior node,
// written while the node is in registers, so particle coupling needs no second pass over the
// populations. It is u = (J* - F/2) * (scale/rho*) of the stored post-collision populations
// (F the force of this sweep), summed in the order of moments(): bitwise what
// velocity_from_moments() computes afterwards. Node (i,j,k) goes to u[c][i*sx + j*sy + k*sz]
// (sx = 3 with u[c] = base + c: the components of a node stored together).
// Stored so, the sweep writes a vector's nodes as three whole interleaved vectors. With
// streaming stores on, sx = 1 or that sx = 3, and every row on a 64-byte line (u[c] aligned, or
// u[0] for sx = 3, sy and sz multiples of 8) the output is streamed too, which saves reading its
// lines first.
struct VelocityOut {
  double *u[3] = {nullptr, nullptr, nullptr};
  std::size_t sx = 1, sy = 0, sz = 0;
  double scale = 1.0;    // e.g. lattice -> physical velocity units
};

// Cheap per-step watch on stability, reduced over the block inside the sweep.
struct StepStats {
  double rho_min = 1e300;
  double u2_max = 0.0;
  long nbad = 0;    // nodes with NaN or non-positive density
};

class Lattice {
 public:
  static constexpr int Q = d3q19::Q;

  Lattice(int nx, int ny, int nz, Precision precision = Precision::FP64);

  // nodes per chunk of ForceChunks
  static int chunk_width();

  Precision precision() const { return prec_; }
  std::size_t bytes_per_update() const { return 2 * Q * bytes_per_value(prec_); }

  int n(int d) const { return n_[d]; }
  int nx() const { return n_[0]; }
  int ny() const { return n_[1]; }
  int nz() const { return n_[2]; }
  std::size_t stride() const { return stride_; }    // distance between population arrays
  std::size_t nodes_with_halo() const { return total_; }

  // storage index of interior node (i,j,k), 0-based interior coordinates; -1 and n are halos
  std::size_t idx(int i, int j, int k) const
  {
    return (std::size_t) (i + xpad_) + sy_ * (std::size_t) (j + 1) + sz_ * (std::size_t) (k + 1);
  }

  // Raw FP64 arrays (FP64 storage only; throws std::logic_error otherwise).
  // write access may change interior values, so the x halo written by the last sweep is stale
  double *f(int q)
  {
    xhalo_current_ = false;
    xcap_current_ = false;
    return f64(q);
  }
  const double *f(int q) const { return const_cast<Lattice *>(this)->f64(q); }
  // for filling halo nodes only: leaves the sweep-made x halo and captured faces valid
  double *f_halo(int q) { return f64(q); }

  // Any precision: the population f_q at storage index id, and setting it (rounded to the
  // storage type). set_population may change interior values (see f()); set_halo_population is
  // for halo nodes only.
  double population(int q, std::size_t id) const;
  void set_population(int q, std::size_t id, double v);
  void set_halo_population(int q, std::size_t id, double v);
  // The stored value itself as a double (f, f - w_q in FP32, 2^15 (f - w_q) in FP16), exact both
  // ways: for restart files and halo messages, which must give back the same bits.
  double stored(int q, std::size_t id) const;
  void set_stored(int q, std::size_t id, double v);

  // Set node (i,j,k) to the equilibrium of density rho and velocity u (lattice units).
  void set_equilibrium(int i, int j, int k, double rho, const double u[3]);
  static void equilibrium(double rho, const double u[3], double feq[Q]);

  // Zeroth and first moments of the stored populations at a node.
  void moments(std::size_t id, double &rho, double j[3]) const;

  // The velocity VelocityOut stands for, from the stored populations of node id and the force
  // F (lattice units) of the sweep that made them.
  void velocity_from_moments(std::size_t id, const double F[3], double scale, double u[3]) const;

  // One fused pull-stream + BGK collision (Guo forcing) over the interior; halos must be current.
  // With vout, also writes the new state's velocity (see VelocityOut).
  StepStats stream_collide(const Forcing &forcing, const VelocityOut *vout = nullptr);

  // --- halo filling -------------------------------------------------------------------------
  // Faces are exchanged in the order y, x, z: y with interior x,z only (so Lees-Edwards images
  // need interior data only), x including the y halos, z including both; corners come out right.
  // A face message carries the 5 populations that cross that face.
  std::size_t face_size(int dim) const;
  // side 0: low interior layer, populations with c_dim = -1; side 1: high layer, c_dim = +1
  void pack_face(int dim, int side, double *buf) const;
  // side 0: low halo gets c_dim = +1 populations; side 1: high halo gets c_dim = -1
  void unpack_face(int dim, int side, const double *buf);
  void periodic_self(int dim);

  // A block that spans the whole periodic x extent can have the sweep write its own x halo while
  // the row is in registers, which saves a strided pass over every row. Faces in y then include
  // the x halo columns, and x_halo_current() says whether the last sweep left it valid.
  void set_x_wrap(bool on) { xwrap_ = on; }
  bool x_wrap() const { return xwrap_; }
  bool x_halo_current() const { return xwrap_ && xhalo_current_; }
  // Otherwise the sweep can capture the x face messages of its interior rows (pack_face(0, ...)
  // then adds only the y halo rows), which saves the strided pack.
  void set_x_capture(bool on) { xcapture_ = on; }

 private:
  int n_[3];
  Precision prec_;
  int xpad_;    // interior x starts at this index of a row: one 64-byte line of the storage type
  std::size_t sy_, sz_, total_, stride_;
  AlignedArray f_, fnew_;    // stride_ * Q values of the storage type each
  std::vector<double> scratch_;    // periodic self-copy buffers, kept to avoid per-step allocation

  bool nt_;    // streaming (non-temporal) stores in the sweep
  bool xwrap_ = false, xhalo_current_ = false;
  bool xcapture_ = false, xcap_current_ = false;
  std::vector<double> xcap_[2];
  double *f64(int q) const;
  void set_halo_stored(int q, std::size_t id, double v);
  // pack (PACK) or unpack the crossing populations of sign `sign` of layer `layer` along dim
  template <bool PACK> void face_copy(int dim, int layer, int sign, const double *in, double *out) const;
  template <class S> S *fs(int q) const { return reinterpret_cast<S *>(f_.get()) + q * stride_; }
  // fn(S{}) with the storage type S of this lattice's precision
  template <class Fn> decltype(auto) with_storage(Fn &&fn) const;
  // S: storage type, A: arithmetic type
  template <class S, class A, ForceMode FMODE, bool NT, bool VOUT, bool PHASE>
  StepStats sweep(const Forcing &forcing, const VelocityOut *vout);
  template <class S, class A, ForceMode FMODE, bool NT, bool PHASE>
  StepStats sweep_with(const Forcing &forcing, const VelocityOut *vout);
  template <class S, class A, ForceMode FMODE, bool NT> StepStats sweep_phase(const Forcing &forcing, const VelocityOut *vout);
  template <class S, class A> StepStats sweep_precision(const Forcing &forcing, const VelocityOut *vout);

 public:
  // for benchmarks and tests: force or forbid streaming stores
  void set_streaming_stores(bool on) { nt_ = on; }
  bool streaming_stores() const { return nt_; }
  void face_ranges(int dim, int lo[3], int hi[3]) const;
};

// The force density of the sweep `fc` at interior node (i,j,k): uniform + per-node (field or chunks).
double node_force(const Forcing &fc, const Lattice &lat, int d, int i, int j, int k);

}    // namespace bloodlb
