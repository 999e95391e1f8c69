/* ----------------------------------------------------------------------
   BloodLB: fix bloodlb/ibm -- immersed-boundary coupling of membrane vertices to the fluid.

   Each step, in initial_integrate (the timing of fix bloodlb/np two-way):
     - the force on each vertex, atom->f as the previous step left it (after every pair, bond,
       angle, dihedral style and every fix's post_force, whatever the order of the fixes), is
       spread into the fluid with the trilinear weights of the interpolation (its adjoint), and
       acts in this step's collision (Guo forcing, in fix bloodlb/fluid's end_of_step);
     - the vertex moves with the fluid velocity interpolated at it, x += u(x) dt, where u is the
       fluid's velocity field of the current state, u = (sum f c + F/2)/rho; with drag, by
       (u + f/zeta) dt: the kernel filters out the fluid's response to mesh-scale forces, and
       the friction lets the mesh relax at that scale (doc/cells_validation.rst).
   The weights of a point sum to one, so the fluid receives exactly the sum of the vertex forces:
   internal membrane forces put no momentum into it.

   every K > 1: the force is sampled from atom->f after the steps that are multiples of K (and
   after a run's setup when there is no sample yet) and that sample is spread on the K - 1
   steps in between, while the vertices still move every step. The package's membrane styles
   and fixes skip their computation on those steps (held_step(), asked through holder()), so
   the saving is real; LAMMPS's rRESPA would instead split the timestep of every fix, the
   fluid's too, and apply the slow forces as impulses, which means nothing for vertices that
   have no inertia.
------------------------------------------------------------------------- */

#include "fix_bloodlb_ibm.h"

#include "bloodlb_args.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_bloodlb_fluid.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include <climits>
#include <cmath>
#include <cstring>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;

FixBloodlbIBM::FixBloodlbIBM(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), fluid_(nullptr), maxmove_(0.1), every_(1), held_(nullptr), have_held_(0)
{
  time_integrate = 1;
  using namespace bloodlb_args;
  Parser p(error, "Fix bloodlb/ibm");
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const char *key = arg[iarg];
    p.need(iarg, narg, arg, 1);
    const char *val = arg[iarg + 1];
    if (strcmp(key, "fluid") == 0)
      fluid_id_ = val;
    else if (strcmp(key, "maxmove") == 0)
      maxmove_ = p.real(key, val, between(0.0, 1.0, true, false), "as a fraction of the lattice spacing");
    else if (strcmp(key, "stencil") == 0)
      kernel_ = (bloodlb::coupling::Kernel) p.choice(key, val, {"2", "3", "4", "cos"});
    else if (strcmp(key, "every") == 0)
      every_ = p.integer(key, val, 1);
    else if (strcmp(key, "drag") == 0) {
      if (strcmp(val, "auto") == 0) drag_ = -1.0;
      else if (strcmp(val, "none") == 0) drag_ = 0.0;
      else drag_ = p.real(key, val, positive(), "a vertex's friction coefficient with the fluid, or auto or none");
    } else
      p.unknown(key, {"fluid", "maxmove", "stencil", "every", "drag"});
  }
  if (fluid_id_.empty()) error->all(FLERR, "Fix bloodlb/ibm: missing 'fluid <fix-ID>' of a fix bloodlb/fluid");
  if (every_ > 1) {
    restart_peratom = 1;
    grow_arrays(atom->nmax);
    atom->add_callback(Atom::GROW);
    atom->add_callback(Atom::RESTART);
  }
}

FixBloodlbIBM::~FixBloodlbIBM()
{
  if (every_ > 1) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(held_);
}

int FixBloodlbIBM::setmask()
{
  return INITIAL_INTEGRATE;
}

