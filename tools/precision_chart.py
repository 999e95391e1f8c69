#!/usr/bin/env python3
"""Accuracy of fix bloodlb/fluid's population precisions (`precision fp64|fp32|fp32x|fp16`) against their
speed, for doc/benchmarks.rst and doc/img/precision.png. Each point is a LAMMPS run in lattice
units, measured against an exact answer:
  couette - Lees-Edwards Couette flow (4x16x4, tau 1, 3000 steps) at image velocities U from
            1e-2 down to 1e-8: max |u_x - U (y/L - 1/2)| / U of the steady profile (BGK is exact);
  wave    - a decaying shear wave (2x32x2, tau 0.8, three e-foldings) of amplitude A: its decay
            rate against BGK's dispersion relation nu k^2 [1 + tau (1 - tau) k^2 / 3];
  drift   - a 16^3 box sheared by Lees-Edwards (U = 1.6e-3) from a random field (velocity 0.01,
            density 0.01), no force, for --steps steps: relative mass drift, and the drift of
            P_y and of the Lees-Edwards invariant P_x - gdot sum(m y) + t gdot P_y(0) in units
            of M U (all exact in exact arithmetic).
Speed comes from the fluid benchmark's CSV (bench/run_fluid.py, build/bench/fluid.csv) if it is
there. Prints a table (the numbers of the doc) and draws the figure.
Usage: precision_chart.py --lmp build/lmp [--out doc/img/precision.png] [--steps 1000000]
       precision_chart.py --replot <workdir>[,<workdir>...]   (redraw from runs' results.json,
                      e.g. with a newer benchmark CSV, or from runs of subsets of the precisions
                      made side by side with --precisions: together they must hold every one)"""
import argparse
import csv
import json
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from bloodlb import HEADER, box, run_lammps, thermo  # noqa: E402
from vti import read_vti  # noqa: E402

PRECISIONS = ["fp64", "fp32", "fp32x", "fp16"]
ALL = list(PRECISIONS)
COUETTE_U = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
WAVE_A = [1e-2, 1e-4, 1e-6, 1e-8]


def couette(lmp, wd, prec, U):
    nx, ny, nz = 4, 16, 4
    tag = f"couette_{prec}_{U:g}"
    run_lammps(lmp, wd, HEADER + box(nx, ny, nz) + f"""
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau 1.0 precision {prec} vtk 3000 {tag}
fix sh all deform 1 xy erate {U / ny:.17g} remap v
thermo 0
run 3000
""", tag)
    u = read_vti(f"{wd}/{tag}.3000.vti")["velocity"]
    exact = U * ((np.arange(ny) + 0.5) / ny - 0.5)
    return np.abs(u[..., 0] - exact[None, :, None]).max() / U


def wave(lmp, wd, prec, A):
    L, every, tau = 32, 20, 0.8
    nu, k = (tau - 0.5) / 3, 2 * np.pi / L
    steps = int(3.0 / (nu * k * k))
    steps -= steps % every
    tag = f"wave_{prec}_{A:g}"
    run_lammps(lmp, wd, HEADER + box(2, L, 2) + f"""
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau {tau} init wave {A:g} 1 precision {prec} vtk {every} {tag}
thermo 0
run {steps}
""", tag)
    y = np.arange(L) + 0.5
    t = np.arange(3 * every, steps + 1, every)
    amp = [2.0 / L * np.sum(read_vti(f"{wd}/{tag}.{s}.vti")["velocity"][0, :, 0, 0] * np.sin(k * y)) for s in t]
    for s in range(every, steps + 1, every):
        os.remove(f"{wd}/{tag}.{s}.vti")
    rate = -np.polyfit(t, np.log(amp), 1)[0]
    theory = nu * k * k * (1 + tau * (1 - tau) * k * k / 3)
    return abs(rate / theory - 1)


