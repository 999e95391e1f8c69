// The per-node force of coupled particles in the sweep's sparse form (ForceChunks, lattice.h):
// only the x chunks their spread forces reached hold values, so clearing, converting and
// applying them cost what the particles touched, not the lattice. A step's force is built by
// marking the runs of nodes that may hold force, committing, then setting those nodes.
#pragma once

#include "lattice.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bloodlb {

class ChunkedForce {
 public:
  // an interior of nx x ny x nz nodes (Lattice::n()), no force anywhere
  void reset(int nx, int ny, int nz);
  int n(int d) const { return n_[d]; }

  // Drop the force: cost proportional to the rows marked since the last clear.
  void clear();
  // Nodes i0 <= i < i1 of row (j,k) may hold force (any overlap, any order); before commit().
  void mark(int i0, int i1, int j, int k);
  // Lays out the marked chunks, all zero; then set() may write any node of a marked run.
  void commit();
  void set(int i, int j, int k, const double f[3]);
  // The whole build (clear, mark, commit, set) from a three-component field where node (i,j,k)
  // is at origin[3 * (i + j * sy + k * sz) + c]: the nodes of the runs (i0, i1, j, k), i offset
  // by -xshift, that hold a non-zero force get it times `scale`, and only their chunks are
  // made: the same chunks and values as marking and setting each such node. The runs' nodes
  // are zeroed as they are read (the caller's clear of them then costs nothing: the lines are
  // here now, and would be in memory only after the sweep). One pass over the runs' field
  // lines, prefetched ahead, and one over the nodes found; runs may overlap.
  void build(double *origin, std::ptrdiff_t sy, std::ptrdiff_t sz, const std::vector<int> &runs, int xshift,
             double scale);
  // the force at a node (0 outside the chunks), after commit()
  double get(int d, int i, int j, int k) const;
  bool empty() const { return chunks_ == 0; }
  std::size_t chunks() const { return chunks_; }
  // for the sweep: mask nullptr when empty (no per-node force)
  ForceChunks view() const;

 private:
  int n_[3] = {0, 0, 0};
  int W_ = 1, words_ = 0;
  std::vector<std::uint64_t> mask_;
  std::vector<std::size_t> start_;
  std::vector<double> value_;
  std::vector<std::size_t> dirty_;    // rows marked since the last clear
  std::vector<unsigned char> row_dirty_;    // per row: in dirty_
  struct Found {
    std::uint32_t row;
    int i;
    double f[3];
  };
  std::vector<Found> found_;    // build(): the nodes holding force, scaled
  std::size_t chunks_ = 0;
  bool committed_ = false;
  const double *slot(int i, int j, int k) const;    // x component of a node in a chunk, or nullptr
};

}    // namespace bloodlb
