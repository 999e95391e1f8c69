#!/usr/bin/python3
"""Relative viscosity of a dilute suspension of stiff capsules against Einstein.

N capsules (642-vertex spheres of vertex radius a = 4 dx, Ca = 0.01, the scene of
examples/capsule_shear/capsule.py) at random non-overlapping positions in a periodic box,
Lees-Edwards shear at Re = 0.01, lambda = 1, fix bloodlb/contact against overlaps. The
particle stress from compute bloodlb/stress gives eta_r = 1 + sigma^p_xy / (mu gdot), compared
with Einstein's 1 + 5/2 phi (and Batchelor & Green's + 5.2 phi^2) at the hydrodynamic volume
fraction phi_h = N 4/3 pi a_h^3 / V, a_h the capsule's radius measured from its Stokes drag
(capsule.hydrodynamic_radius), and at the vertices' phi for comparison.

  run.py [--n 4] [--box 32] [--steps 3000] [--seed 3]
The log of the default run is kept here; the scratch files go to build/suspension.

Concentrated suspensions of red blood cells (examples/suspension/rbcs.py: 162-vertex cells,
a = 4 dx, packed by python/bloodlb_pack.py in a 16^3 box):

  run.py --phi 0.2 0.4 --ca 0.055 0.55 [--lam 1] [--strains 4] [--gdot 2e-3]
      relative viscosity eta_r = (sigma^f_xy + sigma^p_xy) / (mu gdot) (compute bloodlb/stress
      with the fluid's stress at each node's own viscosity, the mean over the second half of the run) for each phi and Ca; appends to suspension_rbc.csv here
      and draws doc/img/suspension_rbc.png against Pries et al. 1992's large-tube limit
      (--reuse: from the logs of earlier runs; a run an instability check stopped is kept,
      its window the second half of what it ran, and drawn open)
  run.py --overlap [--phi 0.45] [--ca 5.5] [--lam 5] [--strains 100]
      the no-overlap validation: the cells' vertices dumped every half strain, each checked
      against every other cell's mesh (winding number, all sheared-periodic images); fails if a
      vertex is inside another cell
"""
import argparse
import datetime
import os
import shutil
import sys
import time

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))
sys.path.insert(0, os.path.join(root, "examples", "capsule_shear"))
sys.path.insert(0, here)
import capsule  # noqa: E402
import rbcs  # noqa: E402
from bloodlb import run_lammps, thermo  # noqa: E402


def place(n, box, rad, gap, rng):
    """n centres in the periodic cube, every pair (minimum image) at least 2 rad + gap apart,
    and every centre at least rad + gap from the sheared y boundary (whose ghost images lag a
    step, doc/cells_validation.rst)."""
    pts = []
    while len(pts) < n:
        p = rng.uniform(0, box, 3)
        if not (rad + gap < p[1] < box - rad - gap):
            continue
        if all(np.linalg.norm((p - q + box / 2) % box - box / 2) >= 2 * rad + gap for q in pts):
            pts.append(p)
    return np.array(pts)


CSV_RBC = os.path.join(here, "suspension_rbc.csv")
# eta_r per half strain of every run of 6 strains or more (the start-up overshoot)
CSV_SERIES = os.path.join(here, "suspension_rbc_series.csv")
SERIES_KEYS = ("phi", "ca", "lam", "box", "a", "nv", "seed", "drag", "strain", "eta")
PNG_RBC = os.path.join(root, "doc", "img", "suspension_rbc.png")
# Pries, Neuhaus & Gaehtgens 1992, relative apparent viscosity of blood in large tubes
# (the in-vitro fit's large-diameter limit), at discharge haematocrit 0.2, 0.3, 0.4, 0.45
PRIES = ((0.2, 1.7), (0.3, 2.2), (0.4, 2.8), (0.45, 3.2))


def n_cells(phi, box=rbcs.BOX):
    """Cells of the mesh tool's volume (at scale 1) that make phi in the box, at least 2."""
    return max(2, int(phi * box ** 3 / 89.593))    # 89.593: the 162-vertex mesh's volume at scale 1


