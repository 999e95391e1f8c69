"""Inputs with fix bloodlb/np that used to give wrong physics or hang now stop with one ERROR:
fix deform without 'remap v' (remap x advected the particles a second time: twice the shear), a
sub-domain thinner than the velocity halo on one rank of two (the check ran on that rank only and
the job hung), a per-atom radius of 0 (NaN positions). Every run has a timeout, so a hang fails
the test instead of blocking the suite. The order of fix bloodlb/np and the fluid does not matter."""
import os
import subprocess

from lbtest import HEADER, Checks, box, parse_args, run_lammps, thermo  # noqa: E402

a = parse_args()
ck = Checks()
FL = "fix fl all bloodlb/fluid dx 1.0 tau 1.0 init couette\n"
NP = "fix np all bloodlb/np fluid fl temp 1e-4 seed 5 radius 0.2\n"
BOX = HEADER + box(4, 8, 4) + "create_atoms 1 random 20 5 NULL\ntimestep 1.0\n"


def error(script, name, expect, np_=1):
    """As Checks.error, with a timeout: the run must fail, its first ERROR line contain `expect`."""
    try:
        out = run_lammps(a.lmp, a.workdir, script, name, np_=np_, expect_fail=True, timeout=60)
    except subprocess.TimeoutExpired:
        ck.check(False, f"{name}: no ERROR within 60 s (hang)")
        return
    err = [line for line in out.splitlines() if line.startswith("ERROR")]
    ck.check(bool(err) and expect in err[0], f"{name}: {err[0] if err else 'no ERROR line: ' + out[-300:]!r}")


# remap: x and none refused, naming remap v; a deform fix of another group does not matter
for remap in ("x", "none"):
    error(BOX + FL + f"fix d all deform 1 xy erate 1e-3 remap {remap}\n" + NP + "run 1\n", f"remap_{remap}",
          "Fix bloodlb/np moves its atoms with the fluid, which already carries them with the shear: fix d (deform) "
          "must use 'remap v'")
out = run_lammps(a.lmp, a.workdir, BOX + "group none empty\n" + FL + "fix d none deform 1 xy erate 1e-3 remap x\n"
                 + NP + "run 1\n", "remap_x_other_group", timeout=60)
ck.check("ERROR" not in out, "remap_x_other_group: remap x of a group with none of the particles is accepted")

# thin sub-domain: 3 nodes over 2 ranks along y leave one rank 1 layer, the velocity halo needs 2
thin = HEADER + "processors 1 2 1\n" + box(4, 3, 4) + "create_atoms 1 random 20 5 NULL\ntimestep 1.0\n" + FL + NP
error(thin + "run 1\n", "thin_y", "needs at least 2 fluid layers per rank along y and z", np_=2)
thin_z = thin.replace("processors 1 2 1", "processors 1 1 2").replace(box(4, 3, 4), box(4, 8, 3))
error(thin_z + "run 1\n", "thin_z", "the ranks at grid coordinate", np_=2)

# per-atom radius 0 (atom_style sphere, diameter 0 for atom 7), found on whichever rank holds it
sphere = (HEADER.replace("atomic", "sphere") + "PROCS" + box(4, 8, 4).replace("mass 1 1.0\n", "")
          + "create_atoms 1 random 20 5 NULL\nset group all diameter 0.4\nset atom 7 diameter 0.0\ntimestep 1.0\n"
          + FL + NP.replace("radius 0.2", "radius atom"))
for np_, procs in ((1, ""), (2, "processors 1 2 1\n")):
    error(sphere.replace("PROCS", procs) + "run 1\n", f"radius_zero_np{np_}", "atom 7 has radius 0", np_=np_)
sphere = sphere.replace("PROCS", "")
out = run_lammps(a.lmp, a.workdir, sphere.replace("set atom 7 diameter 0.0\n", "") + "run 1\n", "radius_ok",
                 timeout=60)
ck.check("ERROR" not in out, "radius_ok: positive per-atom radii are accepted")

# order: fix bloodlb/np before the fluid gives the same trajectory as after it
track = "compute c all reduce ave x y z\nthermo_style custom step c_c[1] c_c[2] c_c[3]\nthermo 5\nrun 20\n"
deform = "fix d all deform 1 xy erate 1e-3 remap v\n"
after = run_lammps(a.lmp, a.workdir, BOX + FL + deform + NP + track, "np_after", timeout=60)
before = run_lammps(a.lmp, a.workdir, BOX + NP + FL + deform + track, "np_before", timeout=60)
ta, tb = thermo(after)[0], thermo(before)[0]
same = all((ta[k] == tb[k]).all() for k in ("c_c[1]", "c_c[2]", "c_c[3]"))
ck.check(same and ta["c_c[1]"][-1] != ta["c_c[1]"][0],
         "fix bloodlb/np before the fluid: the same mean positions to the last bit as after it")
ck.finish()
