#!/usr/bin/env python3
"""Packer (python/bloodlb_pack.py): N biconcave cells from a mesh tool molecule file at random
positions and orientations without overlap in a periodic box, plus nanoparticles outside every
cell, written as a LAMMPS data file (atom_style bloodlb/membrane).

  blood_pack.py --mol rbc642.mol --box 42.667 42.667 26.667 --phi 0.4 [--cells N]
                [--nps 5000] [--np-margin 0.06] [--clearance 0.1] [--seed 1]
                [--masses 1.0 1.0] --out blood.data [--png packed.png]

Without --cells, N = round(phi V_box / V_mesh); the mesh is then scaled so that phi is exact.
See doc/blood_scene.rst."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import numpy as np  # noqa: E402

import bloodlb_pack as bp  # noqa: E402


def picture(path, p, tri, nps=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    Xc = bp.cell_vertices(p)
    L = p["box"]
    fig = plt.figure(figsize=(11, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    cmap = plt.get_cmap("tab20")
    polys, colors = [], []
    for k, x in enumerate(Xc):
        shift = np.floor(x.mean(axis=0) / L) * L        # each cell drawn at its image nearest the box
        polys.append((x - shift)[tri])
        colors += [cmap(k % 20)] * len(tri)
    ax.add_collection3d(Poly3DCollection(np.concatenate(polys), facecolors=colors, edgecolor="none"))
    ax.set_xlim(0, L[0]); ax.set_ylim(0, L[1]); ax.set_zlim(0, L[2])
    ax.set_box_aspect(tuple(L))    # (matplotlib scales an array argument in place)
    ax.set_xlabel("x (um)"); ax.set_ylabel("y (um)"); ax.set_zlabel("z (um)")
    ax.set_title(f"{p['n_cells']} cells, phi = {p['phi']:.3f}")
    # mid-plane section: the cells' outlines cut at z = Lz/2 (every periodic image), and NPs near it
    ax2 = fig.add_subplot(1, 2, 2)
    z0 = 0.5 * L[2]
    from matplotlib.collections import LineCollection
    segs, cols = [], []
    for k, x in enumerate(Xc):
        for iz in (-1, 0, 1):
            t = x[tri] + [0, 0, iz * L[2]]
            t = t[(t[..., 2].min(axis=1) < z0) & (t[..., 2].max(axis=1) > z0)]
            for tr in t:
                pts = [tr[a] + (z0 - tr[a, 2]) / (tr[b, 2] - tr[a, 2]) * (tr[b] - tr[a])
                       for a, b in ((0, 1), (1, 2), (2, 0)) if (tr[a, 2] - z0) * (tr[b, 2] - z0) < 0]
                if len(pts) == 2:
                    seg = np.array(pts)[:, :2]
                    shift = np.floor(seg.mean(axis=0) / L[:2]) * L[:2]
                    for ix in (-1, 0, 1):
                        for iy in (-1, 0, 1):
                            segs.append(seg - shift + [ix * L[0], iy * L[1]])
                            cols.append(cmap(k % 20))
    ax2.add_collection(LineCollection(segs, colors=cols, linewidths=0.8))
    if nps is not None and len(nps):
        near = np.abs(nps[:, 2] - z0) < 0.5
        ax2.plot(nps[near, 0], nps[near, 1], ".", ms=1.5, color="k")
    ax2.set_xlim(0, L[0]); ax2.set_ylim(0, L[1]); ax2.set_aspect("equal")
    ax2.set_xlabel("x (um)"); ax2.set_ylabel("y (um)")
    ax2.set_title("section z = Lz/2 (NPs within 0.5 um)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mol", required=True, help="cell mesh (build/rbc_mesh output)")
    ap.add_argument("--box", type=float, nargs=3, required=True, help="box lengths (um)")
    ap.add_argument("--phi", type=float, required=True, help="volume fraction of cells")
    ap.add_argument("--cells", type=int, default=None)
    ap.add_argument("--nps", type=int, default=0)
    ap.add_argument("--np-margin", type=float, default=0.06, help="NP centre to membrane, at least (um)")
    ap.add_argument("--clearance", type=float, default=0.1, help="membrane to membrane, at least (um)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--masses", type=float, nargs=2, default=(1.0, 1.0), help="vertex and NP mass")
    ap.add_argument("--out", required=True)
    ap.add_argument("--png", default=None)
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    X, topo = bp.read_molecule(a.mol)
    tri = topo["angles"][:, 1:]
    V = bp.mesh_volume(X - X.mean(axis=0), tri)
    n = a.cells if a.cells is not None else round(a.phi * np.prod(a.box) / V)
    try:
        p = bp.pack(X, tri, n, a.box, phi=a.phi, seed=a.seed, clearance=a.clearance,
                    log=None if a.quiet else lambda s: print(s, flush=True))
        nps = bp.place_nps(p, a.nps, a.np_margin, seed=a.seed + 1) if a.nps else None
    except bp.PackError as e:
        raise SystemExit(f"blood_pack: {e}")
    bp.write_data(a.out, p, topo, nps, masses=a.masses)
    print(f"packed {n} cells of {len(X)} vertices (mesh scale {p['scale']:.6f}) at phi = {p['phi']:.6f} "
          f"in {p['seconds']:.1f} s ({p['iterations']} iterations), clearance {a.clearance} um "
          f"(kept {p['margin']:.4f} from the smooth shape), {a.nps} NPs; wrote {a.out}")
    if a.png:
        picture(a.png, p, tri, nps)
        print(f"wrote {a.png}")
    return p


if __name__ == "__main__":
    main()
