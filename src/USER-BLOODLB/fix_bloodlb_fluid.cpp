/* ----------------------------------------------------------------------
   BloodLB: fix bloodlb/fluid -- D3Q19 BGK lattice-Boltzmann fluid on a grid covering the box,
   decomposed like LAMMPS's atoms, with Lees-Edwards images driven by fix deform's xy tilt.
------------------------------------------------------------------------- */

#include "fix_bloodlb_fluid.h"

#include "coupling.h"
#include "stress.h"
#include "bloodlb_args.h"
#include "random.h"
#include "bloodlb_restart.h"

#include "atom.h"

#include "comm.h"
#include "compute.h"
#include "domain.h"
#include "error.h"
#include "fix_deform.h"
#include "modify.h"
#include "utils.h"
#include "update.h"

#include <cerrno>
#include <cinttypes>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <limits>

using namespace LAMMPS_NS;
using namespace FixConst;
using LB = bloodlb::Lattice;    // LAMMPS_NS has its own Lattice class

namespace {
constexpr double SQRT3 = 1.7320508075688772;
constexpr double DX_RELTOL = 1e-6;    // box length against a whole number of spacings
constexpr double RESTART_MAGIC = 4.2428e9;    // marks our restart block
// 2: + the last step's per-node force; 3: checksum, dt; 4: the population storage precision
constexpr double RESTART_VERSION = 4.0;

// uniform in [-1,1), a pure function of (seed, node, component): any decomposition agrees
double hash_uniform(int seed, uint64_t node, int comp)
{
  using bloodlb::splitmix64;
  return 2.0 * bloodlb::unit_interval(splitmix64(splitmix64((uint64_t) seed) ^ (node * 8 + comp))) - 1.0;
}
const char *AXIS[3] = {"x", "y", "z"};
}    // namespace

/* ---------------------------------------------------------------------- */

FixBloodlbFluid::FixBloodlbFluid(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), dx_(0.0), rho0_(1.0), mu_(-1.0), tau_(-1.0), tau_given_(false),
    body_force_{0.0, 0.0, 0.0}, init_style_(Init::REST), init_amp_(0.0), init_n_(1), init_seed_(0),
    vtk_every_(0), mach_warn_(0.1), initialised_(false), mach_warned_(false), tilt_now_(0.0),
    offset_used_(0.0), mach_max_(0.0), stats_step_(-1), stats_{}, step_seconds_(0.0), step_count_(0),
    field_halo_(0)
{
  vector_flag = 1;
  size_vector = 9;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  init_density_amp_ = 0.0;

  parse(narg, arg);
  check_box();
  set_decomposition();
  lu_.dx = dx_;
  lu_.rho0 = rho0_;
  set_tau();
}

FixBloodlbFluid::~FixBloodlbFluid() = default;

int FixBloodlbFluid::setmask()
{
  return POST_INTEGRATE | PRE_EXCHANGE | PRE_NEIGHBOR | END_OF_STEP;
}

/* ----------------------------------------------------------------------
   LAMMPS computes the forces of t + dt with the box of t: fix deform tilts the box in
   end_of_step, after them. Ghost images across the sheared y boundary then sit one step's slide,
   U dt, behind, and every bond, angle, dihedral or surface force that spans the boundary sees a
   spurious strain U dt / (its length). So the box gets the tilt of t + dt here, before the ghosts
   are updated (the forward communication or, on reneighbouring steps, pbc and borders); fix
   deform's end_of_step sets the same value (it computes the tilt from the time, not by
   increments). On the step fix deform flips the box, its pre_exchange sets the flipped tilt of t
   afresh; pre_neighbor then advances it and moves the ghost images made across the sheared
   boundary by the same U dt.
------------------------------------------------------------------------- */

void FixBloodlbFluid::post_integrate()
{
  // the tilt at the start of the step (fix deform moves the box in end_of_step, possibly before
  // this fix's end_of_step), for the fluid's step
  tilt_now_ = domain->triclinic ? domain->xy : 0.0;
  tilt_advanced_ = false;
  if (!domain->triclinic || !deform_ || domain->h_rate[5] == 0.0) return;
  if (deform_->force_reneighbor && deform_->next_reneighbor == update->ntimestep) return;    // a flip
  domain->xy += domain->h_rate[5] * update->dt;
  domain->set_global_box();
  domain->set_local_box();
  tilt_advanced_ = true;
}

void FixBloodlbFluid::pre_neighbor()
{
  if (tilt_advanced_ || !domain->triclinic || !deform_ || domain->h_rate[5] == 0.0) return;
  if (!(deform_->force_reneighbor && deform_->next_reneighbor == update->ntimestep)) return;
  // the flip step: borders made the ghosts with the tilt of t; a ghost beyond the box in y is
  // an image across the sheared boundary (one box length away: the cutoff is shorter)
  tilt_now_ = domain->xy;    // fix deform's flipped tilt of t
  const double d = domain->h_rate[5] * update->dt;
  domain->xy += d;
  domain->set_global_box();
  domain->set_local_box();
  double **x = atom->x;
  const double lo = domain->boxlo[1], hi = domain->boxhi[1];
  for (int i = atom->nlocal; i < atom->nlocal + atom->nghost; ++i) {
    if (x[i][1] >= hi) x[i][0] += d;
    else if (x[i][1] < lo) x[i][0] -= d;
  }
  tilt_advanced_ = true;
}

double FixBloodlbFluid::tilt_next() const
{
  if (!domain->triclinic) return 0.0;
  return tilt_advanced_ ? domain->xy : domain->xy + domain->h_rate[5] * update->dt;
}

/* ----------------------------------------------------------------------
   LAMMPS wraps atoms (pre_exchange, then Domain::pbc) after they have moved to t + dt. Unless
   post_integrate could give the box the tilt of t + dt (a flip step), the box still has the tilt
   of t then, and an atom crossing the sheared y boundary would land one step's slide, U dt, away
   from the image it belongs to (a wrap at the start of a run has no such lag). The fluid's images
   are at the right offset, so this fix does the y wrap itself, with the tilt of t + dt, and
   LAMMPS's pbc finds nothing left to do in y. Image flags and the velocity remap of fix deform
   (remap v) are updated as Domain::pbc would.
------------------------------------------------------------------------- */

