// A three-component per-node field on a rank's block of the fluid lattice with H halo layers in
// y and z and the whole periodic x extent (plus H wrapped columns each side), for coupling points (nanoparticles, membrane vertices) to the fluid: the fluid
// velocity they are advected with and the point forces they spread back. One type owns the
// layout (the three components of a node stored together, so one interpolation touches few
// cache lines), the stencil bounds, interpolation and spreading (core/coupling), and the halo
// fill and its exact adjoint, the reduce, across ranks and across the Lees-Edwards sheared y
// boundary, on any processor grid. The whole x extent, not an x halo: LAMMPS assigns atoms to
// ranks by their fractional (lamda) coordinates in the tilted box, so along a sheared box an
// atom's x can lie up to half a box length from its rank's x slab of the lattice.
// MPI, no LAMMPS.
#pragma once

#include "bloodlb_grid.h"
#include "coupling.h"
#include "force_chunks.h"

#include <mpi.h>
#include <vector>

namespace bloodlb {

class HaloField {
 public:
  // H halo layers; every rank must have at least H nodes along y and z, and the lattice at
  // least H along x (checked by the caller, which can say so in its own words: fits()).
  HaloField(MPI_Comm comm, const Decomposition &dec, int H);
  static bool fits(const Decomposition &dec, int H);

  int halo() const { return H_; }
  int n(int d) const { return n_[d]; }    // nodes of the field's interior: Nx, ny, nz
  double *data() { return u_.data(); }
  const double *data() const { return u_.data(); }
  std::size_t size() const { return u_.size(); }
  // node (i,j,k), i the global x index -H .. Nx+H-1, j and k local -H .. n+H-1: its first component
  std::size_t at(int i, int j, int k) const
  {
    return 3 * ((std::size_t) (i + XP_) + NX_ * ((std::size_t) (j + H_) + NY_ * (std::size_t) (k + H_)));
  }
  // nodes between neighbours along d (the components of a node are 3 entries)
  std::ptrdiff_t stride(int d) const { return d == 0 ? 1 : d == 1 ? (std::ptrdiff_t) NX_ : (std::ptrdiff_t) (NX_ * NY_); }
  // where the fluid sweep writes the interior velocities (Lattice::stream_collide)
  VelocityOut interior_output(double scale);

  // Halo fill from the nodes this rank owns: x (the other x ranks' parts of the rows), then y
  // (across the sheared boundary the image is offset by `offset` lattice spacings, linear in x,
  // and its x component jumps by -jump below and +jump above), then z, then the wrapped x
  // columns; corners and edges come out right.
  void fill(double offset, double jump);
  // The same for only the nodes asked for with need() since the last fill_needed(): their
  // values are fill's, bit for bit; other halo nodes keep what they held. Each rank tells its
  // neighbours which of their rows it needs, stage by stage in the adjoint order (the wrapped
  // columns, z, y, x), then the rows are sent as fill sends them, so the cost follows the
  // points, not the lattice.
  void need(const coupling::AxisStencil &st);
  void fill_needed(double offset, double jump);
  // fill_needed in its two halves, for a field whose owned nodes are set only where some rank
  // needs them (the sweep then writes no velocity): ask_needed exchanges the requests;
  // owned_needed appends the owned nodes needed here or asked for by another rank as
  // (i0, i1, j, k) runs (global x, local j and k; runs may overlap), which the caller then sets;
  // fill_asked sends and receives the rows as fill_needed does.
  void ask_needed(double offset);
  void owned_needed(std::vector<int> &runs) const;
  void fill_asked(double offset, double jump);
  // The exact adjoint of fill with jump = 0: every halo entry is added to the interior entries
  // it would have been filled from, with the same weights, so the total over all ranks is
  // conserved to round-off. Only the owned nodes are defined afterwards.
  // A field written by spread() keeps the bounding box of what may be non-zero: reduce moves
  // and sends only that (a message is a box header and the box's rows), so its cost follows the
  // particles, not the lattice.
  void reduce(double offset);
  // Zero the field: what was written since the last clear (each spread's stencil and each box
  // the reduce added to, or their bounding box where that is smaller), or all of it the first time.
  void clear();
  // Rows of owned nodes that may be non-zero after reduce, as (i0, i1, j, k) runs appended to
  // `runs` (global x i0 <= i < i1, local j and k); runs may overlap.
  void owned_runs(std::vector<int> &runs) const;
  // After reduce: the owned nodes' force times `scale` as the sweep's chunks (out: this rank's
  // block, Lattice::n()), only where it is non-zero. Zeroes the owned nodes as it reads them:
  // only clear() may follow.
  void owned_chunks(ChunkedForce &out, double scale);

