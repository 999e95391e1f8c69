/* ----------------------------------------------------------------------
   BloodLB: fix bloodlb/cell. Per step: (1) each rank lists the triangles it owns (an angle is
   owned by the rank owning its middle atom, whatever newton_bond), with the other two
   vertices taken as the closest images to that atom; (2) per-cell centroids, then area and
   volume, are summed over ranks (MPI_Allreduce); (3) each triangle's share of the forces goes
   to a ghost-aware array that is reverse-communicated, so forces on ghosts reach their owners.
   Positions are unwrapped (image flags) and taken relative to the cell's centroid, which
   makes the volume independent of where the cell sits in a periodic or sheared box.
------------------------------------------------------------------------- */

#include "fix_bloodlb_cell.h"

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "neighbor.h"
#include "update.h"

#include "angle_bloodlb_area.h"
#include "bloodlb_args.h"
#include "bloodlb_surface.h"
#include "fix_bloodlb_ibm.h"
#include "membrane.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;
namespace mb = bloodlb::membrane;
namespace {
constexpr std::size_t POS = 9;    // pos_ per triangle: its 3 vertices
}

FixBloodlbCell::FixBloodlbCell(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), ka_(0.0), kv_(0.0), ncell_(0), ref_stale_(true), energy_(0.0),
    fcell_(nullptr), nmax_(0), check_every_(100), vlimit_(0.0), tris_build_(-1), fused_(false),
    angle_(nullptr), elocal_(0.0)
{
  if (narg < 5)
    error->all(FLERR, "Illegal fix bloodlb/cell command: expected 'fix ID group bloodlb/cell "
                      "ka K_A kv K_V'");
  using namespace bloodlb_args;
  Parser p(error, "Fix bloodlb/cell");
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    p.need(iarg, narg, arg, 1);
    if (key == "ka") ka_ = p.real(key, arg[iarg + 1], nonnegative());
    else if (key == "kv") kv_ = p.real(key, arg[iarg + 1], nonnegative());
    else if (key == "check") check_every_ = p.integer(key, arg[iarg + 1], 0);
    else if (key == "vlimit") vlimit_ = p.real(key, arg[iarg + 1], positive());
    else if (key == "fused") fused_ = p.choice(key, arg[iarg + 1], {"no", "yes"}) == 1;
    else p.unknown(arg[iarg], {"ka", "kv", "check", "vlimit", "fused"});
  }
  if (!p.given("ka") && !p.given("kv") && !fused_) p.fail("give at least one of 'ka' and 'kv' (or 'fused yes')");

  scalar_flag = 1;
  extscalar = 1;
  vector_flag = 1;
  size_vector = 9;
  extvector = -1;
  extlist = new int[size_vector]{1, 1, 0, 0, 1, 1, 1, 1, 1};
  global_freq = 1;
  energy_global_flag = 1;
  virial_global_flag = 1;
  thermo_virial = 1;
  comm_reverse = 3;
  comm_forward = 3;
  for (double &v : vec_) v = 0.0;
}

FixBloodlbCell::~FixBloodlbCell()
{
  memory->destroy(fcell_);
  // extlist is freed by Fix
}

int FixBloodlbCell::setmask()
{
  return POST_FORCE | MIN_POST_FORCE;
}

void FixBloodlbCell::init()
{
  if (!atom->molecule_flag)
    error->all(FLERR, "Fix bloodlb/cell needs molecule IDs (one per cell): use atom_style "
                      "bloodlb/membrane");
  if (!atom->x0_flag)
    error->all(FLERR, "Fix bloodlb/cell takes each cell's rest area and volume from reference "
                      "positions x0: use atom_style bloodlb/membrane");
  if (atom->molecular != Atom::MOLECULAR || !atom->avec->angles_allow)
    error->all(FLERR, "Fix bloodlb/cell needs the cells' triangles as angles");
  ref_stale_ = true;
  hold_ = FixBloodlbIBM::holder(lmp);
  angle_ = nullptr;
  if (fused_) {
    if (!force->angle || strcmp(force->angle_style, "bloodlb/area") != 0)
      error->all(FLERR, "Fix bloodlb/cell: 'fused yes' takes over the local area term of angle_style bloodlb/area, "
                        "but the angle style is {}", force->angle ? force->angle_style : "none");
    // every angle must be one of this fix's triangles, or the style's term would be lost for it
    int bad = 0;
    for (int i = 0; i < atom->nlocal && !bad; i++)
      if (atom->num_angle[i] > 0 && (!(atom->mask[i] & groupbit) || atom->molecule[i] <= 0)) bad = 1;
    MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, world);
    if (bad)
      error->all(FLERR, "Fix bloodlb/cell: 'fused yes' needs every atom with angles in group {} and in a cell "
                        "(molecule ID > 0): angle_style bloodlb/area adds nothing while this fix fuses it",
                 group->names[igroup]);
    angle_ = dynamic_cast<AngleBloodlbArea *>(force->angle);
    angle_->set_fused(this);
  }
}

