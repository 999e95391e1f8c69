#!/usr/bin/env python3
"""Long-time diffusion tensor from the non-affine displacements of compute msd/nonaffine.

Input: a LAMMPS text dump with columns `id c_ID[1] c_ID[2] c_ID[3]` (the per-atom non-affine
displacement since the compute was defined), written every N steps. For every lag L the
covariance C_ij(L) of the displacement over windows [t0, t0+L] is averaged over all atoms and all
time origins t0; D_ij = (1/2) dC_ij/dL from a straight-line fit over the long-time window of lags.
The uncertainty is the spread of D_ij over independent blocks of the trajectory (std/sqrt(B)).

  msd_diffusion.py dump.file --dt 0.001 [--db 3.78] [--window 0.3 1.0] [--blocks 5] [--png msd.png]

--window gives the fitted lags as fractions of the largest lag (default: 0.3 to 1.0 of a quarter
of the run). With --db the tensor is also printed as D_ij / D_B."""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from bloodlb import read_dump  # noqa: E402,F401  (steps and id-ordered columns of every frame)

PAIRS = [("xx", 0, 0), ("yy", 1, 1), ("zz", 2, 2), ("xy", 0, 1), ("xz", 0, 2), ("yz", 1, 2)]


def covariance(X, lags):
    """C[L, p] averaged over atoms and all origins, means over atoms removed per window."""
    out = np.zeros((len(lags), 6))
    for li, L in enumerate(lags):
        d = X[L:] - X[:-L]                      # (origins, N, 3)
        d = d - d.mean(axis=1, keepdims=True)
        for p, (_, a, b) in enumerate(PAIRS):
            out[li, p] = (d[..., a] * d[..., b]).mean()
    return out


def diffusion(X, dt_frame, lo, hi):
    nmax = max(2, (len(X) - 1) // 4)
    lags = np.arange(1, nmax + 1)
    C = covariance(X, lags)
    t = lags * dt_frame
    sel = (lags >= lo * nmax) & (lags <= hi * nmax)
    if sel.sum() < 2:
        sel = lags >= lags[len(lags) // 2]
    D = np.array([np.polyfit(t[sel], C[sel, p], 1)[0] / 2.0 for p in range(6)])
    return t, C, D


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dump")
    ap.add_argument("--dt", type=float, required=True, help="LAMMPS timestep (time units)")
    ap.add_argument("--db", type=float, default=None, help="Brownian diffusivity for D/D_B")
    ap.add_argument("--window", type=float, nargs=2, default=(0.3, 1.0))
    ap.add_argument("--blocks", type=int, default=5)
    ap.add_argument("--png", default=None)
    a = ap.parse_args()
    steps, X = read_dump(a.dump)
    if len(steps) < 8:
        sys.exit("msd_diffusion: need at least 8 frames")
    dt_frame = (steps[1] - steps[0]) * a.dt
    t, C, D = diffusion(X, dt_frame, *a.window)
    B = a.blocks
    size = len(X) // B
    Db = np.array([diffusion(X[b * size:(b + 1) * size + 1], dt_frame, *a.window)[2] for b in range(B)])
    err = Db.std(axis=0, ddof=1) / np.sqrt(B)
    print(f"frames {len(steps)}, atoms {X.shape[1]}, lag window {a.window[0]}-{a.window[1]} of {t[-1]:.6g}")
    for p, (name, _, _) in enumerate(PAIRS):
        line = f"D_{name} = {D[p]:.6e} +- {err[p]:.1e}"
        if a.db:
            line += f"   D_{name}/D_B = {D[p] / a.db:.4f} +- {err[p] / a.db:.4f}"
        print(line)
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for p, (name, _, _) in enumerate(PAIRS[:3]):
            ax.loglog(t, C[:, p], label=f"<{name}>")
        ax.loglog(t, np.abs(C[:, 3]), "--", label="|<xy>|")
        if a.db:
            ax.loglog(t, 2 * a.db * t, "k:", label="2 D_B t")
        ax.set_xlabel("lag time")
        ax.set_ylabel("non-affine displacement covariance")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=120)
        print(f"wrote {a.png}")
    return D, err


if __name__ == "__main__":
    main()
