"""The membrane energy away from rest, against numpy, and the rest shape under the uniform
spontaneous angle (dihedral_coeff ... theta0 sphere), on a 252-vertex cell from the mesh tool.

1. A known non-rest configuration: the cell stretched affinely by (1.08, 0.95, 1.10). numpy
   computes every term from the positions alone (triangle areas, signed dihedral angles between
   outward normals, enclosed volume) with the rest values of the unstretched cell: local area
   sum k_d (A - A0)^2 / (2 A0), bending sum k_b (1 - cos(theta - theta0)) with k_b = 2 k_c / sqrt 3
   and theta0 each edge's rest angle, global area and volume. LAMMPS must agree to 1e-9; a style
   taking theta0 from the current positions (or A0 from the stretched triangles) gives 0.
   numpy's dihedral angles equal the mesh tool's .rest file at rest (a check of the check). A cell
   placed rotated across the periodic boundaries of a sheared box has the mesh's A0 and V0.
2. 'theta0 sphere': one angle, Fedosov's cos theta0 = (sqrt3 (Nv-2) - 5 pi)/(sqrt3 (Nv-2) - 3 pi)
   for Nv = 252 computed here; the style reports it and its bending energy at rest is numpy's
   sum k_b (1 - cos(theta_rest - theta0)) > 0.
3. With 'theta0 sphere' the rest shape is not force-free, so it relaxes (energy minimization,
   all terms on): the relaxed cell is still biconcave (both dimples, reduced volume near the
   rest's), close to the mesh, at lower energy; after random kicks of 0.1 um it relaxes back to
   the same shape and energy. With the per-edge default the rest shape has no force at all."""
import numpy as np

from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args, read_dump, run_lammps, thermo

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=5)    # 252 vertices


def read_topology(path):
    lines = open(path).read().splitlines()

    def section(name):
        i = lines.index(name) + 2
        rows = []
        while i < len(lines) and lines[i].strip():
            rows.append([int(v) for v in lines[i].split()])
            i += 1
        return np.array(rows)
    return section("Angles")[:, 2:5] - 1, section("Dihedrals")[:, 2:6] - 1


TRI, DIH = read_topology(f"{a.workdir}/{mol}")
NV = TRI.max() + 1


def areas(X):
    return 0.5 * np.linalg.norm(np.cross(X[TRI[:, 1]] - X[TRI[:, 0]], X[TRI[:, 2]] - X[TRI[:, 0]]), axis=1)


def volume(X):
    Y = X - X.mean(axis=0)
    return np.sum(Y[TRI[:, 0]] * np.cross(Y[TRI[:, 1]], Y[TRI[:, 2]])) / 6.0


def thetas(X):
    """Signed angle between the outward normals of (i,j,k) and (k,j,l), > 0 where convex."""
    i, j, k, l = DIH.T
    n1 = np.cross(X[j] - X[i], X[k] - X[i])
    n2 = np.cross(X[j] - X[k], X[l] - X[k])
    e = X[k] - X[j]
    e /= np.linalg.norm(e, axis=1)[:, None]
    s = np.sum(np.cross(n1, n2) * e, axis=1)
    c = np.sum(n1 * n2, axis=1)
    return np.arctan2(s, c)


def positions(path):
    d = read_dump(path)
    return np.stack([d["x"], d["y"], d["z"]], axis=1)


KB = 2.0 * HEALTHY["kc"] / np.sqrt(3.0)
TH = "thermo_style custom step pe eangle edihed f_cell fnorm\nthermo_modify format float %.17g\n"
DUMP = "write_dump all custom {} id x y z modify sort id format float %.17g\n"

