/* ----------------------------------------------------------------------
   BloodLB: fix bloodlb/contrast -- the cells' interior relaxes with tau_in = 1/2 + lambda
   (tau - 1/2), the plasma with the fluid's tau.

   Which node is inside which cell is core/indicator.h (exact ray casting along x, incremental
   per cell, across periodic and Lees-Edwards images); this fix feeds it the cells' meshes and
   hands the fluid one phase byte per node. Every rank needs every cell that can reach its block
   as a whole unwrapped mesh, so the group's unwrapped positions are gathered on every rank
   (one MPI_Allgatherv per update): the cost is 32 bytes per vertex and update on every rank,
   and the result does not depend on the processor grid. Each update happens in end_of_step,
   after the fluid's step, with the positions and box tilt of t + dt: the next collision uses
   the flags of the state it starts from.
------------------------------------------------------------------------- */

#include "fix_bloodlb_contrast.h"

#include "bloodlb_args.h"
#include "bloodlb_surface.h"
#include "fix_bloodlb_fluid.h"
#include "indicator.h"

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "modify.h"
#include "update.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
// The leak check's volume test: flagged volume against mesh volume within
// max(VOLUME_TOL, LATTICE_K A dx / V). Counting the nodes inside a cell misses its volume by a
// placement-dependent amount of zero mean that scales with the surface (A dx / V): a disc whose
// faces lie along lattice planes gains or loses whole layers of nodes. LATTICE_K is 1.5 times
// the largest ratio measured over placements (doc/fix_bloodlb_contrast.rst).
constexpr double VOLUME_TOL = 0.02;
constexpr double LATTICE_K = 0.15;
}

FixBloodlbContrast::FixBloodlbContrast(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), fluid_(nullptr), lambda_(-1.0), every_(1), check_every_(0), leak_step_(-1),
    nvert_(0), vec_{0.0, 0.0, 0.0}
{
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 0;
  using namespace bloodlb_args;
  Parser p(error, "Fix bloodlb/contrast");
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const char *key = arg[iarg];
    if (strcmp(key, "fluid") == 0) {
      p.need(iarg, narg, arg, 1, "fix-ID");
      fluid_id_ = arg[iarg + 1];
    } else if (strcmp(key, "lambda") == 0) {
      p.need(iarg, narg, arg, 1, "viscosity ratio");
      lambda_ = p.real(key, arg[iarg + 1], positive(), "the cytoplasm's viscosity over the plasma's");
    } else if (strcmp(key, "every") == 0) {
      p.need(iarg, narg, arg, 1, "steps");
      every_ = p.integer(key, arg[iarg + 1], 1);
    } else if (strcmp(key, "check") == 0) {
      p.need(iarg, narg, arg, 1, "steps");
      check_every_ = p.integer(key, arg[iarg + 1], 0);
    } else if (strcmp(key, "debug_leak") == 0) {
      p.need(iarg, narg, arg, 1, "step");
      leak_step_ = p.integer(key, arg[iarg + 1], 0);
    } else {
      p.unknown(key, {"fluid", "lambda", "every", "check", "debug_leak"});
    }
  }
  if (fluid_id_.empty()) p.fail("missing 'fluid <fix-ID>' of a fix bloodlb/fluid");
  if (lambda_ < 0.0) p.fail("missing 'lambda <ratio>' (the cytoplasm's viscosity over the plasma's, e.g. 5)");
  if (!atom->molecule_flag)
    p.fail("needs molecule IDs (one per cell): use atom_style bloodlb/membrane or another style with molecules");
  if (!atom->avec->angles_allow) p.fail("needs the cells' triangles as angles (atom style with angles)");
}

FixBloodlbContrast::~FixBloodlbContrast() = default;

int FixBloodlbContrast::setmask()
{
  return POST_FORCE;
}

