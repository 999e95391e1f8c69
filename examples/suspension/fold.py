#!/usr/bin/python3
"""Where and how the cells of a dense box fold: per cell and frame of a run's cells.dump
(``run.py --phi ... --dump N`` writes one, every N steps; rbcs.frames reads it)

  d_other  the smallest distance from a vertex to a triangle of another cell (sheared-periodic
           minimum image), against the contact's range and the 2-point kernel's support (1 dx)
  d_self   the smallest distance from a vertex to a triangle of its own cell none of whose
           vertices is within 3 bonds of it (the dimple's two faces, a fold closing on itself)
  crease   the largest deviation of an edge's dihedral angle from its rest value (degrees), with
           the rest radius r/R of that edge (1 at the rim, 0 on the axis) and the distance from
           it to the nearest vertex of another cell
  min A/A0 the smallest triangle area against its rest area; V/V0; the smallest cosine of fix
           bloodlb/cell's inverted-triangle check (a triangle's normal against its vertices'
           summed normals; the check stops the run below 0)

  fold.py RUNDIR [--every K] [--cells]   (RUNDIR holds cells.dump, whose first frame is step 0,
                                          and the rbc4.mol of rbcs.build)
"""
import argparse
import os
import sys

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(here)), "python"))
sys.path.insert(0, here)
import bloodlb_pack as bpk  # noqa: E402
import rbcs  # noqa: E402

HOPS = 3    # d_self ignores triangles with a vertex within this many bonds


def point_triangle(P, A, B, C):
    """Distances of points P (n, 3) to triangles (A, B, C) (n, 3 each): the closest point by
    the Voronoi regions of the triangle (vertices, edges, face)."""
    ab, ac = B - A, C - A
    dot = lambda u, v: (u * v).sum(axis=1)  # noqa: E731
    ap, bp, cp = P - A, P - B, P - C
    d1, d2, d3, d4, d5, d6 = dot(ab, ap), dot(ac, ap), dot(ab, bp), dot(ac, bp), dot(ab, cp), dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    den = va + vb + vc
    den = np.where(den == 0.0, 1e-300, den)
    Q = A + ab * (vb / den)[:, None] + ac * (vc / den)[:, None]
    safe = lambda x: np.where(x == 0.0, 1.0, x)  # noqa: E731
    edge = lambda O, e, t: O + e * t[:, None]  # noqa: E731
    for m, q in (((vc <= 0) & (d1 >= 0) & (d3 <= 0), edge(A, ab, d1 / safe(d1 - d3))),
                 ((vb <= 0) & (d2 >= 0) & (d6 <= 0), edge(A, ac, d2 / safe(d2 - d6))),
                 ((va <= 0) & (d4 >= d3) & (d5 >= d6), edge(B, C - B, (d4 - d3) / safe((d4 - d3) + (d5 - d6)))),
                 ((d1 <= 0) & (d2 <= 0), A), ((d3 >= 0) & (d4 <= d3), B), ((d6 >= 0) & (d5 <= d6), C)):
        Q = np.where(m[:, None], q, Q)
    return np.linalg.norm(P - Q, axis=1)


def normals(X, tri):
    return np.cross(X[tri[:, 1]] - X[tri[:, 0]], X[tri[:, 2]] - X[tri[:, 0]])


def dihedrals(X, tri, E, T2):
    """Signed angle between the (outward) normals of the two triangles T2 of each edge E."""
    N = normals(X, tri)
    n1, n2 = N[T2[:, 0]], N[T2[:, 1]]
    e = X[E[:, 1]] - X[E[:, 0]]
    e /= np.linalg.norm(e, axis=1)[:, None]
    return np.arctan2((np.cross(n1, n2) * e).sum(axis=1), (n1 * n2).sum(axis=1))


def mesh(rundir):
    """The rest mesh of the run's cells (rbc4.mol, or the --mesh-n one): triangles, bond hops,
    edges with their two triangles, rest areas, rest dihedrals, rest radius from the axis."""
    mol = next(os.path.join(rundir, f) for f in sorted(os.listdir(rundir)) if f.startswith("rbc") and
               f.endswith(".mol"))
    X0, topo = bpk.read_molecule(mol)
    tri = topo["angles"][:, 1:]
    nv = len(X0)
    adj = np.zeros((nv, nv), int)
    adj[topo["bonds"][:, 1], topo["bonds"][:, 2]] = adj[topo["bonds"][:, 2], topo["bonds"][:, 1]] = 1
    hop = np.full((nv, nv), nv)
    reach = np.eye(nv, dtype=bool)
    hop[reach] = 0
    for h in range(1, HOPS + 1):
        nxt = reach | (reach.astype(int) @ adj > 0)
        hop[nxt & ~reach] = h
        reach = nxt
    by_edge = {}
    for t, (a, b, c) in enumerate(tri):
        for u, v in ((a, b), (b, c), (c, a)):
            by_edge.setdefault((min(u, v), max(u, v)), []).append(t)
    E = np.array(list(by_edge))
    T2 = np.array([by_edge[k] for k in by_edge])
    r = np.hypot(*(X0 - X0.mean(axis=0))[:, :2].T)
    return dict(tri=tri, nv=nv, hop=hop, E=E, T2=T2, A0=0.5 * np.linalg.norm(normals(X0, tri), axis=1),
                V0=bpk.mesh_volume(X0, tri), th0=dihedrals(X0, tri, E, T2), r0=r / r.max())