# ---- 1. stretched cell against numpy
S = np.array([1.08, 0.95, 1.10])
s = cell_input(mol, terms=("area", "bend", "cell"), half=12.0) + TH + "run 0\n" + DUMP.format("x_rest.dump")
s += "".join(f"variable s{c} atom {f!r}*{c}\nset group all {c} v_s{c}\n" for c, f in zip("xyz", S))
s += "run 0\n" + DUMP.format("x_stretched.dump")
out = run_lammps(a.lmp, a.workdir, s, "shape_stretched")
t = thermo(out)[1]
X0 = positions(f"{a.workdir}/x_rest.dump")
X1 = positions(f"{a.workdir}/x_stretched.dump")
ck.check(np.allclose(X1, X0 * S, rtol=0, atol=1e-12), "the stretched positions are (1.08, 0.95, 1.10) x the rest ones")
th0 = thetas(X0)
ck.check(np.abs(th0 - rest["dihedrals"]).max() < 1e-9,
         f"numpy's rest dihedral angles equal the mesh tool's (max diff {np.abs(th0 - rest['dihedrals']).max():.1e})")
A0, A1 = areas(X0), areas(X1)
e_area = np.sum(HEALTHY["kd"] * (A1 - A0) ** 2 / (2 * A0))
e_bend = np.sum(KB * (1 - np.cos(thetas(X1) - th0)))
At0, At1, V0, V1 = A0.sum(), A1.sum(), volume(X0), volume(X1)
e_cell = HEALTHY["ka"] * (At1 - At0) ** 2 / (2 * At0) + HEALTHY["kv"] * (V1 - V0) ** 2 / (2 * V0)
for key, ref in (("E_angle", e_area), ("E_dihed", e_bend), ("f_cell", e_cell)):
    got = t[key][0]
    ck.check(ref > 0 and abs(got / ref - 1) < 1e-9, f"stretched: {key} {got:.12g} = numpy {ref:.12g}")

# the references of a cell placed rotated across the periodic boundaries of a sheared box are
# the mesh's own (x0 is unwrapped)
s = cell_input(mol, tilt=4.0, center=(9.5, 9.0, -9.0), rot=(71, 0.2, -1.0, 0.5))
s += "thermo_style custom step f_cell[7] f_cell[8]\nthermo_modify format float %.17g\nrun 0\n"
t = thermo(run_lammps(a.lmp, a.workdir, s, "shape_across_boundaries"))[0]
ck.check(abs(t["f_cell[7]"][0] / rest["area"] - 1) < 1e-9 and abs(t["f_cell[8]"][0] / rest["volume"] - 1) < 1e-9,
         f"across periodic sheared boundaries: reference A0 {t['f_cell[7]'][0]:.10g} V0 {t['f_cell[8]'][0]:.10g} = "
         f"the mesh tool's {rest['area']:.10g} {rest['volume']:.10g}")

# ---- 2. theta0 sphere: the angle and the energy at rest
sq = np.sqrt(3.0) * (NV - 2)
TH0 = np.arccos((sq - 5 * np.pi) / (sq - 3 * np.pi))
s = cell_input(mol, terms=("area", "bend", "cell"), half=12.0).replace(
    f"dihedral_coeff 1 kc {HEALTHY['kc']}", f"dihedral_coeff 1 kc {HEALTHY['kc']} theta0 sphere") + TH + "run 0\n"
out = run_lammps(a.lmp, a.workdir, s, "shape_sphere_rest")
line = next((l for l in out.splitlines() if "theta0 sphere =" in l), "")
deg = float(line.split("theta0 sphere =")[1].split()[0]) if line else np.nan
ck.check(abs(deg - np.degrees(TH0)) < 1e-5 and f"for {NV} vertices" in line,
         f"theta0 sphere for Nv = {NV}: {line.strip()!r} (numpy {np.degrees(TH0):.6f} degrees)")
e_ref = np.sum(KB * (1 - np.cos(th0 - TH0)))
got = thermo(out)[0]["E_dihed"][0]
ck.check(abs(got / e_ref - 1) < 1e-9, f"theta0 sphere at rest: E_dihed {got:.12g} = numpy {e_ref:.12g} "
         f"({e_ref / HEALTHY['kc']:.2f} k_c)")

