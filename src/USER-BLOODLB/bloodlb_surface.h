/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: the cells' triangulated surfaces as seen by a fix that puts points against them
   (fix bloodlb/morse: NPs; fix bloodlb/contact: the vertices of other cells). One place for the
   triangle table, the neighbour search of the triangles near a point, the forces on owned and
   ghost vertices (reverse-communicated by the fix) and the virial of a point-surface pair.
------------------------------------------------------------------------- */

#ifndef LMP_BLOODLB_SURFACE_H
#define LMP_BLOODLB_SURFACE_H

#include "atom.h"
#include "pointers.h"

#include <array>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class BloodlbSurface : protected Pointers {
 public:
  // The one owned-triangle loop of the package: the triangles of local atom i are its angles
  // (a, i, c) with i in the middle and a positive type. Each is stored with its middle atom,
  // whatever newton_bond, so exactly one rank owns it. f(tag of a, tag of c).
  template <class F> static void owned_triangles(const Atom *atom, int i, F &&f)
  {
    owned_triangles_typed(atom, i, [&](tagint a, tagint c, int) { f(a, c); });
  }
  // the same, f(tag of a, tag of c, angle type)
  template <class F> static void owned_triangles_typed(const Atom *atom, int i, F &&f)
  {
    const tagint ti = atom->tag[i];
    for (int m = 0; m < atom->num_angle[i]; ++m)
      if (atom->angle_atom2[i][m] == ti && atom->angle_type[i][m] > 0)
        f(atom->angle_atom1[i][m], atom->angle_atom3[i][m], atom->angle_type[i][m]);
  }
  // local indices v of the triangle (a, i, c), a and c at their images closest to i; false if
  // either is not on this rank
  static bool triangle_images(Atom *atom, class Domain *domain, int i, tagint a, tagint c, int v[3]);
  // the number of cells: the largest molecule ID among the atoms of groupbit, over all ranks
  static int cell_count(const Atom *atom, int groupbit, MPI_Comm world);

  // who: the fix's name for its messages ("Fix bloodlb/morse"); cutname: the name of its cutoff
  BloodlbSurface(class LAMMPS *, const std::string &who, const std::string &cutname);
  ~BloodlbSurface() override;

  // the triangles (angles whose atoms are all in the membrane group), by atom IDs, sorted and
  // identical on every rank, their incidence, and lmax (given, or 1.5 times the longest rest edge)
  void build(int mgroupbit, const std::string &mgroup_id, double lmax_user);
  // the reach of the search until the next re-neighbouring, cut = cutoff + lmax + skin, against
  // the ghost cutoff, and cut + search_skin (refresh's) against the box width
  void check_cutoff(double cut, double search_skin);
  // the largest search skin check_cutoff(cut, .) accepts
  double search_skin_room(double cut) const;
  double ghost_cutoff() const;
  // the search assumes no edge is longer than lmax: check the triangles of owned atoms, and
  // set ledge, the longest edge of any triangle now (over all ranks)
  void check_edges();
  double ledge;

  // The search, without a LAMMPS neighbour list: bin() puts this step's owned and ghost
  // membrane atoms into bins (once per step, before the loop, after check_edges); near() then
  // returns every triangle within `cutoff` of x[i] with all triangles sharing their vertices
  // near it (more may come), by index, each with its corners' local indices at their images
  // closest to i (-1 for a corner not on this rank). Returns the number of candidates.
  // other_cells: only triangles of molecules other than i's (bins holding i's cell alone are
  // skipped).
  void bin(double cutoff);
  int near(int i, bool other_cells = false);
  // the owned atoms of groupbit in the order of this step's bins (loop over them in this order)
  const std::vector<int> &in_bin_order(int groupbit);
  const std::vector<int> &candidates() const { return cand_; }
  const std::vector<int> &candidate_vertices() const { return ctri_; }    // 3 local indices each

  // Candidate lists kept between steps and across LAMMPS re-neighbourings (a Verlet skin on the
  // triangles). refresh() gives each owned point of groupbit the triangles within cutoff + skin
  // of it (exact point-triangle distance; other_cells: of molecules other than the point's),
  // stored by atom IDs and triangle index, the corners at their images closest to the point.
  // They are searched afresh only when a triangle not listed may have come within the cutoff:
  // the bound is ||F^-1|| (cutoff + 2 D) <= cutoff + skin, F the box's deformation since then
  // and 2 D the range of the points' and membrane atoms' displacements (any rank) relative to
  // it (see slack()). A re-neighbouring maps them to the new local indices; points that came
  // from another rank are searched there and then (with the reach the bound has used up added).
  // Lists ordered by the points' local indices, each in ascending triangle index: the sums are
  // those of lists made every step, bit for bit. Call after check_edges. True if made afresh.
  bool refresh(double cutoff, double skin, int groupbit, bool other_cells);
  void invalidate() { list_build_ = -1; }    // made afresh at the next refresh
  int list_points() const { return (int) lpt_.size(); }
  int list_point(int k) const { return lpt_[k]; }
  int list_size(int k) const { return lbeg_[k + 1] - lbeg_[k]; }
  const int *list_vertices(int k) const { return lcor_.data() + 3 * (std::size_t) lbeg_[k]; }
  bigint list_builds = 0;    // lists made afresh since the fix's setup
  bigint list_remaps = 0;    // lists mapped to new local indices since the fix's setup
  bigint list_arrivals = 0;    // points searched on their own, having come from another rank
  // the per-atom reference of the displacement bound, which moves with the atoms (a fix STORE
  // the owning fix creates in its post_constructor and deletes with it)
  void make_store(const std::string &fix_id);
  void pre_exchange();     // the owning fix's: the reference as a displacement ...
  void post_neighbor();    // ... and back, for the atoms' new positions (wrapped, migrated)

  // forces on owned and ghost atoms: zero before the loop, reverse-communicate, add to atom->f
  void zero_forces();
  double **fm;
  int pack_reverse(int n, int first, double *buf) const;
  void unpack_reverse(int n, const int *list, const double *buf);
  void add_forces() const;
  // virial of a pair p - c = s n (s the signed distance) with force magnitude fr along n
  static void virial_pair(double *virial, double fr, double s, const double n[3]);

  std::vector<tagint> tri;    // 3 atom IDs per triangle
  std::vector<int> inc_off, inc;    // triangles of each atom ID
  double lmax;
  tagint maxtag() const { return (tagint) inc_off.size() - 2; }
  double memory_usage() const;

 private:
  std::string who_, cutname_;
  int mgroupbit_, nmax_;
  std::vector<int> vstamp_, tstamp_, cand_, ctri_;    // stamped, never cleared
  std::vector<std::array<int, 4>> hits_;    // near(): triangle index and its corners
  // per owned and ghost atom its triangles: index and corners' local indices (closest images)
  std::vector<int> img_beg_, img_cnt_, img_, bimg_;
  bigint img_build_ = -1;    // neighbor->ncalls img_ was made for
  void incident_images();
  void fill_images(int j);
  std::vector<int> own_;    // the owned triangles' local indices (closest images), 3 each
  // the bins of bin(): origin, width, counts, and per binned atom (in bin order) its position,
  // local index and molecule; per bin the one molecule it holds (-1: several, 0: none)
  double cutoff_ = 0.0, rc_ = 0.0, rcsq_ = 0.0, blo_[3] = {0, 0, 0}, bw_ = 1.0, binv_ = 1.0;
  int nb_[3] = {0, 0, 0};
  std::vector<int> bstart_, bof_, bj_, bfill_, order_, okey_;
  std::vector<double> bx_;
  std::vector<tagint> bmol_, btag_, bone_;
  int bin_of(const double *x) const;
  bigint own_build_;        // neighbor->ncalls own_ was made for
  // refresh(): per listed point (local index, ascending) its present triangles' corners (3 local
  // indices each, from lbeg_); the same lists by atom ID and triangle index, with the
  // triangles whose corners are not on this rank now (mbeg_, mtri_)
  std::vector<int> lpt_, lbeg_, lcor_, mbeg_, mtri_;
  std::vector<tagint> mtag_;
  bigint list_build_ = -1, mapped_ = -1;    // neighbor->ncalls of the build and the mapping
  double list_cut_ = -1.0, list_skin_ = -1.0;
  int list_group_ = 0;
  bool list_other_ = false;
  double hbuild_[6] = {0, 0, 0, 0, 0, 0};    // the box (domain->h) when the lists were made
  double hpre_[9];                           // box and origin at pre_exchange
  bool disp_form_ = false;                   // store holds displacements (pre_exchange)
  class FixStore *store_ = nullptr;          // per atom: reference (3), rank whose list has it
  std::string store_id_;
  double slack(int groupbit, double &finv, double &f) const;
  void search(double reach, int groupbit, bool other_cells, const std::vector<int> &points);
  void set_reference(int groupbit);
  std::vector<int> slot_, tmp_beg_, tmp_tri_, tmp_cor_, tmp_pt_, arrivals_;
  std::vector<std::pair<tagint, int>> cmap_;    // per point: corner ID -> local index
  std::vector<int> img_made_;                   // incident rows filled (lazily) for this build
  double min_width() const;
  double half_width2() const;
  int near_image(int i, int m, double half2) const;
  double half2_ = 0.0;    // half_width2() of the last bin()
  double arrival_room_ = 0.0;    // how far the ghosts reach beyond a build's search (check_cutoff)
  int stamp_;
};

}    // namespace LAMMPS_NS

#endif
