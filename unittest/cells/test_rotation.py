"""Rigid motion: a tilted ellipsoid straddling the periodic and the sheared boundary, given
v = V + omega x (r - c) by hand (omega with all three components): compute bloodlb/cell
returns the centre velocity V and omega (the rigid-body fit I^-1 L) to round-off. Under
fix deform remap v the x velocity LAMMPS stores for an atom differs by the box's shear rate
d(xy)/dt per y image it has crossed; the compute undoes that from the image flags, and the
check that the stored velocities alone would give a wrong answer shows the case tests it."""
import numpy as np

from celltest import (Checks, compute_lines, ellipsoid, header, icosphere, observe, parse_args,
                      read_ave_time, run_lammps, thermo, wrap, write_data)

a = parse_args()
ck = Checks()
unit, tri = icosphere(3)
BOX = ((20.0, 18.0, 16.0), 4.0)
c0 = np.array([2.0, 0.5, 8.0])
x = ellipsoid(unit, (4.0, 2.5, 1.5), 20.0, c0)
W = np.array([0.05, -0.03, 0.2])
V = np.array([0.3, -0.1, 0.05])
v = V + np.cross(W, x - c0)
ERATE = 0.01
shift = ERATE * BOX[0][1]    # d(xy)/dt of fix deform erate on the y length
_, img = wrap(x, BOX)
ck.check(set(img[:, 1]) == {-1, 0}, f"the cell straddles the sheared boundary: y images {sorted(set(img[:, 1]))}")

for case in ("plain", "remap_v"):
    stored = v.copy()
    deform = ""
    if case == "remap_v":
        stored[:, 0] -= img[:, 1] * shift
        deform = f"fix shear all deform 1 xy erate {ERATE} remap v\n"
    write_data(f"{a.workdir}/{case}.data", [dict(x=x, tri=tri, v=stored)], BOX)
    # run 0 with start/stop: fix deform sets its rate from the run's length, the box stays put
    s = (header(f"{case}.data") + deform + compute_lines(out=f"{case}.txt") +
         "thermo_style custom step c_c[1][9]\nthermo_modify format float %.17g\n"
         "run 0 start 0 stop 1000\n")
    out = run_lammps(a.lmp, a.workdir, s, case)
    r = read_ave_time(f"{a.workdir}/{case}.txt")[0]
    dv, dw = np.abs(r[3:6] - V).max(), np.abs(r[6:9] - W).max()
    ck.check(dv < 1e-13 and dw < 1e-13 and thermo(out)[0]["c_c[1][9]"][0] == r[8],
             f"{case}: centre velocity {r[3:6]} (error {dv:.1e}), omega {r[6:9]} (error {dw:.1e})")
    if case == "remap_v":
        naive = observe(x, stored, np.ones(len(x)), tri)
        ck.check(np.abs(naive[6:9] - W).max() > 1e-3,
                 f"remap_v: the stored velocities alone would give omega {naive[6:9]}")
ck.finish()
