#include "indicator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bloodlb {

namespace {

constexpr int FIX_BITS = 20;
constexpr double FIX_SCALE = double(1 << FIX_BITS);
// A cell's frame may span at most 2^10 lattice spacings: fixed-point differences then stay
// below 2^30 and the 2x2 determinants below 2^61, exact in int64.
constexpr int64_t MAX_EXTENT = (int64_t) 1 << (10 + FIX_BITS);
constexpr double MAX_COORD = 1099511627776.0;    // 2^40 lattice spacings: fixed point fits int64

long floordiv(long a, long n)
{
  long q = a / n;
  if (a % n != 0 && a < 0) --q;
  return q;
}

// One directed edge a->b of a triangle projected on the (y, z) plane. Its edge function at q,
// w = (by - ay)(qz - az) - (bz - az)(qy - ay), is exact in int64; when q is on the edge's line,
// q is taken perturbed to (qy + e, qz + e^2), which decides by the edge's direction alone
// (d/de of w is -(bz - az), the e^2 term by - ay). The tie sign is antisymmetric in (a, b), so
// the two triangles sharing an edge always agree, and it is nonzero unless a and b project to
// one point (then the triangle has no projected area and is skipped).
struct Edge {
  int64_t ay, az, dy, dz;
  int tie;
  Edge(int64_t ay_, int64_t az_, int64_t by, int64_t bz) : ay(ay_), az(az_), dy(by - ay_), dz(bz - az_)
  {
    const int sz = (dz > 0) - (dz < 0), sy = (dy > 0) - (dy < 0);    // no branches: signs are random
    tie = sz != 0 ? -sz : sy;
  }
  int64_t w(int64_t qy, int64_t qz) const { return dy * (qz - az) - dz * (qy - ay); }
  static int sign(int64_t w, int tie)
  {
    const int s = (w > 0) - (w < 0);
    return s != 0 ? s : tie;
  }
};

void check_grid(const IndicatorGrid &g)
{
  const char *ax = "xyz";
  for (int d = 0; d < 3; ++d) {
    if (g.global[d] < 1)
      throw std::invalid_argument(std::string("Indicator: global[") + ax[d] + "] must be >= 1");
    if (g.n[d] < 1 || g.lo[d] < 0 || g.lo[d] + g.n[d] > g.global[d])
      throw std::invalid_argument(std::string("Indicator: block along ") + ax[d] +
                                  " must satisfy 0 <= lo, 1 <= n, lo + n <= global");
    if (!std::isfinite(g.origin[d]))
      throw std::invalid_argument(std::string("Indicator: origin[") + ax[d] + "] must be finite");
  }
  if (!(g.dx > 0.0) || !std::isfinite(g.dx))
    throw std::invalid_argument("Indicator: dx must be a positive finite number");
  if (!std::isfinite(g.le_offset))
    throw std::invalid_argument("Indicator: le_offset must be finite");
}

}    // namespace

void node_image(const IndicatorGrid &g, const int gi[3], const int img[3], double p[3])
{
  const double s = g.le_offset / g.dx;
  double u[3];
  u[0] = gi[0] + (double) img[0] * g.global[0] + img[1] * s;
  u[1] = gi[1] + (double) img[1] * g.global[1];
  u[2] = gi[2] + (double) img[2] * g.global[2];
  for (int d = 0; d < 3; ++d) p[d] = g.origin[d] + g.dx * u[d];
}

void nearest_node(const IndicatorGrid &g, const double p[3], int gi[3], int img[3])
{
  long m[3];
  m[1] = std::lround((p[1] - g.origin[1]) / g.dx);
  m[2] = std::lround((p[2] - g.origin[2]) / g.dx);
  img[1] = (int) floordiv(m[1], g.global[1]);
  m[0] = std::lround((p[0] - g.origin[0] - img[1] * g.le_offset) / g.dx);
  img[0] = (int) floordiv(m[0], g.global[0]);
  img[2] = (int) floordiv(m[2], g.global[2]);
  for (int d = 0; d < 3; ++d) gi[d] = (int) (m[d] - (long) img[d] * g.global[d]);
}

