#include "bloodlb_grid.h"

#include "bloodlb_comm.h"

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

DistributedLattice::DistributedLattice(MPI_Comm comm, const Decomposition &dec, Precision precision) :
    comm_(comm), dec_(dec), lat_(dec.count(0), dec.count(1), dec.count(2), precision)
{
  MPI_Comm_rank(comm_, &me_);
  // one rank along x: the sweep keeps the periodic x halo itself (Lattice::set_x_wrap)
  lat_.set_x_wrap(dec_.P[0] == 1);
  lat_.set_x_capture(dec_.P[0] > 1);
}

namespace {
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

}    // namespace

void DistributedLattice::exchange(double offset, double U, const Forcing *force)
{
  // order: x (only if the sweep did not already fill it), y including x halos, z including both;
  // with several ranks along x: y on interior x, then x including y halos (or both in one round,
  // below), then z
  const bool xwrap = lat_.x_wrap();
  ++times_.calls;
  if (xwrap && !lat_.x_halo_current()) {
    const double t0 = MPI_Wtime();
    lat_.periodic_self(0);
    times_.self += MPI_Wtime() - t0;
  }
  const LeShift sh = le_shift(offset, dec_.N[0]);
  const bool le = !(sh.n == 0 && sh.s == 0.0 && U == 0.0);
  // With x split over ranks and y not, both y halos are Lees-Edwards images, which fill their own
  // x halo columns from the rows they receive (one node more on each side): the x faces then
  // need no y halo, and both go in one round of messages instead of one after the other (each
  // round waits for the slowest rank). Same bits: a halo node's image depends on its global x only.
  const bool merged = le && !xwrap && dec_.P[1] == 1;
  if (!le)
    exchange_dim(1);
  else
    exchange_y_lees_edwards(offset, U, force, merged);
  if (!xwrap && !merged) exchange_dim(0);
  exchange_dim(2);
}

void DistributedLattice::post_faces(int d, NeighbourExchange &ex)
{
  int c[3] = {dec_.loc[0], dec_.loc[1], dec_.loc[2]};
  c[d] = (dec_.loc[d] + dec_.P[d] - 1) % dec_.P[d];
  const int lower = dec_.rank_of(c[0], c[1], c[2]);
  c[d] = (dec_.loc[d] + 1) % dec_.P[d];
  const int upper = dec_.rank_of(c[0], c[1], c[2]);
  const std::size_t n = lat_.face_size(d);
  std::vector<double> *send = face_send_[d], *recv = face_recv_[d];
  for (int s = 0; s < 2; ++s) {
    send[s].resize(n);
    recv[s].resize(n);
  }
  // up: my high layer to the upper rank's low halo; down: the reverse
  ex.recv(lower, face_tag(TAG_FACE_UP, d), recv[0].data(), n);
  ex.recv(upper, face_tag(TAG_FACE_DOWN, d), recv[1].data(), n);
  lat_.pack_face(d, 0, send[0].data());
  lat_.pack_face(d, 1, send[1].data());
  ex.send(upper, face_tag(TAG_FACE_UP, d), send[1].data(), n);
  ex.send(lower, face_tag(TAG_FACE_DOWN, d), send[0].data(), n);
}

void DistributedLattice::unpack_faces(int d)
{
  lat_.unpack_face(d, 0, face_recv_[d][0].data());
  lat_.unpack_face(d, 1, face_recv_[d][1].data());
}

void DistributedLattice::exchange_dim(int d)
{
  if (dec_.P[d] == 1) {
    const double t0 = MPI_Wtime();
    lat_.periodic_self(d);
    times_.self += MPI_Wtime() - t0;
    return;
  }
  NeighbourExchange ex(comm_);
  const double t0 = MPI_Wtime();
  post_faces(d, ex);
  const double t1 = MPI_Wtime();
  ex.wait();
  const double t2 = MPI_Wtime();
  unpack_faces(d);
  times_.pack += t1 - t0;
  times_.wait += t2 - t1;
  times_.unpack += MPI_Wtime() - t2;
}

