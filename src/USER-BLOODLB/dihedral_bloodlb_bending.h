/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: dihedral_style bloodlb/bending -- membrane bending over each edge shared by two
   triangles, U = k_b [1 - cos(theta - theta0)] (or the tangent law, core/membrane.h),
   k_b = 2 k_c / sqrt(3), theta0 the edge's own rest angle. doc/dihedral_bloodlb_bending.rst.
------------------------------------------------------------------------- */

#ifdef DIHEDRAL_CLASS
// clang-format off
DihedralStyle(bloodlb/bending,DihedralBloodlbBending);
// clang-format on
#else

#ifndef LMP_DIHEDRAL_BLOODLB_BENDING_H
#define LMP_DIHEDRAL_BLOODLB_BENDING_H

#include "dihedral.h"

#include <vector>

namespace LAMMPS_NS {

class DihedralBloodlbBending : public Dihedral {
 public:
  DihedralBloodlbBending(class LAMMPS *);
  ~DihedralBloodlbBending() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;

 protected:
  double *kc, *kb, *theta0fix;    // theta0fix in radians
  int *theta0set;    // REFERENCE: each edge's rest angle from x0; GIVEN: theta0fix;
                     // SPHERE: Fedosov's uniform angle for the cells' vertex count (init_style)
  enum { REFERENCE = 0, GIVEN = 1, SPHERE = 2 };
  int *law;    // bloodlb::membrane::BendingLaw of each type (keyword law)
  // cos and sin of each dihedral-list entry's theta0, rebuilt with the list (and at every init)
  std::vector<double> cs0_;
  bigint cs0_build_;    // neighbor->ncalls of the list cs0_ was made for
  const class FixBloodlbIBM *hold_ = nullptr;    // fix bloodlb/ibm every K: skip the held steps

  void allocate();
  int cell_vertices(int type);
};

}    // namespace LAMMPS_NS

#endif
#endif