Indicator::Indicator(const IndicatorGrid &grid) : grid_(grid)
{
  check_grid(grid_);
  if (grid_.sy == 0 && grid_.sz == 0) {
    grid_.sy = (std::size_t) grid_.n[0];
    grid_.sz = grid_.sy * (std::size_t) grid_.n[1];
  }
  if (grid_.sy < (std::size_t) grid_.n[0] || grid_.sz < grid_.sy * (std::size_t) grid_.n[1])
    throw std::invalid_argument("Indicator: strides must satisfy sy >= n[0] and sz >= sy n[1]");
  const std::size_t need = index(grid_.n[0] - 1, grid_.n[1] - 1, grid_.n[2] - 1) + 1;
  if (grid_.size == 0) grid_.size = need;
  if (grid_.size < need)
    throw std::invalid_argument("Indicator: size is smaller than the last node's index + 1");
  cell_.assign(grid_.size, -1);
}

long Indicator::count(int id) const
{
  auto it = cells_.find(id);
  return it == cells_.end() ? 0 : it->second.count;
}

void Indicator::clear()
{
  std::fill(cell_.begin(), cell_.end(), -1);
  if (phase_) std::fill_n(phase_, cell_.size(), (unsigned char) 0);
  cells_.clear();
}

void Indicator::compute(const CellMeshes &m)
{
  clear();
  update(m);
}

// Validate, convert to lattice units and group the triangles by cell.
void Indicator::collect(const CellMeshes &m)
{
  if (m.nv < 0 || m.nt < 0) throw std::invalid_argument("Indicator: negative vertex or triangle count");
  if (m.nt > 0 && (!m.x || !m.tri || !m.tri_cell))
    throw std::invalid_argument("Indicator: null vertex, triangle or cell-ID array");
  // Fixed point once per vertex, in one global frame: only differences within a cell enter the
  // determinants, so their size is bounded by the cell's extent, not by its position.
  P_.resize(3 * (std::size_t) m.nv);
  const double inv = 1.0 / grid_.dx;
  for (int v = 0; v < m.nv; ++v)
    for (int d = 0; d < 3; ++d) {
      const double u = (m.x[3 * v + d] - grid_.origin[d]) * inv;
      if (!(std::fabs(u) < MAX_COORD))
        throw std::invalid_argument("Indicator: vertex " + std::to_string(v) +
                                    " has a non-finite coordinate or one beyond 2^40 lattice spacings");
      P_[3 * v + d] = (int64_t) std::floor(u * FIX_SCALE + 0.5);
    }
  for (auto &c : cells_) {
    c.second.tris.clear();
    c.second.seen = false;
  }
  CellState *cur = nullptr;
  int cur_id = -1;
  for (int t = 0; t < m.nt; ++t) {
    const int id = m.tri_cell[t];
    if (id < 0) throw std::invalid_argument("Indicator: triangle " + std::to_string(t) + " has a negative cell ID");
    for (int k = 0; k < 3; ++k)
      if (m.tri[3 * t + k] < 0 || m.tri[3 * t + k] >= m.nv)
        throw std::invalid_argument("Indicator: triangle " + std::to_string(t) + " has a vertex index out of range");
    if (id != cur_id) {    // triangles usually come grouped by cell: one lookup per group
      cur = &cells_[id];
      cur_id = id;
      cur->seen = true;
    }
    cur->tris.push_back(t);
  }
}

void Indicator::update(const CellMeshes &m)
{
  collect(m);
  std::vector<Run> fresh;
  for (auto it = cells_.begin(); it != cells_.end();) {
    const int id = it->first;
    CellState &c = it->second;
    // clear the previous runs where this cell still holds the node
    for (const Run &r : c.runs) {
      int *p = cell_.data() + r.start;
      for (int i = 0; i < r.len; ++i) p[i] = p[i] == id ? -1 : p[i];    // a select: vectorises
      if (phase_) {
        unsigned char *f = phase_ + r.start;
        for (int i = 0; i < r.len; ++i) f[i] = p[i] >= 0;
      }
    }
    if (!c.seen) {
      it = cells_.erase(it);
      continue;
    }
    runs_of(id, c.tris, m.tri, fresh);
    long cnt = 0;
    for (const Run &r : fresh) {
      std::fill_n(cell_.data() + r.start, r.len, id);
      if (phase_) std::fill_n(phase_ + r.start, r.len, (unsigned char) 1);
      cnt += r.len;
    }
    c.runs.swap(fresh);
    c.count = cnt;
    ++it;
  }
}

