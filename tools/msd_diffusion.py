#!/usr/bin/env python3
"""Long-time diffusion tensor from the non-affine displacements of compute msd/nonaffine.

Input: a LAMMPS text dump with columns `id c_ID[1] c_ID[2] c_ID[3]` (the per-atom non-affine
displacement since the compute was defined), written every N steps. For every lag L the
covariance C_ij(L) of the displacement over windows [t0, t0+L] is averaged over all atoms and all
time origins t0; D_ij = (1/2) dC_ij/dL from a straight-line fit over the long-time window of lags.
The uncertainty is the spread of D_ij over independent blocks of the trajectory (std/sqrt(B)).

  msd_diffusion.py dump.file --dt 0.001 [--db 3.78] [--window 0.3 1.0] [--blocks 5] [--png msd.png]
  msd_diffusion.py dump.file --dt 0.22 --gdot 1e-3 --skip 100 --lags 10 40 --blocks 8 --db 3.78e-6

--window gives the fitted lags as fractions of the largest lag (default: 0.3 to 1.0 of a quarter
of the run). The paper's long-time tensor (after a transient): --skip drops the start (in strain
units with --gdot, else in time units), --lags fits lags in [lo, hi] (the same units) and the
tensor is then the mean over --blocks contiguous blocks of what remains, each fitted over the same
lags, with the blocks' standard error (tensor() below). With --db the tensor is also printed as
D_ij / D_B."""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from bloodlb import read_dump  # noqa: E402,F401  (steps and id-ordered columns of every frame)

PAIRS = [("xx", 0, 0), ("yy", 1, 1), ("zz", 2, 2), ("xy", 0, 1), ("xz", 0, 2), ("yz", 1, 2)]


def covariance(X, lags):
    """C[L, p] averaged over atoms and all origins, means over atoms removed per window (a
    collective drift is not diffusion); N/(N-1) undoes the bias that removal makes."""
    out = np.zeros((len(lags), 6))
    n = X.shape[1]
    for li, L in enumerate(lags):
        d = X[L:] - X[:-L]                      # (origins, N, 3)
        d = d - d.mean(axis=1, keepdims=True)
        for p, (_, a, b) in enumerate(PAIRS):
            out[li, p] = (d[..., a] * d[..., b]).mean()
    return out * (n / (n - 1.0) if n > 1 else 1.0)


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


