"""RBC-NP pair distribution (tools/g21.py): NPs uniform in a periodic, sheared box outside one
fixed, tilted cell (the mesh tool's 162-vertex cell; inside decided by the mesh's winding number,
unittest/np/morsetest.py). In the cell's frame, g21 projected on xy, xz and yz is 1 in every
pixel that the slab holds no cell in, within its error bars (z-scores of mean 0 and spread ~1,
and the mean over those pixels within 3 of its error bars of 1), 0 where the slab lies inside the
cell; with the paper's normalisation (the cube's whole volume) the far value is 1/(1 - V/L_b^3)
instead; an NP set rotated with the cell gives the same g21 in the cell's frame."""
import os
import subprocess

import numpy as np

import bloodlb
import bloodlb_pack as bp
from g21 import PLANES, g21, min_image
from morsetest import Checks, read_mol, winding_number

a = bloodlb.parse_args(("--rbc-mesh", "the mesh tool"))
c = Checks()
mol = os.path.join(a.workdir, "rbc162.mol")
subprocess.run([a.rbc_mesh, "--n", "4", "--out", mol], check=True, stdout=subprocess.PIPE)
X, T = read_mol(mol)
X = X - X.mean(axis=0)
V = bp.mesh_volume(X, T)
rng = np.random.default_rng(5)
R = bp.random_rotations(rng, 1)[0]
box = (30.0, 30.0, 30.0, 4.0)            # tilted: offsets cross the sheared boundary
centre = np.array([3.0, 29.0, 1.0])      # near corners, so the cube wraps
Y = X @ R.T                               # cell mesh about its centre, in the lab frame
LB, BINS, SLAB, FRAMES, N1 = 24.0, 24, 0.725, 120, 30000


def frame(rng):
    s = rng.uniform(0, 1, (N1, 3))
    P = np.stack([s[:, 0] * box[0] + s[:, 1] * box[3], s[:, 1] * box[1], s[:, 2] * box[2]], axis=1)
    d = min_image(P - centre, box)
    near = np.linalg.norm(d, axis=1) < 4.2
    inside = np.zeros(len(P), bool)
    inside[near] = winding_number(d[near], Y, T) > 0.5
    return P[~inside]


nps = [frame(rng) for _ in range(FRAMES)]
n = min(len(p) for p in nps)
nps = np.array([p[:n] for p in nps])
cen = np.tile(centre, (FRAMES, 1, 1))
rots = np.tile(R, (FRAMES, 1, 1, 1))
boxes = np.tile(box, (FRAMES, 1))
r = g21(cen, nps, boxes, lb=LB, bins=BINS, slab=SLAB, rotations=rots, volumes=np.array([V]), blocks=8)

# pixel classes from the smooth cell (the mesh is within 0.09 um of it): sample each pixel's slab
e = r["edges"]
sh = bp.shape()
prof = np.hypot(X[:, 0], X[:, 1]).max() / bp.R0
u = (np.arange(4) + 0.5) / 4
w = np.linspace(-SLAB, SLAB, 7)
zs, insides, outs = [], 0, 0
far_g, far_n = [], 0
for p, (iu, iv, iw) in PLANES.items():
    g, err = r["g"][p], r["err"][p]
    cls = np.zeros((BINS, BINS), int)
    for i in range(BINS):
        for j in range(BINS):
            q = np.array([[e[i] + uu * (e[1] - e[0]), e[j] + vv * (e[1] - e[0]), ww] for uu in u for vv in u for ww in w])
            pts = np.zeros_like(q)
            pts[:, iu], pts[:, iv], pts[:, iw] = q[:, 0], q[:, 1], q[:, 2]
            sd = sh.distance(pts / prof)[0] * prof
            cls[i, j] = 1 if sd.min() > 0.15 else (-1 if sd.max() < -0.15 else 0)
    o = cls == 1
    zs.append(((g - 1) / err)[o])
    far_g.append(r["blocks"][p][:, o])
    insides = max(insides, np.abs(g[cls == -1]).max() if (cls == -1).any() else 0.0)
    outs += o.sum()
    c.check((cls == -1).any() and np.all(g[cls == -1] == 0), f"g21 {p}: 0 in the {(cls == -1).sum()} pixels inside the cell")
zs = np.concatenate(zs)
c.check(abs(zs.mean()) < 0.15 and 0.8 < np.sqrt((zs ** 2).mean()) < 1.35,
        f"g21 = 1 outside within error bars: {outs} pixels, mean z {zs.mean():.3f}, rms z {np.sqrt((zs ** 2).mean()):.3f}")
blockmean = np.concatenate(far_g, axis=1).mean(axis=1)     # per block, mean over outside pixels
m, em = blockmean.mean(), blockmean.std(ddof=1) / np.sqrt(len(blockmean))
c.check(abs(m - 1) < 3 * em and em < 0.003, f"mean over outside pixels {m:.5f} +- {em:.5f} (1 expected)")

# the paper's normalisation: n1 = count / L_b^3, so the far value is 1 / (1 - V / L_b^3)
rp = g21(cen, nps, boxes, lb=LB, bins=BINS, slab=SLAB, rotations=rots, volumes=None, blocks=8)
ratio = np.mean([(rp["g"][p] / np.where(r["g"][p] > 0, r["g"][p], 1.0))[r["g"][p] > 0].mean() for p in PLANES])
c.check(abs(ratio * (1 - V / LB ** 3) - 1) < 1e-12, f"paper's normalisation: far value x (1 - V/L_b^3) = {ratio * (1 - V / LB ** 3):.15f}")

# the cell frame: the same NPs and cell turned by another rotation Q give the same g21
Q = bp.random_rotations(np.random.default_rng(9), 1)[0]
nq = np.array([centre + min_image(f - centre, box) @ Q.T for f in nps[:16]])
big = (1e3, 1e3, 1e3, 0.0)            # (rotated offsets leave the sheared box: use an open one)
r1 = g21(cen[:16], np.array([centre + min_image(f - centre, box) for f in nps[:16]]), np.tile(big, (16, 1)),
         lb=LB, bins=BINS, slab=SLAB, rotations=rots[:16], volumes=np.array([V]), blocks=4)
r2 = g21(cen[:16], nq, np.tile(big, (16, 1)), lb=LB, bins=BINS, slab=SLAB,
         rotations=np.tile(Q @ R, (16, 1, 1, 1)), volumes=np.array([V]), blocks=4)
dev = max(np.abs(r1["g"][p] - r2["g"][p]).max() for p in PLANES)
c.check(dev < 1e-9, f"g21 in the cell's frame does not depend on the cell's orientation ({dev:.1e})")
c.finish()
