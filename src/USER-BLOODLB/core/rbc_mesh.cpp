#include "rbc_mesh.h"

#include "membrane.h"
#include "vec3.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

namespace bloodlb {
namespace mesh {

namespace {
constexpr double PI = 3.14159265358979323846;

using vec3::dot;
using vec3::normalise;
using vec3::tri_cross;
}    // namespace

// ---------------------------------------------------------------------------------------------
TriMesh icosphere(int n)
{
  if (n < 1) throw std::invalid_argument("icosphere: frequency must be >= 1");
  // Icosahedron with vertices on the poles: two rings of five at z = +-1/sqrt(5), the lower
  // one turned by 36 degrees.
  std::vector<std::array<double, 3>> c;
  c.push_back({0.0, 0.0, 1.0});
  const double zr = 1.0 / std::sqrt(5.0), rr = 2.0 / std::sqrt(5.0);
  for (int k = 0; k < 5; ++k)
    c.push_back({rr * std::cos(2 * PI * k / 5), rr * std::sin(2 * PI * k / 5), zr});
  for (int k = 0; k < 5; ++k)
    c.push_back({rr * std::cos(2 * PI * (k + 0.5) / 5), rr * std::sin(2 * PI * (k + 0.5) / 5), -zr});
  c.push_back({0.0, 0.0, -1.0});

  // Faces: the triples of mutual nearest neighbours (edge^2 ~ 1.106 on the unit sphere, the next
  // distance^2 ~ 2.89), oriented outwards. Found rather than typed, so no face can be wrong.
  auto d2 = [&](int a, int b) {
    double s = 0;
    for (int d = 0; d < 3; ++d) s += (c[a][d] - c[b][d]) * (c[a][d] - c[b][d]);
    return s;
  };
  std::vector<std::array<int, 3>> faces;
  for (int a = 0; a < 12; ++a)
    for (int b = a + 1; b < 12; ++b)
      for (int cc = b + 1; cc < 12; ++cc)
        if (d2(a, b) < 1.5 && d2(b, cc) < 1.5 && d2(a, cc) < 1.5) {
          double u[3], v[3], w[3];
          for (int d = 0; d < 3; ++d) {
            u[d] = c[b][d] - c[a][d];
            v[d] = c[cc][d] - c[a][d];
          }
          w[0] = u[1] * v[2] - u[2] * v[1];
          w[1] = u[2] * v[0] - u[0] * v[2];
          w[2] = u[0] * v[1] - u[1] * v[0];
          const double out = w[0] * (c[a][0] + c[b][0] + c[cc][0]) +
              w[1] * (c[a][1] + c[b][1] + c[cc][1]) + w[2] * (c[a][2] + c[b][2] + c[cc][2]);
          if (out > 0) faces.push_back({a, b, cc});
          else faces.push_back({a, cc, b});
        }
  if (faces.size() != 20) throw std::logic_error("icosphere: icosahedron construction failed");

  // Grid points of each face, P(i,j) = A + (B-A) i/n + (C-A) j/n. A point on a shared edge or
  // corner is identified by its nonzero barycentric weights on the global corner ids, so
  // neighbouring faces agree on it exactly.
  TriMesh m;
  std::map<std::array<int, 6>, int> index;
  auto vertex = [&](const std::array<int, 3> &f, int i, int j) {
    const int w[3] = {n - i - j, i, j};
    std::array<std::pair<int, int>, 3> cw = {{{f[0], w[0]}, {f[1], w[1]}, {f[2], w[2]}}};
    std::sort(cw.begin(), cw.end());
    std::array<int, 6> key;
    key.fill(-1);
    int nk = 0;
    for (auto &p : cw)
      if (p.second) {
        key[nk++] = p.first;
        key[nk++] = p.second;
      }
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    double p[3];
    for (int d = 0; d < 3; ++d) p[d] = (w[0] * c[f[0]][d] + w[1] * c[f[1]][d] + w[2] * c[f[2]][d]) / n;
    normalise(p);
    const int id = m.nv();
    m.x.insert(m.x.end(), p, p + 3);
    index.emplace(key, id);
    return id;
  };
  for (const auto &f : faces)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i) {
        // sub-triangles keep the face's orientation: both are spanned by (B-A) x (C-A)
        const int a = vertex(f, i, j), b = vertex(f, i + 1, j), cc = vertex(f, i, j + 1);
        m.tri.insert(m.tri.end(), {a, b, cc});
        if (i + j < n - 1) {
          const int d = vertex(f, i + 1, j + 1);
          m.tri.insert(m.tri.end(), {b, d, cc});
        }
      }
  build_topology(m);
  return m;
}

int frequency_for_vertices(int nv)
{
  int best = 1;
  for (int n = 1; 10 * n * n + 2 <= 4 * std::max(nv, 12); ++n)
    if (std::abs(10 * n * n + 2 - nv) < std::abs(10 * best * best + 2 - nv)) best = n;
  return best;
}

// ---------------------------------------------------------------------------------------------
void build_topology(TriMesh &m)
{
  struct Half {
    int a, b;    // undirected edge, a < b
    bool forward;    // the triangle traverses a -> b
    int third;
  };
  std::vector<Half> h;
  h.reserve(m.tri.size());
  for (int t = 0; t < m.nt(); ++t)
    for (int s = 0; s < 3; ++s) {
      const int u = m.tri[3 * t + s], v = m.tri[3 * t + (s + 1) % 3], w = m.tri[3 * t + (s + 2) % 3];
      if (u == v || v == w || u == w)
        throw std::runtime_error("mesh: degenerate triangle " + std::to_string(t));
      h.push_back({std::min(u, v), std::max(u, v), u < v, w});
    }
  std::sort(h.begin(), h.end(), [](const Half &p, const Half &q) {
    return p.a != q.a ? p.a < q.a : (p.b != q.b ? p.b < q.b : p.forward > q.forward);
  });
  m.edge.clear();
  m.dihedral.clear();
  for (std::size_t s = 0; s < h.size();) {
    std::size_t e = s;
    while (e < h.size() && h[e].a == h[s].a && h[e].b == h[s].b) ++e;
    const std::string where = " at edge " + std::to_string(h[s].a) + "-" + std::to_string(h[s].b);
    if (e - s != 2) throw std::runtime_error("mesh: edge not shared by exactly two triangles" + where);
    // sorted forward first: a consistent orientation needs one of each direction
    if (!h[s].forward || h[s + 1].forward)
      throw std::runtime_error("mesh: inconsistent triangle orientation" + where);
    m.edge.insert(m.edge.end(), {h[s].a, h[s].b});
    m.dihedral.insert(m.dihedral.end(), {h[s].third, h[s].a, h[s].b, h[s + 1].third});
    s = e;
  }
}

// ---------------------------------------------------------------------------------------------
void EvansFung::meridian(double eta, double &r, double &z) const
{
  const double s = std::sin(eta), s2 = s * s;
  r = R0 * s;
  z = 0.5 * R0 * std::cos(eta) * (C0 + C2 * s2 + C4 * s2 * s2);
}

void EvansFung::meridian_tangent(double eta, double &dr, double &dz) const
{
  const double s = std::sin(eta), c = std::cos(eta), s2 = s * s;
  dr = R0 * c;
  dz = 0.5 * R0 * (-s * (C0 + C2 * s2 + C4 * s2 * s2) + c * c * (2.0 * C2 * s + 4.0 * C4 * s2 * s));
}

void EvansFung::area_volume(double &area, double &volume) const
{
  // Simpson in eta over the upper half, doubled: dA = 2 pi r |dx/deta|, dV = 2 pi r z dr.
  const int N = 4000;
  const double h = 0.5 * PI / N;
  area = volume = 0.0;
  for (int i = 0; i <= N; ++i) {
    const double eta = i * h, wgt = (i == 0 || i == N) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    double r, z, dr, dz;
    meridian(eta, r, z);
    meridian_tangent(eta, dr, dz);
    area += wgt * 2.0 * PI * r * std::sqrt(dr * dr + dz * dz);
    volume += wgt * 2.0 * PI * r * z * dr;
  }
  area *= 2.0 * h / 3.0;
  volume *= 2.0 * h / 3.0;
}

namespace {
// golden-section minimum of f on [a, b]
template <class F> double golden_min(F f, double a, double b, int iters = 60)
{
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a), fc = f(c), fd = f(d);
  for (int it = 0; it < iters; ++it) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = f(d);
    }
  }
  return 0.5 * (a + b);
}

