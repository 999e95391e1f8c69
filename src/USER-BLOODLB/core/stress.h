// Viscous stress of the BGK collision with Guo forcing (lattice units), each node with its own
// relaxation rate: what compute bloodlb/stress adds to the cells' stresslets when the cells'
// interior relaxes with another rate (fix bloodlb/contrast).
//
// From the pre-collision populations f of a node, its rate omega = 1/tau and the force density
// F of the collision (Chapman-Enskog with Guo's source, e.g. Krueger et al. 2017, sec. 6.5):
//   u = (sum_q f_q c_q + F/2) / rho,
//   sigma_ab = -(1 - omega/2) [ sum_q f_q c_qa c_qb - rho cs2 delta_ab - rho u_a u_b
//                               + (u_a F_b + u_b F_a) / 2 ].
// This is rho cs2 (tau - 1/2) (d_a u_b + d_b u_a) to second order with the node's own tau, local
// (no finite difference of u straddling a jump of the viscosity), and exact for a linear
// velocity profile. The post-collision populations alone cannot give it at tau = 1 (their
// non-equilibrium part carries (1 - omega) of it), so the fluid evaluates it where the sweep
// is about to read them: the stored post-collision state pulled through current halos.
#pragma once

#include "d3q19.h"

namespace bloodlb {

class Lattice;
struct Forcing;

// order xx, yy, zz, xy, xz, yz (LAMMPS's pressure order)
void node_viscous_stress(const double (&f)[d3q19::Q], double omega, const double F[3], double sigma[6]);

// Sum of node_viscous_stress over the block's interior nodes for the collision the next
// stream_collide(fc) performs: populations pulled from the stored state (halos must be
// current), each node's rate from fc.phase (omega_in where set) and its force fc.g + fc.field.
void sum_viscous_stress(const Lattice &L, const Forcing &fc, double sum[6]);

}    // namespace bloodlb
