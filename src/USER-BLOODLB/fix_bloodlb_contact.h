/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: cell-cell contact, a repulsion of each membrane vertex from the triangulated surfaces
   of the other cells. See doc/fix_bloodlb_contact.rst.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(bloodlb/contact,FixBloodlbContact);
// clang-format on
#else

#ifndef LMP_FIX_BLOODLB_CONTACT_H
#define LMP_FIX_BLOODLB_CONTACT_H

#include "fix.h"

#include "morse_surface.h"

#include <vector>

namespace LAMMPS_NS {

class FixBloodlbContact : public Fix {
 public:
  FixBloodlbContact(class LAMMPS *, int, char **);
  ~FixBloodlbContact() override;
  void post_constructor() override;
  int setmask() override;
  void pre_exchange() override;
  void post_neighbor() override;
  void init() override;
  void setup(int) override;
  void min_setup(int) override;
  void post_force(int) override;
  void min_post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

 private:
  double eps_, delta_user_, delta_, rc_user_, rc_, lmax_user_;
  // the candidate lists' skin (refresh); default SKIN_DEFAULT times the cutoff
  double skin_user_ = -1.0, skin_ = 0.0;
  static constexpr double SKIN_DEFAULT = 0.5;
  class BloodlbSurface *surf_;
  double energy_, reduced_energy_, stats_[6], reduced_[6];
  struct Contact {
    tagint cell;
    bloodlb::morse::Closest c;
    int v[3];
  };
  std::vector<Contact> best_;    // per vertex: the closest triangle of each other cell in range
  bool energy_reduced_, stats_reduced_, inside_warned_;
  const class FixBloodlbIBM *hold_ = nullptr;    // fix bloodlb/ibm every K: skip the held steps
  void compute(int vflag);
};

}    // namespace LAMMPS_NS

#endif
#endif
