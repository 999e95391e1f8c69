// Inside/outside indicator (core/indicator): every node's flag against an independent
// generalized winding number (solid-angle sum, computed here), the flagged volume against the
// polyhedral volume with the lattice-point discrepancy of a randomly placed ball as the derived
// bound, rows through vertices and along edges, periodic and Lees-Edwards wrap against the same
// cell in the middle, decomposition into blocks, incremental against from-scratch updates, and
// two cells one lattice spacing apart.
#include "indicator.h"
#include "rbc_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

using namespace bloodlb;

namespace {
constexpr double PI = 3.14159265358979323846;

struct Cell {
  std::vector<double> x;
  std::vector<int> tri;
};

Cell from_trimesh(const mesh::TriMesh &m) { return {m.x, m.tri}; }

Cell sphere(double R)
{
  Cell c = from_trimesh(mesh::icosphere(8));    // 642 vertices, like a 613-vertex cell
  for (double &v : c.x) v *= R;
  return c;
}

const Cell &rbc613()
{
  // 1000 relaxation steps instead of the tool's 4000: the same kind of mesh in a quarter of the time
  static const Cell c = from_trimesh(mesh::spread_biconcave(613, mesh::EvansFung(), 1000));
  return c;
}

double volume(const Cell &c)
{
  double v = 0;
  for (std::size_t t = 0; t < c.tri.size(); t += 3) {
    const double *a = &c.x[3 * c.tri[t]], *b = &c.x[3 * c.tri[t + 1]], *d = &c.x[3 * c.tri[t + 2]];
    v += a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) + a[2] * (b[0] * d[1] - b[1] * d[0]);
  }
  return v / 6.0;
}

// Generalized winding number: sum of the triangles' signed solid angles (Van Oosterom &
// Strackee) over 4 pi; an integer off the surface, the crossing-free definition of inside.
double winding(const Cell &c, const double p[3])
{
  double sum = 0;
  for (std::size_t t = 0; t < c.tri.size(); t += 3) {
    double a[3], b[3], d[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = c.x[3 * c.tri[t] + k] - p[k];
      b[k] = c.x[3 * c.tri[t + 1] + k] - p[k];
      d[k] = c.x[3 * c.tri[t + 2] + k] - p[k];
    }
    const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    const double ld = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double det = a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) +
                       a[2] * (b[0] * d[1] - b[1] * d[0]);
    const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const double ad = a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
    const double bd = b[0] * d[0] + b[1] * d[1] + b[2] * d[2];
    sum += 2.0 * std::atan2(det, la * lb * ld + ab * ld + ad * lb + bd * la);
  }
  return sum / (4 * PI);
}

void random_rotation(std::mt19937_64 &rng, double R[9])
{
  std::normal_distribution<double> N(0, 1);
  double q[4], n = 0;
  for (double &v : q) {
    v = N(rng);
    n += v * v;
  }
  n = std::sqrt(n);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                       2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                       2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)};
  std::copy(r, r + 9, R);
}

Cell placed(const Cell &c, const double R[9], const double at[3])
{
  Cell o = c;
  for (std::size_t v = 0; v < c.x.size(); v += 3)
    for (int i = 0; i < 3; ++i)
      o.x[v + i] = at[i] + R[3 * i] * c.x[v] + R[3 * i + 1] * c.x[v + 1] + R[3 * i + 2] * c.x[v + 2];
  return o;
}

// Round to multiples of 2^-24 so that shifts by whole lattice spacings (dx a power of two)
// are exact in floating point and the shifted cell is the same cell.
void dyadic(Cell &c)
{
  for (double &v : c.x) v = std::ldexp(std::round(std::ldexp(v, 24)), -24);
}

void shift(Cell &c, const double d[3])
{
  for (std::size_t v = 0; v < c.x.size(); v += 3)
    for (int i = 0; i < 3; ++i) c.x[v + i] += d[i];
}

struct Cells {
  std::vector<double> x;
  std::vector<int> tri, id;
  void add(const Cell &c, int cid)
  {
    const int off = (int) x.size() / 3;
    x.insert(x.end(), c.x.begin(), c.x.end());
    for (int v : c.tri) tri.push_back(v + off);
    id.insert(id.end(), c.tri.size() / 3, cid);
  }
  CellMeshes view() const
  {
    CellMeshes m;
    m.x = x.data();
    m.nv = (int) x.size() / 3;
    m.tri = tri.data();
    m.tri_cell = id.data();
    m.nt = (int) tri.size() / 3;
    return m;
  }
};

