#!/usr/bin/env python3
"""Table runner: the paper's diffusion table (or any rows) computed through the planner
(python/bloodlb_plan.py), the packer (python/bloodlb_pack.py) and LAMMPS, at a chosen cost
setting, resumable, with a CSV of D/D_B and error bars beside the paper's values and a chart.

  blood_table.py [--rows public | --row GDOT,PHI[,A1_NM[,CA_G]] ...] [--setting reduced]
                 [--strains S] [--skip S] [--out build/blood_table] [--np 2] [--lmp build/lmp]

Rows: the public rows of the paper's table by default (python/paper_table_public.csv); --row
adds one row: shear rate (1/s), haematocrit, NP radius a1 (nm, default 50), target Ca_G (default:
the healthy membrane's G, as the paper's table). Settings (SETTINGS below): the box, lattice,
mesh, Re_p, NPs, strains and transient of each cost level; --strains/--skip override.

Each row lives in its own folder under --out: the scene (plan.json, the data file), LAMMPS's
restart files (restart.<step>, every --restart-strain), the dumps and one log per segment. A row
with result.json is done and skipped; a row with restart files continues from the newest (the
dumps are cut back to its step first, so the continued run's frames follow on exactly); a row
with neither starts afresh. So the runner can be killed at any time and rerun with the same
arguments. While LAMMPS runs, a progress line gives the row's step, strain and ETA and the
table's ETA (the planner's predicted cost of the rows left, scaled by the measured over predicted
cost of the rows run so far).

phi = 0 rows run without cells (examples/blood_shear/in.np_plasma: one-way tracers in the sheared
fluid); phi > 0 rows run examples/blood_shear/in.blood_shear. Writes <out>/table.csv (one line
per row: inputs, setting, D_ij/D_B with their errors, the paper's, cost) and <out>/table.png
(D/D_B against Pe and against phi, ours on the paper's). See doc/blood_scene.rst."""
import argparse
import glob
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(TOP, "python"))
import numpy as np  # noqa: E402

import bloodlb_plan as bpl  # noqa: E402
from bloodlb import lammps_cmd, mpi_env, read_dump  # noqa: E402
from msd_diffusion import PAIRS, tensor  # noqa: E402

EXAMPLE = os.path.join(TOP, "examples", "blood_shear")
A1_PAPER = 50.0           # nm: the paper's 100 nm NPs
HEALTHY_G = 6.3e-3        # dyn/cm (potentials/rbc_healthy.micro)

MESH_VERTICES = {4: 162, 8: 642}      # rbc_mesh --n: vertices (10 n^2 + 2)
# Cost settings. box in lattice spacings (phi > 0 needs >= 2 cell diameters + clearance, 33 x 0.5
# um); n: the mesh tool's frequency (4: 162 vertices, 8: 642); strains and the transient skipped
# before the fit (strain); blocks for the error bars; restart files every restart_strain; rates:
# the set of python/bloodlb_rates.json measured at that resolution (tools/blood_rates.py);
# optional: stencil (IB kernel of fix bloodlb/ibm, default 2), lam (viscosity ratio applied by fix
# bloodlb/contrast, default the paper's 5; 1 for none), lam_every (its indicator update interval,
# default 1), contact_range (um, the contact's decay length; default the fix's: dx), law (the
# bending law of dihedral_style bloodlb/bending, default tan: Fedosov's cos lets the crowded
# scene's mesh-scale creases fold, doc/blood_scene.rst), drag (fix bloodlb/ibm's drag keyword,
# default none).
SETTINGS = {
    "tiny": dict(box=(33, 33, 33), box_np=(12, 12, 12), dx=0.5, n=4, re_p=0.5, tau=1.0, nps=300,
                 strains=0.3, skip=0.1, blocks=8, frame_strain=0.005, restart_strain=0.1,
                 rates="reduced"),
    # the demo's: 10 strains, lambda = 5 (with the default bending law tan it has run 40 strains on
    # packing seeds 1 and 2; doc/blood_scene.rst, "Why runs stopped near 10 strains")
    "reduced": dict(box=(33, 33, 33), box_np=(16, 16, 16), dx=0.5, n=4, re_p=0.5, tau=1.0,
                    nps=1000, strains=10.0, skip=2.0, blocks=5, frame_strain=0.05,
                    restart_strain=1.0, rates="reduced", lam=5.0, lam_every=1),
    # the paper's lattice, mesh and Re_p in a small box (the rates of the paper's resolution)
    "small": dict(box=(50, 50, 50), box_np=(50, 50, 50), dx=1.0 / 3.0, n=8, re_p=0.1, tau=1.0,
                  nps=1000, strains=2.0, skip=0.5, blocks=4, frame_strain=0.05, restart_strain=0.5,
                  rates="small"),
    "paper": dict(box=(128, 128, 80), box_np=(128, 128, 80), dx=1.0 / 3.0, n=8, re_p=0.1,
                  tau=1.0, nps=5000, strains=1000.0, skip=100.0, blocks=9, frame_strain=0.5,
                  restart_strain=10.0, rates="small"),
}
COLUMNS = (["gamma_dot_per_s", "phi", "a1_nm", "Ca_G", "Pe", "setting", "strains", "skip",
            "N_RBC", "vertices", "N_NP", "steps"]
           + [f"D{k}_over_DB" for k, _, _ in PAIRS] + [f"err_D{k}_over_DB" for k, _, _ in PAIRS]
           + [f"paper_D{k}_over_DB" for k in ("xx", "yy", "zz", "xy")]
           + ["core_hours", "predicted_core_hours", "lag_strain_lo", "lag_strain_hi"])