def frame(M, xy, L, X):
    """One row per cell (a dict) for the unwrapped positions X of one frame."""
    tri, nv, hop = M["tri"], M["nv"], M["hop"]
    nc = len(X) // nv
    cell = np.arange(len(X)) // nv
    # every vertex pair's sheared minimum image (y first: an image across y shifts x by xy)
    d = X[None, :, :] - X[:, None, :]
    jy = np.round(d[..., 1] / L[1])
    d[..., 0] -= jy * xy
    d[..., 1] -= jy * L[1]
    d[..., 0] -= np.round(d[..., 0] / L[0]) * L[0]
    d[..., 2] -= np.round(d[..., 2] / L[2]) * L[2]
    r = np.linalg.norm(d, axis=2)
    r_other = np.where(cell[:, None] == cell[None, :], np.inf, r)
    tri_of = [np.flatnonzero((tri == v).any(axis=1)) for v in range(nv)]
    rows = []
    for p in range(nc):
        own = slice(p * nv, (p + 1) * nv)
        Xp = X[own]
        # another cell: the triangles around each vertex of the other cells within 2.5 of one of p's
        P, T, J = [], [], []
        for i, j in zip(*np.nonzero(r_other[own] < 2.5)):
            for t in tri_of[j % nv]:
                P.append(p * nv + i), T.append((j // nv) * nv + tri[t]), J.append(j)
        if P:
            P, T, J = np.array(P), np.array(T), np.array(J)
            shift = (d[P, J] - (X[J] - X[P]))[:, None, :]
            Y = X[T] + shift
            d_other = point_triangle(X[P], Y[:, 0], Y[:, 1], Y[:, 2]).min()
        else:
            d_other = np.inf
        # the same cell beyond HOPS bonds
        rs = np.linalg.norm(Xp[:, None] - Xp[None], axis=2)
        P, T = [], []
        for i, j in zip(*np.nonzero((hop > HOPS) & (rs < 2.5))):
            for t in tri_of[j]:
                if hop[i, tri[t]].min() > HOPS:
                    P.append(i), T.append(t)
        d_self = (point_triangle(Xp[P], *(Xp[tri[T, k]] for k in range(3))).min() if P else np.inf)
        dev = np.degrees(np.abs((dihedrals(Xp, tri, M["E"], M["T2"]) - M["th0"] + np.pi) % (2 * np.pi) - np.pi))
        k = dev.argmax()
        N = normals(Xp, tri)
        vn = np.zeros_like(Xp)
        for c in range(3):
            np.add.at(vn, tri[:, c], N)
        s = vn[tri].sum(axis=1)
        cosine = ((N * s).sum(axis=1) / np.linalg.norm(N, axis=1) / np.linalg.norm(s, axis=1)).min()
        rows.append(dict(cell=p + 1, d_other=d_other, d_self=d_self, crease=dev.max(), n90=int((dev > 90).sum()),
                         crease_r=M["r0"][M["E"][k]].mean(), crease_other=r_other[p * nv + M["E"][k]].min(),
                         minA=(0.5 * np.linalg.norm(N, axis=1) / M["A0"]).min(),
                         V=bpk.mesh_volume(Xp, tri) / M["V0"], cos=cosine))
    return rows


def analyse(rundir, every=1):
    """[(step, rows)] over the frames of rundir/cells.dump (every `every`-th and the last)."""
    M = mesh(rundir)
    fr = rbcs.frames(os.path.join(rundir, "cells.dump"))
    # the packer scaled the mesh: the rest areas and volume are those of the first frame (step 0)
    s = (bpk.mesh_volume(fr[0][4][:M["nv"]], M["tri"]) / M["V0"]) ** (1.0 / 3.0)
    M["A0"], M["V0"] = M["A0"] * s ** 2, M["V0"] * s ** 3
    return [(step, frame(M, xy, L, X)) for k, (step, xy, L, mol, X) in enumerate(fr)
            if k % every == 0 or k == len(fr) - 1]


def summary(step, rows):
    w = max(rows, key=lambda r: r["crease"])
    g = lambda k, f: f(r[k] for r in rows)  # noqa: E731
    return (f"step {step:6d}: d_other {g('d_other', min):.3f}  d_self {g('d_self', min):.3f}  crease max "
            f"{w['crease']:3.0f} (cell {w['cell']}, r/R {w['crease_r']:.2f}, other cell {w['crease_other']:.2f}) "
            f"median {np.median([r['crease'] for r in rows]):3.0f}  cells > 90: {sum(r['n90'] > 0 for r in rows):2d}  "
            f"min A/A0 {g('minA', min):.3f}  V/V0 {g('V', min):.3f}-{g('V', max):.3f}  cos {g('cos', min):+.3f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("rundir")
    ap.add_argument("--every", type=int, default=1, help="analyse every K-th frame (and the last)")
    ap.add_argument("--cells", action="store_true", help="also one line per cell at the last frame")
    a = ap.parse_args()
    res = analyse(a.rundir, a.every)
    for step, rows in res:
        print(summary(step, rows), flush=True)
    if a.cells:
        step, rows = res[-1]
        for r in sorted(rows, key=lambda r: -r["crease"]):
            print(f"  cell {r['cell']:3d}: crease {r['crease']:3.0f} (r/R {r['crease_r']:.2f}, other cell "
                  f"{r['crease_other']:.2f}), d_other {r['d_other']:.3f}, d_self {r['d_self']:.3f}, "
                  f"min A/A0 {r['minA']:.3f}, V/V0 {r['V']:.4f}, cos {r['cos']:+.3f}")
        c = np.array([r["crease"] for r in rows])
        print(f"  correlation over the cells of crease and d_other: "
              f"{np.corrcoef(c, [r['d_other'] for r in rows])[0, 1]:+.2f}")


if __name__ == "__main__":
    main()
