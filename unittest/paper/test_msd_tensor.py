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

# the lag window from the data (tensor_linear): trajectories whose MSD is ballistic at short lags
# and linear beyond a crossover tau_c, different per axis (an integrated Ornstein-Uhlenbeck
# velocity, D_ou = s^2 tau_c, plus the white increments of D above): the window of each diagonal
# component starts past its crossover (there |d ln MSD / d ln lag - 1| ~ tau_c / lag), the
# fitted D is the long-time D_ou + D within its error bars, where a fixed short window is far
# off; a crossover beyond the longest lag is reported as no linear regime.
from msd_diffusion import linear_lags, tensor_linear  # noqa: E402


def ou_trajectory(rng, n, frames, tau, d_ou):
    """Cumulative displacements (frames, n, 3): per axis an OU velocity of correlation time tau
    (frames, DT = 1) and diffusivity d_ou, plus white increments of covariance 2 D."""
    tau, d_ou = np.asarray(tau, float), np.asarray(d_ou, float)
    f = np.exp(-1.0 / tau)
    sd = np.sqrt(d_ou / tau)                    # stationary velocity spread: D_ou = sd^2 tau
    v = rng.normal(size=(n, 3)) * sd
    inc = rng.normal(size=(frames - 1, n, 3)) @ np.linalg.cholesky(2 * D).T
    for k in range(frames - 1):
        inc[k] += v
        v = f * v + np.sqrt(1 - f * f) * sd * rng.normal(size=(n, 3))
    return np.concatenate([np.zeros((1, n, 3)), np.cumsum(inc, axis=0)])


TAU, DOU = (8.0, 3.0, 1.0), (10.0, 2.0, 0.5)
long_time = true + np.array([DOU[0], DOU[1], DOU[2], 0, 0, 0])
Xo = ou_trajectory(np.random.default_rng(5), 200, 4001, TAU, DOU)
ro = tensor_linear(Xo, 1.0, blocks=8)
zo = (ro["D"] - long_time) / ro["err"]
c.check(np.all(ro["linear"]), f"every component has a linear regime (windows {ro['lo']}-{ro['hi']} frames)")
c.check(ro["lo"][0] > ro["lo"][1] > ro["lo"][2] and np.all(ro["lo"][:3] >= 1.5 * np.array(TAU)),
        f"each diagonal window starts past its crossover, the slowest last (lo {ro['lo'][:3]}, tau_c {TAU})")
c.check(ro["lo"][3] == max(ro["lo"][0], ro["lo"][1]) and ro["lo"][5] == max(ro["lo"][1], ro["lo"][2]),
        f"off-diagonal windows: the later of their two axes' (lo {ro['lo']})")
c.check(np.all(np.abs(zo) < 3), "data-chosen windows: the long-time D within 3 error bars: " +
        ", ".join(f"{n} {d:.3f}+-{e:.3f} ({t:g})" for (n, _, _), d, e, t in zip(PAIRS, ro["D"], ro["err"], long_time)))
rs = tensor(Xo, 1.0, lags=(1, 4), blocks=8)
c.check(rs["D"][0] < 0.75 * long_time[0],
        f"a fixed short window (lags 1-4) misses the long-time D_xx by more than 25%: {rs['D'][0]:.2f} ({long_time[0]:g})")
wl = linear_lags(ou_trajectory(np.random.default_rng(6), 100, 2001, (400.0, 3.0, 1.0), (100.0, 2.0, 0.5)), blocks=8)
c.check(list(wl["linear"]) == [False, True, True, False, False, True],
        f"a crossover (400 frames) beyond the longest lag ({wl['hi']}): xx and its pairs have no linear regime ({wl['linear']})")
c.finish()
