#!/usr/bin/python3
"""Optical-tweezers stretching of a healthy RBC (Mills et al. 2004) with the membrane styles.

Builds the cell with the mesh tool, runs in.rbc_stretch (quasi-static: FIRE minimization at each
force of the experiment), prints the axial and transverse diameters against the experimental
mean and range, and draws them into doc/img/rbc_stretch.png. The logs of the default cell and of
the icosphere are written into this directory (the two kept with the example); those of every
other run (--check, --resolutions, other --nv) into --scratch (default build/rbc_stretch), and
--plot-only reads both.

  run.py                 the paper's resolution: 613 vertices spread over the cell (rbc_mesh
                         --mesh spread), an ensemble of --seeds 8 such meshes; the validation is
                         the ensemble mean (one mesh's diameters carry a mesh noise of up to
                         +-0.2 um at the largest forces); --mesh icosphere: one mapped geodesic
                         sphere with the vertex count nearest to --nv (642)
  run.py --check         also: convergence (the largest force again, from rest, by CG; and the
                         whole curve with a 100x looser force tolerance)
  run.py --resolutions   162 / 642 / 2562 vertices: diameters at the largest force, wall time
  run.py --sensitivity   what sets D_T: k_v x10, k_c / 100, Fedosov's uniform theta0, 3% contact
  run.py --discretisation  the spread of the diameters that the mesh alone causes, force by
                         force. spread: the seed-1 cell pulled along 4 directions (0-135 deg), to
                         compare with the seed ensemble; icosphere: 7 directions (0-18 deg, all
                         distinct ones) and meshes smoothed 0 and 100 sweeps
"""
import argparse
import concurrent.futures
import csv
import datetime
import glob
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from bloodlb import run_input  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))
# the experimental data travel with the example (copied from the reference set, source in its header)
CSV = os.path.join(here, "mills2004-rbc-stretching.csv")
PNG = os.path.join(root, "doc", "img", "rbc_stretch.png")


def read_experiment(path):
    rows = [r for r in csv.reader(l for l in open(path) if not l.startswith("#"))]
    head, data = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    return {h: data[:, k] for k, h in enumerate(head)}


# the logs kept with the example (as LAMMPS's examples keep one or two): the default cell's run
# and the icosphere's; every other run writes its log into the scratch directory (--scratch)
KEPT_LOGS = ("rbc_stretch", "rbc_stretch_icosphere")


def log_name(tag, np_):
    # LAMMPS's convention for example logs: log.<ddMonyy>.<name>.<compiler>.<ranks>
    return f"log.{datetime.date.today().strftime('%d%b%y')}.{tag}.g++.{np_}"


def make_mesh(tool, nv, out, kind="spread", opts=()):
    r = subprocess.run([tool, "--mesh", kind, "--nv", str(nv), "--out", out] + [str(o) for o in opts],
                       check=True, stdout=subprocess.PIPE, text=True)
    return r.stdout


def mesh_nv(kind, nv):
    """Vertex count the mesh tool gives for --nv nv."""
    return nv if kind == "spread" else 10 * round(np.sqrt((nv - 2) / 10)) ** 2 + 2


def suffix(kind, nv=613):
    """Log- and table-name suffix: the default cell (613 spread vertices) has none; another
    spread count is _nv<count>, as in the resolution study (its seed-1 run is the same run)."""
    if kind != "spread":
        return "_icosphere"
    return "" if nv == 613 else f"_nv{nv}"


def run(a, mol, tag, forces=None, extra=(), np_=1, inp="in.rbc_stretch", log=True):
    """Run in.rbc_stretch on `mol` in this directory; returns (rows, wall seconds, log path)."""
    if log:
        where = here if tag in KEPT_LOGS and np_ == 1 else a.scratch
        os.makedirs(where, exist_ok=True)
        log = os.path.join(where, log_name(tag, np_))
    else:
        log = "none"
    variables = [("mol", mol)] + ([("F",) + tuple(forces)] if forces is not None else []) + list(extra)
    t0 = time.time()
    try:
        out = run_input(a.lmp, inp, here, log=log, np_=np_, variables=variables, echo=None, show=True)
    except RuntimeError as e:
        sys.exit(str(e))
    return parse(out), time.time() - t0, log


