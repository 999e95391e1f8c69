#include "bloodlb_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace bloodlb {

std::vector<int> Decomposition::cuts_from_splits(const double *split, int P, int N)
{
  std::vector<int> cut(P + 1);
  cut[0] = 0;
  cut[P] = N;
  // the same expression on every rank for a shared split value, so neighbours agree
  for (int c = 1; c < P; ++c) cut[c] = (int) std::ceil(split[c] * N - 0.5 - 1e-9);
  return cut;
}

DistributedLattice::DistributedLattice(MPI_Comm comm, const Decomposition &dec) :
    comm_(comm), dec_(dec), lat_(dec.count(0), dec.count(1), dec.count(2))
{
  MPI_Comm_rank(comm_, &me_);
  // one rank along x: the sweep keeps the periodic x halo itself (Lattice::set_x_wrap)
  lat_.set_x_wrap(dec_.P[0] == 1);
  lat_.set_x_capture(dec_.P[0] > 1);
}

namespace {
enum { TAG_FACE = 100, TAG_LE_TO_BOTTOM = 200, TAG_LE_TO_TOP = 201 };

// Runs of global x indices (cyclic range [start, start+count) mod N) that fall in [a, b).
std::vector<std::pair<int, int>> le_runs(int start, int count, int N, int a, int b)
{
  std::vector<std::pair<int, int>> pieces, out;
  if (count >= N)
    pieces.emplace_back(0, N);
  else if (start + count <= N)
    pieces.emplace_back(start, start + count);
  else {
    pieces.emplace_back(start, N);
    pieces.emplace_back(0, start + count - N);
  }
  for (auto &p : pieces) {
    const int lo = std::max(p.first, a), hi = std::min(p.second, b);
    if (lo < hi) out.emplace_back(lo, hi);
  }
  return out;
}

std::size_t runs_size(const std::vector<std::pair<int, int>> &runs, int nz)
{
  std::size_t n = 0;
  for (auto &r : runs) n += (std::size_t) (r.second - r.first) * nz * 5;
  return n;
}

// Halo node i of a particle-field row across the sheared boundary is the image interpolated
// from owner nodes a and b = a+1 (wrapped) with weight wa on a; side 0: below (image at
// x + offset), side 1: above (x - offset). velocity_field reads through it and
// reduce_halo_field spreads back through it, so the two stay exact adjoints.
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

void DistributedLattice::exchange(double offset, double U, const Forcing *force)
{
  // order: x (only if the sweep did not already fill it), y including x halos, z including both;
  // with several ranks along x: y on interior x, then x including y halos, then z
  const bool xwrap = lat_.x_wrap();
  if (xwrap && !lat_.x_halo_current()) lat_.periodic_self(0);
  const LeShift sh = le_shift(offset, dec_.N[0]);
  if (sh.n == 0 && sh.s == 0.0 && U == 0.0)
    exchange_dim(1);
  else
    exchange_y_lees_edwards(offset, U, force);
  if (!xwrap) exchange_dim(0);
  exchange_dim(2);
}

void DistributedLattice::exchange_dim(int d)
{
  if (dec_.P[d] == 1) {
    lat_.periodic_self(d);
    return;
  }
  int c[3] = {dec_.loc[0], dec_.loc[1], dec_.loc[2]};
  c[d] = (dec_.loc[d] + dec_.P[d] - 1) % dec_.P[d];
  const int lower = dec_.rank_of(c[0], c[1], c[2]);
  c[d] = (dec_.loc[d] + 1) % dec_.P[d];
  const int upper = dec_.rank_of(c[0], c[1], c[2]);

  const std::size_t n = lat_.face_size(d);
  sendlo_.resize(n);
  sendhi_.resize(n);
  recvlo_.resize(n);
  recvhi_.resize(n);
  MPI_Request r[4];
  // tag 2d: travelling up (my high layer to the upper rank's low halo); 2d+1: travelling down
  MPI_Irecv(recvlo_.data(), (int) n, MPI_DOUBLE, lower, TAG_FACE + 2 * d, comm_, &r[0]);
  MPI_Irecv(recvhi_.data(), (int) n, MPI_DOUBLE, upper, TAG_FACE + 2 * d + 1, comm_, &r[1]);
  lat_.pack_face(d, 0, sendlo_.data());
  lat_.pack_face(d, 1, sendhi_.data());
  MPI_Isend(sendhi_.data(), (int) n, MPI_DOUBLE, upper, TAG_FACE + 2 * d, comm_, &r[2]);
  MPI_Isend(sendlo_.data(), (int) n, MPI_DOUBLE, lower, TAG_FACE + 2 * d + 1, comm_, &r[3]);
  MPI_Waitall(4, r, MPI_STATUSES_IGNORE);
  lat_.unpack_face(d, 0, recvlo_.data());
  lat_.unpack_face(d, 1, recvhi_.data());
}

void DistributedLattice::exchange_y_lees_edwards(double offset, double U, const Forcing *force)
{
  const int Nx = dec_.N[0], P0 = dec_.P[0], P1 = dec_.P[1];
  const int nz = lat_.nz();
  const int iy = dec_.loc[1], iz = dec_.loc[2];
  const bool bottom = iy == 0, top = iy == P1 - 1;
  const LeShift sh = le_shift(offset, Nx);
  const int mylo = dec_.lo(0), myhi = mylo + dec_.count(0);

  reqs_.clear();
  const std::size_t nface = lat_.face_size(1);
  sendlo_.resize(nface);
  sendhi_.resize(nface);
  recvlo_.resize(nface);
  recvhi_.resize(nface);

  // ordinary faces between ranks inside the domain
  if (!bottom) {
    const int lower = dec_.rank_of(dec_.loc[0], iy - 1, iz);
    reqs_.emplace_back();
    MPI_Irecv(recvlo_.data(), (int) nface, MPI_DOUBLE, lower, TAG_FACE + 2, comm_, &reqs_.back());
    lat_.pack_face(1, 0, sendlo_.data());
    reqs_.emplace_back();
    MPI_Isend(sendlo_.data(), (int) nface, MPI_DOUBLE, lower, TAG_FACE + 3, comm_, &reqs_.back());
  }
  if (!top) {
    const int upper = dec_.rank_of(dec_.loc[0], iy + 1, iz);
    reqs_.emplace_back();
    MPI_Irecv(recvhi_.data(), (int) nface, MPI_DOUBLE, upper, TAG_FACE + 3, comm_, &reqs_.back());
    lat_.pack_face(1, 1, sendhi_.data());
    reqs_.emplace_back();
    MPI_Isend(sendhi_.data(), (int) nface, MPI_DOUBLE, upper, TAG_FACE + 2, comm_, &reqs_.back());
  }

  // Lees-Edwards images across the global y boundary. Every rank knows every x range and the
  // shift, so sender and receiver compute the same runs without any negotiation.
  // recv_bottom[t]: from top rank with x coordinate t, for my bottom halo; etc.
  lerecv_bottom_.resize(P0);
  lerecv_top_.resize(P0);
  lesend_bottom_.resize(P0);
  lesend_top_.resize(P0);
  auto xlo = [&](int ix) { return dec_.cut[0][ix]; };
  auto xhi = [&](int ix) { return dec_.cut[0][ix + 1]; };
  if (bottom) {
    const int start = le_source_start(0, mylo, sh, Nx);
    for (int t = 0; t < P0; ++t) {
      auto runs = le_runs(start, dec_.count(0) + 1, Nx, xlo(t), xhi(t));
      const std::size_t n = runs_size(runs, nz);
      lerecv_bottom_[t].resize(n);
      if (n) {
        reqs_.emplace_back();
        MPI_Irecv(lerecv_bottom_[t].data(), (int) n, MPI_DOUBLE, dec_.rank_of(t, P1 - 1, iz),
                  TAG_LE_TO_BOTTOM, comm_, &reqs_.back());
      }
    }
  }
  if (top) {
    const int start = le_source_start(1, mylo, sh, Nx);
    for (int b = 0; b < P0; ++b) {
      auto runs = le_runs(start, dec_.count(0) + 1, Nx, xlo(b), xhi(b));
      const std::size_t n = runs_size(runs, nz);
      lerecv_top_[b].resize(n);
      if (n) {
        reqs_.emplace_back();
        MPI_Irecv(lerecv_top_[b].data(), (int) n, MPI_DOUBLE, dec_.rank_of(b, 0, iz), TAG_LE_TO_TOP,
                  comm_, &reqs_.back());
      }
    }
  }
  if (top) {    // my top layer, seen from below, moves with -U
    for (int b = 0; b < P0; ++b) {
      const int nb = xhi(b) - xlo(b);
      auto runs = le_runs(le_source_start(0, xlo(b), sh, Nx), nb + 1, Nx, mylo, myhi);
      std::vector<double> &buf = lesend_bottom_[b];
      buf.resize(runs_size(runs, nz));
      std::size_t m = 0;
      for (auto &r : runs) {
        le_pack(lat_, 1, -U, r.first - mylo, r.second - mylo, buf.data() + m, force);
        m += (std::size_t) (r.second - r.first) * nz * 5;
      }
      if (m) {
        reqs_.emplace_back();
        MPI_Isend(buf.data(), (int) m, MPI_DOUBLE, dec_.rank_of(b, 0, iz), TAG_LE_TO_BOTTOM, comm_,
                  &reqs_.back());
      }
    }
  }
  if (bottom) {    // my bottom layer, seen from above, moves with +U
    for (int t = 0; t < P0; ++t) {
      const int nt = xhi(t) - xlo(t);
      auto runs = le_runs(le_source_start(1, xlo(t), sh, Nx), nt + 1, Nx, mylo, myhi);
      std::vector<double> &buf = lesend_top_[t];
      buf.resize(runs_size(runs, nz));
      std::size_t m = 0;
      for (auto &r : runs) {
        le_pack(lat_, 0, +U, r.first - mylo, r.second - mylo, buf.data() + m, force);
        m += (std::size_t) (r.second - r.first) * nz * 5;
      }
      if (m) {
        reqs_.emplace_back();
        MPI_Isend(buf.data(), (int) m, MPI_DOUBLE, dec_.rank_of(t, P1 - 1, iz), TAG_LE_TO_TOP, comm_,
                  &reqs_.back());
      }
    }
  }
  MPI_Waitall((int) reqs_.size(), reqs_.data(), MPI_STATUSES_IGNORE);

  if (!bottom) lat_.unpack_face(1, 0, recvlo_.data());
  if (!top) lat_.unpack_face(1, 1, recvhi_.data());

  // scatter received runs into a global row [k][gx][5], then interpolate into the halo
  row_.resize((std::size_t) Nx * nz * 5);
  auto assemble = [&](int side, std::vector<std::vector<double>> &recv) {
    const int start = le_source_start(side, mylo, sh, Nx);
    for (int p = 0; p < P0; ++p) {
      auto runs = le_runs(start, dec_.count(0) + 1, Nx, xlo(p), xhi(p));
      const double *src = recv[p].data();
      for (auto &r : runs)
        for (int k = 0; k < nz; ++k)
          for (int g = r.first; g < r.second; ++g)
            for (int a = 0; a < 5; ++a) row_[((std::size_t) k * Nx + g) * 5 + a] = *src++;
    }
    le_unpack(lat_, side, row_.data(), Nx, mylo, sh);
  };
  if (bottom) assemble(0, lerecv_bottom_);
  if (top) assemble(1, lerecv_top_);
}

namespace {
std::size_t velocity_field_size(const Lattice &lat, int Nx, int H)
{
  return (std::size_t) 3 * (lat.nz() + 2 * H) * (lat.ny() + 2 * H) * Nx;
}
}    // namespace

bloodlb::VelocityOut DistributedLattice::velocity_output(AlignedVector &u, int H, double uscale) const
{
  if (dec_.P[0] != 1) throw std::logic_error("velocity_output needs one rank along x");
  const int Nx = dec_.N[0], NY = lat_.ny() + 2 * H;
  // every entry is written by the sweep or the halo fill: no need to clear it
  const std::size_t n = velocity_field_size(lat_, Nx, H);
  if (u.size() != n) u.resize(n);
  VelocityOut vo;
  const std::size_t comp = n / 3, origin = ((std::size_t) H * NY + H) * Nx;
  for (int c = 0; c < 3; ++c) vo.u[c] = u.data() + c * comp + origin;
  vo.sy = Nx;
  vo.sz = (std::size_t) NY * Nx;
  vo.scale = uscale;
  return vo;
}

void DistributedLattice::velocity_field(AlignedVector &u, int H, double offset, double U_lattice,
                                        const double g[3], double uscale, const double *const field[3]) const
{
  if (dec_.P[0] != 1) throw std::logic_error("velocity_field needs one rank along x");
  const VelocityOut vo = velocity_output(u, H, uscale);
  const int Nx = dec_.N[0], ny = lat_.ny(), nz = lat_.nz();
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < Nx; ++i) {
        const std::size_t id = lat_.idx(i, j, k);
        double F[3], v[3];
        for (int c = 0; c < 3; ++c) F[c] = field ? g[c] + field[c][id] : g[c];
        lat_.velocity_from_moments(id, F, uscale, v);
        const std::size_t at = (std::size_t) i + j * vo.sy + k * vo.sz;
        for (int c = 0; c < 3; ++c) vo.u[c][at] = v[c];
      }
  velocity_halo(u, H, offset, U_lattice, uscale);
}

