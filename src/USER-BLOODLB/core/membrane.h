// Spectrin-link membrane mechanics of a red blood cell (Fedosov, Caswell & Karniadakis 2010,
// Biophys. J. 98:2215): bonds (WLC + POW), local and global area, volume and bending, as pure
// per-element functions the LAMMPS styles call. No LAMMPS, no allocation, any consistent units.
//
// Conventions shared by every function here:
//  - positions are double[3]; forces are written (=), never accumulated, so a style adds them
//    to its own arrays in whatever order its reduction needs;
//  - a triangle (1,2,3) is counter-clockwise seen from outside the cell, so (x2-x1) x (x3-x1)
//    points outwards and the signed volume sum below is positive;
//  - a dihedral (i,j,k,l) is the pair of triangles (i,j,k) and (k,j,l) sharing the edge j-k
//    (both outward oriented). Its angle theta is the signed angle between the two outward
//    normals: 0 for a flat pair, > 0 where the surface is convex (every edge of a sphere-like
//    mesh has theta ~ a/(sqrt(3) R) > 0), < 0 where it is concave (the biconcave dimple).
//    In the IUPAC/LAMMPS dihedral convention (trans = 180 deg) of the chain i-j-k-l,
//    theta = phi - 180 deg (wrapped into (-180, 180]), so cos(theta) = -cos(phi).
#pragma once

#include "vec3.h"

#include <cmath>

