"""Restart of a scene with cells: two capsules (examples/capsule_shear/capsule.py, 162 vertices,
radius 3 dx) in contact (fix bloodlb/contact, their surfaces 0.6 dx apart, within its range),
coupled to the Lees-Edwards fluid by fix bloodlb/ibm, with fix bloodlb/cell (volume term and
its checks), one of them across the periodic x boundary.

Not across the sheared y boundary: there the uninterrupted run computes the membrane forces of
each step with ghost images placed by the box tilt of the step before (fix deform tilts the
box at the end of a step, after the forces), while a restart's setup places them with the
current tilt, so the forces of the first step after the restart differ by the membrane's
response to a U dt shift of the images (U = gdot L_y); doc/cells_validation.rst has the
numbers. That is a lag of the uninterrupted run, not of the restart.

2N steps in one go, or N steps + write_restart + read_restart (fixes re-specified) + N steps,
on 1 rank and, for the second half, on 2 ranks (processors 1 2 1): the vertex positions at 2N
must equal the uninterrupted run's to 1e-12 of the radius, and the fluid momentum to 1e-12 of
M U (round-off: read_restart remaps the wrapped positions through the triclinic box's lamda
coordinates, and 2 ranks sum in another order; a state lost in the restart shows as 1e-5 and
more within 10 steps, as the case across the sheared boundary does). The contact force must
be active over the run (its energy nonzero), or the test would not cover it.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, "..", "..", "examples", "capsule_shear")))
import capsule  # noqa: E402
from bloodlb import dump_columns  # noqa: E402
from lbtest import Checks, run_lammps, thermo  # noqa: E402
from mbtest import parse_args  # noqa: E402

a = parse_args()
ck = Checks()
L, RAD, N = 16, 3.0, 150
p = capsule.parameters(RAD, 0.1, 2.0e-3 * RAD ** 2 / capsule.MU, level=2)
capsule.write_molecule(os.path.join(a.workdir, "capsule2.mol"), 2, RAD)
head = capsule.scene(p, L, 1.0).split("timestep")[0]
head = head.replace(f"create_atoms 0 single {L / 2} {L / 2} {L / 2} mol cap 1 remap yes units box",
                    f"create_atoms 0 single 1.5 5.0 8.0 mol cap 1 remap yes units box\n"
                    f"create_atoms 0 single 8.1 5.6 8.0 mol cap 2 remap yes units box")
head = head.replace("fix cell all bloodlb/cell", "fix cell all bloodlb/cell check 10 vlimit 0.05")
fixes = f"""fix fl all bloodlb/fluid dx 1.0 viscosity {capsule.MU!r} density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl
fix touch all bloodlb/contact strength 1e-3
fix_modify touch energy yes
fix shear all deform 1 xy erate {p['gdot']!r} remap v
thermo_style custom step f_fl[1] f_fl[2] f_fl[3] f_fl[4] f_touch
thermo_modify format float %.17g
thermo 50
"""
end = "write_dump all custom {0}.dump id xu yu zu modify sort id format float %.17g\n"

full = run_lammps(a.lmp, a.workdir, head + "timestep 1.0\n" + fixes + f"run {2 * N}\n" + end.format("full"), "full")
run_lammps(a.lmp, a.workdir, head + "timestep 1.0\n" + fixes + f"run {N}\nwrite_restart half.restart\n", "first")
ef = thermo(full)[-1]["f_touch"]
ck.check(np.all(ef > 0), f"contact active all along: energy {ef.min():.3e} ... {ef.max():.3e}")
A = dump_columns(f"{a.workdir}/full.dump")
XA = np.stack([A[c] for c in ("xu", "yu", "zu")], 1)
for np_, grid in ((1, "1 1 1"), (2, "1 2 1")):
    tag = f"second_np{np_}"
    s = (f"processors {grid}\nread_restart half.restart\ncomm_modify cutoff 3.0\natom_modify sort 0 0.0\n"
         "bond_style wlc/pow\n" + head.split("bond_style wlc/pow\n")[1].split("timestep")[0]
         + fixes + f"run {N}\n" + end.format(tag))
    out = run_lammps(a.lmp, a.workdir, s, tag, np_=np_)
    B = dump_columns(f"{a.workdir}/{tag}.dump")
    XB = np.stack([B[c] for c in ("xu", "yu", "zu")], 1)
    dx = np.abs(XA - XB).max() / RAD
    tb = thermo(out)[-1]
    dp = max(abs(tb[k][-1] - thermo(full)[-1][k][-1]) for k in ("f_fl[2]", "f_fl[3]", "f_fl[4]"))
    tol = 1e-12
    ck.check(dx <= tol, f"{tag}: positions at step {2 * N} equal the uninterrupted run's: {dx:.1e} of the "
             f"radius (1e-12)")
    mu = thermo(full)[-1]["f_fl[1]"][-1] * p["gdot"] * L    # fluid mass x boundary velocity jump
    ck.check(dp <= tol * mu, f"{tag}: fluid momentum at step {2 * N} equal: difference {dp / mu:.1e} of M U")
ck.finish()
