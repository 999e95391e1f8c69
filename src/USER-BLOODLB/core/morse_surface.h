// Nanoparticle-membrane repulsion (paper, appendix A): a Morse potential on the distance from a
// point (the NP centre) to a triangulated surface. Pure functions, no LAMMPS, no allocation,
// any consistent units.
//
//  - point_triangle: the exact closest point of a triangle to a point (face, edge or vertex
//    region), its distance and the gradient of that distance with respect to the point and the
//    three vertices. The closest point is c = sum_k w_k x_k with barycentric weights w (w_k >= 0,
//    sum 1) and, by the envelope theorem, dd/dp = n and dd/dx_k = -w_k n, n = (p - c)/d. So the
//    four gradients sum to zero and carry no torque (the force pair acts along p - c).
//  - morse_*: the paper's U_M = D_e [exp(-2 beta (r - r0)) - 2 exp(-beta (r - r0))], r <= r0,
//    shifted by +D_e so that it is continuous at the cut (no jump of -D_e to 0):
//    U(r) = D_e (1 - exp(-beta (r - r0)))^2 for r < r0, 0 beyond. Forces are the paper's.
//  - morse_envelope: the Moreau envelope of U with parameter lambda (= dt times the particle's
//    mobility), U_lambda(r) = min_y [U(y) + (y - r)^2 / (2 lambda)]. Its force -dU_lambda/dr =
//    f(y*) = (y* - r)/lambda is the force of a backward-Euler step: an explicit overdamped step
//    with it moves the particle from r exactly to y*, the implicit solution, whatever the
//    stiffness. lambda = 0 gives U itself.
//  - pseudo_normal_sign, signed_closest, winding_number: inside or outside a closed cell (the
//    Morse force pushes along the signed distance's gradient, outwards from either side).
#pragma once

namespace bloodlb {
namespace morse {

// Voronoi region of the triangle (a, b, c) = (x0, x1, x2) holding the closest point
enum Region { FACE = 0, EDGE01, EDGE12, EDGE20, VERTEX0, VERTEX1, VERTEX2 };

struct Closest {
  double d = 0.0;       // distance |p - c|
  double c[3] = {0, 0, 0};    // closest point
  double w[3] = {0, 0, 0};    // barycentric weights of c
  double n[3] = {0, 0, 0};    // unit (p - c)/d; for d == 0 the face normal (x1-x0)x(x2-x0)
  int region = FACE;
};

// Closest point of the triangle (x0, x1, x2) to p (Ericson, Real-Time Collision Detection,
// 5.1.5, with exact barycentric weights). A degenerate (zero-area) triangle is handled as its
// longest edge.
Closest point_triangle(const double p[3], const double x0[3], const double x1[3],
                       const double x2[3]);

// The same in two parts, for searches that discard most triangles by distance: the weights,
// region and closest point c, returning the squared distance (r.d and r.n not set) ...
double point_triangle_sq(const double p[3], const double x0[3], const double x1[3],
                         const double x2[3], Closest &r);
// ... and then d = sqrt(d2) and n: r is then bit for bit point_triangle's
void point_triangle_finish(const double p[3], const double x0[3], const double x1[3],
                           const double x2[3], double d2, Closest &r);
// Both parts for a search with cutoff rc: true, with r bit for bit point_triangle's, when the
// distance is below rc; triangles well beyond it skip the square root (the margin on the
// squares covers their rounding; d itself decides)
inline bool point_triangle_within(const double p[3], const double x0[3], const double x1[3],
                                  const double x2[3], double rc, Closest &r)
{
  const double d2 = point_triangle_sq(p, x0, x1, x2, r);
  if (d2 >= rc * rc * (1.0 + 1e-12)) return false;
  point_triangle_finish(p, x0, x1, x2, d2, r);
  return r.d < rc;
}

// d and its gradients: gp = dd/dp, g[k] = dd/dx_k (gp + g0 + g1 + g2 = 0)
double point_triangle_gradient(const double p[3], const double x0[3], const double x1[3],
                               const double x2[3], double gp[3], double g0[3], double g1[3],
                               double g2[3]);

// ---------------------------------------------------------------------------------------------
// Inside or outside a closed cell. A set of triangles is given as vertex ids, 3 per triangle
// (tri), into an array of vertex positions (pos[v] -> double[3]), every triangle
// counter-clockwise seen from outside.
//
// Sign of the distance (Baerentzen & Aanaes 2005): p is outside iff (p - c) . N >= 0, with c the
// closest point and N the angle-weighted pseudo-normal of the feature c lies on: the face's
// normal, the sum of the two unit normals at an edge, the sum of the unit normals weighted by
// their angles at a vertex. Exact for a closed surface when every triangle sharing that
// feature is in the set (a neighbourhood of c is enough); -1 inside, +1 outside or on it.
double pseudo_normal_sign(const double p[3], const Closest &c, const int closest_tri[3], int nt,
                          const int *tri, const double *const *pos);

struct SignedClosest {
  int t = -1;          // the closest triangle (index into the set; -1 for an empty set)
  Closest c;           // its closest point and unsigned distance c.d; c.n = (p - c) / d
  double sign = 1.0;   // -1 inside, +1 outside
  // signed distance (< 0 inside); its gradient with respect to p is sign * c.n
  double s() const { return sign * c.d; }
};
// The closest of the triangles (the first in the set on ties) with its sign.
SignedClosest signed_closest(const double p[3], int nt, const int *tri, const double *const *pos);

// Generalized winding number of the triangles around p: the sum of their signed solid angles
// (van Oosterom & Strackee 1983) over 4 pi. For a closed outward-oriented surface 1 inside and
// 0 outside (to round-off), whatever its shape; for an open one a smooth indicator. A point on
// the surface gives a value in between (1/2 on a face).
double winding_number(const double p[3], int nt, const int *tri, const double *const *pos);

struct Morse {
  double De = 1.0;      // well depth
  double beta = 1.0;    // inverse width
  double r0 = 1.0;      // cut (the paper's equilibrium distance, a1 + 10 nm)
};

double morse_energy(const Morse &m, double r);       // shifted: 0 at and beyond r0
double morse_force(const Morse &m, double r);        // -dU/dr >= 0 (repulsive) for r < r0
double morse_curvature(const Morse &m, double r);    // d2U/dr2 (> 0 for r <= r0, 0 beyond)

struct Envelope {
  double energy = 0.0;    // U_lambda(r)
  double force = 0.0;     // -dU_lambda/dr = f(y) >= 0
  double y = 0.0;         // the backward-Euler end point, r <= y <= r0 (y = r beyond r0)
  int iterations = 0;
};

// lambda >= 0; lambda = 0 is the plain (explicit) potential
Envelope morse_envelope(const Morse &m, double r, double lambda);

// Cell-cell contact (fix bloodlb/contact): an exponential repulsion of decay length delta and
// energy scale eps on the signed separation s, shifted so that energy and force vanish at the
// cutoff rc: phi(s) = eps [exp(-s/delta) - exp(-rc/delta) (1 + (rc - s)/delta)] for s < rc,
// 0 beyond; contact_force = -dphi/ds = eps/delta (exp(-s/delta) - exp(-rc/delta)) >= 0.
struct Contact {
  double eps = 1.0;
  double delta = 1.0;
  double rc = 1.0;
};
double contact_energy(const Contact &c, double s);
double contact_force(const Contact &c, double s);

}    // namespace morse
}    // namespace bloodlb
