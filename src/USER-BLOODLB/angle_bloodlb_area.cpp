/* ----------------------------------------------------------------------
   BloodLB: angle_style bloodlb/area. An "angle" (i,j,k) is a membrane triangle listed
   counter-clockwise seen from outside (the mesh tool's Angles section); the energy and forces
   are bloodlb::membrane::local_area.
------------------------------------------------------------------------- */

#include "angle_bloodlb_area.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "math_const.h"
#include "memory.h"
#include "neighbor.h"

#include "bloodlb_args.h"
#include "bloodlb_restart.h"
#include "fix_bloodlb_ibm.h"
#include "membrane.h"

#include <cmath>
#include <string>

using namespace LAMMPS_NS;
namespace mb = bloodlb::membrane;
namespace {
constexpr double RESTART_MAGIC = 4.2432e9;    // ends this style's coefficients in a restart file
}

AngleBloodlbArea::AngleBloodlbArea(LAMMPS *lmp) :
    Angle(lmp), kd(nullptr), a0fix(nullptr), a0_build_(-1)
{
}

AngleBloodlbArea::~AngleBloodlbArea()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(kd);
    memory->destroy(a0fix);
  }
}

void AngleBloodlbArea::allocate()
{
  allocated = 1;
  const int n = atom->nangletypes;
  memory->create(kd, n + 1, "angle:kd");
  memory->create(a0fix, n + 1, "angle:a0fix");
  memory->create(setflag, n + 1, "angle:setflag");
  for (int i = 1; i <= n; i++) setflag[i] = 0;
}

// LAMMPS's default settings() ignores what follows the style name
void AngleBloodlbArea::settings(int narg, char **arg)
{
  bloodlb_args::Parser(error, "Angle bloodlb/area").none(narg, arg, 0, "angle_style bloodlb/area");
}

/* ----------------------------------------------------------------------
   angle_coeff N kd K [A0 A]
------------------------------------------------------------------------- */

void AngleBloodlbArea::coeff(int narg, char **arg)
{
  if (narg < 3)
    error->all(FLERR, "Angle bloodlb/area: expected 'angle_coeff N kd K [A0 A]'");
  if (!allocated) allocate();
  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->nangletypes, ilo, ihi, error);

  using namespace bloodlb_args;
  Parser p(error, "Angle bloodlb/area");
  double k = -1.0, a0 = 0.0;
  for (int iarg = 1; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    p.need(iarg, narg, arg, 1);
    if (key == "kd") k = p.real(key, arg[iarg + 1], nonnegative());
    else if (key == "A0") a0 = p.real(key, arg[iarg + 1], positive());
    else p.unknown(arg[iarg], {"kd", "A0"});
  }
  if (k < 0.0) p.fail("missing 'kd' (local area constant)");

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    kd[i] = k;
    a0fix[i] = a0;
    setflag[i] = 1;
    count++;
  }
  if (count == 0) error->all(FLERR, "Incorrect args for angle coefficients");
}

void AngleBloodlbArea::init_style()
{
  for (int t = 1; t <= atom->nangletypes; t++)
    if (setflag[t] && a0fix[t] == 0.0 && !atom->x0_flag)
      error->all(FLERR, "Angle bloodlb/area: angle type {} takes its rest areas from reference "
                        "positions x0, which this atom style lacks: use atom_style "
                        "bloodlb/membrane or give 'A0'", t);
  a0_build_ = -1;
  hold_ = FixBloodlbIBM::holder(lmp);
  fused_ = nullptr;    // a fix bloodlb/cell fused yes sets it again in its init (after this)
}

double AngleBloodlbArea::rest_area(int type, int i1, int i2, int i3) const
{
  if (a0fix[type] > 0.0) return a0fix[type];
  const double A0 = mb::triangle_area(atom->x0[i1], atom->x0[i2], atom->x0[i3]);
  if (!(A0 > 0.0))
    error->one(FLERR, "Angle bloodlb/area: triangle {} {} {} has zero rest area (degenerate "
                      "reference positions x0)", atom->tag[i1], atom->tag[i2], atom->tag[i3]);
  return A0;
}

