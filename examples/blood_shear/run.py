#!/usr/bin/env python3
"""The paper's blood scene on a reduced box (examples/blood_shear): the planner sets the lattice
parameters matching the row's Pe and Ca_G, the packer places cells and NPs, LAMMPS runs
in.blood_shear, and the long-time non-affine D_ij / D_B (after the transient, block error bars)
is printed beside the paper's row. Defaults: 1000/s, phi = 0.3, a 33^3 lattice of 0.5 um, 162-
vertex cells, 1000 two-way NPs, Re_p = 0.5, 3 strains, 2 ranks (about 1200 steps, minutes on 2
idle cores): far from the long-time regime, a check that the scene runs end to end. The
viscosity ratio is a planner input that the fluid does not apply yet (one viscosity).

  run.py [--lmp build/lmp] [--np 2] [--gdot 1000] [--phi 0.3] [--nodes 33] [--dx 0.5]
         [--re-p 0.5] [--strains 3] [--skip 1] [--nps 1000] [--n 4] [--seed 1]

Writes everything (data file, input log, dump) into out/ next to this file."""
import argparse
import csv
import os
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.normpath(os.path.join(here, "..", ".."))
sys.path.insert(0, os.path.join(top, "python"))
import numpy as np  # noqa: E402

import bloodlb_pack as bpk  # noqa: E402
import bloodlb_plan as bpl  # noqa: E402
from bloodlb import read_dump, run_input  # noqa: E402
from msd_diffusion import PAIRS, tensor  # noqa: E402  (tools/, found through bloodlb)

ap = argparse.ArgumentParser()
ap.add_argument("--lmp", default=os.path.join(top, "build", "lmp"))
ap.add_argument("--rbc-mesh", default=os.path.join(top, "build", "rbc_mesh"))
ap.add_argument("--np", type=int, default=2)
ap.add_argument("--gdot", type=float, default=1000.0)
ap.add_argument("--phi", type=float, default=0.3)
ap.add_argument("--nodes", type=int, default=33)
ap.add_argument("--dx", type=float, default=0.5)
ap.add_argument("--re-p", type=float, default=0.5)
ap.add_argument("--tau", type=float, default=1.0)
ap.add_argument("--strains", type=float, default=3.0)
ap.add_argument("--skip", type=float, default=1.0, help="transient dropped (strain)")
ap.add_argument("--nps", type=int, default=1000)
ap.add_argument("--n", type=int, default=4, help="mesh tool frequency (4: 162 vertices)")
ap.add_argument("--blocks", type=int, default=4)
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--out", default=os.path.join(here, "out"))
a = ap.parse_args()
os.makedirs(a.out, exist_ok=True)
t0 = time.time()

mol = os.path.join(a.out, "rbc.mol")
subprocess.run([a.rbc_mesh, "--n", str(a.n), "--out", mol], check=True, stdout=subprocess.PIPE)
X, topo = bpk.read_molecule(mol)
tri = topo["angles"][:, 1:]
vcell = bpk.mesh_volume(X - X.mean(axis=0), tri)
plan = bpl.plan(a.gdot, a.phi, box=(a.nodes,) * 3, box_unit="dx", dx=a.dx, vertices=len(X), re_p=a.re_p,
                tau=a.tau, strains=a.strains, n_np=a.nps, v_cell=vcell, ranks=a.np)
print(bpl.format_plan(plan), flush=True)
lm = plan["lammps"]
data = os.path.join(a.out, "blood.data")
if plan["n_cells"]:
    p = bpk.pack(X, tri, plan["n_cells"], lm["box"], phi=a.phi, seed=a.seed)
    nps = bpk.place_nps(p, a.nps, margin=lm["radius"] + 0.01 + 0.02, seed=a.seed + 1)
    bpk.write_data(data, p, topo, nps)
    print(f"packed {plan['n_cells']} cells at phi = {p['phi']:.6f} in {p['seconds']:.1f} s", flush=True)
else:
    sys.exit("blood_shear: phi = 0 is examples/np_shear (no cells)")

every = max(1, round(0.1 * plan["steps_per_strain"]))        # a frame every 0.1 strain
f = lm["G_factor"]
var = dict(data="blood.data", dt=repr(lm["dt"]), dx=repr(lm["dx"]), visc=lm["viscosity"], rho=repr(lm["density"]),
           erate=repr(lm["erate"]), temp=lm["temp"], a1=lm["radius"], steps=lm["steps"], every=every,
           mu0=6.3e-3 * f, kd=6.3e-3 * f, kc=2.4e-4 * f, ka=0.3087, kv=0.315, seed=4711 + a.seed,
           lmax=2.5 * np.linalg.norm(X[topo["bonds"][:, 1]] - X[topo["bonds"][:, 2]], axis=1).max())
# (lmax: the surface searches must allow the edges that cells stretched at Ca_G ~ 0.5 reach)
log = os.path.join(a.out, "log.lammps")
t1 = time.time()
run_input(a.lmp, os.path.join(here, "in.blood_shear"), a.out, log=log, np_=a.np, echo=None, show=True,
          variables=[(k, v) for k, v in var.items()])
t_run = time.time() - t1

steps, Xn = read_dump(os.path.join(a.out, "dump.np"))
frame_strain = every * lm["dt"] * lm["erate"]
r = tensor(Xn, every * lm["dt"], skip=int(round(a.skip / frame_strain)), blocks=a.blocks)
DB = plan["physical"]["D_B"]
paper = None
table = os.path.join(top, "..", "shared", "reference", "paper-diffusion-table-public.csv")
if os.path.exists(table):
    for row in csv.DictReader(open(table)):
        if float(row["gamma_dot_per_s"]) == a.gdot and abs(float(row["phi"]) - a.phi) < 1e-9:
            paper = {k: float(row[f"D{k}_over_DB"]) for k in ("xx", "yy", "zz", "xy")}
print(f"\nlong-time non-affine D_ij / D_B after {a.skip:g} strains, lags {r['lags'][0] * frame_strain:.3g}-"
      f"{r['lags'][1] * frame_strain:.3g} strain, {a.blocks} blocks (paper: 128x128x80, ~1000 strains, lambda 5)")
for k, (name, _, _) in enumerate(PAIRS):
    ref = f"   paper {paper[name]:g}" if paper and name in paper else ""
    print(f"  D_{name}/D_B = {r['D'][k] / DB:9.4f} +- {r['err'][k] / DB:.4f}{ref}")
cost = t_run * a.np / 3600.0
print(f"\nrun: {lm['steps']} steps in {t_run:.1f} s on {a.np} ranks ({t_run / lm['steps'] * 1e3:.3g} ms per step, "
      f"{cost:.3g} core-hours; planner predicted {plan['cost']['ns_per_step'] * 1e-6 / a.np:.3g} ms per step "
      f"on {a.np} ranks); total {time.time() - t0:.0f} s\nlog: {log}")
