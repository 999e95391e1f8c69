// Inside/outside indicator for the viscosity contrast: for every lattice node of this rank's
// block, the ID of the closed triangulated cell that contains it, or -1. The fluid reads it per
// node to pick the cytoplasm's or the plasma's BGK relaxation time (doc/viscosity_contrast.rst).
//
// Geometry (lattice units u = (p - origin) / dx; node g = (gx, gy, gz), 0 <= g < N):
//   the images of node g are at  u = g + (a Nx + b s, b Ny, c Nz)  for all integers a, b, c,
//   s = le_offset / dx: p and p + (le_offset, Ny dx, 0) are the same point (Lees-Edwards, the
//   LAMMPS xy tilt), p and p + (Nx dx, 0, 0), p + (0, 0, Nz dx) likewise. Vertex positions are
//   given unwrapped per cell (each cell's vertices continuous in space, anywhere); a node is
//   inside a cell when any of its images is. node_image() and nearest_node() are this mapping
//   and its inverse.
//
// Algorithm: scanline ray casting along x, per cell. The rows are the lines u_y = Y, u_z = Z
// (integers) of the cell's unwrapped frame; on the row of image index b = floor(Y / Ny) the
// nodes sit at u_x = m + b s (m integer), so the Lees-Edwards shift is a per-row offset. Each
// triangle is tested against the rows of its (y, z) bounding box; crossings are bucketed by row,
// sorted along x, and the nodes where the crossing number (signed by the triangle's facing) is
// nonzero are inside: the nonzero winding rule, so orientation does not matter and a slightly
// tangled mesh still gives its winding-number interior.
//
// Leak-free by construction: vertex coordinates are rounded once to fixed point (2^-20 lattice
// spacings), so the point-in-projected-triangle test is exact int64 arithmetic (a cell may span
// up to 1020 spacings), and a row through a vertex or along an edge is resolved by a symbolic
// perturbation of the row to (Y + e, Z + e^2): every row then meets a closed mesh in crossings
// whose signs sum to zero, and no node is filled from an unpaired crossing or skipped between a
// pair. Crossings bound half-open intervals [entry, exit) along x, so a node exactly on the
// surface goes one defined way. The result is exact for the rounded mesh (vertices moved by at
// most 2^-21 dx); an open surface throws.
//
// Cost per cell: O(T r + R + W): T triangles, r rows per triangle's (y, z) box (1.3 on average
// for 613 vertices at 8.7 dx), R rows crossing the cell (~ its projected area / dx^2), W node
// writes (clearing the cell's previous runs and writing the new ones: ~ 2 x the cell's volume in
// nodes, in contiguous runs along x). Nothing scales with the lattice: rows outside this rank's block
// are skipped before any triangle test, so blocks split along y or z share the work and blocks
// split along x do not. Measured costs: doc/viscosity_contrast.rst.
//
// Use from the fluid (one Indicator per rank, built with the fluid block's layout so that its
// array is indexed like the populations): each step after the cells move, update() with every
// cell that can reach the block (owned and ghost triangles, complete meshes, unwrapped); then in
// the collision tau(node) = cell()[idx] >= 0 ? tau_inside : tau_outside. Errors are thrown as
// std::invalid_argument; input differs by rank, so the caller reduces a failure flag before
// error->all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace bloodlb {

struct IndicatorGrid {
  int global[3] = {0, 0, 0};         // periodic node counts N
  int lo[3] = {0, 0, 0};             // global index of the block's first node, 0 <= lo
  int n[3] = {0, 0, 0};              // block node counts, lo + n <= N
  double dx = 1.0;                   // node spacing
  double origin[3] = {0, 0, 0};      // position of global node (0,0,0); the fluid: boxlo + dx/2
  double le_offset = 0.0;            // x shift of the +y image (LAMMPS xy), any real
  // Storage of block node (i,j,k) (0-based, block-local): base + i + sy j + sz k. sy = sz = 0
  // means dense (sy = n[0], sz = n[0] n[1]); size 0 means just large enough.
  std::size_t base = 0, sy = 0, sz = 0, size = 0;
};

