#include "bloodlb_halo_field.h"

#include "bloodlb_comm.h"

#include <algorithm>
#include <stdexcept>

namespace bloodlb {

namespace {
// Halo node at global x index i of a row across the sheared boundary is the image interpolated
// from owner nodes a and b = a+1 (wrapped) with weight wa on a; side 0: below (image at
// x + offset), side 1: above (x - offset). fill reads through it and reduce spreads back
// through it, so the two stay exact adjoints.
struct ImageTap {
  int a, b;
  double wa;
};
ImageTap image_tap(int i, int side, const LeShift &sh, int Nx)
{
  int a = side == 0 ? i + sh.n : i - sh.n - 1;
  a = ((a % Nx) + Nx) % Nx;
  return {a, (a + 1) % Nx, side == 0 ? 1.0 - sh.s : sh.s};
}
}    // namespace

bool HaloField::fits(const Decomposition &dec, int H)
{
  if (dec.N[0] < H) return false;
  for (int d = 1; d < 3; ++d)
    for (int c = 0; c < dec.P[d]; ++c)
      if (dec.cut[d][c + 1] - dec.cut[d][c] < H) return false;
  return true;
}

HaloField::HaloField(MPI_Comm comm, const Decomposition &dec, int H) : comm_(comm), dec_(dec), H_(H)
{
  if (!fits(dec, H)) throw std::invalid_argument("HaloField: a rank has fewer nodes than halo layers");
  n_[0] = dec.N[0];
  for (int d = 1; d < 3; ++d) n_[d] = dec.count(d);
  XP_ = H + (8 - (dec.lo(0) + H) % 8) % 8;
  NX_ = (XP_ + n_[0] + H + 7) / 8 * 8;
  NY_ = n_[1] + 2 * H;
  NZ_ = n_[2] + 2 * H;
  u_.assign(3 * NX_ * NY_ * NZ_, 0.0);
  for (int d = 0; d < 3; ++d) blo_[d] = bhi_[d] = 0;
}

VelocityOut HaloField::interior_output(double scale)
{
  VelocityOut vo;
  for (int c = 0; c < 3; ++c) vo.u[c] = u_.data() + at(dec_.lo(0), 0, 0) + c;
  vo.sx = 3;
  vo.sy = 3 * NX_;
  vo.sz = 3 * NX_ * NY_;
  vo.scale = scale;
  all_dirty_ = true;    // written by the sweep: no box describes it
  return vo;
}

void HaloField::touch(const int lo[3], const int hi[3])
{
  if (lo[0] >= hi[0] || lo[1] >= hi[1] || lo[2] >= hi[2]) return;
  const bool empty = blo_[0] >= bhi_[0];
  for (int d = 0; d < 3; ++d) {
    blo_[d] = empty ? lo[d] : std::min(blo_[d], lo[d]);
    bhi_[d] = empty ? hi[d] : std::max(bhi_[d], hi[d]);
    boxes_.push_back(lo[d]);
  }
  for (int d = 0; d < 3; ++d) boxes_.push_back(hi[d]);
  box_volume_ += (std::size_t) (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
}

bool HaloField::clip(const int lo[3], const int hi[3], int out_lo[3], int out_hi[3]) const
{
  for (int d = 0; d < 3; ++d) {
    out_lo[d] = std::max(lo[d], blo_[d]);
    out_hi[d] = std::min(hi[d], bhi_[d]);
  }
  return out_lo[0] < out_hi[0] && out_lo[1] < out_hi[1] && out_lo[2] < out_hi[2];
}

bool HaloField::use_bounding_box() const
{
  if (blo_[0] >= bhi_[0]) return false;
  return box_volume_ >= (std::size_t) (bhi_[0] - blo_[0]) * (bhi_[1] - blo_[1]) * (bhi_[2] - blo_[2]);
}

void HaloField::clear()
{
  if (all_dirty_) {
    std::fill(u_.begin(), u_.end(), 0.0);
    all_dirty_ = false;
  } else if (blo_[0] < bhi_[0]) {
    const int own0 = dec_.lo(0), own1 = dec_.lo(0) + dec_.count(0);
    const bool bb = use_bounding_box();
    const std::size_t nb = bb ? 1 : boxes_.size() / 6;
    for (std::size_t b = 0; b < nb; ++b) {
      const int *lo = bb ? blo_ : &boxes_[6 * b], *hi = bb ? bhi_ : &boxes_[6 * b + 3];
      for (int k = lo[2]; k < hi[2]; ++k)
        for (int j = lo[1]; j < hi[1]; ++j) {
          double *row = u_.data() + at(0, j, k);
          if (owned_zero_ && j >= 0 && j < n_[1] && k >= 0 && k < n_[2]) {
            // only the parts of the row outside this rank's own x segment
            std::fill(row + 3 * lo[0], row + 3 * std::max(lo[0], std::min(hi[0], own0)), 0.0);
            std::fill(row + 3 * std::min(hi[0], std::max(lo[0], own1)), row + 3 * hi[0], 0.0);
          } else
            std::fill(row + 3 * lo[0], row + 3 * hi[0], 0.0);
        }
    }
  }
  owned_zero_ = false;
  for (int d = 0; d < 3; ++d) blo_[d] = bhi_[d] = 0;
  boxes_.clear();
  box_volume_ = 0;
}

void HaloField::owned_runs(std::vector<int> &runs) const
{
  const int own_lo[3] = {dec_.lo(0), 0, 0}, own_hi[3] = {dec_.lo(0) + dec_.count(0), n_[1], n_[2]};
  const bool bb = all_dirty_ || use_bounding_box();
  const std::size_t nb = bb ? 1 : boxes_.size() / 6;
  for (std::size_t b = 0; b < nb; ++b) {
    const int *lo = all_dirty_ ? own_lo : bb ? blo_ : &boxes_[6 * b];
    const int *hi = all_dirty_ ? own_hi : bb ? bhi_ : &boxes_[6 * b + 3];
    int l[3], h[3];
    for (int d = 0; d < 3; ++d) {
      l[d] = std::max(lo[d], own_lo[d]);
      h[d] = std::min(hi[d], own_hi[d]);
    }
    if (l[0] >= h[0] || l[1] >= h[1] || l[2] >= h[2]) continue;
    for (int k = l[2]; k < h[2]; ++k)
      for (int j = l[1]; j < h[1]; ++j) runs.insert(runs.end(), {l[0], h[0], j, k});
  }
}

void HaloField::owned_chunks(ChunkedForce &out, double scale)
{
  runs_.clear();
  owned_runs(runs_);
  out.build(u_.data() + at(dec_.lo(0), 0, 0), (std::ptrdiff_t) NX_, (std::ptrdiff_t) (NX_ * NY_), runs_, dec_.lo(0),
            scale);
  owned_zero_ = !all_dirty_;
}

void HaloField::row_hulls(const int lo[3], const int hi[3], std::vector<int> &rows)
{
  rows.clear();
  if (blo_[0] >= bhi_[0]) return;
  if (use_bounding_box()) {
    int bb[6];
    for (int d = 0; d < 3; ++d) {
      bb[d] = blo_[d];
      bb[3 + d] = bhi_[d];
    }
    hulls(lo, hi, bb, 1, rows);
  } else
    hulls(lo, hi, boxes_.data(), boxes_.size() / 6, rows);
}

void HaloField::need_hulls(const int lo[3], const int hi[3], std::vector<int> &rows)
{
  rows.clear();
  hulls(lo, hi, need_.data(), need_.size() / 6, rows);
}

void HaloField::hulls(const int lo[3], const int hi[3], const int *boxes, std::size_t nb, std::vector<int> &rows)
{
  rows.clear();
  if (lo[0] >= hi[0] || lo[1] >= hi[1] || lo[2] >= hi[2] || nb == 0) return;
  const int ny = hi[1] - lo[1];
  hull_.assign(2 * (std::size_t) ny * (hi[2] - lo[2]), 0);    // x0, x1 per row; empty: x0 >= x1
  for (std::size_t b = 0; b < nb; ++b) {
    const int *bl = boxes + 6 * b, *bh = boxes + 6 * b + 3;
    int l[3], h[3];
    for (int d = 0; d < 3; ++d) {
      l[d] = std::max(bl[d], lo[d]);
      h[d] = std::min(bh[d], hi[d]);
    }
    if (l[0] >= h[0] || l[1] >= h[1] || l[2] >= h[2]) continue;
    for (int k = l[2]; k < h[2]; ++k)
      for (int j = l[1]; j < h[1]; ++j) {
        int *x = &hull_[2 * ((std::size_t) (j - lo[1]) + (std::size_t) ny * (k - lo[2]))];
        if (x[0] >= x[1]) {
          x[0] = l[0];
          x[1] = h[0];
        } else {
          x[0] = std::min(x[0], l[0]);
          x[1] = std::max(x[1], h[0]);
        }
      }
  }
  for (int k = lo[2]; k < hi[2]; ++k)
    for (int j = lo[1]; j < hi[1]; ++j) {
      const int *x = &hull_[2 * ((std::size_t) (j - lo[1]) + (std::size_t) ny * (k - lo[2]))];
      if (x[0] < x[1]) rows.insert(rows.end(), {x[0], x[1], j, k});
    }
}

namespace {
// values of a box's nodes, 3 per node
std::size_t box_values(const int lo[3], const int hi[3])
{
  return 3 * (std::size_t) (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
}
}    // namespace

// The rows of the interior y and z nodes over the whole x extent: each x rank of the same y and
// z coordinates owns a segment, and sends it to the others.
void HaloField::x_rows()
{
  const int P0 = dec_.P[0];
  if (P0 == 1) return;
  const int ny = n_[1], nz = n_[2];
  const int mylo = dec_.lo(0), mycount = dec_.count(0);
  xsend_.resize(1);
  xrecv_.resize(P0);
  xsend_[0].resize(3 * (std::size_t) mycount * ny * nz);
  double *p = xsend_[0].data();
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const double *row = u_.data() + at(mylo, j, k);
      p = std::copy(row, row + 3 * mycount, p);
    }
  NeighbourExchange ex(comm_);
  for (int q = 0; q < P0; ++q) {
    if (q == dec_.loc[0]) continue;
    const int peer = dec_.rank_of(q, dec_.loc[1], dec_.loc[2]);
    xrecv_[q].resize(3 * (std::size_t) (dec_.cut[0][q + 1] - dec_.cut[0][q]) * ny * nz);
    ex.recv(peer, TAG_FIELD_X_GATHER, xrecv_[q].data(), xrecv_[q].size());
    ex.send(peer, TAG_FIELD_X_GATHER, xsend_[0].data(), xsend_[0].size());
  }
  ex.wait();
  for (int q = 0; q < P0; ++q) {
    if (q == dec_.loc[0]) continue;
    const int x0 = dec_.cut[0][q], count = dec_.cut[0][q + 1] - x0;
    const double *b = xrecv_[q].data();
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j, b += 3 * count) std::copy(b, b + 3 * count, u_.data() + at(x0, j, k));
  }
}

// Adjoint of x_rows: what a rank holds on another's segment goes to that owner, which adds it.
// A message is a row count, then per row (x0, x1, j, k) and its values: only the rows that what
// spread and reduce wrote reaches, over their x extent.
void HaloField::x_rows_reduce()
{
  const int P0 = dec_.P[0];
  if (P0 == 1) return;
  const int ny = n_[1], nz = n_[2];
  xsend_.resize(P0);
  xrecv_.resize(P0);
  NeighbourExchange ex(comm_);
  for (int q = 0; q < P0; ++q) {
    if (q == dec_.loc[0]) continue;
    const int peer = dec_.rank_of(q, dec_.loc[1], dec_.loc[2]);
    const int seg_lo[3] = {dec_.cut[0][q], 0, 0}, seg_hi[3] = {dec_.cut[0][q + 1], ny, nz};
    xrecv_[q].resize(1 + (std::size_t) ny * nz * (4 + 3 * (std::size_t) dec_.count(0)));
    ex.recv(peer, TAG_FIELD_X_REDUCE, xrecv_[q].data(), xrecv_[q].size());
    row_hulls(seg_lo, seg_hi, rows_);
    const std::size_t nr = rows_.size() / 4;
    std::size_t len = 0;
    for (std::size_t r = 0; r < nr; ++r) len += 3 * (std::size_t) (rows_[4 * r + 1] - rows_[4 * r]);
    std::vector<double> &b = xsend_[q];
    b.resize(1 + 4 * nr + len);
    b[0] = (double) nr;
    double *p = b.data() + 1 + 4 * nr;
    for (std::size_t r = 0; r < nr; ++r) {
      const int *row = &rows_[4 * r];
      for (int m = 0; m < 4; ++m) b[1 + 4 * r + m] = row[m];
      const double *src = u_.data() + at(row[0], row[2], row[3]);
      p = std::copy(src, src + 3 * (row[1] - row[0]), p);
    }
    ex.send(peer, TAG_FIELD_X_REDUCE, b.data(), b.size());
  }
  ex.wait();
  for (int q = 0; q < P0; ++q) {
    if (q == dec_.loc[0]) continue;
    const double *h = xrecv_[q].data();
    const std::size_t nr = (std::size_t) h[0];
    const double *b = h + 1 + 4 * nr;
    for (std::size_t r = 0; r < nr; ++r) {
      const int lo[3] = {(int) h[1 + 4 * r], (int) h[3 + 4 * r], (int) h[4 + 4 * r]};
      const int hi[3] = {(int) h[2 + 4 * r], lo[1] + 1, lo[2] + 1};
      const int len = 3 * (hi[0] - lo[0]);
      double *row = u_.data() + at(lo[0], lo[1], lo[2]);
      for (int m = 0; m < len; ++m) row[m] += b[m];
      b += len;
      touch(lo, hi);
    }
  }
}

// Region of a face message along d (1 or 2) over the x extent [0, Nx): side 0 low, 1 high;
// halo: the H halo layers, else the H interior layers next to them. For z the y halos are
// included (y is exchanged first).
void HaloField::box_ranges(int d, int lo[3], int hi[3], int side, bool halo) const
{
  lo[0] = 0;
  hi[0] = n_[0];
  for (int e = 1; e < 3; ++e) {
    lo[e] = e < d ? -H_ : 0;
    hi[e] = e < d ? n_[e] + H_ : n_[e];
  }
  if (halo) {
    lo[d] = side ? n_[d] : -H_;
    hi[d] = side ? n_[d] + H_ : 0;
  } else {
    lo[d] = side ? n_[d] - H_ : 0;
    hi[d] = side ? n_[d] : H_;
  }
}

namespace {
struct Faces {
  int peer[2];
  bool across[2];    // my low side faces the sheared boundary on the bottom ranks, the high side on the top
};
Faces faces(const Decomposition &dec, int d)
{
  const int P = dec.P[d], me = dec.loc[d];
  int c[3] = {dec.loc[0], dec.loc[1], dec.loc[2]};
  Faces f;
  c[d] = (me + P - 1) % P;
  f.peer[0] = dec.rank_of(c[0], c[1], c[2]);
  c[d] = (me + 1) % P;
  f.peer[1] = dec.rank_of(c[0], c[1], c[2]);
  f.across[0] = d == 1 && me == 0;
  f.across[1] = d == 1 && me == P - 1;
  return f;
}
}    // namespace

// One direction of the neighbour exchange of H layers. Along y, a halo across the global
// boundary is the other end's layer seen through the Lees-Edwards shift: each of its nodes is
// interpolated from two owner nodes (image_tap) and its x component jumps.
void HaloField::face(int d, double offset, double jump)
{
  const int Nx = n_[0];
  const Faces fc = faces(dec_, d);
  const LeShift sh = le_shift(offset, Nx);
  const int up = face_tag(TAG_FIELD_FILL_UP, d), down = face_tag(TAG_FIELD_FILL_DOWN, d);
  NeighbourExchange ex(comm_);
  std::size_t count = 0;
  for (int side = 0; side < 2; ++side) {
    int lo[3], hi[3];
    box_ranges(d, lo, hi, side, false);
    count = box_values(lo, hi);
    sbuf_[side].resize(count);
    rbuf_[side].resize(count);
    double *b = sbuf_[side].data();
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j) {
        const double *row = u_.data() + at(0, j, k);
        b = std::copy(row, row + 3 * Nx, b);
      }
    // a message received on my low side travelled up from the lower neighbour
    ex.recv(fc.peer[side], side == 0 ? up : down, rbuf_[side].data(), count);
  }
  for (int side = 0; side < 2; ++side) ex.send(fc.peer[side], side == 0 ? down : up, sbuf_[side].data(), count);
  ex.wait();
  for (int side = 0; side < 2; ++side) {
    int lo[3], hi[3];
    box_ranges(d, lo, hi, side, true);
    const double du = side == 0 ? -jump : jump;    // below the image slides with -U, above +U
    const double *b = rbuf_[side].data();
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j, b += 3 * Nx) {
        double *row = u_.data() + at(0, j, k);
        if (!fc.across[side]) {
          std::copy(b, b + 3 * Nx, row);
          continue;
        }
        for (int i = 0; i < Nx; ++i) {
          const ImageTap tp = image_tap(i, side, sh, Nx);
          for (int c = 0; c < 3; ++c) {
            double v = tp.wa * b[3 * tp.a + c] + (1.0 - tp.wa) * b[3 * tp.b + c];
            if (c == 0) v += du;
            row[3 * i + c] = v;
          }
        }
      }
  }
}