def viscosity(a):
    rows = []
    for phi in a.phi:
        for ca in a.ca:
            box = a.rbc_box
            nc = a.rbc_cells or n_cells(phi, box)
            work = os.path.join(a.scratch, f"rbc_phi{phi:g}_ca{ca:g}_lam{a.lam:g}_s{a.seed}" +
                                (f"_b{box:g}" if box != rbcs.BOX else "") +
                                (f"_c{nc}" if a.rbc_cells else "") + (f"_n{a.mesh_n}" if a.mesh_n != 4 else "") +
                                (f"_drag{a.drag}" if a.drag != "none" else "") + (f"_st{a.stencil}" if a.stencil != "2" else "") + "".join(f"_{kv}" for kv in a.vary) +
                                ("_nocontact" if a.no_contact else ""))
            g = rbcs.build(work, a.rbc_mesh, nc, phi, seed=a.seed, box=box, n=a.mesh_n)
            steps = int(round(a.strains / a.gdot))
            t0 = time.time()
            failed = 0
            if not (a.reuse and os.path.exists(os.path.join(work, "log.rbc"))):
                try:
                    ibm = f"every {a.every}" + (f" stencil {a.stencil}" if a.stencil != "2" else "")
                    run_lammps(a.lmp, work, rbcs.script(g, ca, a.gdot, steps, lam=a.lam, thermo_every=50, ibm=ibm,
                                                        contact=not a.no_contact, dump_every=a.dump,
                                                        vary=vary(a.vary), drag=a.drag), "rbc", timeout=None)
                except RuntimeError:
                    pass
            log = open(os.path.join(work, "log.rbc")).read()
            err = next((ln for ln in log.splitlines() if ln.startswith("ERROR")), None)
            if err:
                # an instability check ended the run: what it wrote until then is kept, marked
                print(f"phi {phi:g} Ca {ca:g}: stopped early: {err}", flush=True)
                failed = 1
            wall = time.time() - t0
            t = thermo(log)[-1]
            half = t["v_strain"] >= 0.5 * t["v_strain"][-1]
            # the suspension's shear stress: the cells' stresslets plus the fluid's mean viscous
            # stress with each node's own viscosity (lambda mu inside the cells)
            sxy = t["c_st[4]"][half] + t["c_st[10]"][half] - rbcs.MU * a.gdot
            # error proxy: the means of the two halves of the averaged window
            q = np.array_split(sxy, 2)
            eta = 1 + sxy.mean() / (rbcs.MU * a.gdot)
            d_eta = abs(q[0].mean() - q[1].mean()) / (rbcs.MU * a.gdot)
            r = dict(phi=g["phi"], ca=ca, lam=a.lam, n=g["n_cells"], strains=t["v_strain"][-1], eta=eta, d_eta=d_eta,
                     dA=t["f_shape[3]"][-1], dV=t["f_shape[4]"][-1], seed=a.seed, failed=failed, wall=wall,
                     box=box, a=g["a"], nv=g["nv"], drag=0.0 if a.drag == "none" else 1.0)
            rows.append(r)
            if t["v_strain"][-1] >= 6:
                append_series(r, t, a.gdot)
            print(f"phi {r['phi']:.3f} ({r['n']} cells, a = {g['a']:.2f} dx)  Ca {ca:g}  lambda {a.lam:g}: eta_r = "
                  f"{eta:.3f} (halves of the window differ by {d_eta:.3f}), {r['strains']:.2f} strains"
                  f"{' (stopped)' if failed else ''}, max |A/A0-1| {r['dA']:.3f}, |V/V0-1| {r['dV']:.3f}", flush=True)
    new = not os.path.exists(CSV_RBC)
    keys = ("phi", "ca", "lam", "n", "strains", "eta", "d_eta", "dA", "dV", "seed", "failed", "box", "a", "nv", "drag")
    with open(CSV_RBC, "a") as f:
        if new:
            f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join(f"{r[k]:.6g}" for k in keys) + "\n")
    plot_rbc()


def vary(items):
    """--vary KEY=VALUE ... as rbcs.script's vary (numbers, or text for theta0)."""
    out = {}
    for kv in items:
        k, _, val = kv.partition("=")
        if k not in rbcs.VARY:
            sys.exit(f"--vary: unknown key {k!r} (one of {', '.join(rbcs.VARY)})")
        out[k] = val if isinstance(rbcs.VARY[k], str) else float(val)
    return out