void Indicator::runs_of(int id, const std::vector<int> &tris, const int *tri, std::vector<Run> &runs)
{
  runs.clear();
  if (tris.empty()) return;
  const IndicatorGrid &g = grid_;

  // the cell's frame: integer base B at its lower corner
  int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  for (int t : tris)
    for (int k = 0; k < 3; ++k) {
      const int64_t *q = &P_[3 * (std::size_t) tri[3 * t + k]];
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], q[d]);
        hi[d] = std::max(hi[d], q[d]);
      }
    }
  long B[3];
  int64_t BF[3];
  for (int d = 0; d < 3; ++d) {
    if (hi[d] - lo[d] >= MAX_EXTENT - (3 << FIX_BITS))
      throw std::invalid_argument("Indicator: cell " + std::to_string(id) +
                                  " spans more than 1020 lattice spacings (vertices unwrapped per cell?)");
    B[d] = (long) (lo[d] >> FIX_BITS);    // floor, also below zero
    BF[d] = (int64_t) B[d] * ((int64_t) 1 << FIX_BITS);    // B may be negative: no left shift
  }
  const int ny = (int) ((hi[1] - BF[1]) >> FIX_BITS) + 1, nz = (int) ((hi[2] - BF[2]) >> FIX_BITS) + 1;

  // rows of the frame that land in this block, and their Lees-Edwards shift
  const double s = g.le_offset / g.dx;
  yrow_.assign(ny, -1);
  yshift_.assign(ny, 0.0);
  yishift_.assign(ny, 0);
  bool any_y = false, any_z = false;
  for (int y = 0; y < ny; ++y) {
    const long Y = B[1] + y;
    const long b = floordiv(Y, g.global[1]);
    const long gy = Y - b * g.global[1];
    if (gy < g.lo[1] || gy >= g.lo[1] + g.n[1]) continue;
    yrow_[y] = (int) (gy - g.lo[1]);
    double sh = std::fmod(b * s, (double) g.global[0]);
    if (sh < 0) sh += g.global[0];
    const double whole = std::floor(sh);
    yishift_[y] = (int) whole;
    yshift_[y] = sh - whole;
    any_y = true;
  }
  zrow_.assign(nz, -1);
  for (int z = 0; z < nz; ++z) {
    const long Z = B[2] + z;
    const long gz = Z - floordiv(Z, g.global[2]) * g.global[2];
    if (gz < g.lo[2] || gz >= g.lo[2] + g.n[2]) continue;
    zrow_[z] = (int) (gz - g.lo[2]);
    any_z = true;
  }
  if (!any_y || !any_z) return;

  // crossings of every triangle with the rows of its (y, z) box; the test is branch-free (a
  // hit is a coin toss per row, which a branch would mispredict) and every row's candidate is
  // written, the count advancing only on a hit
  std::size_t nc = 0;
  for (int t : tris) {
    const int64_t *p0 = &P_[3 * (std::size_t) tri[3 * t]], *p1 = &P_[3 * (std::size_t) tri[3 * t + 1]],
                  *p2 = &P_[3 * (std::size_t) tri[3 * t + 2]];
    // rows in the triangle's (y, z) box first: most small triangles hold none
    const int64_t ymin = std::min(std::min(p0[1], p1[1]), p2[1]) - BF[1], ymax = std::max(std::max(p0[1], p1[1]), p2[1]) - BF[1];
    const int64_t zmin = std::min(std::min(p0[2], p1[2]), p2[2]) - BF[2], zmax = std::max(std::max(p0[2], p1[2]), p2[2]) - BF[2];
    const int y0 = (int) ((ymin + (1 << FIX_BITS) - 1) >> FIX_BITS), y1 = (int) (ymax >> FIX_BITS);
    const int z0 = (int) ((zmin + (1 << FIX_BITS) - 1) >> FIX_BITS), z1 = (int) (zmax >> FIX_BITS);
    if (y1 < y0 || z1 < z0) continue;
    const Edge e0(p1[1], p1[2], p2[1], p2[2]), e1(p2[1], p2[2], p0[1], p0[2]), e2(p0[1], p0[2], p1[1], p1[2]);
    const int64_t A = e2.w(p2[1], p2[2]);    // twice the projected area, = outward n_x
    if (A == 0) continue;                    // parallel to x: the perturbed rows miss it
    const int want = A > 0 ? 1 : -1;
    const std::size_t need = nc + (std::size_t) (y1 - y0 + 1) * (std::size_t) (z1 - z0 + 1);
    if (cross_.size() < need) cross_.resize(2 * need);
    const double x0 = (double) (p0[0] - BF[0]), dx1 = (double) (p1[0] - p0[0]), dx2 = (double) (p2[0] - p0[0]);
    const double invA = 1.0 / (double) A;
    for (int z = z0; z <= z1; ++z) {
      if (zrow_[z] < 0) continue;
      const int64_t qz = BF[2] + ((int64_t) z << FIX_BITS);
      for (int y = y0; y <= y1; ++y) {
        const int64_t qy = BF[1] + ((int64_t) y << FIX_BITS);
        // w_k: twice the area of the sub-triangle opposite vertex k (barycentric weights x A)
        const int64_t w0 = e0.w(qy, qz), w1 = e1.w(qy, qz), w2 = e2.w(qy, qz);
        const bool hit = (Edge::sign(w0, e0.tie) == want) & (Edge::sign(w1, e1.tie) == want) &
                         (Edge::sign(w2, e2.tie) == want) & (yrow_[y] >= 0);
        Crossing &c = cross_[nc];
        c.x = x0 + ((double) w1 * dx1 + (double) w2 * dx2) * invA;
        c.row = y + ny * z;
        c.sign = -want;    // n_x = A > 0: the row leaves the cell going +x
        nc += hit;
      }
    }
  }
  if (nc == 0) return;

  // bucket by row, then sort each row's few crossings along x
  const int nrows = ny * nz;
  rowcount_.assign(nrows + 1, 0);
  for (std::size_t i = 0; i < nc; ++i) ++rowcount_[cross_[i].row + 1];
  for (int r = 0; r < nrows; ++r) rowcount_[r + 1] += rowcount_[r];
  if (sorted_.size() < nc) sorted_.resize(nc);
  cursor_.assign(rowcount_.begin(), rowcount_.end() - 1);
  for (std::size_t i = 0; i < nc; ++i) sorted_[cursor_[cross_[i].row]++] = cross_[i];

  const int Nx = g.global[0];
  for (int r = 0; r < nrows; ++r) {
    const int b = rowcount_[r], e = rowcount_[r + 1];
    if (b == e) continue;
    for (int i = b + 1; i < e; ++i) {
      const Crossing c = sorted_[i];
      int j = i - 1;
      while (j >= b && sorted_[j].x > c.x) {
        sorted_[j + 1] = sorted_[j];
        --j;
      }
      sorted_[j + 1] = c;
    }
    const int y = r % ny, z = r / ny;
    const std::size_t rowbase = g.base + g.sy * (std::size_t) yrow_[y] + g.sz * (std::size_t) zrow_[z];
    const double fsh = yshift_[y];
    int wind = 0;
    double xin = 0.0;
    for (int i = b; i < e; ++i) {
      const int before = wind;
      wind += sorted_[i].sign;
      if (before == 0 && wind != 0) {
        xin = sorted_[i].x;
      } else if (before != 0 && wind == 0) {
        // nodes k' (frame index plus whole shift) with k' + fsh in [xin, xout)
        long k0 = (long) std::ceil(xin / FIX_SCALE - fsh);
        const long k1 = (long) std::ceil(sorted_[i].x / FIX_SCALE - fsh);
        while (k0 < k1) {
          long gx = B[0] + k0 - yishift_[y];
          gx -= floordiv(gx, Nx) * Nx;
          const long piece = std::min(k1 - k0, (long) Nx - gx);
          const long a = std::max(gx, (long) g.lo[0]), z1 = std::min(gx + piece, (long) (g.lo[0] + g.n[0]));
          if (a < z1) runs.push_back({rowbase + (std::size_t) (a - g.lo[0]), (int) (z1 - a)});
          k0 += piece;
        }
      }
    }
    if (wind != 0)
      throw std::invalid_argument("Indicator: cell " + std::to_string(id) +
                                  " is not a closed surface (a row enters it without leaving)");
  }
}

}    // namespace bloodlb