// argmin of f on [lo, hi]: coarse scan (f may have several local minima), then golden section
template <class F> double global_min(F f, double lo, double hi, int nscan)
{
  int best = 0;
  double fbest = f(lo);
  for (int i = 1; i <= nscan; ++i) {
    const double v = f(lo + (hi - lo) * i / nscan);
    if (v < fbest) {
      fbest = v;
      best = i;
    }
  }
  const double step = (hi - lo) / nscan;
  return golden_min(f, std::max(lo, lo + (best - 1) * step), std::min(hi, lo + (best + 1) * step));
}
}    // namespace

void EvansFung::max_thickness(double &thickness, double &radius) const
{
  const double eta = global_min(
      [&](double e) {
        double r, z;
        meridian(e, r, z);
        return -z;
      },
      0.0, 0.5 * PI, 200);
  double z;
  meridian(eta, radius, z);
  thickness = 2.0 * z;
}

void map_biconcave(TriMesh &m, const EvansFung &ef)
{
  for (int v = 0; v < m.nv(); ++v) {
    double *p = &m.x[3 * v];
    const double s2 = std::min(1.0, p[0] * p[0] + p[1] * p[1]);
    p[2] = 0.5 * ef.R0 * p[2] * (ef.C0 + ef.C2 * s2 + ef.C4 * s2 * s2);
    p[0] *= ef.R0;
    p[1] *= ef.R0;
  }
}