def parse(out):
    """STRETCH lines -> dict of arrays; CONTACT line -> the patch sizes."""
    rows = []
    for l in out.splitlines():
        if l.startswith("STRETCH"):
            w = l.split()
            rows.append({w[k]: float(w[k + 1]) for k in range(1, len(w) - 1, 2)})
        if l.startswith("CONTACT"):
            print(" ", l)
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def from_log(path):
    """The STRETCH lines of an earlier run's log (its echoed print commands excluded)."""
    with open(path) as f:
        return parse("\n".join(l for l in f if l.startswith("STRETCH")))


def points_outside(sim, exp):
    """How many of sim's diameters (D_A and D_T at each force) lie outside the experimental
    range at the nearest experimental force."""
    n = 0
    for i, F in enumerate(sim["F_pN"]):
        j = int(np.argmin(abs(exp["force_pN"] - F)))
        for k in ("DA", "DT"):
            n += not exp[k + "_min_um"][j] <= sim[k][i] <= exp[k + "_max_um"][j]
    return n


def compare(sim, exp, title):
    print(f"\n{title}")
    print(f"{'F (pN)':>7} | {'D_A sim':>8} {'exp mean':>8} {'exp range':>15} {'':>3} | "
          f"{'D_T sim':>8} {'exp mean':>8} {'exp range':>15} {'':>3} | {'H':>6} {'dA/A0':>8} {'dV/V0':>8}")
    nout = 0
    for i, f in enumerate(sim["F_pN"]):
        j = int(np.argmin(abs(exp["force_pN"] - f)))
        s = f"{f:7.1f} |"
        for key, ek in (("DA", "DA"), ("DT", "DT")):
            lo, hi = exp[ek + "_min_um"][j], exp[ek + "_max_um"][j]
            ok = lo <= sim[key][i] <= hi
            nout += not ok
            s += (f" {sim[key][i]:8.3f} {exp[ek + '_mean_um'][j]:8.3f} [{lo:6.3f}, {hi:6.3f}]"
                  f" {'ok' if ok else 'OUT':>3} |")
        s += f" {sim['H'][i]:6.3f} {sim['dA'][i]:8.1e} {sim['dV'][i]:8.1e}"
        print(s)
    print(f"points outside the experimental range: {nout} of {2 * len(sim['F_pN'])}")
    return nout


def ensemble_stats(members):
    """min / mean / max over the members (dicts of arrays from parse) of D_A and D_T."""
    out = {"F_pN": members[0]["F_pN"]}
    for k in ("DA", "DT"):
        v = np.array([m[k] for m in members])
        out[k], out[k + "_min"], out[k + "_max"] = v.mean(axis=0), v.min(axis=0), v.max(axis=0)
    for k in ("H", "dA", "dV"):
        out[k] = np.mean([m[k] for m in members], axis=0)
    return out


def write_ensemble(path, members, seeds, nv=613):
    e = ensemble_stats(members)
    with open(path, "w") as f:
        cmd = ("run.py" + ("" if nv == 613 else f" --nv {nv}") +
               ("" if len(seeds) == 8 else f" --seeds {len(seeds)}"))
        f.write(f"# examples/rbc_stretch/{cmd}: diameters (um) of {len(seeds)} meshes of {nv} spread "
                f"vertices (rbc_mesh --mesh spread --seed 1..{len(seeds)}), each pulled along x: "
                "ensemble min, mean, max, then every member\n")
        cols = ["F_pN"] + [f"{k}_{s}" for k in ("DA", "DT") for s in ("min", "mean", "max")] + \
            [f"{k}_seed{sd}" for sd in seeds for k in ("DA", "DT")]
        f.write(",".join(cols) + "\n")
        for i, F in enumerate(e["F_pN"]):
            vals = [F] + [e[k + sfx][i] for k in ("DA", "DT") for sfx in ("_min", "", "_max")] + \
                [m[k][i] for m in members for k in ("DA", "DT")]
            f.write(",".join(f"{v:.6g}" for v in vals) + "\n")


