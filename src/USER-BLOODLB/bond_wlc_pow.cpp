/* ----------------------------------------------------------------------
   BloodLB: bond_style wlc/pow. The per-bond physics is bloodlb::membrane (core/membrane.h);
   this file maps the user's physical inputs with membrane::map_parameters, takes each bond's
   rest length from the reference positions x0 of atom_style bloodlb/membrane, and stops the
   run with the bond named when it reaches the WLC divergence l = l_max.
------------------------------------------------------------------------- */

#include "bond_wlc_pow.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"
#include "update.h"

#include "bloodlb_args.h"
#include "bloodlb_restart.h"
#include "fix_bloodlb_ibm.h"

#include <climits>

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
namespace mb = bloodlb::membrane;
namespace {
constexpr double RESTART_MAGIC = 4.2431e9;    // ends this style's coefficients in a restart file
}

BondWlcPow::BondWlcPow(LAMMPS *lmp) :
    Bond(lmp), mu0(nullptr), kbt(nullptr), xratio(nullptr), mexp(nullptr), l0fix(nullptr),
    stale_(true), bonds_build_(-1)
{
}

BondWlcPow::~BondWlcPow()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(mu0);
    memory->destroy(kbt);
    memory->destroy(xratio);
    memory->destroy(mexp);
    memory->destroy(l0fix);
  }
}

void BondWlcPow::allocate()
{
  allocated = 1;
  const int n = atom->nbondtypes;
  memory->create(mu0, n + 1, "bond:mu0");
  memory->create(kbt, n + 1, "bond:kbt");
  memory->create(xratio, n + 1, "bond:xratio");
  memory->create(mexp, n + 1, "bond:mexp");
  memory->create(l0fix, n + 1, "bond:l0fix");
  memory->create(setflag, n + 1, "bond:setflag");
  for (int i = 1; i <= n; i++) setflag[i] = 0;
  params_.assign(n + 1, mb::MembraneParams());
}

// LAMMPS's default settings() ignores what follows the style name
void BondWlcPow::settings(int narg, char **arg)
{
  bloodlb_args::Parser(error, "Bond wlc/pow").none(narg, arg, 0, "bond_style wlc/pow");
}

/* ----------------------------------------------------------------------
   bond_coeff N mu0 G (temp T | kBT E) [x0 X] [m M] [l0 L]
------------------------------------------------------------------------- */

void BondWlcPow::coeff(int narg, char **arg)
{
  if (narg < 5)
    error->all(FLERR, "Bond wlc/pow: expected 'bond_coeff N mu0 G temp T [x0 X] [m M] [l0 L]' "
                      "(or kBT E instead of temp T)");
  if (!allocated) allocate();

  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);

  using namespace bloodlb_args;
  Parser p(error, "Bond wlc/pow");
  double mu = -1.0, e = -1.0, xr = 1.0 / 2.2, m = 2.0, l0 = 0.0;
  for (int iarg = 1; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    p.need(iarg, narg, arg, 1);
    const char *val = arg[iarg + 1];
    if (key == "mu0") mu = p.real(key, val, positive());
    else if (key == "temp") e = force->boltz * p.real(key, val, positive());
    else if (key == "kBT") e = p.real(key, val, positive());
    else if (key == "x0") xr = p.real(key, val, between(0.0, 1.0, true, true), "l0/l_max");
    else if (key == "m") m = p.real(key, val, above(1.0));
    else if (key == "l0") l0 = p.real(key, val, positive());
    else p.unknown(arg[iarg], {"mu0", "temp", "kBT", "x0", "m", "l0"});
  }
  if (p.given("temp") && p.given("kBT")) p.fail("give either 'temp' or 'kBT', not both");
  if (mu < 0.0) p.fail("missing 'mu0' (shear modulus)");
  if (e < 0.0) p.fail("missing 'temp' or 'kBT'");

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    mu0[i] = mu;
    kbt[i] = e;
    xratio[i] = xr;
    mexp[i] = m;
    l0fix[i] = l0;
    setflag[i] = 1;
    count++;
  }
  if (count == 0) error->all(FLERR, "Incorrect args for bond coefficients");
  stale_ = true;
}

void BondWlcPow::init_style()
{
  for (int t = 1; t <= atom->nbondtypes; t++)
    if (setflag[t] && l0fix[t] == 0.0 && !atom->x0_flag)
      error->all(FLERR, "Bond wlc/pow: bond type {} takes its rest lengths from reference "
                        "positions x0, which this atom style lacks: use atom_style "
                        "bloodlb/membrane or give 'l0'", t);
  stale_ = true;
  hold_ = FixBloodlbIBM::holder(lmp);
}

