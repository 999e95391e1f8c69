#include "morse_surface.h"
#include "vec3.h"

#include <cmath>

namespace bloodlb {
namespace morse {

namespace {
using vec3::dot;
using vec3::sub;

// closest point of segment (a, b) to p as the weight t of b (c = (1-t) a + t b)
double segment_t(const double p[3], const double a[3], const double b[3])
{
  double ab[3], ap[3];
  sub(b, a, ab);
  sub(p, a, ap);
  const double l2 = dot(ab, ab);
  if (!(l2 > 0.0)) return 0.0;
  const double t = dot(ap, ab) / l2;
  return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
}

// the closest point from the weights; returns the squared distance
double closest_point(const double p[3], const double *x[3], Closest &r)
{
  for (int d = 0; d < 3; ++d) r.c[d] = r.w[0] * x[0][d] + r.w[1] * x[1][d] + r.w[2] * x[2][d];
  double pc[3];
  sub(p, r.c, pc);
  return dot(pc, pc);
}

// distance and direction from the closest point and the squared distance
void finish_from(const double p[3], const double *x[3], double d2, Closest &r)
{
  double pc[3];
  sub(p, r.c, pc);
  r.d = std::sqrt(d2);
  if (r.d > 0.0) {
    for (int d = 0; d < 3; ++d) r.n[d] = pc[d] / r.d;
  } else {
    // on the surface: the direction is undefined; take the outward face normal so that a
    // force along it pushes the point out of a counter-clockwise (outward) oriented cell
    double e1[3], e2[3];
    sub(x[1], x[0], e1);
    sub(x[2], x[0], e2);
    double nn[3];
    vec3::cross(e1, e2, nn);
    const double l = std::sqrt(dot(nn, nn));
    for (int d = 0; d < 3; ++d) r.n[d] = l > 0.0 ? nn[d] / l : 0.0;
  }
}

void finish(const double p[3], const double *x[3], Closest &r)
{
  finish_from(p, x, closest_point(p, x, r), r);
}

// zero-area triangle: the closest of its three edges
void degenerate(const double p[3], const double *x[3], Closest &r)
{
  double best = -1.0;
  const int edge_region[3] = {EDGE01, EDGE12, EDGE20};
  for (int e = 0; e < 3; ++e) {
    const int i = e, j = (e + 1) % 3;
    const double t = segment_t(p, x[i], x[j]);
    double c[3], pc[3];
    for (int d = 0; d < 3; ++d) c[d] = (1.0 - t) * x[i][d] + t * x[j][d];
    sub(p, c, pc);
    const double d2 = dot(pc, pc);
    if (best < 0.0 || d2 < best) {
      best = d2;
      r.w[0] = r.w[1] = r.w[2] = 0.0;
      r.w[i] = 1.0 - t;
      r.w[j] = t;
      r.region = t == 0.0 ? VERTEX0 + i : (t == 1.0 ? VERTEX0 + j : edge_region[e]);
    }
  }
}
}    // namespace

namespace {
// the weights and region of the closest point (Ericson's tests)
void closest_weights(const double p[3], const double *x[3], Closest &r)
{
  const double *x0 = x[0], *x1 = x[1], *x2 = x[2];
  double ab[3], ac[3], ap[3], bp[3], cp[3];
  sub(x1, x0, ab);
  sub(x2, x0, ac);
  sub(p, x0, ap);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  auto set = [&](double w0, double w1, double w2, int region) {
    r.w[0] = w0;
    r.w[1] = w1;
    r.w[2] = w2;
    r.region = region;
  };
  if (d1 <= 0.0 && d2 <= 0.0) {
    set(1.0, 0.0, 0.0, VERTEX0);
    return;
  }
  sub(p, x1, bp);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) {
    set(0.0, 1.0, 0.0, VERTEX1);
    return;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    set(1.0 - v, v, 0.0, EDGE01);
    return;
  }
  sub(p, x2, cp);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) {
    set(0.0, 0.0, 1.0, VERTEX2);
    return;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    set(1.0 - w, 0.0, w, EDGE20);
    return;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    set(0.0, 1.0 - w, w, EDGE12);
    return;
  }
  const double sum = va + vb + vc;    // |ab x ac|^2
  if (!(sum > 0.0)) {
    degenerate(p, x, r);
  } else {
    const double v = vb / sum, w = vc / sum;
    set(1.0 - v - w, v, w, FACE);
  }
}
}    // namespace