void FixBloodlbContrast::init()
{
  const int ifix = modify->find_fix(fluid_id_);
  if (ifix < 0) error->all(FLERR, "Fix bloodlb/contrast: fluid fix '{}' does not exist", fluid_id_);
  if (strcmp(modify->fix[ifix]->style, "bloodlb/fluid") != 0)
    error->all(FLERR, "Fix bloodlb/contrast: fix '{}' is a {}, not a bloodlb/fluid", fluid_id_,
               modify->fix[ifix]->style);
  auto *fl = dynamic_cast<FixBloodlbFluid *>(modify->fix[ifix]);
  for (int k = 0; k < modify->nfix; ++k)
    if (modify->fix[k] != this && strcmp(modify->fix[k]->style, "bloodlb/contrast") == 0) {
      auto *o = dynamic_cast<FixBloodlbContrast *>(modify->fix[k]);
      if (o && o->fluid_id_ == fluid_id_)
        error->all(FLERR, "Fix bloodlb/contrast: fix {} already sets the viscosity contrast of fluid {}; "
                          "one fix bloodlb/contrast per fluid (give it all the cells)", o->id, fluid_id_);
    }
  fluid_ = fl;
  const auto &dec = fluid_->grid().decomposition();
  const auto &lat = fluid_->grid().lattice();
  bloodlb::IndicatorGrid g;
  const double dx = fluid_->units().dx;
  for (int d = 0; d < 3; ++d) {
    g.global[d] = dec.N[d];
    g.lo[d] = dec.lo(d);
    g.n[d] = dec.count(d);
    g.origin[d] = domain->boxlo[d] + 0.5 * dx;
  }
  g.dx = dx;
  g.base = lat.idx(0, 0, 0);
  g.sy = lat.idx(0, 1, 0) - g.base;
  g.sz = lat.idx(0, 0, 1) - g.base;
  g.size = lat.nodes_with_halo();
  try {
    ind_ = std::make_unique<bloodlb::Indicator>(g);
    fresh_ = std::make_unique<bloodlb::Indicator>(g);
  } catch (const std::invalid_argument &e) {
    // the same grid description on every rank up to its own block: a programming error here
    error->one(FLERR, "Fix bloodlb/contrast: the fluid's grid is not usable for the indicator: {}", e.what());
  }
  phase_.assign(g.size, 0);
  ind_->attach_phase(phase_.data());    // the indicator keeps the bytes where it writes runs
  build_mesh();
  // a new run or a restart: from scratch, with the positions and tilt of now, so that the
  // fluid's output at the run's first step (its setup) shows the cells too
  refresh(domain->triclinic ? domain->xy : 0.0, true);
  fluid_->set_contrast(phase_.data(), lambda_);
}

/* ----------------------------------------------------------------------
   the cells' triangles (angles of the group's atoms, the triangle table of bloodlb_surface),
   identical on every rank; each cell's mesh must be closed
------------------------------------------------------------------------- */