def read_ensemble(path):
    d = np.loadtxt([l for l in open(path) if not l.startswith("#")][1:], delimiter=",", ndmin=2)
    e = {"F_pN": d[:, 0], "members": (d.shape[1] - 7) // 2}
    for j, k in enumerate(("DA", "DT")):
        e[k + "_min"], e[k], e[k + "_max"] = d[:, 1 + 3 * j], d[:, 2 + 3 * j], d[:, 3 + 3 * j]
    return e


def stored_curves(a, counts):
    """Curves of earlier runs at these vertex counts: a spread ensemble's table if there is one
    (rbc_stretch_ensemble[_nv<count>].csv), else the seed-1 log of that count."""
    curves = []
    for n in counts:
        x = suffix(a.mesh, n)
        ens = os.path.join(here, f"rbc_stretch_ensemble{x}.csv")
        if a.mesh == "spread" and os.path.exists(ens):
            e = read_ensemble(ens)
            curves.append((f"{n} vertices, mean of {e['members']} meshes", e))
            continue
        main = mesh_nv(a.mesh, n) == mesh_nv(a.mesh, a.nv)
        tag = f"rbc_stretch{x}" if main else f"rbc_stretch_nv{n}{suffix(a.mesh)}"
        logs = sorted(glob.glob(os.path.join(here, f"log.*.{tag}.g++.1")) +
                      glob.glob(os.path.join(a.scratch, f"log.*.{tag}.g++.1")), key=os.path.getmtime)
        if logs:
            curves.append((f"{mesh_nv(a.mesh, n)} vertices", from_log(logs[-1])))
    return curves


def plot(curves, exp, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.2, 4.8))
    f = exp["force_pN"]
    for key, c, name in (("DA", "tab:red", "axial $D_A$"), ("DT", "tab:blue", "transverse $D_T$")):
        ax.fill_between(f, exp[key + "_min_um"], exp[key + "_max_um"], color=c, alpha=0.12, lw=0)
        ax.errorbar(f, exp[key + "_mean_um"],
                    yerr=[exp[key + "_mean_um"] - exp[key + "_min_um"],
                          exp[key + "_max_um"] - exp[key + "_mean_um"]],
                    fmt="o", color=c, mfc="white", capsize=3, ms=5,
                    label=f"{name}, Mills 2004 (mean, range)")
        for (label, sim), ls in zip(curves, ("-", "--", ":", "-.")):
            ax.plot(sim["F_pN"], sim[key], ls, color=c, lw=1.8, label=f"{name}, {label}")
            if key + "_min" in sim:    # an ensemble: its min-max band
                ax.fill_between(sim["F_pN"], sim[key + "_min"], sim[key + "_max"], color=c,
                                alpha=0.35, lw=0)
    ax.set_xlabel("stretching force F (pN)")
    ax.set_ylabel("diameter (um)")
    ax.set_xlim(-3, 200)
    ax.set_ylim(2, 19.5)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6.5, loc="upper left", ncol=2, columnspacing=0.8, handlelength=1.6)
    ax.set_title("Optical-tweezers stretching of a healthy RBC (quasi-static, no fluid; dark bands:\n"
                 "smallest to largest over the meshes of an ensemble)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    print(f"wrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--lmp", default=os.path.join(root, "build", "lmp"))
    ap.add_argument("--rbc-mesh", default=os.path.join(root, "build", "rbc_mesh"))
    ap.add_argument("--mesh", choices=("spread", "icosphere"), default="spread",
                    help="mesh generator of rbc_mesh (default spread)")
    ap.add_argument("--nv", type=int, default=613,
                    help="vertices (icosphere: the nearest 10 N^2 + 2)")
    ap.add_argument("--seeds", type=int, default=8,
                    help="spread: meshes in the ensemble (seeds 1..S; 1: a single mesh)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks")
    ap.add_argument("--check", action="store_true", help="convergence checks")
    ap.add_argument("--resolutions", action="store_true", help="162 / 642 / 2562 vertices")
    ap.add_argument("--sensitivity", action="store_true", help="k_v, k_c, theta0, contact size")
    ap.add_argument("--discretisation", action="store_true",
                    help="pull directions and other meshes of the same cell")
    ap.add_argument("--jobs", type=int, default=2, help="LAMMPS runs at once (ensemble, studies)")
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw the figure from the logs in this directory, run nothing")
    ap.add_argument("--png", default=PNG)
    ap.add_argument("--scratch", default=os.path.join(root, "build", "rbc_stretch"),
                    help="directory for the logs of all runs but the default cell's and the icosphere's\n"
                         "(default build/rbc_stretch)")
    a = ap.parse_args()
    exp = read_experiment(CSV)
    if a.plot_only:
        x = suffix(a.mesh, a.nv)
        if x and a.png == PNG:
            a.png = PNG[:-4] + x + ".png"
        plot(stored_curves(a, [a.nv, 162, 2562]), exp, a.png)
        return 0

    x, x0 = suffix(a.mesh, a.nv), suffix(a.mesh)
    if x and a.png == PNG:    # the doc's figure is the default cell's
        a.png = PNG[:-4] + x + ".png"
    print(make_mesh(a.rbc_mesh, a.nv, os.path.join(here, "rbc.mol"), a.mesh))
    sim, wall, log = run(a, "rbc.mol", f"rbc_stretch{x}", np_=a.np)
    nv = mesh_nv(a.mesh, a.nv)
    print(f"log: {log}\nwall time {wall:.1f} s")
    nout = compare(sim, exp, f"{nv} vertices ({a.mesh}), quasi-static (FIRE, force 2-norm < 1e-8 "
                   "= 1e-5 pN)")
    with open(os.path.join(here, f"rbc_stretch.nv{nv}{x0}.csv"), "w") as f:
        f.write("# examples/rbc_stretch/run.py: diameters (um) against force; H = thickness, "
                "dA, dV = |A/A0 - 1|, |V/V0 - 1|\n")
        keys = ["F_pN", "DA", "DT", "H", "dA", "dV", "fnorm"]
        f.write(",".join(keys) + "\n")
        for i in range(len(sim["F_pN"])):
            f.write(",".join(f"{sim[k][i]:.6g}" for k in keys) + "\n")
    curves = [(f"{nv} vertices", sim)]
    if a.mesh == "spread" and a.seeds > 1:
        members = seed_ensemble(a, sim, exp)
        e = ensemble_stats(members)
        nout = compare(e, exp, f"mean of the {a.seeds} meshes: the validation")
        write_ensemble(os.path.join(here, f"rbc_stretch_ensemble{x}.csv"), members,
                       list(range(1, a.seeds + 1)), nv)
        curves = [(f"{nv} vertices, mean of {a.seeds} meshes", e)]

    if a.check:
        # (1) the same minimum from rest by a different minimizer: the state at the largest force
        # does not depend on the path or the algorithm
        fmax = sim["F_pN"][-1]
        cg, wcg, _ = run(a, "rbc.mol", f"rbc_stretch_cg{x}", forces=[fmax],
                         extra=[("minstyle", "cg")])
        # (2) 100x looser tolerance: how far from converged the diameters would be
        loose, wl, _ = run(a, "rbc.mol", f"rbc_stretch_loose{x}", extra=[("ftol", 1e-6)])
        print(f"\nconvergence at F = {fmax} pN: FIRE from the previous force D_A {sim['DA'][-1]:.5f} "
              f"D_T {sim['DT'][-1]:.5f}; CG from rest D_A {cg['DA'][0]:.5f} D_T {cg['DT'][0]:.5f} "
              f"({wcg:.0f} s)")
        d = max(abs(loose["DA"] - sim["DA"]).max(), abs(loose["DT"] - sim["DT"]).max())
        print(f"force 2-norm 1e-6 instead of 1e-8: largest diameter change {d:.1e} um "
              f"({wl:.0f} s instead of {wall:.0f} s)")

    if a.resolutions:
        table = []
        for n in (162, 642, 2562):
            mol = f"rbc{n}.mol"
            make_mesh(a.rbc_mesh, n, os.path.join(here, mol), a.mesh)
            s, w, _ = run(a, mol, f"rbc_stretch_nv{n}{x0}")
            nout_n = compare(s, exp, f"{n} vertices ({w:.0f} s)")
            table.append((n, s, w, nout_n))
            if n != nv:
                curves.append((f"{n} vertices", s))
        ref = next(t[1] for t in table if t[0] == 2562)
        j = -1
        print(f"\nresolution study, at F = {ref['F_pN'][j]} pN (experiment D_A "
              f"{exp['DA_mean_um'][j]:.2f} [{exp['DA_min_um'][j]:.2f}, {exp['DA_max_um'][j]:.2f}], "
              f"D_T {exp['DT_mean_um'][j]:.2f} [{exp['DT_min_um'][j]:.2f}, {exp['DT_max_um'][j]:.2f}])")
        print(f"{'Nv':>5} {'D_A':>7} {'D_T':>7} {'dD_A vs 2562':>13} {'dD_T vs 2562':>13} "
              f"{'out of range':>13} {'wall (s)':>9} {'minimizer steps':>16}")
        with open(os.path.join(here, f"resolutions{x0}.csv"), "w") as f:
            f.write("nv,DA_um,DT_um,points_out_of_range,wall_s,steps\n")
            for n, s, w, no in table:
                print(f"{n:5d} {s['DA'][j]:7.3f} {s['DT'][j]:7.3f} {s['DA'][j] - ref['DA'][j]:+13.3f} "
                      f"{s['DT'][j] - ref['DT'][j]:+13.3f} {no:13d} {w:9.1f} {int(s['iters'][j]):16d}")
                f.write(f"{n},{s['DA'][j]:.4f},{s['DT'][j]:.4f},{no},{w:.1f},{int(s['iters'][j])}\n")

    if a.sensitivity:
        sensitivity(a, sim, exp)

    if a.discretisation:
        discretisation(a, sim, exp)

    if not a.resolutions:
        # the other resolutions from the tables and logs of earlier runs, if any
        curves += stored_curves(a, [n for n in (162, 2562) if n != nv])

    plot(curves, exp, a.png)
    return nout


def seed_ensemble(a, sim, exp):
    """The same cell meshed with seeds 2..S (seed 1 is `sim`), each pulled along x. A seed gives
    a different, equally good mesh; the members' spread is the mesh noise of one run."""
    tmp = tempfile.mkdtemp()
    jobs = []
    for seed in range(2, a.seeds + 1):
        mol = os.path.join(tmp, f"rbc_seed{seed}.mol")
        make_mesh(a.rbc_mesh, a.nv, mol, a.mesh, ["--seed", seed])
        jobs.append(mol)
    print(f"\nensemble: {len(jobs)} more meshes (seeds 2-{a.seeds}), {a.jobs} runs at a time",
          flush=True)
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        futs = [ex.submit(run, a, mol, "seed", log=False) for mol in jobs]
        members = [sim] + [f.result()[0] for f in futs]
    for seed, m in enumerate(members, start=1):
        nout = points_outside(m, exp)
        print(f"  seed {seed}: D_T at 19.3 / 108.9 / 192.7 pN "
              + " / ".join(f"{m['DT'][list(m['F_pN']).index(F)]:.3f}" for F in (19.3, 108.9, 192.7))
              + f" um; points outside the range {nout} of {2 * len(m['F_pN'])}")
    return members


def sensitivity(a, sim, exp):
    """Which ingredient sets the transverse diameter: each variant changes one thing (these are
    diagnostics, not parameter choices)."""
    forces = [0, 19.3, 47.2, 192.7]
    tmp = tempfile.mkdtemp()
    pot0 = open(os.path.join(root, "potentials", "rbc_healthy.micro")).read()

    def pot(name, var, factor):
        lines = []
        for l in pot0.splitlines():
            w = l.split()
            if len(w) == 4 and w[:2] == ["variable", var]:
                l = f"variable {var} equal {float(w[3]) * factor!r}"
            lines.append(l)
        path = os.path.join(tmp, name)
        open(path, "w").write("\n".join(lines) + "\n")
        return path

    # Fedosov 2010's uniform spontaneous angle for a sphere-like mesh of Nv vertices (the
    # dihedral style computes it: dihedral_coeff ... theta0 sphere)
    nv = mesh_nv(a.mesh, a.nv)
    th0 = np.degrees(np.arccos((np.sqrt(3) * (nv - 2) - 5 * np.pi) / (np.sqrt(3) * (nv - 2) - 3 * np.pi)))
    variants = [("k_v x 10", dict(extra=[("pot", pot("kv.micro", "rbc_kv", 10.0))])),
                ("k_c / 100", dict(extra=[("pot", pot("kc.micro", "rbc_kc", 0.01))])),
                (f"uniform theta0 = {th0:.2f} deg (Fedosov)", dict(extra=[("theta0", "sphere")])),
                ("3% of the vertices pulled", dict(extra=[("frac", 0.03)]))]
    print(f"\nsensitivity ({nv} vertices, {a.mesh}): diameters D_A / D_T (um) at F = {forces} pN")
    base = {f: (sim["DA"][i], sim["DT"][i]) for i, f in enumerate(sim["F_pN"])}
    print(f"{'variant':>34} " + " ".join(f"{f:>14.1f}" for f in forces))
    print(f"{'healthy (potentials/)':>34} " + " ".join(f"{base[f][0]:6.3f}/{base[f][1]:6.3f}" + " " for f in forces))
    for name, kw in variants:
        s, w, _ = run(a, "rbc.mol", "sens", forces=forces, log=False, **kw)
        print(f"{name:>34} " + " ".join(f"{s['DA'][i]:6.3f}/{s['DT'][i]:6.3f} " for i in range(len(forces))),
              flush=True)


def discretisation(a, sim, exp):
    """How much of the comparison is the mesh: the same cell meshed or pulled differently.

    spread: pull directions 0, 45, 90, 135 degrees (a pull from both ends repeats after 180) on
    the seed-1 mesh, weighted equally: the direction spread of one mesh, to set beside the seed
    ensemble of the default run.
    icosphere: seen along its axis the mesh repeats every 36 degrees and is mirror-symmetric about
    0 and 18 (checked: rot -6, -12, -18 give the diameters of 6, 12, 18 to all printed digits), so
    the directions 0, 3, ..., 18 (trapezoid weights) are all the distinct ones and form the
    ensemble; meshes smoothed 0 and 100 sweeps instead of 20 are shown beside it."""
    tmp = tempfile.mkdtemp()
    jobs, weights, others = [], {"rotate 0": 1.0}, []
    if a.mesh == "spread":
        for r in (45, 90, 135):
            jobs.append((f"rotate {r}", dict(extra=[("rot", r)])))
            weights[f"rotate {r}"] = 1.0
    else:
        rots = [3, 6, 9, 12, 15, 18]
        weights["rotate 0"] = 0.5
        for r in rots:
            jobs.append((f"rotate {r}", dict(extra=[("rot", r)])))
            weights[f"rotate {r}"] = 0.5 if r == 18 else 1.0
        for sweeps in (0, 100):
            mol = os.path.join(tmp, f"rbc_s{sweeps}.mol")
            out = make_mesh(a.rbc_mesh, a.nv, mol, a.mesh, ["--smooth", sweeps])
            spread = next(l for l in out.splitlines() if l.strip().startswith("edge ")).split("(")[1]
            name = f"{sweeps} smoothing sweeps (edge std {spread.split('%')[0]}%)"
            jobs.append((name, dict(mol=mol)))
            others.append(name)
    print(f"\ndiscretisation study ({a.mesh}): {len(jobs)} more runs of the force sweep, {a.jobs} "
          "at a time", flush=True)
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        futs = [(name, ex.submit(run, a, kw.pop("mol", "rbc.mol"), "disc", log=False, **kw))
                for name, kw in jobs]
        res = {"rotate 0": sim}
        res.update({name: f.result()[0] for name, f in futs})
    names = list(weights)
    w = np.array([weights[n] for n in names])
    w /= w.sum()
    ens = {k: np.array([res[n][k] for n in names]) for k in ("DA", "DT")}
    mean = {k: w @ ens[k] for k in ens}
    f = sim["F_pN"]
    ex_i = [int(np.argmin(abs(exp["force_pN"] - x))) for x in f]
    print(f"ensemble: {', '.join(names)}")
    print(f"\n{'F (pN)':>7} | {'D_A over the ensemble':>26} {'exp range':>15} | "
          f"{'D_T over the ensemble':>26} {'exp range':>15} |" +
          (" D_T, " + ", ".join(others) if others else ""))
    print(f"{'':>7} | {'min':>8} {'mean':>8} {'max':>8} {'':>15} | {'min':>8} {'mean':>8} {'max':>8}")
    out = {n: points_outside(res[n], exp) for n in res}
    out_mean = points_outside(dict(mean, F_pN=f), exp)
    rows = []
    for i, j in enumerate(ex_i):
        line = f"{f[i]:7.1f} |"
        for k in ("DA", "DT"):
            lo, hi = exp[k + "_min_um"][j], exp[k + "_max_um"][j]
            line += (f" {ens[k][:, i].min():8.3f} {mean[k][i]:8.3f} {ens[k][:, i].max():8.3f} "
                     f"[{lo:6.3f}, {hi:6.3f}] |")
        if others:
            line += " " + ", ".join(f"{res[n]['DT'][i]:.3f}" for n in others)
        print(line)
        rows.append([f[i]] + [v for k in ("DA", "DT") for v in (ens[k][:, i].min(), mean[k][i],
                                                                  ens[k][:, i].max())] +
                    [res[n]["DT"][i] for n in others])
    print(f"points outside the experimental range (of {2 * len(f)}): " +
          ", ".join(f"{n}: {out[n]}" for n in res) + f"; ensemble mean: {out_mean}")
    with open(os.path.join(here, f"discretisation{suffix(a.mesh)}.csv"), "w") as fh:
        fh.write(f"# examples/rbc_stretch/run.py --mesh {a.mesh} --discretisation: diameters (um) over "
                 f"the ensemble {'; '.join(names)} (min, weighted mean, max)" +
                 (f"; D_T of {'; '.join(others)}" if others else "") + "\n")
        fh.write("F_pN,DA_min,DA_mean,DA_max,DT_min,DT_mean,DT_max" +
                 ("".join(f",DT_smooth{n.split()[0]}" for n in others)) + "\n")
        for r in rows:
            fh.write(",".join(f"{v:.5g}" for v in r) + "\n")


if __name__ == "__main__":
    main()