namespace bloodlb {
namespace membrane {

// ---------------------------------------------------------------------------------------------
// Bond: worm-like chain plus repulsive power law, x = l / l_max
//   U_wlc = kBT l_max / (4p) (3x^2 - 2x^3) / (1 - x)
//   U_pow = k_p / ((m-1) l^(m-1))          (m = 1: U_pow = -k_p ln l)
// The WLC energy diverges at x = 1: every function below requires 0 < l < l_max
// (wlc_pow_in_range); the bond style must stop the run otherwise.
struct WlcPow {
  double l_max = 1.0;
  double p = 1.0;      // persistence length
  double kBT = 1.0;
  double k_p = 0.0;    // POW strength
  double m = 2.0;      // POW exponent
};

inline bool wlc_pow_in_range(const WlcPow &b, double l) { return l > 0.0 && l < b.l_max; }
// l^m, by multiplication for m = 1, 2, 3, 4
double power(double l, double m);
double wlc_pow_energy(const WlcPow &b, double l);
// -dU/dl: positive pushes the two ends apart
double wlc_pow_force(const WlcPow &b, double l);
// d2U/dl2 (the linear spring constant about l)
double wlc_pow_stiffness(const WlcPow &b, double l);
// One bond between xi and xj: forces on both ends (fi = -fj), returns the energy.
double wlc_pow_bond(const WlcPow &b, const double xi[3], const double xj[3], double fi[3],
                    double fj[3]);

// ---------------------------------------------------------------------------------------------
// Triangle geometry
double triangle_area(const double x1[3], const double x2[3], const double x3[3]);
// Area and its gradient dA/dx_n. Zero gradient for a degenerate (zero-area) triangle.
double triangle_area_gradient(const double x1[3], const double x2[3], const double x3[3],
                              double g1[3], double g2[3], double g3[3]);
// The same in two parts, for a pass that needs the area before the gradient (fix bloodlb/cell:
// the totals are reduced over ranks in between): the normal n = (x2 - x1) x (x3 - x1), returning
// |n| = twice the area; then the gradient from n and |n|. Bit for bit triangle_area_gradient.
// Inline, so that n stays in registers between the two (out of line, its stores and reloads
// made fix bloodlb/cell's pass slower than one call doing both).
inline double triangle_normal(const double x1[3], const double x2[3], const double x3[3], double n[3])
{
  double a[3], b[3];
  vec3::sub(x2, x1, a);
  vec3::sub(x3, x1, b);
  vec3::cross(a, b, n);
  return std::sqrt(vec3::dot(n, n));
}
inline void area_gradient_from_normal(const double n[3], double nn, const double x1[3], const double x2[3],
                                      const double x3[3], double g1[3], double g2[3], double g3[3])
{
  if (nn == 0.0) {
    for (int d = 0; d < 3; ++d) g1[d] = g2[d] = g3[d] = 0.0;
    return;
  }
  // dA/dx_v = (1/2) nhat x (edge opposite v, taken counter-clockwise)
  double u[3], e[3];
  vec3::scale(0.5 / nn, n, u);
  vec3::sub(x3, x2, e);
  vec3::cross(u, e, g1);
  vec3::sub(x1, x3, e);
  vec3::cross(u, e, g2);
  vec3::sub(x2, x1, e);
  vec3::cross(u, e, g3);
}
// Signed volume of the tetrahedron (origin, x1, x2, x3): x1 . (x2 x x3) / 6. Summed over a
// closed outward-oriented mesh it is the enclosed volume, whatever the origin, provided every
// triangle of the cell (on every rank, for the volume and for its forces) uses the same one.
// Pass positions relative to a common point near the cell (e.g. its centre from the previous
// step, unwrapped): with absolute positions far from the origin the sum cancels badly.
double triangle_volume(const double x1[3], const double x2[3], const double x3[3]);
void triangle_volume_gradient(const double x1[3], const double x2[3], const double x3[3],
                              double g1[3], double g2[3], double g3[3]);

// Local area: U = k_d (A - A0)^2 / (2 A0) for one triangle at area A, and its dU/dA.
inline double local_area_energy(double k_d, double A0, double A)
{
  const double dA = A - A0;
  return 0.5 * k_d * dA * dA / A0;
}
inline double local_area_dU_dA(double k_d, double A0, double A) { return k_d * (A - A0) / A0; }
// The same term's energy and forces on the triangle's vertices.
double local_area(double k_d, double A0, const double x1[3], const double x2[3],
                  const double x3[3], double f1[3], double f2[3], double f3[3]);

// ---------------------------------------------------------------------------------------------
// Global area and volume of a cell: U = k_a (A - A0)^2 / (2 A0) + k_v (V - V0)^2 / (2 V0).
// Two passes, so a fix can reduce A and V over ranks in between:
//   1. accumulate_area_volume over the cell's triangles (each rank its own, then sum);
//   2. area_volume_coeff from the totals, then area_volume_forces for each triangle.
struct AreaVolume {
  double area = 0.0;
  double volume = 0.0;
};
struct AreaVolumeModel {
  double k_a = 0.0, A0 = 1.0;
  double k_v = 0.0, V0 = 1.0;
};
struct AreaVolumeCoeff {
  double dU_dA = 0.0;
  double dU_dV = 0.0;
};

void accumulate_area_volume(const double x1[3], const double x2[3], const double x3[3],
                            AreaVolume &acc);
double area_volume_energy(const AreaVolumeModel &mdl, const AreaVolume &total);
AreaVolumeCoeff area_volume_coeff(const AreaVolumeModel &mdl, const AreaVolume &total);
// This triangle's share of -(dU/dA) dA/dx - (dU/dV) dV/dx.
void area_volume_forces(const AreaVolumeCoeff &c, const double x1[3], const double x2[3],
                        const double x3[3], double f1[3], double f2[3], double f3[3]);
// The same from the triangle's normal and |n| (triangle_normal), with dU_dA_local added to the
// cell's dU/dA: the local area term of the same triangle, k_d (A - A0_t) / A0_t, in one
// gradient (dU_dA_local = 0 gives area_volume_forces bit for bit).
inline void area_volume_forces_n(const AreaVolumeCoeff &c, double dU_dA_local, const double n[3], double nn,
                                 const double x1[3], const double x2[3], const double x3[3], double f1[3],
                                 double f2[3], double f3[3])
{
  double a1[3], a2[3], a3[3], v1[3], v2[3], v3[3];
  area_gradient_from_normal(n, nn, x1, x2, x3, a1, a2, a3);
  triangle_volume_gradient(x1, x2, x3, v1, v2, v3);
  const double dA = c.dU_dA + dU_dA_local;
  for (int d = 0; d < 3; ++d) {
    f1[d] = -dA * a1[d] - c.dU_dV * v1[d];
    f2[d] = -dA * a2[d] - c.dU_dV * v2[d];
    f3[d] = -dA * a3[d] - c.dU_dV * v3[d];
  }
}

// ---------------------------------------------------------------------------------------------
// Bending over the edge j-k shared by triangles (i,j,k) and (k,j,l), with d = theta - theta0:
//   cosine (Fedosov):  U = k_b [1 - cos d]
//   tangent:           U = 2 k_b tan^2(d/2) = 2 k_b (1 - cos d) / (1 + cos d)
// Both are k_b d^2 / 2 + O(d^4), so they have the same Helfrich limit (bending_kb); the
// cosine's restoring torque k_b sin d peaks at d = 90 degrees and vanishes at 180, so an edge
// creased past 90 degrees folds over freely, while the tangent's, 4 k_b sin d / (1 + cos d)^2,
// grows without bound towards a fold (doc/dihedral_bloodlb_bending.rst).
enum class BendingLaw { cosine = 0, tangent = 1 };
double dihedral_theta(const double xi[3], const double xj[3], const double xk[3],
                      const double xl[3]);
// theta and its gradient; zero gradient if either triangle is degenerate.
double dihedral_theta_gradient(const double xi[3], const double xj[3], const double xk[3],
                               const double xl[3], double gi[3], double gj[3], double gk[3],
                               double gl[3]);
double bending(double k_b, double theta0, const double xi[3], const double xj[3],
               const double xk[3], const double xl[3], double fi[3], double fj[3],
               double fk[3], double fl[3], BendingLaw law = BendingLaw::cosine);
// The same energy and forces from cos(theta0) and sin(theta0), with theta's cosine and sine
// taken from the normals (no transcendental call): what the style evaluates per dihedral.
double bending_cs(double k_b, double cos0, double sin0, const double xi[3], const double xj[3],
                  const double xk[3], const double xl[3], double fi[3], double fj[3],
                  double fk[3], double fl[3], BendingLaw law = BendingLaw::cosine);
// The law's energy and dU/dd from cos d and sin d.
void bending_law(BendingLaw law, double k_b, double cos_d, double sin_d, double &U, double &dU);
// cos(theta), sin(theta) of a dihedral (1, 0 if degenerate, where dihedral_theta gives 0)
void dihedral_cos_sin(const double xi[3], const double xj[3], const double xk[3],
                      const double xl[3], double &c, double &s);

// ---------------------------------------------------------------------------------------------
// Parameters from physical inputs (Fedosov 2010). Units-agnostic.
struct MembraneInput {
  double mu0 = 0.0;          // target linear shear modulus of the network
  double kBT = 0.0;
  double x0 = 1.0 / 2.2;     // l0 / l_max
  double m = 2.0;            // POW exponent
  double l0 = 0.0;           // the mesh's mean edge length (see mean_edge_length)
  double k_c = 0.0;          // Helfrich bending modulus
  double k_a = 0.0, k_d = 0.0, k_v = 0.0;    // global area, local area, volume constants
};

struct MembraneParams {
  double kBT = 0.0, x0 = 0.0, m = 2.0, l0 = 0.0;
  double l_max = 0.0;        // l0 / x0
  double p = 0.0;            // persistence length giving mu0
  double k_p = 0.0;          // POW strength: zero bond force at l0
  double k_b = 0.0;          // bending_kb(k_c)
  double k_a = 0.0, k_d = 0.0, k_v = 0.0;
  double mu0 = 0.0;          // linear shear modulus
  double K = 0.0;            // area compression modulus 2 mu0 + k_a + k_d
  double Y = 0.0;            // Young's modulus 4 K mu0 / (K + mu0)