// Adjoint of face: the written part of each halo goes back to the neighbour, which adds it to
// the layers it was filled from; across the sheared boundary each halo value is spread back onto
// the two owner nodes it was interpolated from, with the same weights. A message is a row count,
// then per row (start, length, j, k) in the receiver's frame (the layers along d counted from
// the first it was filled from) and its values: only the halo rows that what spread and reduce
// wrote reaches, over their x extent; across the sheared boundary the extent of the owner nodes
// they were interpolated from (one more node; a start near an end wraps), every owner node's two
// shares summed in one value.
void HaloField::face_reduce(int d, double offset)
{
  const int Nx = n_[0];
  const Faces fc = faces(dec_, d);
  const LeShift sh = le_shift(offset, Nx);
  const int up = face_tag(TAG_FIELD_REDUCE_UP, d), down = face_tag(TAG_FIELD_REDUCE_DOWN, d);
  NeighbourExchange ex(comm_);
  for (int side = 0; side < 2; ++side) {
    int lo[3], hi[3];
    box_ranges(d, lo, hi, side, true);
    const std::size_t slab_rows = (std::size_t) (hi[1] - lo[1]) * (hi[2] - lo[2]);
    rbuf_[side].resize(1 + slab_rows * (4 + 3 * (std::size_t) Nx));
    row_hulls(lo, hi, rows_);
    const std::size_t nr = rows_.size() / 4;
    const bool across = fc.across[side];
    // per row: the first owner node and how many
    std::size_t len = 0;
    for (std::size_t r = 0; r < nr; ++r) {
      int *row = &rows_[4 * r];
      if (across) {
        const int n = row[1] - row[0] + 1;
        if (n >= Nx)
          row[0] = 0, row[1] = Nx;
        else {
          const int s0 = side == 0 ? row[0] + sh.n : row[0] - sh.n - 1;
          row[0] = ((s0 % Nx) + Nx) % Nx;
          row[1] = row[0] + n;    // may pass Nx: wraps
        }
      }
      len += 3 * (std::size_t) (row[1] - row[0]);
    }
    std::vector<double> &b = sbuf_[side];
    b.assign(1 + 4 * nr + len, 0.0);
    b[0] = (double) nr;
    double *p = b.data() + 1 + 4 * nr;
    for (std::size_t r = 0; r < nr; ++r) {
      const int *row = &rows_[4 * r];
      const int j = row[2], k = row[3];
      double *hd = b.data() + 1 + 4 * r;
      hd[0] = row[0];
      hd[1] = row[1] - row[0];
      hd[2] = d == 1 ? j - lo[1] : j;
      hd[3] = d == 2 ? k - lo[2] : k;
      const double *src = u_.data() + at(0, j, k);
      const int n = row[1] - row[0];
      if (!across) {
        p = std::copy(src + 3 * row[0], src + 3 * row[1], p);
        continue;
      }
      // the halo nodes whose taps reach these owner nodes: the row's extent again
      const int s0 = row[0];
      const int i0 = n == Nx ? 0 : (side == 0 ? s0 - sh.n : s0 + sh.n + 1);
      for (int t = 0; t < (n == Nx ? Nx : n - 1); ++t) {
        const int i = ((i0 + t) % Nx + Nx) % Nx;
        const ImageTap tp = image_tap(i, side, sh, Nx);
        const int ea = ((tp.a - s0) % Nx + Nx) % Nx, eb = ((tp.b - s0) % Nx + Nx) % Nx;
        for (int c = 0; c < 3; ++c) {
          p[3 * ea + c] += tp.wa * src[3 * i + c];
          p[3 * eb + c] += (1.0 - tp.wa) * src[3 * i + c];
        }
      }
      p += 3 * n;
    }
    ex.recv(fc.peer[side], side == 0 ? up : down, rbuf_[side].data(), rbuf_[side].size());
  }
  for (int side = 0; side < 2; ++side)
    ex.send(fc.peer[side], side == 0 ? down : up, sbuf_[side].data(), sbuf_[side].size());
  ex.wait();
  for (int side = 0; side < 2; ++side) {
    int lo[3], hi[3];
    box_ranges(d, lo, hi, side, false);
    const double *h = rbuf_[side].data();
    const std::size_t nr = (std::size_t) h[0];
    const double *b = h + 1 + 4 * nr;
    for (std::size_t r = 0; r < nr; ++r) {
      const int s0 = (int) h[1 + 4 * r], n = (int) h[2 + 4 * r];
      const int j = (int) h[3 + 4 * r] + (d == 1 ? lo[1] : 0), k = (int) h[4 + 4 * r] + (d == 2 ? lo[2] : 0);
      double *dst = u_.data() + at(0, j, k);
      const int n1 = std::min(n, Nx - s0);    // up to the row's end, then from its start
      for (int m = 0; m < 3 * n1; ++m) dst[3 * s0 + m] += b[m];
      for (int m = 3 * n1; m < 3 * n; ++m) dst[m - 3 * n1] += b[m];
      b += 3 * n;
      const int tlo[3] = {s0, j, k}, thi[3] = {s0 + n1, j + 1, k + 1};
      touch(tlo, thi);
      if (n > n1) {
        const int wlo[3] = {0, j, k}, whi[3] = {n - n1, j + 1, k + 1};
        touch(wlo, whi);
      }
    }
  }
}

