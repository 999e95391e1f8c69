// NP-membrane Morse repulsion (core/morse_surface): the exact point-triangle distance in every
// Voronoi region against brute force and central differences, the balance of its gradients
// (no net force or torque), its continuity across region boundaries; the shifted Morse and its
// Moreau envelope against finite differences, and the stability of an explicit overdamped step
// with each at the paper's stiffness; the signed distance (pseudo-normal sign) against the exact
// one of a cube in every region and against the winding number on a biconcave cell.
#include "morse_surface.h"
#include "rbc_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace bloodlb::morse;

namespace {
// an obtuse-ish, tilted triangle so that no coordinate plane is special
const double X0[3] = {0.1, -0.2, 0.05}, X1[3] = {1.3, 0.1, -0.2}, X2[3] = {0.4, 0.9, 0.3};

void lerp3(const double *a, const double *b, double t, double *r)
{
  for (int d = 0; d < 3; ++d) r[d] = a[d] + t * (b[d] - a[d]);
}
void normal(double n[3])
{
  double e1[3], e2[3];
  for (int d = 0; d < 3; ++d) {
    e1[d] = X1[d] - X0[d];
    e2[d] = X2[d] - X0[d];
  }
  n[0] = e1[1] * e2[2] - e1[2] * e2[1];
  n[1] = e1[2] * e2[0] - e1[0] * e2[2];
  n[2] = e1[0] * e2[1] - e1[1] * e2[0];
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (int d = 0; d < 3; ++d) n[d] /= l;
}
// a point of region `region` at height h above (or below) the plane
void point_in(int region, double h, double p[3])
{
  double n[3], q[3], m[3], e[3];
  normal(n);
  const double *x[3] = {X0, X1, X2};
  auto out_of_edge = [&](int i, int j, int k, double t) {
    // a point on edge (i, j) pushed away from vertex k in the plane, then lifted
    lerp3(x[i], x[j], t, q);
    for (int d = 0; d < 3; ++d) m[d] = q[d] - x[k][d];
    const double mn = m[0] * n[0] + m[1] * n[1] + m[2] * n[2];
    for (int d = 0; d < 3; ++d) m[d] -= mn * n[d];
    // component of m normal to the edge in the plane
    for (int d = 0; d < 3; ++d) e[d] = x[j][d] - x[i][d];
    const double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    const double me = (m[0] * e[0] + m[1] * e[1] + m[2] * e[2]) / ee;
    for (int d = 0; d < 3; ++d) m[d] -= me * e[d];
    for (int d = 0; d < 3; ++d) p[d] = q[d] + 0.3 * m[d] + h * n[d];
  };
  switch (region) {
    case FACE:
      for (int d = 0; d < 3; ++d) p[d] = 0.3 * X0[d] + 0.45 * X1[d] + 0.25 * X2[d] + h * n[d];
      return;
    case EDGE01: out_of_edge(0, 1, 2, 0.4); return;
    case EDGE12: out_of_edge(1, 2, 0, 0.6); return;
    case EDGE20: out_of_edge(2, 0, 1, 0.3); return;
    default: {
      // beyond vertex k: along the sum of the two edge directions pointing away from it
      const int k = region - VERTEX0, i = (k + 1) % 3, j = (k + 2) % 3;
      for (int d = 0; d < 3; ++d) p[d] = x[k][d] + 0.25 * (2.0 * x[k][d] - x[i][d] - x[j][d]) + h * n[d];
    }
  }
}

// max relative error of the analytic gradients (point and vertices) against central differences
double fd_gradient_error(const double p[3], double h)
{
  double x[4][3];
  for (int d = 0; d < 3; ++d) {
    x[0][d] = p[d];
    x[1][d] = X0[d];
    x[2][d] = X1[d];
    x[3][d] = X2[d];
  }
  double g[4][3];
  point_triangle_gradient(x[0], x[1], x[2], x[3], g[0], g[1], g[2], g[3]);
  double err = 0.0, gmax = 0.0;
  for (int a = 0; a < 4; ++a)
    for (int d = 0; d < 3; ++d) {
      gmax = std::max(gmax, std::fabs(g[a][d]));
      const double s = x[a][d];
      x[a][d] = s + h;
      const double up = point_triangle(x[0], x[1], x[2], x[3]).d;
      x[a][d] = s - h;
      const double um = point_triangle(x[0], x[1], x[2], x[3]).d;
      x[a][d] = s;
      err = std::max(err, std::fabs(g[a][d] - (up - um) / (2.0 * h)));
    }
  return err / gmax;
}

double brute_distance(const double p[3], int n)
{
  double best = 1e300;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = (double) i / n, v = (double) j / n;
      double d2 = 0.0;
      for (int d = 0; d < 3; ++d) {
        const double c = (1.0 - u - v) * X0[d] + u * X1[d] + v * X2[d];
        d2 += (p[d] - c) * (p[d] - c);
      }
      best = std::min(best, d2);
    }
  return std::sqrt(best);
}

