/* ----------------------------------------------------------------------
   BloodLB: the cells' triangulated surfaces for the point-surface fixes (see the header).
------------------------------------------------------------------------- */

#include "bloodlb_surface.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_store.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"

#include "morse_surface.h"
#include "vec3.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>

using namespace LAMMPS_NS;

BloodlbSurface::BloodlbSurface(LAMMPS *lmp, const std::string &who, const std::string &cutname) :
    Pointers(lmp), ledge(0.0), fm(nullptr), lmax(0.0), who_(who), cutname_(cutname), mgroupbit_(0), nmax_(0),
    own_build_(-1), stamp_(0)
{
}

BloodlbSurface::~BloodlbSurface()
{
  memory->destroy(fm);
  if (store_ && modify->nfix) modify->delete_fix(store_id_);
}

void BloodlbSurface::make_store(const std::string &fix_id)
{
  store_id_ = fix_id + "_BLOODLB_SURFACE";
  store_ = dynamic_cast<FixStore *>(modify->add_fix(fmt::format("{} all STORE peratom 0 4", store_id_)));
}

// The copy of atom m (any, as atom->map gives it) closest to atom i. At most one copy lies within
// half the box's width of i (two copies are a box vector apart): when the first such copy is met
// on the way through the copies, it is the closest, and the rest need no visit (most corners and
// edges are that close). half2: (half the smallest width between opposite faces)^2.
int BloodlbSurface::near_image(int i, int m, double half2) const
{
  if (m < 0) return m;
  double **x = atom->x;
  const int *sametag = atom->sametag;
  const double *xi = x[i];
  for (int j = m; j >= 0; j = sametag[j]) {
    const double dx = x[j][0] - xi[0], dy = x[j][1] - xi[1], dz = x[j][2] - xi[2];
    if (dx * dx + dy * dy + dz * dz < half2) return j;
  }
  return domain->closest_image(i, m);
}

bool BloodlbSurface::triangle_images(Atom *atom, Domain *domain, int i, tagint a, tagint c, int v[3])
{
  const int ja = atom->map(a), jc = atom->map(c);
  if (ja < 0 || jc < 0) return false;
  v[0] = domain->closest_image(i, ja);
  v[1] = i;
  v[2] = domain->closest_image(i, jc);
  return true;
}