void FixBloodlbCell::setup(int vflag)
{
  post_force(vflag);
}

void FixBloodlbCell::min_setup(int vflag)
{
  post_force(vflag);
}

void FixBloodlbCell::min_post_force(int vflag)
{
  post_force(vflag);
}

// the triangles this rank owns, with local indices of the closest images to the owner
void FixBloodlbCell::gather_triangles()
{
  tris_.clear();
  la_.clear();
  const int nlocal = atom->nlocal;
  tagint *tag = atom->tag;
  for (int i = 0; i < nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || atom->molecule[i] <= 0) continue;
    BloodlbSurface::owned_triangles_typed(atom, i, [&](tagint a, tagint c, int type) {
      int v[3];
      if (!BloodlbSurface::triangle_images(atom, domain, i, a, c, v))
        error->one(FLERR, "Fix bloodlb/cell: triangle {} {} {} has an atom missing on this rank "
                          "at step {} (increase comm_modify cutoff)", a, tag[i], c, update->ntimestep);
      tris_.push_back({v[0], i, v[2], (int) atom->molecule[i]});
      if (fused_) {    // the style's own rest area (x0 is never wrapped: any image gives it)
        la_.push_back(angle_->kd_of(type));
        la_.push_back(angle_->rest_area(type, v[0], i, v[2]));
      }
    });
  }
  tris_build_ = neighbor->ncalls;
}

// per-cell centroid of the group's owned atoms, of x (unwrapped) or of x0
void FixBloodlbCell::centroids(double **pos, bool unwrap, std::vector<double> &c)
{
  std::vector<double> loc(4 * (ncell_ + 1), 0.0);
  c.assign(4 * (ncell_ + 1), 0.0);
  const int nlocal = atom->nlocal;
  xu_.resize(3 * (std::size_t) nlocal);
  for (int i = 0; i < nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const tagint cell = atom->molecule[i];
    if (cell <= 0) continue;
    double p[3] = {pos[i][0], pos[i][1], pos[i][2]};
    if (unwrap) domain->unmap(pos[i], atom->image[i], p);
    for (int d = 0; d < 3; d++) xu_[3 * i + d] = p[d];
    for (int d = 0; d < 3; d++) loc[4 * cell + d] += p[d];
    loc[4 * cell + 3] += 1.0;
  }
  MPI_Allreduce(loc.data(), c.data(), (int) loc.size(), MPI_DOUBLE, MPI_SUM, world);
  for (int cell = 1; cell <= ncell_; cell++)
    if (c[4 * cell + 3] > 0.0)
      for (int d = 0; d < 3; d++) c[4 * cell + d] /= c[4 * cell + 3];
}

// the triangle's vertices relative to its cell's centroid c: the owner at ub (unwrapped, as
// centroids() made it; x0 is never wrapped: used as is), the other two at their closest-image
// offsets from it
void FixBloodlbCell::triangle_positions(const Tri &t, double **pos, const double *ub,
                                        const double *c, double p[3][3])
{
  const int v[3] = {t.a, t.b, t.c};
  for (int n = 0; n < 3; n++)
    for (int d = 0; d < 3; d++) p[n][d] = ub[d] - c[d] + (pos[v[n]][d] - pos[t.b][d]);
}

