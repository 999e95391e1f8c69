/* ----------------------------------------------------------------------
   BloodLB: compute msd/nonaffine -- covariance of the displacements of a group since the compute
   was defined, with the affine shear advection removed:
     non-affine  x_na = dx - int gdot y(s) ds   (each atom's own, unwrapped y)
     raw         x_raw = dx - gdot y(0) t       (advection of the starting point only)
   y and z displacements are the same in both. Means over the group are subtracted.
------------------------------------------------------------------------- */

#include "compute_msd_nonaffine.h"

#include "atom.h"
#include "error.h"
#include "fix_bloodlb_nonaffine.h"
#include "group.h"
#include "bloodlb_args.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

using namespace LAMMPS_NS;

ComputeMSDNonaffine::ComputeMSDNonaffine(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), fix_(nullptr), nmax_(0), disp_(nullptr)
{
  bloodlb_args::Parser(error, "Compute msd/nonaffine").none(narg, arg, 3, "compute ID group msd/nonaffine");
  vector_flag = 1;
  size_vector = 12;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 3;
  vector = new double[size_vector];
  // the accumulators live in an internal fix, so they migrate with atoms and go into restarts;
  // re-specifying this compute with the same ID after read_restart picks them up again
  id_fix_ = std::string(id) + "_NONAFFINE_STORE";
  if (modify->find_fix(id_fix_) < 0)
    modify->add_fix(fmt::format("{} {} BLOODLB/NONAFFINE", id_fix_, group->names[igroup]));
  fix_ = dynamic_cast<FixBloodlbNonaffine *>(modify->fix[modify->find_fix(id_fix_)]);
}

ComputeMSDNonaffine::~ComputeMSDNonaffine()
{
  if (modify->nfix && modify->find_fix(id_fix_) >= 0) modify->delete_fix(id_fix_);
  delete[] vector;
  memory->destroy(disp_);
}

void ComputeMSDNonaffine::init()
{
  const int ifix = modify->find_fix(id_fix_);
  if (ifix < 0) error->all(FLERR, "Compute msd/nonaffine: its store fix {} was deleted", id_fix_);
  fix_ = dynamic_cast<FixBloodlbNonaffine *>(modify->fix[ifix]);
}

void ComputeMSDNonaffine::displacement(int i, double na[3], double raw[3]) const
{
  const double *s = fix_->store[i];
  na[0] = s[FixBloodlbNonaffine::DX] - s[FixBloodlbNonaffine::AFF];
  raw[0] = s[FixBloodlbNonaffine::DX] - s[FixBloodlbNonaffine::Y0] * fix_->strain;
  na[1] = raw[1] = s[FixBloodlbNonaffine::DY];
  na[2] = raw[2] = s[FixBloodlbNonaffine::DZ];
}

void ComputeMSDNonaffine::compute_vector()
{
  invoked_vector = update->ntimestep;
  // sums: count, means (3+3), second moments (6+6)
  double loc[19] = {0.0}, glob[19];
  const int pairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(atom->mask[i] & groupbit)) continue;
    double na[3], raw[3];
    displacement(i, na, raw);
    loc[0] += 1.0;
    for (int d = 0; d < 3; ++d) {
      loc[1 + d] += na[d];
      loc[4 + d] += raw[d];
    }
    for (int p = 0; p < 6; ++p) {
      loc[7 + p] += na[pairs[p][0]] * na[pairs[p][1]];
      loc[13 + p] += raw[pairs[p][0]] * raw[pairs[p][1]];
    }
  }
  MPI_Allreduce(loc, glob, 19, MPI_DOUBLE, MPI_SUM, world);
  const double n = glob[0];
  for (int p = 0; p < 6; ++p) {
    if (n == 0.0) {
      vector[p] = vector[6 + p] = 0.0;
      continue;
    }
    const int a = pairs[p][0], b = pairs[p][1];
    vector[p] = glob[7 + p] / n - (glob[1 + a] / n) * (glob[1 + b] / n);
    vector[6 + p] = glob[13 + p] / n - (glob[4 + a] / n) * (glob[4 + b] / n);
  }
}

void ComputeMSDNonaffine::compute_peratom()
{
  invoked_peratom = update->ntimestep;
  if (atom->nmax > nmax_) {
    memory->destroy(disp_);
    nmax_ = atom->nmax;
    memory->create(disp_, nmax_, 3, "msd/nonaffine:disp");
    array_atom = disp_;
  }
  for (int i = 0; i < atom->nlocal; ++i) {
    double na[3], raw[3];
    if (atom->mask[i] & groupbit) {
      displacement(i, na, raw);
      for (int d = 0; d < 3; ++d) disp_[i][d] = na[d];
    } else
      disp_[i][0] = disp_[i][1] = disp_[i][2] = 0.0;
  }
}

double ComputeMSDNonaffine::memory_usage()
{
  return (double) nmax_ * 3 * sizeof(double);
}
