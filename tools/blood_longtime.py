#!/usr/bin/env python3
"""Long-time results of the table runner's rows (tools/blood_table.py folders): the six
non-affine MSD components against lag strain (log-log, ballistic and diffusive regimes marked),
the long-time D_ij / D_B fitted where each component's MSD is linear in the lag
(msd_diffusion.tensor_linear: the window from the data, block error bars) beside the paper's row,
the accuracy against cost when the run is cut after fewer strains (its first 20, 40, 60, ...
strains: the same run, so the points of one row are not independent), and the scaling checks
the paper reports (D_yy against the shear rate at equal phi, D against phi, the sign of D_xy).

  blood_longtime.py ROWDIR [ROWDIR...] [--skip 10] [--blocks 4] [--tol 0.2] [--hi-frac 0.5]
                    [--strains 20 40 60 100] [--out DIR] [--label NAME=LABEL ...]

A row folder may still be running: its dump is read up to its last complete frame and its CPU
time per step taken from the finished LAMMPS segments (loop time x ranks x LAMMPS's CPU share).
Writes into --out: longtime.csv (every row and truncation: D, errors, windows, the paper's values,
the deviations, CPU core-hours), msd_<row>.png, accuracy_cost.png; prints the table and the
scaling checks. See doc/blood_scene.rst, "Long-time results"."""
import argparse
import json
import math
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import numpy as np  # noqa: E402

import blood_table as bt  # noqa: E402
from bloodlb import read_dump  # noqa: E402
from msd_diffusion import PAIRS, covariance, tensor_linear  # noqa: E402

COMPS = ("xx", "yy", "zz", "xy")       # the paper's four columns


def complete_frames(path):
    """steps, X of a text dump, up to its last complete frame (a running LAMMPS may be writing)."""
    with open(path, "rb") as f:
        data = f.read()
    pos = data.rfind(b"ITEM: TIMESTEP")
    if pos <= 0:
        return read_dump(path)
    # the last frame is complete when it has as many atom lines as the header says
    tail = data[pos:].split(b"\n")
    n = int(tail[3]) if len(tail) > 3 and tail[3].strip().isdigit() else -1
    body = [ln for ln in tail[9:] if ln.strip()]
    if n >= 0 and len(body) >= n:
        return read_dump(path)
    with tempfile.NamedTemporaryFile("wb", suffix=".dump", delete=False) as f:
        f.write(data[:pos])
        tmp = f.name
    try:
        return read_dump(tmp)
    finally:
        os.remove(tmp)


def cpu_per_step(d):
    """CPU seconds per step of the row's finished LAMMPS segments (loop x ranks x CPU share),
    their loop core-seconds per step, and the steps they cover."""
    logs = [os.path.join(d, p) for p in os.listdir(d) if p.startswith("log.") and p.endswith(".lammps")]
    tm = [t for t in (bt.timing(p) for p in logs) if t["steps"] > 0]
    steps = sum(t["steps"] for t in tm)
    if not steps:
        return float("nan"), float("nan"), 0
    cpu = sum(t["loop"] * t["procs"] * t["cpu_share"] for t in tm)
    core = sum(t["loop"] * t["procs"] for t in tm)
    return cpu / steps, core / steps, steps


def load_row(d):
    with open(os.path.join(d, "scene.json")) as f:
        scene = json.load(f)
    lm = scene["plan"]["lammps"]
    steps, X = complete_frames(os.path.join(d, "dump.np"))
    fs = scene["every"] * lm["dt"] * lm["erate"]           # strain per frame
    cps, core, csteps = cpu_per_step(d)
    return dict(dir=d, scene=scene, steps=steps, X=X, frame_strain=fs, D_B=scene["plan"]["D_B"],
                gdot=lm["erate"] * 1e6, cpu_s_per_step=cps, core_s_per_step=core, timed_steps=csteps,
                strain_per_step=lm["dt"] * lm["erate"], row=scene["row"], paper=bt.paper_values(scene["row"]),
                setting=scene["setting"])


def fit(r, strains, skip, blocks, tol, hi_frac):
    """D/D_B of the row's first `strains` strains after `skip`."""
    n = int(round(strains / r["frame_strain"])) + 1
    X = r["X"][:n]
    k = int(round(skip / r["frame_strain"]))
    t = tensor_linear(X, r["frame_strain"] / r["gdot"] * 1e6, skip=k, blocks=blocks, tol=tol, hi_frac=hi_frac)
    # (time in us; D in um^2/us, D_B likewise)
    fs = r["frame_strain"]
    return dict(strains=(len(X) - 1) * fs, D=t["D"] / r["D_B"], err=t["err"] / r["D_B"], lo=t["lo"] * fs,
                hi=t["hi"] * fs, linear=t["linear"], alpha=t["alpha"], t_lags=t["t_lags"] * fs,
                cpu_core_hours=r["cpu_s_per_step"] * (len(X) - 1) * fs / r["strain_per_step"] / 3600)


