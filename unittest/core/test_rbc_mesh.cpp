// RBC mesh: geodesic-sphere counts, closed oriented topology (checked independently of
// build_topology), the dihedral convention, and the biconcave shape against Evans & Fung.
#include "membrane.h"
#include "rbc_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <utility>

using namespace bloodlb;
using namespace bloodlb::mesh;

namespace {
// literature values for the smooth Evans-Fung surface (formulas.md)
constexpr double PI = 3.14159265358979323846;
constexpr double AREA_REF = 134.1, VOLUME_REF = 94.1, TMAX_REF = 2.57, TCENTRE_REF = 0.81;

TriMesh biconcave(int n, int sweeps)
{
  const EvansFung ef;
  TriMesh m = icosphere(n);
  map_biconcave(m, ef);
  smooth_biconcave(m, ef, sweeps);
  return m;
}

// Distance of a point from the surface, to first order: |G| / |grad G| for the implicit form
// G(r, z) = z^2 - (R0/2)^2 (1 - s^2) f(s^2)^2, s = r/R0, which stays well conditioned at the
// rim where z(r) has infinite slope.
double off_surface(const EvansFung &ef, const double *p)
{
  const double r = std::hypot(p[0], p[1]), s2 = r * r / (ef.R0 * ef.R0), z = p[2];
  const double f = ef.C0 + ef.C2 * s2 + ef.C4 * s2 * s2, df = ef.C2 + 2 * ef.C4 * s2;    // d/d(s^2)
  const double q = 0.25 * ef.R0 * ef.R0;
  const double G = z * z - q * (1 - s2) * f * f;
  const double dG_ds2 = -q * (-f * f + 2 * (1 - s2) * f * df);
  const double dG_dr = dG_ds2 * 2 * r / (ef.R0 * ef.R0), dG_dz = 2 * z;
  return std::fabs(G) / std::hypot(dG_dr, dG_dz);
}

// Everything the membrane styles rely on, counted straight from the triangle list.
void expect_closed_oriented(const TriMesh &m)
{
  std::map<std::pair<int, int>, int> directed, undirected;
  for (int t = 0; t < m.nt(); ++t)
    for (int s = 0; s < 3; ++s) {
      const int a = m.tri[3 * t + s], b = m.tri[3 * t + (s + 1) % 3];
      ++directed[{a, b}];
      ++undirected[{std::min(a, b), std::max(a, b)}];
    }
  int bad_count = 0, bad_dir = 0;
  for (auto &[e, c] : undirected) bad_count += (c != 2);
  for (auto &[e, c] : directed) bad_dir += (c != 1) || !directed.count({e.second, e.first});
  EXPECT_EQ(bad_count, 0) << "edges not in exactly two triangles";
  EXPECT_EQ(bad_dir, 0) << "directed edges used twice or unmatched: orientation inconsistent";
  EXPECT_EQ(m.nv() - (int) undirected.size() + m.nt(), 2) << "Euler characteristic";
  ASSERT_EQ(m.ne(), (int) undirected.size());
  ASSERT_EQ((int) m.dihedral.size(), 4 * m.ne());
  // dihedral e = (i,j,k,l) over edge e = (j,k): (i,j,k) and (k,j,l) are triangles of the mesh
  std::map<std::pair<int, int>, int> third;
  for (int t = 0; t < m.nt(); ++t)
    for (int s = 0; s < 3; ++s)
      third[{m.tri[3 * t + s], m.tri[3 * t + (s + 1) % 3]}] = m.tri[3 * t + (s + 2) % 3];
  int bad_dih = 0;
  for (int e = 0; e < m.ne(); ++e) {
    const int *q = &m.dihedral[4 * e];
    bad_dih += q[1] != m.edge[2 * e] || q[2] != m.edge[2 * e + 1] || m.edge[2 * e] >= m.edge[2 * e + 1];
    bad_dih += third.at({q[1], q[2]}) != q[0] || third.at({q[2], q[1]}) != q[3];
  }
  EXPECT_EQ(bad_dih, 0);
  EXPECT_GT(mesh_stats(m).volume, 0.0) << "outward orientation";
}
}    // namespace

