#!/usr/bin/python3
"""One healthy red blood cell in Lees-Edwards shear: tumbling or tank-treading, and the
membrane's tank-treading frequency against experiment.

The scene and its reading are in rbc.py (162-vertex spread mesh, dx = 0.8 um, so the cell's
radius R0 = 3.91 um is 4.9 dx and its rim-to-rim diameter about 10 dx; a 24 x 20 x 16 box; Re_p
= 0.1; 30 strains; the paper's membrane; plasma 1.2 cP). The shear rate sweeps Ca_G = mu gdot
a2 / G (0.028 at 50/s ... 1.1 at 2000/s), for both bending reference angles (theta0 reference:
per edge; theta0 sphere: Fedosov's uniform angle) at the paper's lambda = 5, and at lambda = 1
for a few rates.

  run.py                    the sweep (22 runs of 1-2 min each on a busy 2-core machine)
  run.py --jobs 2           two runs at a time
  run.py --gdot 1000 --theta0 sphere --lam 5 [--nv 613 --dx 0.8 --seed 2]   one case
  run.py --vtk              one case (1000/s, theta0 sphere, lambda 5) with the fluid's .vti and
                            the membrane's .vtp every strain, into build/rbc_shear/vtk
  run.py --plot-only        redraw doc/img/rbc_shear.png from rbc_shear.csv
  run.py --reanalyse        read the sweep's runs in --scratch again (no LAMMPS) and rewrite both
The sweep writes rbc_shear.csv here and doc/img/rbc_shear.png; it keeps the logs of two runs
here (log.*.rbc_shear_*); the others go to --scratch (default build/rbc_shear).
"""
import argparse
import concurrent.futures
import datetime
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rbc  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
root = rbc.ROOT
CSV = os.path.join(here, "rbc_shear.csv")
EXP = os.path.join(here, "experiment.csv")
PNG = os.path.join(root, "doc", "img", "rbc_shear.png")
FIELDS = ("nv", "dx", "lam", "theta0", "gdot", "ca", "regime", "f_over_gdot", "ks_over_gdot",
          "body_over_gdot", "jeffery_over_gdot", "theta_mean", "theta_range", "ab", "dV", "wall")
GDOTS = (50, 100, 200, 400, 700, 1000, 2000)
LAM1 = (100, 400, 1000, 2000)
KEEP = {(1000.0, "sphere", 5.0), (50.0, "sphere", 5.0)}    # logs kept in the example


def classify(a):
    """tumbling: the inclination turns through 180 degrees or more after the transient;
    tank-treading: it stays within 90 degrees and the membrane goes round faster than the body
    turns; otherwise intermediate (swinging into tumbling, or too short a run to tell)."""
    if a["turn"] >= 180.0:
        return "tumbling"
    if a["turn"] < 90.0 and abs(a["nu"]) > 10 * abs(a["body"]):
        return "tank-treading"
    return "intermediate"