/* ----------------------------------------------------------------------
   Mean rest length per type over all bonds (the l0 of the mu0 -> p mapping), then the mapping.
   Called from compute(), where every rank is and ghost x0 are current.
------------------------------------------------------------------------- */

void BondWlcPow::update_mapping()
{
  const int nt = atom->nbondtypes;
  std::vector<double> loc(2 * (nt + 1), 0.0), tot(2 * (nt + 1), 0.0);
  int **bondlist = neighbor->bondlist;
  const int nlocal = atom->nlocal;
  for (int n = 0; n < neighbor->nbondlist; n++) {
    const int i1 = bondlist[n][0], i2 = bondlist[n][1], t = bondlist[n][2];
    if (t <= 0 || l0fix[t] > 0.0) continue;
    // with newton_bond off a bond to a ghost is listed on both ranks: count it half on each
    const double w = force->newton_bond ? 1.0 : 0.5 * ((i1 < nlocal) + (i2 < nlocal));
    loc[2 * t] += w * rest_length(t, i1, i2);
    loc[2 * t + 1] += w;
  }
  MPI_Allreduce(loc.data(), tot.data(), 2 * (nt + 1), MPI_DOUBLE, MPI_SUM, world);
  for (int t = 1; t <= nt; t++) {
    if (!setflag[t]) continue;
    mb::MembraneInput in;
    in.mu0 = mu0[t];
    in.kBT = kbt[t];
    in.x0 = xratio[t];
    in.m = mexp[t];
    in.l0 = l0fix[t] > 0.0 ? l0fix[t] : (tot[2 * t + 1] > 0.0 ? tot[2 * t] / tot[2 * t + 1] : 0.0);
    if (in.l0 > 0.0) {
      params_[t] = mb::map_parameters(in);
      if (comm->me == 0)
        utils::logmesg(lmp,
                       "Bond wlc/pow type {}: {} rest length {:.8g}, l_max {:.8g}, p {:.8g}, "
                       "k_p {:.8g} (at l0), mu0 {:.8g}\n",
                       t, l0fix[t] > 0.0 ? "fixed" : "mean", in.l0, params_[t].l_max,
                       params_[t].p, params_[t].k_p, params_[t].mu0);
    } else
      params_[t] = mb::MembraneParams();
  }
  stale_ = false;
}

double BondWlcPow::rest_length(int type, int i, int j) const
{
  if (l0fix[type] > 0.0) return l0fix[type];
  const double *a = atom->x0[i], *b = atom->x0[j];
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

mb::WlcPow BondWlcPow::bond_of(int type, int i, int j) const
{
  const double l0 = rest_length(type, i, j);
  if (!(l0 > 0.0))
    error->one(FLERR, "Bond wlc/pow: bond {}-{} has zero rest length (coincident reference "
                      "positions x0)", atom->tag[i], atom->tag[j]);
  return params_[type].bond_for(l0);
}

std::string BondWlcPow::range_error(const mb::WlcPow &b, double r, int i, int j, int type) const
{
  const std::string cell = atom->molecule_flag ? fmt::format(" of cell {}", atom->molecule[i]) : "";
  if (!(r > 0.0))
    return fmt::format("Bond wlc/pow: bond {}-{} (type {}){} collapsed to zero length at step {}", atom->tag[i],
                       atom->tag[j], type, cell, update->ntimestep);
  // a minimizer's step is bounded by min_modify dmax, not by the time step: say which one
  const char *why = update->whichflag == 2
      ? "the minimizer's steps are too long for the membrane (lower min_modify dmax), or the load "
        "on it: apply a large force in increments"
      : "the time step is too large for the membrane, or the load on it";
  return fmt::format("Bond wlc/pow: bond {}-{} (type {}){} reached l = {:.6g} >= l_max = {:.6g} at step {}: {}",
                     atom->tag[i], atom->tag[j], type, cell, r, b.l_max, update->ntimestep, why);
}

// The bond list changes only when the neighbour lists are rebuilt: the per-bond parameters
// (a square root of the x0 and a power each) are made once per list, not once per step.
void BondWlcPow::cache_bonds()
{
  int **bondlist = neighbor->bondlist;
  const int nbondlist = neighbor->nbondlist;
  bonds_.resize(nbondlist);
  for (int n = 0; n < nbondlist; n++)
    bonds_[n] = bond_of(bondlist[n][2], bondlist[n][0], bondlist[n][1]);
  bonds_build_ = neighbor->ncalls;
}

void BondWlcPow::compute(int eflag, int vflag)
{
  if (hold_ && hold_->held_step()) return;    // energy and virial stay those of the held forces
  ev_init(eflag, vflag);
  if (stale_) {
    update_mapping();
    bonds_build_ = -1;
  }
  if (bonds_build_ != neighbor->ncalls || (int) bonds_.size() != neighbor->nbondlist) cache_bonds();

  double **x = atom->x;
  double **f = atom->f;
  int **bondlist = neighbor->bondlist;
  const int nbondlist = neighbor->nbondlist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  double ebond = 0.0;
  std::string bad;

  for (int n = 0; n < nbondlist; n++) {
    const int i1 = bondlist[n][0], i2 = bondlist[n][1], type = bondlist[n][2];
    const double delx = x[i1][0] - x[i2][0];
    const double dely = x[i1][1] - x[i2][1];
    const double delz = x[i1][2] - x[i2][2];
    const double r = std::sqrt(delx * delx + dely * dely + delz * delz);
    const mb::WlcPow &b = bonds_[n];
    if (!mb::wlc_pow_in_range(b, r)) {
      // reported after the loop, by every rank at once; the bond adds nothing meanwhile
      if (bad.empty()) bad = range_error(b, r, i1, i2, type);
      continue;
    }

    const double fbond = mb::wlc_pow_force(b, r) / r;
    if (eflag) ebond = mb::wlc_pow_energy(b, r);

    if (newton_bond || i1 < nlocal) {
      f[i1][0] += delx * fbond;
      f[i1][1] += dely * fbond;
      f[i1][2] += delz * fbond;
    }
    if (newton_bond || i2 < nlocal) {
      f[i2][0] -= delx * fbond;
      f[i2][1] -= dely * fbond;
      f[i2][2] -= delz * fbond;
    }
    if (evflag) ev_tally(i1, i2, nlocal, newton_bond, ebond, fbond, delx, dely, delz);
  }
  // one reduction per force evaluation, not per bond: the lowest rank with a bond out of
  // range names it, and every rank stops with that message
  int mine = bad.empty() ? INT_MAX : comm->me, first = INT_MAX;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, world);
  if (first == INT_MAX) return;
  int len = (int) bad.size();
  MPI_Bcast(&len, 1, MPI_INT, first, world);
  bad.resize(len);
  MPI_Bcast(&bad[0], len, MPI_CHAR, first, world);
  error->all(FLERR, bad);
}