def drift(lmp, wd, prec, steps):
    n, erate = 16, 1e-4
    every = max(1, steps // 50)
    tag = f"drift_{prec}"
    out = run_lammps(lmp, wd, HEADER + box(n, n, n) + f"""
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau 0.8 init random 0.01 0.01 7 precision {prec}
fix sh all deform 1 xy erate {erate} remap v
thermo_style custom step f_fl[1] f_fl[2] f_fl[3] f_fl[4] f_fl[8]
thermo_modify format float %.17g
thermo {every}
run {steps}
""", tag, timeout=7200)
    th = thermo(out)[-1]
    t = th["Step"]
    M, Px, Py, Y = th["f_fl[1]"], th["f_fl[2]"], th["f_fl[3]"], th["f_fl[8]"]
    scale = M[0] * erate * n
    I = Px - erate * Y
    dI = np.abs(I - (I[0] - t * erate * Py[0])) / scale
    return t, np.abs(M / M[0] - 1), np.abs(Py - Py[0]) / scale, dI


def speeds(path):
    """case -> {precision: mlups} from the fluid benchmark's CSV, if present."""
    out = {}
    if not os.path.exists(path):
        return out
    with open(path) as f:
        for r in csv.DictReader(f):
            d = {"fp64": float(r["mlups"])}
            for p in PRECISIONS[1:]:
                if r.get(f"{p}_mlups"):
                    d[p] = float(r[f"{p}_mlups"])
            out[r["case"]] = d
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lmp")
    ap.add_argument("--replot", help="workdir(s) of earlier runs, comma-separated: redraw from their results.json")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "doc", "img", "precision.png"))
    ap.add_argument("--steps", type=int, default=1000000, help="steps of the drift runs (default %(default)s)")
    ap.add_argument("--bench-csv", default=os.path.join(os.path.dirname(__file__), "..", "build", "bench", "fluid.csv"))
    ap.add_argument("--workdir")
    ap.add_argument("--precisions", default=",".join(PRECISIONS),
                    help="comma-separated subset to run (table only; the figure needs all): %(default)s")
    a = ap.parse_args()
    run_precs = [p for p in a.precisions.split(",") if p]
    if any(p not in PRECISIONS for p in run_precs):
        sys.exit(f"precision_chart: --precisions takes some of {','.join(PRECISIONS)}")
    if a.replot:
        saved = {}
        for d in a.replot.split(","):
            with open(os.path.join(d, "results.json")) as f:
                part = json.load(f)
            if saved and part["steps"] != saved["steps"]:
                sys.exit(f"precision_chart: {d} ran {part['steps']} drift steps, the others {saved['steps']}")
            saved.update(part)
        missing = [p for p in PRECISIONS if p not in saved]
        if missing:
            sys.exit(f"precision_chart: no results for {','.join(missing)} in {a.replot}")
        a.steps = saved["steps"]
        res = {p: {"couette": saved[p]["couette"], "wave": saved[p]["wave"],
                   "drift": tuple(np.array(v) for v in saved[p]["drift"])} for p in PRECISIONS}
    else:
        if not a.lmp:
            sys.exit("precision_chart: --lmp is required (or --replot)")
        wd = a.workdir or tempfile.mkdtemp(prefix="precision_chart_")
        os.makedirs(wd, exist_ok=True)
        lmp = os.path.abspath(a.lmp)
        PRECISIONS[:] = run_precs
        res = {p: {} for p in PRECISIONS}
        for p in PRECISIONS:
            res[p]["couette"] = [couette(lmp, wd, p, U) for U in COUETTE_U]
            res[p]["wave"] = [wave(lmp, wd, p, A) for A in WAVE_A]
            res[p]["drift"] = drift(lmp, wd, p, a.steps)
        with open(os.path.join(wd, "results.json"), "w") as f:
            json.dump({"steps": a.steps, **{p: {"couette": res[p]["couette"], "wave": res[p]["wave"],
                                                "drift": [v.tolist() for v in res[p]["drift"]]}
                                            for p in PRECISIONS}}, f)
        print(f"results: {wd}/results.json")
    sp = speeds(a.bench_csv)

    print("LE Couette, max |u - exact| / U after 3000 steps (4x16x4, tau 1):")
    print("  U        " + "  ".join(f"{p:>9}" for p in PRECISIONS))
    for i, U in enumerate(COUETTE_U):
        print(f"  {U:<8.0e} " + "  ".join(f"{res[p]['couette'][i]:9.2e}" for p in PRECISIONS))
    print("shear wave, |decay rate / dispersion relation - 1| (2x32x2, tau 0.8):")
    for i, A in enumerate(WAVE_A):
        print(f"  A={A:<8.0e} " + "  ".join(f"{res[p]['wave'][i]:9.2e}" for p in PRECISIONS))
    print(f"drift over {a.steps} steps of a sheared 16^3 box (max over the run):")
    for p in PRECISIONS:
        t, dm, dpy, di = res[p]["drift"]
        print(f"  {p}: mass {dm.max():.2e} (relative), P_y {dpy.max():.2e} (M U), "
              f"LE invariant {di.max():.2e} (M U)")
    if sp:
        print("speed (bench/run_fluid.py, MLUPS):")
        for case, d in sp.items():
            print(f"  {case}: " + ", ".join(f"{p} {v:.1f}" for p, v in d.items()))
    if PRECISIONS != ALL:
        return

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 4, figsize=(17, 4))
    mk = {"fp64": "o-", "fp32": "s-", "fp32x": "^-", "fp16": "D-"}
    for p in PRECISIONS:
        ax[0].loglog(COUETTE_U, np.maximum(res[p]["couette"], 1e-17), mk[p], label=p)
        ax[1].loglog(WAVE_A, np.maximum(res[p]["wave"], 1e-17), mk[p], label=p)
        t, dm, dpy, di = res[p]["drift"]
        keep = t > 0
        ax[2].loglog(t[keep], np.maximum(dm[keep], 1e-18), mk[p], ms=3, label=f"{p} mass (rel.)")
        ax[2].loglog(t[keep], np.maximum(di[keep], 1e-18), mk[p].replace("-", "--"), ms=3,
                     label=f"{p} LE invariant (M U)")
    ax[0].set(xlabel="image velocity U (lattice units)", ylabel="max |u - exact| / U",
              title="Lees-Edwards Couette, steady")
    # the error is the dispersion relation's own truncation (same in both): a decade-wide axis
    # would show noise of 1e-8 as structure
    ax[1].set(xlabel="wave amplitude A (lattice units)", ylabel="|rate / dispersion - 1|",
              title="shear-wave viscosity",
              ylim=(1e-8, max(1e-4, 3 * max(max(res[p]["wave"]) for p in PRECISIONS))))
    ax[2].set(xlabel="steps", ylabel="drift", title="conservation, sheared 16^3")
    for x in ax[:3]:
        x.legend(fontsize=8)
        x.grid(True, which="major", alpha=0.3)
    if sp:
        cases = list(sp)
        xs = np.arange(len(cases))
        bw = 0.8 / len(PRECISIONS)
        for j, p in enumerate(PRECISIONS):
            ax[3].bar(xs + (j - 0.5 * (len(PRECISIONS) - 1)) * bw, [sp[c].get(p, np.nan) for c in cases], bw,
                      label=p)
        ax[3].set_xticks(xs)
        ax[3].set_xticklabels([c.replace("_", "\n") for c in cases], fontsize=7)
        ax[3].set(ylabel="MLUPS", title="speed (bench/run_fluid.py)")
        ax[3].legend(fontsize=8)
    else:
        ax[3].set_axis_off()
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"figure: {a.out}")


if __name__ == "__main__":
    main()