void project_biconcave(const EvansFung &ef, double p[3])
{
  const double rp = std::sqrt(p[0] * p[0] + p[1] * p[1]), zp = p[2];
  const double eta = global_min(
      [&](double e) {
        double r, z;
        ef.meridian(e, r, z);
        return (r - rp) * (r - rp) + (z - zp) * (z - zp);
      },
      0.0, PI, 128);
  double r, z;
  ef.meridian(eta, r, z);
  if (rp > 0.0) {
    p[0] *= r / rp;
    p[1] *= r / rp;
  } else {
    p[0] = r;
    p[1] = 0.0;
  }
  p[2] = z;
}

void smooth_biconcave(TriMesh &m, const EvansFung &ef, int sweeps, double step)
{
  const int nv = m.nv();
  std::vector<double> f(3 * nv), nrm(3 * nv);
  for (int it = 0; it < sweeps; ++it) {
    // unit springs, all with the current mean edge length as rest length
    const std::vector<double> l = edge_lengths(m);
    double L = 0.0;
    for (double e : l) L += e;
    L /= l.size();
    std::fill(f.begin(), f.end(), 0.0);
    for (int e = 0; e < m.ne(); ++e) {
      const int a = m.edge[2 * e], b = m.edge[2 * e + 1];
      const double s = (l[e] - L) / l[e];
      for (int d = 0; d < 3; ++d) {
        const double u = s * (m.x[3 * b + d] - m.x[3 * a + d]);
        f[3 * a + d] += u;
        f[3 * b + d] -= u;
      }
    }
    // area-weighted vertex normals of the current mesh
    std::fill(nrm.begin(), nrm.end(), 0.0);
    for (int t = 0; t < m.nt(); ++t) {
      double n[3];
      tri_cross(m.pos(m.tri[3 * t]), m.pos(m.tri[3 * t + 1]), m.pos(m.tri[3 * t + 2]), n);
      for (int s = 0; s < 3; ++s)
        for (int d = 0; d < 3; ++d) nrm[3 * m.tri[3 * t + s] + d] += n[d];
    }
    for (int v = 0; v < nv; ++v) {
      double *n = &nrm[3 * v], *fv = &f[3 * v], *x = &m.x[3 * v];
      normalise(n);
      const double fn = fv[0] * n[0] + fv[1] * n[1] + fv[2] * n[2];
      for (int d = 0; d < 3; ++d) x[d] += step * (fv[d] - fn * n[d]);
      project_biconcave(ef, x);
    }
  }
}

