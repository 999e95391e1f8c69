// Point-particle coupling to the lattice: the stencils (2, 3 and 4-point kernels) shared by
// velocity interpolation and force spreading, and the lattice's own self-mobility of a point
// force, which two-way coupling must subtract from a particle's bare mobility (Ahlrichs &
// Duenweg 1999).
// No MPI, no LAMMPS.
#pragma once

#include <cmath>
#include <cstddef>

namespace bloodlb {
class Lattice;
struct Forcing;
namespace coupling {

// Immersed-boundary kernels phi(r), r in node spacings, of 2, 3 or 4 nodes per axis:
//   TRILINEAR  1 - |r|                                            (2 nodes)
//   ROMA3      Roma, Peskin & Berger (1999)                       (3 nodes)
//   PESKIN4    Peskin (2002), the 4-point kernel with sum phi^2 = 3/8
//   COSINE4    (1 + cos(pi r / 2)) / 4                            (4 nodes)
// All sum to one over the nodes (partition of unity); TRILINEAR, ROMA3 and PESKIN4 also have a
// zero first moment, so they interpolate linear fields exactly; PESKIN4 and COSINE4 sum to 1/2
// over even and odd nodes separately (no checkerboard), and ROMA3, PESKIN4, COSINE4 have a
// constant sum of squares (1/2, 3/8, 3/8), so that the self-interaction of a point hardly
// depends on where it sits in the cell.
enum class Kernel { TRILINEAR, ROMA3, PESKIN4, COSINE4 };
int kernel_width(Kernel k);       // nodes per axis
double kernel_phi(Kernel k, double r);
// Halo layers a field needs for points up to one node spacing beyond a sub-domain (atoms stray
// up to half the neighbour skin, which the fixes keep within 2 spacings).
int kernel_halo(Kernel k);

// The nodes along each axis around a point and their weights, product weights in 3d.
struct AxisStencil {
  int lo[3];          // first node along each axis
  int n;              // nodes per axis (kernel_width)
  double w[3][4];     // w[d][a]: weight of node lo[d] + a along d
};
AxisStencil axis_stencil(Kernel k, const double s[3]);

// Interpolation and spreading over a field of three components stored together per node:
// node (i,j,k) of the stencil (i = lo[0] + a, ...) at u[3 * (i + j * sy + k * sz) + c] relative
// to `origin` (sy, sz counted in nodes). Spreading adds w f to the same entries: it is the
// exact adjoint of interpolation, and the weights sum to one, so sum(spread) = f.
void interpolate(const AxisStencil &st, const double *origin, std::ptrdiff_t sy, std::ptrdiff_t sz,
                 double u[3]);
void spread(const AxisStencil &st, double *origin, std::ptrdiff_t sy, std::ptrdiff_t sz, const double f[3]);

// The velocity the sweep's VelocityOut holds (lattice.h), computed after the sweep at the nodes of
// runs (i0, i1, j, k) only, i offset by -xshift into the lattice's interior: from the stored
// populations and the force of the sweep `fc` that made them (node_force), the same bits. Node
// (i,j,k) goes to origin[3 * (i + j * sy + k * sz) + c] (i not offset). For points that need a
// few nodes, instead of the sweep writing every node; runs may overlap (a node is then made twice).
void velocity_at_runs(const Lattice &lat, const Forcing &fc, const int *runs, std::size_t nruns, int xshift,
                      double scale, double *origin, std::ptrdiff_t sy, std::ptrdiff_t sz);

// Steady response of a BGK D3Q19 fluid (Guo forcing, relaxation time tau, lattice units
// dx = dt = rho = 1) in a periodic cube of side L to a point force spread with a kernel and read
// back with it, the net force balanced by a uniform body force.
struct PointMobility {
  double mean = 0.0;       // averaged over positions in the cell (what a moving particle sees)
  double at_node = 0.0;    // particle on a node
  double at_centre = 0.0;  // particle at a cell centre
  int steps = 0;           // steps to the steady state
};
// Throws std::runtime_error if the response has not settled to tol within max_steps.
PointMobility point_mobility(double tau, int L, double tol = 1e-9, int max_steps = 400000,
                            Kernel kernel = Kernel::TRILINEAR);

// Hasimoto (1959): the mobility of a point force in a periodic cube of side L, with the net force
// balanced by a uniform pressure gradient, is lower than in an unbounded fluid by this much.
inline double hasimoto_mobility_shift(double eta, double L) { return 2.837297 / (6.0 * M_PI * eta * L); }

// g of the unbounded self-mobility 1/(g eta dx) from point_mobility in a cube of side L
// (lattice units): g = 1 / (eta (mean + hasimoto_mobility_shift)).
double friction_g(double tau, int L = 24, Kernel kernel = Kernel::TRILINEAR);

}    // namespace coupling
}    // namespace bloodlb