def label_of(r, labels):
    path = os.path.normpath(r["dir"])
    for key, lab in labels.items():
        if os.path.normpath(key) in (path, os.path.basename(path)):
            return lab
    s = r["setting"]
    extra = [f"{k} {s[k]}" for k in ("drag", "stencil", "law") if k in s and s[k] not in ("none", 2, "tan")]
    if s.get("re_p") != bt.SETTINGS["reduced"]["re_p"]:
        extra.append(f"Re_p {s['re_p']:g}")
    return ", ".join(extra) or "reduced"


def msd_figure(r, f, skip, path):
    """The six non-affine MSD components / (2 D_B / gdot) against lag strain, log-log, with the
    ballistic (t^2) and diffusive (t) slopes and each diagonal component's fitted window."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    k = int(round(skip / r["frame_strain"]))
    Y = r["X"][k:]
    lags = np.unique(np.geomspace(1, max(2, (len(Y) - 1) // 2), 40).astype(int))
    C = covariance(Y, lags)
    s = lags * r["frame_strain"]
    unit = 2 * r["D_B"] * 1e6 / r["gdot"]            # 2 D_B t at one strain (t in us)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12.5, 5.0))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    # right: the running diffusivity C(L) / (2 L) over D_B, flat where the MSD is linear
    for p, (c, _, _) in enumerate(PAIRS[:4]):
        sgn = -1.0 if c == "xy" else 1.0
        ax2.loglog(s, sgn * C[:, p] / unit / s, "o-" if c != "xy" else "s--", ms=3, lw=1, color=colours[p],
                   label=("-" if c == "xy" else "") + f"C_{c} / (2 D_B t)")
        if r["paper"]:
            ax2.axhline(sgn * r["paper"][COMPS.index(c)], color=colours[p], lw=0.8, ls=":")
    ax2.set_xlabel("lag strain  $\\dot\\gamma \\tau$")
    ax2.set_ylabel("running diffusivity / $D_B$ (dotted: the paper's long-time values)")
    ax2.legend(fontsize=7)
    for p, (c, _, _) in enumerate(PAIRS):
        off = p >= 3
        ax.loglog(s, np.abs(C[:, p]) / unit, ("s--" if off else "o-"), ms=3, lw=1, color=colours[p],
                  label=(f"|C_{c}|" if off else f"C_{c}") + (f"  fit {f['lo'][p]:.2g}-{f['hi']:.2g}" if p < 3 else ""))
        if p < 3:
            ax.axvspan(f["lo"][p], f["hi"], ymin=0.02 + 0.03 * p, ymax=0.05 + 0.03 * p, color=colours[p], alpha=0.8)
    y0 = C[0, 1] / unit
    ax.loglog(s[:len(s) // 2], y0 * (s[:len(s) // 2] / s[0]) ** 2, "k--", lw=0.8, label="~ t^2 (ballistic)")
    y1 = C[-1, 1] / unit
    ax.loglog(s[len(s) // 3:], y1 * s[len(s) // 3:] / s[-1], "k-.", lw=0.8, label="~ t (diffusive)")
    ax.loglog(s, s, "k:", lw=0.8, label="2 D_B t")
    ax.set_xlabel("lag strain  $\\dot\\gamma \\tau$")
    ax.set_ylabel("non-affine MSD / ($2 D_B / \\dot\\gamma$)")
    row = r["row"]
    ax.set_title(f"{row['gdot']:g}/s, phi {row['phi']:g}: {f['strains']:.0f} strains, transient {skip:g} dropped; "
                 "bars: fitted windows", fontsize=8)
    ax.legend(fontsize=6.5, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def accuracy_figure(entries, path):
    """Deviation from the paper per component against CPU core-hours: a line per row through its
    truncations."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 4, figsize=(15, 3.9), sharex=True)
    groups = {}
    for e in entries:
        groups.setdefault((e["name"], e["label"]), []).append(e)
    for gi, ((name, label), es) in enumerate(sorted(groups.items())):
        es.sort(key=lambda e: e["strains"])
        for j, c in enumerate(COMPS):
            p = [q for q, _, _ in PAIRS].index(c)
            x = [e["cpu_core_hours"] for e in es]
            y = [100 * (e["D"][p] / e["paper"][j] - 1) for e in es]
            yerr = [100 * e["err"][p] / abs(e["paper"][j]) for e in es]
            ax[j].errorbar(x, y, yerr, fmt="o-", ms=4, lw=1, capsize=2, label=f"{name} ({label})")
            for e, xx, yy in zip(es, x, y):
                ax[j].annotate(f"{e['strains']:.0f}", (xx, yy), fontsize=6, xytext=(3, 3), textcoords="offset points")
    for j, c in enumerate(COMPS):
        lim = 15 if c in ("yy", "zz") else 25
        ax[j].axhspan(-lim, lim, color="g", alpha=0.12, lw=0)
        ax[j].axhline(0, color="k", lw=0.6)
        ax[j].set_xscale("log")
        ax[j].set_yscale("symlog", linthresh=30)
        ax[j].set_xlabel("CPU core-hours (measured)")
        ax[j].set_title(f"D_{c}: (ours / paper - 1), %; green: the issue's +-{lim}%", fontsize=8)
    ax[0].set_ylabel("deviation from the paper (%)")
    ax[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def scaling(results):
    """The paper's scaling checks, each pair of rows compared at the longest truncation both have
    (the same strains, so the same fitted lag windows): lines of text."""
    runs = {}
    for e in results:
        runs.setdefault((e["row"]["gdot"], e["row"]["phi"], e["label"]), {})[round(e["strains"], 3)] = e
    names = [q for q, _, _ in PAIRS]

    def common(k1, k2):
        both = set(runs[k1]) & set(runs[k2])
        return (runs[k1][max(both)], runs[k2][max(both)], max(both)) if both else None

    out = []
    keys = sorted(runs)

    def pairs(match):
        for k1 in keys:
            for k2 in keys:
                pair = common(k1, k2) if match(k1, k2) else None
                if pair:
                    yield k1, k2, pair

    j = names.index("yy")
    for (g1, p1, l1), (g2, p2, l2), (a, b, S) in pairs(lambda k1, k2: k1[1] == k2[1] and k2[0] > k1[0]):
        ra = b["D"][j] / a["D"][j]
        ea = ra * math.hypot(a["err"][j] / a["D"][j], b["err"][j] / b["D"][j])
        lg = math.log(g2 / g1)
        pex = math.log(b["paper"][1] / a["paper"][1]) / lg if a["paper"] and b["paper"] else float("nan")
        lab = l1 if l1 == l2 else f"{l2} / {l1}"
        out.append(f"D_yy({g2:g}/s) / D_yy({g1:g}/s) at phi {p1:g} ({lab}, first {S:g} strains): {ra:.2f} +- {ea:.2f}, "
                   f"exponent {math.log(ra) / lg:.2f} +- {ea / ra / lg:.2f} (the paper's scaling 0.7-0.8; its own "
                   f"table's rows give {pex:.2f})")
    jx = names.index("xy")
    for k in keys:
        e = runs[k][max(runs[k])]
        pj = e["paper"]
        out.append(f"D_xy at {k[0]:g}/s, phi {k[1]:g} ({k[2]}, {e['strains']:g} strains): {e['D'][jx]:+.2f} +- "
                   f"{e['err'][jx]:.2f}" + (f" (paper {pj[3]:+.1f}); D_xy / D_yy {e['D'][jx] / e['D'][j]:+.2f} (paper "
                                            f"{pj[3] / pj[1]:+.2f})" if pj else ""))
    for (g1, p1, l1), (g2, p2, l2), (a, b, S) in pairs(lambda k1, k2: k1[0] == k2[0] and k2[1] > k1[1]):
        lab = l1 if l1 == l2 else f"{l1} / {l2}"
        for c in ("xx", "yy", "zz"):
            q = names.index(c)
            # linear in phi through D(0) = D_B: (D(phi) - 1) / phi the same at both phi
            sa, sb = (a["D"][q] - 1) / p1, (b["D"][q] - 1) / p2
            err = math.hypot(a["err"][q] / p1, b["err"][q] / p2)
            i = COMPS.index(c)
            ps = ((a["paper"][i] - 1) / p1, (b["paper"][i] - 1) / p2) if a["paper"] and b["paper"] else None
            out.append(f"(D_{c} - 1) / phi at {g1:g}/s ({lab}, first {S:g} strains): {sa:.1f} (phi {p1:g}) and "
                       f"{sb:.1f} (phi {p2:g}), difference {sb - sa:+.1f} +- {err:.1f} (linear: 0)"
                       + (f"; paper {ps[0]:.1f} and {ps[1]:.1f}" if ps else ""))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rows", nargs="+", help="row folders of tools/blood_table.py")
    ap.add_argument("--skip", type=float, default=10.0, help="transient dropped (strain)")
    # (4 blocks of 22.5 strains for 100-strain rows: lags up to 11 strains, 3 degrees of freedom)
    ap.add_argument("--blocks", type=int, default=4)
    ap.add_argument("--tol", type=float, default=0.2, help="|d ln MSD / d ln lag - 1| of the linear regime")
    ap.add_argument("--hi-frac", type=float, default=0.5, help="longest fitted lag, as a fraction of a block")
    ap.add_argument("--strains", type=float, nargs="*", default=[20, 40, 60, 100],
                    help="truncations: the first S strains of each run (those it has)")
    ap.add_argument("--out", default=".")
    ap.add_argument("--label", action="append", default=[],
                    help="FOLDER=LABEL for the chart and CSV (the row folder's path or name)")
    a = ap.parse_args(argv)
    labels = dict(s.split("=", 1) for s in a.label)
    os.makedirs(a.out, exist_ok=True)
    entries = []
    for d in a.rows:
        r = load_row(d)
        name = f"{r['row']['gdot']:g}/s phi {r['row']['phi']:g}"
        label = label_of(r, labels)
        have = (len(r["X"]) - 1) * r["frame_strain"]
        cuts = sorted({s for s in a.strains if s <= have + 1e-6} | {round(have, 6)})
        last = None
        for S in cuts:
            try:
                f = fit(r, S, a.skip, a.blocks, a.tol, a.hi_frac)
            except ValueError as e:
                print(f"{name} ({label}), {S:g} strains: {e}")
                continue
            e = dict(name=name, label=label, row=r["row"], paper=r["paper"], **f)
            entries.append(e)
            last = f
        if last is not None:
            base = os.path.basename(os.path.normpath(d))
            tag = "" if label == "reduced" else "_" + "".join(ch if ch.isalnum() else "_" for ch in label)
            msd_figure(r, last, a.skip, os.path.join(a.out, f"msd_{base}{tag}.png"))
        print(f"{name} ({label}): {have:.1f} strains in the dump, CPU {r['cpu_s_per_step'] * 1e3:.1f} ms per step "
              f"over {r['timed_steps']} timed steps ({r['core_s_per_step'] * 1e3:.1f} ms of loop)")
    hdr = (["row", "variant", "strains", "skip", "cpu_core_hours"] + [f"D{c}" for c, _, _ in PAIRS]
           + [f"err_D{c}" for c, _, _ in PAIRS] + [f"lag_lo_{c}" for c, _, _ in PAIRS] + ["lag_hi"]
           + [f"linear_{c}" for c, _, _ in PAIRS] + [f"paper_D{c}" for c in COMPS] + [f"dev_D{c}" for c in COMPS])
    with open(os.path.join(a.out, "longtime.csv"), "w") as fh:
        fh.write(",".join(hdr) + "\n")
        for e in entries:
            pj = e["paper"] or [float("nan")] * 4
            dev = [e["D"][[q for q, _, _ in PAIRS].index(c)] / pj[j] - 1 for j, c in enumerate(COMPS)]
            vals = ([e["name"], e["label"], e["strains"], a.skip, e["cpu_core_hours"]] + list(e["D"]) + list(e["err"])
                    + list(e["lo"]) + [e["hi"]] + [int(v) for v in e["linear"]] + list(pj) + dev)
            fh.write(",".join(v if isinstance(v, str) else f"{v:.5g}" for v in vals) + "\n")
    print(f"{'row':<18} {'variant':<12} {'strains':>7} {'CPU h':>6}  " + "  ".join(f"{'D_' + c:>15}" for c in COMPS)
          + "   windows xx/yy/zz (strain)")
    for e in entries:
        cells = []
        for j, c in enumerate(COMPS):
            p = [q for q, _, _ in PAIRS].index(c)
            cells.append(f"{e['D'][p]:7.1f}({e['err'][p]:5.1f}){'' if e['linear'][p] else '*'}")
        print(f"{e['name']:<18} {e['label']:<12} {e['strains']:7.1f} {e['cpu_core_hours']:6.3f}  " + "  ".join(
            f"{x:>15}" for x in cells) + "   " + "/".join(f"{e['lo'][p]:.2g}" for p in range(3)) + f"-{e['hi']:.2g}"
            + (f"   paper {', '.join(f'{v:g}' for v in e['paper'])}" if e["paper"] else ""))
    print("(*: no linear regime up to the longest lag: the MSD still grows faster than the lag)")
    for line in scaling(entries):
        print(line)
    timed = [e for e in entries if e["paper"] and math.isfinite(e["cpu_core_hours"])]
    if timed:           # (a row still running has no CPU time yet)
        accuracy_figure(timed, os.path.join(a.out, "accuracy_cost.png"))
    return entries


if __name__ == "__main__":
    main()
