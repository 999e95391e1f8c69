/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: overdamped Brownian nanoparticles advected by fix bloodlb/fluid.
   See doc/fix_bloodlb_np.rst.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(bloodlb/np,FixBloodlbNP);
// clang-format on
#else

#ifndef LMP_FIX_BLOODLB_NP_H
#define LMP_FIX_BLOODLB_NP_H

#include "fix.h"

#include "bloodlb_halo_field.h"
#include "coupling.h"

#include <string>

namespace LAMMPS_NS {

class FixBloodlbNP : public Fix, public bloodlb::FieldPoints {
 public:
  FixBloodlbNP(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void initial_integrate(int) override;
  // the stencils of this fix's atoms, where they will read the fluid velocity next
  void need_points(const void *fluid, bloodlb::HaloField &field) override;

  // g of 1/zeta_eff = 1/zeta + 1/(g eta dx) in use (two-way), for output and tests
  double friction_g() const { return g_used_; }
  double compute_scalar() override { return g_used_; }
  // bare mobility 1/zeta_b of local atom i: the displacement per unit force and time of one step
  // (fix bloodlb/morse builds its implicit step on it). Valid after init().
  double mobility(int i) const;

 private:
  std::string fluid_id_;
  class FixBloodlbFluid *fluid_;
  double temperature_;
  int seed_;
  double radius_;    // > 0: one radius for all; 0: per-atom radius from atom_style sphere
  bool two_way_;
  double friction_g_;    // given g (two-way); 0: no correction; < 0: measure for the fluid's tau
  double g_used_;
  double g_tau_;         // tau g_auto_ was measured for
  double g_auto_ = 0.0;
  bloodlb::coupling::Kernel kernel_ = bloodlb::coupling::Kernel::TRILINEAR;
  bool step_warned_;
  double bare_mobility(double zeta) const;
};

}    // namespace LAMMPS_NS

#endif
#endif
