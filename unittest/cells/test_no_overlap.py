"""No cell overlaps another in a concentrated suspension sheared at high capillary number (the
fast guard of examples/suspension/run.py --overlap; the scene is examples/suspension/rbcs.py):
18 biconcave cells (162 vertices, radius about 4 dx) packed at phi = 0.4 by python/bloodlb_pack.py
in a 16^3 box (phi = 0.45 needs 20 cells and a minute of packing: that is the example's run),
Ca = 5.5, lambda = 5 (fix bloodlb/contrast), fix bloodlb/contact, fix bloodlb/ibm every 5, Lees-
Edwards shear over 1.5 strains with the cells crossing the periodic and sheared boundaries, and the
scene's friction coupling (fix bloodlb/ibm drag auto, rbcs.script).

1. The checker can fail: the packed state has no vertex inside another cell (largest winding
   number 0 to round-off); with cell 2 replaced by a copy of cell 1 moved 1.5 dx in its plane
   the rims overlap and vertices are inside (winding number 1), also when that copy sits one
   box up across the sheared boundary of a box tilted by half its length (the check is over the
   images of the tilted box).
2. Every quarter strain of the run, no vertex of any cell is inside another cell's mesh: every
   winding number below 1/2 (a vertex on the other surface would be 1/2, inside 1).
3. The contact force acted (its energy nonzero all along) and the cells kept their volume
   within 5% (fix bloodlb/cell's largest |V/V0 - 1|): an overlap-free run of broken cells
   would prove nothing.
Not shown: that the run fails with the contact switched off. Runs without contact did not
overlap either over the 1.5-2 strains affordable here (doc/cells_validation.rst), so 2. guards
against overlaps the contact lets through, not that the contact is what prevents them.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, "..", "..", "examples", "suspension")))
import rbcs  # noqa: E402
from lbtest import Checks, run_lammps, thermo  # noqa: E402
from mbtest import parse_args  # noqa: E402

a = parse_args()
ck = Checks()
PHI, N, CA, LAM, GDOT, STRAINS = 0.4, 18, 5.5, 5.0, 2e-3, 1.5
g = rbcs.build(a.workdir, a.rbc_mesh, N, PHI, seed=1)
per = int(round(0.25 / GDOT))

# 1. the checker on the packed state and on planted overlaps
data = open(os.path.join(a.workdir, "cells.data")).read().splitlines()
start = data.index("Atoms # bloodlb/membrane") + 2
rows = np.array([ln.split() for ln in data[start:start + N * g["nv"]]], float)
rows = rows[np.argsort(rows[:, 0])]
mol, X = rows[:, 1].astype(int), rows[:, 7:10]    # x0: the unwrapped packed positions
L = np.full(3, g["box"])
w0, _ = rbcs.deepest_overlap(X, mol, g["tri"], L, 0.0)
C = X.reshape(N, g["nv"], 3)
cen = C.mean(axis=1)
# cell 2 replaced by a copy of cell 1 moved 1.5 dx along its own plane (towards its rim): the
# rims overlap whatever the orientation
rim = C[0][np.argmax(np.linalg.norm(C[0] - cen[0], axis=1))] - cen[0]
shift = 1.5 * rim / np.linalg.norm(rim)
moved = C.copy()
moved[1] = C[0] + shift
w1, pair = rbcs.deepest_overlap(moved.reshape(-1, 3), mol, g["tri"], L, 0.0)
# the same copy as the image of cell 2 one box up across the sheared boundary of a box tilted by
# half its length (image shift (xy, Ly, 0)): found only if the tilt is taken into account
xy = 0.5 * L[0]
sh = moved.copy()
sh[1] -= np.array([xy, L[1], 0.0])
two = slice(0, 2 * g["nv"])    # cells 1 and 2 alone
w2, pair2 = rbcs.deepest_overlap(sh.reshape(-1, 3)[two], mol[two], g["tri"], L, xy)
w3, _ = rbcs.deepest_overlap(sh.reshape(-1, 3)[two], mol[two], g["tri"], L, 0.0)
ck.check(w0 < 1e-6 and w1 > 0.99 and w2 > 0.99,
         f"checker: packed state {w0:.1e}; a copy of cell 1 moved 1.5 dx in its plane: {w1:.3f} (cells {pair}); "
         f"the two alone across the sheared boundary (tilt {xy}): {w2:.3f} (cells {pair2}; with the tilt ignored "
         f"{w3:.3f})")

# 2.-3. the sheared run
steps = per * int(round(STRAINS / 0.25))
out = run_lammps(a.lmp, a.workdir, rbcs.script(g, CA, GDOT, steps, lam=LAM, dump_every=per, thermo_every=per,
                                               ibm="every 5"), "shear")
worst = []
for step, xy, Lb, m, Xf in rbcs.frames(os.path.join(a.workdir, "cells.dump")):
    worst.append(rbcs.deepest_overlap(Xf, m, g["tri"], Lb, xy)[0])
t = thermo(out)[-1]
ck.check(len(worst) == steps // per + 1 and max(worst) < 0.5,
         f"{N} cells, phi {g['phi']:.3f}, Ca {CA}, lambda {LAM}: no vertex inside another cell in {len(worst)} "
         f"frames over {STRAINS} strains (largest winding number {max(worst):.1e}, 1/2 = on the surface)")
ck.check(np.all(t["f_touch"] > 0) and t["f_shape[4]"].max() < 0.05,
         f"contact active all along (energy {t['f_touch'].min():.2e} ... {t['f_touch'].max():.2e}), largest volume "
         f"change {100 * t['f_shape[4]'].max():.2f}% (5%)")
ck.finish()
