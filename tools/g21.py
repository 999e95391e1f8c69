#!/usr/bin/env python3
"""RBC-NP partial pair distribution g21 (the paper's Appendix B), projected on the xy, xz and yz
planes of each cell's frame, with block-averaged error bars.

For every frame and cell i, the NPs j in the cube of side L_b centred on the cell (periodic and
Lees-Edwards images by the triclinic minimum image; with cell orientations, in the cell's body
frame) add 1/n1^i at their offset r_j - r_i, n1^i being the NP number density around the cell:
the count in its cube over the cube's volume (the paper's L_b^3) less the cell's own volume when
volumes are given, which makes g21 -> 1 far from the cell also for one cell alone. The sum over
cells and frames divided by their number is g21(r); the projection on a plane averages it over
the slab |normal coordinate| < w (the paper's interval [-a2/4, a2/4]). Error bars: the spread of
g over contiguous blocks of frames (std/sqrt(B)).

  g21.py --cells dump.cells --nps dump.np [--lb 24] [--bins 48] [--slab 0.725] [--frame cell|lab]
         [--skip N] [--blocks 5] [--png g21.png]

dump.cells: dump custom of the membrane atoms with columns id mol xu yu zu (centres and principal
axes from the vertices; volumes from the mesh are not known there, so the paper's normalisation is
used); dump.np: dump custom id x y z of the NPs, same steps. See doc/blood_scene.rst."""
import argparse
import os
import sys

import numpy as np

PLANES = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0)}


def min_image(d, box):
    """Triclinic minimum image of offsets d (..., 3) in the box (Lx, Ly, Lz, xy) (xz = yz = 0)."""
    Lx, Ly, Lz, xy = box
    d = np.array(d, float)
    nz = np.round(d[..., 2] / Lz)
    d[..., 2] -= nz * Lz
    ny = np.round(d[..., 1] / Ly)
    d[..., 1] -= ny * Ly
    d[..., 0] -= ny * xy
    d[..., 0] -= np.round(d[..., 0] / Lx) * Lx
    return d


def _shifts(box):
    Lx, Ly, Lz, xy = box
    return np.array([[i * Lx + j * xy, j * Ly, k * Lz] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)])


def g21(centres, nps, boxes, lb=24.0, bins=48, slab=0.725, rotations=None, volumes=None, blocks=5):
    """centres (T, Nc, 3), nps (T, N1, 3), boxes (T, 4) = Lx, Ly, Lz, xy per frame; rotations
    (T, Nc, 3, 3) body -> lab (columns the cell's axes) or None for the lab frame; volumes (Nc,)
    or None. Returns dict(edges, g={plane: (bins, bins)}, err={plane: ...}) with the first
    coordinate of the plane along rows."""
    T = len(centres)
    if 2 * 0.5 * lb * np.sqrt(3) > 2 * np.min(np.asarray(boxes)[:, :3]) + 1e-9:
        raise ValueError(f"the sampling cube (L_b = {lb}) must fit in the box with one layer of images")
    if T < blocks or blocks < 2:
        raise ValueError(f"need at least 2 blocks and one frame per block (frames {T}, blocks {blocks})")
    half = 0.5 * lb
    edges = np.linspace(-half, half, bins + 1)
    pix = (edges[1] - edges[0]) ** 2 * 2 * slab
    acc = {p: np.zeros((T, bins, bins)) for p in PLANES}
    ncell = centres.shape[1]
    for t in range(T):
        for i in range(ncell):
            d = min_image(nps[t] - centres[t, i], boxes[t])
            # every periodic image in the cube: a turned cube, or one wider than half the box,
            # reaches past the nearest image (and may hold two images of one NP)
            d = (d[:, None, :] + _shifts(boxes[t])[None, :, :]).reshape(-1, 3)
            d = d[np.einsum("ij,ij->i", d, d) < 3 * half ** 2]
            if rotations is not None:
                d = d @ rotations[t, i]                 # components along the cell's axes
            d = d[np.all(np.abs(d) < half, axis=1)]
            if not len(d):
                continue
            n1 = len(d) / (lb ** 3 - (volumes[i] if volumes is not None else 0.0))
            for p, (u, v, w) in PLANES.items():
                s = np.abs(d[:, w]) < slab
                h, _, _ = np.histogram2d(d[s, u], d[s, v], bins=(edges, edges))
                acc[p][t] += h / (n1 * pix)
    out = dict(edges=edges, g={}, err={})
    size = T // blocks
    for p in PLANES:
        per = acc[p] / ncell
        gb = np.array([per[b * size:(b + 1) * size].mean(axis=0) for b in range(blocks)])
        out["g"][p] = gb.mean(axis=0)
        out["err"][p] = gb.std(axis=0, ddof=1) / np.sqrt(blocks)
        out.setdefault("blocks", {})[p] = gb
    return out


