/* ----------------------------------------------------------------------
   BloodLB: compute bloodlb/cell. Two reductions per call, each over all cells at once:
   (1) mass, unwrapped centre and centre velocity; (2) the moments about the centre (vertex
   second moments, angular momentum, triangles' area, volume and solid second moments). Moments
   are taken about the centre, not the origin, because unwrapped positions grow without bound
   under shear and raw moments about the origin would cancel badly. A triangle (an angle) is
   counted by the rank owning its middle atom, with the other two vertices at their closest
   images, as in fix bloodlb/cell; but the ghosts' positions are sent again (forward comm)
   with the image shifts of the current box: the compute is usually evaluated at the end of a
   step, after fix deform has tilted the box, when LAMMPS's ghosts still carry the tilt of the
   step's start, and a triangle across the sheared boundary would be off by one step's slide.
------------------------------------------------------------------------- */

#include "compute_bloodlb_cell.h"

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "memory.h"
#include "update.h"

#include "bloodlb_args.h"
#include "bloodlb_surface.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
namespace cs = bloodlb::cell_shape;

ComputeBloodlbCell::ComputeBloodlbCell(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), ncell_(0), from_(cs::ShapeFrom::VERTICES)
{
  using namespace bloodlb_args;
  Parser p(error, "Compute bloodlb/cell");
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (key == "shape") {
      p.need(iarg, narg, arg, 1);
      from_ = p.choice(key, arg[iarg + 1], {"vertices", "volume"}) == 0 ? cs::ShapeFrom::VERTICES
                                                                        : cs::ShapeFrom::VOLUME;
    } else
      p.unknown(arg[iarg], {"shape"});
  }
  if (!atom->molecule_flag)
    p.fail("needs molecule IDs (one per cell): use atom_style bloodlb/membrane or another "
           "style with molecules");
  if (atom->molecular != Atom::MOLECULAR || !atom->avec->angles_allow)
    p.fail("needs the cells' triangles as angles (atom style with angles)");

  ncell_ = BloodlbSurface::cell_count(atom, groupbit, world);
  if (ncell_ < 1)
    p.fail(fmt::format("group '{}' has no atom with a molecule ID > 0 (no cell)", arg[1]));

  comm_forward = 3;
  array_flag = 1;
  size_array_rows = ncell_;
  size_array_cols = NCOLUMNS;
  extarray = 0;
  memory->create(array, ncell_, NCOLUMNS, "bloodlb/cell:array");
}

ComputeBloodlbCell::~ComputeBloodlbCell()
{
  memory->destroy(array);
}

void ComputeBloodlbCell::init()
{
  // rows are fixed once thermo and fix ave/time have seen them
  const int n = BloodlbSurface::cell_count(atom, groupbit, world);
  if (n != ncell_)
    error->all(FLERR, "Compute bloodlb/cell: the largest molecule ID in group '{}' is now {}, "
                      "was {} when the compute was defined: redefine the compute",
               group->names[igroup], n, ncell_);
}

void ComputeBloodlbCell::unwrapped_velocity(LAMMPS *lmp, int i, double u[3])
{
  Atom *atom = lmp->atom;
  Domain *domain = lmp->domain;
  const double *v = atom->v[i];
  u[0] = v[0];
  u[1] = v[1];
  u[2] = v[2];
  if (!domain->deform_vremap || !(atom->mask[i] & domain->deform_groupbit)) return;
  const imageint im = atom->image[i];
  const int xb = (im & IMGMASK) - IMGMAX;
  const int yb = (im >> IMGBITS & IMGMASK) - IMGMAX;
  const int zb = (im >> IMG2BITS) - IMGMAX;
  const double *hr = domain->h_rate;
  if (domain->triclinic) {
    u[0] += xb * hr[0] + yb * hr[5] + zb * hr[4];
    u[1] += yb * hr[1] + zb * hr[3];
    u[2] += zb * hr[2];
  } else {
    u[0] += xb * hr[0];
    u[1] += yb * hr[1];
    u[2] += zb * hr[2];
  }
}