IndicatorGrid box(int nx, int ny, int nz, double dx, double ox, double oy, double oz, double le = 0)
{
  IndicatorGrid g;
  const int N[3] = {nx, ny, nz};
  const double o[3] = {ox, oy, oz};
  for (int d = 0; d < 3; ++d) {
    g.global[d] = g.n[d] = N[d];
    g.origin[d] = o[d];
  }
  g.dx = dx;
  g.le_offset = le;
  return g;
}

// Flags of a single-block indicator, dense over the global lattice.
std::vector<int> flags(const IndicatorGrid &g, const Cells &cs)
{
  Indicator ind(g);
  ind.compute(cs.view());
  return std::vector<int>(ind.cell(), ind.cell() + g.global[0] * g.global[1] * g.global[2]);
}

// Whether p lies on a triangle of c, in exact arithmetic for coordinates that are small
// multiples of 1/2 (the snapped meshes): the solid-angle sum is not reliable on the surface,
// where coplanar triangles give atan2(0, 0).
bool on_surface(const Cell &c, const double p[3])
{
  auto cross = [](const double *u, const double *v, double *w) {
    w[0] = u[1] * v[2] - u[2] * v[1];
    w[1] = u[2] * v[0] - u[0] * v[2];
    w[2] = u[0] * v[1] - u[1] * v[0];
  };
  auto dot = [](const double *u, const double *v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  for (std::size_t t = 0; t < c.tri.size(); t += 3) {
    double a[3], b[3], d[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = c.x[3 * c.tri[t] + k] - p[k];
      b[k] = c.x[3 * c.tri[t + 1] + k] - p[k];
      d[k] = c.x[3 * c.tri[t + 2] + k] - p[k];
    }
    double ab[3], bd[3], da[3], n[3];
    cross(a, b, ab);
    cross(b, d, bd);
    cross(d, a, da);
    if (dot(ab, d) != 0) continue;    // not in the triangle's plane
    for (int k = 0; k < 3; ++k) n[k] = ab[k] + bd[k] + da[k];
    if (dot(n, n) > 0) {
      if (dot(ab, n) >= 0 && dot(bd, n) >= 0 && dot(da, n) >= 0) return true;
      continue;
    }
    // a degenerate (collinear) triangle: on one of its segments
    const double *s[3] = {a, b, d};
    for (int e = 0; e < 3; ++e) {
      const double *u = s[e], *v = s[(e + 1) % 3];
      double w[3];
      cross(u, v, w);
      if (dot(w, w) == 0 && dot(u, v) <= 0) return true;
    }
  }
  return false;
}

struct Check {
  long flagged = 0, surface = 0, wrong = 0;
};

// Every node of the (unwrapped, single-block) lattice against the winding number of cell c.
// Nodes outside c's bounding box must be unflagged; nodes inside it are classified by the
// rounded winding number; nodes within rounding of the surface (non-integral winding) may go
// either way and are counted.
Check check_nodes(const IndicatorGrid &g, const Indicator &ind, const Cell &c, int id, bool exact_surface = false)
{
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t v = 0; v < c.x.size(); v += 3)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c.x[v + d]);
      hi[d] = std::max(hi[d], c.x[v + d]);
    }
  Check r;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const double p[3] = {g.origin[0] + g.dx * i, g.origin[1] + g.dx * j, g.origin[2] + g.dx * k};
        const bool flag = ind.cell_at(i, j, k) == id;
        r.flagged += flag;
        bool in_box = true;
        for (int d = 0; d < 3; ++d) in_box = in_box && p[d] >= lo[d] && p[d] <= hi[d];
        if (!in_box) {
          r.wrong += flag;
          continue;
        }
        const double w = winding(c, p);
        if (std::fabs(w - std::round(w)) > 1e-6) {
          ++r.surface;
          continue;
        }
        if (exact_surface && on_surface(c, p)) {
          ++r.surface;
          continue;
        }
        r.wrong += flag != (std::lround(w) != 0);
      }
  return r;
}

// Mean square lattice-point discrepancy of a ball of radius R (lattice units) at a uniformly
// random position: by Poisson summation N - V = sum_{m != 0} chi^(2 pi m) e^{2 pi i m.t}, so
// Var = sum_{m != 0} |chi^(2 pi m)|^2 with chi^(k) = 4 pi (sin kR - kR cos kR) / k^3. Summed
// to |m| <= M, plus the tail of its asymptote R^2 / (2 pi^2 |m|^4): 2 R^2 / (pi M).
double ball_discrepancy_variance(double R)
{
  const int M = 24;
  double var = 0;
  for (int a = -M; a <= M; ++a)
    for (int b = -M; b <= M; ++b)
      for (int c = -M; c <= M; ++c) {
        const int m2 = a * a + b * b + c * c;
        if (m2 == 0 || m2 > M * M) continue;
        const double k = 2 * PI * std::sqrt((double) m2);
        const double h = 4 * PI * (std::sin(k * R) - k * R * std::cos(k * R)) / (k * k * k);
        var += h * h;
      }
  return var + 2 * R * R / (PI * M);
}

