#!/usr/bin/python3
"""How far the number of lattice nodes inside a cell's mesh misses its volume (the lattice's own
error, which fix bloodlb/contrast's volume check allows for; doc/viscosity_contrast.rst).

For the mesh tool's cell (rbc_mesh --n N) at radius R0 (lattice spacings), at random placements
(a random sub-spacing offset; the disc's axis along z for half of them, a random orientation for
the others): the exact count of nodes inside (winding number, numpy) against the mesh volume,
and the ratio of the largest error to A dx / V.

  tools/lattice_volume_error.py [--rbc-mesh build/rbc_mesh] [--n 4 8] [--r0 4 5.8 8.7] [--count 30]
"""
import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from bloodlb import winding_number  # noqa: E402
from bloodlb_pack import read_molecule  # noqa: E402


def rotation(rng):
    w, x, y, z = (q := rng.normal(size=4)) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def count_error(X, tri):
    p = X[tri]
    V = abs(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6)
    A = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    lo, hi = np.floor(X.min(0)) - 1, np.ceil(X.max(0)) + 1
    g = np.stack(np.meshgrid(*[np.arange(lo[d], hi[d] + 1) for d in range(3)], indexing="ij"), -1).reshape(-1, 3)
    w = np.concatenate([winding_number(g[i:i + 4000], X, tri) for i in range(0, len(g), 4000)])
    return np.sum(w > 0.5) / V - 1, A / V


def main():
    root = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--rbc-mesh", default=os.path.join(root, "build", "rbc_mesh"))
    ap.add_argument("--n", type=int, nargs="+", default=[4, 8])
    ap.add_argument("--r0", type=float, nargs="+", default=[4.0, 5.8, 8.7])
    ap.add_argument("--count", type=int, default=30)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for n in a.n:
            mol = os.path.join(tmp, f"rbc{n}.mol")
            subprocess.run([a.rbc_mesh, "--n", str(n), "--out", mol], check=True, stdout=subprocess.PIPE)
            X0, topo = read_molecule(mol)
            X0, tri = X0 - X0.mean(0), topo["angles"][:, 1:]
            for r0 in a.r0:
                res = {0: [], 1: []}
                for k in range(a.count):
                    Q = np.eye(3) if k % 2 == 0 else rotation(rng)
                    e, av = count_error(X0 @ Q.T * (r0 / 3.91) + rng.uniform(0, 1, 3), tri)
                    res[k % 2].append(e)
                for kind, name in ((0, "axis along z"), (1, "random")):
                    e = np.array(res[kind])
                    worst = max(worst, np.abs(e).max() / av)
                    print(f"{len(X0)} vertices, R0 {r0:g} dx, {name:12s}: mean {e.mean():+.4f} (se "
                          f"{e.std(ddof=1) / np.sqrt(len(e)):.4f}), sd {e.std():.4f}, max |e| {np.abs(e).max():.4f}, "
                          f"A dx / V {av:.3f}, max |e| / (A dx / V) {np.abs(e).max() / av:.3f}", flush=True)
    print(f"largest |e| / (A dx / V): {worst:.3f}")


if __name__ == "__main__":
    main()
