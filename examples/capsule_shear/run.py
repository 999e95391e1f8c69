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
  run.py --every 1 2 5 10 20 40   the membrane update interval K of fix bloodlb/ibm (every K) at
                           Ca = 0.025 (--ca), a = 4: D and theta against K = 1, cost per step,
                           the largest stable K; writes capsule_every.csv, doc/img/capsule_every.png
                           (--plot-only --every redraws it)
  run.py --lam 5 --ca ...  the viscosity ratio (fix bloodlb/contrast): D and theta against Ca
                           into capsule_lambda.csv (also --lam 1, --a 6), drawn with the
                           published neo-Hookean points (capsule_published.csv) and the drop's
                           linear dynamics for each lambda
  run.py --chart stencil|vertices|radius [--only ...]   accuracy against cost: each case differs
                           from a = 4, 642 vertices, stencil 2 in one parameter; rows of
                           capsule_cost.csv; --drag adds each row's hydrodynamic radius and the
                           errors at it; --plot-cost draws doc/img/capsule_cost.png
  run.py --stability ca|re --fixed X --start Y [--factor F --cap Z]   per kernel (--stencils), the
                           largest (F > 1) or smallest (F < 1) Ca at Re X, or Re at Ca X, that
                           runs --strains without an ERROR; rows of capsule_stability.csv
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
CSV_K = os.path.join(here, "capsule_every.csv")
PNG_K = os.path.join(root, "doc", "img", "capsule_every.png")
FIELDS_K = ("every", "ca", "D", "theta", "errD", "errtheta", "step_s", "bond_s", "ok", "cpu_per_strain")
FIELDS = ("a", "ca", "ks", "D", "Dth", "ratio", "theta", "drift", "dV", "wall")
CSV_LAM = os.path.join(here, "capsule_lambda.csv")
FIELDS_LAM = ("lam", "a", "ca", "ks", "D", "theta", "drift", "dV", "cpu_per_strain", "ok", "error")
CSV_COST = os.path.join(here, "capsule_cost.csv")
FIELDS_COST = ("param", "value", "a", "nv", "stencil", "every", "ca", "D", "theta", "errD", "errtheta",
               "cpu_per_strain", "strains", "ok", "error", "ah", "errD_h", "errtheta_h")
CSV_STAB = os.path.join(here, "capsule_stability.csv")
FIELDS_STAB = ("stencil", "var", "value", "fixed", "ok", "strains", "stiffness", "mach", "error", "lam")
CSV_BI = os.path.join(here, "capsule_published.csv")
PNG_COST = os.path.join(root, "doc", "img", "capsule_cost.png")


def write_csv(rows):
    with open(CSV, "w") as f:
        f.write(",".join(FIELDS) + "\n")
        for r in rows:
            f.write(",".join(f"{r[k]:.6g}" for k in FIELDS) + "\n")


def published():
    """The published neo-Hookean points of capsule_published.csv (Ca in capsule.py's Ca_G)."""
    import csv
    with open(CSV_BI) as f:
        return list(csv.DictReader(ln for ln in f if not ln.startswith("#")))