Closest point_triangle(const double p[3], const double x0[3], const double x1[3], const double x2[3])
{
  Closest r;
  const double *x[3] = {x0, x1, x2};
  closest_weights(p, x, r);
  finish(p, x, r);
  return r;
}

double point_triangle_sq(const double p[3], const double x0[3], const double x1[3], const double x2[3], Closest &r)
{
  const double *x[3] = {x0, x1, x2};
  closest_weights(p, x, r);
  return closest_point(p, x, r);
}

void point_triangle_finish(const double p[3], const double x0[3], const double x1[3], const double x2[3],
                           double d2, Closest &r)
{
  const double *x[3] = {x0, x1, x2};
  finish_from(p, x, d2, r);
}


double point_triangle_gradient(const double p[3], const double x0[3], const double x1[3],
                               const double x2[3], double gp[3], double g0[3], double g1[3], double g2[3])
{
  const Closest r = point_triangle(p, x0, x1, x2);
  double *g[3] = {g0, g1, g2};
  for (int d = 0; d < 3; ++d) {
    gp[d] = r.n[d];
    for (int k = 0; k < 3; ++k) g[k][d] = -r.w[k] * r.n[d];
  }
  return r.d;
}

namespace {
// unit normal of triangle (a, b, c), zero if degenerate
void unit_normal(const double *a, const double *b, const double *c, double n[3])
{
  vec3::tri_cross(a, b, c, n);
  const double l = vec3::norm(n);
  for (int d = 0; d < 3; ++d) n[d] = l > 0.0 ? n[d] / l : 0.0;
}
// interior angle of triangle (a, b, c) at a
double corner_angle(const double *a, const double *b, const double *c)
{
  double u[3], v[3], w[3];
  sub(b, a, u);
  sub(c, a, v);
  vec3::cross(u, v, w);
  return std::atan2(vec3::norm(w), dot(u, v));
}
}    // namespace

double pseudo_normal_sign(const double p[3], const Closest &c, const int closest_tri[3], int nt,
                          const int *tri, const double *const *pos)
{
  double N[3] = {0.0, 0.0, 0.0};
  const int *q = closest_tri;
  if (c.region == FACE) {
    unit_normal(pos[q[0]], pos[q[1]], pos[q[2]], N);
  } else if (c.region == EDGE01 || c.region == EDGE12 || c.region == EDGE20) {
    const int k = c.region - EDGE01, a = q[k], b = q[(k + 1) % 3];
    for (int t = 0; t < nt; ++t) {
      const int *r = &tri[3 * t];
      int has = 0;
      for (int v = 0; v < 3; ++v) has += (r[v] == a) + (r[v] == b);
      if (has != 2) continue;
      double n[3];
      unit_normal(pos[r[0]], pos[r[1]], pos[r[2]], n);
      for (int d = 0; d < 3; ++d) N[d] += n[d];
    }
  } else {
    const int a = q[c.region - VERTEX0];
    for (int t = 0; t < nt; ++t) {
      const int *r = &tri[3 * t];
      int v = 0;
      while (v < 3 && r[v] != a) ++v;
      if (v == 3) continue;
      double n[3];
      unit_normal(pos[r[0]], pos[r[1]], pos[r[2]], n);
      const double w = corner_angle(pos[r[v]], pos[r[(v + 1) % 3]], pos[r[(v + 2) % 3]]);
      for (int d = 0; d < 3; ++d) N[d] += w * n[d];
    }
  }
  double pc[3];
  sub(p, c.c, pc);
  return dot(pc, N) < 0.0 ? -1.0 : 1.0;
}