// every rank gathers the triangles whose middle atom it owns, by atom IDs, and all ranks sort
// the union so that triangle indices (and with them the order of every sum) do not depend on
// the processor grid
void BloodlbSurface::build(int mgroupbit, const std::string &mgroup_id, double lmax_user)
{
  mgroupbit_ = mgroupbit;
  const int nlocal = atom->nlocal;
  const tagint *tag = atom->tag;
  std::vector<tagint> mine;
  for (int i = 0; i < nlocal; ++i) {
    if (!(atom->mask[i] & mgroupbit_)) continue;
    owned_triangles(atom, i, [&](tagint a, tagint c) { mine.insert(mine.end(), {a, tag[i], c}); });
  }
  int n = (int) mine.size();
  std::vector<int> counts(comm->nprocs), displs(comm->nprocs, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  int total = 0;
  for (int p = 0; p < comm->nprocs; ++p) {
    displs[p] = total;
    total += counts[p];
  }
  std::vector<tagint> all(total);
  MPI_Allgatherv(mine.data(), n, MPI_LMP_TAGINT, all.data(), counts.data(), displs.data(), MPI_LMP_TAGINT, world);
  std::vector<std::array<tagint, 3>> t(total / 3);
  for (int k = 0; k < total / 3; ++k) t[k] = {all[3 * k], all[3 * k + 1], all[3 * k + 2]};
  std::sort(t.begin(), t.end());
  tri.resize(total);
  for (int k = 0; k < total / 3; ++k)
    for (int v = 0; v < 3; ++v) tri[3 * k + v] = t[k][v];
  if (total == 0 && comm->me == 0)
    error->warning(FLERR, "{}: the membrane group '{}' has no triangles (angles)", who_, mgroup_id);

  // incidence: triangles of each atom ID
  tagint mt = 0;
  for (tagint a : tri) mt = std::max(mt, a);
  inc_off.assign(mt + 2, 0);
  for (tagint a : tri) inc_off[a + 1]++;
  for (tagint a = 0; a <= mt; ++a) inc_off[a + 1] += inc_off[a];
  inc.assign(tri.size(), 0);
  std::vector<int> fill(inc_off.begin(), inc_off.end() - 1);
  for (int k = 0; k < (int) tri.size(); ++k) inc[fill[tri[k]]++] = k / 3;

  // lmax: given, or 1.5 times the longest rest edge (x0 is never wrapped)
  lmax = lmax_user;
  if (lmax == 0.0) {
    double l = 0.0;
    if (atom->x0_flag) {
      std::vector<double> x0(3 * (mt + 1), 0.0), x0all(x0.size(), 0.0);
      for (int i = 0; i < nlocal; ++i)
        if ((atom->mask[i] & mgroupbit_) && tag[i] <= mt)
          for (int d = 0; d < 3; ++d) x0[3 * tag[i] + d] = atom->x0[i][d];
      MPI_Allreduce(x0.data(), x0all.data(), (int) x0.size(), MPI_DOUBLE, MPI_SUM, world);
      for (std::size_t k = 0; k < tri.size(); k += 3)
        for (int e = 0; e < 3; ++e) {
          const double *a = &x0all[3 * tri[k + e]], *b = &x0all[3 * tri[k + (e + 1) % 3]];
          l = std::max(l, bloodlb::vec3::distance(a, b));
        }
    }
    if (!(l > 0.0))
      error->all(FLERR, "{}: no rest edge lengths (reference positions x0) to set the neighbour cutoff from: "
                        "give 'lmax <length>'", who_);
    lmax = 1.5 * l;
  }
  stamp_ = 0;
  vstamp_.assign(mt + 1, -1);
  tstamp_.assign(tri.size() / 3, -1);
  img_build_ = -1;
}

double BloodlbSurface::half_width2() const
{
  const double h = 0.5 * min_width();
  return h * h;
}

// smallest distance between opposite faces of the box (of the prism)
double BloodlbSurface::min_width() const
{
  const double *prd = domain->prd;
  double wmin = std::min(prd[0], prd[1]);
  if (domain->dimension == 3) wmin = std::min(wmin, prd[2]);
  if (domain->triclinic) {
    const double *h = domain->h;
    wmin = std::min({h[0] * h[1] * h[2] / std::sqrt(h[1] * h[1] * h[2] * h[2] + h[5] * h[5] * h[2] * h[2] +
                                                    (h[5] * h[3] - h[1] * h[4]) * (h[5] * h[3] - h[1] * h[4])),
                     h[1] * h[2] / std::sqrt(h[2] * h[2] + h[3] * h[3]), h[2]});
  }
  return wmin;
}

namespace {
const double COVER = 0.5774;    // > 1/sqrt(3)
}

double BloodlbSurface::ghost_cutoff() const
{
  return force->pair ? std::max(force->pair->cutforce + neighbor->skin, comm->cutghostuser) : comm->cutghostuser;
}

// the largest search skin check_cutoff(cut, .) accepts (its two conditions on the search skin)
double BloodlbSurface::search_skin_room(double cut) const
{
  const double rc = cut - lmax - neighbor->skin;
  return std::min(ghost_cutoff() - (rc + COVER * lmax + neighbor->skin), 0.5 * min_width() - cut);
}

void BloodlbSurface::check_cutoff(double cut, double search_skin)
{
  const double skin = neighbor->skin;
  const std::string what = cutname_ + " + lmax + skin";
  const double cutghost = ghost_cutoff();
  if (cut > cutghost)
    error->all(FLERR, "{}: {} = {:.6g} exceeds the ghost atom cutoff {:.6g}: use comm_modify cutoff {:.6g} or "
                      "larger", who_, what, cut, cutghost, cut);
  // the search sees a triangle within its reach (cutoff + search skin) through a corner within
  // COVER lmax of that, which must be a ghost until the next re-neighbouring
  const double rc = cut - lmax - skin, cut2 = rc + search_skin + COVER * lmax + skin;
  if (cut2 > cutghost)
    error->all(FLERR, "{}: {} + search skin + 0.58 lmax + skin = {:.6g} exceeds the ghost atom cutoff {:.6g}: use "
                      "comm_modify cutoff {:.6g} or larger, or a smaller search skin", who_, cutname_, cut2, cutghost,
               cut2);
  // a search between two builds (points that came from another rank) reaches farther by what
  // the skin has used up since the build: up to this much, else the lists are made afresh
  arrival_room_ = cutghost - cut2;
  // one image per membrane atom in each point's list (see near)
  const double wmin = min_width();
  const double wcut = cut + search_skin;
  if (2.0 * wcut >= wmin)
    error->all(FLERR, "{}: the box ({:.6g} between opposite faces) must be wider than twice {} + search skin = "
                      "{:.6g}", who_, wmin, what, wcut);
}

void BloodlbSurface::check_edges()
{
  double **x = atom->x;
  const tagint *tag = atom->tag;
  // local indices change only when the neighbour lists are rebuilt: look the triangles' atoms
  // and their closest images up once per build
  if (own_build_ != neighbor->ncalls) {
    own_.clear();
    const double half2 = half_width2();
    for (int i = 0; i < atom->nlocal; ++i) {
      if (!(atom->mask[i] & mgroupbit_)) continue;
      owned_triangles(atom, i, [&](tagint a, tagint c) {
        const int ja = atom->map(a), jc = atom->map(c);
        const int v[3] = {near_image(i, ja, half2), i, near_image(i, jc, half2)};
        if (ja < 0 || jc < 0)
          error->one(FLERR, "{}: atom {} of a triangle of atom {} is missing on this rank at step {} (increase "
                            "comm_modify cutoff)", who_, atom->map(a) < 0 ? a : c, tag[i], update->ntimestep);
        own_.insert(own_.end(), v, v + 3);
      });
    }
    own_build_ = neighbor->ncalls;
  }
  // on squared lengths: one square root for the longest (sqrt is monotonic, so it is the
  // longest length), and the exact test on the length only near lmax
  double l2mine = 0.0;
  const double l2near = lmax * lmax * (1.0 - 1e-12);
  for (std::size_t t = 0; t < own_.size(); t += 3) {
    const int *v = &own_[t];
    for (int e = 0; e < 3; ++e) {
      const double *a = x[v[e]], *b = x[v[(e + 1) % 3]];
      const double l2 = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
      l2mine = std::max(l2mine, l2);
      if (l2 >= l2near && std::sqrt(l2) > lmax)
        error->one(FLERR, "{}: a triangle edge of atom {} is {:.6g} long at step {}, more than lmax = {:.6g}, so "
                          "contacts near it could be missed: give a larger 'lmax'", who_, tag[v[1]],
                   std::sqrt(l2), update->ntimestep, lmax);
    }
  }
  const double lmine = std::sqrt(l2mine);
  MPI_Allreduce(&lmine, &ledge, 1, MPI_DOUBLE, MPI_MAX, world);
}

namespace {
const tagint BIN_EMPTY = -2, BIN_MIXED = -1;    // bone_ values other than a molecule ID
}

// Local indices change only when the neighbour lists are rebuilt: then each owned or ghost
// membrane atom gets a row for its triangles, with their corners' images closest to it (-1 where
// a corner has no image on this rank: only for atoms at the edge of the ghost shell, farther than
// the search radius from every owned point). Rows are laid out in the bin order of the first
// bin() after the build (near() reads the rows of atoms close in space, close in memory) and
// filled when near() first reads them (a search for a few points reads a few rows).
void BloodlbSurface::incident_images()
{
  const int nall = atom->nlocal + atom->nghost;
  const tagint *tag = atom->tag;
  img_beg_.assign(nall, 0);
  img_cnt_.assign(nall, 0);
  img_made_.assign(nall, 0);
  int total = 0;
  for (int j : bj_) {
    img_beg_[j] = total;
    img_cnt_[j] = inc_off[tag[j] + 1] - inc_off[tag[j]];
    total += img_cnt_[j];
  }
  img_.resize(4 * (std::size_t) total);
  img_build_ = neighbor->ncalls;
}

void BloodlbSurface::fill_images(int j)
{
  const tagint *tag = atom->tag;
  int *im = img_.data() + 4 * (std::size_t) img_beg_[j];
  for (int k = inc_off[tag[j]]; k < inc_off[tag[j] + 1]; ++k, im += 4) {
    const int t = inc[k];
    im[0] = t;
    for (int v = 0; v < 3; ++v) {
      const tagint tv = tri[3 * t + v];
      const int m = tv == tag[j] ? j : atom->map(tv);
      im[1 + v] = m < 0 ? -1 : (tv == tag[j] ? j : near_image(j, m, half2_));
    }
  }
  img_made_[j] = 1;
}

// Binned afresh every step: a counting sort of the owned and ghost membrane atoms costs a few ns
// per atom, less than keeping a list current. The bins span the atoms' bounding box (ghosts at
// their image positions, so periodic and sheared images come out right) and are the search
// radius wide: near() visits the 3x3x3 bins around a point, less those farther than the radius
// from it and those holding only the point's own cell. (Bins half as wide, up to 5x5x5 a point,
// were slower in the stacked-disc benchmark.) Sparse scenes get wider bins rather than more
// than about two bins per atom.
void BloodlbSurface::bin(double cutoff)
{
  const double rc = cutoff + COVER * ledge;
  half2_ = half_width2();    // for the rows near() fills from now on
  cutoff_ = cutoff;
  rc_ = rc;
  rcsq_ = rc * rc;
  const int nall = atom->nlocal + atom->nghost;
  double **x = atom->x;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag, *molecule = atom->molecule;
  const tagint mt = maxtag();
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  int n = 0;
  bof_.resize(nall);
  for (int i = 0; i < nall; ++i) {
    bof_[i] = -1;
    if (!(mask[i] & mgroupbit_) || tag[i] > mt) continue;
    bof_[i] = 0;
    n++;
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], x[i][d]);
      hi[d] = std::max(hi[d], x[i][d]);
    }
  }
  if (n == 0 || !(rc > 0.0)) {
    for (int d = 0; d < 3; ++d) nb_[d] = 0;
    bstart_.assign(1, 0);
    return;
  }
  double w = rc;
  auto nbins = [&](double width) {
    double b = 1.0;
    for (int d = 0; d < 3; ++d) b *= std::floor((hi[d] - lo[d]) / width) + 1.0;
    return b;
  };
  while (nbins(w) > 2.0 * n + 27.0) w *= 1.26;    // about doubles the bins' volume
  bw_ = w;
  binv_ = 1.0 / w;
  for (int d = 0; d < 3; ++d) {
    blo_[d] = lo[d];
    nb_[d] = (int) ((hi[d] - lo[d]) * binv_) + 1;
  }
  const int nbin = nb_[0] * nb_[1] * nb_[2];
  bstart_.assign(nbin + 1, 0);
  for (int i = 0; i < nall; ++i)
    if (bof_[i] >= 0) {
      bof_[i] = bin_of(x[i]);
      bstart_[bof_[i] + 1]++;
    }
  for (int b = 0; b < nbin; ++b) bstart_[b + 1] += bstart_[b];
  bx_.resize(3 * (std::size_t) n);
  bj_.resize(n);
  bmol_.resize(n);
  btag_.resize(n);
  bimg_.resize(2 * (std::size_t) n);
  bone_.assign(nbin, BIN_EMPTY);
  std::vector<int> &fill = bfill_;
  fill.assign(bstart_.begin(), bstart_.end() - 1);
  for (int i = 0; i < nall; ++i) {
    const int b = bof_[i];
    if (b < 0) continue;
    const int k = fill[b]++;
    for (int d = 0; d < 3; ++d) bx_[3 * (std::size_t) k + d] = x[i][d];
    bj_[k] = i;
    btag_[k] = tag[i];
    const tagint m = molecule[i];
    bmol_[k] = m;
    bone_[b] = (bone_[b] == BIN_EMPTY || bone_[b] == m) ? m : BIN_MIXED;
  }
  if (img_build_ != neighbor->ncalls) incident_images();
  for (int k = 0; k < n; ++k) {
    bimg_[2 * k] = img_beg_[bj_[k]];
    bimg_[2 * k + 1] = img_cnt_[bj_[k]];
  }
}

