// The fluid lattice distributed over an MPI brick grid: which nodes each rank owns, and the
// halo exchange (plain faces and Lees-Edwards images) between them. Uses MPI, not LAMMPS:
// the fix fills in the decomposition from LAMMPS's processor grid.
#pragma once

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

class DistributedLattice {
 public:
  DistributedLattice(MPI_Comm comm, const Decomposition &dec);

  Lattice &lattice() { return lat_; }
  const Lattice &lattice() const { return lat_; }
  const Decomposition &decomposition() const { return dec_; }

  // Fill every halo. offset: x offset of the upper y image in lattice units; U: its x velocity
  // in lattice units. With offset = U = 0 this is a plain periodic exchange. force: the forcing
  // of the sweep that made the stored populations, for the node velocity of the boost.
  void exchange(double offset, double U, const Forcing *force);

  // Velocity field for particle coupling, with H halo layers in y and z and the full periodic x
  // extent (requires one rank along x): u[((c*(nz+2H) + k+H)*(ny+2H) + j+H)*Nx + gx].
  // Interior from the stored populations, u = (J - F/2)/rho * uscale, with F the uniform force
  // g (lattice units); y halos across the sheared boundary are the offset, sliding images.
  // field (optional, lattice layout) is the per-node force of the last sweep, also halved out.
  void velocity_field(AlignedVector &u, int H, double offset, double U_lattice, const double g[3],
                      double uscale, const double *const field[3] = nullptr) const;
  // The cheap way to the same field: velocity_output() sizes u and returns where the next sweep
  // (Lattice::stream_collide) writes the interior velocities, bitwise those velocity_field would
  // compute; velocity_halo() then fills only the halo layers.
  bloodlb::VelocityOut velocity_output(AlignedVector &u, int H, double uscale) const;
  void velocity_halo(AlignedVector &u, int H, double offset, double U_lattice, double uscale) const;

  // Point forces spread into an array of velocity_field's layout (halos included) are summed
  // into the interior nodes of their owners: the exact adjoint of velocity_field's halo fill
  // (same Lees-Edwards image shift, no velocity jump), so the total is conserved to round-off.
  // Halo entries are left undefined.
  void reduce_halo_field(std::vector<double> &F, int H, double offset) const;

  // Collect an interior per-node array (layout [k][j][i] local, ncomp values per node,
  // component-major) into the global [c][k][j][i] array on rank 0.
  void gather(const double *local, int ncomp, std::vector<double> &global) const;
  // The reverse: every rank holds the global array (e.g. a restart buffer) and takes its block.
  void scatter_from_global(const double *global, int ncomp, double *local) const;

 private:
  MPI_Comm comm_;
  Decomposition dec_;
  Lattice lat_;
  int me_;
  std::vector<double> sendlo_, sendhi_, recvlo_, recvhi_, row_;
  std::vector<std::vector<double>> lerecv_bottom_, lerecv_top_, lesend_bottom_, lesend_top_;
  std::vector<MPI_Request> reqs_;
  mutable std::vector<double> vbuf_[4];    // velocity halo messages, kept between steps

  void exchange_dim(int d);
  void exchange_y_lees_edwards(double offset, double U, const Forcing *force);
};

}    // namespace bloodlb