void DistributedLattice::exchange_y_lees_edwards(double offset, double U, const Forcing *force, bool with_x)
{
  const int Nx = dec_.N[0], P0 = dec_.P[0], P1 = dec_.P[1];
  const int nz = lat_.nz();
  const int iy = dec_.loc[1], iz = dec_.loc[2];
  const bool bottom = iy == 0, top = iy == P1 - 1;
  const LeShift sh = le_shift(offset, Nx);
  const int mylo = dec_.lo(0), myhi = mylo + dec_.count(0);

  const double t0 = MPI_Wtime();
  NeighbourExchange ex(comm_);
  const std::size_t nface = lat_.face_size(1);
  std::vector<double> *send = face_send_[1], *recv = face_recv_[1];
  for (int s = 0; s < 2; ++s) {
    send[s].resize(nface);
    recv[s].resize(nface);
  }

  // ordinary faces between ranks inside the domain
  if (!bottom) {
    const int lower = dec_.rank_of(dec_.loc[0], iy - 1, iz);
    ex.recv(lower, face_tag(TAG_FACE_UP, 1), recv[0].data(), nface);
    lat_.pack_face(1, 0, send[0].data());
    ex.send(lower, face_tag(TAG_FACE_DOWN, 1), send[0].data(), nface);
  }
  if (!top) {
    const int upper = dec_.rank_of(dec_.loc[0], iy + 1, iz);
    ex.recv(upper, face_tag(TAG_FACE_DOWN, 1), recv[1].data(), nface);
    lat_.pack_face(1, 1, send[1].data());
    ex.send(upper, face_tag(TAG_FACE_UP, 1), send[1].data(), nface);
  }
  // the x faces in the same round (see exchange()): their y halo rows are overwritten below
  if (with_x) post_faces(0, ex);
  // global x nodes the images need: one more on each side for the x halo columns
  const int ext = with_x ? 1 : 0;
  auto need_start = [&](int side, int gx0) {
    int s0 = le_source_start(side, gx0, sh, Nx) - ext;
    return s0 < 0 ? s0 + Nx : s0;
  };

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
    const int start = need_start(0, mylo);
    for (int t = 0; t < P0; ++t) {
      auto runs = le_runs(start, dec_.count(0) + 1 + 2 * ext, Nx, xlo(t), xhi(t));
      const std::size_t n = runs_size(runs, nz);
      lerecv_bottom_[t].resize(n);
      ex.recv(dec_.rank_of(t, P1 - 1, iz), TAG_LE_TO_BOTTOM, lerecv_bottom_[t].data(), n);
    }
  }
  if (top) {
    const int start = need_start(1, mylo);
    for (int b = 0; b < P0; ++b) {
      auto runs = le_runs(start, dec_.count(0) + 1 + 2 * ext, Nx, xlo(b), xhi(b));
      const std::size_t n = runs_size(runs, nz);
      lerecv_top_[b].resize(n);
      ex.recv(dec_.rank_of(b, 0, iz), TAG_LE_TO_TOP, lerecv_top_[b].data(), n);
    }
  }
  if (top) {    // my top layer, seen from below, moves with -U
    for (int b = 0; b < P0; ++b) {
      const int nb = xhi(b) - xlo(b);
      auto runs = le_runs(need_start(0, xlo(b)), nb + 1 + 2 * ext, Nx, mylo, myhi);
      std::vector<double> &buf = lesend_bottom_[b];
      buf.resize(runs_size(runs, nz));
      std::size_t m = 0;
      for (auto &r : runs) {
        le_pack(lat_, 1, -U, r.first - mylo, r.second - mylo, buf.data() + m, force);
        m += (std::size_t) (r.second - r.first) * nz * 5;
      }
      ex.send(dec_.rank_of(b, 0, iz), TAG_LE_TO_BOTTOM, buf.data(), m);
    }
  }
  if (bottom) {    // my bottom layer, seen from above, moves with +U
    for (int t = 0; t < P0; ++t) {
      const int nt = xhi(t) - xlo(t);
      auto runs = le_runs(need_start(1, xlo(t)), nt + 1 + 2 * ext, Nx, mylo, myhi);
      std::vector<double> &buf = lesend_top_[t];
      buf.resize(runs_size(runs, nz));
      std::size_t m = 0;
      for (auto &r : runs) {
        le_pack(lat_, 0, +U, r.first - mylo, r.second - mylo, buf.data() + m, force);
        m += (std::size_t) (r.second - r.first) * nz * 5;
      }
      ex.send(dec_.rank_of(t, P1 - 1, iz), TAG_LE_TO_TOP, buf.data(), m);
    }
  }
  const double t1 = MPI_Wtime();
  ex.wait();
  const double t2 = MPI_Wtime();

  if (!bottom) lat_.unpack_face(1, 0, recv[0].data());
  if (!top) lat_.unpack_face(1, 1, recv[1].data());
  if (with_x) unpack_faces(0);

  // scatter received runs into a global row [k][gx][5], then interpolate into the halo
  row_.resize((std::size_t) Nx * nz * 5);
  auto assemble = [&](int side, std::vector<std::vector<double>> &recv) {
    const int start = need_start(side, mylo);
    for (int p = 0; p < P0; ++p) {
      auto runs = le_runs(start, dec_.count(0) + 1 + 2 * ext, Nx, xlo(p), xhi(p));
      const double *src = recv[p].data();
      for (auto &r : runs)
        for (int k = 0; k < nz; ++k)
          for (int g = r.first; g < r.second; ++g)
            for (int a = 0; a < 5; ++a) row_[((std::size_t) k * Nx + g) * 5 + a] = *src++;
    }
    le_unpack(lat_, side, row_.data(), Nx, mylo, sh, with_x || lat_.x_wrap());
  };
  if (bottom) assemble(0, lerecv_bottom_);
  if (top) assemble(1, lerecv_top_);
  times_.pack += t1 - t0;
  times_.wait += t2 - t1;
  times_.unpack += MPI_Wtime() - t2;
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
