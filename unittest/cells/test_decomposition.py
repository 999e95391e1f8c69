"""Decomposition invariance: two perturbed cells with random velocities and two vertex masses,
one across the rank boundary of a 2x1x1 and of a 1x2x1 grid and across the periodic and the
sheared corner of the box, the other across x and a rank boundary: every column (shape vertices
and shape volume) on 2 ranks equals the 1-rank value to 1e-12 (relative), with newton_bond on
and off; and the 1-rank values agree with an independent numpy evaluation."""
import numpy as np

from celltest import (Checks, ellipsoid, header, icosphere, observe, parse_args, read_ave_time,
                      run_lammps, write_data)

a = parse_args()
ck = Checks()
unit, tri = icosphere(3)
rng = np.random.default_rng(11)
BOX = ((16.0, 16.0, 16.0), 4.0)
MASS = (1.0, 1.7)
cells = []
for abc, deg, c in [((4.0, 2.5, 1.5), 35.0, (8.0, 15.8, 15.9)), ((3.0, 2.0, 2.5), -20.0, (0.1, 8.0, 8.0))]:
    x = ellipsoid(unit, abc, deg, c) + rng.normal(0, 0.05, (len(unit), 3))
    cells.append(dict(x=x, tri=tri, v=rng.normal(0, 0.3, (len(unit), 3)),
                      type=rng.integers(1, 3, len(unit))))
write_data(f"{a.workdir}/cells.data", cells, BOX, masses=MASS)

res = {}
for grid, newton in [("1 1 1", "on"), ("2 1 1", "on"), ("1 2 1", "on"), ("2 1 1", "off"), ("1 2 1", "off")]:
    name = f"p{grid.replace(' ', '')}_newton_{newton}"
    nproc = int(np.prod([int(g) for g in grid.split()]))
    s = header("cells.data", extra=f"newton on {newton}\nprocessors {grid}\n")
    s += ("compute c all bloodlb/cell\ncompute cv all bloodlb/cell shape volume\n"
          f"fix out all ave/time 1 1 1 c_c[*] c_cv[*] mode vector file {name}.txt format ' %.17g'\n"
          "run 0\n")
    run_lammps(a.lmp, a.workdir, s, name, np_=nproc)
    res[name] = read_ave_time(f"{a.workdir}/{name}.txt")

ref = res["p111_newton_on"]
ck.check(ref.shape == (2, 38), f"2 cells x 38 columns: {ref.shape}")
for name, r in res.items():
    if name == "p111_newton_on":
        continue
    dev = (np.abs(r - ref) / np.maximum(np.abs(ref), 1.0)).max()
    ck.check(dev < 1e-12, f"{name} vs 1 rank: largest relative deviation {dev:.1e}")
for k, c in enumerate(cells):
    m = np.array(MASS)[c["type"] - 1]
    exp = observe(c["x"], c["v"], m, tri)
    dev = np.abs(ref[k, :19] - exp) / np.maximum(np.abs(exp), 1.0)
    ck.check(dev.max() < 1e-11, f"cell {k + 1}: against numpy, largest deviation {dev.max():.1e} "
             f"(D {ref[k, 14]:.6f}, omega_z {ref[k, 8]:.6f})")
ck.finish()
