/* ----------------------------------------------------------------------
   BloodLB: fix bloodlb/morse -- nanoparticles repelled by membrane triangles.

   Energy: U = sum over NPs i, over cells C: U_l(d_iC), with d_iC the exact distance from the NP
   centre to the triangulated surface of cell C, i.e. the smallest point-triangle distance over
   C's triangles (one closest triangle per cell: a sum over triangles would count the surface
   two or six times near an edge or a vertex). U_l is the shifted Morse potential of the paper
   (core/morse_surface) or, with 'implicit yes', its Moreau envelope for lambda_i = dt times the
   NP's mobility in fix bloodlb/np. The envelope's force is that of a backward-Euler step, so
   the explicit overdamped step of fix bloodlb/np lands where an implicit one would: stable at
   any stiffness, with forces that are still exact derivatives of one energy.
   Forces: the NP gets F n, the closest triangle's vertices -w_k F n (w: barycentric weights of
   the closest point), so they balance and carry no torque.
   Search: each owned NP looks at the membrane atoms (owned and ghost) binned this step
   (bloodlb_surface) within r0 plus the longest edge now; the triangles of those atoms come from
   a table of all triangles by atom ID held by every rank; vertices are taken as their closest
   images to the NP (periodic, sheared boxes). Each NP is handled by its owner only; the
   vertices' forces go to a ghost-aware array that is reverse-communicated, so the result is
   independent of the newton settings.
------------------------------------------------------------------------- */

#include "fix_bloodlb_morse.h"

#include "bloodlb_surface.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_bloodlb_fluid.h"
#include "fix_bloodlb_np.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"
#include "utils.h"

#include "bloodlb_args.h"
#include "vec3.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;
namespace ms = bloodlb::morse;

FixBloodlbMorse::FixBloodlbMorse(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), mgroupbit_(0), implicit_(true), move_inside_(false), lmax_user_(0.0), npfix_(nullptr),
    surf_(nullptr), energy_(0.0), reduced_energy_(0.0), energy_reduced_(false), stats_reduced_(false),
    kappa_(0.0), close_warned_(false), inside_warned_(false)
{
  morse_.De = morse_.beta = morse_.r0 = -1.0;
  using namespace bloodlb_args;
  Parser p(error, "Fix bloodlb/morse");
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    p.need(iarg, narg, arg, 1);
    const char *val = arg[iarg + 1];
    if (key == "membrane") {
      mgroup_id_ = val;
      if (group->find(mgroup_id_) < 0) p.fail(fmt::format("membrane group '{}' does not exist", val));
    } else if (key == "De") {
      morse_.De = p.real(key, val, positive());
    } else if (key == "beta") {
      morse_.beta = p.real(key, val, positive());
    } else if (key == "r0") {
      morse_.r0 = p.real(key, val, positive());
    } else if (key == "lmax") {
      lmax_user_ = p.real(key, val, positive());
    } else if (key == "skin") {
      skin_user_ = p.real(key, val, nonnegative());
    } else if (key == "np") {
      np_id_ = val;
    } else if (key == "inside") {
      move_inside_ = p.choice(key, val, {"error", "move"}) == 1;
    } else if (key == "implicit") {
      implicit_ = p.choice(key, val, {"yes", "no"}) == 0;
    } else
      p.unknown(arg[iarg], {"membrane", "De", "beta", "r0", "implicit", "np", "lmax", "inside", "skin"});
  }
  if (mgroup_id_.empty()) p.fail("missing 'membrane <group-ID>'");
  if (morse_.De < 0.0) p.fail("missing 'De <energy>'");
  if (morse_.beta < 0.0) p.fail("missing 'beta <1/length>'");
  if (morse_.r0 < 0.0) p.fail("missing 'r0 <length>'");
  if (mgroup_id_ == group->names[igroup])
    p.fail(fmt::format("the NP group and the membrane group are both '{}'", mgroup_id_));

  scalar_flag = 1;    // the energy
  extscalar = 1;
  vector_flag = 1;
  size_vector = 9;
  extvector = 0;
  global_freq = 1;
  energy_global_flag = 1;
  virial_global_flag = 1;
  thermo_virial = 1;
  comm_reverse = 3;
  for (int k = 0; k < 9; ++k) stats_[k] = reduced_[k] = 0.0;
  dmin_run_ = morse_.r0;
  surf_ = new BloodlbSurface(lmp, "Fix bloodlb/morse", "r0");
}

