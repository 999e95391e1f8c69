#!/usr/bin/env python3
"""Fluid benchmark: fix bloodlb/fluid against LAMMPS's fix lb/fluid and the copy roofline.

For every case (grid x MPI ranks) this runs
  * fix bloodlb/fluid on a sheared (fix deform xy) triclinic box,
  * LAMMPS's own fix lb/fluid (LATBOLTZ, D3Q19) on the same grid in an orthogonal box (it
    cannot shear), with the same number of ranks,
  * build/copy_bandwidth with the same number of ranks,
and prints one line per case:
  bench <case>: mlups=<x> roofline_fraction=<y> speedup_vs_lb_fluid=<z>
and, for each reduced population precision (--precisions, fix bloodlb/fluid's `precision`
keyword), one more, measured side by side with the reference FP64 (the two runs alternate):
  bench <case>-<precision>: mlups=<x> speedup_vs_fp64=<y> bytes_per_update=<b> cpu_speedup_vs_fp64=<c>
(c: the ratio of loop time x CPU share, the time each run had its core; on a shared machine the
wall-clock ratio y also measures what the other processes did). With --baseline <lmp> (e.g. a
copy of main's build/lmp), that binary's FP64 run alternates with the others too, and
  bench <case>-baseline: mlups=<x> speedup_vs_baseline=<y> cpu_speedup_vs_baseline=<c>
compares this build's FP64 with it (before/after in the same run).
MLUPS = nodes * steps / loop time / 1e6, from LAMMPS's "Loop time of T on N procs for S steps"
line of the last (timed) run; a short run before it is warm-up. Each LAMMPS measurement is
repeated (--repeat) and the fastest counts, as this shared VM has shown 30% swings between
identical runs; the slowest is kept in the CSV to show the spread, and a case in which
another process took CPU from a LAMMPS run is flagged on stderr. roofline_fraction compares
with a bandwidth-bound D3Q19 step: 19 doubles read + 19 written = 304 bytes per node update
(152 in FP32, 76 in FP16; the CSV has the reduced precisions' roofline fractions too).
All numbers go to <build-dir>/bench/fluid.csv; inputs and logs to <build-dir>/bench/fluid_runs/.
"""

import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "python"))
import bloodlb  # noqa: E402  (the MPI environment, shared with the tests and examples)
BYTES_PER_VALUE = {"fp64": 8, "fp32": 4, "fp32x": 4, "fp16": 2}
BYTES_PER_NODE_UPDATE = 19 * BYTES_PER_VALUE["fp64"] * 2
# 2-rank cases on each processor grid: name_npP_AxBxC sets `processors A B C` (without it,
# LAMMPS picks the grid)
DEFAULT_CASES = ["64x64x64_np1", "64x64x64_np2_2x1x1", "64x64x64_np2_1x2x1", "64x64x64_np2_1x1x2",
                 "128x128x80_np1", "128x128x80_np2_2x1x1", "128x128x80_np2_1x2x1", "128x128x80_np2_1x1x2"]

# Timed work per run in node updates (steps = work / nodes), so both grids run for similar
# times: ~1-5 s for bloodlb/fluid at 20-100 MLUPS, a few seconds for lb/fluid at ~1-2 MLUPS.
WORK = {  # (bloodlb/fluid, lb/fluid), full and --quick
    False: (1.0e8, 5.0e6),
    True: (2.0e7, 1.5e6),
}
BLOODLB_WARMUP = 20
# lb/fluid first-touches its fnew array in its first step (~2x slower), so warm it up too.
LBFLUID_WARMUP = 1
SHEAR_ERATE = 0.0005
# fix deform flips the box once the tilt passes half the box (strain 0.5); stay below that.
MAX_STRAIN = 0.45

LOOP_RE = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps", re.M)
# LAMMPS's CPU time / wall time of the run loop: well below 100% means another process took
# the cores, and the case is flagged. (Whole-process times are no use here: MPI start-up
# sleeps for a good part of a second.)
CPU_RE = re.compile(r"^([\d.]+)% CPU use", re.M)
BUSY_CPU_PCT = 90.0
BW_RE = re.compile(r"^copy_bandwidth_GBs=(\S+) .*ranks=(\d+)", re.M)
CASE_RE = re.compile(r"^(\d+)x(\d+)x(\d+)_np(\d+)(?:_(\d+)x(\d+)x(\d+))?$")


class RunError(RuntimeError):
    pass


ATOMS_RE = re.compile(r"^Loop time of .* steps with (\d+) atoms", re.M)


