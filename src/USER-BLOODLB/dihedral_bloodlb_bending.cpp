/* ----------------------------------------------------------------------
   BloodLB: dihedral_style bloodlb/bending. A "dihedral" (i,j,k,l) is the pair of outward
   oriented triangles (i,j,k), (k,j,l) sharing the edge j-k (the mesh tool's Dihedrals
   section); theta is the signed angle between their normals (= LAMMPS's phi - 180 deg),
   energy and forces are bloodlb::membrane::bending.
------------------------------------------------------------------------- */

#include "dihedral_bloodlb_bending.h"

#include "atom.h"
#include "comm.h"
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
#include <cstring>
#include <map>
#include <string>
#include <vector>

using namespace LAMMPS_NS;
namespace mb = bloodlb::membrane;
namespace {
constexpr double RESTART_MAGIC = 4.2433e9;    // ends this style's coefficients in a restart file
}

DihedralBloodlbBending::DihedralBloodlbBending(LAMMPS *lmp) :
    Dihedral(lmp), kc(nullptr), kb(nullptr), theta0fix(nullptr), theta0set(nullptr), law(nullptr), cs0_build_(-1)
{
  writedata = 1;
}

DihedralBloodlbBending::~DihedralBloodlbBending()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(kc);
    memory->destroy(kb);
    memory->destroy(theta0fix);
    memory->destroy(theta0set);
    memory->destroy(law);
  }
}

void DihedralBloodlbBending::allocate()
{
  allocated = 1;
  const int n = atom->ndihedraltypes;
  memory->create(kc, n + 1, "dihedral:kc");
  memory->create(kb, n + 1, "dihedral:kb");
  memory->create(theta0fix, n + 1, "dihedral:theta0fix");
  memory->create(theta0set, n + 1, "dihedral:theta0set");
  memory->create(law, n + 1, "dihedral:law");
  memory->create(setflag, n + 1, "dihedral:setflag");
  for (int i = 1; i <= n; i++) setflag[i] = 0;
}

// LAMMPS's default settings() ignores what follows the style name
void DihedralBloodlbBending::settings(int narg, char **arg)
{
  bloodlb_args::Parser(error, "Dihedral bloodlb/bending").none(narg, arg, 0, "dihedral_style bloodlb/bending");
}

/* ----------------------------------------------------------------------
   dihedral_coeff N kc K [theta0 DEGREES | sphere | reference] [law cos | tan]
------------------------------------------------------------------------- */

void DihedralBloodlbBending::coeff(int narg, char **arg)
{
  if (narg < 3)
    error->all(FLERR, "Dihedral bloodlb/bending: expected 'dihedral_coeff N kc K [theta0 DEG|sphere|reference] "
                      "[law cos|tan]'");
  if (!allocated) allocate();
  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->ndihedraltypes, ilo, ihi, error);

  double k = -1.0, th = 0.0;
  int thset = REFERENCE;    // the default spontaneous angles (doc: Default)
  int lw = (int) mb::BendingLaw::cosine;
  using namespace bloodlb_args;
  Parser p(error, "Dihedral bloodlb/bending");
  for (int iarg = 1; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    p.need(iarg, narg, arg, 1);
    if (key == "kc") k = p.real(key, arg[iarg + 1], nonnegative());
    else if (key == "theta0" && strcmp(arg[iarg + 1], "sphere") == 0) {
      thset = SPHERE;
    } else if (key == "theta0" && strcmp(arg[iarg + 1], "reference") == 0) {
      thset = REFERENCE;
    } else if (key == "theta0") {
      th = p.real(key, arg[iarg + 1], between(-180.0, 180.0, true, false), "degrees, sphere or reference");
      th *= MathConst::MY_PI / 180.0;
      thset = GIVEN;
    } else if (key == "law")
      lw = p.choice(key, arg[iarg + 1], {"cos", "tan"});
    else
      p.unknown(arg[iarg], {"kc", "theta0", "law"});
  }
  if (k < 0.0) p.fail("missing 'kc' (bending modulus)");

  const double k_b = mb::bending_kb(k);

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    kc[i] = k;
    kb[i] = k_b;
    theta0fix[i] = th;
    theta0set[i] = thset;
    law[i] = lw;
    setflag[i] = 1;
    count++;
  }
  if (count == 0) error->all(FLERR, "Incorrect args for dihedral coefficients");
}