// Random placements of cell (physical units, dx = 1/3 um) in a box with random sub-lattice
// offsets: the flagged count against the polyhedral volume.
std::vector<double> placement_errors(const Cell &c, int n, unsigned seed, int nchecks, long *wrong,
                                     long *surface)
{
  const double dx = 1.0 / 3.0;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const double V = volume(c) / (dx * dx * dx);
  std::vector<double> err;
  for (int s = 0; s < n; ++s) {
    const IndicatorGrid g = box(36, 36, 36, dx, dx * U(rng), dx * U(rng), dx * U(rng));
    double R[9];
    random_rotation(rng, R);
    const double at[3] = {5.0 + U(rng), 5.0 + U(rng), 5.0 + U(rng)};
    const Cell p = placed(c, R, at);
    Cells cs;
    cs.add(p, 3);
    Indicator ind(g);
    ind.compute(cs.view());
    err.push_back((double) ind.count(3) - V);
    if (s < nchecks) {
      const Check r = check_nodes(g, ind, p, 3);
      EXPECT_EQ(r.flagged, ind.count(3));
      *wrong += r.wrong;
      *surface += r.surface;
    }
  }
  return err;
}

}    // namespace

TEST(Indicator, SphereVolumeAndEveryNode)
{
  const double dx = 1.0 / 3.0, R = 8.7 * dx;
  const Cell c = sphere(R);
  const double V = volume(c) / (dx * dx * dx);
  // the ball's discrepancy at the radius of equal volume
  const double sigma = std::sqrt(ball_discrepancy_variance(std::cbrt(3 * V / (4 * PI))));
  EXPECT_GT(sigma, 5.0);
  EXPECT_LT(6 * sigma, 0.02 * V);    // the 2% of the issue is 7 sigma at this radius
  long wrong = 0, surface = 0;
  const int n = 48;
  const std::vector<double> e = placement_errors(c, n, 11, 4, &wrong, &surface);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(surface, 0);
  double mean = 0, ms = 0;
  for (double v : e) {
    EXPECT_LT(std::fabs(v), 6 * sigma) << "flagged - volume";
    mean += v / n;
    ms += v * v / n;
  }
  // unbiased (a fill off by one node per row would be ~ pi R^2 = 240 nodes per placement) and
  // the spread of a random lattice offset: chi^2 / n with n = 48 degrees of freedom lies in
  // [0.48, 1.75] with probability 0.998 (its 0.001 and 0.999 quantiles)
  EXPECT_LT(std::fabs(mean), 4 * sigma / std::sqrt((double) n));
  EXPECT_GT(ms, 0.48 * sigma * sigma);
  EXPECT_LT(ms, 1.75 * sigma * sigma);
}

TEST(Indicator, BiconcaveCellVolumeAndEveryNode)
{
  const Cell &c = rbc613();
  const double dx = 1.0 / 3.0;
  const double V = volume(c) / (dx * dx * dx);
  long wrong = 0, surface = 0;
  const int n = 48;
  const std::vector<double> e = placement_errors(c, n, 12, 4, &wrong, &surface);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(surface, 0);
  double mean = 0, ms = 0;
  for (double v : e) {
    EXPECT_LT(std::fabs(v), 0.02 * V) << "flagged - volume";
    mean += v / n;
    ms += v * v / n;
  }
  // no bias beyond the sampling error of the mean (4 standard errors)
  EXPECT_LT(std::fabs(mean), 4 * std::sqrt(ms / n));
}

