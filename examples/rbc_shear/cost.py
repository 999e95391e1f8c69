#!/usr/bin/python3
"""Accuracy against cost of one tank-treading red blood cell (the scene of run.py at 1000/s,
Ca_G = 0.55, lambda = 5, theta0 sphere): the tank-treading frequency f/gdot, the inclination and
the in-plane axis ratio of each variant against the best-resolved run, and the CPU seconds the
run took (LAMMPS's loop time times the CPU share it reports).

Each variant changes one knob of the base (162 vertices, dx = 0.8 um so R0 = 4.9 dx, stencil 2,
membrane forces every step, K = 1); the box is the same in um for every lattice spacing (19.2 x
16 x 12.8 um, run.py's 24 x 20 x 16 nodes at 0.8). The reference is the finest run: dx = 0.4 um
(R0 = 9.8 dx), 642 vertices (edges about 1.3 dx), stencil 4.

  cost.py                    every variant, 20 strains each, rates read after 6 (about 10 CPU
                             minutes on a free core), then rbc_cost.csv and the figure
  cost.py --only dx0.5 k10   some of them (names as in VARIANTS)
  cost.py --strains 60 --transient 20 --csv rbc_cost_s60.csv --png /tmp/rbc_cost_s60.png
                             the longer study (the frequency drifts over the first tens of
                             strains: doc/cells_validation.rst)
  cost.py --plot-only        redraw doc/img/rbc_cost.png from rbc_cost.csv
  cost.py --reanalyse        read the runs in --scratch again (no LAMMPS)
"""
import argparse
import csv
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rbc  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
CSV = os.path.join(HERE, "rbc_cost.csv")
PNG = os.path.join(rbc.ROOT, "doc", "img", "rbc_cost.png")
GDOT, LAM, THETA0 = 1000.0, 5.0, "sphere"
BOX_UM = (19.2, 16.0, 12.8)
BASE = dict(nv=162, dx=0.8, stencil="2", K=1)
# name -> (knob, changes from the base)
VARIANTS = {
    "base": ("base", {}),
    "stencil3": ("kernel", dict(stencil="3")),
    "stencil4": ("kernel", dict(stencil="4")),
    "dx0.6": ("radius", dict(dx=0.6)),
    "dx0.5": ("radius", dict(dx=0.5)),
    "dx0.4": ("radius", dict(dx=0.4)),
    "stencil4_dx0.5": ("kernel at dx 0.5", dict(stencil="4", dx=0.5)),
    "nv642_dx0.5": ("vertices at dx 0.5", dict(nv=642, dx=0.5)),
    "nv2562_dx0.5": ("vertices at dx 0.5", dict(nv=2562, dx=0.5)),
    "ref_stencil2": ("vertices at dx 0.4", dict(nv=642, dx=0.4)),
    "k5": ("K", dict(K=5)),
    "k10": ("K", dict(K=10)),
    "k20": ("K", dict(K=20)),
    "ref": ("reference", dict(nv=642, dx=0.4, stencil="4")),
}
# the figure's lines: each knob's variants joined to the case they change one thing of
CHAINS = {"kernel": "base", "radius": "base", "K": "base", "kernel at dx 0.5": "dx0.5",
          "vertices at dx 0.5": "dx0.5", "vertices at dx 0.4": "dx0.4"}
FIELDS = ("name", "knob", "nv", "dx", "r0_over_dx", "stencil", "K", "strains", "transient", "regime", "f_over_gdot", "ks_over_gdot",
          "theta_mean", "ab", "dV", "steps", "loop_s", "cpu_share", "cpu_s", "err_f", "err_theta", "err_ab")
R0 = 3.91    # the cell's radius (um), rbc.py's mesh


def cpu_share(log):
    m = re.search(r"([\d.]+)% CPU use with", open(log).read())
    return float(m.group(1)) / 100 if m else 1.0


def one(a, name):
    knob, change = VARIANTS[name]
    c = dict(BASE, **change)
    p = rbc.parameters(GDOT, a.strains, dx=c["dx"], nv=c["nv"], box_um=BOX_UM)
    mol = rbc.make_mesh(a.rbc_mesh, a.scratch, nv=c["nv"])
    work = os.path.join(a.scratch, f"cost_{name}_s{a.strains:g}")
    try:
        if a.reanalyse and any(l.startswith("ERROR") for l in open(os.path.join(work, "log.rbc"))):
            raise RuntimeError("stopped")    # a stopped run reads as stopped, as when it ran
        r = rbc.load(work) if a.reanalyse else rbc.run(a.lmp, work, mol, p, theta0=THETA0, lam=LAM,
                                                        stencil=c["stencil"], ibm_every=c["K"])
        an = rbc.analyse(r, p, skip=min(a.transient / a.strains, 0.9))
        regime = "tank-treading" if an["turn"] < 90 else "other"
        log = r["log"]
        text = open(log).read()
        loop = float(re.findall(r"Loop time of ([\d.eE+-]+)", text)[-1])
        vals = dict(regime=regime, f_over_gdot=an["f_over_gdot"], ks_over_gdot=an["ks_over_gdot"], theta_mean=an["theta_mean"], ab=an["ab"],
                    dV=an["dV"], loop_s=loop, cpu_share=cpu_share(log))
    except RuntimeError:    # stopped by a check: say so in the row
        nan = float("nan")
        vals = dict(regime="stopped", f_over_gdot=nan, ks_over_gdot=nan, theta_mean=nan, ab=nan, dV=nan, loop_s=nan, cpu_share=nan)
    row = dict(name=name, knob=knob, nv=c["nv"], dx=p["dx"], r0_over_dx=R0 / p["dx"], stencil=c["stencil"],
               K=c["K"], strains=a.strains, transient=a.transient, steps=p["steps"], **vals)
    row["cpu_s"] = row["loop_s"] * row["cpu_share"]
    print(f"{name:>13}: {row['regime']}, f/gdot {row['f_over_gdot']:.5f}, theta {row['theta_mean']:.2f}, "
          f"a/b {row['ab']:.3f}, KS {row['ks_over_gdot']:.5f}, {row['steps']} steps, CPU {row['cpu_s']:.1f} s", flush=True)
    return row