void DistributedLattice::velocity_halo(AlignedVector &u, int H, double offset, double U_lattice,
                                       double uscale) const
{
  if (dec_.P[0] != 1) throw std::logic_error("velocity_halo needs one rank along x");
  const int Nx = dec_.N[0], ny = lat_.ny(), nz = lat_.nz();
  const int NY = ny + 2 * H, NZ = nz + 2 * H;
  if (ny < H || nz < H) throw std::logic_error("velocity_field needs at least H layers per rank");
  if (u.size() != velocity_field_size(lat_, Nx, H)) throw std::logic_error("velocity_halo: wrong size");
  auto at = [&](int c, int k, int j, int i) -> double & {
    return u[(((std::size_t) c * NZ + k + H) * NY + j + H) * Nx + i];
  };

  // y: H layers each side, interior z; across the global boundary the image is shifted by the
  // offset (linear interpolation, as for the populations) and slides by -+U in x
  const int P1 = dec_.P[1], iy = dec_.loc[1], iz = dec_.loc[2];
  const std::size_t nlayer = (std::size_t) 3 * H * nz * Nx;
  const std::size_t nz_layer = (std::size_t) 3 * H * NY * Nx;
  for (auto &b : vbuf_)
    if (b.size() < std::max(nlayer, nz_layer)) b.resize(std::max(nlayer, nz_layer));
  double *slo = vbuf_[0].data(), *shi = vbuf_[1].data(), *rlo = vbuf_[2].data(), *rhi = vbuf_[3].data();
  auto pack = [&](int j0, double *b) {
    std::size_t m = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < nz; ++k)
        for (int j = j0; j < j0 + H; ++j)
          for (int i = 0; i < Nx; ++i) b[m++] = at(c, k, j, i);
  };
  pack(0, slo);
  pack(ny - H, shi);
  const int lower = dec_.rank_of(0, (iy + P1 - 1) % P1, iz), upper = dec_.rank_of(0, (iy + 1) % P1, iz);
  MPI_Request r[4];
  MPI_Irecv(rlo, (int) nlayer, MPI_DOUBLE, lower, 300, comm_, &r[0]);
  MPI_Irecv(rhi, (int) nlayer, MPI_DOUBLE, upper, 301, comm_, &r[1]);
  MPI_Isend(shi, (int) nlayer, MPI_DOUBLE, upper, 300, comm_, &r[2]);
  MPI_Isend(slo, (int) nlayer, MPI_DOUBLE, lower, 301, comm_, &r[3]);
  MPI_Waitall(4, r, MPI_STATUSES_IGNORE);
  const LeShift sh = le_shift(offset, Nx);
  auto unpack = [&](const double *b, int j0, bool across, int side) {
    // side 0: below (image at x + offset, moving -U); side 1: above (x - offset, +U)
    std::size_t m = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < nz; ++k)
        for (int j = j0; j < j0 + H; ++j, m += Nx) {
          const double *src = b + m;
          for (int i = 0; i < Nx; ++i) {
            if (!across) {
              at(c, k, j, i) = src[i];
              continue;
            }
            const ImageTap tp = image_tap(i, side, sh, Nx);
            double v = tp.wa * src[tp.a] + (1.0 - tp.wa) * src[tp.b];
            if (c == 0) v += side == 0 ? -U_lattice * uscale : U_lattice * uscale;
            at(c, k, j, i) = v;
          }
        }
  };
  unpack(rlo, -H, iy == 0, 0);
  unpack(rhi, ny, iy == P1 - 1, 1);

  // z: H layers each side, all y including the halos just filled
  const int P2 = dec_.P[2];
  auto packz = [&](int k0, double *b) {
    std::size_t m = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = k0; k < k0 + H; ++k)
        for (int j = -H; j < ny + H; ++j)
          for (int i = 0; i < Nx; ++i) b[m++] = at(c, k, j, i);
  };
  auto unpackz = [&](const double *b, int k0) {
    std::size_t m = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = k0; k < k0 + H; ++k)
        for (int j = -H; j < ny + H; ++j)
          for (int i = 0; i < Nx; ++i) at(c, k, j, i) = b[m++];
  };
  packz(0, slo);
  packz(nz - H, shi);
  const int zl = dec_.rank_of(0, iy, (iz + P2 - 1) % P2), zu = dec_.rank_of(0, iy, (iz + 1) % P2);
  MPI_Irecv(rlo, (int) nz_layer, MPI_DOUBLE, zl, 302, comm_, &r[0]);
  MPI_Irecv(rhi, (int) nz_layer, MPI_DOUBLE, zu, 303, comm_, &r[1]);
  MPI_Isend(shi, (int) nz_layer, MPI_DOUBLE, zu, 302, comm_, &r[2]);
  MPI_Isend(slo, (int) nz_layer, MPI_DOUBLE, zl, 303, comm_, &r[3]);
  MPI_Waitall(4, r, MPI_STATUSES_IGNORE);
  unpackz(rlo, -H);
  unpackz(rhi, nz);
}