void FixBloodlbIBM::init()
{
  const int ifix = modify->find_fix(fluid_id_);
  if (ifix < 0) error->all(FLERR, "Fix bloodlb/ibm: fluid fix '{}' does not exist", fluid_id_);
  if (strcmp(modify->fix[ifix]->style, "bloodlb/fluid") != 0)
    error->all(FLERR, "Fix bloodlb/ibm: fix '{}' is a {}, not a bloodlb/fluid", fluid_id_,
               modify->fix[ifix]->style);
  fluid_ = dynamic_cast<FixBloodlbFluid *>(modify->fix[ifix]);
  fluid_->require_velocity_remap(groupbit, "Fix bloodlb/ibm");
  check_integrators();
  // halo for the stencil of vertices up to half the skin beyond their sub-domain
  fluid_->request_velocity_field(bloodlb::coupling::kernel_halo(kernel_), "Fix bloodlb/ibm");
  fluid_->request_force_field("Fix bloodlb/ibm");
  if (drag_ < 0.0 && (!atom->x0_flag || atom->molecular != Atom::MOLECULAR))
    error->all(FLERR, "Fix bloodlb/ibm: drag auto takes each vertex's friction from its bonds' rest lengths: "
                      "use atom_style bloodlb/membrane (bonds and reference positions x0), or give drag a value");
  if (every_ > 1)
    for (int k = 0; k < modify->nfix; ++k) {
      const auto *o = dynamic_cast<const FixBloodlbIBM *>(modify->fix[k]);
      if (o && o != this && o->every_ != every_)
        error->all(FLERR, "Fix bloodlb/ibm: fixes {} and {} hold the membrane forces with different 'every' ({} and "
                          "{}); the membrane styles follow one schedule: give them the same", id, o->id, every_,
                   o->every_);
    }
}

const FixBloodlbIBM *FixBloodlbIBM::holder(LAMMPS *lmp)
{
  for (int k = 0; k < lmp->modify->nfix; ++k) {
    const auto *f = dynamic_cast<const FixBloodlbIBM *>(lmp->modify->fix[k]);
    if (f && f->every_ > 1) return f;
  }
  return nullptr;
}

// Forces computed in a run's setup are always complete (thermo at the start, and a sample when
// a run starts between multiples of K without one); minimisation never holds.
bool FixBloodlbIBM::held_step() const
{
  return update->whichflag == 1 && !update->setupflag && update->ntimestep % every_ != 0;
}

void FixBloodlbIBM::setup(int /*vflag*/)
{
  if (every_ == 1) return;
  int any = have_held_;
  MPI_Allreduce(&any, &have_held_, 1, MPI_INT, MPI_MAX, world);
}

// LAMMPS only warns about atoms integrated twice; here a second integrator would move the
// vertices off the fluid's velocity, so it is an error.
void FixBloodlbIBM::check_integrators() const
{
  for (int k = 0; k < modify->nfix; ++k) {
    const Fix *f = modify->fix[k];
    if (f == this || !f->time_integrate) continue;
    int mine = 0, any = 0;
    for (int i = 0; i < atom->nlocal; ++i)
      if ((atom->mask[i] & groupbit) && (atom->mask[i] & f->groupbit)) mine = 1;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
    if (any)
      error->all(FLERR, "Fix bloodlb/ibm: fix {} ({}) also integrates atoms of group {}; fix bloodlb/ibm is "
                        "the integrator of its vertices (they move with the fluid): remove the other "
                        "integrator from them", f->id, f->style, group->names[igroup]);
  }
}