def write(rows):
    ref = next((r for r in rows if r["name"] == "ref"), None)
    for r in rows:
        if ref is not None:
            r["err_f"] = r["f_over_gdot"] / ref["f_over_gdot"] - 1
            r["err_theta"] = r["theta_mean"] - ref["theta_mean"]
            r["err_ab"] = r["ab"] / ref["ab"] - 1
        else:
            r["err_f"] = r["err_theta"] = r["err_ab"] = float("nan")
    with open(CSV, "w") as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        for r in rows:
            w.writerow([r[k] if isinstance(r[k], str) else f"{r[k]:.6g}" for k in FIELDS])
    print("wrote", CSV)


def plot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(CSV)))
    base = next(r for r in rows if r["name"] == "base")
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    marks = {"kernel": ("C0", "o"), "radius": ("C1", "s"), "K": ("C3", "D"), "kernel at dx 0.5": ("C4", "o"),
             "vertices at dx 0.5": ("C2", "^"), "vertices at dx 0.4": ("C5", "^")}
    by = {r["name"]: r for r in rows}
    for ax, key, label, scale in ((axes[0], "err_f", "|f/f_ref - 1| (%)", 100),
                                  (axes[1], "err_theta", "|theta - theta_ref| (deg)", 1),
                                  (axes[2], "err_ab", "|(a/b)/(a/b)_ref - 1| (%)", 100)):
        floor = 0.05 * scale / 100 if scale == 100 else 0.01
        for knob, (col, mk) in marks.items():
            sel = [by[CHAINS[knob]]] + [r for r in rows if r["knob"] == knob]
            sel = [r for r in sel if r["regime"] == "tank-treading"]
            x = np.array([float(r["cpu_s"]) for r in sel])
            y = np.maximum(np.array([abs(float(r[key])) * scale for r in sel]), floor)
            ax.plot(x, y, mk + "-", color=col, label=knob if key == "err_f" else None, ms=6)
            for xi, yi, r in zip(x[1:], y[1:], sel[1:]):
                ax.annotate(r["name"], (xi, yi), fontsize=6, xytext=(3, 2), textcoords="offset points")
        ax.plot([float(base["cpu_s"])], [max(abs(float(base[key])) * scale, floor)], "k*", ms=10,
                label="base (162 vertices, dx 0.8, stencil 2, K 1)" if key == "err_f" else None)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("CPU seconds of the run")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=7)
    ref = next(r for r in rows if r["name"] == "ref")
    fig.suptitle(f"one RBC tank-treading at 1000/s, lambda 5 ({float(base['strains']):g} strains, read after "
                 f"{float(base['transient']):g}): against the "
                 f"reference (dx 0.4 um, 642 vertices, stencil 4; f/gdot = {float(ref['f_over_gdot']):.4f}, "
                 f"CPU {float(ref['cpu_s']):.0f} s)", fontsize=9)
    fig.tight_layout()
    fig.savefig(PNG, dpi=110)
    print("wrote", PNG)


def main():
    global CSV, PNG
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--lmp", default=os.path.join(rbc.ROOT, "build", "lmp"))
    ap.add_argument("--rbc-mesh", default=os.path.join(rbc.ROOT, "build", "rbc_mesh"))
    ap.add_argument("--scratch", default=os.path.join(rbc.ROOT, "build", "rbc_shear"))
    ap.add_argument("--strains", type=float, default=20.0)
    ap.add_argument("--transient", type=float, default=6.0,
                    help="strains dropped before the rates are read (default 6, as run.py's sweep drops 30%%; "
                         "--strains 60 --transient 20 --csv rbc_cost_s60.csv: the longer study)")
    ap.add_argument("--only", nargs="+", choices=sorted(VARIANTS))
    ap.add_argument("--csv", default=None, help="the table written (and read by --plot-only; default rbc_cost.csv)")
    ap.add_argument("--png", default=None, help="the figure (default doc/img/rbc_cost.png)")
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("--reanalyse", action="store_true", help="read the runs in --scratch again, do not rerun")
    a = ap.parse_args()
    CSV, PNG = a.csv or CSV, a.png or PNG
    if a.plot_only:
        plot()
        return
    names = a.only or list(VARIANTS)
    old = {r["name"]: r for r in csv.DictReader(open(CSV))} if os.path.exists(CSV) and a.only else {}
    rows = {n: {k: (v if k in ("name", "knob", "stencil", "regime") else float(v)) for k, v in r.items()}
            for n, r in old.items() if n in VARIANTS}
    for n, r in rows.items():
        r["knob"] = VARIANTS[n][0]
    for n in names:
        rows[n] = one(a, n)
    write([rows[n] for n in VARIANTS if n in rows])
    if "ref" in rows and "base" in rows:
        plot()


if __name__ == "__main__":
    main()