void ComputeBloodlbCell::compute_array()
{
  invoked_array = update->ntimestep;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const tagint *mol = atom->molecule;
  double **x = atom->x;
  const double *rmass = atom->rmass, *mass = atom->mass;
  const int *type = atom->type;

  // (1) centres
  xu_.resize(3 * (size_t) nlocal);
  vu_.resize(3 * (size_t) nlocal);
  // the last entry counts atoms with molecule IDs above the rows: init refuses a changed
  // count, this only makes sure the rows are never overrun
  centre_loc_.assign(7 * (size_t) ncell_ + 1, 0.0);
  centre_.resize(7 * (size_t) ncell_ + 1);
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || mol[i] <= 0) continue;
    if (mol[i] > ncell_) {
      centre_loc_[7 * (size_t) ncell_] += 1.0;
      continue;
    }
    double *p = &xu_[3 * i], *u = &vu_[3 * i];
    domain->unmap(x[i], atom->image[i], p);
    unwrapped_velocity(lmp, i, u);
    const double m = rmass ? rmass[i] : mass[type[i]];
    double *c = &centre_loc_[7 * (mol[i] - 1)];
    c[0] += m;
    for (int d = 0; d < 3; d++) {
      c[1 + d] += m * p[d];
      c[4 + d] += m * u[d];
    }
  }
  MPI_Allreduce(centre_loc_.data(), centre_.data(), 7 * ncell_ + 1, MPI_DOUBLE, MPI_SUM, world);
  if (centre_[7 * (size_t) ncell_] > 0.0)
    error->all(FLERR, "Compute bloodlb/cell: {:.0f} atoms of group '{}' have molecule IDs above "
                      "{}, the largest when the compute was defined: redefine the compute",
               centre_[7 * (size_t) ncell_], group->names[igroup], ncell_);
  for (int k = 0; k < ncell_; k++) {
    double *c = &centre_[7 * k];
    if (c[0] > 0.0)
      for (int d = 1; d < 7; d++) c[d] /= c[0];
  }

  // ghosts at the images of the current box
  const int nall = nlocal + atom->nghost;
  xg_.resize(3 * (size_t) nall);
  for (int i = 0; i < nlocal; i++)
    for (int d = 0; d < 3; d++) xg_[3 * i + d] = x[i][d];
  comm->forward_comm_compute(this);

  // (2) moments about the centres
  mom_loc_.assign(ncell_, cs::Moments());
  mom_.resize(ncell_);
  // a vertex's own closest image is nearer than half the box's smallest periodic width; a
  // found image farther away means the own one is not a ghost here
  double cut2 = INFINITY;
  {
    const double A[3] = {domain->xprd, 0.0, 0.0}, B[3] = {domain->xy, domain->yprd, 0.0},
                 C[3] = {domain->xz, domain->yz, domain->zprd};
    auto cross_norm = [](const double *u, const double *v) {
      return std::sqrt(std::pow(u[1] * v[2] - u[2] * v[1], 2) + std::pow(u[2] * v[0] - u[0] * v[2], 2) +
                       std::pow(u[0] * v[1] - u[1] * v[0], 2));
    };
    const double vol = domain->xprd * domain->yprd * domain->zprd;
    const double width[3] = {vol / cross_norm(B, C), vol / cross_norm(A, C), vol / cross_norm(A, B)};
    for (int d = 0; d < 3; d++)
      if (domain->periodicity[d]) cut2 = std::min(cut2, 0.25 * width[d] * width[d]);
  }
  int missing = 0;
  tagint miss = 0;    // middle atom of the first triangle with a missing atom
  const tagint *tag = atom->tag;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || mol[i] <= 0) continue;
    const int k = mol[i] - 1;
    const double *c = &centre_[7 * k];
    const double r[3] = {xu_[3 * i] - c[1], xu_[3 * i + 1] - c[2], xu_[3 * i + 2] - c[3]};
    const double u[3] = {vu_[3 * i] - c[4], vu_[3 * i + 1] - c[5], vu_[3 * i + 2] - c[6]};
    cs::Moments &mo = mom_loc_[k];
    mo.add_vertex(rmass ? rmass[i] : mass[type[i]], r, u);
    BloodlbSurface::owned_triangles(atom, i, [&](tagint ta, tagint tb) {
      int v[3];
      if (!BloodlbSurface::triangle_images(atom, domain, i, ta, tb, v)) {
        if (!missing++) miss = tag[i];
        return;
      }
      const int a = v[0], b = v[2];
      double p[3][3], da = 0.0, db = 0.0;
      for (int d = 0; d < 3; d++) {
        p[0][d] = r[d] + (xg_[3 * a + d] - xg_[3 * i + d]);
        p[1][d] = r[d];
        p[2][d] = r[d] + (xg_[3 * b + d] - xg_[3 * i + d]);
        da += (p[0][d] - r[d]) * (p[0][d] - r[d]);
        db += (p[2][d] - r[d]) * (p[2][d] - r[d]);
      }
      // another image of the vertex, not its own
      if (da > cut2 || db > cut2) {
        if (!missing++) miss = tag[i];
        return;
      }
      mo.add_triangle(p[0], p[1], p[2]);
    });
  }
  int missing_all = 0;
  MPI_Allreduce(&missing, &missing_all, 1, MPI_INT, MPI_SUM, world);
  if (missing_all) {
    tagint any = 0;
    MPI_Allreduce(&miss, &any, 1, MPI_LMP_TAGINT, MPI_MAX, world);
    error->all(FLERR, "Compute bloodlb/cell: {} triangles have a vertex missing on the rank of "
                      "their middle atom at step {} (e.g. the one around atom {}): increase "
                      "comm_modify cutoff to at least the longest membrane edge",
               missing_all, update->ntimestep, any);
  }
  MPI_Allreduce(mom_loc_.data(), mom_.data(), cs::MOMENTS_DOUBLES * ncell_, MPI_DOUBLE, MPI_SUM,
                world);

  for (int k = 0; k < ncell_; k++) {
    double *row = array[k];
    const cs::Moments &mo = mom_[k];
    const double *c = &centre_[7 * k];
    std::fill(row, row + NCOLUMNS, 0.0);
    if (!(mo.mass > 0.0)) continue;
    for (int d = 0; d < 3; d++) {
      row[d] = c[1 + d];
      row[3 + d] = c[4 + d];
    }
    cs::rotation_rate(mo, row + 6);
    const cs::Shape s = cs::shape(mo, from_);
    for (int d = 0; d < 3; d++) row[9 + d] = s.axes[d];
    row[12] = s.L;
    row[13] = s.B;
    row[14] = s.D;
    row[15] = s.inclination * 180.0 / M_PI;
    row[16] = mo.area;
    row[17] = mo.volume;
    row[18] = mo.nvertex;
  }
}