namespace {
// Axis-aligned cube [a, b]^3, each face a k x k grid of squares: vertices on nodes, faces in
// lattice planes, edges along rows.
Cell cube(double a, double b, int k)
{
  Cell c;
  auto vid = [&](double x, double y, double z) {
    for (std::size_t v = 0; v < c.x.size(); v += 3)
      if (c.x[v] == x && c.x[v + 1] == y && c.x[v + 2] == z) return (int) v / 3;
    c.x.insert(c.x.end(), {x, y, z});
    return (int) c.x.size() / 3 - 1;
  };
  const double h = (b - a) / k;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          int q[4];
          const double uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
          for (int n = 0; n < 4; ++n) {
            double p[3];
            p[axis] = side ? b : a;
            p[(axis + 1) % 3] = a + h * (i + uv[n][0]);
            p[(axis + 2) % 3] = a + h * (j + uv[n][1]);
            q[n] = vid(p[0], p[1], p[2]);
          }
          // outward: counter-clockwise seen from outside
          if (side)
            c.tri.insert(c.tri.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
          else
            c.tri.insert(c.tri.end(), {q[0], q[2], q[1], q[0], q[3], q[2]});
        }
  return c;
}

Cell octahedron(const double c0[3], double r)
{
  Cell c;
  for (int d = 0; d < 3; ++d)
    for (int s : {1, -1}) {
      double p[3] = {c0[0], c0[1], c0[2]};
      p[d] += s * r;
      c.x.insert(c.x.end(), p, p + 3);
    }
  // vertices 0:+x 1:-x 2:+y 3:-y 4:+z 5:-z
  c.tri = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  return c;
}
}    // namespace

TEST(Indicator, DegenerateRowsThroughVerticesAndEdges)
{
  const IndicatorGrid g = box(24, 24, 24, 1.0, 0, 0, 0);
  // lattice-aligned cube: the half-open rule gives exactly the nodes of [2, 10)^3
  for (int k : {1, 2, 4, 8}) {
    Cells cs;
    cs.add(cube(2, 10, k), 0);
    Indicator ind(g);
    ind.compute(cs.view());
    EXPECT_EQ(ind.count(0), 512) << "cube, " << k << " squares per edge";
    for (int z = 0; z < 24; ++z)
      for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 24; ++x) {
          const bool in = x >= 2 && x < 10 && y >= 2 && y < 10 && z >= 2 && z < 10;
          ASSERT_EQ(ind.cell_at(x, y, z), in ? 0 : -1) << x << " " << y << " " << z;
        }
  }
  // octahedron with every vertex on a row (two of them on nodes), its equator's edges passing
  // through nodes of the rows: strict interior |x|+|y|+|z| < r exactly, plus surface nodes
  for (double cx : {11.0, 11.5, 11.25}) {
    const double c0[3] = {cx, 12, 12};
    const Cell c = octahedron(c0, 6);
    Cells cs;
    cs.add(c, 0);
    Indicator ind(g);
    ind.compute(cs.view());
    long strict = 0, flagged_strict = 0, flagged_out = 0;
    for (int z = 0; z < 24; ++z)
      for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 24; ++x) {
          const double l1 = std::fabs(x - c0[0]) + std::fabs(y - c0[1]) + std::fabs(z - c0[2]);
          const bool f = ind.cell_at(x, y, z) == 0;
          if (l1 < 6 - 1e-12) {
            ++strict;
            flagged_strict += f;
          } else if (l1 > 6 + 1e-12) {
            flagged_out += f;
          }
        }
    EXPECT_EQ(flagged_strict, strict) << "octahedron at x " << cx;
    EXPECT_EQ(flagged_out, 0) << "octahedron at x " << cx;
  }
  // a 642-vertex sphere with every vertex snapped to a row (y, z integers), x on nodes or
  // between them: rows through vertices and along edges everywhere
  for (double xs : {0.0, 0.5}) {
    Cell c = sphere(8.7);
    for (std::size_t v = 0; v < c.x.size(); v += 3) {
      c.x[v] = std::round(c.x[v]) + 12 + xs;
      c.x[v + 1] = std::round(c.x[v + 1]) + 12;
      c.x[v + 2] = std::round(c.x[v + 2]) + 12;
    }
    Cells cs;
    cs.add(c, 0);
    Indicator ind(g);
    ind.compute(cs.view());
    const Check r = check_nodes(g, ind, c, 0, true);
    EXPECT_EQ(r.wrong, 0) << "snapped sphere, x offset " << xs;
    EXPECT_EQ(r.flagged, ind.count(0));
    // snapping puts whole triangles into lattice planes: their nodes may go either way
    EXPECT_NEAR(ind.count(0), volume(c), 0.02 * volume(c));
  }
}