const Morse PAPER{1e7 * 4.280e-6, 3.84, 0.06};    // micro units: D_e = 1e7 kBT (310 K), r0 = a1 + 10 nm
}    // namespace

TEST(MorseSurface, RegionsAndFiniteDifferences)
{
  const char *names[] = {"face", "edge01", "edge12", "edge20", "vertex0", "vertex1", "vertex2"};
  for (int region = FACE; region <= VERTEX2; ++region)
    for (double h : {0.0, 0.05, -0.3}) {
      double p[3];
      point_in(region, h, p);
      const Closest c = point_triangle(p, X0, X1, X2);
      EXPECT_EQ(c.region, region) << names[region] << " h " << h;
      if (h == 0.0 && region == FACE) continue;    // on the face: d = 0, not differentiable
      EXPECT_LT(fd_gradient_error(p, 1e-6), 1e-6) << names[region] << " h " << h;
      EXPECT_NEAR(c.d, brute_distance(p, 2000), 2e-3) << names[region];
      EXPECT_LE(c.d, brute_distance(p, 2000) + 1e-15) << names[region];
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += c.w[k];
      EXPECT_NEAR(s, 1.0, 1e-14);
      for (int k = 0; k < 3; ++k) EXPECT_GE(c.w[k], 0.0);
    }
}

TEST(MorseSurface, RandomPointsAgainstBruteForce)
{
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  int seen[7] = {0};
  for (int t = 0; t < 400; ++t) {
    const double p[3] = {u(rng), u(rng), u(rng) - 0.5};
    const Closest c = point_triangle(p, X0, X1, X2);
    seen[c.region]++;
    const double b = brute_distance(p, 400);
    EXPECT_LE(c.d, b + 1e-14);
    EXPECT_GT(c.d, b - 5e-3);
  }
  for (int r = 0; r < 7; ++r) EXPECT_GT(seen[r], 0) << "region " << r << " never sampled";
}

// point_triangle_sq + point_triangle_finish (the searches' form, no square root for far
// triangles) give point_triangle's result bit for bit, in every region, for a zero-area
// triangle and for a point on the surface
TEST(MorseSurface, TwoPartFormIsPointTriangleBitForBit)
{
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  const double L0[3] = {0.0, 0.0, 0.0}, L1[3] = {1.0, 1.0, 0.0}, L2[3] = {2.0, 2.0, 0.0};    // on a line
  int seen[7] = {0};
  auto same = [](const Closest &a, const Closest &b) {
    if (a.region != b.region || a.d != b.d) return false;
    for (int d = 0; d < 3; ++d)
      if (a.c[d] != b.c[d] || a.w[d] != b.w[d] || a.n[d] != b.n[d]) return false;
    return true;
  };
  for (int t = 0; t < 600; ++t) {
    double p[3] = {u(rng), u(rng), u(rng) - 0.5};
    const bool line = t % 3 == 2;
    const double *a = line ? L0 : X0, *b = line ? L1 : X1, *c = line ? L2 : X2;
    if (t == 0)
      for (int d = 0; d < 3; ++d) p[d] = (X0[d] + X1[d] + X2[d]) / 3.0;    // on the face: d = 0
    const Closest ref = point_triangle(p, a, b, c);
    Closest two;
    const double d2 = point_triangle_sq(p, a, b, c, two);
    EXPECT_EQ(two.region, ref.region);
    EXPECT_EQ(std::sqrt(d2), ref.d);
    point_triangle_finish(p, a, b, c, d2, two);
    EXPECT_TRUE(same(two, ref)) << "point " << t;
    if (!line) seen[ref.region]++;
  }
  for (int r = 0; r < 7; ++r) EXPECT_GT(seen[r], 0) << "region " << r << " never sampled";
}

