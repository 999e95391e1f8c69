"""fix bloodlb/contrast's volume check at 162 vertices: the indicator counts exactly the lattice
nodes inside the faceted mesh, and what that count misses of the mesh volume is the lattice's own
error, which the check's tolerance must allow for.

A 162-vertex cell (rbc_mesh --n 4, radius R0 = 5.8 lattice spacings, the blood demo's size) at 8
placements in a 20^3 box (random sub-spacing offsets; the disc's axis along z for half of them,
as packed cells start, a random orientation for the others), `check 1`, `run 0`:
1. Exact: the number of flagged nodes equals an independent count by numpy (winding number of
   the mesh around every node) at every placement, and the fix's reported relative volume
   error equals numpy's |N dx^3 / V - 1| to round-off.
2. The lattice's error is real and placement-dependent: at some placement it exceeds the old
   flat 2% (so that 2% was the tolerance's wrong assumption, not an indicator fault), and its
   mean over the placements is zero within 3 standard errors (a counting bias, e.g. a node on
   both ends of a run, would be +10% and more here).
3. Every placement passes the check with its tolerance max(2%, 0.15 A dx / V).
4. The check still fails where the lattice cannot represent a cell: a slab 1.5 spacings thick
   whose faces straddle one node layer (64 nodes for a volume of 96: 33% off, beyond its
   tolerance of 27.5%) stops the run with an ERROR naming the cell, on 1 and 2 ranks.
"""
import os
import subprocess

import numpy as np
from bloodlb import winding_number
from bloodlb_pack import read_molecule
from celltest import header, parse_args, write_data
from lbtest import Checks, run_lammps, thermo

a = parse_args(mesh_tool=True)
ck = Checks()
L, R0 = 20, 5.8
mol = os.path.join(a.workdir, "rbc4.mol")
subprocess.run([a.rbc_mesh, "--n", "4", "--scale", repr(R0 / 3.91), "--out", mol], check=True, stdout=subprocess.PIPE)
X0, topo = read_molecule(mol)
X0 = X0 - X0.mean(0)
tri = topo["angles"][:, 1:]
nodes = np.stack(np.meshgrid(*[np.arange(L) + 0.5] * 3, indexing="ij"), -1).reshape(-1, 3)


def rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def contrast_run(name, X, T, nranks=1, expect=None):
    write_data(os.path.join(a.workdir, f"{name}.data"), [{"x": X, "tri": T}], ((L, L, L), 0.0))
    s = header(f"{name}.data").replace("boundary p p p", "boundary p p p\nprocessors * * *")
    s += """timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau 1.0
fix ct all bloodlb/contrast fluid fl lambda 5 check 1
thermo_style custom step f_ct[1] f_ct[2] f_ct[3]
thermo_modify format float %.17g
run 0
"""
    if expect:
        return ck.error(a.lmp, a.workdir, s, name, expect, np_=nranks)
    return thermo(run_lammps(a.lmp, a.workdir, s, name, np_=nranks))[-1]


rng = np.random.default_rng(7)
errs, tols = [], []
for k in range(8):
    Q = np.eye(3) if k % 2 == 0 else rotation(rng)
    X = X0 @ Q.T + L / 2 + rng.uniform(-0.5, 0.5, 3)
    p = X[tri]
    V = abs(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6)
    A = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    near = nodes[np.all((nodes > X.min(0) - 1) & (nodes < X.max(0) + 1), axis=1)]
    n_np = int(np.sum(np.concatenate([winding_number(near[i:i + 2000], X, tri) for i in range(0, len(near), 2000)]) > 0.5))
    t = contrast_run(f"place{k}", X, tri)
    n_fix, e_fix = t["f_ct[1]"][-1], t["f_ct[2]"][-1]
    e = n_np / V - 1
    tol = max(0.02, 0.15 * A / V)
    errs.append(e)
    tols.append(tol)
    ck.check(n_fix == n_np and abs(e_fix - abs(e)) < 1e-12 and t["f_ct[3]"][-1] == 1,
             f"placement {k} ({'axis along z' if k % 2 == 0 else 'rotated'}): the fix flags {n_fix:.0f} nodes, numpy "
             f"counts {n_np} inside the mesh; volume error {e:+.4f} (fix {e_fix:.4f}), tolerance {tol:.3f}; check passed")
errs = np.array(errs)
ck.check(np.abs(errs).max() > 0.02, f"the lattice alone misses up to {np.abs(errs).max():.3f} of the volume at 162 "
         "vertices and R0 = 5.8 dx: beyond the old flat 2%")
sem = errs.std(ddof=1) / np.sqrt(len(errs))
ck.check(abs(errs.mean()) <= 3 * sem, f"mean volume error over the placements {errs.mean():+.4f}, standard error {sem:.4f}: "
         "no counting bias")
ck.check(np.all(np.abs(errs) <= np.array(tols)), "every placement within its tolerance")

# a slab of 8 x 8 x 1.5 spacings, its faces at z = 0.6 and 2.1: one node layer (z = 1.5) inside
c = np.array([[x, y, z] for x in (0.6, 8.6) for y in (0.6, 8.6) for z in (0.6, 2.1)]) + [5.0, 5.0, 8.0]
quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
T = np.array([t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))])
for n in (1, 2):
    contrast_run(f"slab_np{n}", c, T, nranks=n, expect="leak check failed at step 0: cell 1 has 64 fluid nodes flagged")
ck.finish()