// vertex count of the cells with dihedrals of this type: a closed triangulated surface has
// E = 3 (Nv - 2) edges, one dihedral each. Every cell of the type must have the same count.
int DihedralBloodlbBending::cell_vertices(int type)
{
  if (!atom->molecule_flag)
    error->all(FLERR, "Dihedral bloodlb/bending: 'theta0 sphere' (dihedral type {}) needs molecule IDs, one per "
                      "cell, to count each cell's edges", type);
  std::map<tagint, int> mine;    // molecule ID -> dihedrals of the type, each counted by its atom 2
  for (int i = 0; i < atom->nlocal; i++)
    for (int m = 0; m < atom->num_dihedral[i]; m++)
      if (atom->dihedral_type[i][m] == type && atom->dihedral_atom2[i][m] == atom->tag[i])
        mine[atom->molecule[i]]++;
  std::vector<tagint> flat;
  for (const auto &c : mine) {
    flat.push_back(c.first);
    flat.push_back(c.second);
  }
  int n = (int) flat.size(), total = 0;
  std::vector<int> counts(comm->nprocs), displs(comm->nprocs);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  for (int p = 0; p < comm->nprocs; p++) {
    displs[p] = total;
    total += counts[p];
  }
  std::vector<tagint> all(total);
  MPI_Allgatherv(flat.data(), n, MPI_LMP_TAGINT, all.data(), counts.data(), displs.data(), MPI_LMP_TAGINT, world);
  std::map<tagint, bigint> edges;
  for (int k = 0; k < total; k += 2) edges[all[k]] += all[k + 1];
  if (edges.empty())
    error->all(FLERR, "Dihedral bloodlb/bending: 'theta0 sphere' for dihedral type {}, which has no dihedrals", type);
  const bigint e = edges.begin()->second;
  for (const auto &c : edges)
    if (c.second != e)
      error->all(FLERR, "Dihedral bloodlb/bending: 'theta0 sphere' needs one vertex count per dihedral type, but "
                        "cell (molecule) {} has {} edges of type {} and cell {} has {}: give each mesh its own type",
                 edges.begin()->first, e, type, c.first, c.second);
  if (e % 3 != 0 || e < 12)
    error->all(FLERR, "Dihedral bloodlb/bending: 'theta0 sphere': cell {} has {} edges of dihedral type {}, not "
                      "those of a closed triangulated surface (3 (Nv - 2), one dihedral per edge)",
               edges.begin()->first, e, type);
  return (int) (e / 3 + 2);
}

void DihedralBloodlbBending::init_style()
{
  for (int t = 1; t <= atom->ndihedraltypes; t++)
    if (setflag[t] && theta0set[t] == SPHERE) {
      const int nv = cell_vertices(t);
      const double th = mb::sphere_theta0(nv);
      const bool changed = th != theta0fix[t];    // report it once, not at every run
      theta0fix[t] = th;
      if (changed && comm->me == 0)
        utils::logmesg(lmp, "Dihedral bloodlb/bending: type {}: theta0 sphere = {:.6g} degrees for {} vertices per "
                            "cell\n", t, theta0fix[t] * 180.0 / MathConst::MY_PI, nv);
    }
  for (int t = 1; t <= atom->ndihedraltypes; t++)
    if (setflag[t] && theta0set[t] == REFERENCE && !atom->x0_flag)
      error->all(FLERR, "Dihedral bloodlb/bending: dihedral type {} takes its rest angles from "
                        "reference positions x0, which this atom style lacks: use atom_style "
                        "bloodlb/membrane or give 'theta0'", t);
  cs0_build_ = -1;
  hold_ = FixBloodlbIBM::holder(lmp);
}