void FixBloodlbCell::compute_references()
{
  ncell_ = BloodlbSurface::cell_count(atom, groupbit, world);
  gather_triangles();
  std::vector<double> c0;
  centroids(atom->x0, false, c0);
  std::vector<double> loc(2 * (ncell_ + 1), 0.0), tot(2 * (ncell_ + 1), 0.0);
  for (const Tri &t : tris_) {
    double p[3][3];
    triangle_positions(t, atom->x0, &xu_[3 * t.b], &c0[4 * t.cell], p);
    loc[2 * t.cell] += mb::triangle_area(p[0], p[1], p[2]);
    loc[2 * t.cell + 1] += mb::triangle_volume(p[0], p[1], p[2]);
  }
  MPI_Allreduce(loc.data(), tot.data(), (int) loc.size(), MPI_DOUBLE, MPI_SUM, world);
  A0_.assign(ncell_ + 1, 0.0);
  V0_.assign(ncell_ + 1, 0.0);
  int ncells = 0;
  for (int cell = 1; cell <= ncell_; cell++) {
    A0_[cell] = tot[2 * cell];
    V0_[cell] = tot[2 * cell + 1];
    if (A0_[cell] == 0.0) continue;    // no triangles: not a cell
    ncells++;
    if (!(V0_[cell] > 0.0))
      error->all(FLERR, "Fix bloodlb/cell: cell (molecule) {} has rest volume {} <= 0: its "
                        "triangles must be closed and counter-clockwise seen from outside",
                 cell, V0_[cell]);
  }
  if (comm->me == 0)
    utils::logmesg(lmp, "Fix bloodlb/cell: {} cells, reference area/volume of the first: {:.8g} "
                        "{:.8g}\n", ncells, ncell_ > 0 ? A0_[1] : 0.0, ncell_ > 0 ? V0_[1] : 0.0);
  ref_stale_ = false;
}

void FixBloodlbCell::post_force(int vflag)
{
  if (hold_ && hold_->held_step()) return;    // energy and virial stay those of the held forces
  v_init(vflag);
  // local indices, and so the triangles and their closest images, change only when the
  // neighbour lists are rebuilt (atoms are added or migrate only then)
  if (ref_stale_) compute_references();
  else if (tris_build_ != neighbor->ncalls) {
    if (BloodlbSurface::cell_count(atom, groupbit, world) != ncell_) compute_references();
    else gather_triangles();
  }

  // (2) centroids, then totals
  std::vector<double> c;
  centroids(atom->x, true, c);
  // the last slot: the local area energy (fused), reduced with the totals
  std::vector<double> loc(2 * (ncell_ + 1) + 1, 0.0), tot(2 * (ncell_ + 1) + 1, 0.0);
  pos_.resize(POS * tris_.size());
  double el = 0.0;
  for (std::size_t k = 0; k < tris_.size(); k++) {
    const Tri &t = tris_[k];
    double *q = &pos_[POS * k];
    double(*p)[3] = reinterpret_cast<double(*)[3]>(q);
    triangle_positions(t, atom->x, &xu_[3 * t.b], &c[4 * t.cell], p);
    // (the normal is made again below rather than kept: pos_ is read back from memory, and
    // four more doubles per triangle cost more there than the cross product saves)
    const double A = mb::triangle_area(p[0], p[1], p[2]);
    loc[2 * t.cell] += A;
    loc[2 * t.cell + 1] += mb::triangle_volume(p[0], p[1], p[2]);
    if (fused_) el += mb::local_area_energy(la_[2 * k], la_[2 * k + 1], A);
  }
  loc.back() = el;
  MPI_Allreduce(loc.data(), tot.data(), (int) loc.size(), MPI_DOUBLE, MPI_SUM, world);

  A_.assign(ncell_ + 1, 0.0);
  V_.assign(ncell_ + 1, 0.0);
  std::vector<mb::AreaVolumeCoeff> coeff(ncell_ + 1);
  double ea = 0.0, ev = 0.0, da = 0.0, dv = 0.0, sa = 0.0, sv = 0.0, sa0 = 0.0, sv0 = 0.0;
  for (int cell = 1; cell <= ncell_; cell++) {
    if (A0_[cell] == 0.0) continue;
    A_[cell] = tot[2 * cell];
    V_[cell] = tot[2 * cell + 1];
    mb::AreaVolumeModel mdl;
    mdl.k_a = ka_;
    mdl.A0 = A0_[cell];
    mdl.k_v = kv_;
    mdl.V0 = V0_[cell];
    mb::AreaVolume av;
    av.area = A_[cell];
    av.volume = V_[cell];
    coeff[cell] = mb::area_volume_coeff(mdl, av);
    const double dA = A_[cell] - A0_[cell], dV = V_[cell] - V0_[cell];
    ea += 0.5 * ka_ * dA * dA / A0_[cell];
    ev += 0.5 * kv_ * dV * dV / V0_[cell];
    da = std::max(da, std::fabs(dA / A0_[cell]));
    dv = std::max(dv, std::fabs(dV / V0_[cell]));
    sa += A_[cell];
    sv += V_[cell];
    sa0 += A0_[cell];
    sv0 += V0_[cell];
  }
  elocal_ = tot.back();
  energy_ = ea + ev + elocal_;
  const double vals[9] = {ea, ev, da, dv, sa, sv, sa0, sv0, elocal_};
  std::copy(vals, vals + 9, vec_);

  // (3) forces on owned and ghost atoms, then reverse communication
  const int nall = atom->nlocal + atom->nghost;
  if (atom->nmax > nmax_) {
    memory->destroy(fcell_);
    nmax_ = atom->nmax;
    memory->create(fcell_, nmax_, 3, "bloodlb/cell:fcell");
  }
  for (int i = 0; i < nall; i++) fcell_[i][0] = fcell_[i][1] = fcell_[i][2] = 0.0;
  for (std::size_t k = 0; k < tris_.size(); k++) {
    const Tri &t = tris_[k];
    const double(*p)[3] = reinterpret_cast<const double(*)[3]>(&pos_[POS * k]);
    double fv[3][3], n[3];
    // one normal for both terms; fused: + k_d (A - A0) / A0 of the triangle's own term
    // (mb::local_area's force), A = |n| / 2 as in the sums above
    const double nn = mb::triangle_normal(p[0], p[1], p[2], n);
    const double local = fused_ ? mb::local_area_dU_dA(la_[2 * k], la_[2 * k + 1], 0.5 * nn) : 0.0;
    mb::area_volume_forces_n(coeff[t.cell], local, n, nn, p[0], p[1], p[2], fv[0], fv[1], fv[2]);
    const int v[3] = {t.a, t.b, t.c};
    for (int n = 0; n < 3; n++)
      for (int d = 0; d < 3; d++) fcell_[v[n]][d] += fv[n][d];
    if (vflag_global) {
      // positions relative to the centroid: the cell's forces sum to zero, so the sum over
      // its triangles is the cell's virial whatever the origin
      for (int n = 0; n < 3; n++) {
        virial[0] += p[n][0] * fv[n][0];
        virial[1] += p[n][1] * fv[n][1];
        virial[2] += p[n][2] * fv[n][2];
        virial[3] += p[n][0] * fv[n][1];
        virial[4] += p[n][0] * fv[n][2];
        virial[5] += p[n][1] * fv[n][2];
      }
    }
  }
  comm->reverse_comm_fix(this);
  double **f = atom->f;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++)
    for (int d = 0; d < 3; d++) f[i][d] += fcell_[i][d];

  // with held steps (every K), at the first computed step at or after each multiple of check
  const bigint k = hold_ ? hold_->every() : 1;
  if (check_every_ > 0 && update->whichflag == 1 && update->ntimestep % check_every_ < k) check_cells();
}

