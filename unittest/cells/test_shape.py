"""compute bloodlb/cell on ellipsoids of known semi-axes and tilt in a sheared periodic box, each
straddling boundaries: the icosphere's vertex set has icosahedral symmetry, so its second-moment
tensor is exactly isotropic and an affine image of it has <r r^T> = diag(a^2, b^2, c^2) / 3
in its own frame: the axes, D = (a - b)/(a + b) and the inclination carry no discretisation
error at all (round-off only). The volume is a b c times the unit polyhedron's (affine map);
every column also agrees with an independent numpy evaluation; the values reach thermo and
fix ave/time. shape volume: same D and inclination, axes all scaled by one factor rho with
r_in <= rho < 1 (r_in the unit polyhedron's inradius). A mesh without the symmetry (the
icosphere's vertices moved at random over the sphere) has second moments (1/3) 1 + E, and
stretched by A = R diag(a, b, c) its moments differ from the exact ones by A E A^T: by Weyl's
inequality every eigenvalue a_k^2/3 is off by at most a^2 |E|, which bounds the axes, L, B and
D; by Davis-Kahan the inclination is off by at most asin(a^2 |E| / (gap - a^2 |E|)), gap the
exact (a^2 - b^2)/3."""
import numpy as np

from celltest import (Checks, compute_lines, ellipsoid, header, icosphere, observe, parse_args,
                      read_ave_time, run_lammps, signed_volume, thermo, write_data)

a = parse_args()
ck = Checks()
unit, tri = icosphere(3)
V1 = signed_volume(unit, tri)
BOX = ((20.0, 18.0, 16.0), 5.0)
CELLS = [((4.0, 2.5, 1.5), 30.0, (1.0, 0.5, 15.5)),     # across x, y (sheared) and z
         ((3.0, 3.0, 2.0), -50.0, (10.0, 9.0, 8.0)),    # round in the xy plane: D = 0
         ((3.5, 1.2, 2.0), -70.0, (19.0, 17.0, 1.0))]
cells = [dict(x=ellipsoid(unit, abc, deg, c), tri=tri) for abc, deg, c in CELLS]
write_data(f"{a.workdir}/cells.data", cells, BOX)

rows = {}
for shape in ("vertices", "volume"):
    s = header("cells.data") + compute_lines(out=f"cells_{shape}.txt", extra=f"shape {shape}")
    s += "thermo_style custom step c_c[1][15] c_c[1][16] c_c[3][16] c_c[2][18]\n"
    s += "thermo_modify format float %.17g\nrun 0\n"
    out = run_lammps(a.lmp, a.workdir, s, f"shape_{shape}")
    rows[shape] = read_ave_time(f"{a.workdir}/cells_{shape}.txt")
    t = thermo(out)[0]
    ck.check(t["c_c[1][15]"][0] == rows[shape][0, 14] and t["c_c[3][16]"][0] == rows[shape][2, 15]
             and t["c_c[2][18]"][0] == rows[shape][1, 17],
             f"shape {shape}: thermo c_c[i][j] equals the fix ave/time rows")

R = rows["vertices"]
ck.check(R.shape == (3, 19), f"one row per cell, 19 columns: {R.shape}")
for k, ((A, B, C), deg, centre) in enumerate(CELLS):
    r = R[k]
    exact = dict(centre=np.abs(r[0:3] - centre).max(),
                 axes=np.abs(r[9:12] - sorted((A, B, C), reverse=True)).max(),
                 LB=max(abs(r[12] - max(A, B)), abs(r[13] - min(A, B))),
                 D=abs(r[14] - (A - B) / (A + B)),
                 volume=abs(r[17] / (A * B * C * V1) - 1))
    exact["inclination"] = abs(r[15] - (deg if A != B else 0.0))    # round: 0 by definition
    ck.check(max(exact.values()) < 1e-11 and r[18] == len(unit),
             f"cell {k + 1} (a b c = {A} {B} {C}, tilt {deg}): D {r[14]:.15f} inclination "
             f"{r[15]:.12f}; deviations " + " ".join(f"{n} {v:.1e}" for n, v in exact.items()))
    ref = observe(cells[k]["x"], np.zeros_like(unit), np.ones(len(unit)), tri)
    dev = np.abs(r - ref) / np.maximum(np.abs(ref), 1.0)
    if A == B:
        dev[15] = abs(r[15])    # numpy returns the round-off direction, the compute 0
    ck.check(dev.max() < 1e-11, f"cell {k + 1}: every column against numpy, largest deviation "
             f"{dev.max():.1e} (column {int(dev.argmax()) + 1})")
    ck.check(np.abs(r[3:9]).max() == 0.0, f"cell {k + 1}: at rest, velocity and rotation rate 0")

