#!/usr/bin/env python3
"""The blood-scene demo (`make demo`): nanoparticles in sheared blood at phi > 0 on a reduced
scene, end to end. One row of the table runner (tools/blood_table.py: planner, packer, LAMMPS on
in.blood_shear, resumable) at its "reduced" setting: 1000/s, phi = 0.3, a 33^3 lattice of 0.5 um
(16.5 um box), 15 cells of 162 vertices with viscosity ratio lambda = 5 (fix bloodlb/contrast),
1000 two-way NPs Morse-repelled from the membranes, Re_p = 0.5, cell-cell contact, Lees-Edwards
shear. Prints D_ij / D_B with block error bars beside the paper's row, the cost (core-seconds,
LAMMPS's timer split, the planner's predicted split), and writes the six non-affine MSD
components against strain (log-log) and one g21 image.

The paper fits its long-time tensor after 100 of ~1000 strains in a 42.7 um box at 0.33 um with
613-vertex cells and lambda = 5; this demo runs --strains (default 10; with the tangent bending
law of in.blood_shear the scene has run 40 strains on two packings, with the cosine law it
stopped after 6.7-12.6, doc/blood_scene.rst) and fits lags of under one strain: a
short-time tensor, not the paper's long-time one (doc/blood_scene.rst says by how much they
differ). Rerunning continues an interrupted run and reprints a finished one (--fresh starts
over); a run of another scene (row, setting, seed, in.blood_shear) or binary (lmp, rbc_mesh:
size and modification time, in the row folder's stamp.json) is started over, saying why.

  run.py [--lmp build/lmp] [--np 2] [--gdot 1000] [--phi 0.3] [--strains 10] [--skip 2]
         [--nps 1000] [--out build/blood_demo] [--fresh]"""
import argparse
import os
import shutil
import sys

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.normpath(os.path.join(here, "..", ".."))
sys.path.insert(0, os.path.join(top, "tools"))
import numpy as np  # noqa: E402

import blood_table as bt  # noqa: E402
import bloodlb_pack as bpk  # noqa: E402
import bloodlb_plan as bpl  # noqa: E402
import g21 as g21tool  # noqa: E402
from bloodlb import read_dump  # noqa: E402
from msd_diffusion import PAIRS, covariance  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--lmp", default=os.path.join(top, "build", "lmp"))
ap.add_argument("--rbc-mesh", default=os.path.join(top, "build", "rbc_mesh"))
ap.add_argument("--np", type=int, default=2)
ap.add_argument("--gdot", type=float, default=1000.0)
ap.add_argument("--phi", type=float, default=0.3)
ap.add_argument("--strains", type=float, default=10.0)
ap.add_argument("--skip", type=float, default=2.0, help="transient dropped before the fit (strain)")
ap.add_argument("--nps", type=int, default=1000)
ap.add_argument("--g21-strain", type=float, default=0.5, help="strain between g21 frames")
ap.add_argument("--out", default=os.path.join(top, "build", "blood_demo"))
ap.add_argument("--fresh", action="store_true", help="discard an earlier run of the same row")
a = ap.parse_args()
if not a.phi > 0:
    sys.exit("blood_shear: phi must be > 0 (phi = 0 is examples/np_shear, make demo-np)")
targs = ["--setting", "reduced", "--strains", repr(a.strains), "--skip", repr(a.skip), "--nps", str(a.nps),
         "--out", a.out, "--lmp", a.lmp, "--rbc-mesh", a.rbc_mesh, "--np", str(a.np), "--progress-every", "15"]
ta = bt.parser().parse_args(targs)
s = bt.setting_of(ta)
row = dict(gdot=a.gdot, phi=a.phi, a1=bt.A1_PAPER, ca=None)
d = os.path.join(a.out, f"{bt.row_name(row)}_reduced")
if a.fresh and os.path.isdir(d):
    shutil.rmtree(d)
for p in (a.lmp, a.rbc_mesh):
    if not os.path.exists(p):
        sys.exit(f"blood_shear: {p} not found (make build)")
bt.check_stamp(row, s, ta, 1, d, on_change="fresh")      # another scene or binary: start over
scene = bt.prepare(row, s, d, ta, 1)          # mesh and packing (kept in the run folder)
X, topo = bpk.read_molecule(os.path.join(d, "rbc.mol"))
plan = bt.plan_row(row, s, a.np, v_cell=bpk.mesh_volume(X - X.mean(axis=0), topo["angles"][:, 1:]), vertices=len(X))
print(bpl.format_plan(plan), flush=True)
print(f"packed {plan['n_cells']} cells at phi = {scene['phi_packed']:.6f} and {s['nps']} NPs in "
      f"{scene['prepare_seconds']:.1f} s", flush=True)
steps_g21 = max(1, round(a.g21_strain * plan["steps_per_strain"]))
try:
    r = bt.run_row(row, s, ta, bt.Progress(0.0), seed=1, g21=steps_g21, on_change="fresh")