TEST(Icosphere, CountsAndUnitRadius)
{
  for (int n : {1, 2, 3, 4, 5, 7, 8}) {
    const TriMesh m = icosphere(n);
    EXPECT_EQ(m.nv(), 10 * n * n + 2);
    EXPECT_EQ(m.nt(), 20 * n * n);
    EXPECT_EQ(m.ne(), 30 * n * n);
    double worst = 0;
    for (int v = 0; v < m.nv(); ++v) worst = std::max(worst, std::fabs(std::hypot(m.x[3 * v], m.x[3 * v + 1], m.x[3 * v + 2]) - 1.0));
    EXPECT_LT(worst, 1e-14);
    expect_closed_oriented(m);
    // a polyhedron inscribed in the unit sphere: smaller, converging to 4 pi
    const MeshStats st = mesh_stats(m);
    EXPECT_LT(st.area, 4 * PI);
    EXPECT_LT(st.volume, 4 * PI / 3);
  }
  EXPECT_NEAR(mesh_stats(icosphere(16)).area, 4 * PI, 0.01 * 4 * PI);
  EXPECT_EQ(frequency_for_vertices(162), 4);
  EXPECT_EQ(frequency_for_vertices(613), 8);
  EXPECT_EQ(frequency_for_vertices(2562), 16);
  EXPECT_EQ(icosphere(8).nv(), 642);
  EXPECT_EQ(icosphere(16).nv(), 2562);
}

TEST(Topology, RejectsOpenOrMisorientedMeshes)
{
  TriMesh m = icosphere(2);
  TriMesh open = m;
  open.tri.resize(open.tri.size() - 3);
  EXPECT_THROW(build_topology(open), std::runtime_error);
  TriMesh flipped = m;
  std::swap(flipped.tri[4], flipped.tri[5]);
  EXPECT_THROW(build_topology(flipped), std::runtime_error);
  EXPECT_NO_THROW(build_topology(m));
}

TEST(Biconcave, SmoothSurfaceMatchesLiterature)
{
  const EvansFung ef;
  double A, V, T, rT;
  ef.area_volume(A, V);
  ef.max_thickness(T, rT);
  std::printf("[ measured ] smooth Evans-Fung: A = %.4f um^2, V = %.4f um^3, max thickness %.4f um "
              "at r = %.3f um, centre %.4f um\n", A, V, T, rT, ef.centre_thickness());
  EXPECT_NEAR(A / AREA_REF, 1.0, 1e-3);
  EXPECT_NEAR(V / VOLUME_REF, 1.0, 1e-3);
  EXPECT_NEAR(T / TMAX_REF, 1.0, 2e-3);
  EXPECT_NEAR(ef.centre_thickness() / TCENTRE_REF, 1.0, 1e-3);
}

TEST(Biconcave, MeshMatchesShape)
{
  const EvansFung ef;
  for (int n : {4, 8, 16})
    for (int sweeps : {0, 20}) {
      const TriMesh m = biconcave(n, sweeps);
      expect_closed_oriented(m);
      const MeshStats st = mesh_stats(m);
      double worst = 0.0;
      for (int v = 0; v < m.nv(); ++v) worst = std::max(worst, off_surface(ef, m.pos(v)));
      // centre thickness: the poles are vertices and stay there (five-fold symmetry)
      double ztop = -1e9, zbot = 1e9;
      for (int v = 0; v < m.nv(); ++v)
        if (std::hypot(m.x[3 * v], m.x[3 * v + 1]) < 1e-9) {
          ztop = std::max(ztop, m.x[3 * v + 2]);
          zbot = std::min(zbot, m.x[3 * v + 2]);
        }
      std::printf("[ measured ] n=%2d sweeps=%2d nv=%4d: A %.3f (%+.2f%%) V %.3f (%+.2f%%) edge "
                  "mean %.4f min %.4f max %.4f std %.4f (%.1f%%) thickness %.4f centre %.4f\n",
                  n, sweeps, m.nv(), st.area, 100 * (st.area / AREA_REF - 1), st.volume,
                  100 * (st.volume / VOLUME_REF - 1), st.edge_mean, st.edge_min, st.edge_max,
                  st.edge_std, 100 * st.edge_std / st.edge_mean, st.z_max - st.z_min, ztop - zbot);
      EXPECT_LT(worst, 1e-9) << "vertices off the surface";
      EXPECT_NEAR(ztop - zbot, TCENTRE_REF, 1e-3);
      if (n >= 8) {    // 642 vertices or more
        EXPECT_NEAR(st.area / AREA_REF, 1.0, 0.02);
        EXPECT_NEAR(st.volume / VOLUME_REF, 1.0, 0.02);
        EXPECT_NEAR((st.z_max - st.z_min) / TMAX_REF, 1.0, 0.01);
        // Fedosov's mean-edge estimate for nv vertices on this area
        EXPECT_NEAR(membrane::mean_edge_length(st.area, m.nv()) / st.edge_mean, 1.0, 0.05);
      }
    }
}

