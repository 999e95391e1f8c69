/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: compute bloodlb/cell -- per-cell observables of the membranes in its group, one
   row per molecule ID: centre, centre velocity, rotation rate, equivalent ellipsoid, Taylor
   deformation and inclination in the shear plane, area, volume. doc/compute_bloodlb_cell.rst.
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS
// clang-format off
ComputeStyle(bloodlb/cell,ComputeBloodlbCell);
// clang-format on
#else

#ifndef LMP_COMPUTE_BLOODLB_CELL_H
#define LMP_COMPUTE_BLOODLB_CELL_H

#include "compute.h"

#include "cell_shape.h"

#include <vector>

namespace LAMMPS_NS {

class ComputeBloodlbCell : public Compute {
 public:
  ComputeBloodlbCell(class LAMMPS *, int, char **);
  ~ComputeBloodlbCell() override;
  void init() override;
  void compute_array() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  double memory_usage() override;

  // atom i's velocity consistent with its unwrapped position: fix deform remap v shifts v by
  // the box's rate of change when an atom crosses a boundary, so each image flag carries that
  // shift (also used by dump bloodlb/vtp)
  static void unwrapped_velocity(class LAMMPS *lmp, int i, double u[3]);

  enum { NCOLUMNS = 19 };

 private:
  int ncell_;                              // rows: molecule IDs 1..ncell_
  bloodlb::cell_shape::ShapeFrom from_;
  std::vector<double> xu_, vu_;            // per owned atom, unwrapped (3 each)
  std::vector<double> xg_;                 // per owned + ghost atom: x with ghosts' images
                                           // shifted by the current box (3 each)
  std::vector<double> centre_loc_, centre_;    // per cell: mass, m x (3), m v (3)
  std::vector<bloodlb::cell_shape::Moments> mom_loc_, mom_;

};

}    // namespace LAMMPS_NS

#endif
#endif
