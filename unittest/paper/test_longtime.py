"""Long-time results of a row folder (tools/blood_longtime.py) on a synthetic row: a dump of
non-affine displacements with a known anisotropic D (white increments), a scene.json and a
finished LAMMPS log with a known loop time and CPU share. The tool recovers D / D_B within its
error bars on every truncation, charges each truncation the measured CPU time per step times its
steps, reads a dump whose last frame is still being written up to its last complete frame, and
writes the CSV (with the paper's row and the deviations) and the figures."""
import csv
import json
import os
import sys

import numpy as np

import bloodlb
from bloodlb import Checks

a = bloodlb.parse_args(("--rbc-mesh", "the mesh tool (unused)"))
c = Checks()
sys.path.insert(0, bloodlb.TOOLS)
import blood_longtime as blt  # noqa: E402
import blood_table as bt  # noqa: E402
from msd_diffusion import PAIRS  # noqa: E402

DB = 2.0e-6                      # um^2/us
D = DB * np.array([[30.0, 5.0, 0.0], [5.0, 20.0, 0.0], [0.0, 0.0, 10.0]])
EVERY, DT, ERATE = 20, 0.1, 1.0e-3      # steps per frame, us per step, 1/us: 0.002 strain per frame
N, FRAMES = 100, 2001                    # 4 strains
d = os.path.join(a.workdir, "g1000_phi0.3_a50_G_reduced")
os.makedirs(d, exist_ok=True)
row = bt.parse_row("1000,0.3")
scene = dict(row=row, setting=dict(bt.SETTINGS["reduced"]), every=EVERY, seed=1,
             plan=dict(lammps=dict(dt=DT, erate=ERATE), D_B=DB, n_cells=1))
with open(os.path.join(d, "scene.json"), "w") as f:
    json.dump(scene, f)
rng = np.random.default_rng(3)
inc = rng.normal(size=(FRAMES - 1, N, 3)) @ np.linalg.cholesky(2 * D * EVERY * DT).T
X = np.concatenate([np.zeros((1, N, 3)), np.cumsum(inc, axis=0)])
with open(os.path.join(d, "dump.np"), "w") as f:
    for k, fr in enumerate(X):
        f.write(f"ITEM: TIMESTEP\n{k * EVERY}\nITEM: NUMBER OF ATOMS\n{N}\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"
                "ITEM: ATOMS id c_msd[1] c_msd[2] c_msd[3]\n")
        f.write("".join(f"{i + 1} {x[0]!r} {x[1]!r} {x[2]!r}\n" for i, x in enumerate(fr)))
    # a frame being written
    f.write(f"ITEM: TIMESTEP\n{FRAMES * EVERY}\nITEM: NUMBER OF ATOMS\n{N}\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"
            "ITEM: ATOMS id c_msd[1] c_msd[2] c_msd[3]\n1 0.0 0.0 0.0\n2 0.0")
steps_run, loop, share = (FRAMES - 1) * EVERY, 50.0, 0.8
with open(os.path.join(d, "log.0.lammps"), "w") as f:
    f.write(f"Loop time of {loop} on 1 procs for {steps_run} steps with 500 atoms\n\n"
            f"{100 * share:.1f}% CPU use with 1 MPI tasks x 1 OpenMP threads\n")

out = os.path.join(a.workdir, "out")
entries = blt.main([d, "--skip", "0.4", "--blocks", "8", "--strains", "2", "4", "--out", out])
c.check([round(e["strains"], 6) for e in entries] == [2.0, 4.0],
        f"truncations at 2 and 4 strains (the last complete frame: 4 strains): {[e['strains'] for e in entries]}")
true = np.array([D[i, j] for _, i, j in PAIRS]) / DB
for e in entries:
    # 8 blocks: z ~ Student's t with 7 degrees of freedom (rms 1.18)
    z = (e["D"] - true) / e["err"]
    c.check(np.all(np.abs(z) < 4) and np.sqrt(np.mean(z ** 2)) < 2 and np.all(e["linear"]),
            f"{e['strains']:g} strains: D/D_B within 4 error bars (rms z {np.sqrt(np.mean(z ** 2)):.2f}), every component linear: "
            + ", ".join(f"{n} {v:.2f}+-{s:.2f}" for (n, _, _), v, s in zip(PAIRS, e["D"], e["err"])))
    want = loop * share / steps_run * e["strains"] / (DT * ERATE) / 3600
    c.check(abs(e["cpu_core_hours"] / want - 1) < 1e-9,
            f"{e['strains']:g} strains: CPU core-hours {e['cpu_core_hours']:.6g} = measured per step x steps ({want:.6g})")
rows = list(csv.DictReader(open(os.path.join(out, "longtime.csv"))))
paper = bt.paper_values(row)
ok = len(rows) == 2 and all(abs(float(r["paper_Dyy"]) - paper[1]) < 1e-9 for r in rows) and all(
    abs(float(r["dev_Dyy"]) - (float(r["Dyy"]) / paper[1] - 1)) < 1e-3 for r in rows)
c.check(ok, "longtime.csv: the paper's row and the deviations")
c.check(os.path.exists(os.path.join(out, "accuracy_cost.png")) and os.path.exists(os.path.join(out, f"msd_{os.path.basename(d)}.png")),
        "figures written")
c.finish()
