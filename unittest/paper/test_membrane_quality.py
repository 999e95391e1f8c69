"""Mesh quality of cells in flow (tools/membrane_quality.py, quality() and the command line) on
two closed meshes with known answers, read from a bloodlb/membrane data file and a dump:
a regular octahedron (every edge's outward normals 70.53 degrees apart, arccos 1/3) whose apex
is lowered to height h, with crease, sharpest edge and smallest area in closed form; and an
icosahedron with one vertex pushed across the opposite edge of one of its triangles (that
triangle turned over within the surface), which the inverted-triangle criterion (cos < 0,
fix bloodlb/cell's check) must flag, on that cell only."""
import math
import os
import subprocess
import sys

import numpy as np

import bloodlb
from bloodlb import Checks
from membrane_quality import quality, read_data

a = bloodlb.parse_args(("--rbc-mesh", "the mesh tool (unused)"))
c = Checks()


def octahedron():
    X = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    tri = []
    for sx, ix in ((1, 0), (-1, 1)):
        for sy, iy in ((1, 2), (-1, 3)):
            for sz, iz in ((1, 4), (-1, 5)):
                t = [ix, iy, iz]
                if sx * sy * sz < 0:             # outward: (y - x) x (z - x) along (sx, sy, sz)
                    t = [ix, iz, iy]
                tri.append(t)
    return X, np.array(tri)


