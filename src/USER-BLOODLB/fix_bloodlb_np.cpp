/* ----------------------------------------------------------------------
   BloodLB: fix bloodlb/np -- overdamped Langevin nanoparticles in the lattice-Boltzmann fluid.

   dx = (u(x) + F/zeta_b) dt + sqrt(2 kT dt / zeta) xi,   zeta = 6 pi mu a (Stokes)

   one-way: zeta_b = zeta and the fluid never sees the particles.
   two-way: the particle's conservative force F goes to the fluid, spread with the trilinear
   weights of the interpolation. For an overdamped particle that is its whole momentum balance:
   friction and random force cancel F on the particle, so the fluid receives exactly F (the
   noise impulses are returned at once and put no net momentum into a non-fluctuating fluid).
   The fluid then carries the particle along with the flow of its own force, mobility
   1/(g eta dx) on this lattice (Ahlrichs & Duenweg 1999), so the bare friction is corrected,
   1/zeta_b = 1/zeta - 1/(g eta dx), to keep the total mobility 1/zeta and with it Stokes drag
   and Stokes-Einstein diffusion D = kT/zeta.

   The noise is a counter-based hash of (seed, atom ID, step), so a trajectory does not depend
   on the processor grid or on a restart.
------------------------------------------------------------------------- */

#include "fix_bloodlb_np.h"

#include "coupling.h"
#include "bloodlb_args.h"
#include "random.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_bloodlb_fluid.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <cerrno>
#include <climits>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
using bloodlb::splitmix64;
// uniform in (0,1], from a stream keyed by (seed, atom, step, k)
double uniform(uint64_t key, int k)
{
  const uint64_t h = splitmix64(key + 0x632be59bd9b4e019ULL * (uint64_t) (k + 1));
  return ((h >> 11) + 1.0) * (1.0 / 9007199254740992.0);
}
// three standard normal deviates by Box-Muller
void gaussians(int seed, tagint tag, bigint step, double g[3])
{
  const uint64_t key =
      splitmix64(splitmix64((uint64_t) seed) ^ splitmix64((uint64_t) tag * 0x100000001b3ULL) ^ (uint64_t) step);
  const double r1 = std::sqrt(-2.0 * std::log(uniform(key, 0))), t1 = 2.0 * M_PI * uniform(key, 1);
  const double r2 = std::sqrt(-2.0 * std::log(uniform(key, 2))), t2 = 2.0 * M_PI * uniform(key, 3);
  g[0] = r1 * std::cos(t1);
  g[1] = r1 * std::sin(t1);
  g[2] = r2 * std::cos(t2);
}
}    // namespace

FixBloodlbNP::FixBloodlbNP(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), fluid_(nullptr), temperature_(-1.0), seed_(0), radius_(-1.0), two_way_(false),
    friction_g_(-1.0), g_used_(0.0), g_tau_(0.0), step_warned_(false)
{
  time_integrate = 1;
  scalar_flag = 1;    // the friction constant g in use (0: none)
  extscalar = 0;
  using namespace bloodlb_args;
  Parser p(error, "Fix bloodlb/np");
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const char *key = arg[iarg];
    p.need(iarg, narg, arg, 1);
    const char *val = arg[iarg + 1];
    if (strcmp(key, "fluid") == 0) {
      fluid_id_ = val;
    } else if (strcmp(key, "temp") == 0) {
      temperature_ = p.real(key, val, positive());
    } else if (strcmp(key, "seed") == 0) {
      seed_ = p.integer(key, val, 1);
    } else if (strcmp(key, "radius") == 0) {
      if (strcmp(val, "atom") == 0) {
        if (!atom->radius_flag)
          p.fail("'radius atom' needs per-atom radii (atom_style sphere)");
        radius_ = 0.0;
      } else
        radius_ = p.real(key, val, positive(), "or 'atom'");
    } else if (strcmp(key, "coupling") == 0) {
      two_way_ = p.choice(key, val, {"one-way", "two-way"}) == 1;
    } else if (strcmp(key, "friction_g") == 0) {
      if (strcmp(val, "none") == 0)
        friction_g_ = 0.0;
      else if (strcmp(val, "auto") == 0)
        friction_g_ = -1.0;
      else
        friction_g_ = p.real(key, val, positive(), "or 'auto' or 'none'");
    } else if (strcmp(key, "stencil") == 0) {
      kernel_ = (bloodlb::coupling::Kernel) p.choice(key, val, {"2", "3", "4", "cos"});
    } else
      p.unknown(key, {"fluid", "temp", "seed", "radius", "coupling", "friction_g", "stencil"});
  }
  if (fluid_id_.empty()) error->all(FLERR, "Fix bloodlb/np: missing 'fluid <fix-ID>' of a fix bloodlb/fluid");
  if (temperature_ < 0.0) error->all(FLERR, "Fix bloodlb/np: missing 'temp <T>'");
  if (seed_ == 0) error->all(FLERR, "Fix bloodlb/np: missing 'seed <integer>'");
  if (radius_ < 0.0) error->all(FLERR, "Fix bloodlb/np: missing 'radius <a>' (or 'radius atom')");
}

