/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: bond_style wlc/pow -- worm-like chain plus power-law repulsion of a spectrin link
   (Fedosov 2010), parameters mapped from the membrane shear modulus. doc/bond_wlc_pow.rst.
------------------------------------------------------------------------- */

#ifdef BOND_CLASS
// clang-format off
BondStyle(wlc/pow,BondWlcPow);
// clang-format on
#else

#ifndef LMP_BOND_WLC_POW_H
#define LMP_BOND_WLC_POW_H

#include "bond.h"

#include "membrane.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class BondWlcPow : public Bond {
 public:
  BondWlcPow(class LAMMPS *);
  ~BondWlcPow() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, double, int, int, double &) override;
  void *extract(const char *, int &) override;

  // the mapped parameters of a type (valid after the first compute of a run)
  const bloodlb::membrane::MembraneParams &params(int type) const { return params_[type]; }

 protected:
  // user inputs per type
  double *mu0, *kbt, *xratio, *mexp, *l0fix;    // l0fix = 0: rest length from x0
  std::vector<bloodlb::membrane::MembraneParams> params_;
  bool stale_;    // per-type mean rest lengths (and so the mapping) to be recomputed
  // each bond-list entry's parameters (its own rest length from x0), rebuilt with the list
  std::vector<bloodlb::membrane::WlcPow> bonds_;
  bigint bonds_build_;    // neighbor->ncalls of the list bonds_ was made for
  const class FixBloodlbIBM *hold_ = nullptr;    // fix bloodlb/ibm every K: skip the held steps

  void allocate();
  void update_mapping();
  double rest_length(int type, int i, int j) const;
  bloodlb::membrane::WlcPow bond_of(int type, int i, int j) const;
  void cache_bonds();
  // the ERROR text of a bond out of range (l <= 0 or l >= l_max)
  std::string range_error(const bloodlb::membrane::WlcPow &, double r, int i, int j, int type) const;
};

}    // namespace LAMMPS_NS

#endif
#endif