// The H columns beyond each x end are periodic copies, so that a stencil needs no wrap.
void HaloField::x_wrap()
{
  const int H = H_, Nx = n_[0];
  for (int k = -H; k < n_[2] + H; ++k)
    for (int j = -H; j < n_[1] + H; ++j) {
      double *row = u_.data() + at(0, j, k);
      std::copy(row + 3 * (Nx - H), row + 3 * Nx, row - 3 * H);
      std::copy(row, row + 3 * H, row + 3 * Nx);
    }
}

void HaloField::x_wrap_reduce()
{
  const int H = H_, Nx = n_[0];
  if (blo_[0] >= bhi_[0] || (blo_[0] >= 0 && bhi_[0] <= Nx)) return;
  if (!use_bounding_box()) {
    // box by box: the wrapped columns of the boxes that reach beyond an x end are moved (added,
    // then zeroed, so that overlapping boxes add each value once) onto the other end
    const std::size_t nb = boxes_.size() / 6;
    for (std::size_t b = 0; b < nb; ++b) {
      int lo[3], hi[3];
      for (int d = 0; d < 3; ++d) {
        lo[d] = boxes_[6 * b + d];
        hi[d] = boxes_[6 * b + 3 + d];
      }
      for (int side = 0; side < 2; ++side) {
        const int x0 = side ? std::max(lo[0], Nx) : lo[0], x1 = side ? hi[0] : std::min(hi[0], 0);
        if (x0 >= x1) continue;
        const int shift = side ? -Nx : Nx;
        for (int k = lo[2]; k < hi[2]; ++k)
          for (int j = lo[1]; j < hi[1]; ++j) {
            double *row = u_.data() + at(0, j, k);
            for (int m = 3 * x0; m < 3 * x1; ++m) {
              row[m + 3 * shift] += row[m];
              row[m] = 0.0;
            }
          }
        const int tlo[3] = {x0 + shift, lo[1], lo[2]}, thi[3] = {x1 + shift, hi[1], hi[2]};
        touch(tlo, thi);
      }
    }
    return;
  }
  const bool below = blo_[0] < 0, above = bhi_[0] > Nx;
  for (int k = blo_[2]; k < bhi_[2]; ++k)
    for (int j = blo_[1]; j < bhi_[1]; ++j) {
      double *row = u_.data() + at(0, j, k);
      for (int m = 0; m < 3 * H; ++m) {
        if (below) row[3 * (Nx - H) + m] += row[m - 3 * H];
        if (above) row[m] += row[3 * Nx + m];
      }
    }
  const int top[3] = {Nx - H, blo_[1], blo_[2]}, top_hi[3] = {Nx, bhi_[1], bhi_[2]};
  const int bot[3] = {0, blo_[1], blo_[2]}, bot_hi[3] = {H, bhi_[1], bhi_[2]};
  if (below) touch(top, top_hi);
  if (above) touch(bot, bot_hi);
}

