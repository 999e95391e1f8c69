/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: fix bloodlb/contrast -- viscosity contrast between the cells' interior and the
   plasma: keeps the inside/outside indicator (core/indicator.h) of the cells' meshes current
   and hands fix bloodlb/fluid one phase byte per node. See doc/fix_bloodlb_contrast.rst.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(bloodlb/contrast,FixBloodlbContrast);
// clang-format on
#else

#ifndef LMP_FIX_BLOODLB_CONTRAST_H
#define LMP_FIX_BLOODLB_CONTRAST_H

#include "fix.h"

#include <memory>
#include <string>
#include <vector>

namespace bloodlb {
class Indicator;
}

namespace LAMMPS_NS {

class FixBloodlbContrast : public Fix {
 public:
  FixBloodlbContrast(class LAMMPS *, int, char **);
  ~FixBloodlbContrast() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_vector(int) override;
  double memory_usage() override;

 private:
  std::string fluid_id_;
  class FixBloodlbFluid *fluid_;
  double lambda_;
  int every_, check_every_;
  bigint leak_step_;    // debug_leak: flag one outside node at this step (-1: never)

  std::unique_ptr<bloodlb::Indicator> ind_, fresh_;    // fresh_: the from-scratch check
  std::vector<unsigned char> phase_;
  std::vector<int> tri_;         // 3 vertex indices (atom ID - 1) per triangle
  std::vector<int> tri_cell_;    // molecule ID of each triangle
  std::vector<int> cells_;       // molecule IDs with triangles, ascending
  std::vector<double> x_;        // unwrapped positions by atom ID - 1
  std::vector<double> sendbuf_, recvbuf_;
  std::vector<int> counts_, displs_;
  tagint nvert_;
  double vec_[3];    // flagged nodes, worst relative volume error of the last check, checks

  void build_mesh();
  void gather_positions(double tilt);
  void refresh(double tilt, bool scratch);
  void check();
  void fail_from_core(const char *what);
};

}    // namespace LAMMPS_NS

#endif
#endif