void DistributedLattice::reduce_halo_field(std::vector<double> &F, int H, double offset) const
{
  if (dec_.P[0] != 1) throw std::logic_error("reduce_halo_field needs one rank along x");
  const int Nx = dec_.N[0], ny = lat_.ny(), nz = lat_.nz();
  const int NY = ny + 2 * H, NZ = nz + 2 * H;
  if (F.size() != (std::size_t) 3 * NZ * NY * Nx) throw std::logic_error("reduce_halo_field: wrong size");
  auto at = [&](int c, int k, int j, int i) -> double & {
    return F[(((std::size_t) c * NZ + k + H) * NY + j + H) * Nx + i];
  };
  MPI_Request r[4];
  // z first (velocity_field filled it last): halo layers over all y go back to their owners
  const int P2 = dec_.P[2], P1 = dec_.P[1], iy = dec_.loc[1], iz = dec_.loc[2];
  const std::size_t nz_layer = (std::size_t) 3 * H * NY * Nx;
  std::vector<double> zlo(nz_layer), zhi(nz_layer), zrlo(nz_layer), zrhi(nz_layer);
  auto packz = [&](int k0, std::vector<double> &b) {
    std::size_t m = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = k0; k < k0 + H; ++k)
        for (int j = -H; j < ny + H; ++j)
          for (int i = 0; i < Nx; ++i) b[m++] = at(c, k, j, i);
  };
  auto addz = [&](const std::vector<double> &b, int k0) {
    std::size_t m = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = k0; k < k0 + H; ++k)
        for (int j = -H; j < ny + H; ++j)
          for (int i = 0; i < Nx; ++i) at(c, k, j, i) += b[m++];
  };
  packz(-H, zlo);
  packz(nz, zhi);
  const int zl = dec_.rank_of(0, iy, (iz + P2 - 1) % P2), zu = dec_.rank_of(0, iy, (iz + 1) % P2);
  MPI_Irecv(zrlo.data(), (int) nz_layer, MPI_DOUBLE, zl, 304, comm_, &r[0]);
  MPI_Irecv(zrhi.data(), (int) nz_layer, MPI_DOUBLE, zu, 305, comm_, &r[1]);
  MPI_Isend(zhi.data(), (int) nz_layer, MPI_DOUBLE, zu, 304, comm_, &r[2]);
  MPI_Isend(zlo.data(), (int) nz_layer, MPI_DOUBLE, zl, 305, comm_, &r[3]);
  MPI_Waitall(4, r, MPI_STATUSES_IGNORE);
  addz(zrlo, 0);         // the lower neighbour's upper halo lies on my first layers
  addz(zrhi, nz - H);

  // y, interior z: a halo across the sheared boundary is an offset image, so each of its nodes
  // goes back to the two owner nodes it was interpolated from, with the same weights
  const std::size_t nlayer = (std::size_t) 3 * H * nz * Nx;
  std::vector<double> slo(nlayer, 0.0), shi(nlayer, 0.0), rlo(nlayer), rhi(nlayer);
  const LeShift sh = le_shift(offset, Nx);
  auto pack = [&](int j0, std::vector<double> &b, bool across, int side) {
    std::size_t m = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < nz; ++k)
        for (int j = j0; j < j0 + H; ++j, m += Nx) {
          double *dst = b.data() + m;
          for (int i = 0; i < Nx; ++i) {
            const double v = at(c, k, j, i);
            if (!across) {
              dst[i] = v;
              continue;
            }
            const ImageTap tp = image_tap(i, side, sh, Nx);
            dst[tp.a] += tp.wa * v;
            dst[tp.b] += (1.0 - tp.wa) * v;
          }
        }
  };
  pack(-H, slo, iy == 0, 0);
  pack(ny, shi, iy == P1 - 1, 1);
  const int lower = dec_.rank_of(0, (iy + P1 - 1) % P1, iz), upper = dec_.rank_of(0, (iy + 1) % P1, iz);
  MPI_Irecv(rlo.data(), (int) nlayer, MPI_DOUBLE, lower, 306, comm_, &r[0]);
  MPI_Irecv(rhi.data(), (int) nlayer, MPI_DOUBLE, upper, 307, comm_, &r[1]);
  MPI_Isend(shi.data(), (int) nlayer, MPI_DOUBLE, upper, 306, comm_, &r[2]);
  MPI_Isend(slo.data(), (int) nlayer, MPI_DOUBLE, lower, 307, comm_, &r[3]);
  MPI_Waitall(4, r, MPI_STATUSES_IGNORE);
  auto add = [&](const std::vector<double> &b, int j0) {
    std::size_t m = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < nz; ++k)
        for (int j = j0; j < j0 + H; ++j)
          for (int i = 0; i < Nx; ++i) at(c, k, j, i) += b[m++];
  };
  add(rlo, 0);
  add(rhi, ny - H);
}