TEST(MorseSurface, GradientsBalanceForceAndTorque)
{
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  for (int t = 0; t < 200; ++t) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    double g[4][3];
    point_triangle_gradient(p, X0, X1, X2, g[0], g[1], g[2], g[3]);
    const double *x[4] = {p, X0, X1, X2};
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(g[0][d] + g[1][d] + g[2][d] + g[3][d], 0.0, 1e-15);
    double tq[3] = {0, 0, 0};
    for (int a = 0; a < 4; ++a) {
      tq[0] += x[a][1] * g[a][2] - x[a][2] * g[a][1];
      tq[1] += x[a][2] * g[a][0] - x[a][0] * g[a][2];
      tq[2] += x[a][0] * g[a][1] - x[a][1] * g[a][0];
    }
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(tq[d], 0.0, 1e-14);
  }
}

TEST(MorseSurface, ContinuousAcrossRegionBoundaries)
{
  // walk straight lines through every region boundary at a few heights: distance and direction
  // change by O(step) only (the closest point is a continuous function of p)
  double n[3];
  normal(n);
  const double *x[3] = {X0, X1, X2};
  double worst_d = 0.0, worst_n = 0.0;
  int crossings = 0;
  for (double h : {0.02, 0.2}) {
    for (int k = 0; k < 3; ++k) {
      // a line in the plane from the face centroid out past vertex k, and one past the middle of
      // the opposite... edge (k, k+1)
      double c[3], a[3], b[3];
      for (int d = 0; d < 3; ++d) c[d] = (X0[d] + X1[d] + X2[d]) / 3.0 + h * n[d];
      const int i = (k + 1) % 3;
      for (int line = 0; line < 3; ++line) {
        for (int d = 0; d < 3; ++d) {
          const double target = line == 0 ? x[k][d] : (line == 1 ? 0.5 * (x[k][d] + x[i][d])
                                                                  : 0.8 * x[k][d] + 0.2 * x[i][d]);
          a[d] = c[d];
          b[d] = c[d] + 2.0 * (target + h * n[d] - c[d]);
        }
        const int N = 20000;
        Closest prev = point_triangle(a, X0, X1, X2);
        for (int s = 1; s <= N; ++s) {
          double p[3];
          lerp3(a, b, (double) s / N, p);
          const Closest cur = point_triangle(p, X0, X1, X2);
          if (cur.region != prev.region) crossings++;
          worst_d = std::max(worst_d, std::fabs(cur.d - prev.d));
          for (int d = 0; d < 3; ++d) worst_n = std::max(worst_n, std::fabs(cur.n[d] - prev.n[d]));
          prev = cur;
        }
      }
    }
  }
  EXPECT_GT(crossings, 20);
  const double step = 2.0 * 1.5 / 20000;    // largest line length / N
  EXPECT_LT(worst_d, 1.01 * step);
  EXPECT_LT(worst_n, 20.0 * step / 0.02);    // |dn/dp| <= 1/d
}

TEST(MorseSurface, DegenerateTriangleIsItsLongestEdge)
{
  const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0.5, 0, 0};
  const double p[3] = {0.3, 0.4, 0.0};
  const Closest r = point_triangle(p, a, b, c);
  EXPECT_NEAR(r.d, 0.4, 1e-15);
}

TEST(MorseSurface, MorseEnergyForceCurvature)
{
  const Morse &m = PAPER;
  // the paper's form plus D_e, continuous (zero) at the cut with zero force
  for (double r : {0.0, 0.01, 0.03, 0.059}) {
    const double x = r - m.r0;
    const double paper = m.De * (std::exp(-2 * m.beta * x) - 2 * std::exp(-m.beta * x));
    EXPECT_NEAR(morse_energy(m, r), paper + m.De, 1e-12 * m.De);
    const double h = 1e-7;
    const double fd = -(morse_energy(m, r + h) - morse_energy(m, r - h)) / (2 * h);
    EXPECT_NEAR(morse_force(m, r), fd, 1e-6 * std::fabs(fd));
    const double fdc = -(morse_force(m, r + h) - morse_force(m, r - h)) / (2 * h);
    EXPECT_NEAR(morse_curvature(m, r), fdc, 1e-6 * std::fabs(fdc));
    EXPECT_GT(morse_force(m, r), 0.0);
  }
  EXPECT_EQ(morse_energy(m, m.r0), 0.0);
  EXPECT_EQ(morse_force(m, 0.07), 0.0);
  EXPECT_LT(morse_energy(m, m.r0 - 1e-9), 1e-12 * m.De);
}

