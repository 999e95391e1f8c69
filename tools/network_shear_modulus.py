#!/usr/bin/python3
"""Linear shear modulus of an irregular, stress-free spring network, as the membrane mapping
builds it (bond_style wlc/pow with per-bond rest lengths): every bond i has its own rest length
l_i and, at rest, the stiffness k_i = k_ref <l> / l_i of a WLC+POW spring whose persistence
length was mapped from mu0 with the mean rest length <l> (both terms scale as 1/l_i).

A flat periodic triangular network with randomly displaced nodes (rest state = displaced state,
so it is stress-free) is sheared by a small simple shear; the energy is computed exactly in the
linear regime twice: affinely (nodes follow the shear) and relaxed (the nodes' non-affine
displacements solve H u = -b). For the regular network both equal mu0; the affine value of an
irregular one is mu0 (<l> / l_A)^2 (l_A: the edge of equilateral triangles of the same total
area), and relaxation can only lower it.

  tools/network_shear_modulus.py [--n 24] [--jitter 0 0.03 0.06 0.09] [--seed 1]
"""
import argparse

import numpy as np


def network(n, jitter, rng):
    """Periodic n x n triangular lattice (unit edge) with nodes displaced by jitter * N(0, 1)."""
    h = np.sqrt(3.0) / 2.0
    box = np.array([n, n * h])
    pos = np.array([[i + 0.5 * (j % 2), j * h] for j in range(n) for i in range(n)])
    pos += jitter * rng.standard_normal(pos.shape)
    idx = lambda i, j: (j % n) * n + (i % n)
    bonds, tris = set(), []
    for j in range(n):
        for i in range(n):
            up = [(i, j + 1), (i - 1, j + 1)] if j % 2 == 0 else [(i + 1, j + 1), (i, j + 1)]
            for nb in [(i + 1, j)] + up:
                bonds.add(tuple(sorted((idx(i, j), idx(*nb)))))
            tris.append((idx(i, j), idx(i + 1, j), idx(*up[0])))
            tris.append((idx(i, j), idx(*up[0]), idx(*up[1])))
    return pos, box, sorted(bonds), tris


def moduli(pos, box, bonds, tris, mu0=1.0):
    def sep(i, j):
        d = pos[j] - pos[i]
        return d - box * np.round(d / box)    # minimum image: the rest state is periodic

    vec = np.array([sep(i, j) for i, j in bonds])
    l = np.linalg.norm(vec, axis=1)
    e = vec / l[:, None]
    area = sum(0.5 * abs(np.cross(sep(a, b), sep(a, c))) for a, b, c in tris)
    l_area = np.sqrt(4.0 * area / (np.sqrt(3.0) * len(tris)))
    # regular network: mu = sqrt(3) k / 4, so the reference stiffness for mu0 is 4 mu0 / sqrt(3)
    k = 4.0 * mu0 / np.sqrt(3.0) * l.mean() / l
    # simple shear gamma: bond i stretches by gamma e_x e_y l; per unit gamma^2:
    s = e[:, 0] * e[:, 1] * l
    e_aff = 0.5 * np.sum(k * s * s)
    nn = len(pos)
    H = np.zeros((2 * nn, 2 * nn))
    b = np.zeros(2 * nn)
    for (i, j), kk, ee, ss in zip(bonds, k, e, s):
        m = kk * np.outer(ee, ee)
        for p, q, sign in ((i, i, 1), (j, j, 1), (i, j, -1), (j, i, -1)):
            H[2 * p:2 * p + 2, 2 * q:2 * q + 2] += sign * m
        b[2 * j:2 * j + 2] += kk * ss * ee
        b[2 * i:2 * i + 2] -= kk * ss * ee
    # H is singular only for the two rigid translations, which b does not excite
    u = np.linalg.lstsq(H, -b, rcond=None)[0]
    e_rel = e_aff + 0.5 * b @ u
    # E = mu A gamma^2 / 2 for simple shear
    return dict(spread=l.std() / l.mean(), aff=2 * e_aff / area / mu0, rel=2 * e_rel / area / mu0,
                predicted=(l.mean() / l_area) ** 2)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=24, help="lattice size (n x n nodes)")
    ap.add_argument("--jitter", type=float, nargs="+", default=[0.0, 0.03, 0.06, 0.09],
                    help="node displacement, in edge lengths")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    print(f"{'jitter':>7} {'edge std':>9} {'mu_affine/mu0':>14} {'(<l>/l_A)^2':>12} {'mu_relaxed/mu0':>15}")
    for jit in a.jitter:
        r = moduli(*network(a.n, jit, rng))
        print(f"{jit:7.3f} {r['spread']:9.3f} {r['aff']:14.4f} {r['predicted']:12.4f} {r['rel']:15.4f}")


if __name__ == "__main__":
    main()