void FixBloodlbFluid::pre_exchange()
{
  if (!domain->triclinic || domain->h_rate[5] == 0.0) return;
  double **x = atom->x, **v = atom->v;
  imageint *image = atom->image;
  const int *mask = atom->mask;
  const double lo = domain->boxlo[1], hi = domain->boxhi[1], Ly = domain->yprd;
  const double shift = tilt_next();
  const bool vremap = domain->deform_vremap;
  for (int i = 0; i < atom->nlocal; ++i) {
    int dir = 0;
    if (x[i][1] >= hi) dir = 1;
    if (x[i][1] < lo) dir = -1;
    if (!dir) continue;
    x[i][1] -= dir * Ly;
    x[i][0] -= dir * shift;
    if (x[i][1] < lo) x[i][1] = lo;    // round-off, as Domain::pbc
    if (vremap && (mask[i] & domain->deform_groupbit)) {
      v[i][0] -= dir * domain->h_rate[5];
      v[i][1] -= dir * domain->h_rate[1];
    }
    imageint iy = (image[i] >> IMGBITS) & IMGMASK;
    const imageint others = image[i] ^ (iy << IMGBITS);
    iy = (iy + dir) & IMGMASK;
    image[i] = others | (iy << IMGBITS);
  }
}

/* ----------------------------------------------------------------------
   argument parsing (bloodlb_args.h): every failure names the argument and what was expected
------------------------------------------------------------------------- */

void FixBloodlbFluid::parse(int narg, char **arg)
{
  using namespace bloodlb_args;
  Parser p(error, "Fix bloodlb/fluid");
  if (narg < 5 || strcmp(arg[3], "dx") != 0)
    error->all(FLERR, "Illegal fix bloodlb/fluid command: expected 'fix ID group bloodlb/fluid dx "
                      "<spacing> keyword value ...', got '{}' after the style",
               narg > 3 ? arg[3] : "nothing");
  dx_ = p.real("dx", arg[4], positive());
  for (int iarg = 5; iarg < narg;) {
    const char *key = arg[iarg];
    if (strcmp(key, "viscosity") == 0) {
      p.need(iarg, narg, arg, 1, "mu");
      mu_ = p.real(key, arg[iarg + 1], positive());
      iarg += 2;
    } else if (strcmp(key, "density") == 0) {
      p.need(iarg, narg, arg, 1, "rho");
      rho0_ = p.real(key, arg[iarg + 1], positive());
      iarg += 2;
    } else if (strcmp(key, "tau") == 0) {
      p.need(iarg, narg, arg, 1, "tau");
      // tau <= 1/2 passes here: set_tau() explains what it does to BGK
      tau_ = p.real(key, arg[iarg + 1], positive());
      tau_given_ = true;
      iarg += 2;
    } else if (strcmp(key, "force") == 0) {
      p.need(iarg, narg, arg, 3, "fx fy fz");
      body_force_[0] = p.real("force fx", arg[iarg + 1]);
      body_force_[1] = p.real("force fy", arg[iarg + 2]);
      body_force_[2] = p.real("force fz", arg[iarg + 3]);
      iarg += 4;
    } else if (strcmp(key, "init") == 0) {
      p.need(iarg, narg, arg, 1, "style");
      const char *s = arg[iarg + 1];
      switch (p.choice(key, s, {"rest", "couette", "wave", "random"})) {
        case 0:
          init_style_ = Init::REST;
          iarg += 2;
          break;
        case 1:
          init_style_ = Init::COUETTE;
          iarg += 2;
          break;
        case 2:
          if (iarg + 3 >= narg)
            p.fail("'init wave' expects 2 values (amplitude and mode number)");
          init_style_ = Init::WAVE;
          init_amp_ = p.real("init wave amplitude", arg[iarg + 2]);
          init_n_ = p.integer("init wave mode number", arg[iarg + 3], 1);
          iarg += 4;
          break;
        default:
          if (iarg + 4 >= narg)
            p.fail("'init random' expects 3 values (velocity amplitude, relative density "
                   "amplitude and seed)");
          init_style_ = Init::RANDOM;
          init_amp_ = p.real("init random velocity amplitude", arg[iarg + 2], nonnegative());
          init_density_amp_ =
              p.real("init random density amplitude", arg[iarg + 3], between(0.0, 1.0, false, true));
          init_seed_ = p.integer("init random seed", arg[iarg + 4], 1);
          iarg += 5;
      }
    } else if (strcmp(key, "vtk") == 0) {
      p.need(iarg, narg, arg, 2, "N prefix");
      vtk_every_ = p.integer(key, arg[iarg + 1], 1);
      vtk_prefix_ = arg[iarg + 2];
      iarg += 3;
    } else if (strcmp(key, "precision") == 0) {
      p.need(iarg, narg, arg, 1, "fp64|fp32|fp32x|fp16");
      precision_ = (bloodlb::Precision) p.choice(key, arg[iarg + 1], {"fp64", "fp32", "fp32x", "fp16"});
      iarg += 2;
    } else if (strcmp(key, "mach") == 0) {
      p.need(iarg, narg, arg, 1, "Ma");
      mach_warn_ = p.real(key, arg[iarg + 1], positive());
      iarg += 2;
    } else if (strcmp(key, "velocity") == 0) {
      p.need(iarg, narg, arg, 1, "auto|sweep|points");
      velocity_mode_ = (VelocityMode) p.choice(key, arg[iarg + 1], {"auto", "sweep", "points"});
      iarg += 2;
    } else
      p.unknown(key, {"viscosity", "density", "tau", "force", "init", "vtk", "mach", "precision", "velocity"});
  }
  const bool mu_given = p.given("viscosity");
  if (mu_given && tau_given_) p.fail("give either 'viscosity' or 'tau', not both");
  if (!mu_given && !tau_given_) p.fail("missing 'viscosity <mu>' (or 'tau <tau>')");
  if (igroup != 0 && comm->me == 0)
    error->warning(FLERR, "Fix bloodlb/fluid: the fluid fills the whole box; group '{}' is ignored",
                   arg[1]);
}

/* ----------------------------------------------------------------------
   box, grid and parameters
------------------------------------------------------------------------- */

void FixBloodlbFluid::check_box() const
{
  if (domain->dimension != 3) error->all(FLERR, "Fix bloodlb/fluid requires a 3d simulation");
  if (!domain->xperiodic || !domain->yperiodic || !domain->zperiodic)
    error->all(FLERR, "Fix bloodlb/fluid requires a box periodic in x, y and z (boundary p p p): "
                      "walls are not implemented and Lees-Edwards shear needs periodic y");
  if (domain->triclinic && (domain->xz != 0.0 || domain->yz != 0.0))
    error->all(FLERR, "Fix bloodlb/fluid: only the xy tilt (Lees-Edwards shear) is supported, "
                      "box has xz = {} and yz = {}", domain->xz, domain->yz);
  if (comm->style != 0)
    error->all(FLERR, "Fix bloodlb/fluid requires comm_style brick (the fluid uses the processor grid)");
}

