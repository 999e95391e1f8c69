/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: Morse repulsion of nanoparticles from membrane triangles (paper, appendix A).
   See doc/fix_bloodlb_morse.rst.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(bloodlb/morse,FixBloodlbMorse);
// clang-format on
#else

#ifndef LMP_FIX_BLOODLB_MORSE_H
#define LMP_FIX_BLOODLB_MORSE_H

#include "fix.h"

#include "morse_surface.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixBloodlbMorse : public Fix {
 public:
  FixBloodlbMorse(class LAMMPS *, int, char **);
  ~FixBloodlbMorse() override;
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
  std::string mgroup_id_, np_id_;
  int mgroupbit_;
  bloodlb::morse::Morse morse_;
  bool implicit_;
  bool move_inside_;    // 'inside move': NPs found inside a cell at init are moved out
  double lmax_user_;    // largest triangle edge the neighbour search allows (0: from x0)
  // the candidate lists' skin (refresh); default SKIN_DEFAULT times the fluid's dx (or r0)
  double skin_user_ = -1.0, skin_ = 0.0;
  static constexpr double SKIN_DEFAULT = 0.5;
  class FixBloodlbNP *npfix_;

  class BloodlbSurface *surf_;    // the triangles, their search, the forces on their vertices

  // this rank's share of the outputs, reduced on demand
  double energy_, reduced_energy_, stats_[9], reduced_[9];
  struct Contact {
    tagint cell;
    bloodlb::morse::Closest c;
    int v[3];
  };
  std::vector<Contact> best_;    // per NP: the closest triangle of each cell in range
  double dmin_run_;    // this rank's smallest contact distance since setup
  bool energy_reduced_, stats_reduced_;
  double kappa_;    // dt * largest NP mobility * U''(r0), global
  bool close_warned_, inside_warned_;

  void check_inside();
  void compute(int vflag, bool minimize);
};

}    // namespace LAMMPS_NS

#endif
#endif
