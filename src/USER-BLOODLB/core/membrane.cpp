#include "membrane.h"
#include "vec3.h"

#include <algorithm>
#include <cmath>

namespace bloodlb {
namespace membrane {

namespace {
using vec3::cross;
using vec3::dot;
using vec3::scale;
using vec3::sub;

// dU_wlc/dl in units of kBT/p: 1/(4(1-x)^2) - 1/4 + x (derived from U_wlc; matches formulas.md)
inline double wlc_shape(double x)
{
  const double y = 1.0 - x;
  return 0.25 / (y * y) - 0.25 + x;
}
// the bracket of Fedosov's shear-modulus WLC term
inline double wlc_shear_shape(double x)
{
  const double y = 1.0 - x;
  return x / (2.0 * y * y * y) - 0.25 / (y * y) + 0.25;
}
}    // namespace

// ---------------------------------------------------------------------------------------------
double power(double l, double m)
{
  // the usual exponents (Fedosov's m = 2) by multiplication: pow is the bond's costliest call
  if (m == 2.0) return l * l;
  if (m == 1.0) return l;
  if (m == 3.0) return l * l * l;
  if (m == 4.0) return (l * l) * (l * l);
  return std::pow(l, m);
}

double wlc_pow_energy(const WlcPow &b, double l)
{
  const double x = l / b.l_max;
  const double uw = b.kBT * b.l_max / (4.0 * b.p) * x * x * (3.0 - 2.0 * x) / (1.0 - x);
  const double up = (b.m == 1.0) ? -b.k_p * std::log(l)
                                 : b.k_p / ((b.m - 1.0) * power(l, b.m - 1.0));
  return uw + up;
}

double wlc_pow_force(const WlcPow &b, double l)
{
  const double x = l / b.l_max;
  return -(b.kBT / b.p) * wlc_shape(x) + b.k_p / power(l, b.m);
}

double wlc_pow_stiffness(const WlcPow &b, double l)
{
  const double y = 1.0 - l / b.l_max;
  return b.kBT / (b.p * b.l_max) * (0.5 / (y * y * y) + 1.0) +
      b.m * b.k_p / power(l, b.m + 1.0);
}

double wlc_pow_bond(const WlcPow &b, const double xi[3], const double xj[3], double fi[3],
                    double fj[3])
{
  double d[3];
  sub(xi, xj, d);
  const double l = std::sqrt(dot(d, d));
  const double s = wlc_pow_force(b, l) / l;    // along (xi - xj) on i
  scale(s, d, fi);
  scale(-s, d, fj);
  return wlc_pow_energy(b, l);
}

// ---------------------------------------------------------------------------------------------
double triangle_area(const double x1[3], const double x2[3], const double x3[3])
{
  double a[3], b[3], n[3];
  sub(x2, x1, a);
  sub(x3, x1, b);
  cross(a, b, n);
  return 0.5 * std::sqrt(dot(n, n));
}

double triangle_area_gradient(const double x1[3], const double x2[3], const double x3[3],
                              double g1[3], double g2[3], double g3[3])
{
  double n[3];
  const double nn = triangle_normal(x1, x2, x3, n);
  area_gradient_from_normal(n, nn, x1, x2, x3, g1, g2, g3);
  return nn == 0.0 ? 0.0 : 0.5 * nn;
}

double triangle_volume(const double x1[3], const double x2[3], const double x3[3])
{
  double c[3];
  cross(x2, x3, c);
  return dot(x1, c) / 6.0;
}

void triangle_volume_gradient(const double x1[3], const double x2[3], const double x3[3],
                              double g1[3], double g2[3], double g3[3])
{
  cross(x2, x3, g1);
  cross(x3, x1, g2);
  cross(x1, x2, g3);
  constexpr double sixth = 1.0 / 6.0;    // nine divisions were most of this function's cost
  for (int d = 0; d < 3; ++d) {
    g1[d] *= sixth;
    g2[d] *= sixth;
    g3[d] *= sixth;
  }
}

double local_area(double k_d, double A0, const double x1[3], const double x2[3],
                  const double x3[3], double f1[3], double f2[3], double f3[3])
{
  const double A = triangle_area_gradient(x1, x2, x3, f1, f2, f3);
  const double s = -local_area_dU_dA(k_d, A0, A);
  for (int d = 0; d < 3; ++d) {
    f1[d] *= s;
    f2[d] *= s;
    f3[d] *= s;
  }
  return local_area_energy(k_d, A0, A);
}

// ---------------------------------------------------------------------------------------------
void accumulate_area_volume(const double x1[3], const double x2[3], const double x3[3],
                            AreaVolume &acc)
{
  acc.area += triangle_area(x1, x2, x3);
  acc.volume += triangle_volume(x1, x2, x3);
}

double area_volume_energy(const AreaVolumeModel &mdl, const AreaVolume &t)
{
  const double dA = t.area - mdl.A0, dV = t.volume - mdl.V0;
  return 0.5 * mdl.k_a * dA * dA / mdl.A0 + 0.5 * mdl.k_v * dV * dV / mdl.V0;
}

AreaVolumeCoeff area_volume_coeff(const AreaVolumeModel &mdl, const AreaVolume &t)
{
  return {mdl.k_a * (t.area - mdl.A0) / mdl.A0, mdl.k_v * (t.volume - mdl.V0) / mdl.V0};
}

void area_volume_forces(const AreaVolumeCoeff &c, const double x1[3], const double x2[3],
                        const double x3[3], double f1[3], double f2[3], double f3[3])
{
  double n[3];
  const double nn = triangle_normal(x1, x2, x3, n);
  area_volume_forces_n(c, 0.0, n, nn, x1, x2, x3, f1, f2, f3);
}

// ---------------------------------------------------------------------------------------------
namespace {
// The pair's outward normals (unnormalised, |n| = twice the area) of (i,j,k) and (k,j,l), the
// shared edge e = xk - xj, and C = cos(theta) |nA||nB|, S = sin(theta) |nA||nB| (both normals
// are perpendicular to e, so nA x nB is along e and C^2 + S^2 = |nA|^2 |nB|^2). The reciprocals
// the gradient and the cosine need are made once: two divisions and two square roots per
// dihedral (the bending's cost was mostly its seven divisions and three roots).
struct Frame {
  double nA[3], nB[3], e[3];
  double nA2 = 0.0, nB2 = 0.0;
  double L = 0.0, iL2 = 0.0;    // |e|, 1/|e|^2
  double iAB = 0.0;             // 1/(|nA|^2 |nB|^2)
  double C = 0.0, S = 0.0;
  bool ok = false;              // neither triangle degenerate
};

inline void dihedral_setup(const double xi[3], const double xj[3], const double xk[3],
                           const double xl[3], Frame &f)
{
  double a[3], b[3];
  sub(xj, xi, a);
  sub(xk, xi, b);
  cross(a, b, f.nA);
  sub(xj, xk, a);
  sub(xl, xk, b);
  cross(a, b, f.nB);
  sub(xk, xj, f.e);
  f.nA2 = dot(f.nA, f.nA);
  f.nB2 = dot(f.nB, f.nB);
  const double L2 = dot(f.e, f.e), AB = f.nA2 * f.nB2;
  // a zero edge makes both normals zero: AB > 0 implies L2 > 0
  f.ok = AB > 0.0 && L2 > 0.0;
  if (!f.ok) return;    // theta = atan2(0, 0) = 0, zero gradient
  f.L = std::sqrt(L2);
  f.iL2 = 1.0 / L2;
  f.iAB = 1.0 / AB;
  double c[3];
  cross(f.nA, f.nB, c);
  f.C = dot(f.nA, f.nB);
  f.S = dot(c, f.e) * (f.L * f.iL2);
}

// cos(theta), sin(theta) (1, 0 if degenerate)
inline void frame_cos_sin(const Frame &f, double &c, double &s)
{
  if (!f.ok) {
    c = 1.0;
    s = 0.0;
    return;
  }
  const double ir = std::sqrt(f.iAB);
  c = f.C * ir;
  s = f.S * ir;
}

// d theta / dx of the four vertices from the frame; zero if degenerate
inline void theta_gradient(const double xi[3], const double xj[3], const double xl[3], const Frame &f,
                           double gi[3], double gj[3], double gk[3], double gl[3])
{
  if (!f.ok) {
    for (int d = 0; d < 3; ++d) gi[d] = gj[d] = gk[d] = gl[d] = 0.0;
    return;
  }
  // The wing vertices only tilt their own triangle about the edge: |d theta| = 1/height
  // (-L/|nA|^2 nA, -L/|nB|^2 nB).
  scale(-f.L * f.nB2 * f.iAB, f.nA, gi);
  scale(-f.L * f.nA2 * f.iAB, f.nB, gl);
  // The edge vertices take the rest, split by where i and l project onto the edge, so that
  // the gradient is translation and rotation invariant (Blondel & Karplus 1996).
  double r[3];
  sub(xi, xj, r);
  const double ti = dot(r, f.e) * f.iL2;
  sub(xl, xj, r);
  const double tl = dot(r, f.e) * f.iL2;
  for (int d = 0; d < 3; ++d) {
    gj[d] = -(1.0 - ti) * gi[d] - (1.0 - tl) * gl[d];
    gk[d] = -ti * gi[d] - tl * gl[d];
  }
}
}    // namespace

double dihedral_theta(const double xi[3], const double xj[3], const double xk[3],
                      const double xl[3])
{
  // atan2 so theta is accurate at any angle, not only near 0 or pi
  Frame f;
  dihedral_setup(xi, xj, xk, xl, f);
  return std::atan2(f.S, f.C);
}

void dihedral_cos_sin(const double xi[3], const double xj[3], const double xk[3],
                      const double xl[3], double &c, double &s)
{
  Frame f;
  dihedral_setup(xi, xj, xk, xl, f);
  frame_cos_sin(f, c, s);
}

double dihedral_theta_gradient(const double xi[3], const double xj[3], const double xk[3],
                               const double xl[3], double gi[3], double gj[3], double gk[3],
                               double gl[3])
{
  Frame f;
  dihedral_setup(xi, xj, xk, xl, f);
  theta_gradient(xi, xj, xl, f, gi, gj, gk, gl);
  return std::atan2(f.S, f.C);
}

void bending_law(BendingLaw law, double k_b, double cos_d, double sin_d, double &U, double &dU)
{
  if (law == BendingLaw::cosine) {
    U = k_b * (1.0 - cos_d);
    dU = k_b * sin_d;
    return;
  }
  // 1 + cos d = 0 only for an edge folded flat onto itself; the floor keeps U and dU finite
  // there (a fold the run's checks report) instead of dividing by zero
  const double p = std::max(1.0 + cos_d, 1e-12);
  U = 2.0 * k_b * (1.0 - cos_d) / p;
  dU = 4.0 * k_b * sin_d / (p * p);
}

double bending_cs(double k_b, double cos0, double sin0, const double xi[3], const double xj[3],
                  const double xk[3], const double xl[3], double fi[3], double fj[3],
                  double fk[3], double fl[3], BendingLaw law)
{
  Frame fr;
  dihedral_setup(xi, xj, xk, xl, fr);
  theta_gradient(xi, xj, xl, fr, fi, fj, fk, fl);
  // cos and sin of theta - theta0 from those of theta and theta0: no atan2, sin or cos
  double c, s;
  frame_cos_sin(fr, c, s);
  const double sin_d = s * cos0 - c * sin0, cos_d = c * cos0 + s * sin0;
  double U, dU;
  bending_law(law, k_b, cos_d, sin_d, U, dU);
  const double f = -dU;
  for (int d = 0; d < 3; ++d) {
    fi[d] *= f;
    fj[d] *= f;
    fk[d] *= f;
    fl[d] *= f;
  }
  return U;
}

double bending(double k_b, double theta0, const double xi[3], const double xj[3],
               const double xk[3], const double xl[3], double fi[3], double fj[3],
               double fk[3], double fl[3], BendingLaw law)
{
  return bending_cs(k_b, std::cos(theta0), std::sin(theta0), xi, xj, xk, xl, fi, fj, fk, fl, law);
}

// ---------------------------------------------------------------------------------------------
double zero_force_kp(double kBT, double p, double l0, double x0, double m)
{
  return kBT / p * power(l0, m) * wlc_shape(x0);
}

double shear_modulus(const WlcPow &b, double l0)
{
  const double x0 = l0 / b.l_max;
  const double s3 = std::sqrt(3.0);
  return s3 * b.kBT / (4.0 * b.p * b.l_max * x0) * wlc_shear_shape(x0) +
      s3 * b.k_p * (b.m + 1.0) / (4.0 * power(l0, b.m + 1.0));
}

double mean_edge_length(double area, int nv)
{
  return std::sqrt(4.0 * area / ((2.0 * nv - 4.0) * std::sqrt(3.0)));
}

double sphere_theta0(int nv)
{
  const double s = std::sqrt(3.0) * (nv - 2.0), pi = std::acos(-1.0);
  return std::acos((s - 5.0 * pi) / (s - 3.0 * pi));
}

double bending_kb(double k_c) { return 2.0 * k_c / std::sqrt(3.0); }

WlcPow MembraneParams::bond() const { return bond_for(l0); }

WlcPow MembraneParams::bond_for(double l0_i) const
{
  WlcPow b;
  b.l_max = l0_i / x0;
  b.p = p;
  b.kBT = kBT;
  b.m = m;
  b.k_p = zero_force_kp(kBT, p, l0_i, x0, m);
  return b;
}

MembraneParams map_parameters(const MembraneInput &in)
{
  MembraneParams r;
  r.kBT = in.kBT;
  r.x0 = in.x0;
  r.m = in.m;
  r.l0 = in.l0;
  r.l_max = in.l0 / in.x0;
  // With k_p = (kBT/p) l0^m wlc_shape(x0) both terms of mu0 scale as kBT/(p l0):
  //   mu0 = sqrt(3) kBT / (4 p l0) [wlc_shear_shape(x0) + (m+1) wlc_shape(x0)],
  // linear in 1/p, so p follows in closed form.
  r.p = std::sqrt(3.0) * in.kBT * (wlc_shear_shape(in.x0) + (in.m + 1.0) * wlc_shape(in.x0)) /
      (4.0 * in.l0 * in.mu0);
  r.k_p = zero_force_kp(in.kBT, r.p, in.l0, in.x0, in.m);
  r.k_b = bending_kb(in.k_c);
  r.k_a = in.k_a;
  r.k_d = in.k_d;
  r.k_v = in.k_v;
  r.mu0 = shear_modulus(r.bond(), in.l0);
  r.K = 2.0 * r.mu0 + r.k_a + r.k_d;
  r.Y = 4.0 * r.K * r.mu0 / (r.K + r.mu0);
  return r;
}

}    // namespace membrane
}    // namespace bloodlb