def append_series(r, t, gdot):
    """eta_r of run r averaged over each half strain of its thermo t, appended to CSV_SERIES."""
    s = t["v_strain"]
    eta = (t["c_st[4]"] + t["c_st[10]"]) / (rbcs.MU * gdot)
    new = not os.path.exists(CSV_SERIES)
    with open(CSV_SERIES, "a") as f:
        if new:
            f.write(",".join(SERIES_KEYS) + "\n")
        for lo in np.arange(0.0, s[-1] - 1e-9, 0.5):
            sel = (s > lo) & (s <= lo + 0.5)
            if sel.any():
                v = dict(r, strain=lo + 0.25, eta=eta[sel].mean())
                f.write(",".join(f"{v[k]:.6g}" for k in SERIES_KEYS) + "\n")


def pries(h):
    """Pries, Neuhaus & Gaehtgens 1992's in-vitro fit in its large-tube limit (eta_45 = 3.2,
    C = -0.8): 1.70, 2.21, 2.81 at 0.2, 0.3, 0.4."""
    return 1.0 + 2.2 * ((1.0 - h) ** -0.8 - 1.0) / (0.55 ** -0.8 - 1.0)


def hydrodynamic_phi(phi, a, delta=0.45):
    """The volume fraction of cells thickened all round by the immersed boundary's delta (dx;
    the capsule's drag radius exceeds its vertices' by 0.45 dx at a = 4): phi (1 + delta A / V),
    A / V = 5.62 / a for the mesh tool's cell of radius a (dx)."""
    return phi * (1.0 + delta * 5.62 / a)


def plot_rbc():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = np.atleast_1d(np.genfromtxt(CSV_RBC, delimiter=",", names=True))
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.4), gridspec_kw={"width_ratios": [1.4, 1]})
    h = np.linspace(0, 0.5, 101)
    ax.plot(h, pries(h), "k-", label="Pries et al. 1992, large tubes")
    px, py = zip(*PRIES)
    ax.plot(px, py, "k.")
    hh = h[hydrodynamic_phi(h, 3.93) <= 0.6]    # the fit's range
    ax.plot(hh, pries(hydrodynamic_phi(hh, 3.93)), "k--", lw=0.8,
            label="the same at the IB's hydrodynamic phi (a = 3.9 dx)")
    std = (rows["box"] == rbcs.BOX) & (rows["nv"] == 162) & (rows["lam"] == 5)
    # the friction-coupled 10-strain runs (the dense boxes' fix) and the 3-strain runs without it
    fixed = std & (rows["drag"] == 1) & (rows["strains"] >= 9.99) & (rows["seed"] == 1)
    before = std & (rows["drag"] == 0) & (rows["strains"] <= 3.5)
    for idx, ca in enumerate(sorted(set(rows["ca"][fixed | before]))):
        s2 = fixed & (rows["ca"] == ca)
        if s2.any():
            o = np.argsort(rows["phi"][s2])
            ax.errorbar(rows["phi"][s2][o], rows["eta"][s2][o], yerr=rows["d_eta"][s2][o], fmt="s-", capsize=3,
                        color=f"C{idx}", label=f"Ca {ca:g}, lambda 5, drag auto: strains 5-10 of 10")
        for bad in (0, 1):
            s2 = before & (rows["ca"] == ca) & (rows["failed"] == bad)
            if s2.any():
                ax.errorbar(rows["phi"][s2], rows["eta"][s2], yerr=rows["d_eta"][s2], fmt="o", capsize=3,
                            color=f"C{idx}", alpha=0.5, mfc="none" if bad else f"C{idx}",
                            label=f"Ca {ca:g}, lambda 5, drag none: " + ("stopped early" if bad else "3 strains"))
    other = ~(fixed | before)
    ax.plot(rows["phi"][other], rows["eta"][other], "x", color="0.5", ms=4,
            label="the other runs of suspension_rbc.csv (single changes, seed 2, boxes, meshes)")
    ax.set_xlabel("haematocrit phi")
    ax.set_ylabel("relative viscosity eta_r")
    ax.set_xlim(0, 0.5)
    ax.set_ylim(1, 16)
    ax.legend(fontsize=6.5, loc="upper left")
    ax.set_title("reduced RBC suspensions (16^3 box, 162-vertex cells, a = 3.9 dx)", fontsize=8)
    if os.path.exists(CSV_SERIES):
        ser = np.atleast_1d(np.genfromtxt(CSV_SERIES, delimiter=",", names=True))
        keys = sorted(set(zip(ser["phi"], ser["ca"], ser["lam"], ser["box"], ser["a"], ser["nv"], ser["seed"],
                              ser["drag"])))
        for k in keys:
            sel = np.all([ser[n] == v for n, v in zip(SERIES_KEYS[:8], k)], axis=0)
            ax2.plot(ser["strain"][sel], ser["eta"][sel], marker="o", ms=3,
                     label=f"phi {k[0]:g}, Ca {k[1]:g}, lambda {k[2]:g}, a {k[4]:.1f} dx, {k[5]:.0f} v, seed {k[6]:g}"
                          + (", drag auto" if k[7] else ""), ls="-" if k[7] else ":")
        ax2.axhline(pries(0.2), color="k", lw=0.8)
        ax2.axhline(pries(hydrodynamic_phi(0.2, 3.93)), color="k", ls="--", lw=0.8)
        ax2.set_xlabel("strain")
        ax2.set_ylabel("eta_r over each half strain")
        ax2.set_ylim(1, 8.5)    # (room for the legend above the curves)
        ax2.legend(fontsize=5.5, loc="upper right")
        ax2.set_title("start-up overshoot (lines: Pries at phi and at phi_h, a = 3.9 dx)", fontsize=8)
    fig.tight_layout()
    fig.savefig(PNG_RBC, dpi=110)
    print("wrote", PNG_RBC)