/* ----------------------------------------------------------------------
   instability checks (keywords check, vlimit): a cell's volume beyond vlimit, and an inverted
   triangle, one whose normal points against the summed normals at its three vertices (the
   local outward orientation its neighbours agree on; a star-shape test from the centroid
   would flag the biconcave disc's dimple flanks). Runs after the forces, so fcell_ is free
   to hold the vertex normals. Every rank ends in the same error->all: the volumes are
   global already, the worst triangle is reduced (MINLOC) and its owner broadcasts it.
------------------------------------------------------------------------- */

void FixBloodlbCell::check_cells()
{
  const char *fix_it = "reduce the timestep, the shear rate (capillary number) or the load, or "
                       "raise the membrane moduli (mu0, kd, kc; kv for the volume)";
  // cells in flow fold slowly where their vertices are held to the kernel-filtered fluid
  // velocity, and crowded cells where a crease passes the cosine bending law's peak torque,
  // whatever the timestep (doc/cells_validation.rst, doc/blood_scene.rst): those two first
  const char *fold_fix = "in flow, coupling the vertices by friction (fix bloodlb/ibm drag auto) stops "
                         "the slow fold of vertices held to the fluid, and the tangent bending law "
                         "(dihedral_coeff ... law tan) holds the creases of crowded cells short of a "
                         "fold (doc/cells_validation.rst, doc/blood_scene.rst); otherwise lower the "
                         "shear rate (capillary number) or the load, raise the membrane moduli (kd, kc, "
                         "mu0), or reduce the timestep";
  if (vlimit_ > 0.0) {
    int worst = 0;
    double dev = 0.0;
    for (int cell = 1; cell <= ncell_; cell++) {
      if (A0_[cell] == 0.0) continue;
      const double d = std::fabs(V_[cell] / V0_[cell] - 1.0);
      if (d > dev) dev = d, worst = cell;
    }
    if (dev > vlimit_)
      error->all(FLERR, "Fix bloodlb/cell: cell (molecule) {} has volume {:.8g}, {:+.3g}% from "
                        "its rest volume {:.8g}, beyond vlimit {:.3g}% at step {}: {}",
                 worst, V_[worst], 100.0 * (V_[worst] / V0_[worst] - 1.0), V0_[worst],
                 100.0 * vlimit_, update->ntimestep, fix_it);
  }

  double **x = atom->x;
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; i++) fcell_[i][0] = fcell_[i][1] = fcell_[i][2] = 0.0;
  std::vector<double> nt(3 * tris_.size());
  for (std::size_t k = 0; k < tris_.size(); k++) {
    const Tri &t = tris_[k];
    double e1[3], e2[3];
    for (int d = 0; d < 3; d++) e1[d] = x[t.b][d] - x[t.a][d], e2[d] = x[t.c][d] - x[t.a][d];
    double *n = &nt[3 * k];
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    for (int v : {t.a, t.b, t.c})
      for (int d = 0; d < 3; d++) fcell_[v][d] += n[d];
  }
  comm->reverse_comm_fix(this);    // ghosts' shares to their owners
  comm->forward_comm_fix(this);    // owners' sums back to the ghosts

  struct {
    double value;
    int rank;
  } loc = {1.0, comm->me}, glob;
  std::size_t worst = 0;
  for (std::size_t k = 0; k < tris_.size(); k++) {
    const Tri &t = tris_[k];
    const double *n = &nt[3 * k];
    double s[3], ns = 0.0, nn = 0.0, ss = 0.0;
    for (int d = 0; d < 3; d++) {
      s[d] = fcell_[t.a][d] + fcell_[t.b][d] + fcell_[t.c][d];
      ns += n[d] * s[d];
      nn += n[d] * n[d];
      ss += s[d] * s[d];
    }
    // cosine between the triangle's normal and its vertices' summed normals (-1 if degenerate)
    const double c = (nn > 0.0 && ss > 0.0) ? ns / std::sqrt(nn * ss) : -1.0;
    if (c < loc.value) loc.value = c, worst = k;
  }
  MPI_Allreduce(&loc, &glob, 1, MPI_DOUBLE_INT, MPI_MINLOC, world);
  if (glob.value >= 0.0) return;
  tagint who[4] = {0, 0, 0, 0};
  if (comm->me == glob.rank) {
    const Tri &t = tris_[worst];
    who[0] = t.cell;
    who[1] = atom->tag[t.a];
    who[2] = atom->tag[t.b];
    who[3] = atom->tag[t.c];
  }
  MPI_Bcast(who, 4, MPI_LMP_TAGINT, glob.rank, world);
  error->all(FLERR, "Fix bloodlb/cell: cell (molecule) {} has an inverted triangle (atoms {} {} "
                    "{}: its normal is at {:.1f} degrees to its vertices' mean normal) at step {}: {}",
             who[0], who[1], who[2], who[3], std::acos(std::max(-1.0, glob.value)) * 180.0 / M_PI,
             update->ntimestep, fold_fix);
}