void FixBloodlbContrast::build_mesh()
{
  BloodlbSurface surf(lmp, "Fix bloodlb/contrast", "unused");
  surf.build(groupbit, group->names[igroup], 1.0);
  tagint maxtag = 0;
  for (int i = 0; i < atom->nlocal; ++i) maxtag = std::max(maxtag, atom->tag[i]);
  MPI_Allreduce(MPI_IN_PLACE, &maxtag, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  if (maxtag > INT_MAX / 3)
    error->all(FLERR, "Fix bloodlb/contrast: atom IDs up to {} are beyond this fix's index range", maxtag);
  nvert_ = maxtag;
  // molecule ID and group membership per atom ID, on every rank
  std::vector<int> mol(nvert_, 0), ingroup(nvert_, 0);
  for (int i = 0; i < atom->nlocal; ++i) {
    mol[atom->tag[i] - 1] = (int) atom->molecule[i];
    ingroup[atom->tag[i] - 1] = (atom->mask[i] & groupbit) ? 1 : 0;
  }
  MPI_Allreduce(MPI_IN_PLACE, mol.data(), (int) nvert_, MPI_INT, MPI_MAX, world);
  MPI_Allreduce(MPI_IN_PLACE, ingroup.data(), (int) nvert_, MPI_INT, MPI_MAX, world);
  const std::size_t nt = surf.tri.size() / 3;
  tri_.resize(3 * nt);
  tri_cell_.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const tagint a = surf.tri[3 * t + k];
      if (a < 1 || a > nvert_ || !ingroup[a - 1])
        error->all(FLERR, "Fix bloodlb/contrast: triangle (angle) {} {} {} has atom {} outside group {}: a cell's "
                          "vertices must all be in the group", surf.tri[3 * t], surf.tri[3 * t + 1],
                   surf.tri[3 * t + 2], a, group->names[igroup]);
      tri_[3 * t + k] = (int) (a - 1);
    }
    const int m = mol[tri_[3 * t + 1]];
    if (m <= 0 || mol[tri_[3 * t]] != m || mol[tri_[3 * t + 2]] != m)
      error->all(FLERR, "Fix bloodlb/contrast: triangle (angle) {} {} {} joins molecules {}, {}, {}: each triangle "
                        "must lie on one cell (molecule ID > 0)", surf.tri[3 * t], surf.tri[3 * t + 1],
                 surf.tri[3 * t + 2], mol[tri_[3 * t]], m, mol[tri_[3 * t + 2]]);
    tri_cell_[t] = m;
  }
  // closed: every edge of a cell on exactly two of its triangles
  std::vector<std::pair<uint64_t, int>> edges;
  edges.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = tri_[3 * t + k], b = tri_[3 * t + (k + 1) % 3];
      edges.emplace_back((std::min(a, b) << 32) | std::max(a, b), tri_cell_[t]);
    }
  std::sort(edges.begin(), edges.end());
  for (std::size_t e = 0; e < edges.size();) {
    std::size_t f = e;
    while (f < edges.size() && edges[f].first == edges[e].first) ++f;
    if (f - e != 2)
      error->all(FLERR, "Fix bloodlb/contrast: the mesh of cell {} is not closed: edge {}-{} is on {} triangle{} "
                        "(a closed surface has 2 on every edge)", edges[e].second, (edges[e].first >> 32) + 1,
                 (edges[e].first & 0xffffffffu) + 1, f - e, f - e == 1 ? "" : "s");
    e = f;
  }
  cells_ = tri_cell_;
  std::sort(cells_.begin(), cells_.end());
  cells_.erase(std::unique(cells_.begin(), cells_.end()), cells_.end());
  if (cells_.empty() && comm->me == 0)
    error->warning(FLERR, "Fix bloodlb/contrast: group {} has no cell (no triangles): no node is inside",
                   group->names[igroup]);
  x_.assign(3 * (std::size_t) nvert_, 0.0);
}

void FixBloodlbContrast::gather_positions(double tilt)
{
  double **x = atom->x;
  const imageint *image = atom->image;
  sendbuf_.clear();
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(atom->mask[i] & groupbit)) continue;
    const int ix = (image[i] & IMGMASK) - IMGMAX;
    const int iy = ((image[i] >> IMGBITS) & IMGMASK) - IMGMAX;
    const int iz = (image[i] >> IMG2BITS) - IMGMAX;
    // unwrapped with the tilt of the positions' time (fix bloodlb/fluid wraps y with it)
    sendbuf_.push_back((double) atom->tag[i]);
    sendbuf_.push_back(x[i][0] + ix * domain->xprd + iy * tilt);
    sendbuf_.push_back(x[i][1] + iy * domain->yprd);
    sendbuf_.push_back(x[i][2] + iz * domain->zprd);
  }
  const int n = (int) sendbuf_.size();
  counts_.resize(comm->nprocs);
  displs_.resize(comm->nprocs);
  MPI_Allgather(&n, 1, MPI_INT, counts_.data(), 1, MPI_INT, world);
  int total = 0;
  for (int p = 0; p < comm->nprocs; ++p) {
    displs_[p] = total;
    total += counts_[p];
  }
  recvbuf_.resize(total);
  MPI_Allgatherv(sendbuf_.data(), n, MPI_DOUBLE, recvbuf_.data(), counts_.data(), displs_.data(), MPI_DOUBLE,
                 world);
  for (int m = 0; m < total; m += 4) {
    const std::size_t a = (std::size_t) recvbuf_[m] - 1;
    if (a < (std::size_t) nvert_)
      for (int d = 0; d < 3; ++d) x_[3 * a + d] = recvbuf_[m + 1 + d];
  }
}

// The core throws on a mesh it cannot cast (an open or self-crossing surface seen by some
// rows of some rank): every rank stops with the message of the lowest failing rank.
void FixBloodlbContrast::fail_from_core(const char *what)
{
  int mine = what ? comm->me : INT_MAX, first = INT_MAX;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, world);
  if (first == INT_MAX) return;
  char msg[512] = {0};
  if (comm->me == first) strncpy(msg, what, sizeof(msg) - 1);
  MPI_Bcast(msg, sizeof(msg), MPI_CHAR, first, world);
  error->all(FLERR, "Fix bloodlb/contrast: at step {} the inside/outside indicator failed: {}", update->ntimestep,
             msg);
}

