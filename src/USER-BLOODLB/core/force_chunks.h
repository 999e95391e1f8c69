// The per-node force of coupled particles in the sweep's sparse form (ForceChunks, lattice.h):
// only the x chunks their spread forces reached hold values, so clearing, converting and
// applying them cost what the particles touched, not the lattice. A step's force is built by
// marking the runs of nodes that may hold force, committing, then setting those nodes.
#pragma once

#include "lattice.h"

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
  std::size_t chunks_ = 0;
  bool committed_ = false;
  const double *slot(int i, int j, int k) const;    // x component of a node in a chunk, or nullptr
};

}    // namespace bloodlb
