#!/usr/bin/env python3
"""Measured cost rates of the blood scene for the planner (python/bloodlb_rates.json).

Runs the scene of one table row (tools/blood_table.py's planner + packer + in.blood_shear, the
"reduced" setting by default) as a chain of variants, each without one more part, for --steps
steps after the runner's own set-up, and takes the rates from the differences of their CPU times
(LAMMPS's loop time times its CPU share, so a shared machine's load counts less):
  full        the scene
  -morse      without fix bloodlb/morse               -> morse   ns per NP and step
  -contact    and without fix bloodlb/contact         -> contact ns per vertex and step
  -np         and without fix bloodlb/np (NPs still atoms, not moved) -> np ns per NP and step
  -membrane   and with zero bond/angle/dihedral styles, no fix bloodlb/cell -> vertex per vertex
  -ibm        and without fix bloodlb/ibm and compute bloodlb/cell (cells still atoms, not
              moved) -> ibm ns per vertex and step
  the rest    the fluid and LAMMPS's per-atom bookkeeping -> node ns per fluid node and step
Each variant runs --repeat times round robin; the fastest counts. Prints the rates, the split
of the full scene and (--write) writes them with their source into the rates file.

  blood_rates.py [--row 1000,0.3] [--setting reduced] [--steps 100] [--repeat 2] [--np 1]
                 [--write python/bloodlb_rates.json [--set NAME] [--default]]"""
import argparse
import datetime
import json
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import blood_table as bt  # noqa: E402
from bloodlb import launch, lammps_cmd  # noqa: E402

# each variant drops what the one before kept: (name, line patterns dropped, style swaps)
CHAIN = [("full", [], False), ("-morse", [r"^fix\s+wall\b"], False),
         ("-contact", [r"^fix\s+touch\b", r"^if\s.*\"fix\s+touch\b", r"^\s+else\s+\"fix\s+touch\b"], False), ("-np", [r"^fix\s+np\b"], False),
         ("-membrane", [r"^fix\s+shape\b", r"^fix_modify\s+shape\b"], True),
         ("-ibm", [r"^fix\s+ibm\b", r"^compute\s+rbc\b"], True)]
ZERO = {"bond_style": "bond_style      zero", "bond_coeff": "bond_coeff      *",
        "angle_style": "angle_style     zero", "angle_coeff": "angle_coeff     *",
        "dihedral_style": "dihedral_style  zero", "dihedral_coeff": "dihedral_coeff  *"}