def overlap(a):
    phi = a.phi[0]
    work = os.path.join(a.scratch, f"overlap_phi{phi:g}_ca{a.ca[0]:g}_lam{a.lam:g}")
    g = rbcs.build(work, a.rbc_mesh, n_cells(phi), phi, seed=a.seed)
    per = int(round(0.5 / a.gdot))
    steps = per * int(round(2 * a.strains))
    try:
        out = run_lammps(a.lmp, work, rbcs.script(g, a.ca[0], a.gdot, steps, lam=a.lam, contact=not a.no_contact,
                                                  dump_every=per, thermo_every=per, ibm=f"every {a.every}",
                                                  drag=a.drag),
                         "overlap", timeout=None)
        failed = None
    except RuntimeError:
        # an instability check ended the run: the frames written until then are still checked
        out = open(os.path.join(work, "log.overlap")).read()
        failed = next((ln for ln in out.splitlines() if ln.startswith("ERROR")), "no ERROR line")
    worst = 0.0
    for step, xy, L, mol, X in rbcs.frames(os.path.join(work, "cells.dump")):
        w, pair = rbcs.deepest_overlap(X, mol, g["tri"], L, xy)
        worst = max(worst, w)
        print(f"step {step:7d} strain {step * a.gdot:6.2f}: largest winding number of a vertex in another cell "
              f"{w:.2e}{f' (cells {pair})' if w > 0.5 else ''}", flush=True)
    t = thermo(out)[-1]
    print(f"{g['n_cells']} cells, phi {g['phi']:.3f}, Ca {a.ca[0]:g}, lambda {a.lam:g}, every {a.every}, "
          f"{t['v_strain'][-1]:.1f} strains: {'OVERLAP' if worst > 0.5 else 'no overlap'} (largest winding "
          f"number {worst:.2e}); max |A/A0-1| {t['f_shape[3]'].max():.3f}, |V/V0-1| {t['f_shape[4]'].max():.3f}")
    if failed:
        print(f"the run stopped early: {failed}")
    return worst <= 0.5 and not failed


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--lmp", default=os.path.join(root, "build", "lmp"))
    ap.add_argument("--scratch", default=os.path.join(root, "build", "suspension"))
    ap.add_argument("--n", type=int, default=4)
    ap.add_argument("--box", type=int, default=32)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--rbc-mesh", default=os.path.join(root, "build", "rbc_mesh"))
    ap.add_argument("--phi", type=float, nargs="+", help="RBC suspensions: haematocrits")
    ap.add_argument("--ca", type=float, nargs="+", default=[0.055], help="capillary numbers mu gdot a / G_s")
    ap.add_argument("--lam", type=float, default=1.0, help="viscosity ratio (fix bloodlb/contrast)")
    ap.add_argument("--gdot", type=float, default=2e-3, help="shear rate (lattice units)")
    ap.add_argument("--rbc-box", type=float, default=rbcs.BOX, help="(--phi) the RBC box's edge (dx)")
    ap.add_argument("--rbc-cells", type=int, default=0,
                    help="(--phi) number of cells (default: phi's at the mesh tool's size, so a ~ 4 dx); "
                         "fewer cells in a larger box are larger cells")
    ap.add_argument("--mesh-n", type=int, default=4, help="(--phi) rbc_mesh --n: 4 is 162 vertices, 8 is 642")
    ap.add_argument("--strains", type=float, default=4.0)
    ap.add_argument("--every", type=int, default=1, help="fix bloodlb/ibm every K")
    ap.add_argument("--drag", default="auto", help="fix bloodlb/ibm drag none|auto|ZETA for the RBC runs (default auto: "
                         "with none the dense boxes fold, doc/cells_validation.rst)")
    ap.add_argument("--overlap", action="store_true")
    ap.add_argument("--no-contact", action="store_true", help="without fix bloodlb/contact")
    ap.add_argument("--stencil", default="2", help="(--phi) fix bloodlb/ibm stencil")
    ap.add_argument("--dump", type=int, default=0, help="(--phi) the vertices to cells.dump every N steps (fold.py)")
    ap.add_argument("--vary", nargs="+", default=[], metavar="KEY=VALUE",
                    help="(--phi) one change of the scene: contact=F, kc=F, kd=F (factors on the contact "
                         "strength and the moduli), range=R (contact range and cutoff, dx), theta0=sphere")
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("--reuse", action="store_true", help="(--phi) read the runs' logs in --scratch, do not rerun")
    a = ap.parse_args()
    if a.plot_only:
        plot_rbc()
        return
    if a.overlap:
        a.phi = a.phi or [0.45]
        sys.exit(0 if overlap(a) else 1)
    if a.phi:
        viscosity(a)
        return
    A = 4.0
    p = capsule.parameters(A, 0.01, 0.01)
    ah, _ = capsule.hydrodynamic_radius(a.lmp, os.path.join(a.scratch, "drag"), p, 8 * int(A))
    work = os.path.join(a.scratch, "shear")
    os.makedirs(work, exist_ok=True)
    capsule.write_molecule(os.path.join(work, "capsule3.mol"), 3, A)
    c = place(a.n, a.box, A, 1.5, np.random.default_rng(a.seed))
    head = capsule.scene(p, a.box, 1.0).split("timestep")[0]
    head = head.replace(f"create_atoms 0 single {a.box / 2} {a.box / 2} {a.box / 2} mol cap 1 remap yes units box",
                        "\n".join(f"create_atoms 0 single {x!r} {y!r} {z!r} mol cap {k + 1} remap yes units box"
                                  for k, (x, y, z) in enumerate(c)))
    s = head + f"""timestep 1.0
fix fl all bloodlb/fluid dx 1.0 viscosity {capsule.MU!r} density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl
fix touch all bloodlb/contact strength 1e-4
fix shear all deform 1 xy erate {p['gdot']!r} remap v
compute st all bloodlb/stress
thermo_style custom step c_st[4] f_touch
thermo_modify format float %.10g
thermo 100
run {a.steps}
"""
    out = run_lammps(a.lmp, work, s, "suspension")
    stamp = datetime.date.today().strftime("%d%b%y")
    shutil.copy(os.path.join(work, "log.suspension"), os.path.join(here, f"log.{stamp}.suspension.g++.1"))
    t = thermo(out)[-1]
    n3 = len(t["Step"]) // 3
    sxy = t["c_st[4]"][-n3:].mean()
    eta = 1 + sxy / (capsule.MU * p["gdot"])
    V = a.box ** 3
    phi_h, phi_a = a.n * 4 / 3 * np.pi * ah ** 3 / V, a.n * 4 / 3 * np.pi * A ** 3 / V
    print(f"{a.n} capsules, box {a.box}^3, a = {A} dx, a_h = {ah:.3f} dx (drag), Ca 0.01, Re 0.01, "
          f"{a.steps} steps (last third averaged)")
    print(f"phi_h = {phi_h:.4f} (vertex radius: {phi_a:.4f})")
    print(f"eta_r = {eta:.4f}   (eta_r - 1 = {eta - 1:.4f})")
    print(f"Einstein 1 + 2.5 phi_h = {1 + 2.5 * phi_h:.4f}; + 5.2 phi_h^2 = {1 + 2.5 * phi_h + 5.2 * phi_h ** 2:.4f}; "
          f"with the vertex phi: {1 + 2.5 * phi_a:.4f}")
    print(f"(eta_r - 1) / (2.5 phi_h) = {(eta - 1) / (2.5 * phi_h):.4f}")


if __name__ == "__main__":
    main()