TEST(Biconcave, SmoothingEvensEdgeLengths)
{
  const TriMesh m0 = biconcave(8, 0), m1 = biconcave(8, 50);
  const MeshStats s0 = mesh_stats(m0), s1 = mesh_stats(m1);
  const double r0 = s0.edge_std / s0.edge_mean, r1 = s1.edge_std / s1.edge_mean;
  std::printf("[ measured ] n=8 edge std/mean: %.3f unsmoothed, %.3f after 50 sweeps; max/min "
              "%.2f -> %.2f\n", r0, r1, s0.edge_max / s0.edge_min, s1.edge_max / s1.edge_min);
  EXPECT_LT(r1, 0.7 * r0);
  EXPECT_LT(s1.edge_max / s1.edge_min, 0.8 * s0.edge_max / s0.edge_min);
  // same topology, still the same shape
  EXPECT_EQ(m0.tri, m1.tri);
  EXPECT_NEAR(s1.area / AREA_REF, 1.0, 0.02);
  EXPECT_NEAR(s1.volume / VOLUME_REF, 1.0, 0.02);
}

TEST(Biconcave, DihedralSignsFollowCurvature)
{
  // the dimple is concave (theta < 0), the rim convex (theta > 0)
  const TriMesh m = biconcave(8, 20);
  const std::vector<double> th = dihedral_angles(m);
  int dimple = 0, rim = 0, bad = 0;
  for (int e = 0; e < m.ne(); ++e) {
    const double *a = m.pos(m.edge[2 * e]), *b = m.pos(m.edge[2 * e + 1]);
    const double r = 0.5 * (std::hypot(a[0], a[1]) + std::hypot(b[0], b[1]));
    if (r < 1.0) {
      ++dimple;
      bad += th[e] >= 0;
    } else if (r > 3.5) {
      ++rim;
      bad += th[e] <= 0;
    }
  }
  EXPECT_GT(dimple, 10);
  EXPECT_GT(rim, 10);
  EXPECT_EQ(bad, 0);
  // rest values come in the molecule file's order and sizes
  EXPECT_EQ((int) edge_lengths(m).size(), m.ne());
  EXPECT_EQ((int) triangle_areas(m).size(), m.nt());
  EXPECT_EQ((int) th.size(), m.ne());
}

// ---------------------------------------------------------------------------------------------
// Spread meshes: convex hull on the sphere, Delaunay flips, the repulsion-spread cell.
namespace {
double corner(const double *a, const double *b, const double *c)    // angle at a, by acos
{
  double u[3], v[3], uu = 0, vv = 0, uv = 0;
  for (int d = 0; d < 3; ++d) {
    u[d] = b[d] - a[d];
    v[d] = c[d] - a[d];
    uu += u[d] * u[d];
    vv += v[d] * v[d];
    uv += u[d] * v[d];
  }
  return std::acos(std::max(-1.0, std::min(1.0, uv / std::sqrt(uu * vv))));
}

// largest (opposite-angle sum - pi) over the edges, from the triangle list alone
double worst_delaunay_excess(const TriMesh &m)
{
  std::map<std::pair<int, int>, int> opposite;    // directed edge -> the triangle's third vertex
  for (int t = 0; t < m.nt(); ++t)
    for (int s = 0; s < 3; ++s)
      opposite[{m.tri[3 * t + s], m.tri[3 * t + (s + 1) % 3]}] = m.tri[3 * t + (s + 2) % 3];
  double worst = -PI;
  for (auto &[e, i] : opposite) {
    const int l = opposite.at({e.second, e.first});
    worst = std::max(worst, corner(m.pos(i), m.pos(e.first), m.pos(e.second)) +
                                corner(m.pos(l), m.pos(e.first), m.pos(e.second)) - PI);
  }
  return worst;
}

double smallest_angle(const TriMesh &m)
{
  double s = PI;
  for (int t = 0; t < m.nt(); ++t)
    for (int k = 0; k < 3; ++k)
      s = std::min(s, corner(m.pos(m.tri[3 * t + k]), m.pos(m.tri[3 * t + (k + 1) % 3]),
                             m.pos(m.tri[3 * t + (k + 2) % 3])));
  return s;
}
}    // namespace