// Points looked at in bin order share their bins and triangles in cache (in atom order they jump
// across a cell from one vertex to the next).
const std::vector<int> &BloodlbSurface::in_bin_order(int groupbit)
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  order_.clear();
  if (nb_[0] == 0) {
    for (int i = 0; i < nlocal; ++i)
      if (mask[i] & groupbit) order_.push_back(i);
    return order_;
  }
  const int nbin = nb_[0] * nb_[1] * nb_[2];
  double **x = atom->x;
  okey_.resize(nlocal);
  bfill_.assign(nbin + 1, 0);
  int n = 0;
  for (int i = 0; i < nlocal; ++i) {
    okey_[i] = (mask[i] & groupbit) ? bin_of(x[i]) : -1;
    if (okey_[i] >= 0) {
      bfill_[okey_[i] + 1]++;
      n++;
    }
  }
  for (int b = 0; b < nbin; ++b) bfill_[b + 1] += bfill_[b];
  order_.resize(n);
  for (int i = 0; i < nlocal; ++i)
    if (okey_[i] >= 0) order_[bfill_[okey_[i]]++] = i;
  return order_;
}

int BloodlbSurface::bin_of(const double *x) const
{
  int c[3];
  for (int d = 0; d < 3; ++d) {
    const double s = (x[d] - blo_[d]) * binv_;
    c[d] = !(s >= 0.0) ? 0 : (s >= nb_[d] ? nb_[d] - 1 : (int) s);    // NaN: bin 0
  }
  return c[0] + nb_[0] * (c[1] + nb_[1] * c[2]);
}

