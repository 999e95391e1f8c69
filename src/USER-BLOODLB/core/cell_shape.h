// Per-cell shape and motion observables of a triangulated membrane (compute bloodlb/cell):
// moments of the vertices and of the enclosed solid about the cell's centre, and what follows
// from them: the equivalent ellipsoid, the Taylor deformation index and inclination in the shear
// (xy) plane, the rigid-body rotation rate, area and volume. No dependencies, plain doubles.
#pragma once

namespace bloodlb {
namespace cell_shape {

// Sums over one cell, positions r and velocities u relative to its centre and centre velocity.
// Only doubles, in this order, so that an array of them reduces over ranks with one MPI_SUM.
struct Moments {
  double mass = 0.0;
  double rr[6] = {0, 0, 0, 0, 0, 0};     // sum m r_i r_j: xx yy zz xy xz yz
  double ang[3] = {0, 0, 0};             // sum m r x u (angular momentum about the centre)
  double area = 0.0, volume = 0.0;       // of the triangles (volume signed: outward > 0)
  double solid[6] = {0, 0, 0, 0, 0, 0};  // integral of r_i r_j over the enclosed solid
  double nvertex = 0.0;

  void add_vertex(double m, const double r[3], const double u[3]);
  // one triangle, counter-clockwise seen from outside, vertices relative to the centre
  void add_triangle(const double p0[3], const double p1[3], const double p2[3]);
};
constexpr int MOMENTS_DOUBLES = 19;

// Which second moments give the equivalent ellipsoid
enum class ShapeFrom { VERTICES, VOLUME };

struct Shape {
  double axes[3];       // semi-axes of the equivalent ellipsoid, largest first
  double L, B;          // its semi-axes in the xy plane (L >= B), from the xy block
  double D;             // Taylor deformation index (L - B) / (L + B)
  double inclination;   // angle of the L axis to x in the xy plane, radians in (-pi/2, pi/2];
                        // 0 for a round section (L - B below 1e-12 L)
};

// Vertices: the ellipsoid whose surface, sampled like an affine image of a uniform sphere
// mesh, has the same second moments: <r r^T> = diag(a^2) / 3. Volume: the solid ellipsoid with
// the same second moments per volume: integral r r^T dV / V = diag(a^2) / 5.
Shape shape(const Moments &m, ShapeFrom from);

// Rigid-body fit: omega = I^-1 ang, I = sum m (r^2 1 - r r^T); exact for any rigid rotation.
// false (omega zero) if I is singular (fewer than three non-collinear vertices).
bool rotation_rate(const Moments &m, double omega[3]);

// Eigenvalues (descending) and unit eigenvectors (columns of vec, row-major vec[3*i+k] =
// component i of vector k) of the symmetric matrix s = (xx yy zz xy xz yz), by Jacobi sweeps.
void symmetric_eigen(const double s[6], double lam[3], double vec[9]);

// Area and signed volume of a closed triangulation (x: 3 per vertex, tri: 3 per triangle,
// counter-clockwise seen from outside), about the vertices' mean.
void area_volume(const double *x, int nv, const int *tri, int nt, double &area, double &volume);

}    // namespace cell_shape
}    // namespace bloodlb