  // The bond at the mean rest length l0.
  WlcPow bond() const;
  // Stress-free model: a bond whose own rest length is l0_i keeps x0 (l_max = l0_i / x0) and p,
  // with k_p chosen so its force vanishes at l0_i.
  WlcPow bond_for(double l0_i) const;
};

MembraneParams map_parameters(const MembraneInput &in);
// k_b = 2 k_c / sqrt(3): the bending constant whose discrete energy has the Helfrich energy of
// a gently curved flat triangular sheet (Fedosov 2010). Alone, so that the bending style needs
// none of the bond inputs.
double bending_kb(double k_c);

// k_p giving zero WLC + POW force at l0 = x0 l_max.
double zero_force_kp(double kBT, double p, double l0, double x0, double m);
// Linear shear modulus of a triangular network of these bonds at rest length l0, Fedosov's
//   mu0 = sqrt(3) kBT/(4 p l_max x0) [x0/(2(1-x0)^3) - 1/(4(1-x0)^2) + 1/4]
//         + sqrt(3) k_p (m+1) / (4 l0^(m+1)).
// It equals (sqrt(3)/4)(U'' - U'/l0): the network's modulus (sqrt(3)/4)(U'' + 3 U'/l0) only
// when the bond force vanishes at l0 (zero_force_kp).
double shear_modulus(const WlcPow &b, double l0);
// Mean edge length of a near-uniform triangulation of area A with nv vertices.
double mean_edge_length(double area, int nv);
// Fedosov's uniform spontaneous angle for a sphere-like mesh of nv vertices:
//   cos(theta0) = (sqrt(3)(nv-2) - 5 pi) / (sqrt(3)(nv-2) - 3 pi).
double sphere_theta0(int nv);

}    // namespace membrane
}    // namespace bloodlb
