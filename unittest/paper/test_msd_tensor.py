"""Long-time diffusion tensor (tools/msd_diffusion.py, tensor()): synthetic non-affine
trajectories with a known anisotropic D (off-diagonal xy and xz) after a transient of another D.
The tool recovers D within its error bar once the transient is dropped, and does not without
dropping it; over 40 independent trajectories its error bars have the coverage they claim
(z-scores of mean 0 and spread 1); the command line reads a dump and prints the same numbers."""
import os
import re
import subprocess
import sys

import numpy as np

import bloodlb
from bloodlb import Checks
from msd_diffusion import PAIRS, tensor

a = bloodlb.parse_args(("--rbc-mesh", "the mesh tool (unused)"))
c = Checks()
D = np.array([[2.0, -0.6, 0.15], [-0.6, 1.0, 0.0], [0.15, 0.0, 0.7]])
DT = 0.5


def trajectory(rng, n, frames, transient=0, Dt=None):
    """Cumulative displacements (frames, n, 3) with increment covariance 2 D dt; the first
    `transient` increments with Dt instead."""
    inc = rng.normal(size=(frames - 1, n, 3)) @ np.linalg.cholesky(2 * D * DT).T
    if transient:
        inc[:transient] = rng.normal(size=(transient, n, 3)) @ np.linalg.cholesky(2 * Dt * DT).T
    return np.concatenate([np.zeros((1, n, 3)), np.cumsum(inc, axis=0)])


true = np.array([D[i, j] for _, i, j in PAIRS])
rng = np.random.default_rng(11)
X = trajectory(rng, 200, 901, transient=100, Dt=5 * D)
r = tensor(X, DT, skip=100, lags=(5, 40), blocks=8)
z = (r["D"] - true) / r["err"]
c.check(np.all(np.abs(z) < 3), "after the transient, D within 3 error bars: " +
        ", ".join(f"{n} {d:.3f}+-{e:.3f} ({t:g})" for (n, _, _), d, e, t in zip(PAIRS, r["D"], r["err"], true)))
c.check(np.all(r["err"][:3] < 0.05 * np.diag(D)), f"error bars of the diagonal below 5% ({(r['err'][:3] / np.diag(D)).round(4)})")
r0 = tensor(X, DT, skip=0, lags=(5, 40), blocks=8)
c.check(r0["D"][0] > 1.2 * true[0], f"with the transient kept, D_xx is off by more than 20%: {r0['D'][0]:.3f} +- {r0['err'][0]:.3f}")

zs = []
for k in range(40):
    Xk = trajectory(np.random.default_rng(100 + k), 100, 401)
    rk = tensor(Xk, DT, lags=(2, 10), blocks=8)
    zs.append((rk["D"] - true) / rk["err"])
zs = np.array(zs).ravel()
# 8 blocks: z follows Student's t with 7 degrees of freedom, rms sqrt(7/5) = 1.18
c.check(abs(zs.mean()) < 0.25 and 0.9 < np.sqrt((zs ** 2).mean()) < 1.5,
        f"error-bar coverage over 40 trajectories x 6 components: mean z {zs.mean():.3f}, rms z {np.sqrt((zs ** 2).mean()):.3f} (t_7: 1.18)")

# the command line on a dump of compute msd/nonaffine's per-atom columns, lags in strain units
dump = os.path.join(a.workdir, "dump.na")
gdot, every = 0.01, 10
with open(dump, "w") as f:
    for k, frame in enumerate(X):
        f.write(f"ITEM: TIMESTEP\n{k * every}\nITEM: NUMBER OF ATOMS\n{len(frame)}\nITEM: BOX BOUNDS pp pp pp\n"
                "0 1\n0 1\n0 1\nITEM: ATOMS id c_msd[1] c_msd[2] c_msd[3]\n")
        f.write("".join(f"{i + 1} {x[0]:.12g} {x[1]:.12g} {x[2]:.12g}\n" for i, x in enumerate(frame)))
frame_strain = gdot * DT    # --dt is the timestep: a frame is `every` steps of DT / every
out = subprocess.run([sys.executable, os.path.join(bloodlb.TOOLS, "msd_diffusion.py"), dump, "--dt", str(DT / every),
                      "--gdot", str(gdot), "--skip", str(100 * frame_strain), "--lags", str(5 * frame_strain),
                      str(40 * frame_strain), "--blocks", "8", "--db", "2.0"], capture_output=True, text=True)
vals = [float(v) for v in re.findall(r"D_\w\w = (\S+) \+-", out.stdout)]
c.check(out.returncode == 0 and len(vals) == 6 and np.allclose(vals, r["D"], rtol=1e-5),
        f"CLI (--skip/--lags in strain) prints the same tensor: {out.stdout.splitlines()[:1]} {out.stderr[-300:]}")
bad = subprocess.run([sys.executable, os.path.join(bloodlb.TOOLS, "msd_diffusion.py"), dump, "--dt", str(DT / every),
                      "--lags", "0", "1e9"], capture_output=True, text=True)
c.check(bad.returncode != 0 and "lags must satisfy" in bad.stderr, f"bad lags: {bad.stderr.strip()}")
c.finish()