def case(lmp, mol, scratch, gdot, theta0, lam, strains, nv, dx, re_p=0.1, vtk=False, reanalyse=False, seed=1, drag="none"):
    p = rbc.parameters(gdot, strains, nv=nv, dx=dx, re_p=re_p)
    name = f"g{gdot:g}_{theta0}_l{lam:g}_nv{nv}_dx{dx:g}_re{re_p:g}_s{strains:g}" + (f"_seed{seed}" if seed != 1 else "") + ("_vtk" if vtk else "") \
        + (f"_drag{drag}" if drag != "none" else "")
    work = os.path.join(scratch, name)
    try:
        if reanalyse:
            with open(os.path.join(work, "log.rbc")) as f:
                if any(l.startswith("ERROR") for l in f):
                    raise RuntimeError("stopped")
            r = rbc.load(work)
        else:
            r = rbc.run(lmp, work, mol, p, theta0=theta0, lam=lam, drag=drag,
                        vtk=(int(round(p["steps_per_strain"])), os.path.join(scratch, "vtk", "rbc")) if vtk else None)
    except RuntimeError:    # a run stopped by an instability check: its ERROR line, and the row says so
        with open(os.path.join(work, "log.rbc")) as f:
            err = [l.strip() for l in f if l.startswith("ERROR")]
        print(f"gdot {gdot:g} theta0 {theta0} lambda {lam:g}: {err[0] if err else 'failed'}", flush=True)
        nan = float("nan")
        return dict(nv=nv, dx=dx, lam=lam, theta0=theta0, gdot=gdot, ca=p["ca"], regime="stopped", drag=drag,
                    f_over_gdot=nan, ks_over_gdot=nan, body_over_gdot=nan, jeffery_over_gdot=nan,
                    theta_mean=nan, theta_range=nan, ab=nan, dV=nan, wall=nan)
    with open(r["log"]) as f:    # LAMMPS's own Loop time, the same whether rerun or reanalysed
        wall = float([l for l in f if l.startswith("Loop time")][-1].split()[3])
    if (float(gdot), theta0, float(lam)) in KEEP and nv == 162 and re_p == 0.1 and strains == 30.0 and not vtk \
            and not reanalyse and drag == "none":
        stamp = datetime.date.today().strftime("%d%b%y")
        shutil.copy(r["log"], os.path.join(here, f"log.{stamp}.rbc_shear_g{gdot:g}_{theta0}.g++.1"))
    a = rbc.analyse(r, p)
    regime = classify(a)
    ks = a["ks_over_gdot"] if regime == "tank-treading" else np.nan
    return dict(nv=nv, dx=dx, lam=lam, theta0=theta0, gdot=gdot, ca=p["ca"], regime=regime, drag=drag,
                f_over_gdot=a["f_over_gdot"], ks_over_gdot=ks,
                body_over_gdot=a["halfturn_over_gdot"] if regime == "tumbling" else a["body_over_gdot"],
                jeffery_over_gdot=rbc.jeffery_rate(a["ab"], 1.0, 1.0), theta_mean=a["theta_mean"],
                theta_range=a["turn"], ab=a["ab"], dV=a["dV"], wall=wall)


def show(rows):
    print(f"{'nv':>4} {'lam':>3} {'theta0':>9} {'gdot':>5} {'Ca_G':>6} {'regime':>13} {'f/gdot':>7} "
          f"{'KS':>7} {'body/g':>7} {'Jeff':>6} {'theta':>7} {'range':>6} {'a/b':>5} {'dV/V':>8} {'wall':>5}")
    for r in rows:
        print(f"{r['nv']:4d} {r['lam']:3g} {r['theta0']:>9} {r['gdot']:5g} {r['ca']:6.3f} {r['regime']:>13} "
              f"{r['f_over_gdot']:7.4f} {r['ks_over_gdot']:7.4f} {r['body_over_gdot']:+7.3f} "
              f"{r['jeffery_over_gdot']:6.3f} {r['theta_mean']:7.1f} {r['theta_range']:6.1f} {r['ab']:5.2f} "
              f"{r['dV']:+8.5f} {r['wall']:5.0f}", flush=True)


def write_csv(rows):
    with open(CSV, "w") as f:
        f.write(",".join(FIELDS) + "\n")
        for r in rows:
            f.write(",".join(r[k] if isinstance(r[k], str) else f"{r[k]:.6g}" for k in FIELDS) + "\n")