// Every point of a triangle is within its longest edge over sqrt(3) (its covering radius) of one
// of its corners, so a triangle within the cutoff of the point has a corner within radius_ =
// cutoff + COVER ledge, and so has every triangle sharing its closest feature (a corner within
// the cutoff, or an edge with a corner within half the edge): the pseudo-normal sees them all.
// The bins hold one image of each atom within radius_ of the point (radius_ + skin < half the
// box), and each binned atom's triangles come with their corners' images closest to it.
int BloodlbSurface::near(int i, bool other_cells)
{
  const tagint *tag = atom->tag;
  cand_.clear();
  ctri_.clear();
  hits_.clear();
  if (nb_[0] == 0) return 0;
  if (stamp_ == INT_MAX) {
    std::fill(vstamp_.begin(), vstamp_.end(), -1);
    std::fill(tstamp_.begin(), tstamp_.end(), -1);
    stamp_ = 0;
  }
  const double *xi = atom->x[i];
  // per axis: the bins within rc of the point and the squared distance to each (0 for its own)
  int lo[3], hi[3];
  double d2[3][8];
  for (int d = 0; d < 3; ++d) {
    const double a = (xi[d] - rc_ - blo_[d]) * binv_, b = (xi[d] + rc_ - blo_[d]) * binv_;
    if (!(b >= 0.0) || !(a < nb_[d])) return 0;    // beyond every binned atom (or NaN)
    lo[d] = a < 0.0 ? 0 : (int) a;
    hi[d] = b >= nb_[d] ? nb_[d] - 1 : (int) b;
    hi[d] = std::min(hi[d], lo[d] + 7);    // bins at least rc wide: at most 3 (d2 holds 8)
    for (int c = lo[d]; c <= hi[d]; ++c) {
      const double e0 = blo_[d] + c * bw_, e1 = e0 + bw_;
      const double g = xi[d] < e0 ? e0 - xi[d] : (xi[d] > e1 ? xi[d] - e1 : 0.0);
      d2[d][c - lo[d]] = g * g;
    }
  }
  const tagint own = atom->molecule[i];
  const double rcsq = rcsq_;
  const int *bstart = bstart_.data(), *bj = bj_.data();
  const tagint *bone = bone_.data(), *bmol = bmol_.data();
  const double *bx = bx_.data();
  const int *bimg = bimg_.data();
  const int *img = img_.data();
  const tagint *btag = btag_.data();
  int *vstamp = vstamp_.data(), *tstamp = tstamp_.data();
  const int stamp = stamp_;
  // a triangle within the cutoff has all its corners within the cutoff plus its longest edge
  double **x = atom->x;
  const double r2sq = (cutoff_ + ledge) * (cutoff_ + ledge);
  auto far = [&](int v) {
    if (v < 0) return false;    // not on this rank: kept, as not known to be far
    const double dx = x[v][0] - xi[0], dy = x[v][1] - xi[1], dz = x[v][2] - xi[2];
    return dx * dx + dy * dy + dz * dz > r2sq;
  };
  for (int bz = lo[2]; bz <= hi[2]; ++bz) {
    const double gz = d2[2][bz - lo[2]];
    for (int by = lo[1]; by <= hi[1]; ++by) {
      const double gyz = gz + d2[1][by - lo[1]];
      if (gyz > rcsq) continue;
      const int row = nb_[0] * (by + nb_[1] * bz);
      for (int bxi = lo[0]; bxi <= hi[0]; ++bxi) {
        const int b = row + bxi;
        if (gyz + d2[0][bxi - lo[0]] > rcsq || (other_cells && bone[b] == own)) continue;
        for (int q = bstart[b]; q < bstart[b + 1]; ++q) {
          if (other_cells && bmol[q] == own) continue;
          const double *xj = bx + 3 * (std::size_t) q;
          const double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
          if (dx * dx + dy * dy + dz * dz > rcsq) continue;
          if (bj[q] == i) continue;
          const tagint tj = btag[q];
          if (vstamp[tj] == stamp)
            error->one(FLERR, "{}: two images of membrane atom {} are within {} + lmax = {:.6g} of atom {}: the box "
                              "is too small (or too tilted) for the cutoff", who_, tj, cutname_, rc_, tag[i]);
          vstamp[tj] = stamp;
          if (!img_made_[bj[q]]) fill_images(bj[q]);
          const int *im = img + 4 * (std::size_t) bimg[2 * q];
          for (int e = 0; e < bimg[2 * q + 1]; ++e, im += 4) {
            const int t = im[0];
            if (tstamp[t] == stamp) continue;
            tstamp[t] = stamp;
            if (far(im[1]) || far(im[2]) || far(im[3])) continue;
            hits_.push_back({t, im[1], im[2], im[3]});
          }
        }
      }
    }
  }
  stamp_++;
  std::sort(hits_.begin(), hits_.end());    // a fixed order whatever the processor grid
  for (const auto &h : hits_) {
    cand_.push_back(h[0]);
    ctri_.insert(ctri_.end(), h.begin() + 1, h.end());
  }
  return (int) cand_.size();
}