  // Stencil of a point at node coordinates s (s[0] global, wrapped into [-1/2, Nx-1/2); s[1],
  // s[2] local); false if it reaches beyond the halo (NaN included).
  bool stencil(coupling::Kernel k, const double s[3], coupling::AxisStencil &st) const;
  void interpolate(const coupling::AxisStencil &st, double u[3]) const;
  // Ask the memory system for the stencil's lines ahead of interpolate or spread: after a fluid
  // sweep they are in memory only, and a few points' misses in flight at once cost little more
  // than one.
  void prefetch(const coupling::AxisStencil &st, bool write) const;
  void spread(const coupling::AxisStencil &st, const double f[3]);

 private:
  MPI_Comm comm_;
  Decomposition dec_;
  int H_, n_[3];
  // x index i is stored at i + XP_ of rows of NX_ nodes, both chosen so that the rank's own
  // nodes start every row on a 64-byte line (the sweep then streams its velocity output)
  int XP_;
  std::size_t NX_, NY_, NZ_;
  AlignedVector u_;
  std::vector<double> sbuf_[2], rbuf_[2];
  std::vector<std::vector<double>> xsend_, xrecv_;
  std::vector<int> runs_, hull_, rows_;
  // the rows of region [lo, hi) that what spread and reduce wrote reaches, as (x0, x1, j, k):
  // per row the x extent of all of them (clipped to the region), each row once
  void row_hulls(const int lo[3], const int hi[3], std::vector<int> &rows);
  // the same over the boxes of need_
  void need_hulls(const int lo[3], const int hi[3], std::vector<int> &rows);
  void hulls(const int lo[3], const int hi[3], const int *boxes, std::size_t nb, std::vector<int> &rows);

  int blo_[3], bhi_[3];    // bounding box of what spread and reduce wrote (empty: blo_ >= bhi_)
  std::vector<int> boxes_;    // the boxes themselves, 6 values each (lo, hi)
  std::size_t box_volume_ = 0;    // their total number of nodes
  // the boxes to visit: boxes_, or only the bounding box where it has fewer nodes
  bool use_bounding_box() const;
  bool all_dirty_ = false;
  bool owned_zero_ = false;    // owned_chunks() has zeroed the owned nodes: clear() skips them
  void touch(const int lo[3], const int hi[3]);
  bool clip(const int lo[3], const int hi[3], int out_lo[3], int out_hi[3]) const;

  // fill_needed: the nodes asked for (boxes), the rows each stage receives (mine) and sends
  // (asked by the neighbour on each side, or by each x rank), as (x0, x1, j, k); across the
  // sheared boundary the sent rows are the owner ranges (x1 may pass Nx: wraps)
  std::vector<int> need_, wrap_rows_, mine_[3][2], asked_[3][2];
  std::vector<std::vector<int>> xmine_, xasked_;
  std::vector<double> qbuf_[2];
  void need_box(const int lo[3], const int hi[3]);
  void ask_face(int d, double offset);
  void ask_x();
  void face_needed(int d, double offset, double jump);
  void x_rows_needed();
  void x_rows();
  void x_rows_reduce();
  void face(int d, double offset, double jump);
  void face_reduce(int d, double offset);
  void x_wrap();
  void x_wrap_reduce();
  void box_ranges(int d, int lo[3], int hi[3], int side, bool halo) const;
};

// A coupled fix that reads the velocity field only at the stencils of its points: before each
// refresh the fluid asks it for them (need_points, which calls field.need for each point of
// the fluid `fluid`, a fix bloodlb/fluid, and ignores other fluids), then fills only those halo
// nodes.
class FieldPoints {
 public:
  virtual ~FieldPoints() = default;
  virtual void need_points(const void *fluid, HaloField &field) = 0;
};

}    // namespace bloodlb