// as AtomVec::pack_comm: the image shift from the box as it is now
int ComputeBloodlbCell::pack_forward_comm(int n, int *list, double *buf, int pbc_flag, int *pbc)
{
  double dx = 0.0, dy = 0.0, dz = 0.0;
  if (pbc_flag) {
    dx = pbc[0] * domain->xprd;
    dy = pbc[1] * domain->yprd;
    dz = pbc[2] * domain->zprd;
    if (domain->triclinic) {
      dx += pbc[5] * domain->xy + pbc[4] * domain->xz;
      dy += pbc[3] * domain->yz;
    }
  }
  int m = 0;
  for (int k = 0; k < n; k++) {
    const double *p = &xg_[3 * list[k]];
    buf[m++] = p[0] + dx;
    buf[m++] = p[1] + dy;
    buf[m++] = p[2] + dz;
  }
  return m;
}

void ComputeBloodlbCell::unpack_forward_comm(int n, int first, double *buf)
{
  std::copy(buf, buf + 3 * n, &xg_[3 * (size_t) first]);
}

double ComputeBloodlbCell::memory_usage()
{
  return (double) (xu_.capacity() + vu_.capacity() + xg_.capacity() + centre_.capacity() + centre_loc_.capacity() +
                   NCOLUMNS * ncell_) * sizeof(double) +
      (double) (mom_.capacity() + mom_loc_.capacity()) * sizeof(cs::Moments);
}