// ---------------------------------------------------------------------------------------------
void biconcave_normal(const EvansFung &ef, double eta, double phi, double n[3])
{
  double dr, dz;
  ef.meridian_tangent(eta, dr, dz);
  // the meridian tangent (dr, dz) turned by -90 degrees points outwards (z up at eta = 0)
  const double l = std::sqrt(dr * dr + dz * dz);
  n[0] = -dz * std::cos(phi) / l;
  n[1] = -dz * std::sin(phi) / l;
  n[2] = dr / l;
}

std::vector<int> sphere_hull(const std::vector<double> &u)
{
  const int np = (int) u.size() / 3;
  if (np < 4) throw std::runtime_error("sphere_hull: needs at least 4 points");
  auto P = [&](int i) { return &u[3 * i]; };
  // > 0 when p is on the outer side of the plane of (a, b, c), counter-clockwise from outside
  auto orient = [&](int a, int b, int c, int p) {
    double w[3];
    tri_cross(P(a), P(b), P(c), w);
    const double g[3] = {P(p)[0] - P(a)[0], P(p)[1] - P(a)[1], P(p)[2] - P(a)[2]};
    return dot(w, g);
  };
  // seed tetrahedron: 0, the point farthest from 0, the one farthest from their line, the one
  // farthest from their plane
  int s[4] = {0, 0, 0, 0};
  double best = -1;
  for (int i = 1; i < np; ++i) {
    double d = 0;
    for (int k = 0; k < 3; ++k) d += (P(i)[k] - P(0)[k]) * (P(i)[k] - P(0)[k]);
    if (d > best) best = d, s[1] = i;
  }
  best = -1;
  for (int i = 1; i < np; ++i) {
    double c[3];
    tri_cross(P(0), P(s[1]), P(i), c);
    const double d = dot(c, c);
    if (d > best) best = d, s[2] = i;
  }
  best = -1;
  for (int i = 1; i < np; ++i) {
    const double d = std::fabs(orient(0, s[1], s[2], i));
    if (d > best) best = d, s[3] = i;
  }
  if (!(best > 0)) throw std::runtime_error("sphere_hull: points are coplanar");

  std::vector<std::array<int, 3>> face;
  std::vector<char> alive;
  auto add = [&](int a, int b, int c) {
    face.push_back({a, b, c});
    alive.push_back(1);
  };
  // outward: the fourth seed point lies behind every seed face
  const int t[4][3] = {{s[0], s[1], s[2]}, {s[0], s[1], s[3]}, {s[0], s[2], s[3]}, {s[1], s[2], s[3]}};
  const int other[4] = {s[3], s[2], s[1], s[0]};
  for (int k = 0; k < 4; ++k) {
    if (orient(t[k][0], t[k][1], t[k][2], other[k]) < 0) add(t[k][0], t[k][1], t[k][2]);
    else add(t[k][0], t[k][2], t[k][1]);
  }
  // Incremental insertion. A point on the unit sphere is outside the hull of the others unless
  // it repeats one, so some face must see it. The tolerance only decides for (near-)cocircular
  // points, where either diagonal is a valid hull.
  std::vector<std::pair<int, int>> rim;
  std::vector<int> seen;
  for (int p = 0; p < np; ++p) {
    if (p == s[0] || p == s[1] || p == s[2] || p == s[3]) continue;
    seen.clear();
    for (int f = 0; f < (int) face.size(); ++f)
      if (alive[f] && orient(face[f][0], face[f][1], face[f][2], p) > 1e-15) seen.push_back(f);
    if (seen.empty())
      throw std::runtime_error("sphere_hull: point " + std::to_string(p) + " is not on the hull");
    std::set<std::pair<int, int>> dir;
    for (int f : seen)
      for (int k = 0; k < 3; ++k) dir.insert({face[f][k], face[f][(k + 1) % 3]});
    rim.clear();
    for (int f : seen) {
      alive[f] = 0;
      for (int k = 0; k < 3; ++k) {
        const int a = face[f][k], b = face[f][(k + 1) % 3];
        if (!dir.count({b, a})) rim.push_back({a, b});
      }
    }
    for (const auto &e : rim) add(e.first, e.second, p);
  }
  std::vector<int> tri;
  for (std::size_t f = 0; f < face.size(); ++f)
    if (alive[f]) tri.insert(tri.end(), face[f].begin(), face[f].end());
  return tri;
}

