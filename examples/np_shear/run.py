#!/usr/bin/env python3
"""Free nanoparticles in Lees-Edwards shear (examples/np_shear): run, then compare the measured
displacement covariances with the exact shear-dispersion law and print the diffusion tensor
against the paper's zero-haematocrit row.

  <dx^2>_raw = 2 D t (1 + gdot^2 t^2 / 3),  <dx dy>_raw = D gdot t^2,  <x_na^2> = <dy^2> = <dz^2> = 2 D t

Writes its log and figure into out/; with --reference, the log goes here as
log.<date>.np_shear.g++.<np> and the figure to doc/img/np_shear.png (how they were made)."""
import argparse
import csv
import datetime
import os
import sys

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.join(here, "..", "..")
sys.path.insert(0, os.path.join(top, "python"))
from bloodlb import read_dump, run_input  # noqa: E402
from msd_diffusion import diffusion  # noqa: E402  (tools/, found through bloodlb)

ap = argparse.ArgumentParser()
ap.add_argument("--lmp", default=os.path.join(top, "build", "lmp"))
ap.add_argument("--np", type=int, default=1)
ap.add_argument("--reference", action="store_true", help="write the example's log and doc figure")
a = ap.parse_args()
out = os.path.join(here, "out")
os.makedirs(out, exist_ok=True)
if a.reference:
    log = os.path.join(here, f"log.{datetime.date.today().strftime('%d%b%y')}.np_shear.g++.{a.np}")
    png = os.path.join(top, "doc", "img", "np_shear.png")
else:
    log, png = os.path.join(out, "log.lammps"), os.path.join(out, "np_shear.png")
run_input(a.lmp, os.path.join(here, "in.np_shear"), out, log=log, np_=a.np, echo=None, show=True)

# thermo block of the log
rows, cols = [], None
with open(log) as f:
    for line in f:
        if line.split()[:2] == ["Step", "Time"]:
            cols = line.split()
            continue
        if cols and line.startswith("Loop time"):
            break
        if cols:
            try:
                rows.append([float(v) for v in line.split()])
            except ValueError:
                pass
th = {c: np.array(rows)[:, k] for k, c in enumerate(cols)}

kT = 1.3806504e-8 * 310.0       # units micro
mu, a1, gdot = 1.2, 0.05, 1.0e-2
DB = kT / (6 * np.pi * mu * a1)
t = th["Time"][1:]
exact = {"c_msd[1]": 2 * DB * t, "c_msd[2]": 2 * DB * t, "c_msd[3]": 2 * DB * t,
         "c_msd[7]": 2 * DB * t * (1 + gdot**2 * t**2 / 3), "c_msd[10]": DB * gdot * t**2}
names = {"c_msd[1]": "non-affine <xx>", "c_msd[2]": "<yy>", "c_msd[3]": "<zz>",
         "c_msd[7]": "raw <xx>", "c_msd[10]": "raw <xy>"}
print(f"\nD_B = {DB * 1e6:.4f} um^2/s; strain {gdot * t[-1]:.2f} at the end")
print(f"{'quantity':>16} {'measured':>12} {'exact':>12} {'ratio':>8}")
for c, e in exact.items():
    print(f"{names[c]:>16} {th[c][-1]:12.5e} {e[-1]:12.5e} {th[c][-1] / e[-1]:8.4f}")

steps, X = read_dump(os.path.join(out, "dump.np_shear"))
dt_frame = th["Time"][1] - th["Time"][0]
tl, C, D = diffusion(X, dt_frame, 0.3, 1.0)
B = 5
size = len(X) // B
Db = np.array([diffusion(X[b * size:(b + 1) * size + 1], dt_frame, 0.3, 1.0)[2] for b in range(B)])
err = Db.std(axis=0, ddof=1) / np.sqrt(B)
# the paper's table, where the reference set sits beside the repository (../shared/reference)
paper = None
table = os.path.join(top, "..", "shared", "reference", "paper-diffusion-table-public.csv")
if os.path.exists(table):
    with open(table) as f:
        for r in csv.DictReader(f):
            if float(r["phi"]) == 0.0 and float(r["gamma_dot_per_s"]) == 1e4:
                paper = [float(r[k]) for k in ("Dxx_over_DB", "Dyy_over_DB", "Dzz_over_DB", "Dxy_over_DB")]
else:
    print(f"(no {os.path.normpath(table)}: the paper's row is not shown; Stokes-Einstein gives 1, 1, 1, 0)")
print("\nlong-time non-affine diffusion tensor (multi-origin, blocks for errors):")
for p, n in enumerate(["xx", "yy", "zz", "xy"]):
    ref = f"   paper (phi = 0, 10^4/s): {paper[p]}" if paper else ""
    print(f"  D_{n}/D_B = {D[p] / DB:7.4f} +- {err[p] / DB:.4f}{ref}")

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
fig, ax = plt.subplots(1, 2, figsize=(10, 4))
s = gdot * t
for c, style in (("c_msd[7]", "C0"), ("c_msd[10]", "C1"), ("c_msd[1]", "C2"), ("c_msd[2]", "C3"), ("c_msd[3]", "C4")):
    ax[0].loglog(s, th[c][1:] / DB / t[0], "o", ms=3, color=style, label=f"{names[c]} (LAMMPS)")
    ax[0].loglog(s, exact[c] / DB / t[0], "-", lw=1, color=style)
ax[0].set_xlabel("strain  $\\dot\\gamma t$")
ax[0].set_ylabel("covariance / ($D_B t_1$)")
ax[0].set_title("single origin: symbols measured, lines exact")
ax[0].legend(fontsize=7)
for p, n in enumerate(["xx", "yy", "zz"]):
    ax[1].plot(gdot * tl, C[:, p] / (2 * DB * tl), label=f"non-affine {n}")
ax[1].axhline(1.0, color="k", lw=0.8, ls=":")
ax[1].set_ylim(0.9, 1.1)
ax[1].set_xlabel("lag (strain)")
ax[1].set_ylabel("$C_{ii}(\\tau) / (2 D_B \\tau)$")
ax[1].set_title("multi-origin: non-affine MSD / Stokes-Einstein")
ax[1].legend(fontsize=7)
fig.tight_layout()
fig.savefig(png, dpi=110)
print(f"\nwrote {png}\nlog: {log}")