FixBloodlbMorse::~FixBloodlbMorse()
{
  delete surf_;
}

void FixBloodlbMorse::post_constructor()
{
  surf_->make_store(id);
}

int FixBloodlbMorse::setmask()
{
  return POST_FORCE | MIN_POST_FORCE | PRE_EXCHANGE | POST_NEIGHBOR;
}

// the candidate lists' reference positions across wraps and migration (bloodlb_surface)
void FixBloodlbMorse::pre_exchange()
{
  surf_->pre_exchange();
}

void FixBloodlbMorse::post_neighbor()
{
  surf_->post_neighbor();
}

void FixBloodlbMorse::init()
{
  if (!atom->molecule_flag || atom->molecular != Atom::MOLECULAR)
    error->all(FLERR, "Fix bloodlb/morse needs molecule IDs (one per cell) and the cells' triangles as "
                      "angles: use atom_style bloodlb/membrane");
  const int mg = group->find(mgroup_id_);
  if (mg < 0) error->all(FLERR, "Fix bloodlb/morse: membrane group '{}' does not exist", mgroup_id_);
  mgroupbit_ = group->bitmask[mg];
  int both = 0, bothall = 0;
  for (int i = 0; i < atom->nlocal; ++i)
    if ((atom->mask[i] & groupbit) && (atom->mask[i] & mgroupbit_)) both = 1;
  MPI_Allreduce(&both, &bothall, 1, MPI_INT, MPI_MAX, world);
  if (bothall)
    error->all(FLERR, "Fix bloodlb/morse: atoms are in both the NP group '{}' and the membrane group '{}'",
               group->names[igroup], mgroup_id_);

  // the fix bloodlb/np that moves the NPs: its mobility and time step define the implicit step
  npfix_ = nullptr;
  if (!np_id_.empty()) {
    const int ifix = modify->find_fix(np_id_);
    if (ifix < 0) error->all(FLERR, "Fix bloodlb/morse: np fix '{}' does not exist", np_id_);
    if (strcmp(modify->fix[ifix]->style, "bloodlb/np") != 0)
      error->all(FLERR, "Fix bloodlb/morse: fix '{}' is a {}, not a bloodlb/np", np_id_, modify->fix[ifix]->style);
    npfix_ = dynamic_cast<FixBloodlbNP *>(modify->fix[ifix]);
  } else {
    int n = 0;
    for (int k = 0; k < modify->nfix; ++k)
      if (strcmp(modify->fix[k]->style, "bloodlb/np") == 0) {
        npfix_ = dynamic_cast<FixBloodlbNP *>(modify->fix[k]);
        n++;
      }
    if (n > 1)
      error->all(FLERR, "Fix bloodlb/morse: {} fixes bloodlb/np are defined: name the one moving group '{}' "
                        "with 'np <fix-ID>'", n, group->names[igroup]);
  }
  if (implicit_ && !npfix_)
    error->all(FLERR, "Fix bloodlb/morse: 'implicit yes' needs the fix bloodlb/np moving the NPs (none is "
                      "defined): define it, or use 'implicit no'");

  surf_->build(mgroupbit_, mgroup_id_, lmax_user_);
  check_inside();

  // the ghost atoms must hold every vertex of a triangle within r0 until the next re-neighbouring
  // default: half the lattice spacing, as fix bloodlb/contact's at its default range: how long
  // the lists last is set by how far the flow moves NPs and vertices relative to each other per
  // step, which scales with the lattice, not with r0 (doc/benchmarks.rst, Cells); r0/2 without
  // a fluid
  // a (small) box or ghost cutoff that has no room for it gets as much as fits, at least r0/2
  const double cut = morse_.r0 + surf_->lmax + neighbor->skin;
  skin_ = skin_user_;
  if (skin_ < 0.0) {
    skin_ = SKIN_DEFAULT * morse_.r0;
    for (int k = 0; k < modify->nfix; ++k)
      if (strcmp(modify->fix[k]->style, "bloodlb/fluid") == 0) {
        const double dx = dynamic_cast<FixBloodlbFluid *>(modify->fix[k])->units().dx;
        skin_ = std::max(skin_, std::min(SKIN_DEFAULT * dx, 0.9 * surf_->search_skin_room(cut)));
        break;
      }
  }
  surf_->check_cutoff(cut, skin_);
}