// ||(A - B) B^-1||_F for boxes A, B (domain->h: upper triangular [[h0 h5 h4] [0 h1 h3] [0 0 h2]]),
// which bounds ||A B^-1|| - 1 (the spectral norm)
static double box_strain(const double *a, const double *b, bool tri)
{
  auto H = [tri](const double *g, int k) { return (k < 3 || tri) ? g[k] : 0.0; };
  const double i00 = 1.0 / b[0], i11 = 1.0 / b[1], i22 = 1.0 / b[2];
  const double i01 = -H(b, 5) * i00 * i11, i12 = -H(b, 3) * i11 * i22;
  const double i02 = (H(b, 5) * H(b, 3) - b[1] * H(b, 4)) * i00 * i11 * i22;
  double d[6];
  for (int k = 0; k < 6; ++k) d[k] = H(a, k) - H(b, k);
  const double m[6] = {d[0] * i00, d[0] * i01 + d[5] * i11, d[0] * i02 + d[5] * i12 + d[4] * i22,
                       d[1] * i11, d[1] * i12 + d[3] * i22, d[2] * i22};
  double f2 = 0.0;
  for (double v : m) f2 += v * v;
  return f2 <= 1e300 ? std::sqrt(f2) : 1e300;
}

// How far the atoms may have gone from the lists' geometry since the build. The position of an
// atom's image relative to a point is r = F r0 + e, F = h hbuild^-1 the box's deformation since
// the build and e the difference of the two atoms' displacements relative to it (an atom at fixed
// box fractions has none; a common translation cancels, so |e| <= 2 D with 2 D the diagonal of
// the box bounding every displacement, over the owned points and membrane atoms of every rank: a
// ghost's is its owner's, the box term covers its image). For the closest point of a triangle
// now, sum_k w_k r_k, the same weights at the build give d0 <= ||F^-1|| (d + 2 D): a triangle
// within the cutoff now was within ||F^-1|| (cutoff + 2 D) then. Returns D and sets
// finv >= ||F^-1|| - 1 and f >= ||F|| - 1.
double BloodlbSurface::slack(int groupbit, double &finv, double &f) const
{
  const bool tri = domain->triclinic;
  finv = box_strain(hbuild_, domain->h, tri);
  f = box_strain(domain->h, hbuild_, tri);
  double **x = atom->x, **st = store_->astore;
  const int *mask = atom->mask;
  const int track = mgroupbit_ | groupbit;
  double mine[6] = {-1e300, -1e300, -1e300, -1e300, -1e300, -1e300}, all[6];    // max, -min per axis
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & track)) continue;
    double xa[3];
    domain->lamda2x(st[i], xa);
    for (int d = 0; d < 3; ++d) {
      double e = x[i][d] - xa[d];
      if (!(std::fabs(e) <= 1e300)) e = 1e300;    // NaN: made afresh (and checked there)
      mine[d] = std::max(mine[d], e);
      mine[3 + d] = std::max(mine[3 + d], -e);
    }
  }
  MPI_Allreduce(mine, all, 6, MPI_DOUBLE, MPI_MAX, world);
  double diag2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double w = all[d] + all[3 + d];
    if (w > 0.0) diag2 += w * w;
  }
  return diag2 <= 1e300 ? 0.5 * std::sqrt(diag2) : 1e300;
}

