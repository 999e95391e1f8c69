/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: angle_style bloodlb/area -- local area constraint of each membrane triangle,
   U = k_d (A - A0)^2 / (2 A0) with A0 the triangle's own rest area. doc/angle_bloodlb_area.rst.
------------------------------------------------------------------------- */

#ifdef ANGLE_CLASS
// clang-format off
AngleStyle(bloodlb/area,AngleBloodlbArea);
// clang-format on
#else

#ifndef LMP_ANGLE_BLOODLB_AREA_H
#define LMP_ANGLE_BLOODLB_AREA_H

#include "angle.h"

#include <vector>

namespace LAMMPS_NS {

class AngleBloodlbArea : public Angle {
 public:
  AngleBloodlbArea(class LAMMPS *);
  ~AngleBloodlbArea() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_angle(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, int, int, int) override;

  // fix bloodlb/cell fused yes evaluates this style's term in its own pass over the triangles
  // (one normal and area per triangle for the local and global terms): set at each of its
  // init(), after this style's init_style() has cleared it; this style then adds nothing
  void set_fused(const class Fix *by) { fused_ = by; }
  double kd_of(int type) const { return kd[type]; }
  double rest_area(int type, int i1, int i2, int i3) const;

 protected:
  double *kd, *a0fix;    // a0fix = 0: rest area from the reference positions x0
  // each angle-list entry's rest area, rebuilt with the list (and at every init)
  std::vector<double> a0_;
  bigint a0_build_;    // neighbor->ncalls of the list a0_ was made for
  const class FixBloodlbIBM *hold_ = nullptr;    // fix bloodlb/ibm every K: skip the held steps

  const class Fix *fused_ = nullptr;

  void allocate();
};

}    // namespace LAMMPS_NS

#endif
#endif