SignedClosest signed_closest(const double p[3], int nt, const int *tri, const double *const *pos)
{
  SignedClosest r;
  for (int t = 0; t < nt; ++t) {
    const int *q = &tri[3 * t];
    const Closest c = point_triangle(p, pos[q[0]], pos[q[1]], pos[q[2]]);
    if (r.t < 0 || c.d < r.c.d) {
      r.t = t;
      r.c = c;
    }
  }
  if (r.t >= 0) r.sign = pseudo_normal_sign(p, r.c, &tri[3 * r.t], nt, tri, pos);
  return r;
}

double winding_number(const double p[3], int nt, const int *tri, const double *const *pos)
{
  double omega = 0.0;
  for (int t = 0; t < nt; ++t) {
    double a[3], b[3], c[3], bc[3];
    sub(pos[tri[3 * t]], p, a);
    sub(pos[tri[3 * t + 1]], p, b);
    sub(pos[tri[3 * t + 2]], p, c);
    const double la = vec3::norm(a), lb = vec3::norm(b), lc = vec3::norm(c);
    vec3::cross(b, c, bc);
    const double num = dot(a, bc);
    const double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    omega += 2.0 * std::atan2(num, den);
  }
  return omega / (4.0 * std::acos(-1.0));
}

double morse_energy(const Morse &m, double r)
{
  if (r >= m.r0) return 0.0;
  const double e = -std::expm1(-m.beta * (r - m.r0));    // 1 - exp(-beta (r - r0)), < 0
  return m.De * e * e;
}

double morse_force(const Morse &m, double r)
{
  if (r >= m.r0) return 0.0;
  const double Em1 = std::expm1(-m.beta * (r - m.r0));    // E - 1, exact near the cut
  return 2.0 * m.De * m.beta * (1.0 + Em1) * Em1;
}

double morse_curvature(const Morse &m, double r)
{
  if (r > m.r0) return 0.0;    // at r0 the left limit 2 D_e beta^2, the stiffness at the cut
  const double E = std::exp(-m.beta * (r - m.r0));
  return 2.0 * m.De * m.beta * m.beta * E * (2.0 * E - 1.0);
}

Envelope morse_envelope(const Morse &m, double r, double lambda)
{
  Envelope e;
  e.y = r;
  if (r >= m.r0) return e;
  if (!(lambda > 0.0)) {
    e.energy = morse_energy(m, r);
    e.force = morse_force(m, r);
    return e;
  }
  // g(y) = y - r - lambda f(y) is increasing and concave on [r, r0] (U'' > 0, U''' < 0 there),
  // g(r) < 0 < g(r0): Newton from y = r climbs monotonically to the root without overshoot.
  // The bracket guards against round-off.
  double lo = r, hi = m.r0, y = r;
  for (int it = 0; it < 200; ++it) {
    e.iterations = it + 1;
    const double g = y - r - lambda * morse_force(m, y);
    if (g == 0.0) break;
    if (g < 0.0) lo = y;
    else hi = y;
    const double dg = 1.0 + lambda * morse_curvature(m, y);
    double yn = y - g / dg;
    if (!(yn > lo && yn < hi)) yn = 0.5 * (lo + hi);
    const double step = std::fabs(yn - y);
    y = yn;
    if (step <= 1e-15 * m.r0 || hi - lo <= 1e-15 * m.r0) break;
  }
  e.y = y;
  e.force = morse_force(m, y);
  e.energy = morse_energy(m, y) + (y - r) * (y - r) / (2.0 * lambda);
  return e;
}

double contact_energy(const Contact &c, double s)
{
  if (s >= c.rc) return 0.0;
  return c.eps * (std::exp(-s / c.delta) - std::exp(-c.rc / c.delta) * (1.0 + (c.rc - s) / c.delta));
}

double contact_force(const Contact &c, double s)
{
  if (s >= c.rc) return 0.0;
  return c.eps / c.delta * (std::exp(-s / c.delta) - std::exp(-c.rc / c.delta));
}

}    // namespace morse
}    // namespace bloodlb