// the reference of the displacements: each owned tracked atom's box fractions now; its list is
// this rank's
void BloodlbSurface::set_reference(int groupbit)
{
  double **x = atom->x, **st = store_->astore;
  const int *mask = atom->mask;
  const int track = mgroupbit_ | groupbit;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (mask[i] & track) domain->x2lamda(x[i], st[i]);
    st[i][3] = comm->me;
  }
  for (int k = 0; k < 6; ++k) hbuild_[k] = domain->h[k];
  disp_form_ = false;
}

// Wraps, exchanges and sorts move atoms by box vectors and between ranks: across them the store
// holds each atom's displacement, which they do not change. A box that changed in between (a
// flip, a shrink-wrapped boundary) makes the lists afresh.
void BloodlbSurface::pre_exchange()
{
  if (!store_ || disp_form_ || list_build_ < 0 || update->whichflag != 1) return;
  double **x = atom->x, **st = store_->astore;
  for (int i = 0; i < atom->nlocal; ++i) {
    double xa[3];
    domain->lamda2x(st[i], xa);
    for (int d = 0; d < 3; ++d) st[i][d] = x[i][d] - xa[d];
  }
  for (int k = 0; k < 6; ++k) hpre_[k] = domain->h[k];
  for (int d = 0; d < 3; ++d) hpre_[6 + d] = domain->boxlo[d];
  disp_form_ = true;
}

void BloodlbSurface::post_neighbor()
{
  if (!disp_form_) return;
  disp_form_ = false;
  for (int k = 0; k < 6; ++k)
    if (hpre_[k] != domain->h[k]) invalidate();
  for (int d = 0; d < 3; ++d)
    if (hpre_[6 + d] != domain->boxlo[d]) invalidate();
  if (list_build_ < 0) return;
  double **x = atom->x, **st = store_->astore;
  for (int i = 0; i < atom->nlocal; ++i) {
    double xr[3];
    for (int d = 0; d < 3; ++d) xr[d] = x[i][d] - st[i][d];
    domain->x2lamda(xr, st[i]);
  }
}