void FixBloodlbFluid::set_decomposition()
{
  const double len[3] = {domain->xprd, domain->yprd, domain->zprd};
  for (int d = 0; d < 3; ++d) {
    const double r = len[d] / dx_;
    const long n = std::lround(r);
    // relative: a box length typed with 6-8 digits is L/dx to ~1e-7 of itself, however long
    if (n < 1 || std::fabs(r - (double) n) > DX_RELTOL * r)
      error->all(FLERR, "Fix bloodlb/fluid: box length along {} ({}) is not a whole number of lattice "
                        "spacings dx = {}: it is {} spacings, {:.3g} of it off the nearest whole number {} "
                        "(tolerance {:g})", AXIS[d], len[d], dx_, r, std::fabs(r - (double) n) / r,
                 n < 1 ? 1 : n, DX_RELTOL);
    if (n > INT_MAX / 4)
      error->all(FLERR, "Fix bloodlb/fluid: {} lattice nodes along {} is too many", n, AXIS[d]);
    N_[d] = (int) n;
    boxlen_[d] = len[d];
    h_[d] = len[d] / n;
  }
  // the lattice spacing snaps to L/N along x; positions map onto nodes with each axis's own L/N
  // (equal to it within DX_RELTOL), so the lattice tiles the periodic box exactly
  dx_ = h_[0];
  bloodlb::Decomposition dec;
  const double *split[3] = {comm->xsplit, comm->ysplit, comm->zsplit};
  for (int d = 0; d < 3; ++d) {
    dec.N[d] = N_[d];
    dec.P[d] = comm->procgrid[d];
    dec.loc[d] = comm->myloc[d];
    dec.cut[d] = bloodlb::Decomposition::cuts_from_splits(split[d], dec.P[d], dec.N[d]);
    for (int c = 0; c < dec.P[d]; ++c)
      if (dec.cut[d][c + 1] <= dec.cut[d][c])
        error->all(FLERR, "Fix bloodlb/fluid: the processor grid {}x{}x{} leaves a rank with no lattice "
                          "nodes along {} ({} nodes over {} ranks); use fewer ranks along {} or a finer dx",
                   comm->procgrid[0], comm->procgrid[1], comm->procgrid[2], AXIS[d], N_[d], dec.P[d],
                   AXIS[d]);
  }
  dec.rank.resize((std::size_t) dec.P[0] * dec.P[1] * dec.P[2]);
  for (int k = 0; k < dec.P[2]; ++k)
    for (int j = 0; j < dec.P[1]; ++j)
      for (int i = 0; i < dec.P[0]; ++i)
        dec.rank[((std::size_t) k * dec.P[1] + j) * dec.P[0] + i] = comm->grid2proc[i][j][k];
  grid_ = std::make_unique<bloodlb::DistributedLattice>(world, dec, precision_);
}

void FixBloodlbFluid::set_tau()
{
  lu_.dt = update->dt;
  if (tau_given_) {
    if (tau_ <= 0.5)
      error->all(FLERR, "Fix bloodlb/fluid: tau = {} is at or below 1/2, where BGK has zero or negative "
                        "viscosity and is unstable; use tau > 0.5", tau_);
    mu_ = lu_.viscosity_from_tau(tau_);
  } else {
    tau_ = lu_.tau_from_viscosity(mu_);
    if (tau_ <= 0.5)
      error->all(FLERR, "Fix bloodlb/fluid: viscosity {} with dx {} and timestep {} gives tau = {}, at or "
                        "below 1/2 (unstable)", mu_, dx_, update->dt, tau_);
  }
  if (tau_ < 0.51 && comm->me == 0)
    error->warning(FLERR, "Fix bloodlb/fluid: tau = {:.6g} is close to 1/2; BGK is marginally stable "
                          "there, expect oscillations at high lattice Mach numbers", tau_);
  forcing_.omega = 1.0 / tau_;
  forcing_.omega_in = 1.0 / (0.5 + lambda_ * (tau_ - 0.5));
  for (int d = 0; d < 3; ++d) forcing_.g[d] = lu_.force_density_to_lattice(body_force_[d]);
}

void FixBloodlbFluid::set_contrast(const unsigned char *phase, double lambda)
{
  forcing_.phase = phase;
  lambda_ = lambda;
  forcing_.omega_in = 1.0 / (0.5 + lambda_ * (tau_ - 0.5));
}

double FixBloodlbFluid::shear_velocity() const
{
  return domain->triclinic ? domain->h_rate[5] : 0.0;
}

void FixBloodlbFluid::init()
{
  check_box();
  const double len[3] = {domain->xprd, domain->yprd, domain->zprd};
  for (int d = 0; d < 3; ++d)
    if (std::fabs(len[d] - boxlen_[d]) > 1e-9 * boxlen_[d])
      error->all(FLERR, "Fix bloodlb/fluid: box length along {} changed from {} to {} since the fix "
                        "was defined; the lattice cannot follow", AXIS[d], boxlen_[d], len[d]);
  if (strcmp(update->integrate_style, "verlet") != 0)
    error->all(FLERR, "Fix bloodlb/fluid requires run_style verlet");
  check_timestep();
  check_other_fixes();
  deform_ = nullptr;
  tilt_advanced_ = false;
  for (int i = 0; i < modify->nfix; ++i)
    if (utils::strmatch(modify->fix[i]->style, "^deform")) deform_ = dynamic_cast<FixDeform *>(modify->fix[i]);
  // a fix bloodlb/contrast sets it again in its setup; an unfixed one must not leave its array
  set_contrast(nullptr, 1.0);
  set_tau();
  mach_warned_ = false;
  stress_step_ = -1;
}

/* ----------------------------------------------------------------------
   initial field (first run only; a restart brings its own state)
------------------------------------------------------------------------- */

void FixBloodlbFluid::apply_initial_field()
{
  LB &lat = grid_->lattice();
  const auto &dec = grid_->decomposition();
  const double gdot_lat = lu_.velocity_to_lattice(shear_velocity()) / N_[1];    // per lattice step
  const double amp_lat = lu_.velocity_to_lattice(init_amp_);
  const double k = 2.0 * M_PI * init_n_ / N_[1];
  for (int kk = 0; kk < lat.nz(); ++kk)
    for (int j = 0; j < lat.ny(); ++j)
      for (int i = 0; i < lat.nx(); ++i) {
        const int gx = dec.lo(0) + i, gy = dec.lo(1) + j, gz = dec.lo(2) + kk;
        const double y = gy + 0.5;    // lattice units from ylo
        double rho = 1.0, u[3] = {0.0, 0.0, 0.0};
        switch (init_style_) {
          case Init::REST:
            break;
          case Init::COUETTE:
            u[0] = gdot_lat * (y - 0.5 * N_[1]);
            break;
          case Init::WAVE:
            u[0] = amp_lat * std::sin(k * y);
            break;
          case Init::RANDOM: {
            const uint64_t node = ((uint64_t) gz * N_[1] + gy) * N_[0] + gx;
            rho = 1.0 + init_density_amp_ * hash_uniform(init_seed_, node, 0);
            for (int d = 0; d < 3; ++d) u[d] = amp_lat * hash_uniform(init_seed_, node, d + 1);
            break;
          }
        }
        lat.set_equilibrium(i, j, kk, rho, u);
      }
}

