"""Inputs that used to give wrong physics without a word now stop with an ERROR that says why:
a timestep changed after the fluid state was made, fix deform every N > 1 steps or defined before
the fluid, balance after the fluid; and a box length a whole number of spacings only to the digits
typed is accepted, with dx snapped to L/N."""
import subprocess

from lbtest import HEADER, Checks, box, parse_args, run_lammps, thermo

a = parse_args()
ck = Checks()
FIX = "fix fl all bloodlb/fluid dx 1.0 viscosity 0.1 init wave 0.01 1\n"
BOX = HEADER + box(4, 8, 4) + "timestep 1.0\n" + FIX + "thermo_style custom step f_fl[5]\nthermo 10\n"

# timestep: the same dt again between runs is fine and the kinetic energy continues; a new dt stops
out = run_lammps(a.lmp, a.workdir, BOX + "run 20\ntimestep 1.0\nrun 0\n", "dt_same")
t = thermo(out)
ck.check(len(t) == 2 and t[1]["f_fl[5]"][0] == t[0]["f_fl[5]"][-1] and t[0]["f_fl[5]"][-1] > 0,
         "dt_same: the kinetic energy is unchanged across 'timestep' with the same value")
ck.error(a.lmp, a.workdir, BOX + "run 20\ntimestep 0.5\nrun 0\n", "dt_halved",
         "the timestep changed from 1 to 0.5 after fix fl made its fluid state")
ck.error(a.lmp, a.workdir, BOX.replace("viscosity 0.1", "tau 0.8") + "run 20\ntimestep 2.0\nrun 0\n", "dt_tau",
         "and the viscosity (tau given) with it")
# before the first run the state does not exist yet: the new dt sets tau (the viscosity stays)
out = run_lammps(a.lmp, a.workdir, BOX + "timestep 0.5\nrun 0\n", "dt_before_run")
ck.check("ERROR" not in out, "dt_before_run: a timestep set before the first run is accepted")
# and the run is the one with that timestep from the start, to the last bit
ref = run_lammps(a.lmp, a.workdir, BOX.replace("timestep 1.0", "timestep 0.5") + "run 40\n", "dt_from_start")
out = run_lammps(a.lmp, a.workdir, BOX + "timestep 0.5\nrun 40\n", "dt_before_run_40")
e0, e1 = thermo(ref)[0]["f_fl[5]"], thermo(out)[0]["f_fl[5]"]
ck.check(len(e0) == 5 and (e0 == e1).all() and e0[-1] < e0[0],
         f"dt_before_run: kinetic energy equals that of a run at dt = 0.5 from the start ({e1[-1]:.6g})")

# fix dt/reset changes dt during the run: the same error, from the fluid's reset_dt
ck.error(a.lmp, a.workdir, HEADER + box(4, 8, 4) + "create_atoms 1 random 10 3 NULL\nvelocity all create 1.0 5\n"
         "timestep 1.0\nfix nve all nve\n" + FIX + "fix dtr all dt/reset 1 NULL NULL 0.01 units box\nrun 5\n",
         "dt_reset", "the timestep changed from")

# fix deform: every step, and after the fluid
ck.error(a.lmp, a.workdir, BOX + "fix d all deform 5 xy erate 1e-3 remap v\nrun 1\n", "deform_every_5",
         "fix d (deform) changes the box every 5 steps; the Lees-Edwards images move every step: use N = 1")
ck.error(a.lmp, a.workdir, HEADER + box(4, 8, 4) + "timestep 1.0\nfix d all deform 1 xy erate 1e-3 remap v\n" + FIX
         + "run 1\n", "deform_first", "fix d (deform) is defined before fix fl (bloodlb/fluid); define the fluid first")

# balance: before the fluid it is fine, after it the lattice cannot follow (2 ranks along y, the
# atoms crowded into the lower quarter so that the cut moves)
ATOMS = ("region low block 0 4 0 2 0 4\ncreate_atoms 1 random 200 7 low\nprocessors 1 2 1\n")
BAL = "balance 1.0 shift y 10 1.0\n"
bal_box = HEADER + "processors 1 2 1\n" + box(4, 8, 4) + ATOMS.replace("processors 1 2 1\n", "") + "timestep 1.0\n"
out = run_lammps(a.lmp, a.workdir, bal_box + BAL + FIX + "run 2\n", "balance_before", np_=2)
ck.check("ERROR" not in out and "Loop time" in out, "balance_before: balance before the fluid is accepted")
ck.error(a.lmp, a.workdir, bal_box + FIX + BAL + "run 2\n", "balance_after",
         "the sub-domains along y have moved since fix fl was defined", np_=2)

# dx snaps: 42.666667 = 128 x 0.333333333333 to the digits typed (1e-6 spacing of 128 is 8.8e-9 of
# it); a box 1e-5 of itself off a whole number is still refused
snap = (HEADER + "region box prism 0 4.0000001 0 8 0 4 0 0 0\ncreate_box 1 box\nmass 1 1.0\ntimestep 1.0\n"
        "fix fl all bloodlb/fluid dx 1.0 tau 0.8\nrun 0\n")
out = run_lammps(a.lmp, a.workdir, snap, "dx_snap")
ck.check("ERROR" not in out, "dx_snap: a box length 2.5e-8 of itself off 4 spacings is accepted")
ck.error(a.lmp, a.workdir, snap.replace("4.0000001", "4.00004"), "dx_off",
         "box length along x (4.00004) is not a whole number of lattice spacings dx = 1")
try:
    out = run_lammps(a.lmp, a.workdir, "units micro\n" + "region box prism 0 42.666667 0 42.666667 0 26.666667 0 0 0\n"
                     "create_box 1 box\nmass 1 1.0\ntimestep 0.0154321\n"
                     "fix fl all bloodlb/fluid dx 0.333333333333 viscosity 1.2 density 1.0\n", "readme_box")
    ck.check("ERROR" not in out, "readme_box: the README's 42.666667 box with dx 0.333333333333 is accepted")
except (RuntimeError, subprocess.TimeoutExpired) as e:
    ck.check(False, f"readme_box: {e}")
ck.finish()
