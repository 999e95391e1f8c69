/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: dump bloodlb/vtp -- the membranes of the group as VTK PolyData, one .vtp file per
   dump step (points unwrapped, triangles from the angles, per-point force, velocity, cell and
   atom ID) and a .pvd collection of them. doc/dump_bloodlb_vtp.rst.
------------------------------------------------------------------------- */

#ifdef DUMP_CLASS
// clang-format off
DumpStyle(bloodlb/vtp,DumpBloodlbVtp);
// clang-format on
#else

#ifndef LMP_DUMP_BLOODLB_VTP_H
#define LMP_DUMP_BLOODLB_VTP_H

#include "dump.h"

#include <string>
#include <utility>
#include <vector>

namespace LAMMPS_NS {

class DumpBloodlbVtp : public Dump {
 public:
  DumpBloodlbVtp(class LAMMPS *, int, char **);
  // gathers points and triangles to rank 0 itself: the whole file needs every point before the
  // triangles can refer to them, which Dump's per-rank chunks do not give
  void write() override;

 protected:
  void init_style() override;
  // Dump's per-chunk hooks, unused because write() is replaced
  void write_header(bigint) override {}
  void pack(tagint *) override {}
  void write_data(int, double *) override {}

 private:
  bool binary_;
  bool pvd_;
  std::string pvd_name_;
  std::vector<std::pair<double, std::string>> series_;    // (time, file) for the .pvd
  std::vector<double> pts_;                               // per point: id cell x(3) v(3) f(3)
  std::vector<tagint> tris_;                              // per triangle: 3 atom IDs

  std::string step_filename() const;
  void write_file(const std::string &name, const std::vector<double> &pts,
                  const std::vector<tagint> &tris, double time);
  void write_pvd();
};

}    // namespace LAMMPS_NS

#endif
#endif
