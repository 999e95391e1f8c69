/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: fix bloodlb/cell -- global area and volume constraints of each red blood cell
   (one cell = one molecule ID), U = k_a (A - A0)^2 / (2 A0) + k_v (V - V0)^2 / (2 V0), with
   A0, V0 from the cell's reference positions x0. doc/fix_bloodlb_cell.rst.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(bloodlb/cell,FixBloodlbCell);
// clang-format on
#else

#ifndef LMP_FIX_BLOODLB_CELL_H
#define LMP_FIX_BLOODLB_CELL_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixBloodlbCell : public Fix {
 public:
  FixBloodlbCell(class LAMMPS *, int, char **);
  ~FixBloodlbCell() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void min_setup(int) override;
  void post_force(int) override;
  void min_post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

 private:
  double ka_, kv_;
  int ncell_;                        // largest molecule ID in the group (cells 1..ncell_)
  std::vector<double> A0_, V0_;      // per cell, from x0
  std::vector<double> A_, V_;        // per cell, current
  bool ref_stale_;
  double energy_, vec_[9];
  double **fcell_;                   // per owned+ghost atom, reverse-communicated
  int nmax_;
  int check_every_;                  // instability checks every this many steps (0: none)
  double vlimit_;                    // largest |V/V0 - 1| allowed (0: no limit)
  const class FixBloodlbIBM *hold_ = nullptr;    // fix bloodlb/ibm every K: skip the held steps

  struct Tri {
    int a, b, c;    // local indices (closest images to b, the owner) in the angle's order
    int cell;
  };
  std::vector<Tri> tris_;
  bigint tris_build_;          // neighbor->ncalls of the atom indices tris_ holds
  std::vector<double> pos_;    // per triangle its 3 vertices relative to the centroid, this step
  std::vector<double> xu_;     // per owned atom its unwrapped position, this step

  // fused yes: angle_style bloodlb/area's local area term in this fix's triangle pass
  bool fused_;
  class AngleBloodlbArea *angle_;
  std::vector<double> la_;     // per triangle (fused): k_d and A0 of its angle
  double elocal_;              // the local area energy (fused), this rank's triangles

  void gather_triangles();
  void centroids(double **pos, bool unwrap, std::vector<double> &c);
  void triangle_positions(const Tri &t, double **pos, const double *ub, const double *c, double p[3][3]);
  void compute_references();
  void check_cells();
};

}    // namespace LAMMPS_NS

#endif
#endif
