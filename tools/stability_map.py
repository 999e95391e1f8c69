#!/usr/bin/env python3
"""Chart where fix bloodlb/fluid fails for the sheared fluid: a map over relaxation time tau and
lattice shear rate (velocity jump U = gdot L_y in lattice units), each point a short LAMMPS run of
Lees-Edwards start-up from rest, classified from the run's own diagnostics as
  stable      - no warning, density stayed positive,
  Mach-warned - the lattice Mach number exceeded 0.1 somewhere (fix's warning),
  unstable    - the fix stopped the run on a NaN or non-positive density.
Usage: stability_map.py --lmp build/lmp --out doc/img/stability_map.png [--csv file]"""
import argparse
import concurrent.futures as cf
import csv
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from bloodlb import lammps_cmd, launch  # noqa: E402

TAUS = [0.5002, 0.5005, 0.501, 0.502, 0.505, 0.51, 0.52, 0.55, 0.6, 0.8, 1.0, 1.5, 2.0, 3.0, 5.0]
ULAT = [0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6, 0.8]
NY, STEPS = 32, 3000


def run(lmp, tau, U, workdir):
    erate = U / NY
    script = f"""units lj
atom_style atomic
boundary p p p
comm_modify cutoff 1.0
region box prism 0 4 0 {NY} 0 4 0 0 0
create_box 1 box
mass 1 1.0
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau {tau} init random {1e-3 * U} 0 1
fix sh all deform 1 xy erate {erate} remap v
thermo 0
run {STEPS}
"""
    path = os.path.join(workdir, f"in.t{tau}_U{U}")
    with open(path, "w") as f:
        f.write(script)
    p = launch(lammps_cmd(lmp, ["-in", path, "-log", "none", "-echo", "none"]), timeout=600)
    out = p.stdout
    if "density became NaN or non-positive" in out:
        step = int(out.split("non-positive at step ")[1].split(",")[0])
        return "unstable", step
    if "lattice Mach number" in out:
        return "mach", STEPS
    if p.returncode != 0:
        raise RuntimeError(out[-2000:])
    return "stable", STEPS


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--csv", default=None)
    a = ap.parse_args()
    results = {}
    with tempfile.TemporaryDirectory() as wd, cf.ThreadPoolExecutor(max_workers=2) as ex:
        futs = {ex.submit(run, a.lmp, t, U, wd): (t, U) for t in TAUS for U in ULAT}
        for f in cf.as_completed(futs):
            results[futs[f]] = f.result()
    csv_path = a.csv or os.path.splitext(a.out)[0] + ".csv"
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["tau", "U_lattice", "gdot_lattice", "lattice_mach_at_boundary", "class", "steps_survived"])
        for (t, U), (cls, step) in sorted(results.items()):
            w.writerow([t, U, U / NY, 0.5 * U * np.sqrt(3), cls, step])

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.8))
    style = {"stable": ("o", "tab:green", "stable"), "mach": ("s", "tab:orange", "Mach-warned (> 0.1)"),
             "unstable": ("x", "tab:red", "unstable (NaN / negative density)")}
    for cls, (m, col, lab) in style.items():
        pts = [(t - 0.5, U / NY) for (t, U), (c, _) in results.items() if c == cls]
        if pts:
            x, y = zip(*pts)
            ax.scatter(x, y, marker=m, color=col, label=lab, s=40)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\tau - 1/2$")
    ax.set_ylabel(r"lattice shear rate $\dot\gamma\,\Delta t$  ($U = \dot\gamma L_y$, $L_y$ = 32)")
    ax.set_title(f"fix bloodlb/fluid, Lees-Edwards start-up from rest, {STEPS} steps")
    sec = ax.secondary_yaxis("right", functions=(lambda g: g * NY * 0.5 * np.sqrt(3),
                                                 lambda m: m / (NY * 0.5 * np.sqrt(3))))
    sec.set_ylabel("lattice Mach number at the sheared boundary")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out} and {csv_path}")
    for cls in style:
        print(cls, sum(1 for v in results.values() if v[0] == cls))


if __name__ == "__main__":
    main()