# shape volume: one factor rho for every axis of every cell; D and inclination exact
Q = rows["volume"]
rho = Q[:, 9:12] / np.array([sorted(c[0], reverse=True) for c in CELLS])
p = unit[tri]
n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
r_in = (np.einsum("ij,ij->i", n, p[:, 0]) / np.linalg.norm(n, axis=1)).min()
ck.check(np.ptp(rho) < 1e-12 and r_in <= rho.min() and rho.max() < 1,
         f"shape volume: axes / (a, b, c) = {rho.mean():.12f} for all (spread {np.ptp(rho):.1e}), "
         f"in [r_in, 1) = [{r_in:.6f}, 1)")
ck.check(np.abs(Q[:, 14] - R[:, 14]).max() < 1e-12 and np.abs(Q[:, 15] - R[:, 15]).max() < 1e-10
         and np.abs(Q[:, 16:] - R[:, 16:]).max() < 1e-12,
         "shape volume: same D, inclination, area and volume as shape vertices")

# the bound for a mesh without symmetry
rng = np.random.default_rng(3)
xp = unit + rng.normal(0, 0.03, unit.shape)
xp /= np.linalg.norm(xp, axis=1)[:, None]
r0 = xp - xp.mean(0)
E = np.linalg.norm(r0.T @ r0 / len(xp) - np.eye(3) / 3, 2)
ABC, DEG = (4.0, 2.5, 1.5), 30.0
write_data(f"{a.workdir}/perturbed.data", [dict(x=ellipsoid(xp, ABC, DEG, (1.0, 0.5, 15.5)), tri=tri)], BOX)
run_lammps(a.lmp, a.workdir, header("perturbed.data") + compute_lines(out="perturbed.txt") + "run 0\n",
           "perturbed")
r = read_ave_time(f"{a.workdir}/perturbed.txt")[0]
eps = ABC[0] ** 2 * E    # bound on every eigenvalue's error
lam = r[9:12] ** 2 / 3
ok_axes = np.all(np.abs(lam - np.array(ABC) ** 2 / 3) <= eps)
Lr = np.sqrt(3 * (ABC[0] ** 2 / 3 + np.array([-eps, eps])))
Br = np.sqrt(3 * (ABC[1] ** 2 / 3 + np.array([-eps, eps])))
Dlo, Dhi = (Lr[0] - Br[1]) / (Lr[0] + Br[1]), (Lr[1] - Br[0]) / (Lr[1] + Br[0])
gap = (ABC[0] ** 2 - ABC[1] ** 2) / 3
dth = np.degrees(np.arcsin(min(1.0, eps / (gap - eps))))
D0 = (ABC[0] - ABC[1]) / (ABC[0] + ABC[1])
ck.check(ok_axes and Lr[0] <= r[12] <= Lr[1] and Br[0] <= r[13] <= Br[1] and Dlo <= r[14] <= Dhi
         and abs(r[15] - DEG) <= dth and abs(r[14] - D0) > 1e-6,
         f"perturbed mesh (|E| = {E:.2e}): D {r[14]:.6f} in [{Dlo:.6f}, {Dhi:.6f}] (exact {D0:.6f}), "
         f"inclination {r[15]:.4f} within {dth:.3f} deg of {DEG}, axes {r[9:12]} within the Weyl bound")
ck.finish()