void FixBloodlbFluid::setup(int /*vflag*/)
{
  // box rates are set by fix deform's init(), which may run after ours: check them here
  for (int i = 0; i < 5; ++i)
    if (domain->h_rate[i] != 0.0)
      error->all(FLERR, "Fix bloodlb/fluid: the box may only be sheared in xy (fix deform xy); "
                        "a changing length or xz/yz tilt is not supported");
  const double Ulat = lu_.velocity_to_lattice(shear_velocity());
  const double mach = 0.5 * std::fabs(Ulat) * SQRT3;
  if (mach > mach_warn_ && comm->me == 0)
    error->warning(FLERR, "Fix bloodlb/fluid: the Lees-Edwards velocity jump {} is {} in lattice units: "
                          "lattice Mach number {:.3g} at the sheared boundary exceeds {}; lower the shear "
                          "rate, dx or the timestep", shear_velocity(), Ulat, mach, mach_warn_);
  if (!initialised_) {
    apply_initial_field();
    initialised_ = true;
    state_dt_ = update->dt;
  }
  tilt_now_ = domain->triclinic ? domain->xy : 0.0;
  stress_clients_.clear();
  for (const std::string &cid : stress_ids_) {
    const int ic = modify->find_compute(cid);
    if (ic >= 0 && strcmp(modify->compute[ic]->style, "bloodlb/stress") == 0)
      stress_clients_.push_back(modify->compute[ic]);
  }
  compute_stats();
  if (field_halo_) update_velocity_field(tilt_now_);
  if (vtk_every_ && update->ntimestep % vtk_every_ == 0) write_vtk();
}

/* ----------------------------------------------------------------------
   time stepping
------------------------------------------------------------------------- */

void FixBloodlbFluid::end_of_step()
{
  lb_step();
  if (vtk_every_ && update->ntimestep % vtk_every_ == 0) write_vtk();
}

void FixBloodlbFluid::lb_step()
{
  const double t0 = MPI_Wtime();
  const double U = shear_velocity();
  // the image offset moves from xy(t) to xy(t+dt) during the step: use the midpoint
  double offset = tilt_now_ + 0.5 * U * update->dt;
  offset_used_ = std::fmod(offset, domain->xprd);
  if (offset_used_ < 0.0) offset_used_ += domain->xprd;
  grid_->exchange(offset / dx_, lu_.velocity_to_lattice(U), &forcing_);
  if (force_field_)
    apply_force_field();
  else
    forcing_.chunks = bloodlb::ForceChunks();    // e.g. a restart's
  // the stress of this collision, read by compute bloodlb/stress at the end of this step: the
  // populations the sweep is about to pull, through the halos just filled
  for (Compute *c : stress_clients_)
    if (c->matchstep(update->ntimestep)) {
      bloodlb::sum_viscous_stress(grid_->lattice(), forcing_, stress_sum_);
      stress_step_ = update->ntimestep;
      break;
    }
  const bloodlb::StepStats st = grid_->lattice().stream_collide(forcing_, velocity_output());

  double loc[2] = {(double) st.nbad, st.u2_max}, glob[2];
  MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_MAX, world);
  if (glob[0] > 0.0) report_bad_node();
  mach_max_ = std::sqrt(3.0 * glob[1]);
  if (mach_max_ > mach_warn_ && !mach_warned_) {
    mach_warned_ = true;
    warn_mach();
  }
  // the state is now at t + dt, the box tilt xy(t) + U dt
  if (field_halo_) update_velocity_field(tilt_now_ + U * update->dt, true);
  if (force_field_) {
    // the per-node force stays in forcing_ until the next step's sweep replaces it: the
    // velocity field and the momentum output of this state halve it out
    ffield_->clear();
  }
  step_seconds_ += MPI_Wtime() - t0;
  ++step_count_;
}

/* ----------------------------------------------------------------------
   velocity field for coupled particles
------------------------------------------------------------------------- */

void FixBloodlbFluid::request_velocity_field(int halo, const char *who, bool points)
{
  if (!points) whole_field_ = true;
  // from the global cuts, which every rank holds: the same verdict on all ranks
  const auto &dec = grid_->decomposition();
  if (N_[0] < halo)
    error->all(FLERR, "{} needs at least {} fluid nodes along x; fix {} has {}", who, halo, id, N_[0]);
  for (int d = 1; d < 3; ++d)
    for (int c = 0; c < dec.P[d]; ++c) {
      const int n = dec.cut[d][c + 1] - dec.cut[d][c];
      if (n < halo)
        error->all(FLERR, "{} needs at least {} fluid layers per rank along y and z; with the processor "
                          "grid {}x{}x{} the ranks at grid coordinate {} along {} of fix {} have {} ({} nodes over "
                          "{} ranks): use fewer ranks along {} or a finer dx", who, halo, dec.P[0], dec.P[1],
                   dec.P[2], c, AXIS[d], id, n, N_[d], dec.P[d], AXIS[d]);
    }
  field_halo_ = std::max(field_halo_, halo);
}

void FixBloodlbFluid::request_stress(const char *compute_id)
{
  if (std::find(stress_ids_.begin(), stress_ids_.end(), compute_id) == stress_ids_.end())
    stress_ids_.emplace_back(compute_id);
}

void FixBloodlbFluid::viscous_stress(double mean[6])
{
  if (!initialised_)
    error->all(FLERR, "Fix bloodlb/fluid {}: its viscous stress is asked for before its first run; the "
                      "populations are set up by a run (run 0 is enough)", id);
  if (stress_step_ != update->ntimestep) {
    // not scheduled: the collision the next step would perform, with the forces of the last one
    const double U = shear_velocity();
    const double tilt = domain->triclinic ? domain->xy : 0.0;
    grid_->exchange((tilt + 0.5 * U * update->dt) / dx_, lu_.velocity_to_lattice(U), &forcing_);
    bloodlb::sum_viscous_stress(grid_->lattice(), forcing_, stress_sum_);
    stress_step_ = update->ntimestep;
  }
  MPI_Allreduce(stress_sum_, mean, 6, MPI_DOUBLE, MPI_SUM, world);
  const double scale = lu_.rho0 * dx_ * dx_ / (update->dt * update->dt) / ((double) N_[0] * N_[1] * N_[2]);
  for (int m = 0; m < 6; ++m) mean[m] *= scale;
}