namespace {
// interior angle at vertex a of triangle (a, b, c)
double corner_angle(const double *a, const double *b, const double *c)
{
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  double w[3];
  tri_cross(a, b, c, w);
  return std::atan2(std::sqrt(dot(w, w)), dot(u, v));
}
}    // namespace

int delaunay_flips(TriMesh &m, double tol)
{
  build_topology(m);
  std::set<std::pair<int, int>> edges;
  for (int e = 0; e < m.ne(); ++e) edges.insert({m.edge[2 * e], m.edge[2 * e + 1]});
  int flips = 0;
  for (int pass = 0; pass < 1000; ++pass) {
    // triangle of each directed edge, so a flip can find and rewrite both triangles
    std::map<std::pair<int, int>, int> owner;
    for (int t = 0; t < m.nt(); ++t)
      for (int k = 0; k < 3; ++k) owner[{m.tri[3 * t + k], m.tri[3 * t + (k + 1) % 3]}] = t;
    std::vector<char> touched(m.nt(), 0);
    int now = 0;
    for (int e = 0; e < m.ne(); ++e) {
      const int *q = &m.dihedral[4 * e];    // triangles (i, j, k) and (k, j, l)
      const int i = q[0], j = q[1], k = q[2], l = q[3];
      const int t1 = owner.at({j, k}), t2 = owner.at({k, j});
      if (touched[t1] || touched[t2]) continue;    // rewritten in this pass: topology is stale
      const double s = corner_angle(m.pos(i), m.pos(j), m.pos(k)) + corner_angle(m.pos(l), m.pos(k), m.pos(j));
      if (s <= PI + tol) continue;
      const std::pair<int, int> d = {std::min(i, l), std::max(i, l)};
      if (edges.count(d)) continue;    // the flip would duplicate an edge
      // quad i, j, l, k in counter-clockwise order: the new diagonal gives (i, j, l), (i, l, k)
      const int a[3] = {i, j, l}, b[3] = {i, l, k};
      std::copy(a, a + 3, &m.tri[3 * t1]);
      std::copy(b, b + 3, &m.tri[3 * t2]);
      edges.erase({std::min(j, k), std::max(j, k)});
      edges.insert(d);
      touched[t1] = touched[t2] = 1;
      ++now;
    }
    flips += now;
    build_topology(m);
    if (now == 0) return flips;
  }
  throw std::runtime_error("delaunay_flips: no convergence");
}

