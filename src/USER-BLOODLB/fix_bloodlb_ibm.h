/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: immersed-boundary coupling of membrane vertices to fix bloodlb/fluid.
   See doc/fix_bloodlb_ibm.rst.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(bloodlb/ibm,FixBloodlbIBM);
// clang-format on
#else

#ifndef LMP_FIX_BLOODLB_IBM_H
#define LMP_FIX_BLOODLB_IBM_H

#include "fix.h"

#include "coupling.h"

#include <string>

namespace LAMMPS_NS {

class FixBloodlbIBM : public Fix {
 public:
  FixBloodlbIBM(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void initial_integrate(int) override;

 private:
  std::string fluid_id_;
  class FixBloodlbFluid *fluid_;
  double maxmove_;    // largest displacement per step, in lattice spacings
  bloodlb::coupling::Kernel kernel_ = bloodlb::coupling::Kernel::TRILINEAR;
  void check_integrators() const;
  void check_vertices();    // ends the run with an error on every rank if a vertex is unsound
};

}    // namespace LAMMPS_NS

#endif
#endif