// The cells as flat arrays: any number of closed meshes sharing one vertex array.
struct CellMeshes {
  const double *x = nullptr;         // 3 per vertex (xyz), unwrapped per cell
  int nv = 0;
  const int *tri = nullptr;          // 3 vertex indices per triangle
  const int *tri_cell = nullptr;     // cell ID (>= 0) of each triangle
  int nt = 0;
};

// Image (a, b, c) of global node g: position p (physical units) per the mapping above.
void node_image(const IndicatorGrid &grid, const int g[3], const int img[3], double p[3]);
// Inverse: the node image nearest to p along y and z, then along x in that row (rows of
// different image index b are shifted in x): node g (0 <= g < N) and image index img.
void nearest_node(const IndicatorGrid &grid, const double p[3], int g[3], int img[3]);

class Indicator {
 public:
  // Throws std::invalid_argument naming the field when the grid is inconsistent.
  explicit Indicator(const IndicatorGrid &grid);

  // Incremental: for each cell in m, clear the nodes of its previous runs that still hold its
  // ID and write its new runs; cells absent from m are cleared and forgotten. Equal to
  // compute(m) when no two cells overlap (overlapping nodes hold one of the IDs).
  void update(const CellMeshes &m);
  // From scratch: every node -1, then all cells.
  void compute(const CellMeshes &m);
  // Forget all cells and clear every node.
  void clear();

  // Optional: an array of grid().size bytes kept equal to (cell() >= 0) by update, compute and
  // clear, written only where runs are cleared or written (the fluid's phase bytes: no pass over
  // the whole block per update). Taken as all outside (0) now, as cell() is at construction;
  // attach before the first update. nullptr detaches.
  void attach_phase(unsigned char *phase) { phase_ = phase; }

  // The Lees-Edwards offset changes with the box tilt; runs already written stay valid.
  void set_le_offset(double offset) { grid_.le_offset = offset; }

  const IndicatorGrid &grid() const { return grid_; }
  const int *cell() const { return cell_.data(); }    // grid().size entries, -1 = outside
  std::size_t index(int i, int j, int k) const
  {
    return grid_.base + (std::size_t) i + grid_.sy * (std::size_t) j + grid_.sz * (std::size_t) k;
  }
  int cell_at(int i, int j, int k) const { return cell_[index(i, j, k)]; }
  // Nodes of this block inside cell id (0 if unknown): with dx^3, its flagged volume here;
  // summed over ranks, the leak check against the cell's mesh volume.
  long count(int id) const;
  int ncells() const { return (int) cells_.size(); }

 private:
  struct Run {
    std::size_t start;
    int len;
  };
  struct Crossing {
    double x;    // fixed-point units along the row
    int row;
    int sign;    // +1 entering (facing -x), -1 leaving
  };
  struct CellState {
    std::vector<Run> runs;
    std::vector<int> tris;    // this update's triangles
    long count = 0;
    bool seen = false;
  };

  IndicatorGrid grid_;
  std::vector<int> cell_;
  unsigned char *phase_ = nullptr;
  std::unordered_map<int, CellState> cells_;
  // scratch kept between updates
  std::vector<int64_t> P_;    // vertices in fixed point (2^-20 lattice spacings)
  std::vector<Crossing> cross_, sorted_;
  std::vector<int> rowcount_, cursor_;
  std::vector<int> yrow_, zrow_;    // per row of the cell frame: block-local j / k, or -1
  std::vector<double> yshift_;      // per y row: fractional Lees-Edwards shift of its nodes
  std::vector<int> yishift_;        // and its whole part

  void collect(const CellMeshes &m);
  void runs_of(int id, const std::vector<int> &tris, const int *tri, std::vector<Run> &runs);
};

}    // namespace bloodlb