void AngleBloodlbArea::compute(int eflag, int vflag)
{
  if (hold_ && hold_->held_step()) return;    // energy and virial stay those of the held forces
  ev_init(eflag, vflag);
  if (fused_) return;    // fix bloodlb/cell fused yes adds this term (energy and virial zero here)

  double **x = atom->x;
  double **f = atom->f;
  int **anglelist = neighbor->anglelist;
  const int nanglelist = neighbor->nanglelist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  // the angle list changes only when the neighbour lists are rebuilt: rest areas once per list
  if (a0_build_ != neighbor->ncalls || (int) a0_.size() != nanglelist) {
    a0_.resize(nanglelist);
    for (int n = 0; n < nanglelist; n++)
      a0_[n] = rest_area(anglelist[n][3], anglelist[n][0], anglelist[n][1], anglelist[n][2]);
    a0_build_ = neighbor->ncalls;
  }

  for (int n = 0; n < nanglelist; n++) {
    const int i1 = anglelist[n][0], i2 = anglelist[n][1], i3 = anglelist[n][2];
    const int type = anglelist[n][3];
    double f1[3], f2[3], f3[3];
    const double A0 = a0_[n];
    const double eangle = mb::local_area(kd[type], A0, x[i1], x[i2], x[i3], f1, f2, f3);

    if (newton_bond || i1 < nlocal)
      for (int d = 0; d < 3; d++) f[i1][d] += f1[d];
    if (newton_bond || i2 < nlocal)
      for (int d = 0; d < 3; d++) f[i2][d] += f2[d];
    if (newton_bond || i3 < nlocal)
      for (int d = 0; d < 3; d++) f[i3][d] += f3[d];

    // the area gradient is translation invariant (f1 + f2 + f3 = 0), as ev_tally assumes
    if (evflag)
      ev_tally(i1, i2, i3, nlocal, newton_bond, eangle, f1, f3, x[i1][0] - x[i2][0],
               x[i1][1] - x[i2][1], x[i1][2] - x[i2][2], x[i3][0] - x[i2][0],
               x[i3][1] - x[i2][1], x[i3][2] - x[i2][2]);
  }
}

// only used by fix shake/rattle; a triangle of the ideal mesh is equilateral
double AngleBloodlbArea::equilibrium_angle(int /*type*/) { return MathConst::MY_PI / 3.0; }

void AngleBloodlbArea::write_restart(FILE *fp)
{
  const std::size_t b = atom->nangletypes * sizeof(double);
  bloodlb_restart::write_coeffs(fp, RESTART_MAGIC, {{&kd[1], b}, {&a0fix[1], b}});
}

void AngleBloodlbArea::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->nangletypes;
  const std::size_t b = n * sizeof(double);
  bloodlb_restart::read_coeffs(error, world, comm->me, "Angle bloodlb/area", fp, RESTART_MAGIC,
                               {{&kd[1], b}, {&a0fix[1], b}});
  for (int i = 1; i <= n; i++) setflag[i] = 1;
}

void AngleBloodlbArea::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->nangletypes; i++) {
    fprintf(fp, "%d kd %.17g", i, kd[i]);
    if (a0fix[i] > 0.0) fprintf(fp, " A0 %.17g", a0fix[i]);
    fprintf(fp, "\n");
  }
}

double AngleBloodlbArea::single(int type, int i1, int i2, int i3)
{
  // positions relative to i2 by minimum image, as the neighbor list would give them
  double **x = atom->x;
  double p1[3], p2[3] = {0.0, 0.0, 0.0}, p3[3], f1[3], f2[3], f3[3];
  for (int d = 0; d < 3; d++) {
    p1[d] = x[i1][d] - x[i2][d];
    p3[d] = x[i3][d] - x[i2][d];
  }
  domain->minimum_image(p1);
  domain->minimum_image(p3);
  return mb::local_area(kd[type], rest_area(type, i1, i2, i3), p1, p2, p3, f1, f2, f3);
}