class RowError(RuntimeError):
    pass


class RestartUnreadable(RowError):
    pass


def parse_row(text):
    """GDOT,PHI[,A1_NM[,CA_G]] -> row dict."""
    parts = text.split(",")
    if not 2 <= len(parts) <= 4:
        raise SystemExit(f"blood_table: --row '{text}': expected GDOT,PHI[,A1_NM[,CA_G]]")
    try:
        v = [float(p) for p in parts]
    except ValueError:
        raise SystemExit(f"blood_table: --row '{text}': the values must be numbers") from None
    row = dict(gdot=v[0], phi=v[1], a1=v[2] if len(v) > 2 else A1_PAPER, ca=v[3] if len(v) > 3 else None)
    if not (row["gdot"] > 0 and 0 <= row["phi"] <= 0.45 and row["a1"] > 0 and (row["ca"] is None or row["ca"] > 0)):
        raise SystemExit(f"blood_table: --row '{text}': need GDOT > 0, 0 <= PHI <= 0.45, A1_NM > 0, CA_G > 0")
    return row


def public_rows():
    return [dict(gdot=r["gamma_dot_per_s"], phi=r["phi"], a1=A1_PAPER, ca=None) for r in bpl.paper_table()]


def row_name(row):
    ca = "G" if row["ca"] is None else f"ca{row['ca']:g}"
    return f"g{row['gdot']:g}_phi{row['phi']:g}_a{row['a1']:g}_{ca}"


def paper_values(row):
    """The paper's D/D_B (xx, yy, zz, xy) for a public row at the healthy G, else None."""
    if row["ca"] is not None or abs(row["a1"] - A1_PAPER) > 1e-9:
        return None
    r = bpl.paper_row(row["gdot"], row["phi"])
    return None if r is None else [r[f"D{k}_over_DB"] for k in ("xx", "yy", "zz", "xy")]


def plan_row(row, s, ranks, v_cell=bpl.V_RBC, vertices=None):
    """The planner's plan of a row at setting s (its rates set of python/bloodlb_rates.json)."""
    box = s["box"] if row["phi"] > 0 else s["box_np"]
    return bpl.plan(row["gdot"], row["phi"], d_np=2 * row["a1"], ca=row["ca"], lam=s.get("lam", 5.0), box=box,
                    box_unit="dx", dx=s["dx"], vertices=vertices or MESH_VERTICES[s["n"]], re_p=s["re_p"],
                    tau=s["tau"], strains=s["strains"], n_np=s["nps"], v_cell=v_cell, ranks=ranks,
                    stencil=s.get("stencil", 2), rates=s["rates"])