def tensor(X, dt_frame, skip=0, lags=None, blocks=8, window=(0.3, 1.0)):
    """Long-time diffusion tensor after a transient: frames [skip:] cut into `blocks` contiguous
    blocks, each fitted over the lags lags = (lo, hi) in frames (default: `window` of a quarter
    of a block), D the blocks' mean and err their standard error, both (6,) in PAIRS order.
    Fitting every block over the same lags makes the blocks' D independent, equally distributed
    estimates, so err is the error of their mean. Also returns the multi-origin covariances
    C (lags, 6) against lag time t over the whole remainder, for the MSD figure."""
    Y = X[skip:]
    size = (len(Y) - 1) // blocks
    if blocks < 2 or size < 4:
        raise ValueError(f"need at least 2 blocks of 4 frames after the transient (frames {len(Y)}, blocks {blocks})")
    lo, hi = lags if lags is not None else (max(1, int(window[0] * size / 4)), max(2, int(window[1] * size / 4)))
    if not (1 <= lo < hi <= size):
        raise ValueError(f"lags must satisfy 1 <= lo < hi <= block length {size} frames (got {lo}, {hi})")
    sel = np.arange(int(lo), int(hi) + 1)
    Db = []
    for b in range(blocks):
        C = covariance(Y[b * size:(b + 1) * size + 1], sel)
        Db.append([np.polyfit(sel * dt_frame, C[:, p], 1)[0] / 2.0 for p in range(6)])
    Db = np.array(Db)
    allags = np.unique(np.geomspace(1, max(2, (len(Y) - 1) // 2), 40).astype(int))
    return dict(D=Db.mean(axis=0), err=Db.std(axis=0, ddof=1) / np.sqrt(blocks), blocks=Db,
                lags=(int(lo), int(hi)), t=allags * dt_frame, C=covariance(Y, allags))


def local_exponent(t, C):
    """d ln C / d ln t of each column of C (lags, k) at the interior lags (centred differences
    over the neighbouring lags); nan where C is not positive."""
    with np.errstate(divide="ignore", invalid="ignore"):
        lc = np.log(np.where(C > 0, C, np.nan))
    lt = np.log(np.asarray(t, float))[:, None]
    return (lc[2:] - lc[:-2]) / (lt[2:] - lt[:-2])


def linear_lags(X, skip=0, blocks=8, tol=0.2, hi_frac=0.25, per_decade=10):
    """The lag window of each component where the MSD is linear in the lag (the long-time,
    diffusive regime), chosen from the data: hi = hi_frac of a block (frames), and for the
    diagonal components lo = the smallest lag from which the local exponent d ln C / d ln L of
    the multi-origin covariance over frames [skip:] stays within 1 +- tol up to hi; an
    off-diagonal component C_ij needs both C_ii and C_jj linear (lo the larger of theirs). A
    component without such a regime up to hi (still ballistic or super-diffusive) gets
    linear False and lo = hi / 2. Returns dict(lo (6,), hi, linear (6,), t_lags, alpha (lags, 3))
    in PAIRS order and frames."""
    Y = X[skip:]
    size = (len(Y) - 1) // blocks
    hi = max(4, int(hi_frac * size))
    if size < 4 or hi > size:
        raise ValueError(f"need at least 2 blocks of 4 frames after the transient (frames {len(Y)}, blocks {blocks})")
    grid = np.unique(np.geomspace(1, hi, max(4, int(per_decade * np.log10(hi)) + 1)).astype(int))
    C = covariance(Y, grid)[:, :3]
    alpha = local_exponent(grid, C)                 # at grid[1:-1]
    lo3, lin3 = np.zeros(3, int), np.zeros(3, bool)
    for p in range(3):
        bad = ~(np.abs(alpha[:, p] - 1.0) <= tol)    # (nan counts as bad)
        if len(bad) == 0 or bad[-1]:
            lo3[p] = hi // 2
            continue
        k = (np.nonzero(bad)[0].max() + 1) if bad.any() else 0
        lo3[p] = grid[1 + k]
        lin3[p] = lo3[p] <= hi // 2
        lo3[p] = min(lo3[p], hi // 2)
    lo = np.array([max(lo3[a], lo3[b]) for _, a, b in PAIRS])
    lin = np.array([lin3[a] and lin3[b] for _, a, b in PAIRS])
    return dict(lo=lo, hi=hi, linear=lin, t_lags=grid[1:-1], alpha=alpha)


def tensor_linear(X, dt_frame, skip=0, blocks=8, tol=0.2, hi_frac=0.25):
    """tensor() with each component fitted over its own linear lag window (linear_lags()):
    D, err (6,), the blocks' D (blocks, 6), the windows lo (6,), hi and linear (6,) in frames."""
    w = linear_lags(X, skip=skip, blocks=blocks, tol=tol, hi_frac=hi_frac)
    D, err, Db = np.zeros(6), np.zeros(6), np.zeros((blocks, 6))
    for lo in np.unique(w["lo"]):
        r = tensor(X, dt_frame, skip=skip, lags=(int(lo), w["hi"]), blocks=blocks)
        sel = w["lo"] == lo
        D[sel], err[sel], Db[:, sel] = r["D"][sel], r["err"][sel], r["blocks"][:, sel]
    return dict(D=D, err=err, blocks=Db, lo=w["lo"], hi=w["hi"], linear=w["linear"], alpha=w["alpha"],
                t_lags=w["t_lags"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dump")
    ap.add_argument("--dt", type=float, required=True, help="LAMMPS timestep (time units)")
    ap.add_argument("--db", type=float, default=None, help="Brownian diffusivity for D/D_B")
    ap.add_argument("--window", type=float, nargs=2, default=(0.3, 1.0))
    ap.add_argument("--blocks", type=int, default=5)
    ap.add_argument("--png", default=None)
    ap.add_argument("--gdot", type=float, default=None, help="shear rate: --skip and --lags in strain")
    ap.add_argument("--skip", type=float, default=None, help="transient to drop (time, or strain with --gdot)")
    ap.add_argument("--lags", type=float, nargs=2, default=None, help="fitted lags (time, or strain with --gdot)")
    a = ap.parse_args()
    steps, X = read_dump(a.dump)
    if len(steps) < 8:
        sys.exit("msd_diffusion: need at least 8 frames")
    dt_frame = (steps[1] - steps[0]) * a.dt
    if a.skip is not None or a.lags is not None:
        unit = dt_frame * (a.gdot if a.gdot else 1.0)     # one frame in the units of --skip/--lags
        try:
            r = tensor(X, dt_frame, skip=int(round((a.skip or 0.0) / unit)), blocks=a.blocks,
                       lags=None if a.lags is None else tuple(int(round(v / unit)) for v in a.lags))
        except ValueError as e:
            sys.exit(f"msd_diffusion: {e}")
        print(f"frames {len(steps)}, atoms {X.shape[1]}, transient {a.skip or 0} dropped, lags "
              f"{r['lags'][0]}-{r['lags'][1]} frames, {a.blocks} blocks")
        for p, (name, _, _) in enumerate(PAIRS):
            line = f"D_{name} = {r['D'][p]:.6e} +- {r['err'][p]:.1e}"
            if a.db:
                line += f"   D_{name}/D_B = {r['D'][p] / a.db:.4f} +- {r['err'][p] / a.db:.4f}"
            print(line)
        return r['D'], r['err']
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