int FixBloodlbNP::setmask()
{
  return INITIAL_INTEGRATE;
}

void FixBloodlbNP::init()
{
  const int ifix = modify->find_fix(fluid_id_);
  if (ifix < 0) error->all(FLERR, "Fix bloodlb/np: fluid fix '{}' does not exist", fluid_id_);
  if (strcmp(modify->fix[ifix]->style, "bloodlb/fluid") != 0)
    error->all(FLERR, "Fix bloodlb/np: fix '{}' is a {}, not a bloodlb/fluid", fluid_id_,
               modify->fix[ifix]->style);
  fluid_ = dynamic_cast<FixBloodlbFluid *>(modify->fix[ifix]);
  // (the order of this fix and the fluid's does not matter: the field is requested here and
  // computed in the fluid's setup, and the two act in different phases of the step)
  fluid_->require_velocity_remap(groupbit, "Fix bloodlb/np");
  if (radius_ == 0.0) {
    // the first atom (lowest ID) with a radius that is not positive, on every rank
    long long bad = LLONG_MAX;
    for (int i = 0; i < atom->nlocal; ++i)
      if ((atom->mask[i] & groupbit) && !(atom->radius[i] > 0.0)) bad = std::min(bad, (long long) atom->tag[i]);
    long long badall = LLONG_MAX;
    MPI_Allreduce(&bad, &badall, 1, MPI_LONG_LONG, MPI_MIN, world);
    if (badall != LLONG_MAX) {
      double r = HUGE_VAL, rall = HUGE_VAL;
      for (int i = 0; i < atom->nlocal; ++i)
        if ((long long) atom->tag[i] == badall) r = atom->radius[i];
      MPI_Allreduce(&r, &rall, 1, MPI_DOUBLE, MPI_MIN, world);
      error->all(FLERR, "Fix bloodlb/np: 'radius atom' needs a positive radius for every atom of group {}; atom {} "
                        "has radius {} (set its diameter, e.g. with the set command)", group->names[igroup],
                 badall, rall);
    }
  }
  // halo for the stencil of atoms up to half the skin beyond their sub-domain between
  // re-neighbourings
  fluid_->request_velocity_field(bloodlb::coupling::kernel_halo(kernel_), "Fix bloodlb/np", true);
  const double dx = fluid_->units().dx;
  if (two_way_) {
    fluid_->request_force_field("Fix bloodlb/np");
    // the corrected bare friction must stay positive: 6 pi a < g dx
    double amax = radius_;
    if (radius_ == 0.0) {
      double loc = 0.0;
      for (int i = 0; i < atom->nlocal; ++i)
        if (atom->mask[i] & groupbit) loc = std::max(loc, atom->radius[i]);
      MPI_Allreduce(&loc, &amax, 1, MPI_DOUBLE, MPI_MAX, world);
    }
    g_used_ = friction_g_;
    if (friction_g_ < 0.0) {
      // the lattice's own self-mobility depends on tau: measure it (every rank does the same
      // small serial computation, so all agree) and keep it while tau is unchanged
      const double tau = fluid_->relaxation_time();
      if (g_tau_ != tau) {
        const double t0 = MPI_Wtime();
        g_auto_ = bloodlb::coupling::friction_g(tau, 16, kernel_);
        g_tau_ = tau;
        if (comm->me == 0)
          utils::logmesg(lmp, "Fix bloodlb/np: lattice self-mobility 1/(g eta dx) with g = {:.6g} measured for tau "
                              "= {:.6g} (16^3 periodic lattice, {:.2f} s)\n", g_auto_, tau, MPI_Wtime() - t0);
      }
      g_used_ = g_auto_;
    }
    if (g_used_ > 0.0 && 6.0 * M_PI * amax >= g_used_ * dx)
      error->all(FLERR, "Fix bloodlb/np: radius {} is too large for two-way coupling on a lattice of spacing {}: "
                        "the lattice alone gives a particle the mobility of a sphere of radius g dx/(6 pi) = {:.4g} "
                        "(use one-way coupling, or a finer lattice)", amax, dx, g_used_ * dx / (6.0 * M_PI));
  }
  if (neighbor->skin > 2.0 * dx && comm->me == 0)
    error->warning(FLERR, "Fix bloodlb/np: neighbor skin {} exceeds 2 lattice spacings ({}); atoms may "
                          "stray beyond the fluid velocity halo between re-neighbourings",
                   neighbor->skin, 2.0 * dx);
}