TEST(SphereHull, RandomPointsGiveTheirDelaunayTriangulation)
{
  // 300 random points on the unit sphere (fixed LCG): every point a vertex, 2N - 4 outward
  // triangles, and every other point behind each triangle's plane (the hull property, which on
  // the sphere is the empty-circumcircle property)
  const int N = 300;
  std::vector<double> u;
  unsigned long long s = 12345;
  auto rnd = [&]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return (double) (s >> 11) / 9007199254740992.0 * 2 - 1;
  };
  while ((int) u.size() < 3 * N) {
    double p[3] = {rnd(), rnd(), rnd()};
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (r < 0.1 || r > 1) continue;
    for (double &c : p) u.push_back(c / r);
  }
  TriMesh m;
  m.x = u;
  m.tri = sphere_hull(u);
  build_topology(m);
  EXPECT_EQ(m.nt(), 2 * N - 4);
  expect_closed_oriented(m);
  std::vector<int> used(N, 0);
  for (int v : m.tri) used[v] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 1), N);
  int in_front = 0, inward = 0;
  for (int t = 0; t < m.nt(); ++t) {
    const double *a = m.pos(m.tri[3 * t]), *b = m.pos(m.tri[3 * t + 1]), *c = m.pos(m.tri[3 * t + 2]);
    double e[3], f[3], n[3];
    for (int d = 0; d < 3; ++d) {
      e[d] = b[d] - a[d];
      f[d] = c[d] - a[d];
    }
    n[0] = e[1] * f[2] - e[2] * f[1];
    n[1] = e[2] * f[0] - e[0] * f[2];
    n[2] = e[0] * f[1] - e[1] * f[0];
    inward += n[0] * a[0] + n[1] * a[1] + n[2] * a[2] <= 0;
    for (int p = 0; p < N; ++p) {
      const double *q = m.pos(p);
      in_front += n[0] * (q[0] - a[0]) + n[1] * (q[1] - a[1]) + n[2] * (q[2] - a[2]) > 1e-12;
    }
  }
  EXPECT_EQ(inward, 0);
  EXPECT_EQ(in_front, 0);
  EXPECT_LT(worst_delaunay_excess(m), 1e-9);
  // a degenerate input is refused, not triangulated: all points on one great circle
  std::vector<double> ring;
  for (int k = 0; k < 8; ++k) ring.insert(ring.end(), {std::cos(k * PI / 4), std::sin(k * PI / 4), 0.0});
  EXPECT_THROW(sphere_hull(ring), std::runtime_error);
}

TEST(SphereHull, IcosphereVerticesIncludingCocircularOnes)
{
  // the geodesic sphere has many (near-)cocircular quadruples: the hull must still be closed
  const TriMesh ico = icosphere(4);
  TriMesh m;
  m.x = ico.x;
  m.tri = sphere_hull(ico.x);
  build_topology(m);
  EXPECT_EQ(m.nt(), ico.nt());
  expect_closed_oriented(m);
  EXPECT_LT(worst_delaunay_excess(m), 1e-9);
}

TEST(DelaunayFlips, UndoesAFlipAndMakesTheMappedSphereDelaunay)
{
  // one edge of the (Delaunay) frequency-2 sphere flipped by hand: exactly that flip is undone
  TriMesh m = icosphere(2);
  const TriMesh ref = m;
  {
    const int *q = &m.dihedral[0];    // triangles (i, j, k), (k, j, l)
    const int i = q[0], j = q[1], k = q[2], l = q[3];
    int t1 = -1, t2 = -1;
    for (int t = 0; t < m.nt(); ++t) {
      std::vector<int> v(m.tri.begin() + 3 * t, m.tri.begin() + 3 * t + 3);
      std::sort(v.begin(), v.end());
      std::vector<int> a = {i, j, k}, b = {j, k, l};
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      if (v == a) t1 = t;
      if (v == b) t2 = t;
    }
    ASSERT_GE(t1, 0);
    ASSERT_GE(t2, 0);
    const int x[3] = {i, j, l}, y[3] = {i, l, k};
    std::copy(x, x + 3, &m.tri[3 * t1]);
    std::copy(y, y + 3, &m.tri[3 * t2]);
  }
  EXPECT_GT(worst_delaunay_excess(m), 0.1);
  EXPECT_EQ(delaunay_flips(m), 1);
  expect_closed_oriented(m);
  EXPECT_EQ(m.edge, ref.edge);    // the same edge set again
  EXPECT_LT(worst_delaunay_excess(m), 1e-9);

  // the icosphere mapped onto the biconcave disc is not Delaunay there; flipping makes it so
  TriMesh b = biconcave(8, 0);
  const double before = worst_delaunay_excess(b);
  const int flips = delaunay_flips(b);
  std::printf("[ measured ] mapped 642-vertex icosphere: %d flips, worst angle-sum excess %.3f -> "
              "%.1e rad\n", flips, before, worst_delaunay_excess(b));
  EXPECT_GT(before, 0.0);
  EXPECT_GT(flips, 0);
  expect_closed_oriented(b);
  EXPECT_LT(worst_delaunay_excess(b), 1e-9);
  EXPECT_EQ(delaunay_flips(b), 0);
}