void DistributedLattice::gather(const double *local, int ncomp, std::vector<double> &global) const
{
  int nprocs;
  MPI_Comm_size(comm_, &nprocs);
  const int nloc = dec_.count(0) * dec_.count(1) * dec_.count(2) * ncomp;
  std::vector<int> counts(nprocs), displs(nprocs);
  MPI_Gather(&nloc, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
  std::vector<double> all;
  if (me_ == 0) {
    std::size_t tot = 0;
    for (int p = 0; p < nprocs; ++p) {
      displs[p] = (int) tot;
      tot += counts[p];
    }
    all.resize(tot);
  }
  MPI_Gatherv(local, nloc, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, comm_);
  if (me_ != 0) return;
  const std::size_t N0 = dec_.N[0], N1 = dec_.N[1], N2 = dec_.N[2];
  global.assign(N0 * N1 * N2 * ncomp, 0.0);
  for (int kz = 0; kz < dec_.P[2]; ++kz)
    for (int jy = 0; jy < dec_.P[1]; ++jy)
      for (int ix = 0; ix < dec_.P[0]; ++ix) {
        const int p = dec_.rank_of(ix, jy, kz);
        const int x0 = dec_.cut[0][ix], nx = dec_.cut[0][ix + 1] - x0;
        const int y0 = dec_.cut[1][jy], ny = dec_.cut[1][jy + 1] - y0;
        const int z0 = dec_.cut[2][kz], nz = dec_.cut[2][kz + 1] - z0;
        const double *src = all.data() + displs[p];
        for (int c = 0; c < ncomp; ++c)
          for (int k = 0; k < nz; ++k)
            for (int j = 0; j < ny; ++j)
              for (int i = 0; i < nx; ++i)
                global[((c * N2 + z0 + k) * N1 + y0 + j) * N0 + x0 + i] = *src++;
      }
}

void DistributedLattice::scatter_from_global(const double *global, int ncomp, double *local) const
{
  const std::size_t N0 = dec_.N[0], N1 = dec_.N[1], N2 = dec_.N[2];
  const int x0 = dec_.lo(0), y0 = dec_.lo(1), z0 = dec_.lo(2);
  const int nx = dec_.count(0), ny = dec_.count(1), nz = dec_.count(2);
  std::size_t m = 0;
  for (int c = 0; c < ncomp; ++c)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          local[m++] = global[((c * N2 + z0 + k) * N1 + y0 + j) * N0 + x0 + i];
}

}    // namespace bloodlb
