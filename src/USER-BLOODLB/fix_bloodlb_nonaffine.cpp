/* ----------------------------------------------------------------------
   BloodLB: per-atom accumulators behind compute msd/nonaffine.

   Displacements are summed step by step between the integrator's move (initial_integrate)
   and post_integrate, before LAMMPS wraps atoms or flips the box, so wraps and flips never
   enter the sum. What a wrap across the sheared y boundary does change is which image
   represents the particle: an image n boxes up moves with n times the box's shear velocity
   d(xy)/dt relative to the stored one. The fix counts those images itself (a jump of y by
   -+Ly between post_integrate and end_of_step) and adds n d(xy)/dt dt to x, which makes the
   trajectory the continuous one of the unbounded shear flow. The affine part int gdot y dt
   is summed with the unwrapped y at the start of each step, the same point at which an
   explicit integrator samples the flow.
------------------------------------------------------------------------- */

#include "fix_bloodlb_nonaffine.h"

#include "bloodlb_restart.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "memory.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixBloodlbNonaffine::FixBloodlbNonaffine(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), store(nullptr), strain(0.0)
{
  if (narg != 3) error->all(FLERR, "Illegal fix BLOODLB/NONAFFINE command (internal fix of compute msd/nonaffine)");
  restart_global = 1;
  restart_peratom = 1;
  maxexchange = NVAL;
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  double **x = atom->x;
  for (int i = 0; i < atom->nlocal; ++i) {
    for (int m = 0; m < NVAL; ++m) store[i][m] = 0.0;
    if (atom->mask[i] & groupbit) {
      store[i][Y0] = x[i][1];
      store[i][LX] = x[i][0];
      store[i][LY] = x[i][1];
      store[i][LZ] = x[i][2];
    }
  }
}

FixBloodlbNonaffine::~FixBloodlbNonaffine()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(store);
}

int FixBloodlbNonaffine::setmask()
{
  return POST_INTEGRATE | END_OF_STEP;
}

double FixBloodlbNonaffine::shear_rate() const
{
  return domain->triclinic ? domain->h_rate[5] / domain->yprd : 0.0;
}

void FixBloodlbNonaffine::setup(int /*vflag*/)
{
  // the run's setup may have wrapped atoms: that is not a displacement
  end_of_step();
}

void FixBloodlbNonaffine::post_integrate()
{
  double **x = atom->x;
  const double gdot = shear_rate(), dt = update->dt;
  const double U = domain->triclinic ? domain->h_rate[5] : 0.0;    // d(xy)/dt
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(atom->mask[i] & groupbit)) continue;
    double *s = store[i];
    s[AFF] += gdot * (s[Y0] + s[DY]) * dt;
    s[DX] += x[i][0] - s[LX] + s[NY] * U * dt;
    s[DY] += x[i][1] - s[LY];
    s[DZ] += x[i][2] - s[LZ];
    s[LX] = x[i][0];
    s[LY] = x[i][1];
    s[LZ] = x[i][2];
  }
  strain += gdot * dt;
}

void FixBloodlbNonaffine::end_of_step()
{
  double **x = atom->x;
  const double Ly = domain->yprd;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(atom->mask[i] & groupbit)) continue;
    // anything that moved the atom since post_integrate was a wrap or a flip: only a y wrap
    // changes the image's velocity
    store[i][NY] -= std::round((x[i][1] - store[i][LY]) / Ly);
    store[i][LX] = x[i][0];
    store[i][LY] = x[i][1];
    store[i][LZ] = x[i][2];
  }
}

void FixBloodlbNonaffine::grow_arrays(int nmax)
{
  memory->grow(store, nmax, NVAL, "bloodlb/nonaffine:store");
}

void FixBloodlbNonaffine::copy_arrays(int i, int j, int /*delflag*/)
{
  for (int m = 0; m < NVAL; ++m) store[j][m] = store[i][m];
}

void FixBloodlbNonaffine::set_arrays(int i)
{
  // atoms created during the run start here
  for (int m = 0; m < NVAL; ++m) store[i][m] = 0.0;
  store[i][Y0] = store[i][LY] = atom->x[i][1];
  store[i][LX] = atom->x[i][0];
  store[i][LZ] = atom->x[i][2];
}

int FixBloodlbNonaffine::pack_exchange(int i, double *buf)
{
  for (int m = 0; m < NVAL; ++m) buf[m] = store[i][m];
  return NVAL;
}

int FixBloodlbNonaffine::unpack_exchange(int nlocal, double *buf)
{
  for (int m = 0; m < NVAL; ++m) store[nlocal][m] = buf[m];
  return NVAL;
}

int FixBloodlbNonaffine::pack_restart(int i, double *buf)
{
  buf[0] = NVAL + 1;    // other fixes skip our values by this count
  for (int m = 0; m < NVAL; ++m) buf[m + 1] = store[i][m];
  return NVAL + 1;
}

void FixBloodlbNonaffine::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; ++i) m += static_cast<int>(extra[nlocal][m]);
  ++m;
  for (int v = 0; v < NVAL; ++v) store[nlocal][v] = extra[nlocal][m++];
}

int FixBloodlbNonaffine::size_restart(int /*nlocal*/)
{
  return NVAL + 1;
}

int FixBloodlbNonaffine::maxsize_restart()
{
  return NVAL + 1;
}

namespace {
constexpr double RESTART_MAGIC = 4.2429e9;    // marks our restart section
constexpr double RESTART_VERSION = 1.0;
}    // namespace

void FixBloodlbNonaffine::write_restart(FILE *fp)
{
  if (comm->me == 0) bloodlb_restart::write(fp, RESTART_MAGIC, RESTART_VERSION, {}, &strain, 1);
}

void FixBloodlbNonaffine::restart(char *buf)
{
  namespace rs = bloodlb_restart;
  const std::string who = fmt::format("Fix {} (the store of a compute msd/nonaffine)", id);
  const rs::Section sec = rs::open(error, who, buf, RESTART_MAGIC, RESTART_VERSION, 0);
  rs::verify(error, who, buf, sec, 1);
  strain = sec.payload[0];
}

double FixBloodlbNonaffine::memory_usage()
{
  return (double) atom->nmax * NVAL * sizeof(double);
}