def prepare(row, s, d, a, seed):
    """Plan, mesh, pack and write the data file of a row into d; returns the scene dict (also
    in d/scene.json, which makes a prepared row's scene fixed when the runner is rerun)."""
    path = os.path.join(d, "scene.json")
    if os.path.exists(path):
        with open(path) as f:
            return json.load(f)
    import bloodlb_pack as bpk
    t0 = time.time()
    os.makedirs(d, exist_ok=True)
    info = {}
    if row["phi"] > 0:
        mol = os.path.join(d, "rbc.mol")
        subprocess.run([a.rbc_mesh, "--n", str(s["n"]), "--out", mol], check=True, stdout=subprocess.PIPE)
        X, topo = bpk.read_molecule(mol)
        tri = topo["angles"][:, 1:]
        plan = plan_row(row, s, a.np, v_cell=bpk.mesh_volume(X - X.mean(axis=0), tri), vertices=len(X))
        lm = plan["lammps"]
        p = bpk.pack(X, tri, plan["n_cells"], lm["box"], phi=row["phi"], seed=seed)
        nps = bpk.place_nps(p, s["nps"], margin=lm["radius"] + 0.01 + 0.02, seed=seed + 1)
        bpk.write_data(os.path.join(d, "blood.data"), p, topo, nps)
        edge = np.linalg.norm(X[topo["bonds"][:, 1]] - X[topo["bonds"][:, 2]], axis=1).max()
        f = lm["G_factor"]
        # (lmax: the surface searches must allow the edges that cells stretched at Ca_G ~ 0.5 reach)
        info = dict(mu0=HEALTHY_G * f, kd=HEALTHY_G * f, kc=2.4e-4 * f, ka=0.3087, kv=0.315,
                    lmax=2.5 * edge, phi_packed=p["phi"])
    else:
        plan = plan_row(row, s, a.np)
        lm = plan["lammps"]
        write_np_data(os.path.join(d, "blood.data"), s["nps"], lm["box"], seed)
    every = max(1, round(s["frame_strain"] * plan["steps_per_strain"]))
    scene = dict(row=row, setting=s, plan=dict(lammps=lm, n_cells=plan["n_cells"], vertices=plan["vertices"],
                                               steps_per_strain=plan["steps_per_strain"],
                                               D_B=plan["physical"]["D_B"], Pe=plan["groups"]["Pe"],
                                               Ca_G=plan["groups"]["Ca_G"],
                                               predicted_core_hours=plan["cost"]["core_hours"]),
                 every=every, rsteps=max(every, every * round(s["restart_strain"] / s["frame_strain"])),
                 seed=seed, prepare_seconds=time.time() - t0, **info)
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    with open(os.path.join(d, "stamp.json"), "w") as f:     # (what the run is of: check_stamp)
        json.dump(run_stamp(row, s, a, seed), f, indent=1)
    with open(path) as f:
        return json.load(f)       # (as a rerun reads it: lists for tuples)


def write_np_data(path, n, L, seed):
    """n NPs uniform in the orthogonal box [0, L) (atom_style atomic): IDs independent of the
    processor grid, unlike create_atoms random."""
    x = np.random.default_rng(seed).uniform(0, 1, size=(n, 3)) * np.array(L)
    with open(path, "w") as f:
        f.write(f"nanoparticles (tools/blood_table.py)\n\n{n} atoms\n1 atom types\n\n0 {L[0]!r} xlo xhi\n"
                f"0 {L[1]!r} ylo yhi\n0 {L[2]!r} zlo zhi\n0 0 0 xy xz yz\n\nAtoms # atomic\n\n")
        for i, r in enumerate(x):
            f.write(f"{i + 1} 1 {r[0]!r} {r[1]!r} {r[2]!r}\n")


def cut_dump(path, step):
    """Drop the frames of a text dump from `step` on (the continued run writes its first frame
    at the restart's step again, and a killed run may have written past it)."""
    if not os.path.exists(path):
        return
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    for m in re.finditer(rb"ITEM: TIMESTEP\n(\d+)\n", data):
        if int(m.group(1)) >= step:
            pos = m.start()
            break
    else:
        return
    with open(path, "r+b") as f:
        f.truncate(pos)