TEST(Indicator, MappingNodeImageAndInverse)
{
  IndicatorGrid g = box(40, 36, 32, 0.5, 0.25, -1.0, 3.0, 3.65);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> I(0, 1000);
  std::uniform_real_distribution<double> J(-0.45, 0.45);
  for (int t = 0; t < 1000; ++t) {
    const int gi[3] = {I(rng) % 40, I(rng) % 36, I(rng) % 32};
    const int img[3] = {I(rng) % 5 - 2, I(rng) % 5 - 2, I(rng) % 5 - 2};
    double p[3];
    node_image(g, gi, img, p);
    // the definition: p = origin + dx (g + (a Nx, b Ny, c Nz)) + b le_offset x
    EXPECT_NEAR(p[0], 0.25 + 0.5 * (gi[0] + 40 * img[0]) + 3.65 * img[1], 1e-12);
    EXPECT_NEAR(p[1], -1.0 + 0.5 * (gi[1] + 36 * img[1]), 1e-12);
    EXPECT_NEAR(p[2], 3.0 + 0.5 * (gi[2] + 32 * img[2]), 1e-12);
    for (int d = 0; d < 3; ++d) p[d] += 0.5 * J(rng);
    int g2[3], i2[3];
    nearest_node(g, p, g2, i2);
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(g2[d], gi[d]);
      EXPECT_EQ(i2[d], img[d]);
    }
  }
}

namespace {
// The flags expected of a cell moved by whole lattice spacings d from a cell in the middle
// (no wrap) with flags `mid`: each node moves by d, wraps, and a node that wraps across y by
// b images moves by -b s in x (s an integer here).
std::vector<int> moved(const std::vector<int> &mid, const int N[3], const int d[3], int s)
{
  std::vector<int> out(mid.size(), -1);
  auto mod = [](long a, long n) { return (int) (((a % n) + n) % n); };
  for (int z = 0; z < N[2]; ++z)
    for (int y = 0; y < N[1]; ++y)
      for (int x = 0; x < N[0]; ++x) {
        const int v = mid[x + N[0] * (y + N[1] * z)];
        if (v < 0) continue;
        const long Y = y + d[1];
        const long b = (Y - mod(Y, N[1])) / N[1];
        const int gx = mod(x + d[0] - b * s, N[0]), gy = mod(Y, N[1]), gz = mod(z + d[2], N[2]);
        out[gx + N[0] * (gy + N[1] * gz)] = v;
      }
  return out;
}
}    // namespace

TEST(Indicator, PeriodicAndLeesEdwardsWrap)
{
  const int N[3] = {40, 36, 32};
  const double dx = 0.5;
  Cell c = rbc613();
  double R[9];
  std::mt19937_64 rng(21);
  random_rotation(rng, R);
  const double mid[3] = {0.25 + dx * 20.3, 0.25 + dx * 18.6, 0.25 + dx * 16.2};
  c = placed(c, R, mid);
  dyadic(c);
  Cells cm;
  cm.add(c, 7);
  // straddling x, y and z at the top, at the bottom, and each alone
  const int moves[][3] = {{18, 17, 15}, {-19, -18, -15}, {19, 0, 0}, {0, 17, 0}, {0, 0, -16}, {18, -17, 16}};
  for (int s : {0, 7, 33}) {
    // offsets equal modulo Nx give the same images
    for (double le_img : {0.0, 1.0, -2.0}) {
      const double le = dx * (s + le_img * N[0]);
      const IndicatorGrid g = box(N[0], N[1], N[2], dx, 0.25, 0.25, 0.25, le);
      const std::vector<int> fm = flags(g, cm);
      long nmid = 0;
      for (int v : fm) nmid += v == 7;
      ASSERT_GT(nmid, 700);    // 94 um^3 / dx^3 = 752
      for (const auto &d : moves) {
        Cell w = c;
        const double sh[3] = {dx * d[0], dx * d[1], dx * d[2]};
        shift(w, sh);
        Cells cw;
        cw.add(w, 7);
        const std::vector<int> fw = flags(g, cw);
        EXPECT_TRUE(fw == moved(fm, N, d, s))
            << "move " << d[0] << " " << d[1] << " " << d[2] << ", s " << s << ", le " << le;
      }
    }
  }
}

