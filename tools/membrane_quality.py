#!/usr/bin/env python3
"""Mesh quality of cells in flow, frame by frame: the creases and squeezed triangles that come
before an inverted triangle stops a run (fix bloodlb/cell's check).

  membrane_quality.py --data blood.data --dump dump.cells [--strain-per-step S] [--every-strain 1]

--data: a LAMMPS data file of atom_style bloodlb/membrane (python/bloodlb_pack.py's, or
write_data's): each vertex's reference position x0 and the Angles (triangles) and Dihedrals
(edges) of the cells; --dump: a text dump of the same atoms with columns id mol xu yu zu (or id
xu yu zu), unwrapped. Per frame and cell:
  crease   the largest |theta - theta0| over the cell's edges (degrees; theta the signed angle
           between the two triangles' outward normals, theta0 its value in x0)
  sharp    the largest |theta| over the cell's edges (degrees): the sharpest edge, whatever
           its rest angle (tank-treading carries rim edges into the dimple)
  minA     the smallest triangle area over its rest area
  cos      the smallest cosine between a triangle's normal and its three vertices' summed
           normals (fix bloodlb/cell stops the run below 0)
Prints, at every --every-strain, the worst cell's values and the number of cells with an edge
sharper than 90 degrees; with --csv, every frame's worst values and medians over cells. quality() is the function the tests use."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import numpy as np  # noqa: E402

from bloodlb import read_dump  # noqa: E402


def read_data(path):
    """x0 (N,3) of the atoms in id order (ids must be 1..N), and the triangles and edges
    (Angles and Dihedrals rows, zero-based atom indices) of a bloodlb/membrane data file."""
    lines = open(path).read().splitlines()
    heads = {l.split("#")[0].strip(): k for k, l in enumerate(lines)}

    def section(name, ncol):
        if name not in heads:
            return np.zeros((0, ncol))
        i = heads[name] + 1
        while not lines[i].strip():
            i += 1
        rows = []
        while i < len(lines) and lines[i].strip():
            rows.append([float(v) for v in lines[i].split()[:ncol]])
            i += 1
        return np.array(rows)

    atoms = section("Atoms", 10)
    atoms = atoms[np.argsort(atoms[:, 0])]
    if not np.array_equal(atoms[:, 0], np.arange(1, len(atoms) + 1)):
        raise SystemExit(f"membrane_quality: {path}: atom ids must be 1..N")
    x0 = atoms[:, 7:10]
    mol = atoms[:, 1].astype(int)
    tri = section("Angles", 5)[:, 2:5].astype(int) - 1
    dih = section("Dihedrals", 6)[:, 2:6].astype(int) - 1
    return x0, mol, tri, dih


def _normals(X, tri):
    return np.cross(X[..., tri[:, 1], :] - X[..., tri[:, 0], :], X[..., tri[:, 2], :] - X[..., tri[:, 0], :])


def dihedral_theta(X, dih):
    """Signed angle between the outward normals of (i,j,k) and (k,j,l) (core/membrane.h)."""
    xi, xj, xk, xl = (X[..., dih[:, c], :] for c in range(4))
    nA = np.cross(xj - xi, xk - xi)
    nB = np.cross(xj - xk, xl - xk)
    e = xk - xj
    C = np.einsum("...i,...i->...", nA, nB)
    S = np.einsum("...i,...i->...", np.cross(nA, nB), e) / np.linalg.norm(e, axis=-1)
    return np.arctan2(S, C)


def quality(x0, mol, tri, dih, X):
    """Per frame (X: (T, N, 3) unwrapped positions) and cell: crease (deg), minA, cos, as
    (T, ncell) arrays; cells are the molecule IDs > 0 in increasing order."""
    X = np.asarray(X, float)
    if X.ndim == 2:
        X = X[None]
    cells = np.unique(mol[mol > 0])
    th0 = dihedral_theta(x0, dih)
    A0 = 0.5 * np.linalg.norm(_normals(x0, tri), axis=-1)
    th = dihedral_theta(X, dih)
    dev = np.degrees(np.abs(np.angle(np.exp(1j * (th - th0)))))    # (T, E)
    sharp = np.degrees(np.abs(th))
    n = _normals(X, tri)                                                                 # (T, F, 3)
    A = 0.5 * np.linalg.norm(n, axis=-1)
    vn = np.zeros(X.shape)
    for c in range(3):
        np.add.at(vn, (slice(None), tri[:, c]), n)
    s = vn[:, tri[:, 0]] + vn[:, tri[:, 1]] + vn[:, tri[:, 2]]
    cos = np.einsum("tfi,tfi->tf", n, s) / np.maximum(1e-300, np.linalg.norm(n, axis=-1) * np.linalg.norm(s, axis=-1))
    tcell, ecell = mol[tri[:, 0]], mol[dih[:, 0]]
    out = {k: np.zeros((len(X), len(cells))) for k in ("crease", "sharp", "minA", "cos")}
    for m, c in enumerate(cells):
        e, f = ecell == c, tcell == c
        out["crease"][:, m] = dev[:, e].max(axis=1)
        out["sharp"][:, m] = sharp[:, e].max(axis=1)
        out["minA"][:, m] = (A[:, f] / A0[f]).min(axis=1)
        out["cos"][:, m] = cos[:, f].min(axis=1)
    out["cells"] = cells
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True)
    ap.add_argument("--dump", required=True)
    ap.add_argument("--strain-per-step", type=float, default=None, help="gdot dt (default: report steps)")
    ap.add_argument("--every-strain", type=float, default=1.0)
    ap.add_argument("--csv", default=None)
    a = ap.parse_args(argv)
    x0, mol, tri, dih = read_data(a.data)
    steps, D = read_dump(a.dump)
    if not len(steps):
        raise SystemExit(f"membrane_quality: {a.dump} has no frames")
    X = D[:, :, -3:]
    if X.shape[1] < len(x0):     # a dump of the cells only: the first atoms
        x0, mol = x0[:X.shape[1]], mol[:X.shape[1]]
        keep = lambda t: np.all(t < X.shape[1], axis=1)    # noqa: E731
        tri, dih = tri[keep(tri)], dih[keep(dih)]
    q = quality(x0, mol, tri, dih, X)
    t = steps * a.strain_per_step if a.strain_per_step else steps.astype(float)
    unit = "strain" if a.strain_per_step else "step"
    print(f"{unit:>8} {'crease':>7} {'cell':>4} {'sharp':>6} {'>90':>4} {'minA':>6} {'cos':>7} {'cell':>4}")
    nxt = t[0]
    for k in range(len(t)):
        if t[k] + 1e-9 < nxt and k != len(t) - 1:
            continue
        nxt = t[k] + a.every_strain
        cr, sh, mi, co = q["crease"][k], q["sharp"][k], q["minA"][k], q["cos"][k]
        print(f"{t[k]:8.3f} {cr.max():7.1f} {q['cells'][cr.argmax()]:4d} {sh.max():6.1f} {int((sh > 90).sum()):4d} "
              f"{mi.min():6.3f} {co.min():7.3f} {q['cells'][co.argmin()]:4d}")
    if a.csv:
        with open(a.csv, "w") as f:
            f.write(f"{unit},crease_max,crease_median,sharp_max,sharp_median,cells_sharp_over_90,minA,cos_min\n")
            for k in range(len(t)):
                f.write(f"{t[k]:.6g},{q['crease'][k].max():.4g},{np.median(q['crease'][k]):.4g},"
                        f"{q['sharp'][k].max():.4g},{np.median(q['sharp'][k]):.4g},{int((q['sharp'][k] > 90).sum())},"
                        f"{q['minA'][k].min():.4g},{q['cos'][k].min():.4g}\n")
    return q


if __name__ == "__main__":
    main()
