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
  NX_ = n_[0] + 2 * H;
  NY_ = n_[1] + 2 * H;
  NZ_ = n_[2] + 2 * H;
  u_.assign(3 * NX_ * NY_ * NZ_, 0.0);
}

VelocityOut HaloField::interior_output(double scale)
{
  VelocityOut vo;
  for (int c = 0; c < 3; ++c) vo.u[c] = u_.data() + at(dec_.lo(0), 0, 0) + c;
  vo.sx = 3;
  vo.sy = 3 * NX_;
  vo.sz = 3 * NX_ * NY_;
  vo.scale = scale;
  return vo;
}

void HaloField::clear() { std::fill(u_.begin(), u_.end(), 0.0); }

// The rows of the interior y and z nodes over the whole x extent: each x rank of the same y and
// z coordinates owns a segment. Fill: every rank sends its segment to the others; adjoint: every
// rank sends what it holds on the others' segments to their owners, which add it.
void HaloField::x_rows(bool adjoint)
{
  const int P0 = dec_.P[0];
  if (P0 == 1) return;
  const int ny = n_[1], nz = n_[2];
  const int mylo = dec_.lo(0), mycount = dec_.count(0);
  xsend_.resize(P0);
  xrecv_.resize(P0);
  const int tag = adjoint ? TAG_FIELD_X_REDUCE : TAG_FIELD_X_GATHER;
  NeighbourExchange ex(comm_);
  auto pack = [&](std::vector<double> &b, int x0, int count) {
    b.resize(3 * (std::size_t) count * ny * nz);
    double *p = b.data();
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const double *row = u_.data() + at(x0, j, k);
        p = std::copy(row, row + 3 * count, p);
      }
  };
  for (int p = 0; p < P0; ++p) {
    if (p == dec_.loc[0]) continue;
    const int peer = dec_.rank_of(p, dec_.loc[1], dec_.loc[2]);
    const int plo = dec_.cut[0][p], pcount = dec_.cut[0][p + 1] - plo;
    // fill: I receive p's segment and send mine; adjoint: I send p's segment and receive mine
    xrecv_[p].resize(3 * (std::size_t) (adjoint ? mycount : pcount) * ny * nz);
    ex.recv(peer, tag, xrecv_[p].data(), xrecv_[p].size());
    if (adjoint)
      pack(xsend_[p], plo, pcount);
    else
      pack(xsend_[p], mylo, mycount);
    ex.send(peer, tag, xsend_[p].data(), xsend_[p].size());
  }
  ex.wait();
  for (int p = 0; p < P0; ++p) {
    if (p == dec_.loc[0]) continue;
    const int x0 = adjoint ? mylo : dec_.cut[0][p];
    const int count = adjoint ? mycount : dec_.cut[0][p + 1] - dec_.cut[0][p];
    const double *b = xrecv_[p].data();
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j, b += 3 * count) {
        double *row = u_.data() + at(x0, j, k);
        if (adjoint)
          for (int m = 0; m < 3 * count; ++m) row[m] += b[m];
        else
          std::copy(b, b + 3 * count, row);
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

// One direction of the neighbour exchange of H layers. Along y, a halo across the global
// boundary is the other end's layer seen through the Lees-Edwards shift: each of its nodes is
// interpolated from two owner nodes (image_tap) and its x component jumps; the adjoint spreads
// each halo value back onto the same two nodes with the same weights.
void HaloField::face(int d, double offset, double jump, bool adjoint)
{
  const int P = dec_.P[d], me = dec_.loc[d], Nx = n_[0];
  int c[3] = {dec_.loc[0], dec_.loc[1], dec_.loc[2]};
  c[d] = (me + P - 1) % P;
  const int lower = dec_.rank_of(c[0], c[1], c[2]);
  c[d] = (me + 1) % P;
  const int upper = dec_.rank_of(c[0], c[1], c[2]);
  const int peer[2] = {lower, upper};
  // my low side faces the sheared boundary on the bottom ranks, the high side on the top ones
  const bool across[2] = {d == 1 && me == 0, d == 1 && me == P - 1};
  const LeShift sh = le_shift(offset, Nx);
  const int up = face_tag(adjoint ? TAG_FIELD_REDUCE_UP : TAG_FIELD_FILL_UP, d);
  const int down = face_tag(adjoint ? TAG_FIELD_REDUCE_DOWN : TAG_FIELD_FILL_DOWN, d);
  NeighbourExchange ex(comm_);
  std::size_t count = 0;
  for (int side = 0; side < 2; ++side) {
    int lo[3], hi[3];
    // fill sends interior layers and receives halos; reduce sends halos and adds to interior
    box_ranges(d, lo, hi, side, adjoint);
    count = 3 * (std::size_t) Nx * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    sbuf_[side].assign(count, 0.0);
    rbuf_[side].resize(count);
    double *b = sbuf_[side].data();
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j, b += 3 * Nx) {
        const double *row = u_.data() + at(0, j, k);
        if (!(adjoint && across[side])) {
          std::copy(row, row + 3 * Nx, b);
          continue;
        }
        for (int i = 0; i < Nx; ++i) {
          const ImageTap tp = image_tap(i, side, sh, Nx);
          for (int cc = 0; cc < 3; ++cc) {
            b[3 * tp.a + cc] += tp.wa * row[3 * i + cc];
            b[3 * tp.b + cc] += (1.0 - tp.wa) * row[3 * i + cc];
          }
        }
      }
    // a message received on my low side travelled up from the lower neighbour
    ex.recv(peer[side], side == 0 ? up : down, rbuf_[side].data(), count);
  }
  for (int side = 0; side < 2; ++side) ex.send(peer[side], side == 0 ? down : up, sbuf_[side].data(), count);
  ex.wait();
  for (int side = 0; side < 2; ++side) {
    int lo[3], hi[3];
    box_ranges(d, lo, hi, side, !adjoint);
    const double du = side == 0 ? -jump : jump;    // below the image slides with -U, above +U
    const double *b = rbuf_[side].data();
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j, b += 3 * Nx) {
        double *row = u_.data() + at(0, j, k);
        if (adjoint)
          for (int m = 0; m < 3 * Nx; ++m) row[m] += b[m];
        else if (!across[side])
          std::copy(b, b + 3 * Nx, row);
        else
          for (int i = 0; i < Nx; ++i) {
            const ImageTap tp = image_tap(i, side, sh, Nx);
            for (int cc = 0; cc < 3; ++cc) {
              double v = tp.wa * b[3 * tp.a + cc] + (1.0 - tp.wa) * b[3 * tp.b + cc];
              if (cc == 0) v += du;
              row[3 * i + cc] = v;
            }
          }
      }
  }
}