def icosahedron():
    p = (1 + 5 ** 0.5) / 2
    X = np.array([[-1, p, 0], [1, p, 0], [-1, -p, 0], [1, -p, 0], [0, -1, p], [0, 1, p], [0, -1, -p], [0, 1, -p],
                  [p, 0, -1], [p, 0, 1], [-p, 0, -1], [-p, 0, 1]], float)
    tri = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                    [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                    [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    return X, tri


def edges(tri):
    """Dihedrals (i, j, k, l): triangles (i, j, k) and (k, j, l), both as listed (outward)."""
    side = {}
    for t in tri:
        for r in range(3):
            i, j, k = t[r], t[(r + 1) % 3], t[(r + 2) % 3]
            side[(j, k)] = i
    out = []
    for (j, k), i in side.items():
        if j < k:
            out.append([i, j, k, side[(k, j)]])
    return np.array(out)


def outward(X, tri):
    n = np.cross(X[tri[:, 1]] - X[tri[:, 0]], X[tri[:, 2]] - X[tri[:, 0]])
    return np.all(np.einsum("ij,ij->i", n, X[tri].mean(axis=1)) > 0)


Xo, To = octahedron()
Xi, Ti = icosahedron()
c.check(outward(Xo, To) and outward(Xi, Ti) and len(edges(To)) == 12 and len(edges(Ti)) == 30,
        "test meshes: outward triangles, 12 and 30 edges")
cells = [(Xo + [5.0, 5.0, 5.0], To), (Xi * 0.5 + [12.0, 5.0, 5.0], Ti)]

# data file (atom_style bloodlb/membrane, python/bloodlb_pack.py's layout) and dump
data = os.path.join(a.workdir, "two.data")
rows, ang, dih, base = [], [], [], 0
for m, (X, T) in enumerate(cells):
    rows += [f"{base + k + 1} {m + 1} 1 0.0 {x[0]!r} {x[1]!r} {x[2]!r} {x[0]!r} {x[1]!r} {x[2]!r} 0 0 0"
             for k, x in enumerate(X)]
    ang += [f"{len(ang) + k + 1} 1 " + " ".join(str(v + base + 1) for v in t) for k, t in enumerate(T)]
    E = edges(T)
    dih += [f"{len(dih) + k + 1} 1 " + " ".join(str(v + base + 1) for v in e) for k, e in enumerate(E)]
    base += len(X)
with open(data, "w") as f:
    f.write(f"two cells\n\n{base} atoms\n{len(ang)} angles\n{len(dih)} dihedrals\n1 atom types\n1 angle types\n"
            "1 dihedral types\n\n0 20 xlo xhi\n0 20 ylo yhi\n0 20 zlo zhi\n\nAtoms # bloodlb/membrane\n\n"
            + "\n".join(rows) + "\n\nAngles\n\n" + "\n".join(ang) + "\n\nDihedrals\n\n" + "\n".join(dih) + "\n")
x0, mol, tri, dih_ = read_data(data)
c.check(x0.shape == (18, 3) and len(tri) == 28 and len(dih_) == 42 and list(np.unique(mol)) == [1, 2],
        f"read_data: 18 atoms, 28 triangles, 42 edges, molecules 1 and 2 ({x0.shape}, {len(tri)}, {len(dih_)})")

H = [1.0, 0.5, 0.25, 1.6]
frames = []
for h in H:
    X = x0.copy()
    X[4] = [5.0, 5.0, 5.0 + h]             # the octahedron's apex at height h
    frames.append(X)
# the icosahedron's vertex 0 pushed across the opposite edge (11, 5) of its triangle (0, 11, 5),
# in that triangle's plane: the triangle turns over, its neighbours do not
Xi_ = cells[1][0]
v0, v11, v5 = Xi_[0], Xi_[11], Xi_[5]
mid = 0.5 * (v11 + v5)
bad = frames[0].copy()
bad[6 + 0] = mid + 0.3 * (mid - v0)
frames.append(bad)
q = quality(x0, mol, tri, dih_, np.array(frames))

rest = math.degrees(math.acos(1 / 3))
for k, h in enumerate(H):
    apex = math.degrees(math.acos(1 / (2 * h * h + 1)))
    equator = math.degrees(math.acos((2 * h - 1) / math.sqrt(3 * (2 * h * h + 1))))
    crease = max(abs(apex - rest), abs(equator - rest))
    sharp = max(apex, equator, rest)
    minA = min(1.0, math.sqrt((2 * h * h + 1) / 3))
    got = (q["crease"][k, 0], q["sharp"][k, 0], q["minA"][k, 0])
    c.check(abs(got[0] - crease) < 1e-9 and abs(got[1] - sharp) < 1e-9 and abs(got[2] - minA) < 1e-12,
            f"octahedron, apex at h = {h:g}: crease {got[0]:.6f} (closed form {crease:.6f}), sharpest edge "
            f"{got[1]:.6f} ({sharp:.6f}), min A/A0 {got[2]:.6f} ({minA:.6f})")
    c.check(q["cos"][k, 0] > 0, f"octahedron, h = {h:g}: no inverted triangle (cos {q['cos'][k, 0]:.3f})")
c.check(abs(q["cos"][0, 0] - 1) < 1e-12, f"regular octahedron: every face along its vertices' summed normals (cos {q['cos'][0, 0]:.15f})")
c.check(np.all(q["crease"][:4, 1] < 1e-9) and np.all(q["minA"][:4, 1] == 1.0) and np.all(q["cos"][:4, 1] > 0.9),
        "the icosahedron is untouched in the octahedron's frames (crease 0, A/A0 1)")
c.check(q["cos"][4, 1] < 0 and q["cos"][4, 0] > 0,
        f"the turned-over triangle is flagged (cos {q['cos'][4, 1]:.3f} < 0), on its cell only (other: {q['cos'][4, 0]:.3f})")
c.check(q["crease"][4, 1] > 90, f"its edges are creased past 90 degrees ({q['crease'][4, 1]:.1f})")

# the command line on a dump of those frames (unwrapped columns id mol xu yu zu)
dump = os.path.join(a.workdir, "dump.cells")
with open(dump, "w") as f:
    for k, X in enumerate(frames):
        f.write(f"ITEM: TIMESTEP\n{100 * k}\nITEM: NUMBER OF ATOMS\n{len(X)}\nITEM: BOX BOUNDS pp pp pp\n0 20\n0 20\n"
                "0 20\nITEM: ATOMS id mol xu yu zu\n")
        f.write("".join(f"{i + 1} {mol[i]} {x[0]!r} {x[1]!r} {x[2]!r}\n" for i, x in enumerate(X)))
csv = os.path.join(a.workdir, "quality.csv")
p = subprocess.run([sys.executable, os.path.join(bloodlb.TOOLS, "membrane_quality.py"), "--data", data, "--dump", dump,
                    "--strain-per-step", "0.01", "--every-strain", "1", "--csv", csv], capture_output=True, text=True)
lines = open(csv).read().splitlines() if os.path.exists(csv) else []
last = lines[-1].split(",") if lines else []
c.check(p.returncode == 0 and len(lines) == 6 and float(last[0]) == 4.0 and float(last[-1]) < 0
        and abs(float(lines[2].split(",")[1]) - max(abs(math.degrees(math.acos(1 / 1.5)) - rest), 19.47)) < 0.01,
        f"command line: 5 frames at strains 0-4, the last flagged, the h = 0.5 crease: {lines[2:3]} {last} {p.stderr[-300:]}")
c.finish()