void FixBloodlbContrast::refresh(double tilt, bool scratch)
{
  gather_positions(tilt);
  bloodlb::CellMeshes m;
  m.x = x_.data();
  m.nv = (int) nvert_;
  m.tri = tri_.data();
  m.tri_cell = tri_cell_.data();
  m.nt = (int) tri_cell_.size();
  ind_->set_le_offset(tilt);
  std::string err;
  try {
    if (scratch)
      ind_->compute(m);
    else
      ind_->update(m);
  } catch (const std::invalid_argument &e) {
    err = e.what();
  }
  fail_from_core(err.empty() ? nullptr : err.c_str());
  if (update->ntimestep == leak_step_) {
    // debug_leak: one node outside every cell flagged (rank 0's first), for the check's own test
    const auto &lat = fluid_->grid().lattice();
    bool done = comm->me != 0;
    for (int k = 0; k < lat.nz() && !done; ++k)
      for (int j = 0; j < lat.ny() && !done; ++j)
        for (int i = 0; i < lat.nx() && !done; ++i)
          if (!phase_[lat.idx(i, j, k)]) {
            phase_[lat.idx(i, j, k)] = 1;
            done = true;
          }
  }
  const bigint s = update->ntimestep;
  if (check_every_ > 0 && s % check_every_ == 0) {
    bloodlb::CellMeshes mm = m;
    fresh_->set_le_offset(tilt);
    try {
      fresh_->compute(mm);
    } catch (const std::invalid_argument &e) {
      err = e.what();
    }
    fail_from_core(err.empty() ? nullptr : err.c_str());
    check();
  }
}

/* ----------------------------------------------------------------------
   the leak check: the phase bytes the fluid uses against a from-scratch cast of the same
   meshes (a flagged node outside every cell, or an inside node not flagged), and each cell's
   flagged volume against its mesh volume
------------------------------------------------------------------------- */