// No NP may start inside a cell: the Morse force only acts within r0 of the membrane, so an NP
// deeper inside would stay there unseen. Each rank gathers every cell's unwrapped vertices (once
// per run), and tests its own NPs, at the image of each closest to the cell's centre, with the
// winding number of the closed cell. 'inside move' puts each NP found inside at r0 outside the
// closest point of that cell's surface; otherwise (and if an NP is still inside) an ERROR lists
// how many and the first few.
void FixBloodlbMorse::check_inside()
{
  const std::vector<tagint> &tri_ = surf_->tri;
  const tagint maxtag = surf_->maxtag();
  if (maxtag <= 0) return;
  if (maxtag > INT_MAX / 3)
    error->all(FLERR, "Fix bloodlb/morse: membrane atom IDs up to {} are too large for the inside check", maxtag);
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  const tagint *tag = atom->tag;
  std::vector<double> xu(3 * (maxtag + 1), 0.0), xuall(xu.size(), 0.0);
  std::vector<tagint> mol(maxtag + 1, 0), molall(mol.size(), 0);
  for (int i = 0; i < nlocal; ++i)
    if ((atom->mask[i] & mgroupbit_) && tag[i] <= maxtag) {
      domain->unmap(x[i], atom->image[i], &xu[3 * tag[i]]);
      mol[tag[i]] = atom->molecule[i];
    }
  MPI_Allreduce(xu.data(), xuall.data(), (int) xu.size(), MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(mol.data(), molall.data(), (int) mol.size(), MPI_LMP_TAGINT, MPI_SUM, world);
  std::vector<const double *> pos(maxtag + 1);
  for (tagint t = 0; t <= maxtag; ++t) pos[t] = &xuall[3 * t];

  // the cells: their triangles (atom IDs as vertex ids), bounding boxes and centres
  struct Cell {
    tagint id;
    std::vector<int> tri;
    double lo[3], hi[3], centre[3];
  };
  std::vector<Cell> cells;
  for (std::size_t k = 0; k < tri_.size(); k += 3) {
    const tagint id = molall[tri_[k]];
    if (cells.empty() || cells.back().id != id) {
      auto it = std::find_if(cells.begin(), cells.end(), [id](const Cell &c) { return c.id == id; });
      if (it == cells.end()) cells.push_back({id, {}, {1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}, {0, 0, 0}});
      else std::rotate(it, it + 1, cells.end());    // keep the current cell last
    }
    Cell &c = cells.back();
    for (int v = 0; v < 3; ++v) {
      c.tri.push_back((int) tri_[k + v]);
      for (int d = 0; d < 3; ++d) {
        c.lo[d] = std::min(c.lo[d], pos[tri_[k + v]][d]);
        c.hi[d] = std::max(c.hi[d], pos[tri_[k + v]][d]);
      }
    }
  }
  std::sort(cells.begin(), cells.end(), [](const Cell &a, const Cell &b) { return a.id < b.id; });
  for (Cell &c : cells)
    for (int d = 0; d < 3; ++d) c.centre[d] = 0.5 * (c.lo[d] + c.hi[d]);

  // the image of NP i closest to cell c's centre, if inside its bounding box and the cell
  auto inside = [&](int i, const Cell &c, double p[3]) {
    double dx[3];
    domain->unmap(x[i], atom->image[i], p);
    for (int d = 0; d < 3; ++d) dx[d] = p[d] - c.centre[d];
    domain->minimum_image(dx);
    for (int d = 0; d < 3; ++d) {
      p[d] = c.centre[d] + dx[d];
      if (p[d] < c.lo[d] || p[d] > c.hi[d]) return false;
    }
    return ms::winding_number(p, (int) c.tri.size() / 3, c.tri.data(), pos.data()) > 0.5;
  };
  // this rank's NPs inside, as (atom ID, cell ID, x, y, z) in ascending atom ID
  auto find = [&](std::vector<std::array<double, 5>> &found, std::vector<std::pair<int, int>> &which) {
    found.clear();
    which.clear();
    for (int i = 0; i < nlocal; ++i) {
      if (!(atom->mask[i] & groupbit)) continue;
      for (int k = 0; k < (int) cells.size(); ++k) {
        double p[3];
        if (!inside(i, cells[k], p)) continue;
        found.push_back({(double) tag[i], (double) cells[k].id, x[i][0], x[i][1], x[i][2]});
        which.emplace_back(i, k);
        break;
      }
    }
  };
  std::vector<std::array<double, 5>> found;
  std::vector<std::pair<int, int>> which;
  find(found, which);

  int nmoved = 0;
  if (move_inside_) {
    for (const auto &w : which) {
      const int i = w.first;
      const Cell &c = cells[w.second];
      double p[3];
      inside(i, c, p);
      ms::SignedClosest sc = ms::signed_closest(p, (int) c.tri.size() / 3, c.tri.data(), pos.data());
      // outwards: from p through the closest point (n = (p - c)/d points into the cell), to r0
      // beyond it; above a concave part (the dimple) another point of the surface is then
      // closer, so step again from that one until the distance is r0
      double q[3];
      const double sgn = sc.c.d > 0.0 ? -1.0 : 1.0;
      for (int d = 0; d < 3; ++d) q[d] = sc.c.c[d] + sgn * morse_.r0 * sc.c.n[d];
      for (int it = 0; it < 50; ++it) {
        sc = ms::signed_closest(q, (int) c.tri.size() / 3, c.tri.data(), pos.data());
        if (!(sc.s() > 0.0) || std::fabs(sc.c.d - morse_.r0) <= 1e-12 * morse_.r0) break;
        for (int d = 0; d < 3; ++d) q[d] = sc.c.c[d] + morse_.r0 * sc.c.n[d];
      }
      for (int d = 0; d < 3; ++d) x[i][d] += q[d] - p[d];
      nmoved++;
    }
    int nall = 0;
    MPI_Allreduce(&nmoved, &nall, 1, MPI_INT, MPI_SUM, world);
    if (nall > 0 && comm->me == 0)
      utils::logmesg(lmp, "Fix bloodlb/morse: moved {} NP atoms from inside cells to r0 = {:.6g} outside the "
                          "closest point of the membrane ('inside move')\n", nall, morse_.r0);
    find(found, which);    // whatever is still inside is an error
  }

  // how many, and the first few by atom ID, on every rank
  const int nshow = 5;
  int n = (int) found.size(), ntotal = 0;
  MPI_Allreduce(&n, &ntotal, 1, MPI_INT, MPI_SUM, world);
  if (ntotal == 0) return;
  std::vector<double> mine(5 * nshow, -1.0), all(5 * nshow * comm->nprocs);
  for (int k = 0; k < std::min(n, nshow); ++k)
    for (int q = 0; q < 5; ++q) mine[5 * k + q] = found[k][q];
  MPI_Allgather(mine.data(), 5 * nshow, MPI_DOUBLE, all.data(), 5 * nshow, MPI_DOUBLE, world);
  std::vector<std::array<double, 5>> first;
  for (std::size_t k = 0; k < all.size(); k += 5)
    if (all[k] >= 0.0) first.push_back({all[k], all[k + 1], all[k + 2], all[k + 3], all[k + 4]});
  std::sort(first.begin(), first.end());
  std::string list;
  for (int k = 0; k < std::min((int) first.size(), nshow); ++k)
    list += fmt::format("{}atom {} in cell {} at ({:.4g}, {:.4g}, {:.4g})", k ? ", " : "", (tagint) first[k][0],
                        (tagint) first[k][1], first[k][2], first[k][3], first[k][4]);
  if (ntotal > nshow) list += ", ...";
  error->all(FLERR, "Fix bloodlb/morse: {} NP atom{} of group '{}' {} inside a cell{}: {}. Place them outside the "
                    "cells, or use 'inside move'", ntotal, ntotal > 1 ? "s" : "", group->names[igroup],
             ntotal > 1 ? "are" : "is", move_inside_ ? " after 'inside move'" : "", list);
}

void FixBloodlbMorse::setup(int vflag)
{
  // the stiffness of the potential against the step: kappa = dt * mobility * U''(r0)
  double mob = 0.0, moball = 0.0;
  if (npfix_) {
    for (int i = 0; i < atom->nlocal; ++i) {
      if (!(atom->mask[i] & groupbit)) continue;
      if (!(atom->mask[i] & npfix_->groupbit)) {
        if (!implicit_) continue;    // explicit: moved by some other integrator, no check for it
        error->one(FLERR, "Fix bloodlb/morse: atom {} of NP group '{}' is not moved by fix {} (bloodlb/np)",
                   atom->tag[i], group->names[igroup], npfix_->id);
      }
      mob = std::max(mob, npfix_->mobility(i));
    }
  }
  MPI_Allreduce(&mob, &moball, 1, MPI_DOUBLE, MPI_MAX, world);
  kappa_ = update->dt * moball * ms::morse_curvature(morse_, morse_.r0);
  // explicit: the linearised step is stable for dt mob U'' < 2 everywhere in [0, r0]
  const double kappa0 = update->dt * moball * ms::morse_curvature(morse_, 0.0);
  if (!implicit_ && npfix_ && kappa0 >= 2.0)
    error->all(FLERR, "Fix bloodlb/morse: time step {} is too large for the Morse potential with 'implicit no': "
                      "dt * mobility * U''(0) = {:.4g} >= 2 makes the overdamped step unstable (use 'implicit yes' or "
                      "timestep < {:.4g})", update->dt, kappa0, 2.0 * update->dt / kappa0);
  if (comm->me == 0)
    utils::logmesg(lmp, "Fix bloodlb/morse: {} triangles, neighbour cutoff r0 + lmax = {:.6g} + {:.6g}, search "
                        "skin {:.6g}; stiffness dt * mobility * U''(r0) = {:.4g} ({})\n", surf_->tri.size() / 3,
                   morse_.r0, surf_->lmax, skin_, kappa_, implicit_ ? "implicit: backward-Euler force" : "explicit");
  dmin_run_ = morse_.r0;
  surf_->invalidate();
  surf_->list_builds = surf_->list_remaps = surf_->list_arrivals = 0;
  compute(vflag, false);
}

void FixBloodlbMorse::min_setup(int vflag)
{
  surf_->invalidate();
  surf_->list_builds = surf_->list_remaps = surf_->list_arrivals = 0;
  compute(vflag, true);
}

void FixBloodlbMorse::post_force(int vflag)
{
  compute(vflag, false);
}

void FixBloodlbMorse::min_post_force(int vflag)
{
  compute(vflag, true);
}

void FixBloodlbMorse::compute(int vflag, bool minimize)
{
  v_init(vflag);
  surf_->check_edges();
  surf_->zero_forces();
  double **fm = surf_->fm;

  double **x = atom->x;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag, *molecule = atom->molecule;
  const double dt = update->dt;
  energy_ = 0.0;
  double ncontact = 0.0, ninside = 0.0, dmin = morse_.r0, fmax = 0.0;
  energy_reduced_ = stats_reduced_ = false;

  surf_->refresh(morse_.r0, skin_, groupbit, false);
  for (int k = 0; k < surf_->list_points(); ++k) {
    const int i = surf_->list_point(k), nt = surf_->list_size(k);
    const int *ctri = surf_->list_vertices(k);

    // the closest triangle of each cell (ascending triangle index breaks ties: deterministic)
    best_.clear();
    for (int q = 0; q < nt; ++q) {
      const int *v = ctri + 3 * q;
      ms::Closest c;
      if (!ms::point_triangle_within(x[i], x[v[0]], x[v[1]], x[v[2]], morse_.r0, c)) continue;
      const tagint cell = molecule[v[0]];
      auto it = std::find_if(best_.begin(), best_.end(), [cell](const Contact &b) { return b.cell == cell; });
      if (it == best_.end()) best_.push_back({cell, c, {v[0], v[1], v[2]}});
      else if (c.d < it->c.d) *it = {cell, c, {v[0], v[1], v[2]}};
    }
    std::sort(best_.begin(), best_.end(), [](const Contact &a, const Contact &b) { return a.cell < b.cell; });

    const double lambda = (implicit_ && !minimize) ? dt * npfix_->mobility(i) : 0.0;
    for (const Contact &b : best_) {
      // signed distance: an NP inside the cell (sign -1) is pushed outwards, along -n, the
      // harder the deeper; all triangles sharing the closest feature are candidates (lmax)
      const double sign = ms::pseudo_normal_sign(x[i], b.c, b.v, nt, ctri, x);
      const double sd = sign * b.c.d;
      const ms::Envelope e = ms::morse_envelope(morse_, sd, lambda);
      energy_ += e.energy;
      const double *n = b.c.n;
      const double fs = sign * e.force;
      for (int d = 0; d < 3; ++d) {
        fm[i][d] += fs * n[d];
        for (int k = 0; k < 3; ++k) fm[b.v[k]][d] -= b.c.w[k] * fs * n[d];
      }
      if (vflag_global) BloodlbSurface::virial_pair(virial, e.force, sd, n);
      ncontact += 1.0;
      dmin = std::min(dmin, sd);
      fmax = std::max(fmax, e.force);
      if (sign < 0.0) {
        ninside += 1.0;
        if (!inside_warned_) {
          inside_warned_ = true;
          error->warning(FLERR, "Fix bloodlb/morse: NP atom {} is inside cell {} ({:.4g} below its membrane) at "
                                "step {}: pushed outwards (warned once per rank)", tag[i], b.cell, b.c.d,
                         update->ntimestep);
        }
      }
      // the implicit force keeps an NP in the outer part of the range unless something else
      // moves it towards the membrane by a large part of r0 in one step
      // (an NP inside, sd < 0, has been carried through the membrane: the same cause)
      if (implicit_ && !close_warned_ && sd < 0.5 * morse_.r0) {
        close_warned_ = true;
        error->warning(FLERR, "Fix bloodlb/morse: NP atom {} is {:.4g} (signed) from the membrane of cell {} at step {}, "
                              "less than r0/2: the other forces, the flow, the noise or the membrane move it by a "
                              "large part of r0 = {:.4g} per step; the time step is too large for this contact "
                              "(warned once per rank)", tag[i], sd, b.cell, update->ntimestep, morse_.r0);
      }
    }
  }
  stats_[0] = ncontact;
  stats_[1] = dmin;
  stats_[2] = fmax;
  stats_[3] = kappa_;
  dmin_run_ = std::min(dmin_run_, dmin);
  stats_[4] = dmin_run_;
  stats_[5] = ninside;
  stats_[6] = (double) surf_->list_builds;
  stats_[7] = (double) surf_->list_remaps;
  stats_[8] = (double) surf_->list_arrivals;

  comm->reverse_comm_fix(this);
  surf_->add_forces();
}

double FixBloodlbMorse::compute_scalar()
{
  if (!energy_reduced_) {
    MPI_Allreduce(&energy_, &reduced_energy_, 1, MPI_DOUBLE, MPI_SUM, world);
    energy_reduced_ = true;
  }
  return reduced_energy_;
}

// 1: NP-cell contacts (signed distance < r0); 2: smallest such signed distance (r0 if none,
// < 0 for an NP inside a cell); 3: largest contact force; 4: the stiffness ratio
// dt * mobility * U''(r0) (> 2: explicit would be unstable); 5: smallest signed contact distance
// since the run started; 6: contacts of NPs inside a cell (pushed outwards); 7: candidate lists
// made since setup (largest over the ranks); 8: times they were mapped to new local indices after
// a re-neighbouring instead (largest over the ranks); 9: NPs searched on their own after they came
// from another rank (sum over the ranks)
double FixBloodlbMorse::compute_vector(int n)
{
  if (!stats_reduced_) {
    MPI_Allreduce(&stats_[0], &reduced_[0], 1, MPI_DOUBLE, MPI_SUM, world);
    MPI_Allreduce(&stats_[1], &reduced_[1], 1, MPI_DOUBLE, MPI_MIN, world);
    MPI_Allreduce(&stats_[2], &reduced_[2], 1, MPI_DOUBLE, MPI_MAX, world);
    reduced_[3] = kappa_;
    MPI_Allreduce(&stats_[4], &reduced_[4], 1, MPI_DOUBLE, MPI_MIN, world);
    MPI_Allreduce(&stats_[5], &reduced_[5], 1, MPI_DOUBLE, MPI_SUM, world);
    MPI_Allreduce(&stats_[6], &reduced_[6], 2, MPI_DOUBLE, MPI_MAX, world);
    MPI_Allreduce(&stats_[8], &reduced_[8], 1, MPI_DOUBLE, MPI_SUM, world);
    stats_reduced_ = true;
  }
  return reduced_[n];
}

int FixBloodlbMorse::pack_reverse_comm(int n, int first, double *buf)
{
  return surf_->pack_reverse(n, first, buf);
}

void FixBloodlbMorse::unpack_reverse_comm(int n, int *list, double *buf)
{
  surf_->unpack_reverse(n, list, buf);
}

double FixBloodlbMorse::memory_usage()
{
  return surf_->memory_usage();
}