def plot():
    """doc/img/capsule_shear.png: D and the inclination against Ca at lambda = 1
    (capsule_shear.csv and the lambda = 1 rows of capsule_lambda.csv) and lambda = 5
    (capsule_lambda.csv), the linear dynamics for each lambda, Barthes-Biesel & Rallison's
    first-order law and the published neo-Hookean curves (capsule_published.csv)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = np.genfromtxt(CSV, delimiter=",", names=True)
    ks = rows["ks"][0]
    lr = [r for r in _rows(CSV_LAM) if r["ok"] == "1" and float(r["a"]) == 4.0]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    cmax = 0.32
    c = np.linspace(0, cmax, 60)
    ax.plot(c, capsule.bbr_deformation(c, ks), "k-", lw=0.8, label="Barthes-Biesel & Rallison 1981 (any lambda)")
    for lam, col in ((1.0, "C0"), (5.0, "C3")):
        lin = np.array([capsule.linear_response(x, ks, lam) for x in c[1:]])
        ax.plot(c[1:], lin[:, 0], ":", color=col, label=f"linear dynamics with rotation, lambda {lam:g}")
        bx.plot(c[1:], lin[:, 1], ":", color=col, label=f"linear dynamics, lambda {lam:g}")
        ca = [float(r["ca"]) for r in lr if float(r["lam"]) == lam]
        D = [float(r["D"]) for r in lr if float(r["lam"]) == lam]
        th = [float(r["theta"]) for r in lr if float(r["lam"]) == lam]
        if lam == 1.0:
            ca, D, th = list(rows["ca"]) + ca, list(rows["D"]) + D, list(rows["theta"]) + th
        o = np.argsort(ca)
        ax.plot(np.array(ca)[o], np.array(D)[o], "o-", color=col, label=f"this code, lambda {lam:g}, a = 4 dx")
        bx.plot(np.array(ca)[o], np.array(th)[o], "o-", color=col, label=f"this code, lambda {lam:g}")
    for src, mk in (("Ramanujan", "s"), ("Doddi", "^")):
        pts = [r for r in published() if r["source"].startswith(src) and float(r["ca_G"]) <= cmax]
        ax.errorbar([float(r["ca_G"]) for r in pts], [float(r["D"]) for r in pts],
                    yerr=[float(r["err"]) for r in pts], fmt=mk, color="k", mfc="none",
                    label=pts[0]["source"].split(" 19")[0].split(" 20")[0] + " (neo-Hookean, lambda 1)")
    ax.set_xlim(0, cmax)
    ax.set_ylim(0, 0.45)
    ax.set_xlabel("Ca = mu gdot a / G_s")
    ax.set_ylabel("Taylor deformation D")
    ax.legend(fontsize=6.5)
    bx.axhline(45, color="k", lw=0.8)
    bx.set_xlim(0, cmax)
    bx.legend(fontsize=7)
    bx.set_xlabel("Ca")
    bx.set_ylabel("inclination (degrees)")
    fig.suptitle(f"capsule in Lees-Edwards shear, K_s = {ks:g} G_s, Re = 0.1, 642 vertices (wlc/pow + local area)",
                 fontsize=9)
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


def attempt(lmp, work, p, strains, ibm="", lam=1.0, every=50):
    """One capsule run; returns (result or None, the first ERROR line or '', the last strain
    reached, CPU seconds per strain). A run that stops with an ERROR, or whose D is not finite,
    has failed (an instability check fired or the fluid broke down)."""
    try:
        r = capsule.run(lmp, work, p, int(round(8 * p["a"])), strains, "capsule", every=every,
                        timeout=None, ibm=ibm, lam=lam)
    except RuntimeError:
        log = open(os.path.join(work, "log.capsule")).read()
        err = [ln for ln in log.splitlines() if ln.startswith("ERROR")]
        t = capsule.thermo(log)
        reached = t[-1]["v_strain"][-1] if t and len(t[-1].get("v_strain", [])) else 0.0
        return None, (err[0] if err else "no ERROR line"), reached, np.nan
    cpu = r["loop"][2] / p["gdot"]
    if not np.all(np.isfinite(r["D"])):
        return None, "D not finite", r["strain"][-1], cpu
    return r, "", r["strain"][-1], cpu


def _upsert(path, fields, keys, row):
    """Replace the row of `path` with the same values of `keys` (or append it): sweeps are
    resumable and partial results are kept as they come."""
    rows = []
    if os.path.exists(path):
        import csv
        with open(path) as f:
            rows = list(csv.DictReader(f))
    # a column added later reads as its default (lam = 1) in the older rows
    rows = [r for r in rows if any(_fmt(r.get(k) or "1") != _fmt(row[k]) for k in keys)]
    rows.append(row)
    with open(path, "w") as f:
        f.write(",".join(fields) + "\n")
        for r in rows:
            f.write(",".join(_fmt(r.get(k, "nan")) for k in fields) + "\n")


def _fmt(v):
    try:
        return f"{float(v):.6g}"
    except ValueError:
        return str(v).replace(",", ";")


def lambda_sweep(lmp, scratch, lam, cas, a, re, strains, ks=3.0):
    """D and the inclination against Ca at viscosity ratio lam (fix bloodlb/contrast), one row of
    capsule_lambda.csv per case."""
    for ca in cas:
        p = capsule.parameters(a, ca, re, ks_over_gs=ks)
        work = os.path.join(scratch, f"lam{lam:g}_a{a:g}_ca{ca:g}")
        r, err, reached, cpu = attempt(lmp, work, p, strains, lam=lam)
        row = dict(lam=lam, a=a, ca=ca, ks=ks, D=np.nan, theta=np.nan, drift=np.nan, dV=np.nan,
                   cpu_per_strain=cpu, ok=0, error=err)
        if r is not None:
            s = capsule.steady(r)
            row.update(D=s["D"], theta=s["theta"], drift=s["drift"],
                       dV=r["volume"][-1] / r["volume"][0] - 1, ok=1)
        _upsert(CSV_LAM, FIELDS_LAM, ("lam", "a", "ca", "ks"), row)
        print(f"lambda {lam:g} a {a:g} Ca {ca:g}: D = {row['D']:.5f} (BBR {capsule.bbr_deformation(ca, ks):.5f}), "
              f"theta = {row['theta']:.2f}, drift {row['drift']:+.4f}, dV {row['dV']:+.5f}, "
              f"{cpu:.1f} CPU s/strain {err}", flush=True)


# accuracy against cost: each case differs from the base (a = 4, 642 vertices, stencil 2,
# every 1, Ca 0.025) in one parameter
CHART_CASES = {
    "stencil": [dict(stencil=s) for s in ("2", "3", "4", "cos")],
    "radius": [dict(a=r) for r in (4.0, 6.0, 8.0)],
    "vertices": [dict(level=lv) for lv in (2, 3, 4)],
}


def chart_sweep(lmp, scratch, which, ca, re, strains, only=None):
    """The capsule at one Ca for each case of CHART_CASES[which]: D and the inclination against
    the linear membrane dynamics with the rotation kept at the vertex radius (capsule.
    linear_response; its D is Barthes-Biesel & Rallison's to O(Ca^3)) and the CPU seconds per
    strain, one row of capsule_cost.csv each."""
    for c in CHART_CASES[which]:
        q = dict(a=4.0, level=3, stencil="2")
        q.update(c)
        value = c[list(c)[0]]
        if only and str(value) not in only:
            continue
        p = capsule.parameters(q["a"], ca, re, level=q["level"])
        work = os.path.join(scratch, f"chart_{which}_{value}_ca{ca:g}")
        ibm = f"stencil {q['stencil']}" if q["stencil"] != "2" else ""
        r, err, reached, cpu = attempt(lmp, work, p, strains, ibm=ibm)
        Dl, thl = capsule.linear_response(ca, 3.0)
        row = dict(param=which, value=value, a=q["a"], nv=p["nv"], stencil=q["stencil"], every=1, ca=ca,
                   D=np.nan, theta=np.nan, errD=np.nan, errtheta=np.nan, cpu_per_strain=cpu,
                   strains=reached, ok=0, error=err)
        if r is not None:
            s = capsule.steady(r)
            row.update(D=s["D"], theta=s["theta"], errD=s["D"] / Dl - 1, errtheta=s["theta"] - thl, ok=1)
        _upsert(CSV_COST, FIELDS_COST, ("param", "value", "ca"), row)
        print(f"{which} = {value}: D = {row['D']:.5f} ({100 * row['errD']:+.2f}% of {Dl:.5f}), theta = "
              f"{row['theta']:.2f} ({row['errtheta']:+.2f} deg of {thl:.2f}), {cpu:.1f} CPU s per strain {err}",
              flush=True)
    plot_cost()


def drag_rows(lmp, scratch):
    """The hydrodynamic radius a_h (capsule.hydrodynamic_radius, the same stencil, radius and
    mesh) of each row of capsule_cost.csv, and its errors against the theory at Ca_h = Ca a_h/a
    (the resolution's offset removed), written back into the rows."""
    import csv
    rows = _rows(CSV_COST)
    done = {}
    for row in rows:
        if row["ok"] != "1":
            continue
        key = (row["stencil"], row["a"], row["nv"])
        if key not in done and row.get("ah", "nan") not in ("", "nan"):
            done[key] = float(row["ah"])    # measured before: kept (rerun a case to renew it)
        if key not in done:
            a_ = float(row["a"])
            level = {162: 2, 642: 3, 2562: 4}[int(float(row["nv"]))]
            p = capsule.parameters(a_, float(row["ca"]), 0.1, level=level)
            ibm = f"stencil {row['stencil']}" if row["stencil"] != "2" else ""
            done[key] = capsule.hydrodynamic_radius(lmp, os.path.join(scratch, "drag_" + "_".join(key)), p,
                                                    int(round(8 * a_)), ibm=ibm)[0]
            print(f"stencil {row['stencil']}, a {a_:g}, {row['nv']} vertices: a_h = {done[key]:.4f}", flush=True)
        ah = done[key]
        Dl, thl = capsule.linear_response(float(row["ca"]) * ah / float(row["a"]), 3.0)
        row.update(ah=ah, errD_h=float(row["D"]) / Dl - 1, errtheta_h=float(row["theta"]) - thl)
    with open(CSV_COST, "w") as f:
        f.write(",".join(FIELDS_COST) + "\n")
        for row in rows:
            f.write(",".join(_fmt(row.get(k, "nan")) for k in FIELDS_COST) + "\n")


def stability_sweep(lmp, scratch, stencils, var, fixed, start, strains, factor=2.0, refine=2, cap=None,
                    lam=1.0):
    """Per kernel, the largest value of `var` ('ca' at Re = fixed, or 're' at Ca = fixed: the
    lattice time step at fixed physics) with which the capsule (a = 4, 642 vertices) runs
    `strains` strains without an ERROR: values grow by `factor` from `start` until a run fails
    (or `cap`), then `refine` geometric bisections of the last bracket. One row of
    capsule_stability.csv per run."""
    for st in stencils:
        ibm = f"stencil {st}" if st != "2" else ""

        def trial(v):
            ca, re = (v, fixed) if var == "ca" else (fixed, v)
            p = capsule.parameters(4.0, ca, re)
            work = os.path.join(scratch, f"stab_{st}_{var}{v:.4g}_{fixed:g}" + (f"_lam{lam:g}" if lam != 1 else ""))
            r, err, reached, cpu = attempt(lmp, work, p, strains, ibm=ibm, lam=lam)
            ok = r is not None
            mach = p["gdot"] * 16 * 3 ** 0.5    # the box edge's speed over the lattice sound speed
            row = dict(stencil=st, var=var, value=v, fixed=fixed, ok=int(ok), strains=reached,
                       stiffness=p["gs"] / capsule.MU, mach=mach, error=err, lam=lam)
            _upsert(CSV_STAB, FIELDS_STAB, ("stencil", "var", "value", "fixed", "lam"), row)
            print(f"stencil {st}: {var} = {v:.4g} ({'Re' if var == 'ca' else 'Ca'} {fixed:g}, G_s dt/(mu dx) = "
                  f"{row['stiffness']:.3g}, Mach {mach:.3f}): {'ok' if ok else 'FAILED at strain %.2f: %s' % (reached, err)}",
                  flush=True)
            return ok

        lo, hi, v = None, None, start
        while True:
            if trial(v):
                lo = v
                v *= factor
                if cap is not None and (v > cap if factor > 1 else v < cap):
                    break
            else:
                hi = v
                break
        for _ in range(refine if (lo is not None and hi is not None) else 0):
            mid = (lo * hi) ** 0.5
            if trial(mid):
                lo = mid
            else:
                hi = mid
        print(f"stencil {st}: {'largest' if factor > 1 else 'smallest'} stable {var} {lo}, first failing {hi}",
              flush=True)


def every_sweep(lmp, scratch, ks, ca, a, re, strains):
    """The capsule at one Ca with fix bloodlb/ibm every K for each K (K = 1 first, the
    reference); a run that stops with an ERROR (an instability check) counts as unstable."""
    p = capsule.parameters(a, ca, re)
    rows = []
    for k in sorted(set(ks) | {1}):
        work = os.path.join(scratch, f"every{k}_ca{ca:g}")
        # thermo on multiples of K (default 50; 40 for K = 20, 40)
        every = 50 if 50 % k == 0 else 40 * max(1, k // 40)
        try:
            r = capsule.run(lmp, work, p, int(round(8 * a)), strains, "capsule", every=every,
                            timeout=None, ibm=f"every {k}")
        except RuntimeError:
            log = open(os.path.join(work, "log.capsule")).read()
            err = [ln for ln in log.splitlines() if ln.startswith("ERROR")]
            print(f"K = {k}: failed: {err[0] if err else 'no ERROR line'}", flush=True)
            rows.append(dict(every=k, ca=ca, D=np.nan, theta=np.nan, errD=np.nan, errtheta=np.nan,
                             step_s=np.nan, bond_s=np.nan, ok=0, cpu_per_strain=np.nan))
            continue
        st = capsule.steady(r)
        rows.append(dict(every=k, ca=ca, D=st["D"], theta=st["theta"], step_s=r["loop"][0],
                         bond_s=r["loop"][1], ok=1, cpu_per_strain=r["loop"][2] / p["gdot"]))
        ref = rows[0]
        rows[-1]["errD"] = st["D"] / ref["D"] - 1
        rows[-1]["errtheta"] = st["theta"] - ref["theta"]
        print(f"K = {k:3d}: D = {st['D']:.6f} ({100 * rows[-1]['errD']:+.3f}% of K = 1), theta = "
              f"{st['theta']:.3f} ({rows[-1]['errtheta']:+.3f} deg), {1e3 * r['loop'][0]:.2f} ms/step, of which "
              f"bond/angle/dihedral {1e3 * r['loop'][1]:.3f} ms", flush=True)
    with open(CSV_K, "w") as f:
        f.write(",".join(FIELDS_K) + "\n")
        for r in rows:
            f.write(",".join(f"{r[k]:.6g}" for k in FIELDS_K) + "\n")
    plot_every()


def plot_every():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = np.genfromtxt(CSV_K, delimiter=",", names=True)
    ok = rows["ok"] > 0
    k = rows["every"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.6))
    ax.loglog(k[ok & (k > 1)], np.abs(rows["errD"][ok & (k > 1)]), "o-", label="|D_K / D_1 - 1|")
    kk = np.array([2.0, k.max()])
    gdot = capsule.parameters(4.0, rows["ca"][0], 0.1)["gdot"]
    ax.loglog(kk, gdot * (kk - 1) / 2, "k:", label="gdot (K - 1) dt / 2 (first-order estimate)")
    for kb in k[~ok]:
        ax.axvline(kb, color="r", lw=0.8)
    ax.set_xlabel("membrane update interval K (steps)")
    ax.set_ylabel("relative error of D")
    ax.legend(fontsize=8)
    bx.plot(k[ok], 1e3 * rows["step_s"][ok], "o-", label="whole step")
    bx.plot(k[ok], 1e3 * rows["bond_s"][ok], "s-", label="bond + angle + dihedral")
    bx.set_xscale("log")
    bx.set_yscale("log")
    bx.set_xlabel("K")
    bx.set_ylabel("ms per step (1 core, shared machine)")
    bx.legend(fontsize=8)
    fig.suptitle(f"capsule in shear, Ca = {rows['ca'][0]:g}, a = 4 dx, 642 vertices: fix bloodlb/ibm every K"
                 + (f"; red: unstable K" if (~ok).any() else ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(PNG_K, dpi=110)
    print("wrote", PNG_K)


def _rows(path):
    import csv
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def plot_cost():
    """doc/img/capsule_cost.png: the error of D and of the inclination against CPU seconds per
    strain, one panel per parameter (capsule_cost.csv; the base case, a = 4, 642 vertices,
    stencil 2, K = 1, is in every panel; the update interval K from capsule_every.csv, against
    K = 1). Open symbols: against the theory at the vertex radius; filled: at the hydrodynamic
    radius of the same stencil, radius and mesh (run.py --drag)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [r for r in _rows(CSV_COST) if r["ok"] == "1"]
    base = [r for r in rows if r["param"] == "stencil" and r["value"] == "2"]
    panels = [("stencil", "kernel (stencil)", "value"), ("radius", "radius a (dx)", "a"),
              ("vertices", "vertices", "nv")]
    fig, axes = plt.subplots(1, 4, figsize=(15, 4))
    for ax, (param, title, labkey) in zip(axes, panels):
        sel = [r for r in rows if r["param"] == param]
        if param != "stencil":
            sel = [r for r in base if all(r[labkey] != s[labkey] for s in sel)] + sel
        if not sel:
            continue
        cost = np.array([float(r["cpu_per_strain"]) for r in sel])
        for key, mk, col, lab in (("errD", "o", "C0", "D, vertex radius (%)"),
                                  ("errD_h", "o", "C0", "D, hydrodynamic radius (%)"),
                                  ("errtheta", "s", "C1", "inclination, vertex radius (deg)"),
                                  ("errtheta_h", "s", "C1", "inclination, hydrodynamic radius (deg)")):
            y = np.array([abs(float(r.get(key, "nan") or "nan")) * (100 if key.startswith("errD") else 1) for r in sel])
            ok = np.isfinite(y)
            if ok.any():
                ax.plot(cost[ok], y[ok], mk, color=col, mfc="none" if not key.endswith("_h") else col, label=lab)
        for x, r in zip(cost, sel):
            y = abs(float(r["errD"])) * 100
            ax.annotate(str(r[labkey]).replace(".0", ""), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.set_yscale("log")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("CPU s per strain")
    axes[0].set_ylabel("|error| against the linear theory")
    axes[0].legend(fontsize=6.5)
    ev = _rows(CSV_K)
    ax = axes[3]
    ok = [r for r in ev if r["ok"] == "1" and int(float(r["every"])) > 1 and r.get("cpu_per_strain", "nan") != "nan"]
    if ok:
        cost = np.array([float(r["cpu_per_strain"]) for r in ok])
        ax.plot(cost, [100 * abs(float(r["errD"])) for r in ok], "o", color="C0", label="D_K / D_1 - 1 (%)")
        ax.plot(cost, [abs(float(r["errtheta"])) for r in ok], "s", color="C1", label="theta_K - theta_1 (deg)")
        for x, r in zip(cost, ok):
            ax.annotate(f"K={int(float(r['every']))}", (x, 100 * abs(float(r["errD"]))), textcoords="offset points",
                        xytext=(4, 4), fontsize=8)
        ax.set_yscale("log")
        ax.legend(fontsize=6.5)
    ax.set_title("update interval K (against K = 1)", fontsize=9)
    ax.set_xlabel("CPU s per strain")
    fig.suptitle("capsule in shear, Ca = 0.025, K_s = 3 G_s, lambda = 1, Re = 0.1; base: a = 4 dx, 642 vertices, "
                 "stencil 2, K = 1; theory: linear membrane dynamics with the rotation (capsule.linear_response)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(PNG_COST, dpi=110)
    print("wrote", PNG_COST)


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
    ap.add_argument("--every", type=int, nargs="+", help="membrane update intervals K (fix bloodlb/ibm every K)")
    ap.add_argument("--lam", type=float, help="viscosity ratio (fix bloodlb/contrast): the Ca sweep into capsule_lambda.csv")
    ap.add_argument("--chart", choices=sorted(CHART_CASES), help="accuracy against cost for one parameter")
    ap.add_argument("--only", nargs="+", help="with --chart: only these values")
    ap.add_argument("--stability", choices=("ca", "re"), help="per kernel, the largest Ca (at Re --fixed) or Re (at Ca --fixed)")
    ap.add_argument("--stencils", nargs="+", default=["2", "3", "4", "cos"])
    ap.add_argument("--fixed", type=float, help="with --stability: the Re (for ca) or the Ca (for re)")
    ap.add_argument("--start", type=float, help="with --stability: the first (stable) value")
    ap.add_argument("--cap", type=float, help="with --stability: stop growing beyond this value")
    ap.add_argument("--factor", type=float, default=2.0,
                    help="with --stability: the step of the scan (below 1: the smallest stable value)")
    ap.add_argument("--plot-cost", action="store_true", help="redraw doc/img/capsule_cost.png")
    ap.add_argument("--drag", action="store_true", help="the hydrodynamic radius of each capsule_cost.csv row")
    a = ap.parse_args()
    if a.drag:
        drag_rows(a.lmp, a.scratch)
        plot_cost()
        return
    if a.plot_cost:
        plot_cost()
        return
    if a.plot_only:
        plot_every() if a.every else plot()
        return
    if a.lam is not None and not a.stability:
        lambda_sweep(a.lmp, a.scratch, a.lam, a.ca, a.a, a.re, a.strains, a.ks)
        plot()
        return
    if a.chart:
        ca = a.ca[0] if a.ca != ap.get_default("ca") else 0.025
        chart_sweep(a.lmp, a.scratch, a.chart, ca, a.re, a.strains, a.only)
        return
    if a.stability:
        stability_sweep(a.lmp, a.scratch, a.stencils, a.stability, a.fixed, a.start, a.strains,
                        factor=a.factor, cap=a.cap, lam=a.lam if a.lam is not None else 1.0)
        return
    if a.every:
        ca = a.ca[0] if a.ca != ap.get_default("ca") else 0.025
        every_sweep(a.lmp, a.scratch, a.every, ca, a.a, a.re, a.strains)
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