void FixBloodlbContrast::check()
{
  const auto &lat = fluid_->grid().lattice();
  const auto &dec = fluid_->grid().decomposition();
  const int *cf = fresh_->cell();
  long long loc[2] = {0, 0}, glob[2];
  long long first = LLONG_MAX;    // global node index of the first bad node
  for (int k = 0; k < lat.nz(); ++k)
    for (int j = 0; j < lat.ny(); ++j)
      for (int i = 0; i < lat.nx(); ++i) {
        const std::size_t id = lat.idx(i, j, k);
        const bool flagged = phase_[id] != 0, inside = cf[id] >= 0;
        if (flagged == inside) continue;
        ++loc[flagged ? 0 : 1];
        const long long g = ((long long) (dec.lo(2) + k) * dec.N[1] + dec.lo(1) + j) * dec.N[0] + dec.lo(0) + i;
        first = std::min(first, g);
      }
  MPI_Allreduce(loc, glob, 2, MPI_LONG_LONG, MPI_SUM, world);
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_LONG_LONG, MPI_MIN, world);
  vec_[2] += 1.0;
  if (glob[0] || glob[1]) {
    const long long gx = first % dec.N[0], gy = (first / dec.N[0]) % dec.N[1], gz = first / ((long long) dec.N[0] * dec.N[1]);
    error->all(FLERR, "Fix bloodlb/contrast: leak check failed at step {}: {} node(s) flagged inside a cell lie "
                      "outside every cell and {} node(s) inside a cell are not flagged (first: node {} {} {}); the "
                      "incremental indicator disagrees with a cast from scratch", update->ntimestep, glob[0],
               glob[1], gx, gy, gz);
  }
  // volumes: count over ranks against the mesh volume (the same global mesh on every rank)
  const std::size_t nc = cells_.size();
  std::vector<double> cnt(nc), vol(nc, 0.0), area(nc, 0.0), ref(3 * nc, 0.0);
  for (std::size_t c = 0; c < nc; ++c) cnt[c] = (double) ind_->count(cells_[c]);
  MPI_Allreduce(MPI_IN_PLACE, cnt.data(), (int) nc, MPI_DOUBLE, MPI_SUM, world);
  std::vector<char> have(nc, 0);
  for (std::size_t t = 0; t < tri_cell_.size(); ++t) {
    const std::size_t c = std::lower_bound(cells_.begin(), cells_.end(), tri_cell_[t]) - cells_.begin();
    const double *p0 = &x_[3 * tri_[3 * t]], *p1 = &x_[3 * tri_[3 * t + 1]], *p2 = &x_[3 * tri_[3 * t + 2]];
    if (!have[c]) {    // about a point of the cell: unwrapped positions grow under shear
      for (int d = 0; d < 3; ++d) ref[3 * c + d] = p0[d];
      have[c] = 1;
    }
    double a[3], b[3], e[3];
    for (int d = 0; d < 3; ++d) {
      a[d] = p0[d] - ref[3 * c + d];
      b[d] = p1[d] - ref[3 * c + d];
      e[d] = p2[d] - ref[3 * c + d];
    }
    vol[c] += (a[0] * (b[1] * e[2] - b[2] * e[1]) + a[1] * (b[2] * e[0] - b[0] * e[2]) +
               a[2] * (b[0] * e[1] - b[1] * e[0])) / 6.0;
    double u[3], w[3];
    for (int d = 0; d < 3; ++d) {
      u[d] = b[d] - a[d];
      w[d] = e[d] - a[d];
    }
    const double n0 = u[1] * w[2] - u[2] * w[1], n1 = u[2] * w[0] - u[0] * w[2], n2 = u[0] * w[1] - u[1] * w[0];
    area[c] += 0.5 * std::sqrt(n0 * n0 + n1 * n1 + n2 * n2);
  }
  const double dx = fluid_->units().dx, dv = dx * dx * dx;
  double worst = 0.0;
  for (std::size_t c = 0; c < nc; ++c) {
    const double v = std::fabs(vol[c]), err = std::fabs(cnt[c] * dv / v - 1.0);
    const double tol = std::max(VOLUME_TOL, LATTICE_K * area[c] * dx / v);
    worst = std::max(worst, err);
    if (!(err <= tol))
      error->all(FLERR, "Fix bloodlb/contrast: leak check failed at step {}: cell {} has {:.0f} fluid nodes "
                        "flagged inside ({:.6g} volume units) against its mesh volume {:.6g}: {:.2f}% off, beyond "
                        "the {:.2f}% the lattice alone can miss for its area {:.6g} (max(2%, {} A dx / V)); "
                        "the indicator is wrong, or the cell is too thin for the lattice (use a finer dx)",
                 update->ntimestep, cells_[c], cnt[c], cnt[c] * dv, v, 100.0 * err, 100.0 * tol, area[c],
                 LATTICE_K);
  }
  vec_[1] = worst;
}

/* ---------------------------------------------------------------------- */

void FixBloodlbContrast::setup(int /*vflag*/)
{
  // every fluid init forgets the contrast (this fix may be gone by the next run): the fluid's
  // init may have come after this fix's
  fluid_->set_contrast(phase_.data(), lambda_);
}

// In post_force the vertices are at t + dt already (fix bloodlb/ibm moves them in
// initial_integrate) and fix bloodlb/fluid wrapped them in y with the tilt of t + dt (its
// tilt_next(), which the box also has except on a flip step). The fluid's step from t to t + dt,
// in its end_of_step, then relaxes with the flags of the cells at t + dt, and its .vti of t + dt
// shows them.
void FixBloodlbContrast::post_force(int /*vflag*/)
{
  const bigint s = update->ntimestep;
  if (s % every_ != 0 && !(check_every_ > 0 && s % check_every_ == 0) && s != leak_step_) return;
  const double tilt = fluid_->tilt_next();
  refresh(tilt, false);
}

double FixBloodlbContrast::compute_vector(int n)
{
  if (n == 0) {
    long loc = 0;
    for (int c : cells_) loc += ind_->count(c);
    double l = (double) loc, g = 0.0;
    MPI_Allreduce(&l, &g, 1, MPI_DOUBLE, MPI_SUM, world);
    vec_[0] = g;
  }
  return vec_[n];
}

double FixBloodlbContrast::memory_usage()
{
  return (double) phase_.size() * (1 + 2 * sizeof(int)) + x_.capacity() * sizeof(double) +
      (tri_.capacity() + tri_cell_.capacity()) * sizeof(int);
}