void HaloField::need_box(const int lo[3], const int hi[3])
{
  if (lo[0] >= hi[0] || lo[1] >= hi[1] || lo[2] >= hi[2]) return;
  need_.insert(need_.end(), {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]});
}

void HaloField::need(const coupling::AxisStencil &st)
{
  const int hi[3] = {st.lo[0] + st.n, st.lo[1] + st.n, st.lo[2] + st.n};
  need_box(st.lo, hi);
}

namespace {
// An owner range of a halo row across the sheared boundary: the first owner node its image
// taps reach (wrapped) and how many; the whole row when that is all of them.
void owner_range(int x0, int x1, int halo_side, const LeShift &sh, int Nx, int &s0, int &n)
{
  n = x1 - x0 + 1;
  if (n >= Nx) {
    s0 = 0;
    n = Nx;
    return;
  }
  const int a = halo_side == 0 ? x0 + sh.n : x0 - sh.n - 1;
  s0 = ((a % Nx) + Nx) % Nx;
}
// rows as a message: a count, then (x0, x1, j, k) each
void put_rows(std::vector<double> &b, const std::vector<int> &rows)
{
  b.resize(1 + rows.size());
  b[0] = (double) (rows.size() / 4);
  for (std::size_t m = 0; m < rows.size(); ++m) b[1 + m] = rows[m];
}
}    // namespace

