#!/usr/bin/python3
"""A spherical capsule in Lees-Edwards shear against small-deformation theory.

The capsule (642-vertex geodesic sphere, radius a lattice spacings, membrane bond_style wlc/pow
+ local area term, no bending, no global area term; K_s = 3 G_s; lambda = 1) sits at the centre
of a periodic box of 8a, sheared at Re = gdot a^2 / nu = 0.1. The steady Taylor deformation D
(compute bloodlb/cell shape volume: the equivalent ellipsoid of the enclosed solid) is compared
with Barthes-Biesel & Rallison (1981), D = (5/8) Ca (3 + G_s/K_s), and the inclination with
its 45 degree limit. doc/cells_validation.rst has the results and their discussion.

  run.py                   Ca = 0.0125 ... 0.3 at a = 4 (the log of Ca = 0.05 is kept here)
  run.py --resolutions     Ca = 0.025 at a = 4, 6, 8: D/D_theory against 1/a, extrapolated
  run.py --ca 0.05 --a 4   any other case
  run.py --plot-only       redraw doc/img/capsule_shear.png from capsule_shear.csv
The sweep writes capsule_shear.csv here (the one kept is of the default sweep) and draws
doc/img/capsule_shear.png. Other logs go to --scratch (default build/capsule_shear).
"""
import argparse
import datetime
import os
import shutil
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import capsule  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))
CSV = os.path.join(here, "capsule_shear.csv")
PNG = os.path.join(root, "doc", "img", "capsule_shear.png")
FIELDS = ("a", "ca", "ks", "D", "Dth", "ratio", "theta", "drift", "dV", "wall")


def write_csv(rows):
    with open(CSV, "w") as f:
        f.write(",".join(FIELDS) + "\n")
        for r in rows:
            f.write(",".join(f"{r[k]:.6g}" for k in FIELDS) + "\n")


def plot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = np.genfromtxt(CSV, delimiter=",", names=True)
    ks = rows["ks"][0]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.6))
    c = np.linspace(0, rows["ca"].max() * 1.05, 50)
    lin = np.array([capsule.linear_response(x, ks) for x in c[1:]])
    ax.plot(c, capsule.bbr_deformation(c, ks), "k-", label="Barthes-Biesel & Rallison 1981")
    ax.plot(c[1:], lin[:, 0], "k:", label="linear dynamics with rotation")
    ax.plot(rows["ca"], rows["D"], "o", label=f"a = {rows['a'][0]:g} dx (vertex radius)")
    ax.set_xlabel("Ca = mu gdot a / G_s")
    ax.set_ylabel("Taylor deformation D")
    ax.legend(fontsize=8)
    bx.plot(rows["ca"], rows["theta"], "o")
    bx.plot(c[1:], lin[:, 1], "k:", label="linear dynamics with rotation")
    bx.axhline(45, color="k", lw=0.8)
    bx.legend(fontsize=8)
    bx.set_xlabel("Ca")
    bx.set_ylabel("inclination (degrees)")
    fig.suptitle(f"capsule in Lees-Edwards shear, K_s = {ks:g} G_s, lambda = 1, Re = 0.1", fontsize=9)
    fig.tight_layout()
    fig.savefig(PNG, dpi=110)
    print("wrote", PNG)


def case(lmp, scratch, a, ca, re, strains, ks, keep=False):
    p = capsule.parameters(a, ca, re, ks_over_gs=ks)
    name = f"capsule_a{a:g}_ca{ca:g}_k{ks:g}"
    work = os.path.join(scratch, name)
    t0 = time.time()
    # a = 8 takes about an hour on a busy machine: no time limit but the user's
    r = capsule.run(lmp, work, p, int(round(8 * a)), strains, "capsule", timeout=None)
    wall = time.time() - t0
    if keep:
        stamp = datetime.date.today().strftime("%d%b%y")
        shutil.copy(os.path.join(work, "log.capsule"), os.path.join(here, f"log.{stamp}.capsule_shear.g++.1"))
    s = capsule.steady(r)
    th = capsule.bbr_deformation(ca, ks)
    return dict(a=a, ca=ca, ks=ks, D=s["D"], Dth=th, ratio=s["D"] / th, theta=s["theta"],
                drift=s["drift"], dV=r["volume"][-1] / r["volume"][0] - 1, wall=wall, steps=r["strain"][-1] / p["gdot"])


def show(rows):
    print(f"{'a/dx':>5} {'Ca':>7} {'Ks/Gs':>5} {'D':>9} {'D_BBR':>9} {'D/D_BBR':>8} {'theta':>7} "
          f"{'drift':>7} {'dV/V':>8} {'wall s':>7}")
    for r in rows:
        print(f"{r['a']:5g} {r['ca']:7.4f} {r['ks']:5g} {r['D']:9.5f} {r['Dth']:9.5f} {r['ratio']:8.4f} "
              f"{r['theta']:7.2f} {r['drift']:+7.4f} {r['dV']:+8.5f} {r['wall']:7.0f}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--lmp", default=os.path.join(root, "build", "lmp"))
    ap.add_argument("--scratch", default=os.path.join(root, "build", "capsule_shear"))
    ap.add_argument("--ca", type=float, nargs="+", default=[0.0125, 0.025, 0.05, 0.1, 0.2, 0.3])
    ap.add_argument("--a", type=float, default=4.0, help="capsule radius in lattice spacings")
    ap.add_argument("--re", type=float, default=0.1)
    ap.add_argument("--ks", type=float, default=3.0, help="K_s / G_s")
    ap.add_argument("--strains", type=float, default=5.0)
    ap.add_argument("--resolutions", action="store_true")
    ap.add_argument("--plot-only", action="store_true")
    a = ap.parse_args()
    if a.plot_only:
        plot()
        return
    rows = []
    if a.resolutions:
        for rad in (4.0, 6.0, 8.0):
            rows.append(case(a.lmp, a.scratch, rad, 0.025, a.re, a.strains, a.ks))
            show(rows[-1:])
        inv = np.array([1 / r["a"] for r in rows])
        rat = np.array([r["ratio"] for r in rows])
        c1, c0 = np.polyfit(inv, rat, 1)
        print()
        show(rows)
        print(f"fit D/D_BBR = {c0:.4f} + {c1:.3f} dx/a: extrapolated to a -> infinity {c0:.4f} "
              f"({100 * (c0 - 1):+.1f}% from theory; the issue's bound 5%)")
        return
    for ca in a.ca:
        rows.append(case(a.lmp, a.scratch, a.a, ca, a.re, a.strains, a.ks,
                         keep=(ca == 0.05 and a.a == 4.0 and a.ks == 3.0)))
        show(rows[-1:])
    print()
    show(rows)
    if a.ca == ap.get_default("ca") and a.a == 4.0:
        write_csv(rows)
        plot()


if __name__ == "__main__":
    main()