def variant_input(src, dst, k):
    """in.blood_shear less the parts the first k+1 variants of CHAIN drop."""
    drops = [p for _, ps, _ in CHAIN[:k + 1] for p in ps]
    zero = any(z for _, _, z in CHAIN[:k + 1])
    out = []
    for line in open(src):
        if any(re.match(p, line) for p in drops):
            continue
        word = line.split()[0] if line.split() else ""
        if zero and word in ZERO:
            line = ZERO[word] + "\n"
        if word == "thermo_style" and any("compute" in p for p in drops):
            line = "thermo_style    custom step time c_msd[1]\n"   # (compute rbc dropped: unmoved cells)
        out.append(line)
    with open(dst, "w") as f:
        f.writelines(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--row", default="1000,0.3")
    ap.add_argument("--setting", choices=sorted(bt.SETTINGS), default="reduced")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(bt.TOP, "build", "blood_rates"))
    ap.add_argument("--lmp", default=os.path.join(bt.TOP, "build", "lmp"))
    ap.add_argument("--rbc-mesh", default=os.path.join(bt.TOP, "build", "rbc_mesh"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--write", default=None, help="rates file to update (python/bloodlb_rates.json)")
    ap.add_argument("--set", default=None, help="name of the rates set written (default: --setting)")
    ap.add_argument("--default", action="store_true", help="make it the file's default set")
    a = ap.parse_args(argv)
    row = bt.parse_row(a.row)
    if row["phi"] <= 0:
        raise SystemExit("blood_rates: the row needs cells (phi > 0)")
    s = bt.SETTINGS[a.setting]
    d = os.path.join(os.path.abspath(a.out), f"{bt.row_name(row)}_{a.setting}")
    scene = bt.prepare(row, s, d, a, a.seed)
    lm = scene["plan"]["lammps"]
    # the table runner's input and variables for this scene (its setting's stencil, lam,
    # contact range, bending law and drag), without restart files or g21 dumps
    src, var = bt.scene_input(scene, steps=a.steps, g21=0)
    cpu = {}
    for rep in range(a.repeat):
        for k, (name, _, _) in enumerate(CHAIN):
            inp = os.path.join(d, f"in.variant{k}")
            variant_input(src, inp, k)
            log = os.path.join(d, f"log.variant{k}.{rep}")
            args = ["-in", inp, "-log", log, "-echo", "none", "-screen", "none"]
            for kv in var.items():
                args += ["-var", kv[0], str(kv[1])]
            p = launch(lammps_cmd(a.lmp, args, a.np), cwd=d)
            if p.returncode:
                raise SystemExit(f"blood_rates: variant {name} failed:\n{open(log).read()[-2000:]}")
            t = bt.timing(log)
            c = t["loop"] * t["procs"] * t["cpu_share"] / a.steps * 1e9     # CPU ns per step
            cpu[name] = min(cpu.get(name, c), c)
            print(f"  {name:>10}: {c * 1e-6:8.2f} ms CPU per step (loop {t['loop']:.2f} s, CPU share "
                  f"{100 * t['cpu_share']:.0f}%)", flush=True)
    nv = scene["plan"]["n_cells"] * scene["plan"]["vertices"]
    n_np = s["nps"]
    nodes = 1
    for v in lm["box"]:
        nodes *= round(v / lm["dx"])
    names = [n for n, _, _ in CHAIN]
    diff = {names[k + 1]: cpu[names[k]] - cpu[names[k + 1]] for k in range(len(names) - 1)}   # cost of what k+1 drops
    rates = dict(node=cpu["-ibm"] / nodes, vertex=diff["-membrane"] / nv, ibm=diff["-ibm"] / nv,
                 contact=diff["-contact"] / nv, np=diff["-np"] / n_np, morse=diff["-morse"] / n_np)
    split = {"fluid+bookkeeping": cpu["-ibm"], "ibm": diff["-ibm"], "membrane": diff["-membrane"],
             "np": diff["-np"], "contact": diff["-contact"], "morse": diff["-morse"]}
    print(f"scene {bt.row_name(row)} ({a.setting}): {nodes} nodes, {scene['plan']['n_cells']} cells x "
          f"{scene['plan']['vertices']} = {nv} vertices, {n_np} NPs, {a.np} ranks, {a.steps} steps, "
          f"fastest of {a.repeat}")
    print("cost split of the full scene (CPU ms per step): " +
          ", ".join(f"{k} {v * 1e-6:.2f} ({100 * v / cpu['full']:.0f}%)" for k, v in split.items()))
    print("rates (CPU ns per item and step): " + ", ".join(f"{k} {v:.4g}" for k, v in rates.items()))
    if any(v < 0 for v in rates.values()):
        print("warning: a negative rate (a part cheaper than the noise between runs): repeat with more --steps")
    if a.write:
        src = (f"tools/blood_rates.py --row {a.row} --setting {a.setting} --steps {a.steps} --repeat {a.repeat} "
               f"--np {a.np}, {datetime.date.today().isoformat()}: CPU time (loop time x CPU share) "
               f"differences of variants of the scene ({nodes} nodes, {nv} vertices, {n_np} NPs); "
               "node includes LAMMPS's per-atom bookkeeping of that scene")
        doc = dict(default=a.set or a.setting, sets={})
        if os.path.exists(a.write):
            with open(a.write) as f:
                doc = json.load(f)
        doc["sets"][a.set or a.setting] = dict(source=src, rates={k: round(v, 1) for k, v in rates.items()},
                                               split_ms_per_step={k: round(v * 1e-6, 3) for k, v in split.items()})
        if a.default:
            doc["default"] = a.set or a.setting
        with open(a.write, "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        print(f"wrote set '{a.set or a.setting}' of {a.write}")
    return rates


if __name__ == "__main__":
    main()