void FixBloodlbFluid::node_coords(const double *x, double s[3]) const
{
  // x global, wrapped: in a tilted box an atom's x may lie beyond the box (the field holds the
  // whole x extent); y and z local to this rank's block
  const auto &dec = grid_->decomposition();
  for (int d = 0; d < 3; ++d) s[d] = (x[d] - domain->boxlo[d]) / h_[d] - 0.5 - (d ? dec.lo(d) : 0);
  s[0] -= N_[0] * std::floor((s[0] + 0.5) / N_[0]);
}

// The sweep writes the interior of the velocity field while each node is in registers, so
// tracers cost the fluid no second pass over the populations; a setup (new run, restart)
// computes it from the stored populations instead, with the same bits. When only points read
// the field and they need few of this rank's nodes (last step's count), the sweep writes nothing
// and those nodes are computed after it, again with the same bits.
const bloodlb::VelocityOut *FixBloodlbFluid::velocity_output()
{
  if (!field_halo_) return nullptr;
  const LB &lat = grid_->lattice();
  const double owned = (double) lat.nx() * lat.ny() * lat.nz();
  vout_sparse_ = !whole_field_ && ufield_ && velocity_mode_ != VelocityMode::SWEEP &&
      (velocity_mode_ == VelocityMode::POINTS || (double) needed_nodes_ * SPARSE_VELOCITY_COST <= owned);
  if (vout_sparse_) return nullptr;
  vout_ = ufield_->interior_output(dx_ / update->dt);
  return &vout_;
}

// Velocity at the owned nodes of the runs (i0, i1, j, k) (global x, local j and k) from the
// stored populations and the force of the sweep that made them: the sweep's output, bit for bit.
void FixBloodlbFluid::velocity_from_state(const std::vector<int> &runs)
{
  double *origin = ufield_->data() + ufield_->at(0, 0, 0);
  bloodlb::coupling::velocity_at_runs(grid_->lattice(), forcing_, runs.data(), runs.size() / 4,
                                      grid_->decomposition().lo(0), dx_ / update->dt, origin,
                                      ufield_->stride(1), ufield_->stride(2));
}

void FixBloodlbFluid::update_velocity_field(double tilt, bool from_sweep)
{
  const double U = lu_.velocity_to_lattice(shear_velocity()), uscale = dx_ / update->dt;
  const auto &dec = grid_->decomposition();
  if (!ufield_ || ufield_->halo() != field_halo_) {
    ufield_ = std::make_unique<bloodlb::HaloField>(world, dec, field_halo_);
    from_sweep = false;
  }
  if (!from_sweep) {
    const LB &lat = grid_->lattice();
    runs_.clear();
    for (int k = 0; k < lat.nz(); ++k)
      for (int j = 0; j < lat.ny(); ++j) runs_.insert(runs_.end(), {dec.lo(0), dec.lo(0) + lat.nx(), j, k});
    velocity_from_state(runs_);
  }
  if (whole_field_ || !from_sweep)
    ufield_->fill(tilt / dx_, U * uscale);
  else {
    // after a step: only the nodes the coupled points' stencils reach (the points do not move
    // between here and their next use, in the next step's initial_integrate), and the owned
    // ones of them only if the sweep did not write them
    for (int k = 0; k < modify->nfix; ++k)
      if (auto *p = dynamic_cast<bloodlb::FieldPoints *>(modify->fix[k])) p->need_points(this, *ufield_);
    ufield_->ask_needed(tilt / dx_);
    runs_.clear();
    ufield_->owned_needed(runs_);
    needed_nodes_ = 0;
    for (std::size_t r = 0; r < runs_.size(); r += 4) needed_nodes_ += runs_[r + 1] - runs_[r];
    points_made_ = vout_sparse_ ? needed_nodes_ : 0;
    if (vout_sparse_) velocity_from_state(runs_);
    ufield_->fill_asked(tilt / dx_, U * uscale);
  }
  vout_sparse_ = false;
  field_tilt_ = tilt;
  if (force_field_ && (!ffield_ || ffield_->halo() != field_halo_))
    ffield_ = std::make_unique<bloodlb::HaloField>(world, dec, field_halo_);
}

void FixBloodlbFluid::request_force_field(const char *who)
{
  if (!field_halo_)
    error->all(FLERR, "{} must request the velocity field of fix {} before its force field", who, id);
  force_field_ = true;
}

double FixBloodlbFluid::node_force(int d, int i, int j, int k) const
{
  return bloodlb::node_force(forcing_, grid_->lattice(), d, i, j, k);
}

// Sum the spread forces over ranks and images and hand them to the collision as a force density,
// held in the x chunks of the nodes the particles' forces reached: clearing, converting and
// applying it cost what the particles touched, not the lattice.
void FixBloodlbFluid::apply_force_field()
{
  ffield_->reduce(field_tilt_ / dx_);
  const auto &lat = grid_->lattice();
  if (nodeforce_.n(0) != lat.nx() || nodeforce_.n(1) != lat.ny() || nodeforce_.n(2) != lat.nz())
    nodeforce_.reset(lat.nx(), lat.ny(), lat.nz());
  ffield_->owned_chunks(nodeforce_, lu_.force_density_to_lattice(1.0 / (dx_ * dx_ * dx_)));
  // no spread force on this rank's nodes: the sweep has no per-node force at all
  forcing_.chunks = nodeforce_.view();
}

void FixBloodlbFluid::reset_dt()
{
  check_timestep();
  set_tau();
}

// The populations are in lattice units of the timestep they were made with: the same numbers
// with another dt are a flow dt_old/dt_new times faster, and the non-equilibrium part (the
// stress) and the per-node force of the last step would have to be rescaled with tau too.
// That is not done: a changed timestep stops the run instead of changing the flow.
void FixBloodlbFluid::check_timestep() const
{
  if (!initialised_ || std::fabs(update->dt - state_dt_) <= 1e-12 * state_dt_) return;
  error->all(FLERR, "Fix bloodlb/fluid: the timestep changed from {} to {} after fix {} made its fluid "
                    "state: the populations are in lattice units of the old timestep, and with the new one "
                    "the fluid velocity would change by a factor {:.6g}{}; set the timestep before the first "
                    "run (or unfix and define the fluid again)", state_dt_, update->dt, id,
             state_dt_ / update->dt, tau_given_ ? " and the viscosity (tau given) with it" : "");
}