// the triangles within reach of each of the points (owned), appended to tmp_* as one record
// per point with any; slot_[i] the record of point i. Triangles with a corner not on this rank
// are kept (not known to be out of reach), without corners.
void BloodlbSurface::search(double reach, int groupbit, bool other_cells, const std::vector<int> &points)
{
  double **x = atom->x;
  const tagint *molecule = atom->molecule;
  (void) groupbit;
  for (const int i : points) {
    const int n = near(i, other_cells);
    const std::size_t before = tmp_tri_.size();
    for (int q = 0; q < n; ++q) {
      const int *v = &ctri_[3 * (std::size_t) q];
      if (v[0] < 0 || v[1] < 0 || v[2] < 0) {
        tmp_tri_.push_back(cand_[q]);
        tmp_cor_.insert(tmp_cor_.end(), {-1, -1, -1});
        continue;
      }
      if (other_cells && molecule[v[0]] == molecule[i]) continue;
      if (!(bloodlb::morse::point_triangle(x[i], x[v[0]], x[v[1]], x[v[2]]).d < reach)) continue;
      tmp_tri_.push_back(cand_[q]);
      tmp_cor_.insert(tmp_cor_.end(), v, v + 3);
    }
    if (tmp_tri_.size() == before) continue;
    slot_[i] = (int) tmp_pt_.size();
    tmp_pt_.push_back(i);
    tmp_beg_.push_back((int) before);
  }
}

bool BloodlbSurface::refresh(double cutoff, double skin, int groupbit, bool other_cells)
{
  const bigint ncalls = neighbor->ncalls;
  bool fresh = list_build_ < 0 || !store_ || cutoff != list_cut_ || skin != list_skin_ ||
      groupbit != list_group_ || other_cells != list_other_ || (update->whichflag != 1 && mapped_ != ncalls);
  double used = 0.0;
  if (!fresh) {
    double finv = 0.0, f = 0.0;
    const double D = slack(groupbit, finv, f);
    fresh = !((1.0 + finv) * (cutoff + 2.0 * D) <= cutoff + skin);
    // a search now, for a point that came from another rank, must reach every triangle that can
    // come within the cutoff before the lists are made again: ||F^-1|| (cutoff + 2 D) stays
    // within cutoff + skin, so reach (1 + f) (cutoff + skin) + 2 D
    used = f * (cutoff + skin) + 2.0 * D;
  }
  if (!fresh && mapped_ == ncalls) return false;
  // points that came from another rank (their list is the other rank's) are searched here
  // between builds, farther than a build's reach by `used`: if the ghosts or the box do not
  // reach as far, every rank makes the lists afresh
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const double room = std::min(arrival_room_, 0.5 * min_width() - (cutoff + skin + COVER * lmax));
  if (!fresh && !(used <= room)) {
    double **st = store_->astore;
    int mine = 0, any = 0;
    for (int i = 0; i < nlocal && !mine; ++i) mine = (mask[i] & groupbit) && st[i][3] != comm->me;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
    fresh = any != 0;
  }

  const tagint *tag = atom->tag;
  double **x = atom->x;
  tmp_pt_.clear();
  tmp_beg_.clear();
  tmp_tri_.clear();
  tmp_cor_.clear();
  slot_.assign(nlocal, -1);
  if (fresh) {
    bin(cutoff + skin);
    search(cutoff + skin, groupbit, other_cells, in_bin_order(groupbit));
    set_reference(groupbit);
    list_build_ = ncalls;
    list_cut_ = cutoff;
    list_skin_ = skin;
    list_group_ = groupbit;
    list_other_ = other_cells;
    list_builds++;
  } else {
    // re-neighboured: the lists by atom ID to the new local indices, each corner at its image
    // closest to the point. A triangle that can come within the cutoff before the next
    // re-neighbouring has its corners within cutoff + lmax + skin of the point, ghosts (the ghost
    // cutoff) and each the only image within half the box's width: found. A triangle whose
    // corners came out farther, not all on this rank or not one image of the triangle (an edge
    // longer than lmax, which check_edges forbids) cannot, and is left out until then.
    const double l2max = lmax * lmax * (1.0 + 1e-9), half2 = half_width2();
    double **st = store_->astore;
    for (std::size_t k = 0; k < mtag_.size(); ++k) {
      const int i = atom->map(mtag_[k]);
      if (i < 0 || i >= nlocal) continue;    // owned elsewhere now: searched there
      cmap_.clear();
      auto corner = [&](tagint tv) {
        for (const auto &c : cmap_)
          if (c.first == tv) return c.second;
        int j = atom->map(tv);
        if (j >= 0) j = near_image(i, j, half2);
        cmap_.emplace_back(tv, j);
        return j;
      };
      auto edge_ok = [&](int a, int b) {
        const double dx = x[a][0] - x[b][0], dy = x[a][1] - x[b][1], dz = x[a][2] - x[b][2];
        return dx * dx + dy * dy + dz * dz <= l2max;
      };
      slot_[i] = (int) tmp_pt_.size();
      tmp_pt_.push_back(i);
      tmp_beg_.push_back((int) tmp_tri_.size());
      for (int e = mbeg_[k]; e < mbeg_[k + 1]; ++e) {
        const int t = mtri_[e];
        int v[3];
        for (int c = 0; c < 3; ++c) v[c] = corner(tri[3 * t + c]);
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || !edge_ok(v[0], v[1]) || !edge_ok(v[1], v[2]) || !edge_ok(v[2], v[0]))
          v[0] = v[1] = v[2] = -1;
        tmp_tri_.push_back(t);
        tmp_cor_.insert(tmp_cor_.end(), v, v + 3);
      }
    }
    // points that came from another rank since the lists were made: searched now, as far as the
    // bound may still let a triangle come (it has used `used` of the skin since the build)
    arrivals_.clear();
    for (int i = 0; i < nlocal; ++i)
      if ((mask[i] & groupbit) && slot_[i] < 0 && st[i][3] != comm->me) {
        arrivals_.push_back(i);
        st[i][3] = comm->me;
      }
    if (!arrivals_.empty()) {
      list_arrivals += (bigint) arrivals_.size();
      bin(cutoff + skin + used);
      search(cutoff + skin + used, groupbit, other_cells, arrivals_);
    }
    list_remaps++;
  }
  mapped_ = ncalls;

  // points in ascending local index, each list in ascending triangle index (as near() gives it)
  lpt_.clear();
  lbeg_.assign(1, 0);
  lcor_.clear();
  mtag_.clear();
  mbeg_.assign(1, 0);
  mtri_.clear();
  tmp_beg_.push_back((int) tmp_tri_.size());    // records are contiguous: r ends where r + 1 begins
  for (int i = 0; i < nlocal; ++i) {
    const int r = slot_[i];
    if (r < 0) continue;
    const std::size_t before = lcor_.size();
    for (int e = tmp_beg_[r]; e < tmp_beg_[r + 1]; ++e) {
      mtri_.push_back(tmp_tri_[e]);
      const int *v = &tmp_cor_[3 * (std::size_t) e];
      if (v[0] >= 0) lcor_.insert(lcor_.end(), v, v + 3);
    }
    if (mtri_.size() == (std::size_t) mbeg_.back()) continue;
    mtag_.push_back(tag[i]);
    mbeg_.push_back((int) mtri_.size());
    if (lcor_.size() == before) continue;
    lpt_.push_back(i);
    lbeg_.push_back((int) (lcor_.size() / 3));
  }
  return fresh;
}

