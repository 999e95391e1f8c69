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
#include "bloodlb_halo_field.h"
#include "force_chunks.h"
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
  void post_integrate() override;
  void pre_exchange() override;
  void pre_neighbor() override;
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
  // velocity field with `halo` layers beyond its sub-domain (the most any coupled fix asked
  // for), refreshed after every step, on any processor grid (error if a rank has fewer nodes
  // than halo layers along some direction).
  // `points`: the fix reads the field only at its points' stencils (bloodlb::FieldPoints), and
  // when every fix that asked is such, the halo is filled only where they need it.
  void request_velocity_field(int halo, const char *who, bool points = false);
  // Two-way coupling: a coupled fix asks (in its init, after request_velocity_field) to push
  // the fluid, then spreads point forces (force units) into force_field() during the step
  // (before end_of_step). They are summed over ranks and images and act on the fluid in this
  // step's collision.
  void request_force_field(const char *who);
  // The box tilt xy at t + dt, the end of the current step (during a step; fix deform sets the
  // box to it in end_of_step): the tilt the positions of t + dt are wrapped with.
  double tilt_next() const;
  // The fields, valid from setup on: the velocity (velocity units) of the current state, and
  // the force field of this step. Points map onto them with node_coords.
  const bloodlb::HaloField &velocity_field() const { return *ufield_; }
  bloodlb::HaloField &force_field() { return *ffield_; }
  // local node coordinates of a position: node (i,j,k) of this rank's block at s = (i,j,k)
  void node_coords(const double *x, double s[3]) const;
  // Viscosity contrast (fix bloodlb/contrast): phase, one byte per node in the lattice layout
  // (Lattice::idx), 1 inside a cell, relaxes with tau_in = 1/2 + lambda (tau - 1/2); the owner
  // keeps it current, sets it in its setup (init() turns it off) and keeps it alive during the
  // run. Also adds an 'interior' field to the .vti files.
  void set_contrast(const unsigned char *phase, double lambda);
  double contrast_lambda() const { return forcing_.phase ? lambda_ : 1.0; }
  // The fluid's viscous stress averaged over the lattice (stress units; xx yy zz xy xz yz), each
  // node with its own viscosity (core/stress.h), for compute bloodlb/stress. A compute asks in
  // its init, by ID (computes are initialised before fixes and may be deleted between runs: the
  // fluid looks them up in its setup); on the steps LAMMPS has scheduled it for (its matchstep, as for pressure computes)
  // the fluid evaluates it in that step's collision, with that step's forces; on any other step
  // viscous_stress() evaluates it from the stored state and the last step's forces. Collective.
  void request_stress(const char *compute_id);
  void viscous_stress(double mean[6]);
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
  class FixDeform *deform_ = nullptr;    // the fix deform shearing the box, if any
  bool tilt_advanced_ = false;    // post_integrate set the box tilt to xy(t + dt) this step
  double offset_used_;      // LE offset of the last step (distance units, in [0,Lx))
  double mach_max_;         // of the last step
  bigint stats_step_;
  double stats_[9];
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
  bloodlb::Precision precision_ = bloodlb::Precision::FP64;    // population storage
  std::unique_ptr<bloodlb::HaloField> ufield_;    // velocity of the current state
  // from_sweep: the last sweep wrote the interior (velocity_output()), only the halos remain
  void update_velocity_field(double tilt, bool from_sweep = false);
  const bloodlb::VelocityOut *velocity_output();    // for the sweep; nullptr without a field
  bloodlb::VelocityOut vout_;
  // the sweep writes no velocity when the points need at most 1/SPARSE_VELOCITY_COST of the
  // owned nodes: what one node computed afterwards (its 19 population lines, cold after the
  // sweep) costs against one written by the sweep (doc/benchmarks.rst)
  static constexpr double SPARSE_VELOCITY_COST = 100.0;
  // keyword velocity: auto by that rule, or always the sweep, or always at the points
  enum class VelocityMode { AUTO, SWEEP, POINTS } velocity_mode_ = VelocityMode::AUTO;
  bool vout_sparse_ = false;        // this step's sweep writes no velocity
  long long needed_nodes_ = 0;      // owned nodes the points needed after the last step
  long long points_made_ = 0;       // of them, made after the sweep (0: the sweep wrote them)
  std::vector<int> runs_;
  void velocity_from_state(const std::vector<int> &runs);
  double field_tilt_ = 0.0;          // tilt the velocity field (and so the spreading) refers to
  bool force_field_ = false;
  bool whole_field_ = false;    // a fix reads the velocity field anywhere: fill the whole halo
  std::unique_ptr<bloodlb::HaloField> ffield_;    // spread point forces (force units)
  // the same, reduced over ranks and images, as the sweep's force density (lattice units), held
  // only in the x chunks the spread forces reached
  bloodlb::ChunkedForce nodeforce_;
  void apply_force_field();
  double node_force(int d, int i, int j, int k) const;    // uniform + per-node, lattice units
  void report_bad_node();    // ends the run with an error
  std::vector<std::string> stress_ids_;           // computes that read viscous_stress()
  std::vector<class Compute *> stress_clients_;    // the same, found in setup
  bigint stress_step_ = -1;    // step whose collision stress_sum_ is of
  double stress_sum_[6];       // this rank's sum over its nodes, lattice units
};

}    // namespace LAMMPS_NS

#endif
#endif