def plot():
    import csv
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(CSV)))
    exp = list(csv.DictReader(l for l in open(EXP) if not l.startswith("#")))
    fig, ax = plt.subplots(figsize=(10, 4.4))
    style = {("reference", 5.0): ("o", "C0", "per-edge theta0, lambda 5"),
             ("sphere", 5.0): ("s", "C1", "theta0 sphere (paper's), lambda 5"),
             ("reference", 1.0): ("^", "C2", "per-edge theta0, lambda 1"),
             ("sphere", 1.0): ("v", "C3", "theta0 sphere, lambda 1")}
    shift = {("reference", 5.0): 0.97, ("sphere", 5.0): 1.0, ("reference", 1.0): 1.03, ("sphere", 1.0): 1.06}
    for key, (m, c, label) in style.items():
        sel = [r for r in rows if r["theta0"] == key[0] and float(r["lam"]) == key[1] and r["nv"] == "162"]
        if not sel:
            continue
        ca = np.array([float(r["ca"]) for r in sel]) * shift[key]    # side by side, not on top
        f = np.array([float(r["f_over_gdot"]) for r in sel])
        ks = np.array([float(r["ks_over_gdot"]) for r in sel])
        reg = np.array([r["regime"] for r in sel])
        tt = reg == "tank-treading"
        ax.plot(ca[tt], f[tt], m, color=c, label=label + ": tank-treading")
        ax.plot(ca[tt], ks[tt], "_", color=c, ms=14, mew=2)
        for name, mk, y, fill in (("tumbling", m, 0.0, "none"), ("intermediate", m, 0.006, "none"),
                                  ("stopped", "x", -0.004, None)):
            s_ = reg == name
            if s_.any():
                kw = dict(mfc=fill) if fill else {}
                ax.plot(ca[s_], 0 * ca[s_] + y, mk, color=c, ms=8, label=f"{label}: {name}", **kw)
    ax.plot([], [], "_", color="k", ms=14, mew=2, label="Keller-Skalak at the cell's a/b, theta")
    for r in exp:
        ax.axhspan(float(r["f_over_gdot_lo"]), float(r["f_over_gdot_hi"]), color="0.88", zorder=0)
        ax.text(0.026, float(r["f_over_gdot_hi"]) - 0.006, r["label"], fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("Ca_G = mu gdot a2 / G  (1.2 cP plasma, G = 6.3 uN/m: 0.055 at 100/s)")
    ax.set_ylabel("tank-treading frequency f / gdot")
    ax.set_ylim(-0.008, 0.11)
    ax.text(0.026, -0.0075, "f = 0 rows: tumbling (0), intermediate (0.006), stopped by an inverted triangle (-0.004)",
            fontsize=6.5)
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("one RBC in Lees-Edwards shear (162 vertices, R0 = 4.9 dx, Re_p = 0.1, 30 strains)", fontsize=9)
    fig.tight_layout()
    fig.savefig(PNG, dpi=110)
    print("wrote", PNG)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--lmp", default=os.path.join(root, "build", "lmp"))
    ap.add_argument("--rbc-mesh", default=os.path.join(root, "build", "rbc_mesh"))
    ap.add_argument("--scratch", default=os.path.join(root, "build", "rbc_shear"))
    ap.add_argument("--gdot", type=float, nargs="+")
    ap.add_argument("--theta0", nargs="+", default=["reference", "sphere"])
    ap.add_argument("--lam", type=float, nargs="+")
    ap.add_argument("--nv", type=int, default=162)
    ap.add_argument("--dx", type=float, default=0.8)
    ap.add_argument("--seed", type=int, default=1, help="the spread mesh's seed")
    ap.add_argument("--strains", type=float, default=30.0)
    ap.add_argument("--re-p", type=float, default=0.1, help="lattice particle Reynolds number (sets dt)")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--vtk", action="store_true")
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("--reanalyse", action="store_true", help="read the runs in --scratch again, do not rerun")
    ap.add_argument("--drag", default="none", help="fix bloodlb/ibm's drag: none (the sweep's) or auto")
    a = ap.parse_args()
    if a.plot_only:
        plot()
        return
    mol = rbc.make_mesh(a.rbc_mesh, a.scratch, nv=a.nv, seed=a.seed)
    if a.vtk:
        os.makedirs(os.path.join(a.scratch, "vtk"), exist_ok=True)
        show([case(a.lmp, mol, a.scratch, 1000.0, "sphere", 5.0, a.strains, a.nv, a.dx, a.re_p, vtk=True)])
        print("VTK files in", os.path.join(a.scratch, "vtk"))
        return
    sweep = a.gdot is None and a.lam is None and a.nv == 162 and a.dx == 0.8 and a.re_p == 0.1 and a.seed == 1 \
        and a.drag == "none"
    if sweep:
        cases = [(g, th, 5.0) for th in a.theta0 for g in GDOTS] + [(g, th, 1.0) for th in a.theta0 for g in LAM1]
    else:
        cases = [(g, th, lam) for th in a.theta0 for lam in (a.lam or [5.0]) for g in (a.gdot or GDOTS)]
    rows = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        futs = [ex.submit(case, a.lmp, mol, a.scratch, g, th, lam, a.strains, a.nv, a.dx, a.re_p,
                          reanalyse=a.reanalyse, seed=a.seed, drag=a.drag) for g, th, lam in cases]
        for fu in futs:
            rows.append(fu.result())
            show(rows[-1:])
    print()
    show(rows)
    if sweep:
        write_csv(rows)
        plot()


if __name__ == "__main__":
    main()
