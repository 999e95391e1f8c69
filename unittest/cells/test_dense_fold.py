"""A dense box of red cells does not fold (the fast guard of doc/cells_validation.rst, "Why dense
boxes folded"; the scene is examples/suspension/rbcs.py): 18 biconcave cells (162 vertices,
radius about 4 dx) packed at phi = 0.4 in a 16^3 box, Ca = 0.055, lambda = 1, fix
bloodlb/contact, Lees-Edwards shear at gdot = 1e-3 for 0.8 strains, with the scene's coupling
(fix bloodlb/ibm drag auto). Without the friction coupling (DRAG = "none") the smallest triangle
loses area steadily (1.000 0.857 0.731 0.635 0.541 of its rest area at strains 0 ... 0.8, here 2.
fails) and the run goes on to stop on fix bloodlb/cell's inverted-triangle check at strain 1.4
(measured with STRAINS = 1.6); with it, 0.92 at strain 0.8 and 1.6 strains without a stop.

1. The run completes: no instability check stops it.
2. In every frame (each 0.2 strain) no triangle of any cell has lost a quarter of its rest area:
   at Ca = 0.055 the cells are stiff (their shear modulus 18 times the viscous stress mu gdot a
   across a cell), and the local area modulus k_d = G_s holds each triangle's area, so the local
   area strain the flow can make is of the order of Ca; a drifting mesh keeps losing area.
3. The cells' volumes stay within 1% and no vertex is inside another cell at the end (the
   largest crease, an edge's dihedral angle against its rest value, is printed).
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, "..", "..", "examples", "suspension")))
import fold  # noqa: E402
import rbcs  # noqa: E402
from lbtest import Checks, run_lammps, thermo  # noqa: E402
from mbtest import parse_args  # noqa: E402

a = parse_args()
ck = Checks()
PHI, N, CA, LAM, GDOT, STRAINS, DRAG = 0.4, 18, 0.055, 1.0, 1e-3, 0.8, "auto"
g = rbcs.build(a.workdir, a.rbc_mesh, N, PHI, seed=1)
per = int(round(0.2 / GDOT))
steps = int(round(STRAINS / GDOT))
try:
    out = run_lammps(a.lmp, a.workdir, rbcs.script(g, CA, GDOT, steps, lam=LAM, dump_every=per, thermo_every=per,
                                                   drag=DRAG), "fold")
    err = None
except RuntimeError:
    out = open(os.path.join(a.workdir, "log.fold")).read()
    err = next((ln for ln in out.splitlines() if ln.startswith("ERROR")), "no ERROR line")
t = thermo(out)[-1]
ck.check(err is None and abs(t["v_strain"][-1] - STRAINS) < 1e-9,
         f"{N} cells, phi {g['phi']:.3f}, Ca {CA}, lambda {LAM}, drag {DRAG}: ran {t['v_strain'][-1]:.2f} of "
         f"{STRAINS} strains" + (f": {err[:160]}" if err else ""))

res = fold.analyse(a.workdir)
minA = [min(r["minA"] for r in rows) for _, rows in res]
crease = [max(r["crease"] for r in rows) for _, rows in res]
ck.check(len(res) == steps // per + 1 and min(minA) > 0.75,
         f"smallest triangle area / rest area per 0.2 strain: {' '.join(f'{x:.3f}' for x in minA)} (> 0.75)")
step, xy, L, mol, X = rbcs.frames(os.path.join(a.workdir, "cells.dump"))[-1]
w, pair = rbcs.deepest_overlap(X, mol, g["tri"], L, xy)
ck.check(t["f_shape[4]"].max() < 0.01 and w < 0.5,
         f"largest volume change {100 * t['f_shape[4]'].max():.2f}% (1%); largest winding number of a vertex in "
         f"another cell at the end {w:.1e} (< 1/2); (largest crease per 0.2 strain, deg: "
         f"{' '.join(f'{x:.0f}' for x in crease)})")
ck.finish()
