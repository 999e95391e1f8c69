/* ----------------------------------------------------------------------
   BloodLB: fix bloodlb/contact -- cell-cell contact on the membranes' triangulated surfaces.

   Energy: U = sum over membrane vertices i, over cells C other than i's: phi(s_iC), with s_iC
   the signed distance from vertex i to the surface of C (the closest of C's triangles, negative
   inside C). A vertex-vertex potential would not do: the vertices of a 613-vertex cell are
   further apart than the range, and two membranes would pass through each other between them.
   One closest triangle per cell (not a sum over triangles) so the surface is not counted twice
   near edges. phi is an exponential repulsion, shifted so that energy and force vanish at the
   cutoff (core/morse_surface: contact_energy, contact_force). Forces: vertex i gets f n, the closest triangle's vertices -w_k f n (barycentric
   weights of the closest point): they balance and carry no torque.
   The triangles, their search and the ghost forces are those of fix bloodlb/morse
   (bloodlb_surface): each vertex is handled by its owner, the triangle vertices' forces are
   reverse-communicated, so the result does not depend on the processor grid or newton.
------------------------------------------------------------------------- */

#include "fix_bloodlb_contact.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_bloodlb_fluid.h"
#include "group.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include "bloodlb_args.h"
#include "bloodlb_surface.h"
#include "fix_bloodlb_ibm.h"
#include "morse_surface.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;
namespace ms = bloodlb::morse;

FixBloodlbContact::FixBloodlbContact(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), eps_(-1.0), delta_user_(0.0), delta_(0.0), rc_user_(0.0), rc_(0.0), lmax_user_(0.0),
    surf_(nullptr), energy_(0.0), reduced_energy_(0.0), energy_reduced_(false),
    stats_reduced_(false), inside_warned_(false)
{
  using namespace bloodlb_args;
  Parser p(error, "Fix bloodlb/contact");
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    p.need(iarg, narg, arg, 1);
    const char *val = arg[iarg + 1];
    if (key == "strength") {
      eps_ = p.real(key, val, positive());
    } else if (key == "range") {
      delta_user_ = p.real(key, val, positive());
    } else if (key == "cutoff") {
      rc_user_ = p.real(key, val, positive());
    } else if (key == "lmax") {
      lmax_user_ = p.real(key, val, positive());
    } else if (key == "skin") {
      skin_user_ = p.real(key, val, nonnegative());
    } else
      p.unknown(arg[iarg], {"strength", "range", "cutoff", "lmax", "skin"});
  }
  if (eps_ < 0.0) p.fail("missing 'strength <energy>'");

  scalar_flag = 1;    // the energy
  extscalar = 1;
  vector_flag = 1;
  size_vector = 6;
  extvector = 0;
  global_freq = 1;
  energy_global_flag = 1;
  virial_global_flag = 1;
  thermo_virial = 1;
  comm_reverse = 3;
  for (int k = 0; k < 6; ++k) stats_[k] = reduced_[k] = 0.0;
  surf_ = new BloodlbSurface(lmp, "Fix bloodlb/contact", "cutoff");
}

FixBloodlbContact::~FixBloodlbContact()
{
  delete surf_;
}

void FixBloodlbContact::post_constructor()
{
  surf_->make_store(id);
}

int FixBloodlbContact::setmask()
{
  return POST_FORCE | MIN_POST_FORCE | PRE_EXCHANGE | POST_NEIGHBOR;
}

// the candidate lists' reference positions across wraps and migration (bloodlb_surface)
void FixBloodlbContact::pre_exchange()
{
  surf_->pre_exchange();
}

void FixBloodlbContact::post_neighbor()
{
  surf_->post_neighbor();
}

void FixBloodlbContact::init()
{
  if (!atom->molecule_flag || atom->molecular != Atom::MOLECULAR)
    error->all(FLERR, "Fix bloodlb/contact needs molecule IDs (one per cell) and the cells' triangles as "
                      "angles: use atom_style bloodlb/membrane");
  // the range: given, or one lattice spacing of the fix bloodlb/fluid
  delta_ = delta_user_;
  if (delta_ == 0.0) {
    for (int k = 0; k < modify->nfix; ++k)
      if (strcmp(modify->fix[k]->style, "bloodlb/fluid") == 0) {
        delta_ = dynamic_cast<FixBloodlbFluid *>(modify->fix[k])->units().dx;
        break;
      }
    if (delta_ == 0.0)
      error->all(FLERR, "Fix bloodlb/contact: missing 'range <length>' (the default, one lattice spacing, needs a "
                        "fix bloodlb/fluid)");
  }
  rc_ = rc_user_ > 0.0 ? rc_user_ : delta_;
  skin_ = skin_user_ >= 0.0 ? skin_user_ : SKIN_DEFAULT * rc_;

  surf_->build(groupbit, group->names[igroup], lmax_user_);
  const double cut = rc_ + surf_->lmax + neighbor->skin;
  surf_->check_cutoff(cut, skin_);
  hold_ = FixBloodlbIBM::holder(lmp);
}

void FixBloodlbContact::setup(int vflag)
{
  if (comm->me == 0)
    utils::logmesg(lmp, "Fix bloodlb/contact: {} triangles, range {:.6g}, cutoff {:.6g}, neighbour cutoff "
                        "cutoff + lmax = {:.6g} + {:.6g}, search skin {:.6g}\n", surf_->tri.size() / 3, delta_, rc_,
                   rc_, surf_->lmax, skin_);
  surf_->invalidate();
  surf_->list_builds = surf_->list_remaps = surf_->list_arrivals = 0;
  compute(vflag);
}