void BloodlbSurface::zero_forces()
{
  if (atom->nmax > nmax_) {
    memory->destroy(fm);
    nmax_ = atom->nmax;
    memory->create(fm, nmax_, 3, "bloodlb/surface:fm");
  }
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; ++i) fm[i][0] = fm[i][1] = fm[i][2] = 0.0;
}

int BloodlbSurface::pack_reverse(int n, int first, double *buf) const
{
  int m = 0;
  for (int i = first; i < first + n; ++i) {
    buf[m++] = fm[i][0];
    buf[m++] = fm[i][1];
    buf[m++] = fm[i][2];
  }
  return m;
}

void BloodlbSurface::unpack_reverse(int n, const int *list, const double *buf)
{
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const int j = list[i];
    fm[j][0] += buf[m++];
    fm[j][1] += buf[m++];
    fm[j][2] += buf[m++];
  }
}

int BloodlbSurface::cell_count(const Atom *atom, int groupbit, MPI_Comm world)
{
  tagint mx = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) mx = std::max(mx, atom->molecule[i]);
  tagint all = 0;
  MPI_Allreduce(&mx, &all, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  return (int) all;
}

void BloodlbSurface::add_forces() const
{
  double **f = atom->f;
  for (int i = 0; i < atom->nlocal; ++i)
    for (int d = 0; d < 3; ++d) f[i][d] += fm[i][d];
}

// sum over the four points of x (x) F: the pair acts along p - c = s n
void BloodlbSurface::virial_pair(double *virial, double fr, double s, const double n[3])
{
  const double w = fr * s;
  virial[0] += w * n[0] * n[0];
  virial[1] += w * n[1] * n[1];
  virial[2] += w * n[2] * n[2];
  virial[3] += w * n[0] * n[1];
  virial[4] += w * n[0] * n[2];
  virial[5] += w * n[1] * n[2];
}

double BloodlbSurface::memory_usage() const
{
  return 3.0 * nmax_ * sizeof(double) + tri.capacity() * sizeof(tagint) +
      (inc.capacity() + inc_off.capacity() + 2 * vstamp_.capacity() + img_.capacity() + 2 * img_beg_.capacity() + 2 * bimg_.capacity() +
       bstart_.capacity() + 3 * bj_.capacity()) * sizeof(int) +
      bx_.capacity() * sizeof(double) +
      (lpt_.capacity() + lbeg_.capacity() + lcor_.capacity() + mbeg_.capacity() + mtri_.capacity()) * sizeof(int) +
      mtag_.capacity() * sizeof(tagint) +
      (bmol_.capacity() + btag_.capacity() + bone_.capacity()) * sizeof(tagint);
}