// The H columns beyond each x end are periodic copies, so that a stencil needs no wrap.
void HaloField::x_wrap(bool adjoint)
{
  const int H = H_, Nx = n_[0];
  for (int k = -H; k < n_[2] + H; ++k)
    for (int j = -H; j < n_[1] + H; ++j) {
      double *row = u_.data() + at(0, j, k);
      double *below = row - 3 * H, *above = row + 3 * Nx;
      if (adjoint) {
        for (int m = 0; m < 3 * H; ++m) {
          row[3 * (Nx - H) + m] += below[m];
          row[m] += above[m];
        }
      } else {
        std::copy(row + 3 * (Nx - H), row + 3 * Nx, below);
        std::copy(row, row + 3 * H, above);
      }
    }
}

void HaloField::fill(double offset, double jump)
{
  x_rows(false);
  face(1, offset, jump, false);
  face(2, 0.0, 0.0, false);
  x_wrap(false);
}

void HaloField::reduce(double offset)
{
  x_wrap(true);
  face(2, 0.0, 0.0, true);
  face(1, offset, 0.0, true);
  x_rows(true);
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

void HaloField::spread(const coupling::AxisStencil &st, const double f[3])
{
  coupling::spread(st, u_.data() + at(0, 0, 0), (std::ptrdiff_t) NX_, (std::ptrdiff_t) (NX_ * NY_), f);
}

}    // namespace bloodlb