# ---- 3. relaxation with theta0 sphere, and back after kicks
def shape(X):
    """Reduced volume, the two dimples' depths (rim top minus pole, > 0 for a dimple)."""
    A, V = areas(X).sum(), volume(X)
    Y = X - X.mean(axis=0)
    r = np.linalg.norm(Y[:, :2], axis=1)
    axis = r < 0.3
    return 6 * np.sqrt(np.pi) * V / A ** 1.5, Y[:, 2].max() - Y[axis, 2].max(), Y[axis, 2].min() - Y[:, 2].min()


def rms_aligned(X, Y):
    """rms distance of Y to X after the best rigid motion of Y (Kabsch): the kicks also move and
    turn the cell, which costs no energy."""
    P, Q = X - X.mean(axis=0), Y - Y.mean(axis=0)
    U, _, Vt = np.linalg.svd(Q.T @ P)
    d = np.sign(np.linalg.det(U @ Vt))
    R = U @ np.diag([1.0, 1.0, d]) @ Vt
    return np.sqrt(np.mean(np.sum((Q @ R - P) ** 2, axis=1)))


MIN = "min_style fire\nmin_modify dmax 0.02\ntimestep 0.5\nminimize 0.0 1.0e-8 100000 200000\n"
for mode, coeff in (("reference", ""), ("sphere", " theta0 sphere")):
    s = cell_input(mol, half=12.0).replace(f"dihedral_coeff 1 kc {HEALTHY['kc']}",
                                           f"dihedral_coeff 1 kc {HEALTHY['kc']}{coeff}") + TH + "run 0\n"
    if mode == "reference":
        out = run_lammps(a.lmp, a.workdir, s, "shape_reference_rest")
        t = thermo(out)[0]
        ck.check(t["Fnorm"][0] < 1e-12, f"per-edge theta0: no force at rest (fnorm {t['Fnorm'][0]:.1e})")
        continue
    s += MIN + DUMP.format("x_relaxed.dump") + 'print "E1 $(pe:%.17g)"\n'
    s += "displace_atoms all random 0.1 0.1 0.1 7 units box\nrun 0\n" + MIN + DUMP.format("x_back.dump")
    s += 'print "E2 $(pe:%.17g)"\n'
    out = run_lammps(a.lmp, a.workdir, s, "shape_sphere_relax")
    blocks = thermo(out)
    f_rest, e_rest = blocks[0]["Fnorm"][0], blocks[0]["PotEng"][0]
    f_kick = blocks[2]["Fnorm"][0]
    E1 = float(next(l for l in out.splitlines() if l.startswith("E1")).split()[1])
    E2 = float(next(l for l in out.splitlines() if l.startswith("E2")).split()[1])
    Xr, Xb = positions(f"{a.workdir}/x_relaxed.dump"), positions(f"{a.workdir}/x_back.dump")
    v0, up0, dn0 = shape(X0)
    v1, up1, dn1 = shape(Xr)
    v2, up2, dn2 = shape(Xb)
    moved = np.sqrt(np.mean(np.sum((Xr - X0) ** 2, axis=1)))
    back = rms_aligned(Xr, Xb)
    ck.check(f_rest > 1e-6 and E1 < e_rest, f"theta0 sphere: the rest shape is not a minimum (fnorm {f_rest:.3g}), "
             f"relaxes from E {e_rest:.6g} to {E1:.6g}")
    ck.check(up1 > 0.2 and dn1 > 0.2 and abs(v1 - v0) < 0.01,
             f"relaxed: still biconcave: dimples {up1:.3f} / {dn1:.3f} um deep (rest {up0:.3f} / {dn0:.3f}), "
             f"reduced volume {v1:.4f} (rest {v0:.4f})")
    ck.check(moved < 0.2, f"relaxed: rms distance to the mesh {moved:.4f} um")
    ck.check(f_kick > 100 * blocks[1]["Fnorm"][-1] and back < 1e-3 and abs(E2 / E1 - 1) < 1e-6
             and abs(v2 - v1) < 1e-4,
             f"kicked by 0.1 um (fnorm {f_kick:.3g}): back to the same shape (rms {back:.2e} um after a rigid fit), energy "
             f"{E2:.10g} vs {E1:.10g}, reduced volume {v2:.5f}")
ck.finish()