TriMesh spread_biconcave(int nv, const EvansFung &ef, int iterations, unsigned seed)
{
  if (nv < 12) throw std::invalid_argument("spread_biconcave: needs at least 12 vertices");
  // area enclosed above meridian angle eta, tabulated for the equal-area start
  const int NT = 20000;
  std::vector<double> cum(NT + 1, 0.0);
  auto dA = [&](double eta) {
    double r, z, dr, dz;
    ef.meridian(eta, r, z);
    ef.meridian_tangent(eta, dr, dz);
    return 2.0 * PI * r * std::sqrt(dr * dr + dz * dz);
  };
  for (int i = 1; i <= NT; ++i)
    cum[i] = cum[i - 1] + 0.5 * (dA(PI * (i - 1) / NT) + dA(PI * i / NT)) * PI / NT;
  const double area = cum[NT];
  std::vector<double> eta(nv), phi(nv), x(3 * nv);
  const double golden = PI * (3.0 - std::sqrt(5.0));
  auto place = [&](int v) {
    double r, z;
    ef.meridian(eta[v], r, z);
    x[3 * v] = r * std::cos(phi[v]);
    x[3 * v + 1] = r * std::sin(phi[v]);
    x[3 * v + 2] = z;
  };
  for (int v = 0; v < nv; ++v) {
    const double target = (v + 0.5) / nv * area;
    const int i = (int) (std::lower_bound(cum.begin(), cum.end(), target) - cum.begin());
    const double w = (target - cum[i - 1]) / (cum[i] - cum[i - 1]);
    eta[v] = PI * (i - 1 + w) / NT;
    phi[v] = std::fmod(golden * v, 2.0 * PI);
    place(v);
  }

  // soft repulsion of range rc; a cell list keeps a step O(nv)
  // Coulomb-like repulsion cut smoothly at rc = 3 a_hex: long enough that the density evens out
  // over several neighbours (a contact-range potential leaves a glass with ~50% 5- and
  // 7-fold vertices), short enough for a cell list and for the two faces of the dimple to be
  // told apart by their normals. Annealing noise in the first half lets the lattice heal: at
  // 642 vertices ~12 + 2 x 10 five- and seven-fold vertices remain, edge spread ~5%.
  const double a_hex = std::sqrt(2.0 * area / (std::sqrt(3.0) * nv)), rc = 3.0 * a_hex;
  // xorshift64 from a splitmix64-scrambled seed: the same mesh on every machine
  std::uint64_t rng = 0x9E3779B97F4A7C15ull * (seed + 1ull);
  rng = (rng ^ (rng >> 30)) * 0xBF58476D1CE4E5B9ull;
  rng = (rng ^ (rng >> 27)) * 0x94D049BB133111EBull;
  rng ^= rng >> 31;
  if (rng == 0) rng = 88172645463325252ull;
  auto uniform = [&]() {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double) (rng >> 11) * (1.0 / 9007199254740992.0) - 0.5;
  };
  double zmax = 0, rdummy;
  ef.max_thickness(zmax, rdummy);
  const double lo[3] = {-ef.R0 - rc, -ef.R0 - rc, -0.5 * zmax - rc};
  int nc[3];
  for (int d = 0; d < 3; ++d) nc[d] = std::max(1, (int) std::floor(-2.0 * lo[d] / rc));
  std::vector<int> head(nc[0] * nc[1] * nc[2]), next(nv), cell(3 * nv);
  std::vector<double> f(3 * nv), nrm(3 * nv);
  const double step = 0.2 * a_hex * a_hex;    // a lone neighbour at a_hex moves a point 0.13 a_hex
  for (int it = 0; it < iterations; ++it) {
    std::fill(head.begin(), head.end(), -1);
    for (int v = 0; v < nv; ++v) {
      int id = 0;
      for (int d = 0; d < 3; ++d) {
        cell[3 * v + d] = std::min(nc[d] - 1, std::max(0, (int) ((x[3 * v + d] - lo[d]) / (-2.0 * lo[d]) * nc[d])));
        id = id * nc[d] + cell[3 * v + d];
      }
      next[v] = head[id];
      head[id] = v;
      biconcave_normal(ef, eta[v], phi[v], &nrm[3 * v]);
    }
    std::fill(f.begin(), f.end(), 0.0);
    for (int v = 0; v < nv; ++v) {
      const int *c = &cell[3 * v];
      for (int ox = -1; ox <= 1; ++ox)
        for (int oy = -1; oy <= 1; ++oy)
          for (int oz = -1; oz <= 1; ++oz) {
            const int cx = c[0] + ox, cy = c[1] + oy, cz = c[2] + oz;
            if (cx < 0 || cy < 0 || cz < 0 || cx >= nc[0] || cy >= nc[1] || cz >= nc[2]) continue;
            for (int w = head[(cx * nc[1] + cy) * nc[2] + cz]; w >= 0; w = next[w]) {
              if (w <= v) continue;
              const double dx[3] = {x[3 * v] - x[3 * w], x[3 * v + 1] - x[3 * w + 1], x[3 * v + 2] - x[3 * w + 2]};
              const double r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
              if (r2 >= rc * rc) continue;
              if (nrm[3 * v] * nrm[3 * w] + nrm[3 * v + 1] * nrm[3 * w + 1] + nrm[3 * v + 2] * nrm[3 * w + 2] <= 0)
                continue;
              // force (a/r - a/rc) / r along the separation, zero at rc
              const double r = std::sqrt(r2), g = (a_hex / r - a_hex / rc) / r2;
              for (int d = 0; d < 3; ++d) {
                f[3 * v + d] += g * dx[d];
                f[3 * w + d] -= g * dx[d];
              }
            }
          }
    }
    for (int v = 0; v < nv; ++v) {
      double *p = &x[3 * v];
      const double *n = &nrm[3 * v], *fv = &f[3 * v];
      const double fn = fv[0] * n[0] + fv[1] * n[1] + fv[2] * n[2];
      double mv[3], len = 0;
      for (int d = 0; d < 3; ++d) {
        mv[d] = step * (fv[d] - fn * n[d]);
        len += mv[d] * mv[d];
      }
      len = std::sqrt(len);
      const double cap = 0.1 * a_hex;    // no point jumps past a neighbour
      for (int d = 0; d < 3; ++d) p[d] += len > cap ? mv[d] * cap / len : mv[d];
      const double kick = 0.2 * a_hex * std::max(0.0, 1.0 - 2.0 * it / iterations);
      for (int d = 0; d < 3; ++d) p[d] += kick * uniform();
      // back onto the surface near the old meridian angle (a step moves it < 0.1 a_hex)
      const double rp = std::sqrt(p[0] * p[0] + p[1] * p[1]), zp = p[2];
      if (rp > 0) phi[v] = std::atan2(p[1], p[0]);
      const double wdt = std::min(0.5, 4.0 * a_hex / ef.R0);
      eta[v] = golden_min(
          [&](double e) {
            double r, z;
            ef.meridian(e, r, z);
            return (r - rp) * (r - rp) + (z - zp) * (z - zp);
          },
          std::max(0.0, eta[v] - wdt), std::min(PI, eta[v] + wdt), 50);
      place(v);
    }
  }

  TriMesh m;
  m.x = x;
  std::vector<double> u(3 * nv);
  for (int v = 0; v < nv; ++v) {
    u[3 * v] = std::sin(eta[v]) * std::cos(phi[v]);
    u[3 * v + 1] = std::sin(eta[v]) * std::sin(phi[v]);
    u[3 * v + 2] = std::cos(eta[v]);
  }
  m.tri = sphere_hull(u);
  // The map keeps orientation, so every triangle must face outwards on the cell, before the
  // flips and after them (a flip across the sharply curved rim could fold a pair over).
  auto check_outward = [&](const char *when) {
    for (int t = 0; t < m.nt(); ++t) {
      const int *q = &m.tri[3 * t];
      const double *a = m.pos(q[0]), *b = m.pos(q[1]), *c = m.pos(q[2]);
      double nt[3], ns[3];
      tri_cross(a, b, c, nt);
      biconcave_normal(ef, (eta[q[0]] + eta[q[1]] + eta[q[2]]) / 3.0,
                       std::atan2(a[1] + b[1] + c[1], a[0] + b[0] + c[0]), ns);
      if (dot(nt, ns) <= 0)
        throw std::runtime_error("spread_biconcave: triangle " + std::to_string(t) +
                                 " faces inwards " + when);
    }
  };
  check_outward("after the hull");
  delaunay_flips(m);
  check_outward("after the Delaunay flips");
  return m;
}

