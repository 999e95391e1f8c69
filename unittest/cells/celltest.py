"""Shared helpers for the cell-output tests (compute bloodlb/cell, dump bloodlb/vtp): sphere and
ellipsoid meshes written as LAMMPS data files (positions wrapped into a sheared periodic box
with matching image flags), an independent numpy evaluation of every observable, and the
output readers."""
import argparse
import os

import numpy as np

from lbtest import Checks, run_lammps, thermo  # noqa: E402,F401

NCOL = 19
COLS = ["xc", "yc", "zc", "vxc", "vyc", "vzc", "wx", "wy", "wz", "a1", "a2", "a3", "L", "B", "D",
        "theta", "area", "volume", "nvertex"]


def parse_args(mesh_tool=False):
    ap = argparse.ArgumentParser()
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--rbc-mesh", required=mesh_tool)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    a.lmp, a.workdir = os.path.abspath(a.lmp), os.path.abspath(a.workdir)
    if a.rbc_mesh:
        a.rbc_mesh = os.path.abspath(a.rbc_mesh)
    os.makedirs(a.workdir, exist_ok=True)
    return a


def icosphere(level):
    """Unit sphere by `level` midpoint subdivisions of the icosahedron (10 4^level + 2 vertices);
    triangles counter-clockwise seen from outside. The vertex set keeps the icosahedron's
    symmetry, so its second-moment tensor is isotropic."""
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    v = [np.array(p, float) / np.linalg.norm(p) for p in v]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(level):
        mid = {}

        def m(i, j):
            key = (min(i, j), max(i, j))
            if key not in mid:
                p = v[i] + v[j]
                v.append(p / np.linalg.norm(p))
                mid[key] = len(v) - 1
            return mid[key]
        f = [g for (a, b, c) in f for g in ((a, m(a, b), m(c, a)), (b, m(b, c), m(a, b)),
                                            (c, m(c, a), m(b, c)), (m(a, b), m(b, c), m(c, a)))]
    x, tri = np.array(v), np.array(f)
    assert signed_volume(x, tri) > 0
    return x, tri


def rot_z(deg):
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def ellipsoid(x, abc, deg=0.0, centre=(0, 0, 0)):
    """The unit-sphere mesh scaled to semi-axes abc, turned by deg about z, moved to centre."""
    return (x * np.asarray(abc, float)) @ rot_z(deg).T + np.asarray(centre, float)


def signed_volume(x, tri):
    c = x.mean(0)
    p = x[tri] - c
    return np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6


def wrap(x, box):
    """Positions wrapped into the box (lo 0, lengths L, tilt xy) and their image flags, the
    way LAMMPS's unmap undoes it: unwrapped = x + ix Lx + iy xy, y + iy Ly, z + iz Lz."""
    (Lx, Ly, Lz), xy = box
    x = np.array(x, float)
    img = np.zeros(x.shape, int)
    img[:, 2] = np.floor(x[:, 2] / Lz)
    x[:, 2] -= img[:, 2] * Lz
    img[:, 1] = np.floor(x[:, 1] / Ly)
    x[:, 1] -= img[:, 1] * Ly
    x[:, 0] -= img[:, 1] * xy
    img[:, 0] = np.floor((x[:, 0] - xy * x[:, 1] / Ly) / Lx)
    x[:, 0] -= img[:, 0] * Lx
    return x, img


def write_data(path, cells, box, masses=(1.0,)):
    """cells: list of dicts with x (unwrapped positions), tri, and optional v (velocities,
    as stored: the caller adds any remap shift) and type (per vertex, 1-based). Molecule IDs
    1, 2, ... in order; atom IDs consecutive."""
    (Lx, Ly, Lz), xy = box
    atoms, vels, angles = [], [], []
    n0 = 0
    for mol, c in enumerate(cells, 1):
        xw, img = wrap(c["x"], box)
        types = c.get("type", np.ones(len(xw), int))
        v = c.get("v", np.zeros_like(xw))
        for k in range(len(xw)):
            atoms.append(f"{n0 + k + 1} {mol} {types[k]} 0.0 {xw[k, 0]!r} {xw[k, 1]!r} "
                         f"{xw[k, 2]!r} {img[k, 0]} {img[k, 1]} {img[k, 2]}")
            vels.append(f"{n0 + k + 1} {v[k, 0]!r} {v[k, 1]!r} {v[k, 2]!r}")
        for t in c["tri"]:
            angles.append(f"{len(angles) + 1} 1 {t[0] + n0 + 1} {t[1] + n0 + 1} {t[2] + n0 + 1}")
        n0 += len(xw)
    with open(path, "w") as f:
        f.write(f"cells\n\n{len(atoms)} atoms\n{len(angles)} angles\n{len(masses)} atom types\n"
                f"1 angle types\n\n0 {Lx!r} xlo xhi\n0 {Ly!r} ylo yhi\n0 {Lz!r} zlo zhi\n"
                f"{xy!r} 0 0 xy xz yz\n\nMasses\n\n")
        f.write("".join(f"{i + 1} {m!r}\n" for i, m in enumerate(masses)))
        f.write("\nAtoms # full\n\n" + "\n".join(atoms) + "\n\nVelocities\n\n" + "\n".join(vels) +
                "\n\nAngles\n\n" + "\n".join(angles) + "\n")


def header(data, extra=""):
    """A LAMMPS input reading the data file: triangles as angles of angle_style zero (the
    compute needs only the topology), ghost cutoff above any membrane edge."""
    return f"""units lj
atom_style full
boundary p p p
{extra}read_data {data}
angle_style zero
angle_coeff *
comm_modify cutoff 3.0
atom_modify sort 0 0.0
"""


def observe(x, v, m, tri):
    """Every column of compute bloodlb/cell (shape vertices) for one cell, by numpy: x, v the
    unwrapped positions and velocities, m the masses, tri the triangles."""
    M = m.sum()
    c = (m[:, None] * x).sum(0) / M
    vc = (m[:, None] * v).sum(0) / M
    r, u = x - c, v - vc
    S = np.einsum("i,ij,ik->jk", m, r, r)
    I = np.trace(S) * np.eye(3) - S
    w = np.linalg.solve(I, (m[:, None] * np.cross(r, u)).sum(0))
    lam = np.sort(np.linalg.eigvalsh(S / M))[::-1]
    lam2, vec2 = np.linalg.eigh(S[:2, :2] / M)
    L, B = np.sqrt(3 * lam2[1]), np.sqrt(3 * lam2[0])
    th = np.degrees(np.arctan2(vec2[1, 1], vec2[0, 1]))
    th = (th + 90) % 180 - 90
    if th == -90:
        th = 90
    p = x[tri] - c
    cr = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    area = 0.5 * np.linalg.norm(cr, axis=1).sum()
    vol = np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6
    return np.concatenate([c, vc, w, np.sqrt(3 * lam), [L, B, (L - B) / (L + B), th, area, vol,
                                                         len(x)]])


def read_ave_time(path):
    """The last block of a fix ave/time mode vector file: rows (cells) x columns."""
    rows, block = [], []
    for line in open(path):
        if line.startswith("#"):
            continue
        w = line.split()
        if len(w) == 2:    # "step nrows"
            if block:
                rows = block
            block = []
        else:
            block.append([float(s) for s in w[1:]])
    return np.array(block if block else rows)


def compute_lines(cid="c", out="cells.txt", extra=""):
    """compute + fix ave/time writing every column of every cell at full precision."""
    return (f"compute {cid} all bloodlb/cell {extra}\n"
            f"fix out all ave/time 1 1 1 c_{cid}[*] mode vector file {out} format ' %.17g'\n")