namespace {
// A fractional Lees-Edwards offset samples the wrapped part of a cell at shifted x, so it is
// checked node by node: node g is inside iff one of its images (computed here) has winding 1.
void check_images(const IndicatorGrid &g, const std::vector<int> &f, const Cell &c, int id, long *flagged,
                  long *wrong)
{
  const int *N = g.global;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t v = 0; v < c.x.size(); v += 3)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c.x[v + d]);
      hi[d] = std::max(hi[d], c.x[v + d]);
    }
  for (int z = 0; z < N[2]; ++z)
    for (int y = 0; y < N[1]; ++y)
      for (int x = 0; x < N[0]; ++x) {
        const bool flag = f[x + N[0] * (y + N[1] * z)] == id;
        *flagged += flag;
        bool in = false;
        for (int a = -4; a <= 4 && !in; ++a)    // |b le_offset| reaches 2 Nx here
          for (int b = -1; b <= 1 && !in; ++b)
            for (int cc = -1; cc <= 1 && !in; ++cc) {
              const double p[3] = {g.origin[0] + g.dx * (x + a * N[0]) + b * g.le_offset,
                                   g.origin[1] + g.dx * (y + b * N[1]), g.origin[2] + g.dx * (z + cc * N[2])};
              if (p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] || p[1] > hi[1] || p[2] < lo[2] || p[2] > hi[2])
                continue;
              in = std::lround(winding(c, p)) != 0;
            }
        *wrong += flag != in;
      }
}

// The global lattice cut into blocks at the given planes, one indicator each, glued together.
std::vector<int> by_blocks(const IndicatorGrid &g, const Cells &cs, const std::vector<int> cuts[3], bool padded)
{
  const int *N = g.global;
  std::vector<int> out((std::size_t) N[0] * N[1] * N[2], -2);
  for (std::size_t bz = 0; bz + 1 < cuts[2].size(); ++bz)
    for (std::size_t by = 0; by + 1 < cuts[1].size(); ++by)
      for (std::size_t bx = 0; bx + 1 < cuts[0].size(); ++bx) {
        IndicatorGrid b = g;
        b.lo[0] = cuts[0][bx];
        b.lo[1] = cuts[1][by];
        b.lo[2] = cuts[2][bz];
        b.n[0] = cuts[0][bx + 1] - b.lo[0];
        b.n[1] = cuts[1][by + 1] - b.lo[1];
        b.n[2] = cuts[2][bz + 1] - b.lo[2];
        if (padded) {    // a halo-like layout: one padding node on every side, x padded to 8
          b.base = 8 + (b.n[0] + 16) * (1 + (std::size_t) (b.n[1] + 2));
          b.sy = b.n[0] + 16;
          b.sz = b.sy * (b.n[1] + 2);
          b.size = b.sz * (b.n[2] + 2);
        }
        Indicator ind(b);
        ind.compute(cs.view());
        std::vector<char> used(ind.grid().size, 0);
        for (int k = 0; k < b.n[2]; ++k)
          for (int j = 0; j < b.n[1]; ++j)
            for (int i = 0; i < b.n[0]; ++i) {
              out[(b.lo[0] + i) + N[0] * ((b.lo[1] + j) + N[1] * (std::size_t) (b.lo[2] + k))] = ind.cell_at(i, j, k);
              used[ind.index(i, j, k)] = 1;
            }
        for (std::size_t q = 0; q < used.size(); ++q)
          if (!used[q]) {
            EXPECT_EQ(ind.cell()[q], -1) << "padding written";
          }
      }
  return out;
}
}    // namespace

TEST(Indicator, FractionalLeesEdwardsOffsetAndBlocks)
{
  const int N[3] = {40, 36, 32};
  const double dx = 1.0 / 3.0;
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> U(0, 1);
  for (int rep = 0; rep < 2; ++rep) {
    const IndicatorGrid g = box(N[0], N[1], N[2], dx, 0.1, 0.2, 0.3, dx * (N[0] * U(rng) * 3 - N[0]));
    double R[9];
    random_rotation(rng, R);
    // the cell straddles the top y boundary (rep 0) or the bottom one (rep 1), and x and z
    const double at[3] = {0.1 + dx * (N[0] - 2 + U(rng)), 0.2 + dx * (rep ? 1.5 + U(rng) : N[1] - 2 + U(rng)),
                          0.3 + dx * (N[2] - 1 + U(rng))};
    const Cell c = placed(rbc613(), R, at);
    Cells cs;
    cs.add(c, 2);
    const std::vector<int> f = flags(g, cs);
    long flagged = 0, wrong = 0;
    check_images(g, f, c, 2, &flagged, &wrong);
    EXPECT_EQ(wrong, 0) << "le_offset " << g.le_offset;
    EXPECT_NEAR(flagged, volume(c) / (dx * dx * dx), 0.02 * volume(c) / (dx * dx * dx));
    // the same flags from any processor grid, in a padded layout too
    const std::vector<int> c1[3] = {{0, 40}, {0, 17, 36}, {0, 32}};
    const std::vector<int> c2[3] = {{0, 13, 27, 40}, {0, 36}, {0, 5, 32}};
    const std::vector<int> c3[3] = {{0, 20, 40}, {0, 18, 36}, {0, 16, 32}};
    EXPECT_TRUE(by_blocks(g, cs, c1, false) == f);
    EXPECT_TRUE(by_blocks(g, cs, c2, true) == f);
    EXPECT_TRUE(by_blocks(g, cs, c3, true) == f);
  }
}