void scale_mesh(TriMesh &m, double s)
{
  for (double &v : m.x) v *= s;
}

// ---------------------------------------------------------------------------------------------
MeshStats mesh_stats(const TriMesh &m)
{
  MeshStats st;
  // volume about the vertex centroid: the tetrahedron sum is then free of large cancellations
  double c[3] = {0, 0, 0};
  for (int v = 0; v < m.nv(); ++v)
    for (int d = 0; d < 3; ++d) c[d] += m.x[3 * v + d] / m.nv();
  membrane::AreaVolume av;
  for (int t = 0; t < m.nt(); ++t) {
    double p[3][3];
    for (int s = 0; s < 3; ++s)
      for (int d = 0; d < 3; ++d) p[s][d] = m.x[3 * m.tri[3 * t + s] + d] - c[d];
    membrane::accumulate_area_volume(p[0], p[1], p[2], av);
  }
  st.area = av.area;
  st.volume = av.volume;
  const std::vector<double> l = edge_lengths(m);
  double s = 0, s2 = 0;
  st.edge_min = 1e300;
  st.edge_max = 0;
  for (double e : l) {
    s += e;
    st.edge_min = std::min(st.edge_min, e);
    st.edge_max = std::max(st.edge_max, e);
  }
  st.edge_mean = s / l.size();
  for (double e : l) s2 += (e - st.edge_mean) * (e - st.edge_mean);
  st.edge_std = std::sqrt(s2 / l.size());
  st.z_min = 1e300;
  st.z_max = -1e300;
  for (int v = 0; v < m.nv(); ++v) {
    st.z_min = std::min(st.z_min, m.x[3 * v + 2]);
    st.z_max = std::max(st.z_max, m.x[3 * v + 2]);
  }
  return st;
}

std::vector<double> edge_lengths(const TriMesh &m)
{
  std::vector<double> l(m.ne());
  for (int e = 0; e < m.ne(); ++e) {
    const double *a = m.pos(m.edge[2 * e]), *b = m.pos(m.edge[2 * e + 1]);
    l[e] = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                     (a[2] - b[2]) * (a[2] - b[2]));
  }
  return l;
}

std::vector<double> triangle_areas(const TriMesh &m)
{
  std::vector<double> a(m.nt());
  for (int t = 0; t < m.nt(); ++t)
    a[t] = membrane::triangle_area(m.pos(m.tri[3 * t]), m.pos(m.tri[3 * t + 1]), m.pos(m.tri[3 * t + 2]));
  return a;
}

std::vector<double> dihedral_angles(const TriMesh &m)
{
  std::vector<double> th(m.dihedral.size() / 4);
  for (std::size_t e = 0; e < th.size(); ++e) {
    const int *q = &m.dihedral[4 * e];
    th[e] = membrane::dihedral_theta(m.pos(q[0]), m.pos(q[1]), m.pos(q[2]), m.pos(q[3]));
  }
  return th;
}

}    // namespace mesh
}    // namespace bloodlb
