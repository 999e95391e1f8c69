/* ----------------------------------------------------------------------
   BloodLB: compute bloodlb/stress. Per cell (molecule ID) one pass over the owned atoms sums
   n, x, f and x (x) f with x unwrapped by the image flags; one MPI_Allreduce; the cell's
   stresslet about its vertex centroid c is then sum x f - c (x) F (F the cell's net force,
   zero for membrane forces alone), so it does not depend on where the cell has travelled.
   With a fluid, its viscous stress comes from fix bloodlb/fluid (core/stress.h), evaluated in
   the collision of each step this compute is scheduled for (timeflag).
------------------------------------------------------------------------- */

#include "compute_bloodlb_stress.h"

#include "bloodlb_surface.h"
#include "fix_bloodlb_fluid.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "modify.h"
#include "update.h"

#include "bloodlb_args.h"

#include <algorithm>
#include <cstring>

using namespace LAMMPS_NS;

namespace {
constexpr int PER_CELL = 16;    // n, x (3), f (3), x f (9)
}

ComputeBloodlbStress::ComputeBloodlbStress(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), ncell_(0), fluid_(nullptr)
{
  bloodlb_args::Parser p(error, "Compute bloodlb/stress");
  for (int iarg = 3; iarg < narg; iarg += 2) {
    if (strcmp(arg[iarg], "fluid") == 0) {
      p.need(iarg, narg, arg, 1, "fix-ID of a fix bloodlb/fluid");
      fluid_id_ = arg[iarg + 1];
    } else {
      p.unknown(arg[iarg], {"fluid"});
    }
  }
  vector_flag = 1;
  size_vector = fluid_id_.empty() ? 6 : 12;
  extvector = 0;
  timeflag = 1;    // the fluid evaluates its stress in the collisions of the steps we are invoked on
  vector = new double[size_vector];
  for (int k = 0; k < size_vector; k++) vector[k] = 0.0;
}

ComputeBloodlbStress::~ComputeBloodlbStress()
{
  delete[] vector;
}

void ComputeBloodlbStress::init()
{
  if (!atom->molecule_flag)
    error->all(FLERR, "Compute bloodlb/stress needs molecule IDs (one per cell): use atom_style "
                      "bloodlb/membrane");
  fluid_ = nullptr;
  if (fluid_id_.empty()) return;
  const int ifix = modify->find_fix(fluid_id_);
  if (ifix < 0) error->all(FLERR, "Compute bloodlb/stress: fluid fix '{}' does not exist", fluid_id_);
  if (strcmp(modify->fix[ifix]->style, "bloodlb/fluid") != 0)
    error->all(FLERR, "Compute bloodlb/stress: fix '{}' is a {}, not a bloodlb/fluid", fluid_id_,
               modify->fix[ifix]->style);
  fluid_ = dynamic_cast<FixBloodlbFluid *>(modify->fix[ifix]);
  fluid_->request_stress(id);
}

void ComputeBloodlbStress::compute_vector()
{
  invoked_vector = update->ntimestep;
  ncell_ = BloodlbSurface::cell_count(atom, groupbit, world);
  loc_.assign((std::size_t) PER_CELL * (ncell_ + 1), 0.0);
  sum_.assign(loc_.size(), 0.0);
  double **x = atom->x, **f = atom->f;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || atom->molecule[i] <= 0) continue;
    double u[3];
    domain->unmap(x[i], atom->image[i], u);
    double *s = &loc_[(std::size_t) PER_CELL * atom->molecule[i]];
    s[0] += 1.0;
    for (int a = 0; a < 3; a++) {
      s[1 + a] += u[a];
      s[4 + a] += f[i][a];
      for (int b = 0; b < 3; b++) s[7 + 3 * a + b] += u[a] * f[i][b];
    }
  }
  MPI_Allreduce(loc_.data(), sum_.data(), (int) loc_.size(), MPI_DOUBLE, MPI_SUM, world);
  double S[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int cell = 1; cell <= ncell_; cell++) {
    const double *s = &sum_[(std::size_t) PER_CELL * cell];
    if (s[0] == 0.0) continue;
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) S[3 * a + b] += s[7 + 3 * a + b] - s[1 + a] / s[0] * s[4 + b];
  }
  // the membrane pushes the fluid with f: its stresslet is -sum r f (a rigid sphere in a
  // straining flow gives +20/3 pi mu a^3 E); symmetrised (the antisymmetric part is the net
  // torque, zero for membrane forces)
  const double vol = domain->xprd * domain->yprd * domain->zprd;
  const int pair[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 6; k++) {
    const int a = pair[k][0], b = pair[k][1];
    vector[k] = -0.5 * (S[3 * a + b] + S[3 * b + a]) / vol;
  }
  if (fluid_) fluid_->viscous_stress(vector + 6);
}
