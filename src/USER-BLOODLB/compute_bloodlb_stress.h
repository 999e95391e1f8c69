/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: compute bloodlb/stress -- the particle stress of the cells in its group, the sum of
   their membrane stresslets over the box volume, -sum_i (x_i - c_cell) f_i / V, and with
   'fluid <fix-ID>' the fluid's mean viscous stress with each node's own viscosity, for the
   suspension's shear stress and relative viscosity. doc/compute_bloodlb_stress.rst.
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS
// clang-format off
ComputeStyle(bloodlb/stress,ComputeBloodlbStress);
// clang-format on
#else

#ifndef LMP_COMPUTE_BLOODLB_STRESS_H
#define LMP_COMPUTE_BLOODLB_STRESS_H

#include "compute.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class ComputeBloodlbStress : public Compute {
 public:
  ComputeBloodlbStress(class LAMMPS *, int, char **);
  ~ComputeBloodlbStress() override;
  void init() override;
  void compute_vector() override;

 private:
  int ncell_;                    // molecule IDs 1..ncell_
  std::string fluid_id_;         // empty: the particle stress alone
  class FixBloodlbFluid *fluid_;
  std::vector<double> loc_, sum_;    // per cell: n, sum x (3), sum f (3), sum x f (9)
};

}    // namespace LAMMPS_NS

#endif
#endif