def restarts(d):
    """The row's restart files, newest (highest step) first, as (step, path)."""
    out = []
    for p in glob.glob(os.path.join(d, "restart.*")):
        tail = p.rsplit(".", 1)[1]
        if tail.isdigit():
            out.append((int(tail), p))
    return sorted(out, reverse=True)


class Progress:
    """The progress line: the row's step and ETA, and the table's ETA."""

    def __init__(self, rows_left_pred_h):
        self.left = rows_left_pred_h      # predicted core-hours of the rows after the current one
        self.ratio = []                   # measured / predicted core-hours of finished rows

    def line(self, name, step, steps, strain, rate, pred_h, ranks):
        eta = (steps - step) / rate if rate > 0 else float("nan")
        ratio = np.mean(self.ratio) if self.ratio else (eta + 1e-9) / max(1e-9, pred_h * 3600 / ranks
                                                                            * (steps - step) / steps)
        table = eta + self.left * 3600 / ranks * ratio
        return (f"  {name}: step {step}/{steps} (strain {strain:.3g}), {rate:.3g} steps/s, "
                f"row ETA {fmt_s(eta)}, table ETA {fmt_s(table)}")


def fmt_s(t):
    if not math.isfinite(t):
        return "?"
    return f"{t:.0f} s" if t < 120 else (f"{t / 60:.1f} min" if t < 7200 else f"{t / 3600:.1f} h")


def scene_input(scene, steps, restart="none", rsteps=0, g21=None):
    """The LAMMPS input of a prepared row's scene and its -var values (every key of the setting
    that the input reads): in.blood_shear with cells, in.np_plasma without. Also what
    tools/blood_rates.py times, so that its rates are of the table's scene."""
    lm = scene["plan"]["lammps"]
    var = dict(data="blood.data", dt=repr(lm["dt"]), dx=repr(lm["dx"]), visc=lm["viscosity"],
               rho=repr(lm["density"]), erate=repr(lm["erate"]), temp=lm["temp"], a1=lm["radius"],
               steps=steps, every=scene["every"], seed=4711 + scene["seed"], restart=restart,
               resume=int(restart != "none"), rsteps=rsteps)
    if not scene["plan"]["n_cells"]:
        return os.path.join(EXAMPLE, "in.np_plasma"), var
    var.update({k: scene[k] for k in ("mu0", "kd", "kc", "ka", "kv", "lmax")})
    var["g21"] = scene.get("g21", 0) if g21 is None else g21
    st = scene["setting"]
    var.update(stencil=st.get("stencil", 2), lam=st.get("lam", 5.0), lam_every=st.get("lam_every", 1),
               crange=st.get("contact_range", 0), law=st.get("law", "tan"), drag=st.get("drag", "none"))
    return os.path.join(EXAMPLE, "in.blood_shear"), var