namespace {
enum Bad { NONE = 0, POSITION = 1, FORCE = 2, OUTSIDE = 3, MOVE = 4 };
bool finite3(const double *v)
{
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
}    // namespace

// A vertex with a non-finite position or force or outside the fluid field of its rank (the
// lowest such atom ID), else the one about to move farthest if that is more than maxmove dx:
// reduced over ranks, so every rank stops with the same message.
void FixBloodlbIBM::check_vertices(double **f)
{
  double **x = atom->x;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const double dt = update->dt, lim = maxmove_ * fluid_->units().dx;
  long long bad = LLONG_MAX;
  int bad_i = -1, bad_kind = NONE, far_i = -1;
  struct {
    double move;
    int rank;
  } far = {-1.0, comm->me}, farall;
  const bloodlb::HaloField &ufield = fluid_->velocity_field();
  if ((int) stencil_.size() < nlocal) {
    stencil_.resize(nlocal);
    u_.resize(3 * (std::size_t) nlocal);
  }
  // The stencils first, then the interpolations, each vertex's field lines asked for AHEAD
  // vertices before they are read (the sweep has evicted them), so that misses overlap.
  constexpr int AHEAD = 8;
  if (inside_.size() < (std::size_t) nlocal) inside_.resize(nlocal);
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    double s[3];
    fluid_->node_coords(x[i], s);
    inside_[i] = ufield.stencil(kernel_, s, stencil_[i]);
  }
  for (int i = 0; i < AHEAD && i < nlocal; ++i)
    if ((mask[i] & groupbit) && inside_[i]) ufield.prefetch(stencil_[i], false);
  for (int i = 0; i < nlocal; ++i) {
    if (i + AHEAD < nlocal && (mask[i + AHEAD] & groupbit) && inside_[i + AHEAD])
      ufield.prefetch(stencil_[i + AHEAD], false);
    if (!(mask[i] & groupbit)) continue;
    int kind = NONE;
    double *u = &u_[3 * (std::size_t) i];
    const bloodlb::coupling::AxisStencil &st = stencil_[i];
    if (!finite3(x[i]))
      kind = POSITION;
    else if (!finite3(f[i]))
      kind = FORCE;
    else if (!inside_[i])
      kind = OUTSIDE;
    else {
      ufield.interpolate(st, u);
      if (drag_ != 0.0 && zeta_[i] > 0.0)    // friction coupling: the vertex slips by f / zeta
        for (int d = 0; d < 3; ++d) u[d] += f[i][d] / zeta_[i];
      const double move = dt * std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      if (!std::isfinite(move))
        kind = MOVE;    // a non-finite fluid velocity: the fluid fix reports its node itself
      else if (move > far.move) {
        far.move = move;
        far_i = i;
      }
    }
    if (kind != NONE && (long long) tag[i] < bad) {
      bad = tag[i];
      bad_i = i;
      bad_kind = kind;
    }
  }
  long long first = LLONG_MAX;
  MPI_Allreduce(&bad, &first, 1, MPI_LONG_LONG, MPI_MIN, world);
  double info[6] = {0, 0, 0, 0, 0, 0}, all[6];
  const bool by_move = first == LLONG_MAX;
  if (by_move) {
    MPI_Allreduce(&far, &farall, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
    if (!(farall.move > lim)) return;
    if (farall.rank == comm->me) {
      bad_i = far_i;
      bad_kind = MOVE;
    }
  }
  // the owner of that vertex tells the others what is wrong with it
  if (by_move ? farall.rank == comm->me : bad == first) {
    info[0] = bad_kind;
    info[1] = atom->molecule_flag ? (double) atom->molecule[bad_i] : 0.0;
    info[2] = (double) tag[bad_i];
    const double *v = bad_kind == FORCE ? f[bad_i] : x[bad_i];
    for (int d = 0; d < 3; ++d) info[3 + d] = v[d];
  }
  MPI_Allreduce(info, all, 6, MPI_DOUBLE, MPI_SUM, world);
  if (by_move) first = (long long) all[2];
  const double move = by_move ? farall.move : NAN;
  const long long mol = (long long) all[1];
  const bigint step = update->ntimestep;
  switch ((int) all[0]) {
    case POSITION:
      error->all(FLERR, "Fix bloodlb/ibm: vertex {} of cell {} has a non-finite position ({}, {}, {}) at step {}: "
                        "the membrane has blown up; use a smaller timestep, a lower shear rate (capillary "
                        "number) or softer membrane moduli", first, mol, all[3], all[4], all[5], step);
    case FORCE:
      error->all(FLERR, "Fix bloodlb/ibm: vertex {} of cell {} has a non-finite force ({}, {}, {}) at step {}: "
                        "use a smaller timestep, a lower shear rate (capillary number) or softer membrane "
                        "moduli, and check the cell's mesh and coefficients", first, mol, all[3], all[4], all[5],
                 step);
    case OUTSIDE:
      error->all(FLERR, "Fix bloodlb/ibm: vertex {} of cell {} at ({}, {}, {}) is outside the fluid velocity field "
                        "of its rank at step {}; re-neighbour more often (neigh_modify every 1 check yes) or use "
                        "a smaller skin", first, mol, all[3], all[4], all[5], step);
    default:
      error->all(FLERR, "Fix bloodlb/ibm: vertex {} of cell {} would move {:.4g} = {:.3g} lattice spacings in one "
                        "step at step {} (maxmove {}): the membrane is not resolved in time and is becoming "
                        "unstable; use a smaller timestep, a lower shear rate (capillary number) or softer "
                        "membrane moduli", first, mol, move, move / fluid_->units().dx, step, maxmove_);
  }
}

void FixBloodlbIBM::initial_integrate(int /*vflag*/)
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const int *mask = atom->mask;
  if (every_ > 1) {
    // atom->f holds the forces of the previous step: a complete sample after a multiple of K or
    // a setup that had none (the condition is the same on every rank)
    if ((update->ntimestep - 1) % every_ == 0 || !have_held_) {
      for (int i = 0; i < atom->nlocal; ++i)
        if (mask[i] & groupbit)
          for (int d = 0; d < 3; ++d) held_[i][d] = f[i][d];
      have_held_ = 1;
    }
    f = held_;
  }
  if (drag_ != 0.0) vertex_drag();
  check_vertices(f);
  const double dt = update->dt;
  bloodlb::HaloField &ffield = fluid_->force_field();
  constexpr int AHEAD = 8;    // the force field's lines asked for ahead, as in check_vertices
  const int nlocal = atom->nlocal;
  for (int i = 0; i < AHEAD && i < nlocal; ++i)
    if (mask[i] & groupbit) ffield.prefetch(stencil_[i], true);
  for (int i = 0; i < nlocal; ++i) {
    if (i + AHEAD < nlocal && (mask[i + AHEAD] & groupbit)) ffield.prefetch(stencil_[i + AHEAD], true);
    if (!(mask[i] & groupbit)) continue;
    // check_vertices found every vertex inside the field and left its stencil and velocity
    const double *u = &u_[3 * (std::size_t) i];
    ffield.spread(stencil_[i], f[i]);
    for (int d = 0; d < 3; ++d) {
      v[i][d] = u[d];    // for output and for fix deform's remap v across the sheared boundary
      x[i][d] += u[d] * dt;
    }
  }
}