TEST(MorseSurface, EnvelopeIsTheBackwardEulerPotential)
{
  const Morse &m = PAPER;
  for (double kappa : {1e-3, 0.5, 2.0, 17.0, 1e3}) {
    const double lambda = kappa / morse_curvature(m, m.r0);
    for (double r : {0.0, 0.005, 0.03, 0.055, 0.0599}) {
      const Envelope e = morse_envelope(m, r, lambda);
      EXPECT_GE(e.y, r);
      EXPECT_LE(e.y, m.r0);
      EXPECT_LT(e.iterations, 60);
      // the implicit equation y = r + lambda f(y): the explicit step with this force lands on y
      // (round-off in y is amplified by g'(y) = 1 + lambda U'' ~ 1 + kappa)
      EXPECT_NEAR(e.y, r + lambda * morse_force(m, e.y), 1e-14 * m.r0 * (1 + kappa));
      EXPECT_NEAR(r + lambda * e.force, e.y, 1e-14 * m.r0 * (1 + kappa));
      const double h = 1e-7;
      const double fd = -(morse_envelope(m, r + h, lambda).energy - morse_envelope(m, r - h, lambda).energy) / (2 * h);
      EXPECT_NEAR(e.force, fd, 1e-6 * e.force) << "kappa " << kappa << " r " << r;
      // a lower bound of the plain potential, equal to it as lambda -> 0
      EXPECT_LE(e.energy, morse_energy(m, r) * (1 + 1e-15));
    }
  }
  const Envelope e0 = morse_envelope(m, 0.02, 0.0);
  EXPECT_EQ(e0.energy, morse_energy(m, 0.02));
  EXPECT_NEAR(morse_envelope(m, 0.02, 1e-12).energy, e0.energy, 1e-6 * e0.energy);
  EXPECT_EQ(morse_envelope(m, 0.07, 1.0).energy, 0.0);
}

