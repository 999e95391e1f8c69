"""Momentum of fluid + cells over 10^4 steps, a capsule across the sheared boundary.

A 162-vertex capsule (examples/capsule_shear/capsule.py, radius 3 dx, Ca 0.1) straddles the
y boundary of a 16^3 Lees-Edwards box sheared for 20 strains, on 2 ranks (processors 1 2 1:
the two halves of the cell on different ranks and in different images), with its membrane
tank-treading through the boundary all the time (vertices cross it in both directions). The
immersed-boundary vertices carry no momentum (fix bloodlb/ibm moves them with the fluid), so
the system's momentum is the fluid's, and the membrane forces, internal, sum to zero. With no
external force the Lees-Edwards momentum balance (doc/fix_bloodlb_fluid.rst) is then

    P_x(t) - gdot S_y(t) = P_x(0) - gdot S_y(0) - gdot int_0^t P_y dt',   P_y, P_z constant,

S_y = sum m y the fluid's first mass moment along y: mass crossing the sheared boundary
carries exactly U = gdot L_y of x momentum per unit mass across, and S_y jumps by L_y per unit
mass, so the two cancel. Checked every 500 steps, to round-off: the scale is the momentum the
boundary exchanges, M U (M the fluid mass), and the bound 1e-11 of it (the round-off of 10^4 steps of sums over
4096 nodes in double precision, observed near 1e-14).
The cell's volume and position stay sane over the run (the flow is steady).
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, "..", "..", "examples", "capsule_shear")))
import capsule  # noqa: E402
from lbtest import Checks, run_lammps, thermo  # noqa: E402
from mbtest import parse_args  # noqa: E402

a = parse_args()
ck = Checks()
L, RAD, STEPS, EVERY = 16, 3.0, 10000, 500
p = capsule.parameters(RAD, 0.1, 2.0e-3 * RAD ** 2 / capsule.MU, level=2)    # gdot = 2e-3: 20 strains
capsule.write_molecule(os.path.join(a.workdir, "capsule2.mol"), 2, RAD)
s = capsule.scene(p, L, 1.0).split("compute c all")[0]
s = s.replace("processors 1 * *", "processors 1 2 1")
s = s.replace(f"create_atoms 0 single {L / 2} {L / 2} {L / 2}", f"create_atoms 0 single {L / 2} 0.4 {L / 2}")
s += f"""compute c all bloodlb/cell shape volume
thermo_style custom step f_fl[1] f_fl[2] f_fl[3] f_fl[4] f_fl[8] c_c[1][2] c_c[1][18] c_c[1][15]
thermo_modify format float %.17g
thermo {EVERY}
run {STEPS}
"""
t = thermo(run_lammps(a.lmp, a.workdir, s, "conservation", np_=2))[-1]
M = t["f_fl[1]"][0]
U = p["gdot"] * L
q = t["f_fl[2]"] - p["gdot"] * t["f_fl[8]"]
py = t["f_fl[3]"]
# trapezoidal integral of P_y between outputs is exact to its round-off level (P_y ~ 0)
ipy = np.concatenate([[0.0], np.cumsum(0.5 * (py[1:] + py[:-1]) * np.diff(t["Step"]))])
err = np.abs(q - q[0] + p["gdot"] * ipy).max() / (M * U)
ck.check(err < 1e-11, f"P_x - gdot S_y + gdot int P_y dt constant over {STEPS} steps: {err:.2e} of M U (1e-11)")
ck.check(np.abs(py).max() / (M * U) < 1e-11 and np.abs(t["f_fl[4]"]).max() / (M * U) < 1e-11,
         f"P_y, P_z stay zero: {np.abs(py).max() / (M * U):.1e}, {np.abs(t['f_fl[4]']).max() / (M * U):.1e} of M U")
dm = np.abs(t["f_fl[1]"] / M - 1).max()
ck.check(dm < 1e-12, f"fluid mass constant: {dm:.1e}")
yc = t["c_c[1][2]"]
ck.check(np.abs(yc - yc[0]).max() < 0.05 * RAD, f"the cell stays across the boundary: centre y moves "
         f"{np.abs(yc - yc[0]).max():.3f} dx (centre {yc[0]:.3f})")
dv = abs(t["c_c[1][18]"][-1] / t["c_c[1][18]"][0] - 1)
ck.check(dv < 0.01, f"cell volume kept within 1% over 20 strains: {dv:.2e}")
ck.finish()