void FixBloodlbContact::min_setup(int vflag)
{
  surf_->invalidate();
  surf_->list_builds = surf_->list_remaps = surf_->list_arrivals = 0;
  compute(vflag);
}

void FixBloodlbContact::post_force(int vflag)
{
  if (hold_ && hold_->held_step()) return;    // energy and virial stay those of the held forces
  compute(vflag);
}

void FixBloodlbContact::min_post_force(int vflag)
{
  compute(vflag);
}

void FixBloodlbContact::compute(int vflag)
{
  v_init(vflag);
  surf_->check_edges();
  surf_->zero_forces();
  double **fm = surf_->fm;
  double **x = atom->x;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag, *molecule = atom->molecule;
  ms::Contact pot;
  pot.eps = eps_;
  pot.delta = delta_;
  pot.rc = rc_;
  energy_ = 0.0;
  double ncontact = 0.0, smin = rc_, ninside = 0.0;
  energy_reduced_ = stats_reduced_ = false;

  best_.clear();
  surf_->refresh(rc_, skin_, groupbit, true);
  for (int k = 0; k < surf_->list_points(); ++k) {
    const int i = surf_->list_point(k), nt = surf_->list_size(k);
    const int *ctri = surf_->list_vertices(k);
    const tagint own = molecule[i];

    // the closest triangle of each other cell (the list holds only those, in ascending
    // triangle index, which breaks ties)
    best_.clear();
    for (int q = 0; q < nt; ++q) {
      const int *v = ctri + 3 * q;
      ms::Closest c;
      if (!ms::point_triangle_within(x[i], x[v[0]], x[v[1]], x[v[2]], rc_, c)) continue;
      const tagint cell = molecule[v[0]];
      auto it = std::find_if(best_.begin(), best_.end(), [cell](const Contact &b) { return b.cell == cell; });
      if (it == best_.end()) best_.push_back({cell, c, {v[0], v[1], v[2]}});
      else if (c.d < it->c.d) *it = {cell, c, {v[0], v[1], v[2]}};
    }
    std::sort(best_.begin(), best_.end(), [](const Contact &a, const Contact &b) { return a.cell < b.cell; });

    for (const Contact &b : best_) {
      // signed: a vertex that went through the other membrane is pushed back out, not further in
      const double sign = ms::pseudo_normal_sign(x[i], b.c, b.v, nt, ctri, x);
      const double s = sign * b.c.d;
      const double fr = ms::contact_force(pot, s);
      energy_ += ms::contact_energy(pot, s);
      const double fs = sign * fr;
      const double *n = b.c.n;
      for (int d = 0; d < 3; ++d) {
        fm[i][d] += fs * n[d];
        for (int k = 0; k < 3; ++k) fm[b.v[k]][d] -= b.c.w[k] * fs * n[d];
      }
      if (vflag_global) BloodlbSurface::virial_pair(virial, fr, s, n);
      ncontact += 1.0;
      smin = std::min(smin, s);
      if (sign < 0.0) {
        ninside += 1.0;
        if (!inside_warned_) {
          inside_warned_ = true;
          error->warning(FLERR, "Fix bloodlb/contact: vertex {} (cell {}) is inside cell {} ({:.4g} below its "
                                "membrane) at step {}: pushed outwards (warned once per rank)", tag[i], own,
                         b.cell, b.c.d, update->ntimestep);
        }
      }
    }
  }
  stats_[0] = ncontact;
  stats_[1] = smin;
  stats_[2] = ninside;
  stats_[3] = (double) surf_->list_builds;
  stats_[4] = (double) surf_->list_remaps;
  stats_[5] = (double) surf_->list_arrivals;
  comm->reverse_comm_fix(this);
  surf_->add_forces();
}

double FixBloodlbContact::compute_scalar()
{
  if (!energy_reduced_) {
    MPI_Allreduce(&energy_, &reduced_energy_, 1, MPI_DOUBLE, MPI_SUM, world);
    energy_reduced_ = true;
  }
  return reduced_energy_;
}

// 1: vertex-cell contacts (signed distance < cutoff); 2: smallest signed distance (the cutoff if
// none, < 0 for a vertex inside another cell); 3: contacts of vertices inside another cell;
// 4: candidate lists made since setup (largest over the ranks); 5: times they were mapped to new
// local indices after a re-neighbouring instead (largest over the ranks); 6: points searched on
// their own after they came from another rank (sum over the ranks)
double FixBloodlbContact::compute_vector(int n)
{
  if (!stats_reduced_) {
    MPI_Allreduce(&stats_[0], &reduced_[0], 1, MPI_DOUBLE, MPI_SUM, world);
    MPI_Allreduce(&stats_[1], &reduced_[1], 1, MPI_DOUBLE, MPI_MIN, world);
    MPI_Allreduce(&stats_[2], &reduced_[2], 1, MPI_DOUBLE, MPI_SUM, world);
    MPI_Allreduce(&stats_[3], &reduced_[3], 2, MPI_DOUBLE, MPI_MAX, world);
    MPI_Allreduce(&stats_[5], &reduced_[5], 1, MPI_DOUBLE, MPI_SUM, world);
    stats_reduced_ = true;
  }
  return reduced_[n];
}

int FixBloodlbContact::pack_reverse_comm(int n, int first, double *buf)
{
  return surf_->pack_reverse(n, first, buf);
}

void FixBloodlbContact::unpack_reverse_comm(int n, int *list, double *buf)
{
  surf_->unpack_reverse(n, list, buf);
}

double FixBloodlbContact::memory_usage()
{
  return surf_->memory_usage();
}