def run_segment(scene, d, a, progress, name):
    """One LAMMPS run of the row, from the newest restart file or the data file, until its last
    step; returns the wall seconds and the log path."""
    lm, steps = scene["plan"]["lammps"], scene["plan"]["lammps"]["steps"]
    rs = restarts(d)
    start = "none"
    if rs:
        step0, start = rs[0]
        for p in ("dump.np", "dump.cells", "dump.g21np"):
            cut_dump(os.path.join(d, p), step0)
        start = os.path.basename(start)
    k = len(glob.glob(os.path.join(d, "log.*.lammps")))
    log = os.path.join(d, f"log.{k}.lammps")
    inp, var = scene_input(scene, steps=steps, restart=start, rsteps=scene["rsteps"] if a.restart else 0)
    args = ["-in", inp, "-log", log, "-echo", "none", "-screen", "none"]
    for kv in var.items():
        args += ["-var", kv[0], str(kv[1])]
    # the screen is silent; the progress comes from the log as LAMMPS writes it
    t0 = time.time()
    proc = subprocess.Popen(lammps_cmd(a.lmp, args, a.np), cwd=d, env=mpi_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen, step_start, last = 0, None, 0.0
    while proc.poll() is None:
        time.sleep(1.0)
        for _, old in restarts(d)[2:]:    # the newest two are enough (one may be cut short)
            os.remove(old)
        step = last_step(log)
        if step is not None:
            if step_start is None:
                step_start, t_start = step, time.time()
            rate = (step - step_start) / max(1e-9, time.time() - t_start)
            if step != seen and time.time() - last > a.progress_every:
                seen, last = step, time.time()
                print(progress.line(name, step, steps, step * lm["dt"] * lm["erate"], rate,
                                    scene["plan"]["predicted_core_hours"], a.np), flush=True)
    out = proc.stdout.read()
    if proc.returncode != 0:
        text = open(log).read() if os.path.exists(log) else out
        err = [line for line in text.splitlines() if line.startswith("ERROR")]
        msg = f"{name}: LAMMPS failed (exit {proc.returncode}) from {start}: {err[0] if err else text[-2000:]}"
        # a restart file that does not read (cut short by a kill): LAMMPS stops before its run
        unread = start != "none" and last_step(log) is None
        raise (RestartUnreadable if unread else RowError)(msg)
    return time.time() - t0, log


_STEP = re.compile(r"^\s*(\d+)\s+[-\d.eE+]+\s")


def last_step(log):
    """The step of the newest thermo line in a LAMMPS log (None before the first)."""
    if not os.path.exists(log):
        return None
    with open(log, "rb") as f:
        f.seek(0, 2)
        f.seek(max(0, f.tell() - 4096))
        lines = f.read().decode(errors="replace").splitlines()
    for line in reversed(lines):
        m = _STEP.match(line)
        if m:
            return int(m.group(1))
    return None


def timing(log):
    """LAMMPS's loop time and section breakdown (avg seconds) of a segment's log."""
    text = open(log).read()
    m = re.search(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps", text)
    sec = {}
    for name in ("Pair", "Bond", "Neigh", "Comm", "Output", "Modify", "Other"):
        mm = re.search(r"^" + name + r"\s*\|\s*[\d.eE+-]+\s*\|\s*([\d.eE+-]+)\s*\|", text, re.M)
        if mm:
            sec[name] = float(mm.group(1))
        elif name == "Other":
            mm = re.search(r"^Other\s*\|\s*\|\s*([\d.eE+-]+)", text, re.M)
            sec[name] = float(mm.group(1)) if mm else 0.0
    cpu = re.search(r"([\d.]+)% CPU use with", text)
    return dict(loop=float(m.group(1)) if m else 0.0, procs=int(m.group(2)) if m else 0,
                steps=int(m.group(3)) if m else 0, sections=sec,
                cpu_share=float(cpu.group(1)) / 100 if cpu else 1.0)


def analyse(scene, d):
    """D_ij / D_B with block errors from the row's dump, after the transient."""
    lm, s = scene["plan"]["lammps"], scene["setting"]
    steps, X = read_dump(os.path.join(d, "dump.np"))
    if len(steps) > 1 and np.any(np.diff(steps) != scene["every"]):
        raise RowError(f"{d}: dump.np frames are not evenly spaced (a continued run went wrong)")
    frame_strain = scene["every"] * lm["dt"] * lm["erate"]
    r = tensor(X, scene["every"] * lm["dt"], skip=int(round(s["skip"] / frame_strain)), blocks=s["blocks"])
    DB = scene["plan"]["D_B"]
    return dict(D=(r["D"] / DB).tolist(), err=(r["err"] / DB).tolist(),
                lags=[r["lags"][0] * frame_strain, r["lags"][1] * frame_strain], frames=len(steps))


def run_stamp(row, s, a, seed):
    """What a row's run depends on besides the runner: the row, setting and seed, a hash of the
    LAMMPS input's text, and the size and modification time of the binaries it runs."""
    inp = os.path.join(EXAMPLE, "in.blood_shear" if row["phi"] > 0 else "in.np_plasma")
    with open(inp, "rb") as f:
        text = hashlib.sha256(f.read()).hexdigest()
    bins = {}
    for p in (a.lmp,) + ((a.rbc_mesh,) if row["phi"] > 0 else ()):
        st = os.stat(p)
        bins[os.path.abspath(p)] = [st.st_size, st.st_mtime_ns]
    return json.loads(json.dumps(dict(row=row, setting=s, seed=seed, input=text, binaries=bins)))


def stamp_change(d, stamp):
    """Why a row folder's run is not of this stamp (None if it is, or if there is no folder)."""
    if not os.path.isdir(d):
        return None
    path = os.path.join(d, "stamp.json")
    if not os.path.exists(path):
        return "it has no stamp.json (an older runner's run)"
    with open(path) as f:
        old = json.load(f)
    why = [k for k in ("row", "setting", "seed") if old.get(k) != stamp[k]]
    if old.get("input") != stamp["input"]:
        why.append("the LAMMPS input")
    for p, v in stamp["binaries"].items():
        if old.get("binaries", {}).get(p) != v:
            why.append(f"{os.path.basename(p)} (size or modification time)")
    return ", ".join(why) + " changed" if why else None


def check_stamp(row, s, a, seed, d, on_change="note"):
    """Start the row folder d over ("fresh") or print a note ("note") when its run is of another
    scene or binary; returns the reason or None."""
    why = stamp_change(d, run_stamp(row, s, a, seed))
    if why and on_change == "fresh":
        print(f"  {row_name(row)}: {d} is of another run ({why}): starting over", flush=True)
        shutil.rmtree(d)
    elif why:
        print(f"  {row_name(row)}: note: {d} was run before {why}; kept (remove the folder to start over)",
              flush=True)
    return why


def run_row(row, s, a, progress, seed=1, g21=0, on_change="note"):
    """Compute one row (or pick up its result); returns its result dict. A row folder from
    another scene or binary (stamp_change) is started over with on_change "fresh" (make demo),
    and kept with a note with "note" (the table runner: a long row is not thrown away)."""
    name = row_name(row)
    d = os.path.join(a.out, f"{name}_{a.setting}")
    done = os.path.join(d, "result.json")
    check_stamp(row, s, a, seed, d, on_change)
    if os.path.exists(done):
        with open(done) as f:
            return json.load(f)
    scene = prepare(row, s, d, a, seed)
    if scene["setting"] != json.loads(json.dumps(s)):
        raise RowError(f"{d} holds a run of another setting ({scene['setting']}): use another --out or remove it")
    if g21 and not scene.get("g21"):
        scene["g21"] = g21
        with open(os.path.join(d, "scene.json"), "w") as f:
            json.dump(scene, f, indent=1)
    while True:
        try:
            run_segment(scene, d, a, progress, name)
            break
        except RestartUnreadable:
            rs = restarts(d)
            if not rs:
                raise
            # a restart file cut short by a kill: drop it and continue from the one before
            print(f"  {name}: could not continue from {os.path.basename(rs[0][1])}; trying the one before", flush=True)
            os.remove(rs[0][1])
    logs = sorted(glob.glob(os.path.join(d, "log.*.lammps")), key=lambda p: int(p.split(".")[-2]))
    tm = [t for t in (timing(p) for p in logs) if t["steps"] > 0]     # completed segments
    res = analyse(scene, d)
    core_s = sum(t["loop"] * t["procs"] for t in tm)
    cpu_s = sum(t["loop"] * t["procs"] * t["cpu_share"] for t in tm)
    sections = {}
    for t in tm:
        for k, v in t["sections"].items():
            sections[k] = sections.get(k, 0.0) + v * t["procs"]
    res.update(name=name, row=row, setting=a.setting, strains=s["strains"], skip=s["skip"],
               n_cells=scene["plan"]["n_cells"], vertices=scene["plan"]["vertices"], n_np=s["nps"],
               steps=scene["plan"]["lammps"]["steps"], Pe=scene["plan"]["Pe"], Ca_G=scene["plan"]["Ca_G"],
               core_hours=core_s / 3600, cpu_core_hours=cpu_s / 3600, sections_core_s=sections,
               predicted_core_hours=scene["plan"]["predicted_core_hours"], segments=len(tm),
               paper=paper_values(row), prepare_seconds=scene["prepare_seconds"],
               phi_packed=scene.get("phi_packed", 0.0))
    with open(done, "w") as f:
        json.dump(res, f, indent=1)
    if os.path.exists(done) and not a.keep_restarts:
        for _, p in restarts(d):
            os.remove(p)
    return res


def write_csv(results, path):
    with open(path, "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for r in results:
            row, pv = r["row"], r["paper"] or [float("nan")] * 4
            vals = [row["gdot"], row["phi"], row["a1"], r["Ca_G"], r["Pe"], r["setting"], r["strains"], r["skip"],
                    r["n_cells"], r["vertices"] if r["n_cells"] else 0, r["n_np"], r["steps"]]
            vals += r["D"] + r["err"] + pv + [r["core_hours"], r["predicted_core_hours"]] + r["lags"]
            f.write(",".join(v if isinstance(v, str) else f"{v:.6g}" for v in vals) + "\n")


def chart(results, path):
    """D/D_B against Pe (at each phi) and against phi (at each shear rate): the paper's public
    rows as lines, ours as points with error bars."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    paper = bpl.paper_table()
    comps = ("xx", "yy", "zz", "xy")
    fig, ax = plt.subplots(2, 4, figsize=(16, 7))
    phis = sorted({r["phi"] for r in paper})
    gdots = sorted({r["gamma_dot_per_s"] for r in paper})
    cmap = plt.get_cmap("viridis")
    for k, c in enumerate(comps):
        sgn = -1.0 if c == "xy" else 1.0
        for i, phi in enumerate(phis):
            rr = [r for r in paper if r["phi"] == phi]
            ax[0, k].plot([r["Pe"] for r in rr], [sgn * r[f"D{c}_over_DB"] for r in rr], "-",
                          color=cmap(i / max(1, len(phis) - 1)), lw=1, label=f"paper phi={phi:g}")
        for i, g in enumerate(gdots):
            rr = [r for r in paper if r["gamma_dot_per_s"] == g]
            ax[1, k].plot([r["phi"] for r in rr], [sgn * r[f"D{c}_over_DB"] for r in rr], "-",
                          color=cmap(i / max(1, len(gdots) - 1)), lw=1, label=f"paper {g:g}/s")
        for r in results:
            j = [p for p, _, _ in PAIRS].index(c)
            y, e = sgn * r["D"][j], r["err"][j]
            col_phi = cmap(phis.index(r["row"]["phi"]) / max(1, len(phis) - 1)) if r["row"]["phi"] in phis else "k"
            col_g = (cmap(gdots.index(r["row"]["gdot"]) / max(1, len(gdots) - 1))
                     if r["row"]["gdot"] in gdots else "k")
            ax[0, k].errorbar([r["Pe"]], [y], [e], fmt="o", color=col_phi, ms=5, mec="k")
            ax[1, k].errorbar([r["row"]["phi"]], [y], [e], fmt="o", color=col_g, ms=5, mec="k")
        for j, xl in ((0, "Pe"), (1, "phi")):
            a_ = ax[j, k]
            a_.set_xlabel(xl)
            a_.set_ylabel(("-" if c == "xy" else "") + f"D_{c} / D_B")
            if j == 0:
                a_.set_xscale("log")
            if c != "xy":
                a_.set_yscale("log")
            else:
                a_.set_yscale("symlog", linthresh=0.1)
        ax[0, k].set_title(f"D^R_{c} vs Pe (lines: paper; points: ours)", fontsize=9)
        ax[1, k].set_title(f"D^R_{c} vs phi", fontsize=9)
    ax[0, 0].legend(fontsize=6)
    ax[1, 0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def report(r):
    """Lines of a row's result beside the paper's."""
    out = [f"{r['name']}: {r['n_cells']} cells, {r['n_np']} NPs, {r['strains']:g} strains "
           f"(transient {r['skip']:g} dropped, fitted lags {r['lags'][0]:.3g}-{r['lags'][1]:.3g} strain), "
           f"{r['core_hours'] * 3600:.0f} core-s (predicted {r['predicted_core_hours'] * 3600:.0f})"]
    for j, (c, _, _) in enumerate(PAIRS):
        ref = ""
        if r["paper"] and c in ("xx", "yy", "zz", "xy"):
            ref = f"   paper {r['paper'][('xx', 'yy', 'zz', 'xy').index(c)]:g}"
        out.append(f"    D_{c}/D_B = {r['D'][j]:9.4f} +- {r['err'][j]:.4f}{ref}")
    return "\n".join(out)


def parser():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rows", choices=("public", "none"), default=None,
                    help="the paper's public rows (default unless --row is given)")
    ap.add_argument("--row", action="append", default=[], help="GDOT,PHI[,A1_NM[,CA_G]] (repeatable)")
    ap.add_argument("--setting", choices=sorted(SETTINGS), default="reduced")
    ap.add_argument("--strains", type=float, default=None)
    ap.add_argument("--skip", type=float, default=None, help="transient dropped before the fit (strain)")
    ap.add_argument("--nps", type=int, default=None)
    ap.add_argument("--out", default=os.path.join(TOP, "build", "blood_table"))
    ap.add_argument("--lmp", default=os.path.join(TOP, "build", "lmp"))
    ap.add_argument("--rbc-mesh", default=os.path.join(TOP, "build", "rbc_mesh"))
    ap.add_argument("--np", type=int, default=2, help="MPI ranks per row")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--g21", type=int, default=0, help="steps between dumps of the cells' and NPs' positions "
                    "(dump.cells, dump.g21np: tools/g21.py, tools/membrane_quality.py); 0 for none")
    ap.add_argument("--no-restart", dest="restart", action="store_false", help="write no restart files")
    ap.add_argument("--keep-restarts", action="store_true", help="keep a finished row's restart files")
    ap.add_argument("--progress-every", type=float, default=10.0, help="seconds between progress lines")
    ap.add_argument("--no-chart", dest="chart", action="store_false")
    return ap


def setting_of(a):
    s = dict(SETTINGS[a.setting])
    for k in ("strains", "skip", "nps"):
        if getattr(a, k) is not None:
            s[k] = getattr(a, k)
    if s["nps"] < 2:
        # (the diffusion tensor is the NPs', with the mean over them removed: it needs two)
        raise SystemExit(f"blood_table: --nps must be at least 2: the row measures the nanoparticles' "
                         f"diffusion (got {s['nps']})")
    if not 0 <= s["skip"] < s["strains"]:
        raise SystemExit(f"blood_table: --skip must be in [0, strains) (got {s['skip']:g}, strains {s['strains']:g})")
    return s


def main(argv=None):
    a = parser().parse_args(argv)
    s = setting_of(a)
    rows = [parse_row(t) for t in a.row]
    if a.rows == "public" or (a.rows is None and not rows):
        rows = public_rows() + rows
    for p in (a.lmp,) + ((a.rbc_mesh,) if any(r["phi"] > 0 for r in rows) else ()):
        if not os.path.exists(p):
            raise SystemExit(f"blood_table: {p} not found (make build)")
    a.out = os.path.abspath(a.out)
    os.makedirs(a.out, exist_ok=True)
    pred = [plan_row(r, s, a.np)["cost"]["core_hours"] for r in rows]
    print(f"blood_table: {len(rows)} rows, setting {a.setting} ({s['strains']:g} strains), {a.np} ranks per row; "
          f"predicted {sum(pred):.3g} core-hours in all; output {a.out}", flush=True)
    progress = Progress(sum(pred))
    results = []
    for i, row in enumerate(rows):
        progress.left = sum(pred[i + 1:])
        try:
            r = run_row(row, s, a, progress, seed=a.seed, g21=a.g21)
        except RowError as e:
            raise SystemExit(f"blood_table: {e}") from None
        if r["predicted_core_hours"] > 0 and r["segments"]:
            progress.ratio.append(r["core_hours"] / r["predicted_core_hours"])
        results.append(r)
        print(f"[{i + 1}/{len(rows)}] " + report(r), flush=True)
        write_csv(results, os.path.join(a.out, "table.csv"))
    if a.chart and results:
        chart(results, os.path.join(a.out, "table.png"))
    print(f"wrote {os.path.join(a.out, 'table.csv')}" + (" and table.png" if a.chart else ""))
    return results


if __name__ == "__main__":
    main()