TEST(MorseSurface, ExplicitStepStableOnlyWithTheEnvelope)
{
  // the package's time step: dt = 0.0154 us, NP a1 = 50 nm in plasma (1.2 cP): mobility
  // 1/(6 pi mu a1); a drive F toward the surface. Stiffness ratio kappa = lambda U''(r0) ~ 17.
  const Morse &m = PAPER;
  const double lambda = 0.0154321 / (6 * M_PI * 1.2 * 0.05);
  const double kappa = lambda * morse_curvature(m, m.r0);
  EXPECT_GT(kappa, 2.0);
  const double F = 0.3;
  // the balance distance of the true potential, f(y_eq) = F
  double lo = 0.0, hi = m.r0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (morse_force(m, mid) > F ? lo : hi) = mid;
  }
  const double y_eq = 0.5 * (lo + hi);
  // the plain explicit step does not settle: it overshoots into a cycle over a large part of
  // the range (the force vanishes beyond r0, so the cycle stays bounded)
  double r_plain = 0.058, r_env = 0.058, lo_plain = 1e300, hi_plain = -1e300;
  for (int s = 0; s < 2000; ++s) {
    r_env += lambda * (morse_envelope(m, r_env, lambda).force - F);
    r_plain += lambda * (morse_force(m, r_plain) - F);
    if (s >= 1000) {
      lo_plain = std::min(lo_plain, r_plain);
      hi_plain = std::max(hi_plain, r_plain);
    }
  }
  EXPECT_GT(hi_plain - lo_plain, 0.1 * m.r0) << "plain explicit step: " << lo_plain << " .. " << hi_plain;
  // the discrete fixed point: the drive's step taken after the implicit Morse step
  EXPECT_NEAR(r_env, y_eq - lambda * F, 1e-12);
  EXPECT_GT(r_env, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Inside or outside a closed cell: the signed distance (pseudo-normal sign) and the winding
// number.
namespace {
struct Surf {
  std::vector<double> x;
  std::vector<int> tri;
  std::vector<const double *> pos;
  void finish()
  {
    pos.resize(x.size() / 3);
    for (std::size_t v = 0; v < pos.size(); ++v) pos[v] = &x[3 * v];
  }
  int nt() const { return (int) tri.size() / 3; }
};

// the cube [-1, 1]^3, each face split along a diagonal, counter-clockwise from outside: its
// vertices join 3 faces through 3..6 triangles of corner angles pi/2 and pi/4, so only the
// angle weighting makes the vertex pseudo-normal the cube's diagonal
Surf cube()
{
  Surf s;
  for (int k = 0; k < 8; ++k)
    for (int d = 0; d < 3; ++d) s.x.push_back((k >> d) & 1 ? 1.0 : -1.0);
  // each face as a quad (a, b, c, d) counter-clockwise from outside
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int f = 0; f < 6; ++f) {
    const int *q = quads[f];
    // alternate the diagonal so that vertices differ in their triangle counts
    if (f % 2 == 0) s.tri.insert(s.tri.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    else s.tri.insert(s.tri.end(), {q[0], q[1], q[3], q[1], q[2], q[3]});
  }
  s.finish();
  return s;
}

// exact signed distance to the cube [-1, 1]^3
double cube_sdf(const double p[3])
{
  double out = 0.0, m = -1e300;
  for (int d = 0; d < 3; ++d) {
    const double e = std::fabs(p[d]) - 1.0;
    out += e > 0.0 ? e * e : 0.0;
    m = std::max(m, e);
  }
  return m > 0.0 ? std::sqrt(out) : m;
}
}    // namespace

TEST(MorseSurface, CubeSignedDistanceIsExactInEveryRegion)
{
  const Surf s = cube();
  // the closed cube itself: winding number 1 at the centre, 0 far away
  const double c0[3] = {0.1, -0.2, 0.3}, far[3] = {5.0, 0.3, -0.2};
  EXPECT_NEAR(winding_number(c0, s.nt(), s.tri.data(), s.pos.data()), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(far, s.nt(), s.tri.data(), s.pos.data()), 0.0, 1e-12);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  int hits[3] = {0, 0, 0}, inside = 0;    // face, edge, vertex regions of the closest triangle
  for (int k = 0; k < 20000; ++k) {
    double p[3] = {u(rng), u(rng), u(rng)};
    const double exact = cube_sdf(p);
    if (std::fabs(exact) < 1e-6) continue;
    const SignedClosest r = signed_closest(p, s.nt(), s.tri.data(), s.pos.data());
    ASSERT_NEAR(r.s(), exact, 1e-12) << "at " << p[0] << " " << p[1] << " " << p[2] << " region " << r.c.region;
    const double wn = winding_number(p, s.nt(), s.tri.data(), s.pos.data());
    ASSERT_NEAR(wn, exact < 0.0 ? 1.0 : 0.0, 1e-9);
    hits[r.c.region == FACE ? 0 : (r.c.region <= EDGE20 ? 1 : 2)]++;
    inside += exact < 0.0;
  }
  // every kind of feature was the closest many times, inside and outside
  EXPECT_GT(hits[0], 1000);
  EXPECT_GT(hits[1], 1000);
  EXPECT_GT(hits[2], 500);
  EXPECT_GT(inside, 1000);
}

TEST(MorseSurface, TetrahedronSignAtSharpEdgesAndVertices)
{
  // a regular tetrahedron turns by 109.5 degrees at its edges: outside an edge, p - c can make
  // an obtuse angle with one face's normal, so only the pseudo-normal gives the sign there.
  // Independent sign: inside iff p is below all four face planes (convex solid).
  Surf s;
  s.x = {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1};
  s.tri = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
  s.finish();
  double nrm[4][3], off[4];
  for (int t = 0; t < 4; ++t) {
    const double *a = s.pos[s.tri[3 * t]], *b = s.pos[s.tri[3 * t + 1]], *c = s.pos[s.tri[3 * t + 2]];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double *n = nrm[t];
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int d = 0; d < 3; ++d) n[d] /= l;
    off[t] = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
    ASSERT_GT(off[t], 0.0);    // outward: the centre is below every face
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int hits[3] = {0, 0, 0}, inside = 0, obtuse = 0;
  for (int k = 0; k < 20000; ++k) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    double hmax = -1e300;
    for (int t = 0; t < 4; ++t) hmax = std::max(hmax, nrm[t][0] * p[0] + nrm[t][1] * p[1] + nrm[t][2] * p[2] - off[t]);
    if (std::fabs(hmax) < 1e-9) continue;
    const SignedClosest r = signed_closest(p, s.nt(), s.tri.data(), s.pos.data());
    ASSERT_EQ(r.s() < 0.0, hmax < 0.0) << "region " << r.c.region;
    if (hmax < 0.0) EXPECT_NEAR(r.s(), hmax, 1e-12);    // inside a convex solid: the nearest plane
    const double wn = winding_number(p, s.nt(), s.tri.data(), s.pos.data());
    ASSERT_NEAR(wn, hmax < 0.0 ? 1.0 : 0.0, 1e-9);
    // p - c against the closest triangle's own normal: obtuse where a face normal alone errs
    const double *n = nrm[r.t];
    obtuse += hmax > 0.0 && (p[0] - r.c.c[0]) * n[0] + (p[1] - r.c.c[1]) * n[1] + (p[2] - r.c.c[2]) * n[2] < 0.0;
    hits[r.c.region == FACE ? 0 : (r.c.region <= EDGE20 ? 1 : 2)]++;
    inside += hmax < 0.0;
  }
  EXPECT_GT(hits[0], 1000);
  EXPECT_GT(hits[1], 1000);
  EXPECT_GT(hits[2], 1000);
  EXPECT_GT(inside, 500);
  EXPECT_GT(obtuse, 500);    // the case that makes this test able to fail
}