int FixBloodlbCell::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/, int * /*pbc*/)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    buf[m++] = fcell_[j][0];
    buf[m++] = fcell_[j][1];
    buf[m++] = fcell_[j][2];
  }
  return m;
}

void FixBloodlbCell::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    fcell_[i][0] = buf[m++];
    fcell_[i][1] = buf[m++];
    fcell_[i][2] = buf[m++];
  }
}

double FixBloodlbCell::compute_scalar()
{
  return energy_;
}

// 1,2: area and volume energies; 3,4: largest |A/A0 - 1| and |V/V0 - 1| over the cells;
// 5-8: summed A, V, A0, V0
double FixBloodlbCell::compute_vector(int n)
{
  return vec_[n];
}

int FixBloodlbCell::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    buf[m++] = fcell_[i][0];
    buf[m++] = fcell_[i][1];
    buf[m++] = fcell_[i][2];
  }
  return m;
}

void FixBloodlbCell::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    fcell_[j][0] += buf[m++];
    fcell_[j][1] += buf[m++];
    fcell_[j][2] += buf[m++];
  }
}

double FixBloodlbCell::memory_usage()
{
  return 3.0 * nmax_ * sizeof(double) + tris_.capacity() * sizeof(Tri) +
      4.0 * (ncell_ + 1) * sizeof(double);
}
