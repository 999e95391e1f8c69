"""Centre continuity: a perturbed ellipsoid (no symmetry left) moved step by step with
displace_atoms across the x, the sheared y and the z boundaries of a tilted box (LAMMPS wraps
it and updates the image flags): its centre follows the summed displacement and every shape
column (axes, L, B, D, inclination, area, volume) stays what it was, to round-off; a second
cell, not moved, is untouched."""
import numpy as np

from celltest import (COLS, Checks, ellipsoid, header, icosphere, parse_args, run_lammps, thermo,
                      write_data)

a = parse_args()
ck = Checks()
unit, tri = icosphere(3)
rng = np.random.default_rng(5)
BOX = ((20.0, 18.0, 16.0), 6.0)
c1 = np.array([10.0, 9.0, 8.0])
x1 = ellipsoid(unit, (4.0, 2.5, 1.5), 25.0, c1) + rng.normal(0, 0.05, (len(unit), 3))
x2 = ellipsoid(unit, (3.0, 2.0, 2.0), -40.0, (3.0, 14.0, 4.0))
write_data(f"{a.workdir}/cells.data", [dict(x=x1, tri=tri), dict(x=x2, tri=tri)], BOX)
MOVES = [(7, 0, 0), (0, 7, 0), (0, 6, 0), (0, 0, 9), (-15, -20, -17), (31, 19, 5), (0, -40, 0)]
cols = " ".join(f"c_c[{i}][{j}]" for i in (1, 2) for j in range(1, 20))
s = header("cells.data") + "compute c all bloodlb/cell\n"
s += f"thermo_style custom step {cols}\nthermo_modify format float %.17g\nrun 0\n"
for m in MOVES:
    s += f"displace_atoms mol1 move {m[0]} {m[1]} {m[2]} units box\nrun 0\n"
s = s.replace("compute c all", "group mol1 molecule 1\ncompute c all")
blocks = thermo(run_lammps(a.lmp, a.workdir, s, "continuity"))
rows = np.array([[[b[f"c_c[{i}][{j}]"][0] for j in range(1, 20)] for i in (1, 2)] for b in blocks])
ck.check(len(rows) == len(MOVES) + 1, f"{len(rows)} evaluations")
disp = np.cumsum([(0, 0, 0)] + MOVES, axis=0)
ref_c = rows[0, 0, :3] + disp
ec = np.abs(rows[:, 0, :3] - ref_c).max()
ck.check(ec < 1e-11, f"moved cell: centre = start + summed displacement to {ec:.1e} "
         f"(final {rows[-1, 0, :3]})")
shape = list(range(9, 18))
es = (np.abs(rows[:, 0, shape] - rows[0, 0, shape]) / np.abs(rows[0, 0, shape])).max(axis=0)
ck.check(es.max() < 1e-11, "moved cell: shape columns unchanged, largest relative change " +
         " ".join(f"{COLS[k]} {e:.0e}" for k, e in zip(shape, es)))
ck.check(rows[0, 0, 14] > 0.2 and abs(rows[0, 0, 15] - 25.0) < 1.0,
         f"moved cell: D {rows[0, 0, 14]:.4f}, inclination {rows[0, 0, 15]:.3f} (perturbed 25 deg ellipsoid)")
# (atoms migrate between moves, so sums may be taken in another order: round-off)
e2 = (np.abs(rows[:, 1] - rows[0, 1]) / np.maximum(np.abs(rows[0, 1]), 1.0)).max()
ck.check(e2 < 1e-12, f"cell 2 not moved: its row unchanged ({e2:.1e})")
ck.finish()