TEST(MorseSurface, BiconcaveSignAgreesWithWindingNumber)
{
  // a 642-vertex RBC: concave dimples, convex rim; points in a thin shell around the surface
  bloodlb::mesh::TriMesh m = bloodlb::mesh::icosphere(8);
  bloodlb::mesh::map_biconcave(m, bloodlb::mesh::EvansFung());
  Surf s;
  s.x = m.x;
  s.tri = m.tri;
  s.finish();
  // unit normals of the triangles and (unweighted) of the vertices, to aim points at features
  std::vector<double> tn(3 * s.nt()), vn(s.x.size(), 0.0);
  for (int t = 0; t < s.nt(); ++t) {
    const double *a = s.pos[s.tri[3 * t]], *b = s.pos[s.tri[3 * t + 1]], *c = s.pos[s.tri[3 * t + 2]];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int d = 0; d < 3; ++d) {
      tn[3 * t + d] = n[d] / l;
      for (int v = 0; v < 3; ++v) vn[3 * s.tri[3 * t + v] + d] += n[d] / l;
    }
  }
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0), h(-0.15, 0.15), jitter(-0.003, 0.003);
  int hits[3] = {0, 0, 0}, inside = 0, n = 0;
  for (int k = 0; k < 3000; ++k) {
    // off a random point of a triangle along its normal, off an edge midpoint along the mean
    // of its two normals, or off a vertex along its mean normal, with a little jitter
    double q[3], dir[3];
    const int kind = k % 3;
    if (kind == 0) {
      const int t = (int) (u(rng) * s.nt()) % s.nt();
      double w0 = u(rng), w1 = u(rng);
      if (w0 + w1 > 1.0) w0 = 1.0 - w0, w1 = 1.0 - w1;
      const double *a = s.pos[s.tri[3 * t]], *b = s.pos[s.tri[3 * t + 1]], *c = s.pos[s.tri[3 * t + 2]];
      for (int d = 0; d < 3; ++d) q[d] = w0 * a[d] + w1 * b[d] + (1.0 - w0 - w1) * c[d], dir[d] = tn[3 * t + d];
    } else if (kind == 1) {
      const int e = (int) (u(rng) * m.ne()) % m.ne();
      const int *dq = &m.dihedral[4 * e];
      // triangles (i,j,k) and (k,j,l): find their indices by their normals' sum via vertices
      double na[3], nb[3];
      auto tri_normal = [&](int i, int j, int l, double *out) {
        const double *a = s.pos[i], *b = s.pos[j], *c = s.pos[l];
        const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        out[0] = e1[1] * e2[2] - e1[2] * e2[1];
        out[1] = e1[2] * e2[0] - e1[0] * e2[2];
        out[2] = e1[0] * e2[1] - e1[1] * e2[0];
        const double ll = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
        for (int d = 0; d < 3; ++d) out[d] /= ll;
      };
      tri_normal(dq[0], dq[1], dq[2], na);
      tri_normal(dq[2], dq[1], dq[3], nb);
      for (int d = 0; d < 3; ++d) q[d] = 0.5 * (s.pos[dq[1]][d] + s.pos[dq[2]][d]), dir[d] = na[d] + nb[d];
    } else {
      const int v = (int) (u(rng) * m.nv()) % m.nv();
      for (int d = 0; d < 3; ++d) q[d] = s.pos[v][d], dir[d] = vn[3 * v + d];
    }
    const double dl = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    const double hh = h(rng);
    double p[3];
    for (int d = 0; d < 3; ++d) p[d] = q[d] + hh * dir[d] / dl + jitter(rng);
    const double wn = winding_number(p, s.nt(), s.tri.data(), s.pos.data());
    ASSERT_TRUE(std::fabs(wn) < 1e-9 || std::fabs(wn - 1.0) < 1e-9) << wn;
    const SignedClosest r = signed_closest(p, s.nt(), s.tri.data(), s.pos.data());
    if (r.c.d < 1e-9) continue;
    ASSERT_EQ(r.s() < 0.0, wn > 0.5) << "triangle " << r.t << " region " << r.c.region << " d " << r.c.d;
    // the same sign from the triangles sharing a vertex with the closest one only (a
    // neighbourhood, as fix bloodlb/morse has)
    std::vector<int> near;
    for (int q = 0; q < s.nt(); ++q) {
      bool shares = false;
      for (int v = 0; v < 3; ++v)
        for (int w = 0; w < 3; ++w) shares = shares || s.tri[3 * q + v] == s.tri[3 * r.t + w];
      if (shares) near.insert(near.end(), &s.tri[3 * q], &s.tri[3 * q] + 3);
    }
    const double sign_local = pseudo_normal_sign(p, r.c, &s.tri[3 * r.t], (int) near.size() / 3, near.data(), s.pos.data());
    EXPECT_EQ(sign_local, r.sign);
    hits[r.c.region == FACE ? 0 : (r.c.region <= EDGE20 ? 1 : 2)]++;
    inside += wn > 0.5;
    n++;
  }
  EXPECT_GT(hits[0], 300);
  EXPECT_GT(hits[1], 300);
  EXPECT_GT(hits[2], 300);
  EXPECT_GT(inside, n / 4);
  EXPECT_LT(inside, 3 * n / 4);
}