// What my halo rows on each side along d need is asked of the neighbour there; what it asks of
// me is where my interior layers must be sent, and is needed here in turn (the earlier stages
// fill it).
void HaloField::ask_face(int d, double offset)
{
  const int Nx = n_[0];
  const Faces fc = faces(dec_, d);
  const LeShift sh = le_shift(offset, Nx);
  const int up = face_tag(TAG_FIELD_NEED_UP, d), down = face_tag(TAG_FIELD_NEED_DOWN, d);
  NeighbourExchange ex(comm_);
  for (int side = 0; side < 2; ++side) {
    int lo[3], hi[3];
    box_ranges(d, lo, hi, side, true);
    need_hulls(lo, hi, mine_[d][side]);
    // in the neighbour's frame: layers along d counted from the first
    std::vector<int> rel = mine_[d][side];
    for (std::size_t r = 0; r < rel.size(); r += 4) rel[r + 1 + d] -= lo[d];
    put_rows(sbuf_[side], rel);
    rbuf_[side].resize(1 + 4 * (std::size_t) (hi[1] - lo[1]) * (hi[2] - lo[2]));
    ex.recv(fc.peer[side], side == 0 ? up : down, rbuf_[side].data(), rbuf_[side].size());
  }
  for (int side = 0; side < 2; ++side)
    ex.send(fc.peer[side], side == 0 ? down : up, sbuf_[side].data(), sbuf_[side].size());
  ex.wait();
  for (int side = 0; side < 2; ++side) {
    int lo[3], hi[3];
    box_ranges(d, lo, hi, side, false);
    const double *h = rbuf_[side].data();
    const std::size_t nr = (std::size_t) h[0];
    std::vector<int> &asked = asked_[d][side];
    asked.resize(4 * nr);
    for (std::size_t r = 0; r < nr; ++r) {
      int *row = &asked[4 * r];
      for (int m = 0; m < 4; ++m) row[m] = (int) h[1 + 4 * r + m];
      row[1 + d] += lo[d];
      if (fc.across[side]) {    // the asking halo row is on the neighbour's other side
        int s0, n;
        owner_range(row[0], row[1], 1 - side, sh, Nx, s0, n);
        row[0] = s0;
        row[1] = s0 + n;
      }
      const int wlo[3] = {row[0], row[2], row[3]}, whi[3] = {std::min(row[1], Nx), row[2] + 1, row[3] + 1};
      need_box(wlo, whi);
      if (row[1] > Nx) {
        const int plo[3] = {0, row[2], row[3]}, phi[3] = {row[1] - Nx, row[2] + 1, row[3] + 1};
        need_box(plo, phi);
      }
    }
  }
}

