// Triangulated red-blood-cell membrane: a frequency-n geodesic icosphere mapped onto the
// Evans-Fung biconcave shape, with the topology the membrane styles need. Plain arrays, no
// dependencies: the LAMMPS styles and the mesh tool (tools/mesh) share it.
#pragma once

#include <vector>

namespace bloodlb {
namespace mesh {

// Index conventions (0-based):
//  tri[3t..3t+2]      counter-clockwise seen from outside (outward normal, positive volume);
//  edge[2e..2e+1]     (a, b) with a < b, sorted lexicographically;
//  dihedral[4e..4e+3] (i, j, k, l) for edge e = (j, k): triangles (i,j,k) and (k,j,l), the
//                     convention of membrane::bending. Dihedral e belongs to edge e.
struct TriMesh {
  std::vector<double> x;    // 3 per vertex
  std::vector<int> tri;
  std::vector<int> edge;
  std::vector<int> dihedral;

  int nv() const { return (int) x.size() / 3; }
  int nt() const { return (int) tri.size() / 3; }
  int ne() const { return (int) edge.size() / 2; }
  const double *pos(int v) const { return &x[3 * v]; }
};

// Frequency-n geodesic sphere (each icosahedron edge cut into n): 10 n^2 + 2 vertices on the
// unit sphere, 20 n^2 triangles. An icosahedron vertex sits on each pole, so the mesh has the
// z axis as a five-fold axis and the biconcave dimples are centred on vertices. n >= 1.
TriMesh icosphere(int n);
// Frequency whose vertex count 10 n^2 + 2 is nearest to nv.
int frequency_for_vertices(int nv);

// Edges and dihedrals from the triangles. Throws std::runtime_error unless the triangles form
// a closed, consistently oriented 2-manifold (every edge in exactly two triangles, traversed
// once in each direction).
void build_topology(TriMesh &m);

// Evans & Fung (1972) biconcave disc: with r = R0 sin(eta), the half-thickness is
// z = (R0/2) cos(eta) [C0 + C2 sin^2(eta) + C4 sin^4(eta)].
struct EvansFung {
  double R0 = 3.91;
  double C0 = 0.207161, C2 = 2.002558, C4 = -1.122762;

  // meridian point at eta in [0, pi] (eta = 0 top pole, pi/2 rim, pi bottom pole)
  void meridian(double eta, double &r, double &z) const;
  void meridian_tangent(double eta, double &dr, double &dz) const;
  // area and volume of the smooth surface by quadrature (tests, reports)
  void area_volume(double &area, double &volume) const;
  // maximum thickness (at the rim of the dimple) and its radius
  void max_thickness(double &thickness, double &radius) const;
  double centre_thickness() const { return R0 * C0; }
};

// Map unit-sphere points onto the biconcave surface: the polar angle from the z axis becomes
// eta, the azimuth is kept: (X, Y, Z) -> (R0 X, R0 Y, (R0/2) Z [C0 + C2 s^2 + C4 s^4]),
// s^2 = X^2 + Y^2. The map is a smooth bijection with z of the sign of Z, so outward
// orientation is kept.
void map_biconcave(TriMesh &m, const EvansFung &ef);
// Closest point of the biconcave surface to p (overwritten).
void project_biconcave(const EvansFung &ef, double p[3]);
// Tangential relaxation: each sweep moves every vertex along the tangential part of the net
// force of unit springs on its edges (rest length: the current mean edge length), scaled by
// `step` (stable below ~0.3), then back onto the surface. It evens out the edge lengths the
// biconcave map squeezes near the rim; the topology is unchanged.
void smooth_biconcave(TriMesh &m, const EvansFung &ef, int sweeps, double step = 0.25);

// Any number of vertices, no preferred axis: nv points spread over the biconcave surface and
// triangulated (the alternative to icosphere + map_biconcave + smooth_biconcave).
//  1. start: a Fibonacci lattice on the surface of revolution (point k at the height that
//     encloses the area fraction (k + 1/2)/nv, turned by the golden angle from point k-1);
//  2. relax: `iterations` gradient steps of a Coulomb-like repulsion (force (a/r - a/r_c)/r,
//     a the hexagonal spacing for the surface's area, r_c = 3a) between points whose surface
//     normals are less than 90 degrees apart (so the two faces of the thin dimple do not push
//     each other), each step tangential and projected back, with decaying random kicks
//     (fixed seed) in the first half to anneal lattice defects;
//  3. triangulate: the convex hull of the points' preimages on the unit sphere (inverse of
//     map_biconcave) is a closed, outward triangulation; edge flips then make it Delaunay on
//     the biconcave surface itself (every edge's two opposite angles sum to <= pi).
// Deterministic for a given seed; other seeds give other, equally good meshes (for ensembles
// of discretisations). Throws std::invalid_argument for nv < 12.
TriMesh spread_biconcave(int nv, const EvansFung &ef, int iterations = 4000, unsigned seed = 1);
// Triangles (outward, counter-clockwise) of the convex hull of points on the unit sphere
// (3 per point). Every point must be a hull vertex; throws std::runtime_error otherwise.
std::vector<int> sphere_hull(const std::vector<double> &u);
// Flip edges until the triangulation is Delaunay on the surface (opposite angles of every
// edge sum to <= pi + tol), never creating an edge that exists. Returns the number of flips;
// m's edges and dihedrals are rebuilt.
int delaunay_flips(TriMesh &m, double tol = 1e-12);
// Euclidean outward unit normal of the biconcave surface at meridian angle eta, azimuth phi.
void biconcave_normal(const EvansFung &ef, double eta, double phi, double n[3]);

void scale_mesh(TriMesh &m, double s);

struct MeshStats {
  double area = 0, volume = 0;
  double edge_mean = 0, edge_min = 0, edge_max = 0, edge_std = 0;
  double z_min = 0, z_max = 0;
};
MeshStats mesh_stats(const TriMesh &m);

// Rest values in the order of the molecule file's sections.
std::vector<double> edge_lengths(const TriMesh &m);
std::vector<double> triangle_areas(const TriMesh &m);
std::vector<double> dihedral_angles(const TriMesh &m);    // membrane::dihedral_theta

}    // namespace mesh
}    // namespace bloodlb