double BondWlcPow::equilibrium_distance(int type)
{
  if (l0fix[type] > 0.0) return l0fix[type];
  return params_[type].l0;    // mean rest length once known, 0 before the first compute
}

void BondWlcPow::write_restart(FILE *fp)
{
  const std::size_t b = atom->nbondtypes * sizeof(double);
  bloodlb_restart::write_coeffs(fp, RESTART_MAGIC, {{&mu0[1], b}, {&kbt[1], b}, {&xratio[1], b},
                                                    {&mexp[1], b}, {&l0fix[1], b}});
}

void BondWlcPow::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->nbondtypes;
  const std::size_t b = n * sizeof(double);
  bloodlb_restart::read_coeffs(error, world, comm->me, "Bond wlc/pow", fp, RESTART_MAGIC,
                               {{&mu0[1], b}, {&kbt[1], b}, {&xratio[1], b}, {&mexp[1], b},
                                {&l0fix[1], b}});
  for (int i = 1; i <= n; i++) setflag[i] = 1;
  stale_ = true;
}

void BondWlcPow::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->nbondtypes; i++) {
    fprintf(fp, "%d mu0 %.17g kBT %.17g x0 %.17g m %.17g", i, mu0[i], kbt[i], xratio[i], mexp[i]);
    if (l0fix[i] > 0.0) fprintf(fp, " l0 %.17g", l0fix[i]);
    fprintf(fp, "\n");
  }
}

double BondWlcPow::single(int type, double rsq, int i, int j, double &fforce)
{
  // only ranks holding bonds call single(): error->all would wait for the others
  if (stale_) error->one(FLERR, "Bond wlc/pow: single() called before the first force evaluation");
  const mb::WlcPow b = bond_of(type, i, j);
  const double r = std::sqrt(rsq);
  if (!mb::wlc_pow_in_range(b, r)) error->one(FLERR, range_error(b, r, i, j, type));
  fforce = mb::wlc_pow_force(b, r) / r;
  return mb::wlc_pow_energy(b, r);
}

void *BondWlcPow::extract(const char *str, int &dim)
{
  dim = 1;
  if (strcmp(str, "mu0") == 0) return (void *) mu0;
  if (strcmp(str, "kBT") == 0) return (void *) kbt;
  if (strcmp(str, "x0") == 0) return (void *) xratio;
  return nullptr;
}