def read_frames(path):
    """A LAMMPS text dump: list of (box (Lx, Ly, Lz, xy), columns dict of id-sorted arrays)."""
    frames = []
    with open(path) as f:
        while True:
            line = f.readline()
            if not line:
                break
            if line.startswith("ITEM: NUMBER OF ATOMS"):
                n = int(f.readline())
            elif line.startswith("ITEM: BOX BOUNDS"):
                rows = [[float(v) for v in f.readline().split()] for _ in range(3)]
                xy = rows[0][2] if "xy" in line else 0.0
                # triclinic bounds include the tilt: xlo_bound = xlo + min(0, xy)
                lx = (rows[0][1] - max(0.0, xy)) - (rows[0][0] - min(0.0, xy))
                box = (lx, rows[1][1] - rows[1][0], rows[2][1] - rows[2][0], xy)
            elif line.startswith("ITEM: ATOMS"):
                cols = line.split()[2:]
                a = np.array([f.readline().split() for _ in range(n)], float).reshape(n, -1)
                a = a[np.argsort(a[:, cols.index("id")])]
                frames.append((box, {c: a[:, k] for k, c in enumerate(cols)}))
    return frames


def cell_frames(mol, x):
    """Centres (Nc, 3) and principal axes (Nc, 3, 3; columns by decreasing extent) of the cells
    given each vertex's molecule ID and unwrapped position."""
    ids = np.unique(mol)
    C, R = [], []
    for m in ids:
        y = x[mol == m]
        c = y.mean(axis=0)
        w, v = np.linalg.eigh(np.cov((y - c).T))
        v = v[:, ::-1]
        v[:, 2] *= np.sign(np.linalg.det(v))
        C.append(c)
        R.append(v)
    return np.array(C), np.array(R)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cells", required=True)
    ap.add_argument("--nps", required=True)
    ap.add_argument("--lb", type=float, default=24.0)
    ap.add_argument("--bins", type=int, default=48)
    ap.add_argument("--slab", type=float, default=2.9 / 4, help="half-width of the projection slab (um)")
    ap.add_argument("--frame", choices=("cell", "lab"), default="cell")
    ap.add_argument("--skip", type=int, default=0, help="frames to drop first")
    ap.add_argument("--blocks", type=int, default=5)
    ap.add_argument("--png", default=None)
    a = ap.parse_args(argv)
    cf, nf = read_frames(a.cells)[a.skip:], read_frames(a.nps)[a.skip:]
    if len(cf) != len(nf) or not cf:
        sys.exit(f"g21: the dumps have {len(cf)} and {len(nf)} frames after --skip (need the same, > 0)")
    cen, rot = zip(*[cell_frames(c["mol"], np.stack([c["xu"], c["yu"], c["zu"]], 1)) for _, c in cf])
    nps = np.array([np.stack([c["x"], c["y"], c["z"]], 1) for _, c in nf])
    try:
        r = g21(np.array(cen), nps, np.array([b for b, _ in nf]), lb=a.lb, bins=a.bins, slab=a.slab,
                rotations=np.array(rot) if a.frame == "cell" else None, blocks=a.blocks)
    except ValueError as e:
        sys.exit(f"g21: {e}")
    for p in PLANES:
        g = r["g"][p]
        print(f"g21 {p}: min {g.min():.3f} max {g.max():.3f} mean {g.mean():.3f}")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 3, figsize=(12, 4))
        e = r["edges"]
        for k, p in enumerate(PLANES):
            im = ax[k].pcolormesh(e, e, r["g"][p].T, cmap="viridis", vmin=0, vmax=max(2.0, r["g"][p].max()))
            ax[k].set_aspect("equal")
            ax[k].set_xlabel(f"{p[0]} (um)")
            ax[k].set_ylabel(f"{p[1]} (um)")
            ax[k].set_title(f"g21 {p} ({a.frame} frame)")
            fig.colorbar(im, ax=ax[k], shrink=0.8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=110)
        print(f"wrote {a.png}")
    return r


if __name__ == "__main__":
    main()