def section_res(names):
    """Regexes of LAMMPS's timing breakdown lines (min and avg time) for the named sections."""
    return {name: re.compile(r"^" + name + r"\s*\|\s*([\d.eE+-]+)\s*\|\s*([\d.eE+-]+)\s*\|", re.M)
            for name in names}


def run_timed(args, ranks, inp, steps, log, rundir, sections, lmp=None):
    """Run input file `inp` (a Path in rundir) on `ranks` (with binary lmp, default args.lmp); the
    loop time of its last run, the average over ranks of each section in `sections` (from
    section_res), atom count and CPU use."""
    out = run_mpi(args, ranks, [str(lmp or args.lmp), "-in", inp.name, "-log", "none"], log, rundir)
    loops = LOOP_RE.findall(out)
    if not loops:
        raise RunError(f"no 'Loop time' line (log: {log})")
    t, nproc, s = loops[-1]
    if int(nproc) != ranks or int(s) != steps:
        raise RunError(f"last run was {s} steps on {nproc} procs, expected {steps} on {ranks}")
    sec = {}
    for name, rx in sections.items():
        m = rx.findall(out)
        sec[name] = float(m[-1][1]) if m else math.nan    # avg over ranks, last run
    atoms = ATOMS_RE.findall(out)
    cpu = CPU_RE.findall(out)
    return float(t), sec, int(atoms[-1]) if atoms else -1, float(cpu[-1]) if cpu else math.nan


def bloodlb_input(nx, ny, nz, steps, grid=None, precision="fp64"):
    # Grid spacing dx=1, so box lengths equal node counts. The tilt xy is logged at the ends
    # of both runs to show the box really was sheared.
    return f"""# fix bloodlb/fluid on a sheared periodic box (generated by bench/run_fluid.py)
units lj
atom_style atomic
boundary p p p
{processors_line(grid)}region box prism 0 {nx} 0 {ny} 0 {nz} 0 0 0
create_box 1 box
mass 1 1.0
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau 0.8 density 1.0 precision {precision}
fix sh all deform 1 xy erate {SHEAR_ERATE} remap v
thermo_style custom step xy
thermo 0
run {BLOODLB_WARMUP}
run {steps}
"""


def processors_line(grid):
    return f"processors {grid[0]} {grid[1]} {grid[2]}\n" if grid else ""


def lbfluid_input(nx, ny, nz, steps):
    # Same fluid as the bloodlb input: D3Q19, dx=dt=1, rho=1 and, with the standard
    # integrator (LBtype 1, the faster of the two), tau = 3*nu + 0.5 = 0.8 for nu = 0.1.
    # One heavy, motionless atom sits in the group so the particle-coupling path runs as in
    # real use; at rest in a fluid at rest it exerts no force. It is placed inside the first
    # rank's subdomain, away from processor boundaries, for any 1- or 2-way split.
    x, y, z = (0.25 * n + 0.3 for n in (nx, ny, nz))
    return f"""# LAMMPS fix lb/fluid reference on an orthogonal periodic box (generated by bench/run_fluid.py)
units lj
atom_style atomic
boundary p p p
region box block 0 {nx} 0 {ny} 0 {nz}
create_box 1 box
create_atoms 1 single {x:g} {y:g} {z:g}
mass 1 1.0e6
timestep 1.0
fix fl all lb/fluid 1 1 0.1 1.0 dx 1.0 dm 1.0 D3Q19
thermo 0
run {LBFLUID_WARMUP}
run {steps}
"""


def steps_for(work, nodes, lo, hi):
    s = work / nodes
    s = int(round(s / 10.0) * 10) if s >= 50 else int(round(s))
    return max(lo, min(hi, s))


def mpi_env():
    return bloodlb.mpi_env(oversubscribe=False, OMP_NUM_THREADS="1")


def run_mpi(args, ranks, cmd, log_path, cwd):
    # Ranks pinned to cores so repeated runs give comparable numbers.
    full = [args.mpirun, "--bind-to", "core", "-np", str(ranks)] + cmd
    try:
        p = bloodlb.launch(full, cwd=cwd, timeout=args.timeout, env=mpi_env())
        out = p.stdout
    except subprocess.TimeoutExpired as e:
        out = e.stdout or ""
        if isinstance(out, bytes):  # older Pythons hand back bytes here even in text mode
            out = out.decode(errors="replace")
        log_path.write_text(" ".join(full) + "\n" + out)
        raise RunError(f"timed out after {args.timeout} s (log: {log_path})")
    log_path.write_text(" ".join(full) + "\n" + out)
    if p.returncode != 0:
        err = next((l for l in out.splitlines() if "ERROR" in l), f"exit status {p.returncode}")
        raise RunError(f"{err.strip()} (log: {log_path})")
    return out