double FixBloodlbNP::bare_mobility(double zeta) const
{
  if (!two_way_ || g_used_ == 0.0) return 1.0 / zeta;
  return 1.0 / zeta - 1.0 / (g_used_ * fluid_->viscosity() * fluid_->units().dx);
}

double FixBloodlbNP::mobility(int i) const
{
  const double a = radius_ > 0.0 ? radius_ : atom->radius[i];
  return bare_mobility(6.0 * M_PI * fluid_->viscosity() * a);
}

void FixBloodlbNP::need_points(const void *fluid, bloodlb::HaloField &field)
{
  if (fluid != fluid_) return;
  double **x = atom->x;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    double s[3];
    fluid_->node_coords(x[i], s);
    bloodlb::coupling::AxisStencil st;
    if (field.stencil(kernel_, s, st)) field.need(st);    // (outside: initial_integrate stops the run)
  }
}

void FixBloodlbNP::initial_integrate(int /*vflag*/)
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const double dt = update->dt;
  const double kT = force->boltz * temperature_;
  const double mu = fluid_->viscosity();
  const bigint step = update->ntimestep;
  const double dx = fluid_->units().dx;
  const bloodlb::HaloField &ufield = fluid_->velocity_field();
  bloodlb::HaloField *ffield = two_way_ ? &fluid_->force_field() : nullptr;
  // Each atom's stencil is found AHEAD atoms before it is used and its lines prefetched (a ring
  // of stencils), so that the field's cache misses of several atoms overlap.
  constexpr int AHEAD = 8;
  bloodlb::coupling::AxisStencil ring[AHEAD];
  bool ok[AHEAD];
  int next = 0;    // the next atom to look ahead at
  auto look_ahead = [&](int upto) {
    for (; next < nlocal && next <= upto; ++next) {
      if (!(mask[next] & groupbit)) continue;
      double s[3];
      fluid_->node_coords(x[next], s);
      bloodlb::coupling::AxisStencil &st = ring[next % AHEAD];
      ok[next % AHEAD] = ufield.stencil(kernel_, s, st);
      if (ok[next % AHEAD]) {
        ufield.prefetch(st, false);
        if (ffield) ffield->prefetch(st, true);
      }
    }
  };
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    look_ahead(i + AHEAD - 1);
    const double a = radius_ > 0.0 ? radius_ : atom->radius[i];
    const double zeta = 6.0 * M_PI * mu * a;
    double u[3], g[3];
    const bloodlb::coupling::AxisStencil &st = ring[i % AHEAD];
    if (!ok[i % AHEAD])
      error->one(FLERR, "Fix bloodlb/np: atom {} at ({}, {}, {}) is outside the fluid velocity field of "
                        "its rank; re-neighbour more often (neigh_modify every 1 check yes) or use a "
                        "smaller skin", tag[i], x[i][0], x[i][1], x[i][2]);
    ufield.interpolate(st, u);
    if (ffield) ffield->spread(st, f[i]);
    gaussians(seed_, tag[i], step, g);
    const double amp = std::sqrt(2.0 * kT * dt / zeta);
    const double mob = bare_mobility(zeta);
    double move2 = 0.0;
    for (int d = 0; d < 3; ++d) {
      const double drift = f[i][d] * mob * dt;
      move2 += drift * drift;
      v[i][d] = u[d] + f[i][d] * mob;    // drift velocity, for output and remap v
      x[i][d] += v[i][d] * dt + amp * g[d];
    }
    // a force that moves a particle a large part of a lattice spacing in one step is not resolved
    if (!step_warned_ && move2 > 0.25 * dx * dx) {
      step_warned_ = true;
      error->warning(FLERR, "Fix bloodlb/np: the force on atom {} moves it {:.3g} (more than half a lattice "
                            "spacing) in one step at step {}: the time step is too large for the forces on "
                            "the particles (warned once per rank)", tag[i], std::sqrt(move2), step);
    }
  }
}