void HaloField::face_needed(int d, double offset, double jump)
{
  const int Nx = n_[0];
  const Faces fc = faces(dec_, d);
  const LeShift sh = le_shift(offset, Nx);
  const int up = face_tag(TAG_FIELD_FILL_UP, d), down = face_tag(TAG_FIELD_FILL_DOWN, d);
  NeighbourExchange ex(comm_);
  for (int side = 0; side < 2; ++side) {
    const std::vector<int> &asked = asked_[d][side];
    std::size_t len = 0;
    for (std::size_t r = 0; r < asked.size(); r += 4) len += 3 * (std::size_t) (asked[r + 1] - asked[r]);
    std::vector<double> &b = sbuf_[side];
    b.resize(len);
    double *p = b.data();
    for (std::size_t r = 0; r < asked.size(); r += 4) {
      const double *row = u_.data() + at(0, asked[r + 2], asked[r + 3]);
      const int x0 = asked[r], x1 = asked[r + 1], n1 = std::min(x1, Nx);
      p = std::copy(row + 3 * x0, row + 3 * n1, p);
      p = std::copy(row, row + 3 * (x1 - n1), p);    // the part past the x end
    }
    const std::vector<int> &mine = mine_[d][side];
    len = 0;
    for (std::size_t r = 0; r < mine.size(); r += 4) {
      int n = mine[r + 1] - mine[r], s0;
      if (fc.across[side]) owner_range(mine[r], mine[r + 1], side, sh, Nx, s0, n);
      len += 3 * (std::size_t) n;
    }
    rbuf_[side].resize(len);
    ex.recv(fc.peer[side], side == 0 ? up : down, rbuf_[side].data(), len);
  }
  for (int side = 0; side < 2; ++side) ex.send(fc.peer[side], side == 0 ? down : up, sbuf_[side].data(), sbuf_[side].size());
  ex.wait();
  for (int side = 0; side < 2; ++side) {
    const double du = side == 0 ? -jump : jump;    // below the image slides with -U, above +U
    const double *b = rbuf_[side].data();
    const std::vector<int> &mine = mine_[d][side];
    for (std::size_t r = 0; r < mine.size(); r += 4) {
      const int x0 = mine[r], x1 = mine[r + 1];
      double *row = u_.data() + at(0, mine[r + 2], mine[r + 3]);
      if (!fc.across[side]) {
        std::copy(b, b + 3 * (x1 - x0), row + 3 * x0);
        b += 3 * (x1 - x0);
        continue;
      }
      int s0, n;
      owner_range(x0, x1, side, sh, Nx, s0, n);
      for (int i = x0; i < x1; ++i) {
        const ImageTap tp = image_tap(i, side, sh, Nx);
        const int ea = ((tp.a - s0) % Nx + Nx) % Nx, eb = ((tp.b - s0) % Nx + Nx) % Nx;
        for (int c = 0; c < 3; ++c) {
          double v = tp.wa * b[3 * ea + c] + (1.0 - tp.wa) * b[3 * eb + c];
          if (c == 0) v += du;
          row[3 * i + c] = v;
        }
      }
      b += 3 * n;
    }
  }
}

