// The fluid lattice distributed over an MPI brick grid: which nodes each rank owns, and the
// halo exchange (plain faces and Lees-Edwards images) between them. Uses MPI, not LAMMPS:
// the fix fills in the decomposition from LAMMPS's processor grid.
#pragma once

#include "bloodlb_comm.h"
#include "lattice.h"
#include "lees_edwards.h"

#include <mpi.h>
#include <vector>

namespace bloodlb {

struct Decomposition {
  int N[3] = {1, 1, 1};    // global nodes per direction
  int P[3] = {1, 1, 1};    // ranks per direction
  int loc[3] = {0, 0, 0};  // this rank's grid coordinates
  std::vector<int> cut[3]; // cut[d][c] .. cut[d][c+1]-1 are the nodes of grid coordinate c
  std::vector<int> rank;   // rank of grid coordinates (i,j,k): rank[(k*P1 + j)*P0 + i]

  int lo(int d) const { return cut[d][loc[d]]; }
  int count(int d) const { return cut[d][loc[d] + 1] - cut[d][loc[d]]; }
  int rank_of(int i, int j, int k) const { return rank[((std::size_t) k * P[1] + j) * P[0] + i]; }
  // node of global index g along d belongs to grid coordinate c when cut[d][c] <= g < cut[d][c+1]
  // built from fractional splits (LAMMPS's xsplit): node centre (g+1/2)/N decides
  static std::vector<int> cuts_from_splits(const double *split, int P, int N);
};

// Wall seconds spent in the parts of DistributedLattice::exchange(), summed over calls (for the
// benchmarks; a few MPI_Wtime calls per step).
struct ExchangeTimes {
  double self = 0.0;      // periodic self-copies (a dimension with one rank)
  double pack = 0.0;      // face and Lees-Edwards messages packed (the boost included)
  double wait = 0.0;      // MPI_Waitall
  double unpack = 0.0;    // received faces and Lees-Edwards rows into the halos
  long calls = 0;
};

class DistributedLattice {
 public:
  DistributedLattice(MPI_Comm comm, const Decomposition &dec, Precision precision = Precision::FP64);

  Lattice &lattice() { return lat_; }
  const Lattice &lattice() const { return lat_; }
  const Decomposition &decomposition() const { return dec_; }

  // Fill every halo. offset: x offset of the upper y image in lattice units; U: its x velocity
  // in lattice units. With offset = U = 0 this is a plain periodic exchange. force: the forcing
  // of the sweep that made the stored populations, for the node velocity of the boost.
  void exchange(double offset, double U, const Forcing *force);

  // Collect an interior per-node array (layout [k][j][i] local, ncomp values per node,
  // component-major) into the global [c][k][j][i] array on rank 0.
  void gather(const double *local, int ncomp, std::vector<double> &global) const;
  // The reverse: every rank holds the global array (e.g. a restart buffer) and takes its block.
  void scatter_from_global(const double *global, int ncomp, double *local) const;

  const ExchangeTimes &times() const { return times_; }
  void reset_times() { times_ = ExchangeTimes(); }

 private:
  MPI_Comm comm_;
  Decomposition dec_;
  Lattice lat_;
  int me_;
  ExchangeTimes times_;
  std::vector<double> face_send_[3][2], face_recv_[3][2], row_;    // [dim][low/high side]
  std::vector<std::vector<double>> lerecv_bottom_, lerecv_top_, lesend_bottom_, lesend_top_;

  void exchange_dim(int d);
  // the face messages of dim d posted in ex, and, after ex.wait(), into the halos
  void post_faces(int d, NeighbourExchange &ex);
  void unpack_faces(int d);
  // with_x: the x faces go in the same round and the images fill their x halo columns
  void exchange_y_lees_edwards(double offset, double U, const Forcing *force, bool with_x);
};

}    // namespace bloodlb
