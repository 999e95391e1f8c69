#!/usr/bin/env python3
"""tools/scaling_model.py: the arithmetic that projects the fluid's step time on many cores.

1. The processor grid is LAMMPS's own: for several boxes and rank counts (oversubscribed), the
   grid LAMMPS prints for `processors * * *` equals processor_grid().
2. The halo bytes are the populations that really cross a face: the number of D3Q19 velocities
   with c_d = +1 (counted from the velocity set, not assumed), 8 bytes each, over the face
   core/lattice.cpp's face_ranges spans (counted node by node from its rules here).
3. Limits: with no latency, infinite message bandwidth and no memory-bandwidth sharing, the
   strong-scaling speedup is exactly P for a box the grid divides; with a latency and no sweep,
   the step time is one latency per split dimension (plus one for the sheared boundary when x
   is split).
4. --check reads a benchmark CSV and compares; a synthetic CSV built from the model itself
   passes, one whose 2-rank run is 10x slower fails."""
import csv
import itertools
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))
import scaling_model as sm  # noqa: E402

from bloodlb import Checks, parse_args, run_lammps  # noqa: E402

a = parse_args()
ck = Checks()

# 1. LAMMPS's grid
for (nx, ny, nz), P in (((128, 128, 80), 2), ((64, 64, 64), 2), ((128, 128, 80), 4), ((40, 96, 24), 4),
                        ((128, 128, 80), 8), ((64, 32, 128), 6)):
    out = run_lammps(a.lmp, a.workdir, f"region b block 0 {nx} 0 {ny} 0 {nz}\ncreate_box 1 b\n",
                     f"grid_{nx}_{ny}_{nz}_{P}", np_=P)
    m = re.search(r"(\d+) by (\d+) by (\d+) MPI processor grid", out)
    got = tuple(int(v) for v in m.groups()) if m else None
    want = sm.processor_grid((nx, ny, nz), P)
    ck.check(got == want, f"{nx}x{ny}x{nz} on {P} ranks: LAMMPS picks {got}, the model {want}")

# 2. halo bytes
c = [(x, y, z) for x, y, z in itertools.product((-1, 0, 1), repeat=3) if abs(x) + abs(y) + abs(z) <= 2]
ck.check(len(c) == 19 and all(sum(1 for v in c if v[d] == 1) == sm.Q_CROSS for d in range(3)),
         f"D3Q19: {sm.Q_CROSS} velocities cross each face")


def face_nodes(n, grid, d):
    # node by node, the rules of face_ranges: y first, then x, then z; a face includes the halo
    # layers of the dimensions filled before it (x's halo before y's only when x is not split)
    filled_before = {1: [0] if grid[0] == 1 else [], 0: [1], 2: [0, 1]}[d]
    rng = []
    for e in range(3):
        if e == d:
            rng.append([0])
        elif e in filled_before:
            rng.append(range(-1, n[e] + 1))
        else:
            rng.append(range(n[e]))
    return sum(1 for _ in itertools.product(*rng))


for N, grid in (((12, 10, 8), (2, 1, 1)), ((12, 10, 8), (1, 2, 1)), ((12, 10, 8), (1, 1, 2)),
                ((12, 10, 8), (2, 2, 2)), ((9, 7, 5), (3, 1, 1))):
    n = [-(-N[d] // grid[d]) for d in range(3)]
    got = sm.halo_faces(N, grid)
    want = {d: 8 * sm.Q_CROSS * face_nodes(n, grid, d) for d in range(3) if grid[d] > 1}
    ck.check(got == want, f"halo bytes of {N} on {grid}: {got} (counted {want})")

# 3. limits
free = dict(alpha_shm=0.0, beta_shm=float("inf"), alpha_net=0.0, beta_net=float("inf"))
N = (128, 128, 80)
t1 = sm.step_time(N, 1, 1e7, **free)["t_step"]
for P in (2, 4, 8, 16, 32, 64):
    r = sm.step_time(N, P, 1e7, cores_per_node=1024, **free)
    ck.check(abs(t1 / r["t_step"] - P) < 1e-9 * P, f"ideal strong scaling on {P} ranks: speedup "
             f"{t1 / r['t_step']:.12g}")
lat = dict(alpha_shm=1e-6, beta_shm=float("inf"), alpha_net=1e-6, beta_net=float("inf"))
for grid, msgs in (((2, 1, 1), 1), ((1, 2, 1), 1), ((1, 1, 2), 1), ((2, 2, 1), 3), ((2, 2, 2), 4)):
    r = sm.step_time(N, grid[0] * grid[1] * grid[2], float("inf"), grid=grid, **lat)
    ck.check(abs(r["t_step"] - msgs * 1e-6) < 1e-15, f"latency only on {grid}: {r['t_step'] * 1e6:.6g} us "
             f"= {msgs} latencies")

# 4. --check on synthetic benchmark tables
for slow, expect in ((1.0, 0), (10.0, 1)):
    path = os.path.join(a.workdir, f"fluid_{slow:g}.csv")
    m = sm.step_time((64, 64, 64), 2, 50e6, cores_per_node=2, bw_core=30e9, bw_node=50e9,
                     alpha_shm=1e-6, beta_shm=25e9, grid=(1, 2, 1))
    rows = [dict(case="64x64x64_np1", nx=64, ny=64, nz=64, ranks=1, grid="", mlups=50.0, copy_bandwidth_GBs=30.0),
            dict(case="64x64x64_np2_1x2x1", nx=64, ny=64, nz=64, ranks=2, grid="1x2x1",
                 mlups=64 ** 3 / m["t_step"] / 1e6 / slow, copy_bandwidth_GBs=50.0)]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    rc = sm.main(["--check", path])
    ck.check(rc == expect, f"--check on a table whose 2-rank run is {slow:g}x the model: exit {rc}")
ck.finish()