// The parts of my interior rows that lie in another x rank's segment are asked of it.
void HaloField::ask_x()
{
  const int P0 = dec_.P[0];
  if (P0 == 1) return;
  const int ny = n_[1], nz = n_[2];
  xmine_.resize(P0);
  xasked_.resize(P0);
  xsend_.resize(P0);
  xrecv_.resize(P0);
  NeighbourExchange ex(comm_);
  for (int q = 0; q < P0; ++q) {
    if (q == dec_.loc[0]) continue;
    const int peer = dec_.rank_of(q, dec_.loc[1], dec_.loc[2]);
    const int seg_lo[3] = {dec_.cut[0][q], 0, 0}, seg_hi[3] = {dec_.cut[0][q + 1], ny, nz};
    need_hulls(seg_lo, seg_hi, xmine_[q]);
    put_rows(xsend_[q], xmine_[q]);
    xrecv_[q].resize(1 + 4 * (std::size_t) ny * nz);
    ex.recv(peer, TAG_FIELD_X_NEED, xrecv_[q].data(), xrecv_[q].size());
    ex.send(peer, TAG_FIELD_X_NEED, xsend_[q].data(), xsend_[q].size());
  }
  ex.wait();
  for (int q = 0; q < P0; ++q) {
    if (q == dec_.loc[0]) continue;
    const double *h = xrecv_[q].data();
    xasked_[q].resize(4 * (std::size_t) h[0]);
    for (std::size_t m = 0; m < xasked_[q].size(); ++m) xasked_[q][m] = (int) h[1 + m];
  }
}

void HaloField::x_rows_needed()
{
  const int P0 = dec_.P[0];
  if (P0 == 1) return;
  NeighbourExchange ex(comm_);
  for (int q = 0; q < P0; ++q) {
    if (q == dec_.loc[0]) continue;
    const int peer = dec_.rank_of(q, dec_.loc[1], dec_.loc[2]);
    const std::vector<int> &asked = xasked_[q], &mine = xmine_[q];
    std::size_t len = 0;
    for (std::size_t r = 0; r < asked.size(); r += 4) len += 3 * (std::size_t) (asked[r + 1] - asked[r]);
    xsend_[q].resize(len);
    double *p = xsend_[q].data();
    for (std::size_t r = 0; r < asked.size(); r += 4) {
      const double *row = u_.data() + at(asked[r], asked[r + 2], asked[r + 3]);
      p = std::copy(row, row + 3 * (asked[r + 1] - asked[r]), p);
    }
    len = 0;
    for (std::size_t r = 0; r < mine.size(); r += 4) len += 3 * (std::size_t) (mine[r + 1] - mine[r]);
    xrecv_[q].resize(len);
    ex.recv(peer, TAG_FIELD_X_GATHER, xrecv_[q].data(), len);
    ex.send(peer, TAG_FIELD_X_GATHER, xsend_[q].data(), xsend_[q].size());
  }
  ex.wait();
  for (int q = 0; q < P0; ++q) {
    if (q == dec_.loc[0]) continue;
    const std::vector<int> &mine = xmine_[q];
    const double *b = xrecv_[q].data();
    for (std::size_t r = 0; r < mine.size(); r += 4) {
      const int n = 3 * (mine[r + 1] - mine[r]);
      std::copy(b, b + n, u_.data() + at(mine[r], mine[r + 2], mine[r + 3]));
      b += n;
    }
  }
}