// Fixes that change the box or the decomposition after this fix was defined.
void FixBloodlbFluid::check_other_fixes() const
{
  int me = -1;
  for (int i = 0; i < modify->nfix; ++i)
    if (modify->fix[i] == this) me = i;
  for (int i = 0; i < modify->nfix; ++i) {
    const Fix *f = modify->fix[i];
    if (!utils::strmatch(f->style, "^deform")) continue;
    // fix deform's pre_exchange flips the box: this fix's y wrap (pre_exchange) must see the tilt
    // before the flip, and its end_of_step the tilt before fix deform moves it
    if (i < me)
      error->all(FLERR, "Fix bloodlb/fluid: fix {} ({}) is defined before fix {} (bloodlb/fluid); define "
                        "the fluid first, so that atoms crossing the sheared boundary wrap with the tilt the "
                        "fluid's images have", f->id, f->style, id);
    if (f->nevery != 1)
      error->all(FLERR, "Fix bloodlb/fluid: fix {} ({}) changes the box every {} steps; the Lees-Edwards "
                        "images move every step: use N = 1 (fix {} <group> deform 1 ...)", f->id, f->style,
                 f->nevery, f->id);
  }
  // balance (or anything else) moving the sub-domain boundaries: the lattice cannot follow
  const auto &dec = grid_->decomposition();
  const double *split[3] = {comm->xsplit, comm->ysplit, comm->zsplit};
  for (int d = 0; d < 3; ++d) {
    if (comm->procgrid[d] != dec.P[d] ||
        bloodlb::Decomposition::cuts_from_splits(split[d], dec.P[d], dec.N[d]) != dec.cut[d])
      error->all(FLERR, "Fix bloodlb/fluid: the sub-domains along {} have moved since fix {} was defined "
                        "(balance, or a changed processor grid), and the fluid lattice cannot follow them; "
                        "run balance before defining fix bloodlb/fluid, not after", AXIS[d], id);
  }
}

void FixBloodlbFluid::require_velocity_remap(int groupbit_advected, const char *who) const
{
  for (int i = 0; i < modify->nfix; ++i) {
    auto *f = modify->fix[i];
    if (!utils::strmatch(f->style, "^deform")) continue;
    if (dynamic_cast<FixDeform *>(f) && dynamic_cast<FixDeform *>(f)->remapflag == Domain::V_REMAP) continue;
    int mine = 0, any = 0;
    for (int j = 0; j < atom->nlocal; ++j)
      if ((atom->mask[j] & f->groupbit) && (atom->mask[j] & groupbit_advected)) mine = 1;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
    if (any)
      error->all(FLERR, "{} moves its atoms with the fluid, which already carries them with the shear: fix {} "
                        "({}) must use 'remap v' (remap x moves them affinely a second time, remap none "
                        "leaves their velocities unmapped across the sheared boundary)", who, f->id, f->style);
  }
}

/* ----------------------------------------------------------------------
   stability reports
------------------------------------------------------------------------- */

void FixBloodlbFluid::node_position(long long gidx, int g[3], double x[3]) const
{
  g[0] = (int) (gidx % N_[0]);
  g[1] = (int) ((gidx / N_[0]) % N_[1]);
  g[2] = (int) (gidx / ((long long) N_[0] * N_[1]));
  for (int d = 0; d < 3; ++d) x[d] = domain->boxlo[d] + (g[d] + 0.5) * h_[d];
}

void FixBloodlbFluid::report_bad_node()
{
  const LB &lat = grid_->lattice();
  const auto &dec = grid_->decomposition();
  long long first = LLONG_MAX;
  for (int k = 0; k < lat.nz() && first == LLONG_MAX; ++k)
    for (int j = 0; j < lat.ny() && first == LLONG_MAX; ++j)
      for (int i = 0; i < lat.nx(); ++i) {
        double rho, jj[3];
        lat.moments(lat.idx(i, j, k), rho, jj);
        if (!(rho > 0.0) || !std::isfinite(jj[0] + jj[1] + jj[2])) {
          first = ((long long) (dec.lo(2) + k) * N_[1] + dec.lo(1) + j) * N_[0] + dec.lo(0) + i;
          break;
        }
      }
  long long gfirst;
  MPI_Allreduce(&first, &gfirst, 1, MPI_LONG_LONG, MPI_MIN, world);
  int g[3] = {-1, -1, -1};
  double x[3] = {0.0, 0.0, 0.0};
  if (gfirst != LLONG_MAX) node_position(gfirst, g, x);
  error->all(FLERR, "Fix bloodlb/fluid: density became NaN or non-positive at step {}, node ({},{},{}) "
                    "at ({:.6g}, {:.6g}, {:.6g}): the fluid is unstable (tau = {:.6g}, last lattice Mach "
                    "{:.3g}); raise tau or lower the shear rate, body force or timestep",
             update->ntimestep, g[0], g[1], g[2], x[0], x[1], x[2], tau_, mach_max_);
}