def run_lammps(args, ranks, variants, steps, rundir):
    """variants: (input text, stem) pairs, or (input text, stem, lmp binary), run in turn
    args.repeat times (A B A B ...: variants compared with each other see the same load). Per
    variant: the loop time of the last run, best and worst over the repeats, and the lowest CPU
    use (%) of its timed runs."""
    inps = []
    for v in variants:
        text, stem = v[0], v[1]
        inps.append(rundir / f"in.{stem}")
        inps[-1].write_text(text)
    times = [[] for _ in variants]
    cpu = [[] for _ in variants]
    cpu_times = [[] for _ in variants]
    for i in range(args.repeat):
        for v, (inp, var) in enumerate(zip(inps, variants)):
            stem = var[1]
            log = rundir / (f"{stem}.log" if args.repeat == 1 else f"{stem}.{i + 1}.log")
            t, _, _, c = run_timed(args, ranks, inp, steps, log, rundir, {}, var[2] if len(var) > 2 else None)
            times[v].append(t)
            if not math.isnan(c):
                cpu[v].append(c)
                cpu_times[v].append(t * c / 100.0)
    return [(min(t), max(t), min(c, default=math.nan), min(ct, default=math.nan))
            for t, c, ct in zip(times, cpu, cpu_times)]


def write_csv(path, rows, fields=None):
    """rows (dicts) to a CSV file; the columns are fields, or the first row's keys."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields or (list(rows[0]) if rows else ["case"]))
        w.writeheader()
        w.writerows(rows)


def copy_bandwidth(args, ranks, rundir):
    cmd = [str(args.copy_bandwidth)] + (["256", "5"] if args.quick else [])
    out = run_mpi(args, ranks, cmd, rundir / f"copy_bandwidth_np{ranks}.log", rundir)
    m = BW_RE.search(out)
    if not m or int(m.group(2)) != ranks:
        raise RunError(f"unexpected copy_bandwidth output: {out.strip()[:200]}")
    return float(m.group(1))


def has_bloodlb(lmp):
    try:
        p = bloodlb.launch([str(lmp), "-h"], timeout=60, env=mpi_env())
    except (OSError, subprocess.TimeoutExpired):
        return False
    return "bloodlb/fluid" in p.stdout


def other_running():
    # Runnable tasks right now (4th field of /proc/loadavg, which counts this process too);
    # the load average would still count our own previous runs.
    try:
        return int(Path("/proc/loadavg").read_text().split()[3].split("/")[0]) - 1
    except (OSError, ValueError, IndexError):
        return 0


def note(msg):
    print(msg, file=sys.stderr, flush=True)


def fmt(x, digits):
    return "nan" if x is None or math.isnan(x) else f"{x:.{digits}f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build-dir", type=Path, default=REPO / "build",
                    help="CMake build directory holding lmp and copy_bandwidth (default: %(default)s)")
    ap.add_argument("--lmp", type=Path, help="LAMMPS executable (default: <build-dir>/lmp)")
    ap.add_argument("--quick", action="store_true", help="several times fewer steps (smoke test)")
    ap.add_argument("--cases", default=",".join(DEFAULT_CASES),
                    help="comma-separated NXxNYxNZ_npN list (default: %(default)s)")
    ap.add_argument("--baseline", type=Path,
                    help="another lmp (e.g. main's) whose FP64 runs alternate with this build's: before/after")
    ap.add_argument("--precisions", default="fp32,fp32x,fp16",
                    help="comma-separated reduced precisions measured against fp64, or 'none' "
                         "(default: %(default)s)")
    ap.add_argument("--repeat", type=int,
                    help="LAMMPS runs per measurement, the fastest counts (default: 3, 1 with --quick)")
    ap.add_argument("--mpirun", default="mpirun", help="MPI launcher (default: %(default)s)")
    ap.add_argument("--timeout", type=float, default=900, help="seconds per run (default: %(default)s)")
    args = ap.parse_args()
    if args.repeat is None:
        args.repeat = 1 if args.quick else 3
    if args.repeat < 1:
        sys.exit("run_fluid: --repeat must be at least 1")
    precisions = [] if args.precisions == "none" else [p for p in args.precisions.split(",") if p]
    for p in precisions:
        if p not in BYTES_PER_VALUE or p == "fp64":
            sys.exit(f"run_fluid: bad precision '{p}' in --precisions, expected some of "
                     f"{','.join(k for k in BYTES_PER_VALUE if k != 'fp64')} or 'none'")

    bdir = args.build_dir.resolve()
    args.lmp = (args.lmp or bdir / "lmp").resolve()
    args.copy_bandwidth = bdir / "copy_bandwidth"
    for exe, target in ((args.lmp, "lmp"), (args.copy_bandwidth, "copy_bandwidth")):
        if not os.access(exe, os.X_OK):
            sys.exit(f"run_fluid: {exe} missing; build it with: cmake --build {bdir} --target {target}")

    cases = []
    for name in filter(None, (c.strip() for c in args.cases.split(","))):
        m = CASE_RE.match(name)
        if not m:
            sys.exit(f"run_fluid: bad case '{name}', expected e.g. 64x64x64_np2")
        g = m.groups()
        grid = tuple(int(v) for v in g[4:]) if g[4] else None
        if grid and grid[0] * grid[1] * grid[2] != int(g[3]):
            sys.exit(f"run_fluid: case '{name}': the grid {'x'.join(g[4:])} does not have {g[3]} ranks")
        cases.append((name,) + tuple(int(v) for v in g[:4]) + (grid,))

    cores = os.cpu_count() or 1
    if any(c[4] > cores for c in cases):
        note(f"run_fluid: warning: more ranks than the {cores} cores; --bind-to core will fail or oversubscribe")
    busy = other_running()
    if busy:
        note(f"run_fluid: warning: {busy} other runnable process(es) now; numbers may be noisy")

    rundir = bdir / "bench" / "fluid_runs"
    shutil.rmtree(rundir, ignore_errors=True)    # no stale logs from an earlier benchmark
    rundir.mkdir(parents=True)
    # Run a private copy, so a rebuild of lmp during the benchmark can neither crash a run
    # (a half-written binary) nor mix two builds' numbers in one table.
    snapshot = rundir / "lmp"
    shutil.copy2(args.lmp, snapshot)
    lmp_built, args.lmp = args.lmp, snapshot
    baseline = None
    if args.baseline:
        if not os.access(args.baseline, os.X_OK):
            sys.exit(f"run_fluid: --baseline {args.baseline} is not an executable")
        baseline = rundir / "lmp_baseline"
        shutil.copy2(args.baseline, baseline)

    bloodlb_ok = has_bloodlb(args.lmp)
    if not bloodlb_ok:
        note(f"run_fluid: warning: {lmp_built} has no fix bloodlb/fluid; running lb/fluid and bandwidth only")
    work_ours, work_lb = WORK[args.quick]
    max_steps = int(MAX_STRAIN / SHEAR_ERATE) - BLOODLB_WARMUP
    rows, failed = [], not bloodlb_ok

    def timed(name, what, fn, fallback):
        # A failed run costs its case a number (nan) but not the rest of the benchmark.
        nonlocal failed
        note(f"run_fluid: {name}: {what}")
        try:
            return fn()
        except RunError as e:
            note(f"run_fluid: {name}: {what} failed: {e}")
            failed = True
            return fallback

    lb_done = {}    # lb/fluid does not depend on our processor grid: once per size and rank count
    for name, nx, ny, nz, ranks, grid in cases:
        nodes = nx * ny * nz
        steps = steps_for(work_ours, nodes, 10, max_steps)
        lb_steps = steps_for(work_lb, nodes, 2, 200)

        # Bandwidth first, so it is measured right before the run it normalises: on this
        # shared VM the 2-rank copy bandwidth has been seen to drift between 14 and 25 GB/s.
        bw = timed(name, "copy_bandwidth", lambda: copy_bandwidth(args, ranks, rundir), math.nan)
        nan3 = (math.nan, math.nan, math.nan, math.nan)
        precs = ["fp64"] + precisions
        nvar = len(precs) + (1 if baseline else 0)
        ours = [nan3] * nvar
        if bloodlb_ok:
            variants = [(bloodlb_input(nx, ny, nz, steps, grid, p), f"{name}.bloodlb" + ("" if p == "fp64" else f"-{p}"))
                        for p in precs]
            if baseline:
                variants.append((bloodlb_input(nx, ny, nz, steps, grid, "fp64"), f"{name}.baseline", baseline))
            ours = timed(name, f"bloodlb/fluid {'/'.join(precs)}{' + baseline' if baseline else ''}, "
                               f"{steps} steps x {args.repeat}",
                         lambda: run_lammps(args, ranks, variants, steps, rundir), [nan3] * nvar)
        t, t_worst, cpu, t_cpu = ours[0]
        key = (nx, ny, nz, ranks)
        if key not in lb_done:
            lb_done[key] = timed(name, f"lb/fluid, {lb_steps} steps x {args.repeat}",
                                 lambda: run_lammps(args, ranks, [(lbfluid_input(nx, ny, nz, lb_steps),
                                                                   f"{name}.lb_fluid")], lb_steps, rundir)[0],
                                 nan3)
        lb_t, lb_t_worst, lb_cpu, _ = lb_done[key]
        min_cpu = min((c for c in [o[2] for o in ours] + [lb_cpu] if not math.isnan(c)), default=math.nan)
        if min_cpu < BUSY_CPU_PCT:
            note(f"run_fluid: {name}: warning: a LAMMPS run got only {min_cpu:.0f}% CPU; another "
                 "process competed for the cores, so this case's numbers are unreliable")

        mlups = nodes * steps / t / 1e6
        lb_mlups = nodes * lb_steps / lb_t / 1e6
        roof = mlups * 1e6 * BYTES_PER_NODE_UPDATE / (bw * 1e9)
        speedup = mlups / lb_mlups
        print(f"bench {name}: mlups={fmt(mlups, 2)} roofline_fraction={fmt(roof, 3)} "
              f"speedup_vs_lb_fluid={fmt(speedup, 1)}", flush=True)
        # On a shared machine a run's wall time includes the time other processes had its core:
        # the loop time times the CPU share is the time it ran, and the ratio of those is the
        # speed-up by CPU time (still subject to memory contention)
        reduced = {"cpu_mlups": fmt(nodes * steps / t_cpu / 1e6, 3)}
        if baseline:
            tb, tb_worst, _, tb_cpu = ours[len(precs)]
            mb = nodes * steps / tb / 1e6
            print(f"bench {name}-baseline: mlups={fmt(mb, 2)} speedup_vs_baseline={fmt(mlups / mb, 2)} "
                  f"cpu_speedup_vs_baseline={fmt(tb_cpu / t_cpu, 2)}", flush=True)
            reduced.update({"baseline_loop_time_s": fmt(tb, 6), "baseline_loop_time_worst_s": fmt(tb_worst, 6),
                            "baseline_mlups": fmt(mb, 3), "speedup_vs_baseline": fmt(mlups / mb, 3),
                            "cpu_speedup_vs_baseline": fmt(tb_cpu / t_cpu, 3)})
        for p, (tp, tp_worst, _, tp_cpu) in zip(precs[1:], ours[1:len(precs)]):
            b = 19 * 2 * BYTES_PER_VALUE[p]
            mp = nodes * steps / tp / 1e6
            print(f"bench {name}-{p}: mlups={fmt(mp, 2)} speedup_vs_fp64={fmt(mp / mlups, 2)} "
                  f"bytes_per_update={b} cpu_speedup_vs_fp64={fmt(t_cpu / tp_cpu, 2)}", flush=True)
            reduced.update({f"{p}_loop_time_s": fmt(tp, 6), f"{p}_loop_time_worst_s": fmt(tp_worst, 6),
                            f"{p}_mlups": fmt(mp, 3), f"{p}_speedup_vs_fp64": fmt(mp / mlups, 3),
                            f"{p}_bytes_per_update": b, f"{p}_cpu_mlups": fmt(nodes * steps / tp_cpu / 1e6, 3),
                            f"{p}_cpu_speedup_vs_fp64": fmt(t_cpu / tp_cpu, 3),
                            f"{p}_roofline_fraction": fmt(mp * 1e6 * b / (bw * 1e9), 4)})
        rows.append({
            "case": name, "nx": nx, "ny": ny, "nz": nz, "nodes": nodes, "ranks": ranks,
            "grid": "x".join(map(str, grid)) if grid else "",
            "repeats": args.repeat,
            "steps": steps if bloodlb_ok else "", "loop_time_s": fmt(t, 6),
            "loop_time_worst_s": fmt(t_worst, 6), "mlups": fmt(mlups, 3),
            "lb_fluid_steps": lb_steps, "lb_fluid_loop_time_s": fmt(lb_t, 6),
            "lb_fluid_loop_time_worst_s": fmt(lb_t_worst, 6),
            "lb_fluid_mlups": fmt(lb_mlups, 4), "copy_bandwidth_GBs": fmt(bw, 3),
            "roofline_fraction": fmt(roof, 4), "speedup_vs_lb_fluid": fmt(speedup, 2),
            "min_cpu_use_pct": fmt(min_cpu, 1),
            **reduced,
        })

    csv_path = bdir / "bench" / "fluid.csv"
    write_csv(csv_path, rows)
    print(f"results: {csv_path} (inputs and logs in {rundir})")
    print("reproduce: make bench  (or: python3 bench/run_fluid.py --build-dir build [--quick])")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