void HaloField::ask_needed(double offset)
{
  const int H = H_, Nx = n_[0];
  // the wrapped columns asked for are copies of the other x end of the same row
  wrap_rows_.clear();
  const std::size_t nb = need_.size() / 6;
  for (std::size_t b = 0; b < nb; ++b) {
    int *lo = &need_[6 * b], *hi = &need_[6 * b + 3];
    if (lo[0] >= 0 && hi[0] <= Nx) continue;
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j) wrap_rows_.insert(wrap_rows_.end(), {j, k});
    const int below = lo[0] < 0, above = hi[0] > Nx;
    const int jl = lo[1], kl = lo[2], jh = hi[1], kh = hi[2];
    lo[0] = std::max(lo[0], 0);
    hi[0] = std::min(hi[0], Nx);    // (need_box below may move the boxes: lo, hi not used after it)
    if (below) {
      const int l[3] = {Nx - H, jl, kl}, h[3] = {Nx, jh, kh};
      need_box(l, h);
    }
    if (above) {
      const int l[3] = {0, jl, kl}, h[3] = {H, jh, kh};
      need_box(l, h);
    }
  }
  ask_face(2, 0.0);
  ask_face(1, offset);
  ask_x();
}

void HaloField::owned_needed(std::vector<int> &runs) const
{
  const int own_lo[3] = {dec_.lo(0), 0, 0}, own_hi[3] = {dec_.lo(0) + dec_.count(0), n_[1], n_[2]};
  const std::size_t nb = need_.size() / 6;
  for (std::size_t b = 0; b < nb; ++b) {
    int l[3], h[3];
    for (int d = 0; d < 3; ++d) {
      l[d] = std::max(need_[6 * b + d], own_lo[d]);
      h[d] = std::min(need_[6 * b + 3 + d], own_hi[d]);
    }
    if (l[0] >= h[0] || l[1] >= h[1] || l[2] >= h[2]) continue;
    for (int k = l[2]; k < h[2]; ++k)
      for (int j = l[1]; j < h[1]; ++j) runs.insert(runs.end(), {l[0], h[0], j, k});
  }
  // the rows of my segment the other x ranks asked for (in their own need_, not in mine)
  if (dec_.P[0] > 1)
    for (int q = 0; q < dec_.P[0]; ++q)
      if (q != dec_.loc[0]) runs.insert(runs.end(), xasked_[q].begin(), xasked_[q].end());
}

void HaloField::fill_asked(double offset, double jump)
{
  const int H = H_, Nx = n_[0];
  x_rows_needed();
  face_needed(1, offset, jump);
  face_needed(2, 0.0, 0.0);
  for (std::size_t r = 0; r < wrap_rows_.size(); r += 2) {
    double *row = u_.data() + at(0, wrap_rows_[r], wrap_rows_[r + 1]);
    std::copy(row + 3 * (Nx - H), row + 3 * Nx, row - 3 * H);
    std::copy(row, row + 3 * H, row + 3 * Nx);
  }
  need_.clear();
}

void HaloField::fill_needed(double offset, double jump)
{
  ask_needed(offset);
  fill_asked(offset, jump);
}

void HaloField::fill(double offset, double jump)
{
  x_rows();
  face(1, offset, jump);
  face(2, 0.0, 0.0);
  x_wrap();
}

void HaloField::reduce(double offset)
{
  x_wrap_reduce();
  face_reduce(2, 0.0);
  face_reduce(1, offset);
  x_rows_reduce();
}

bool HaloField::stencil(coupling::Kernel k, const double s[3], coupling::AxisStencil &st) const
{
  // (a coarse range first, which NaN fails too, so that the stencil's integer corner is defined)
  for (int d = 0; d < 3; ++d)
    if (!(s[d] >= -H_ - 1.0 && s[d] <= n_[d] + H_)) return false;
  st = coupling::axis_stencil(k, s);
  for (int d = 0; d < 3; ++d)
    if (st.lo[d] < -H_ || st.lo[d] + st.n > n_[d] + H_) return false;
  return true;
}

void HaloField::interpolate(const coupling::AxisStencil &st, double u[3]) const
{
  coupling::interpolate(st, u_.data() + at(0, 0, 0), (std::ptrdiff_t) NX_, (std::ptrdiff_t) (NX_ * NY_), u);
}

void HaloField::prefetch(const coupling::AxisStencil &st, bool write) const
{
  const std::size_t len = 3 * (std::size_t) st.n - 1;
  for (int c = 0; c < st.n; ++c)
    for (int b = 0; b < st.n; ++b) {
      const double *row = u_.data() + at(st.lo[0], st.lo[1] + b, st.lo[2] + c);
      if (write) {
        __builtin_prefetch(row, 1);
        __builtin_prefetch(row + len, 1);
      } else {
        __builtin_prefetch(row, 0);
        __builtin_prefetch(row + len, 0);
      }
    }
}

void HaloField::spread(const coupling::AxisStencil &st, const double f[3])
{
  const int hi[3] = {st.lo[0] + st.n, st.lo[1] + st.n, st.lo[2] + st.n};
  touch(st.lo, hi);
  coupling::spread(st, u_.data() + at(0, 0, 0), (std::ptrdiff_t) NX_, (std::ptrdiff_t) (NX_ * NY_), f);
}

}    // namespace bloodlb