void FixBloodlbFluid::warn_mach()
{
  const LB &lat = grid_->lattice();
  const auto &dec = grid_->decomposition();
  struct {
    double v;
    int rank;
  } mine{-1.0, comm->me}, best;
  long long where = -1;
  for (int k = 0; k < lat.nz(); ++k)
    for (int j = 0; j < lat.ny(); ++j)
      for (int i = 0; i < lat.nx(); ++i) {
        double rho, jj[3];
        lat.moments(lat.idx(i, j, k), rho, jj);
        double u2 = 0.0;
        for (int d = 0; d < 3; ++d) {
          const double u = (jj[d] - 0.5 * node_force(d, i, j, k)) / rho;
          u2 += u * u;
        }
        if (u2 > mine.v) {
          mine.v = u2;
          where = ((long long) (dec.lo(2) + k) * N_[1] + dec.lo(1) + j) * N_[0] + dec.lo(0) + i;
        }
      }
  MPI_Allreduce(&mine, &best, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  MPI_Bcast(&where, 1, MPI_LONG_LONG, best.rank, world);
  int g[3];
  double x[3];
  node_position(where, g, x);
  if (comm->me == 0)
    error->warning(FLERR, "Fix bloodlb/fluid: lattice Mach number {:.3g} exceeds {} at step {}, node "
                          "({},{},{}) at ({:.6g}, {:.6g}, {:.6g}); compressibility errors grow as Mach^2 "
                          "(warned once per run)",
                   mach_max_, mach_warn_, update->ntimestep, g[0], g[1], g[2], x[0], x[1], x[2]);
}

/* ----------------------------------------------------------------------
   moments and global output
------------------------------------------------------------------------- */

void FixBloodlbFluid::field_moments(std::vector<double> &out) const
{
  const LB &lat = grid_->lattice();
  const std::size_t n = (std::size_t) lat.nx() * lat.ny() * lat.nz();
  out.resize(4 * n);
  const double uscale = dx_ / update->dt;
  std::size_t m = 0;
  for (int k = 0; k < lat.nz(); ++k)
    for (int j = 0; j < lat.ny(); ++j)
      for (int i = 0; i < lat.nx(); ++i, ++m) {
        double rho, jj[3];
        lat.moments(lat.idx(i, j, k), rho, jj);
        // stored populations are post-collision: J* = rho u + F/2 (Guo)
        out[m] = rho * rho0_;
        for (int d = 0; d < 3; ++d) out[(d + 1) * n + m] = (jj[d] - 0.5 * node_force(d, i, j, k)) / rho * uscale;
      }
}

void FixBloodlbFluid::compute_stats()
{
  const LB &lat = grid_->lattice();
  const auto &dec = grid_->decomposition();
  const double mnode = rho0_ * dx_ * dx_ * dx_;
  const double uscale = dx_ / update->dt;
  double loc[7] = {0, 0, 0, 0, 0, 0, (double) points_made_}, glob[7];
  for (int k = 0; k < lat.nz(); ++k)
    for (int j = 0; j < lat.ny(); ++j) {
      const double y = (dec.lo(1) + j + 0.5) * h_[1];
      for (int i = 0; i < lat.nx(); ++i) {
        double rho, jj[3];
        lat.moments(lat.idx(i, j, k), rho, jj);
        const double m = rho * mnode;
        double u2 = 0.0;
        loc[0] += m;
        for (int d = 0; d < 3; ++d) {
          const double u = (jj[d] - 0.5 * node_force(d, i, j, k)) / rho * uscale;
          loc[1 + d] += m * u;
          u2 += u * u;
        }
        loc[4] += 0.5 * m * u2;
        loc[5] += m * y;
      }
    }
  MPI_Allreduce(loc, glob, 7, MPI_DOUBLE, MPI_SUM, world);
  for (int i = 0; i < 5; ++i) stats_[i] = glob[i];
  stats_[5] = mach_max_;
  stats_[6] = offset_used_;
  stats_[7] = glob[5];
  stats_[8] = glob[6];
  stats_step_ = update->ntimestep;
}

double FixBloodlbFluid::compute_vector(int i)
{
  if (stats_step_ != update->ntimestep) compute_stats();
  return stats_[i];
}

/* ----------------------------------------------------------------------
   VTK image data (.vti, raw appended Float64), written by rank 0
------------------------------------------------------------------------- */

void FixBloodlbFluid::write_vtk()
{
  std::vector<double> local, global, inside;
  field_moments(local);
  grid_->gather(local.data(), 4, global);
  if (forcing_.phase) {    // fix bloodlb/contrast: 1 at nodes inside a cell
    const LB &lat = grid_->lattice();
    std::vector<double> ph;
    ph.reserve((std::size_t) lat.nx() * lat.ny() * lat.nz());
    for (int k = 0; k < lat.nz(); ++k)
      for (int j = 0; j < lat.ny(); ++j)
        for (int i = 0; i < lat.nx(); ++i) ph.push_back(forcing_.phase[lat.idx(i, j, k)]);
    grid_->gather(ph.data(), 1, inside);
  }
  if (comm->me != 0) return;
  const std::size_t n = (std::size_t) N_[0] * N_[1] * N_[2];
  const std::string name = fmt::format("{}.{}.vti", vtk_prefix_, update->ntimestep);
  FILE *fp = fopen(name.c_str(), "wb");
  if (!fp) error->one(FLERR, "Fix bloodlb/fluid: cannot open VTK file '{}': {}", name, strerror(errno));
  const uint64_t b1 = n * sizeof(double), b3 = 3 * n * sizeof(double);
  const double time = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  std::string head = fmt::format(
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      "  <ImageData WholeExtent=\"0 {0} 0 {1} 0 {2}\" Origin=\"{3:.17g} {4:.17g} {5:.17g}\" "
      "Spacing=\"{6:.17g} {6:.17g} {6:.17g}\">\n"
      "    <FieldData>\n"
      "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{7:.17g}</DataArray>\n"
      "      <DataArray type=\"Int64\" Name=\"Step\" NumberOfTuples=\"1\" format=\"ascii\">{8}</DataArray>\n"
      "      <DataArray type=\"Float64\" Name=\"LeesEdwardsOffset\" NumberOfTuples=\"1\" format=\"ascii\">{9:.17g}</DataArray>\n"
      "    </FieldData>\n"
      "    <Piece Extent=\"0 {0} 0 {1} 0 {2}\">\n"
      "      <PointData Scalars=\"density\" Vectors=\"velocity\">\n"
      "        <DataArray type=\"Float64\" Name=\"density\" format=\"appended\" offset=\"0\"/>\n"
      "        <DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{10}\"/>\n"
      "{11}"
      "      </PointData>\n"
      "    </Piece>\n"
      "  </ImageData>\n"
      "  <AppendedData encoding=\"raw\">\n_",
      N_[0] - 1, N_[1] - 1, N_[2] - 1, domain->boxlo[0] + 0.5 * dx_, domain->boxlo[1] + 0.5 * dx_,
      domain->boxlo[2] + 0.5 * dx_, dx_, time, update->ntimestep, offset_used_, sizeof(uint64_t) + b1,
      inside.empty() ? std::string()
                     : fmt::format("        <DataArray type=\"Float64\" Name=\"interior\" format=\"appended\" "
                                   "offset=\"{}\"/>\n", 2 * sizeof(uint64_t) + b1 + b3));
  fwrite(head.data(), 1, head.size(), fp);
  fwrite(&b1, sizeof(b1), 1, fp);
  fwrite(global.data(), sizeof(double), n, fp);
  fwrite(&b3, sizeof(b3), 1, fp);
  std::vector<double> vec(3 * n);    // interleave components per point
  for (std::size_t p = 0; p < n; ++p)
    for (int d = 0; d < 3; ++d) vec[3 * p + d] = global[(d + 1) * n + p];
  fwrite(vec.data(), sizeof(double), 3 * n, fp);
  if (!inside.empty()) {
    fwrite(&b1, sizeof(b1), 1, fp);
    fwrite(inside.data(), sizeof(double), n, fp);
  }
  const char tail[] = "\n  </AppendedData>\n</VTKFile>\n";
  fwrite(tail, 1, sizeof(tail) - 1, fp);
  fclose(fp);
}

/* ----------------------------------------------------------------------
   restart: the populations of every node in global order, any decomposition can read them
------------------------------------------------------------------------- */

namespace {
// meta of the section: N_x N_y N_z dx tau rho0 dt precision (0 fp64, 1 fp32, 2 fp32x, 3 fp16).
// The populations are the stored values (f, f - w_q in fp32 and fp32x, 2^15 (f - w_q) in fp16) as
// doubles: exact, so a run continues bit for bit.
constexpr int RESTART_META = 8;
const char *PRECISION_NAME[4] = {"fp64", "fp32", "fp32x", "fp16"};
const char *precision_name(double code)
{
  for (int p = 1; p < 4; ++p)
    if (code == (double) p) return PRECISION_NAME[p];
  return PRECISION_NAME[0];
}
}

void FixBloodlbFluid::write_restart(FILE *fp)
{
  const LB &lat = grid_->lattice();
  const int Q = LB::Q;
  const std::size_t nloc = (std::size_t) lat.nx() * lat.ny() * lat.nz();
  // the per-node force of the last step is state too: the velocity of the stored populations
  // is (J - F/2)/rho
  std::vector<double> local((Q + 3) * nloc), global;
  std::size_t m = 0;
  for (int q = 0; q < Q; ++q)
    for (int k = 0; k < lat.nz(); ++k)
      for (int j = 0; j < lat.ny(); ++j)
        for (int i = 0; i < lat.nx(); ++i) local[m++] = lat.stored(q, lat.idx(i, j, k));
  for (int d = 0; d < 3; ++d)
    for (int k = 0; k < lat.nz(); ++k)
      for (int j = 0; j < lat.ny(); ++j)
        for (int i = 0; i < lat.nx(); ++i)
          local[m++] = forcing_.chunks.mask ? nodeforce_.get(d, i, j, k) : 0.0;
  const std::size_t n_payload = (std::size_t) (Q + 3) * N_[0] * N_[1] * N_[2];
  const double bytes = bloodlb_restart::section_bytes(RESTART_META, n_payload);
  if (bytes > (double) INT_MAX)
    error->all(FLERR, "Fix bloodlb/fluid: the fluid state ({:.3g} bytes) is too large for a LAMMPS "
                      "restart file (2 GiB per fix)", bytes);
  grid_->gather(local.data(), Q + 3, global);
  if (comm->me != 0) return;
  const std::vector<double> meta = {(double) N_[0], (double) N_[1], (double) N_[2], dx_, tau_,
                                    rho0_, update->dt, (double) precision_};
  bloodlb_restart::write(fp, RESTART_MAGIC, RESTART_VERSION, meta, global.data(), global.size());
}

void FixBloodlbFluid::restart(char *buf)
{
  namespace rs = bloodlb_restart;
  const std::string who = fmt::format("Fix bloodlb/fluid {}", id);
  const rs::Section sec = rs::open(error, who, buf, RESTART_MAGIC, RESTART_VERSION, RESTART_META);
  const double *h = sec.meta;
  const int Q = LB::Q;
  const std::size_t need = (std::size_t) (Q + 3) * N_[0] * N_[1] * N_[2];
  // a section of the right length is checked before its values are believed; one of another
  // length is either another grid (said so below) or corrupted (said so by verify)
  const bool sized = sec.n_payload == need;
  if (sized) rs::verify(error, who, buf, sec, need);
  if ((int) h[0] != N_[0] || (int) h[1] != N_[1] || (int) h[2] != N_[2])
    error->all(FLERR, "{}: restart grid {}x{}x{} does not match the grid {}x{}x{} of this box with "
                      "dx = {}", who, (int) h[0], (int) h[1], (int) h[2], N_[0], N_[1], N_[2], dx_);
  if (!sized) rs::verify(error, who, buf, sec, need);
  if (std::fabs(h[3] - dx_) > 1e-12 * dx_)
    error->all(FLERR, "{}: restart dx = {} differs from dx = {}", who, h[3], dx_);
  // the populations are lattice velocities of the step they were written with: another dt
  // would scale the physical flow by dt_old/dt and, with 'viscosity', change tau
  if (std::fabs(h[6] - update->dt) > 1e-12 * h[6])
    error->all(FLERR, "{}: the restart state was written with timestep {}, the fix is defined with "
                      "timestep {}; its lattice velocities would mean a flow {:.6g} times as fast: "
                      "define the fix with timestep {} and change it between runs", who, h[6],
               update->dt, h[6] / update->dt, h[6]);
  // another precision's stored values are not this one's (fp32, fp32x and fp16 store f - w_q,
  // fp16 scaled, and compute differently) and fp64 -> fp32 cannot be exact: the state continues only in the
  // precision it was written in
  if (h[7] != (double) precision_)
    error->all(FLERR, "{}: the restart state was written with 'precision {}', the fix is defined with "
                      "'precision {}'; define the fix with 'precision {}' to read it", who,
               precision_name(h[7]), PRECISION_NAME[(int) precision_], precision_name(h[7]));
  if ((std::fabs(h[4] - tau_) > 1e-12 * tau_ || h[5] != rho0_) && comm->me == 0)
    error->warning(FLERR, "Fix bloodlb/fluid: restart state was made with tau = {} and density {}; "
                          "continuing with tau = {} and density {}", h[4], h[5], tau_, rho0_);
  LB &lat = grid_->lattice();
  const std::size_t nloc = (std::size_t) lat.nx() * lat.ny() * lat.nz();
  std::vector<double> local((Q + 3) * nloc);
  grid_->scatter_from_global(sec.payload, Q + 3, local.data());
  std::size_t m = 0;
  for (int q = 0; q < Q; ++q)
    for (int k = 0; k < lat.nz(); ++k)
      for (int j = 0; j < lat.ny(); ++j)
        for (int i = 0; i < lat.nx(); ++i) lat.set_stored(q, lat.idx(i, j, k), local[m++]);
  // the per-node force of the step that made the populations: the nodes that hold any
  nodeforce_.reset(lat.nx(), lat.ny(), lat.nz());
  const std::size_t nf = (std::size_t) lat.nx() * lat.ny() * lat.nz();
  for (int pass = 0; pass < 2; ++pass) {
    std::size_t at = m;
    for (int k = 0; k < lat.nz(); ++k)
      for (int j = 0; j < lat.ny(); ++j)
        for (int i = 0; i < lat.nx(); ++i, ++at) {
          const double f[3] = {local[at], local[at + nf], local[at + 2 * nf]};
          if (f[0] == 0.0 && f[1] == 0.0 && f[2] == 0.0) continue;
          if (pass == 0)
            nodeforce_.mark(i, i + 1, j, k);
          else
            nodeforce_.set(i, j, k, f);
        }
    if (pass == 0) nodeforce_.commit();
  }
  forcing_.chunks = nodeforce_.view();
  initialised_ = true;
  state_dt_ = update->dt;
}

double FixBloodlbFluid::memory_usage()
{
  return 2.0 * LB::Q * grid_->lattice().stride() * bloodlb::bytes_per_value(precision_);
}