except bt.RowError as e:
    sys.exit(f"blood_shear: {e}")

print(f"\n{r['n_cells']} cells x {r['vertices']} vertices, {r['n_np']} NPs, {r['steps']} steps "
      f"({r['strains']:g} strains) in {r['segments']} LAMMPS run(s)")
print(f"non-affine D_ij / D_B after a transient of {r['skip']:g} strains, {s['blocks']} blocks, fitted lags "
      f"{r['lags'][0]:.3g}-{r['lags'][1]:.3g} strain; paper: 1000/s row at its own setting (128x128x80 at "
      "0.33 um, 613 vertices, lambda = 5, fit after 100 of ~1000 strains)")
lm = plan["lammps"]
names = ("xx", "yy", "zz", "xy")
for j, (c, _, _) in enumerate(PAIRS):
    ref = f"   paper {r['paper'][names.index(c)]:g}" if r["paper"] and c in names else ""
    print(f"  D_{c}/D_B = {r['D'][j]:9.4f} +- {r['err'][j]:.4f}{ref}")
print(f"This is a SHORT-TIME tensor: lags of up to {r['lags'][1]:.2g} strain after {r['skip']:g} strains, in a "
      f"{min(lm['box']):.4g} um box with {r['vertices']}-vertex cells, lambda = {lm['lam']:g}. The paper's "
      "long-time D_xx (cells' cumulative displacements over hundreds of strains) is not reachable in this "
      "demo; D_yy and D_zz are closer to their long-time values than D_xx and D_xy.")

# cost: measured core-seconds and LAMMPS's timer split, and the planner's split from the rates
sec = r["sections_core_s"]
tot = sum(sec.values())
print(f"\ncost: {r['core_hours'] * 3600:.0f} core-seconds of LAMMPS loop ({r['cpu_core_hours'] * 3600:.0f} "
      f"CPU-seconds at the machine's load), {r['core_hours']:.3g} core-hours; scene set-up (mesh, packing) "
      f"{r['prepare_seconds']:.0f} s")
print("  LAMMPS timer split: " + ", ".join(f"{k} {100 * v / tot:.0f}%" for k, v in sec.items() if v > 0) +
      "  (Bond: membrane styles; Modify: every fix: fluid, coupling, contrast, contact, Morse, NPs, fix bloodlb/cell)")
split = plan["cost"]["split_ns"]
ns = sum(split.values())
print(f"  planner's split (rates set '{s['rates']}' of python/bloodlb_rates.json): " +
      ", ".join(f"{k} {100 * v / ns:.0f}%" for k, v in split.items()) +
      f"; predicted {plan['cost']['core_hours'] * 3600:.0f} CPU core-seconds, measured {r['cpu_core_hours'] * 3600:.0f}")

# figures: the six non-affine MSD components against lag strain, and g21
import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
# multi-origin covariances of the non-affine displacements after the transient (tools/msd_diffusion.py)
steps, X = read_dump(os.path.join(d, "dump.np"))
frame_strain = (steps[1] - steps[0]) * lm["dt"] * lm["erate"]
Y = X[int(round(a.skip / frame_strain)):]
lags = np.unique(np.geomspace(1, (len(Y) - 1) // 2, 30).astype(int))
C = covariance(Y, lags)
strain = lags * frame_strain
unit = 2 * plan["physical"]["D_B"] / lm["erate"]          # 2 D_B t at one strain
fig, ax = plt.subplots(figsize=(6.5, 4.8))
for k, (c, _, _) in enumerate(PAIRS):
    neg = c in ("xy", "xz", "yz")
    ax.loglog(strain, np.abs(C[:, k]) / unit, "o-" if not neg else "s--", ms=3, lw=1,
              label=f"|C_{c}|" if neg else f"C_{c}")
ax.loglog(strain, strain, "k:", lw=1, label="2 D_B t (free Brownian)")
ax.set_xlabel("lag strain  $\\dot\\gamma \\tau$")
ax.set_ylabel("non-affine MSD / ($2 D_B / \\dot\\gamma$)")
ax.set_title(f"NP MSD, {a.gdot:g}/s, phi = {a.phi:g}: demo, {r['strains']:g} strains, after {a.skip:g}", fontsize=9)
ax.legend(fontsize=7, ncol=2)
fig.tight_layout()
msd_png = os.path.join(a.out, "blood_msd.png")
fig.savefig(msd_png, dpi=110)
plt.close(fig)
g21_png = os.path.join(a.out, "blood_g21.png")
L = min(lm["box"])
skip_frames = int(a.skip / a.g21_strain)
g21tool.main(["--cells", os.path.join(d, "dump.cells"), "--nps", os.path.join(d, "dump.g21np"),
              "--lb", f"{L:.4g}", "--bins", "33", "--skip", str(skip_frames), "--blocks", "4", "--png", g21_png])
print(f"(g21: cube of {L:.4g} um, the box, not the paper's 24 um; frames after the transient)")
print(f"\nwrote {msd_png} and {g21_png}; run folder {d}")
