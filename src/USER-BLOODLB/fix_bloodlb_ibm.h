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
#include <vector>

namespace LAMMPS_NS {

class FixBloodlbIBM : public Fix {
 public:
  FixBloodlbIBM(class LAMMPS *, int, char **);
  ~FixBloodlbIBM() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;

  // keyword every K > 1: the held force per vertex, carried with the atoms and in restarts
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

  // The fix bloodlb/ibm with every K > 1 if there is one (else nullptr): the package's membrane
  // force styles ask it in their init whether they may skip a step (one place for the schedule).
  static const FixBloodlbIBM *holder(class LAMMPS *);
  // true on the steps of a run whose membrane forces are held: not computed, the last ones spread
  bool held_step() const;
  int every() const { return every_; }

 private:
  std::string fluid_id_;
  class FixBloodlbFluid *fluid_;
  double maxmove_;    // largest displacement per step, in lattice spacings
  bloodlb::coupling::Kernel kernel_ = bloodlb::coupling::Kernel::TRILINEAR;
  // keyword drag: 0 none (the vertices move with the fluid), > 0 one friction coefficient zeta,
  // < 0 auto (per vertex from its rest edge lengths); the vertex moves with u + f / zeta
  double drag_ = 0.0;
  std::vector<double> zeta_;
  void vertex_drag();
  int every_;          // membrane forces computed on the steps that are multiples of every_
  double **held_;      // per local atom (every_ > 1): the force of the last such step
  int have_held_;      // held_ holds a sample (taken in a run, or read from a restart)
  void check_integrators() const;
  void check_vertices(double **f);    // ends the run with an error on every rank if a vertex is unsound
  // per local vertex, filled by check_vertices and used by the move and the spreading
  std::vector<bloodlb::coupling::AxisStencil> stencil_;
  std::vector<double> u_;    // interpolated fluid velocity, 3 per vertex
  std::vector<unsigned char> inside_;    // stencil_ within the field (check_vertices)
};

}    // namespace LAMMPS_NS

#endif
#endif
