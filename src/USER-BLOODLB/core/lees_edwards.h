// Lees-Edwards geometry for the lattice: the y-periodic images of the fluid are offset in x by
// the box tilt and slide with the tilt rate. Populations crossing y = 0 / y = L are boosted by
// the velocity jump at their node and then interpolated to the sub-lattice offset.
//
// Conventions (lattice units, global x index gx of a node at x = gx + 1/2):
//  - bottom halo (y = -1) holds the image of the top layer at x + offset, moving with -U;
//    it supplies the populations with c_y = +1.
//  - top halo (y = ny) holds the image of the bottom layer at x - offset, moving with +U;
//    it supplies the populations with c_y = -1.
#pragma once

#include "lattice.h"

#include <cstddef>
#include <vector>

namespace bloodlb {

struct LeShift {
  int n;       // whole lattice spacings, 0 <= n < Nx
  double s;    // fraction, 0 <= s < 1
};
// offset (lattice units, any real) modulo the periodic length Nx
LeShift le_shift(double offset, int nx_global);

// Galilean boost by V along x of the five populations with c_y = sign at one node (out[5], in the
// order of d3q19::crossing(1, sign)). The change is the difference of equilibria at the node's
// density and velocity, plus an exchange between the c_x = +1 and c_x = -1 members so that the
// x momentum carried over changes by exactly V times the mass carried over: the Lees-Edwards
// conservation law then holds to round-off on the lattice. The node's velocity is
// (J* - F/2)/rho, F the force (lattice units) of the collision that made f; nullptr: no force.
void le_boost(const double f[d3q19::Q], int sign, double V, double out[5], const double *F = nullptr);

// Pack boosted crossing populations of a boundary layer, local x range [i0,i1), all z, in the
// order [k][i][5]. side 1: top layer (j = ny-1), c_y = +1 (goes to the bottom image);
// side 0: bottom layer (j = 0), c_y = -1 (goes to the top image). force: the forcing of the
// sweep that made the stored populations (uniform and per-node force; omega unused), nullptr
// for none.
void le_pack(const Lattice &lat, int side, double V, int i0, int i1, double *out, const Forcing *force);

// Fill a y halo from a global row of boosted populations, row[(k*Nx + gx)*5 + a], for the local
// x range whose first node has global index gx0. side 0: bottom halo, side 1: top halo.
// x_halo: also the halo's x halo columns (local x = -1 and nx; needs the row one node further on
// each side); the default is the lattice's x_wrap(). A node's value depends on its global x only.
void le_unpack(Lattice &lat, int side, const double *row, int nx_global, int gx0, LeShift sh);
void le_unpack(Lattice &lat, int side, const double *row, int nx_global, int gx0, LeShift sh, bool x_halo);

// Global x indices (cyclic, count nx_local+1 starting at the returned value) a block needs from
// the opposite boundary layer for the given side of its halo.
int le_source_start(int side, int gx0, LeShift sh, int nx_global);

// Single block holding the whole periodic domain: fill all halos, with a Lees-Edwards image in y.
// force: as for le_pack.
void exchange_periodic_le(Lattice &lat, double offset, double U, std::vector<double> &scratch,
                          const Forcing *force = nullptr);

}    // namespace bloodlb