TEST(Indicator, IncrementalEqualsFromScratch)
{
  const double dx = 1.0 / 3.0;
  IndicatorGrid g = box(64, 88, 48, dx, dx / 2, dx / 2, dx / 2, 2.7);
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> U(-1, 1);
  // four cells on a 2x2 grid in x, y with room to move
  std::vector<Cell> cells;
  for (int i = 0; i < 4; ++i) {
    double R[9];
    random_rotation(rng, R);
    const double at[3] = {dx * (16 + 32 * (i % 2)), dx * (20 + 36 * (i / 2)), dx * 24};
    cells.push_back(placed(rbc613(), R, at));
  }
  Indicator inc(g);
  // the attached phase bytes, written only where runs change, stay (cell >= 0) everywhere
  std::vector<unsigned char> phase((std::size_t) 64 * 88 * 48, 0);
  inc.attach_phase(phase.data());
  for (int step = 0; step < 6; ++step) {
    Cells cs;
    for (int i = 0; i < 4; ++i)
      if (!(step == 3 && i == 1)) cs.add(cells[i], 10 + i);    // cell 11 leaves for one step
    inc.update(cs.view());
    Indicator fresh(g);
    fresh.compute(cs.view());
    ASSERT_EQ(inc.grid().size, (std::size_t) 64 * 88 * 48);
    ASSERT_TRUE(std::equal(inc.cell(), inc.cell() + inc.grid().size, fresh.cell())) << "step " << step;
    std::size_t bad = 0, inside = 0;
    for (std::size_t n = 0; n < phase.size(); ++n) {
      bad += phase[n] != (inc.cell()[n] >= 0);
      inside += phase[n];
    }
    EXPECT_EQ(bad, 0u) << "step " << step;
    EXPECT_GT(inside, 0u);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(inc.count(10 + i), fresh.count(10 + i));
    EXPECT_EQ(inc.count(11) == 0, step == 3);
    EXPECT_EQ(inc.ncells(), step == 3 ? 3 : 4);    // a cell that left is forgotten
    // move (cell 10 drifts down across y = 0, into the Lees-Edwards image), turn slightly and
    // deform: an affine stretch and a random displacement of every vertex
    for (int i = 0; i < 4; ++i) {
      Cell &c = cells[i];
      double cen[3] = {0, 0, 0};
      const int nv = (int) c.x.size() / 3;
      for (int v = 0; v < nv; ++v)
        for (int d = 0; d < 3; ++d) cen[d] += c.x[3 * v + d] / nv;
      const double th = 0.2 * U(rng), st = 1 + 0.1 * U(rng);
      const double mv[3] = {dx * 2 * U(rng), i == 0 ? -dx * 3 : dx * 2 * U(rng), dx * 2 * U(rng)};
      for (int v = 0; v < nv; ++v) {
        double *p = &c.x[3 * v];
        const double r[3] = {p[0] - cen[0], p[1] - cen[1], p[2] - cen[2]};
        p[0] = cen[0] + mv[0] + st * (std::cos(th) * r[0] - std::sin(th) * r[1]) + 0.05 * dx * U(rng);
        p[1] = cen[1] + mv[1] + (std::sin(th) * r[0] + std::cos(th) * r[1]) / st + 0.05 * dx * U(rng);
        p[2] = cen[2] + mv[2] + r[2] + 0.05 * dx * U(rng);
      }
    }
    inc.set_le_offset(2.7 + 0.9 * step);    // the box tilt moves on
    g.le_offset = 2.7 + 0.9 * step;
  }
}

