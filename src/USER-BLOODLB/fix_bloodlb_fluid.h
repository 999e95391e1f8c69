/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: D3Q19 lattice-Boltzmann fluid embedded in LAMMPS, with Lees-Edwards shear.
   See doc/fix_bloodlb_fluid.rst.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(bloodlb/fluid,FixBloodlbFluid);
// clang-format on
#else

#ifndef LMP_FIX_BLOODLB_FLUID_H
#define LMP_FIX_BLOODLB_FLUID_H

#include "fix.h"

#include "bloodlb_grid.h"
#include "units.h"

#include <memory>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixBloodlbFluid : public Fix {
 public:
  FixBloodlbFluid(class LAMMPS *, int, char **);
  ~FixBloodlbFluid() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void pre_exchange() override;
  void post_force(int) override;
  void end_of_step() override;
  void reset_dt() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double memory_usage() override;

  // for coupling fixes and tests: the lattice and how it maps onto the box
  bloodlb::DistributedLattice &grid() { return *grid_; }
  const bloodlb::LatticeUnits &units() const { return lu_; }
  double viscosity() const { return mu_; }
  double relaxation_time() const { return tau_; }
  // A coupled fix asks (in its init) for the fluid velocity at points: the fix then keeps a
  // velocity field with `halo` layers beyond its sub-domain, refreshed after every step.
  // Needs one rank along x (processors 1 * *); fails with an error otherwise.
  void request_velocity_field(int halo, const char *who);
  // Fluid velocity (velocity units) at a point of this rank's sub-domain, trilinear in the
  // nodes, valid for the current state; false if x lies beyond the field's halo.
  bool velocity_at(const double *x, double *u) const;
  // Two-way coupling: a coupled fix asks (in its init, after request_velocity_field) to push
  // the fluid, then adds point forces (force units) at points of its sub-domain during the step
  // (before end_of_step). They are spread with the trilinear weights of velocity_at, summed
  // over ranks and images, and act on the fluid in this step's collision.
  void request_force_field(const char *who);
  bool spread_force(const double *x, const double *f);
  // Viscosity contrast (fix bloodlb/contrast): phase, one byte per node in the lattice layout
  // (Lattice::idx), 1 inside a cell, relaxes with tau_in = 1/2 + lambda (tau - 1/2); the owner
  // keeps it current, sets it in its setup (init() turns it off) and keeps it alive during the
  // run. Also adds an 'interior' field to the .vti files.
  void set_contrast(const unsigned char *phase, double lambda);
  double contrast_lambda() const { return forcing_.phase ? lambda_ : 1.0; }
  // A fix that moves atoms of its group with the fluid calls this in its init: fix deform must
  // then remap velocities, not positions, for any of them (error otherwise).
  void require_velocity_remap(int groupbit, const char *who) const;

 private:
  // user parameters
  double dx_, rho0_, mu_, tau_;
  bool tau_given_;
  double body_force_[3];    // force per volume
  enum class Init { REST, COUETTE, WAVE, RANDOM } init_style_;
  double init_amp_, init_density_amp_;
  int init_n_;
  int init_seed_;
  int vtk_every_;
  std::string vtk_prefix_;
  double mach_warn_;
  double lambda_ = 1.0;    // viscosity ratio inside cells (set_contrast)

  // state
  bloodlb::LatticeUnits lu_;
  std::unique_ptr<bloodlb::DistributedLattice> grid_;
  bloodlb::Forcing forcing_;
  int N_[3];
  double boxlen_[3];
  double h_[3];             // L/N per axis: positions to nodes (dx_ = h_[0])
  double state_dt_ = 0.0;   // timestep the populations are in lattice units of
  bool initialised_;
  bool mach_warned_;
  double tilt_now_;         // box tilt xy at the start of the current step
  double offset_used_;      // LE offset of the last step (distance units, in [0,Lx))
  double mach_max_;         // of the last step
  bigint stats_step_;
  double stats_[8];
  double step_seconds_;
  bigint step_count_;

  void parse(int narg, char **arg);
  void node_position(long long gidx, int g[3], double x[3]) const;
  void warn_mach();
  void set_decomposition();
  void set_tau();
  void check_box() const;
  void check_timestep() const;
  void check_other_fixes() const;
  void apply_initial_field();
  double shear_velocity() const;    // velocity jump between y images (distance/time)
  void lb_step();
  void field_moments(std::vector<double> &out) const;    // rho, ux, uy, uz per node (physical)
  void compute_stats();
  void write_vtk();
  int field_halo_;
  bloodlb::AlignedVector ufield_;    // 64-byte rows: the sweep can stream into it
  // from_sweep: the last sweep wrote the interior (velocity_output()), only the halos remain
  void update_velocity_field(double tilt, bool from_sweep = false);
  const bloodlb::VelocityOut *velocity_output();    // for the sweep; nullptr without a field
  bloodlb::VelocityOut vout_;
  double field_tilt_ = 0.0;          // tilt the velocity field (and so the spreading) refers to
  bool force_field_ = false;
  std::vector<double> ffield_;       // spread point forces, velocity-field layout (force units)
  bloodlb::AlignedArray nodeforce_;  // the same, reduced, as lattice-layout force density
  bool weights(const double *x, int idx[8], double w[8]) const;
  void apply_force_field();
  double node_force(int d, std::size_t id) const;    // uniform + per-node, lattice units
  void report_bad_node();    // ends the run with an error
};

}    // namespace LAMMPS_NS

#endif
#endif