void DihedralBloodlbBending::compute(int eflag, int vflag)
{
  if (hold_ && hold_->held_step()) return;    // energy and virial stay those of the held forces
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **x0 = atom->x0;
  double **f = atom->f;
  int **dihedrallist = neighbor->dihedrallist;
  const int ndihedrallist = neighbor->ndihedrallist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;

  // the dihedral list changes only when the neighbour lists are rebuilt: cos and sin of the
  // rest angles once per list, and no transcendental call per dihedral and step
  if (cs0_build_ != neighbor->ncalls || (int) cs0_.size() != 2 * ndihedrallist) {
    cs0_.resize(2 * ndihedrallist);
    for (int n = 0; n < ndihedrallist; n++) {
      const int *q = dihedrallist[n];
      if (theta0set[q[4]] != REFERENCE) {
        cs0_[2 * n] = std::cos(theta0fix[q[4]]);
        cs0_[2 * n + 1] = std::sin(theta0fix[q[4]]);
      } else
        mb::dihedral_cos_sin(x0[q[0]], x0[q[1]], x0[q[2]], x0[q[3]], cs0_[2 * n], cs0_[2 * n + 1]);
    }
    cs0_build_ = neighbor->ncalls;
  }

  for (int n = 0; n < ndihedrallist; n++) {
    const int i1 = dihedrallist[n][0], i2 = dihedrallist[n][1];
    const int i3 = dihedrallist[n][2], i4 = dihedrallist[n][3];
    const int type = dihedrallist[n][4];
    double f1[3], f2[3], f3[3], f4[3];
    const double edihedral = mb::bending_cs(kb[type], cs0_[2 * n], cs0_[2 * n + 1], x[i1], x[i2],
                                            x[i3], x[i4], f1, f2, f3, f4, (mb::BendingLaw) law[type]);

    if (newton_bond || i1 < nlocal)
      for (int d = 0; d < 3; d++) f[i1][d] += f1[d];
    if (newton_bond || i2 < nlocal)
      for (int d = 0; d < 3; d++) f[i2][d] += f2[d];
    if (newton_bond || i3 < nlocal)
      for (int d = 0; d < 3; d++) f[i3][d] += f3[d];
    if (newton_bond || i4 < nlocal)
      for (int d = 0; d < 3; d++) f[i4][d] += f4[d];

    // the gradient is translation invariant (f1+f2+f3+f4 = 0), as ev_tally assumes
    if (evflag)
      ev_tally(i1, i2, i3, i4, nlocal, newton_bond, edihedral, f1, f3, f4,
               x[i1][0] - x[i2][0], x[i1][1] - x[i2][1], x[i1][2] - x[i2][2],
               x[i3][0] - x[i2][0], x[i3][1] - x[i2][1], x[i3][2] - x[i2][2],
               x[i4][0] - x[i3][0], x[i4][1] - x[i3][1], x[i4][2] - x[i3][2]);
  }
}

void DihedralBloodlbBending::write_restart(FILE *fp)
{
  const int n = atom->ndihedraltypes;
  bloodlb_restart::write_coeffs(fp, RESTART_MAGIC, {{&kc[1], n * sizeof(double)},
                                                    {&theta0fix[1], n * sizeof(double)},
                                                    {&theta0set[1], n * sizeof(int)},
                                                    {&law[1], n * sizeof(int)}});
}

void DihedralBloodlbBending::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->ndihedraltypes;
  bloodlb_restart::read_coeffs(error, world, comm->me, "Dihedral bloodlb/bending", fp,
                               RESTART_MAGIC, {{&kc[1], n * sizeof(double)},
                                               {&theta0fix[1], n * sizeof(double)},
                                               {&theta0set[1], n * sizeof(int)},
                                               {&law[1], n * sizeof(int)}});
  for (int i = 1; i <= n; i++) {
    kb[i] = mb::bending_kb(kc[i]);
    setflag[i] = 1;
  }
}

void DihedralBloodlbBending::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->ndihedraltypes; i++) {
    fprintf(fp, "%d kc %.17g", i, kc[i]);
    if (theta0set[i] == GIVEN) fprintf(fp, " theta0 %.17g", theta0fix[i] * 180.0 / MathConst::MY_PI);
    if (theta0set[i] == SPHERE) fprintf(fp, " theta0 sphere");
    if (theta0set[i] == REFERENCE) fprintf(fp, " theta0 reference");
    if (law[i] == (int) mb::BendingLaw::tangent) fprintf(fp, " law tan");
    fprintf(fp, "\n");
  }
}