// The friction of each vertex with the fluid (keyword drag): zeta_i, or with drag auto
// 2 sqrt(3) pi mu l_i, l_i the mean rest length (x0) of i's bonds. Zero for a vertex with no
// bonds (drag auto): it follows the fluid.
void FixBloodlbIBM::vertex_drag()
{
  const int nlocal = atom->nlocal;
  if (zeta_.size() < (std::size_t) nlocal) zeta_.resize(nlocal);
  const double mu = fluid_->viscosity();
  int **nspecial = atom->nspecial;
  tagint **special = atom->special;
  double **x0 = atom->x0;
  int missing = 0;
  for (int i = 0; i < nlocal; ++i) {
    zeta_[i] = drag_;
    if (drag_ > 0.0 || !(atom->mask[i] & groupbit)) continue;
    const int n = nspecial ? nspecial[i][0] : 0;
    double lsum = 0.0;
    for (int k = 0; k < n; ++k) {
      int j = atom->map(special[i][k]);
      if (j < 0) {
        missing = 1;
        continue;
      }
      j = domain->closest_image(i, j);
      double d2 = 0.0;
      for (int d = 0; d < 3; ++d) d2 += (x0[i][d] - x0[j][d]) * (x0[i][d] - x0[j][d]);
      lsum += std::sqrt(d2);
    }
    zeta_[i] = n > 0 ? 2.0 * std::sqrt(3.0) * M_PI * mu * lsum / n : 0.0;
  }
  int any = 0;
  MPI_Allreduce(&missing, &any, 1, MPI_INT, MPI_MAX, world);
  if (any)
    error->all(FLERR, "Fix bloodlb/ibm: drag auto needs the bonded neighbours of every vertex on its rank at "
                      "step {} (increase comm_modify cutoff)", update->ntimestep);
}

/* ---------------------------------------------------------------------- */

void FixBloodlbIBM::grow_arrays(int nmax)
{
  memory->grow(held_, nmax, 3, "bloodlb/ibm:held");
}

void FixBloodlbIBM::copy_arrays(int i, int j, int /*delflag*/)
{
  for (int d = 0; d < 3; ++d) held_[j][d] = held_[i][d];
}

int FixBloodlbIBM::pack_exchange(int i, double *buf)
{
  for (int d = 0; d < 3; ++d) buf[d] = held_[i][d];
  return 3;
}

int FixBloodlbIBM::unpack_exchange(int nlocal, double *buf)
{
  for (int d = 0; d < 3; ++d) held_[nlocal][d] = buf[d];
  return 3;
}

int FixBloodlbIBM::pack_restart(int i, double *buf)
{
  // buf[0] counts the values with itself, as every fix's per-atom restart data does
  buf[0] = 4;
  for (int d = 0; d < 3; ++d) buf[1 + d] = held_[i][d];
  return 4;
}

void FixBloodlbIBM::unpack_restart(int nlocal, int nth)
{
  if (every_ == 1) return;    // written with every K > 1, read without: nothing is held
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; ++k) m += static_cast<int>(extra[nlocal][m]);
  for (int d = 0; d < 3; ++d) held_[nlocal][d] = extra[nlocal][m + 1 + d];
  have_held_ = 1;
}

int FixBloodlbIBM::size_restart(int /*i*/)
{
  return 4;
}

int FixBloodlbIBM::maxsize_restart()
{
  return 4;
}

double FixBloodlbIBM::memory_usage()
{
  return (every_ > 1 ? 3.0 * atom->nmax * sizeof(double) : 0.0) +
         stencil_.capacity() * sizeof(bloodlb::coupling::AxisStencil) + inside_.capacity() +
         (u_.capacity() + zeta_.capacity()) * sizeof(double);
}