TEST(Indicator, TwoCellsOneSpacingApart)
{
  const double dx = 1.0 / 3.0, R = 8.7 * dx;
  std::mt19937_64 rng(51);
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  for (int rep = 0; rep < 4; ++rep) {
    const IndicatorGrid g = box(56, 56, 56, dx, dx * U(rng), dx * U(rng), dx * U(rng));
    double dir[3] = {N(rng), N(rng), N(rng)};
    const double l = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double R1[9], R2[9];
    random_rotation(rng, R1);
    random_rotation(rng, R2);
    // biconcave cells face to face along z or spheres, their surfaces one lattice spacing apart
    const bool rbc = rep % 2;
    Cell a, b;
    const double c0[3] = {28 * dx, 28 * dx, 28 * dx};
    if (rbc) {
      const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      double zmax = 0;
      for (std::size_t v = 2; v < rbc613().x.size(); v += 3) zmax = std::max(zmax, rbc613().x[v]);
      const double pa[3] = {c0[0], c0[1], c0[2] - zmax - dx / 2}, pb[3] = {c0[0], c0[1], c0[2] + zmax + dx / 2};
      a = placed(rbc613(), I, pa);
      b = placed(rbc613(), I, pb);
    } else {
      const double h = R + dx / 2 + 0.02 * dx;    // icosphere vertices on radius R, faces inside
      const double pa[3] = {c0[0] - h * dir[0] / l, c0[1] - h * dir[1] / l, c0[2] - h * dir[2] / l};
      const double pb[3] = {c0[0] + h * dir[0] / l, c0[1] + h * dir[1] / l, c0[2] + h * dir[2] / l};
      a = placed(sphere(R), R1, pa);
      b = placed(sphere(R), R2, pb);
    }
    Cells ca, cb, both;
    ca.add(a, 0);
    cb.add(b, 1);
    both.add(a, 0);
    both.add(b, 1);
    const std::vector<int> fa = flags(g, ca), fb = flags(g, cb), f = flags(g, both);
    long na = 0, nb = 0, overlap = 0, mismatch = 0;
    for (std::size_t q = 0; q < f.size(); ++q) {
      na += fa[q] == 0;
      nb += fb[q] == 1;
      overlap += fa[q] == 0 && fb[q] == 1;
      mismatch += f[q] != (fa[q] == 0 ? 0 : fb[q] == 1 ? 1 : -1);
    }
    EXPECT_EQ(overlap, 0) << "rep " << rep;
    EXPECT_EQ(mismatch, 0) << "rep " << rep;
    EXPECT_NEAR(na, volume(a) / (dx * dx * dx), 0.02 * volume(a) / (dx * dx * dx));
    EXPECT_NEAR(nb, volume(b) / (dx * dx * dx), 0.02 * volume(b) / (dx * dx * dx));
    // and the nodes near the gap are right for each cell
    Indicator ind(g);
    ind.compute(both.view());
    EXPECT_EQ(check_nodes(g, ind, a, 0).wrong, 0);
    EXPECT_EQ(check_nodes(g, ind, b, 1).wrong, 0);
  }
}

TEST(Indicator, BadInput)
{
  IndicatorGrid g = box(8, 8, 8, 1.0, 0, 0, 0);
  auto bad = [](IndicatorGrid b) { EXPECT_THROW(Indicator{b}, std::invalid_argument); };
  IndicatorGrid b = g;
  b.n[1] = 0;
  bad(b);
  b = g;
  b.lo[2] = 1;
  bad(b);    // lo + n > global
  b = g;
  b.dx = 0;
  bad(b);
  b = g;
  b.dx = NAN;
  bad(b);
  b = g;
  b.le_offset = INFINITY;
  bad(b);
  b = g;
  b.sy = 4;
  b.sz = 64;
  bad(b);
  b = g;
  b.size = 100;
  bad(b);

  Indicator ind(g);
  Cell c = cube(2, 6, 2);
  Cells cs;
  cs.add(c, 0);
  ind.compute(cs.view());
  EXPECT_EQ(ind.count(0), 64);
  Cells neg = cs;
  neg.id[3] = -1;
  EXPECT_THROW(ind.update(neg.view()), std::invalid_argument);
  Cells oob = cs;
  oob.tri[5] = 1000;
  EXPECT_THROW(ind.update(oob.view()), std::invalid_argument);
  Cells nan = cs;
  nan.x[4] = NAN;
  EXPECT_THROW(ind.update(nan.view()), std::invalid_argument);
  // an open surface: the +x face removed (rows enter at x = 2 and never leave)
  Cells open;
  Cell o = c;
  std::vector<int> keep;
  for (std::size_t t = 0; t < o.tri.size(); t += 3)
    if (!(o.x[3 * o.tri[t]] == 6 && o.x[3 * o.tri[t + 1]] == 6 && o.x[3 * o.tri[t + 2]] == 6))
      keep.insert(keep.end(), {o.tri[t], o.tri[t + 1], o.tri[t + 2]});
  o.tri = keep;
  open.add(o, 0);
  EXPECT_THROW(ind.compute(open.view()), std::invalid_argument);
  // a cell unwrapped wrongly: vertices spread over 2000 lattice spacings
  Cells far = cs;
  far.x[0] += 2000;
  EXPECT_THROW(ind.compute(far.view()), std::invalid_argument);
}