TEST(Spread, ExactCountOnTheSurfaceDelaunayAndEven)
{
  const EvansFung ef;
  for (int nv : {162, 613}) {
    const TriMesh m = spread_biconcave(nv, ef);
    ASSERT_EQ(m.nv(), nv);
    expect_closed_oriented(m);
    EXPECT_EQ(m.nv() - m.ne() + m.nt(), 2);
    const MeshStats st = mesh_stats(m);
    double off = 0.0;
    for (int v = 0; v < m.nv(); ++v) off = std::max(off, off_surface(ef, m.pos(v)));
    std::vector<int> valence(nv, 0);
    for (int e : m.edge) ++valence[e];
    int odd = 0, v5 = 0, v7 = 0;
    for (int c : valence) {
      odd += c < 5 || c > 7;
      v5 += c == 5;
      v7 += c == 7;
    }
    const double spread = st.edge_std / st.edge_mean, amin = smallest_angle(m) * 180 / PI;
    std::printf("[ measured ] spread nv=%d: A %.3f (%+.2f%%) V %.3f (%+.2f%%) edge std %.1f%% max/min "
                "%.2f, smallest angle %.1f deg, valence 5: %d 7: %d other: %d\n", nv, st.area,
                100 * (st.area / AREA_REF - 1), st.volume, 100 * (st.volume / VOLUME_REF - 1),
                100 * spread, st.edge_max / st.edge_min, amin, v5, v7, odd);
    EXPECT_LT(off, 1e-9) << "vertices off the surface";
    EXPECT_LT(worst_delaunay_excess(m), 1e-9);
    EXPECT_EQ(odd, 0);
    EXPECT_EQ(v5 - v7, 12);    // Euler: sum (6 - valence) = 12 on a closed surface
    EXPECT_LT(spread, 0.08);
    EXPECT_GT(amin, 30.0);
    EXPECT_NEAR((st.z_max - st.z_min) / TMAX_REF, 1.0, 0.01);
    if (nv > 500) {
      // half the icosphere's spread (11% after 20 sweeps at 642), same geometric accuracy
      EXPECT_LT(spread, 0.06);
      EXPECT_NEAR(st.area / AREA_REF, 1.0, 0.02);
      EXPECT_NEAR(st.volume / VOLUME_REF, 1.0, 0.02);
      // the affine shear modulus of the mean-edge mapping, mu0 (<l>/l_eq)^2: within 1.5% of
      // mu0 (the smoothed 642-vertex icosphere: +4.0%)
      const double aff = std::pow(st.edge_mean / membrane::mean_edge_length(st.area, m.nv()), 2);
      std::printf("[ measured ] spread nv=%d: affine shear modulus mu0 x %.4f\n", nv, aff);
      EXPECT_LT(std::fabs(aff - 1.0), 0.015);
      EXPECT_LT(v5 + v7, 0.1 * nv);
    }
  }
}

TEST(Spread, DeterministicPerSeedAndValidated)
{
  const EvansFung ef;
  const TriMesh a = spread_biconcave(200, ef, 1000), b = spread_biconcave(200, ef, 1000);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.tri, b.tri);
  const TriMesh c = spread_biconcave(200, ef, 1000, 7);
  EXPECT_NE(a.x, c.x);
  expect_closed_oriented(c);
  EXPECT_THROW(spread_biconcave(11, ef), std::invalid_argument);
}