// The cell-cell contact potential: force = -dphi/ds by central differences (step 1e-6 delta:
// truncation ~1e-12, round-off ~1e-10 of the force scale), energy and force zero at and beyond
// the cutoff and continuous there, repulsive and decreasing below it, and the closed form at 0.
TEST(MorseSurface, ContactPotential)
{
  namespace ms = bloodlb::morse;
  ms::Contact c;
  c.eps = 2.5e-3;
  c.delta = 1.0 / 3.0;
  c.rc = 0.5;
  const double h = 1e-6 * c.delta, fscale = c.eps / c.delta;
  for (double s = -0.2; s < c.rc - 2 * h; s += 0.01) {
    const double fd = -(ms::contact_energy(c, s + h) - ms::contact_energy(c, s - h)) / (2 * h);
    EXPECT_NEAR(ms::contact_force(c, s), fd, 1e-8 * fscale) << "s = " << s;
    EXPECT_GT(ms::contact_force(c, s), ms::contact_force(c, s + 0.01));
    EXPECT_GT(ms::contact_energy(c, s), 0.0);
  }
  EXPECT_EQ(ms::contact_energy(c, c.rc), 0.0);
  EXPECT_EQ(ms::contact_force(c, c.rc + 1.0), 0.0);
  EXPECT_NEAR(ms::contact_energy(c, c.rc - 1e-7), 0.0, 1e-12 * c.eps);    // quadratic at the cut
  EXPECT_NEAR(ms::contact_force(c, c.rc - 1e-7), 0.0, 1e-6 * fscale);
  const double ec = std::exp(-c.rc / c.delta);
  EXPECT_NEAR(ms::contact_energy(c, 0.0), c.eps * (1.0 - ec * (1.0 + c.rc / c.delta)), 1e-15);
  EXPECT_NEAR(ms::contact_force(c, 0.0), fscale * (1.0 - ec), 1e-15);
}
