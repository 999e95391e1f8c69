#!/usr/bin/env python3
"""Cells benchmark: what red blood cells cost on top of fix bloodlb/fluid, in the paper's box.

The scene is the paper's phi = 0.4 box: 128 x 128 x 80 nodes at dx = 1/3 um (1.31M nodes, units
micro, plasma 1.2 cP), and 208 biconcave cells of 613 spread vertices (rbc_mesh --mesh spread
--nv 613: 127,504 vertices, haematocrit 208 V_cell / V_box = 0.40). No packer is used: the cells
sit at rest shape on a regular 5 x 5 x 9 lattice of slots (disc axes along z, 225 slots, the
first 208 filled), which at this volume fraction leaves gaps of 0.40 um (1.2 dx) between the
stacked discs, so the contact fix's candidate lists are full from the first step (no pair is
within range at step 0). The discs are placed with rotate 0 0 0 1: without it create_atoms turns
each molecule at random with the seed plus the rank that creates it, a different scene (other
contacts, vertices inside other cells) on every processor grid. The box is sheared
(fix deform xy erate, remap v) as in production, and as fast per step as examples/blood_shear
(its vertices move up to gdot Ly dt / 2 = EDGE_STEP um a step, the fluid starts from the Couette
profile) with the same neighbor skin, so LAMMPS re-neighbours every few steps in the timed window
as it does there; the timed run's re-neighbourings (and the contact fix's list builds) go to
the CSV.

Variants, each timed in its own LAMMPS run by its "Loop time" line (the last, timed run; a short
run before it is warm-up), round robin over --repeat rounds:
  fluid      fix bloodlb/fluid alone (no atoms)
  ibm        + the cells, moved by fix bloodlb/ibm with zero bond/angle/dihedral styles (the
             coupling, plus LAMMPS's per-atom work: topology neighbour lists, ghosts, migration)
  membrane   + bond wlc/pow, angle bloodlb/area, dihedral bloodlb/bending, fix bloodlb/cell
  full       + fix bloodlb/contact
  contrast   + fix bloodlb/contrast lambda 5 (the inside/outside indicator every step and the
             fluid's per-node relaxation time inside the cells), as in examples/blood_shear
Per case (ranks) it prints
  bench cells-<case>: ns_per_vertex_step=<x> vertex_to_node_ratio=<y> step_ratio_to_fluid=<z>
for the full scene, with x = (T_full - T_fluid) / (vertices * steps), y = x / t_node
(t_node = T_fluid / (nodes * steps): one vertex costs as much as y fluid nodes; the issue's goal
is y <= 10) and z = T_full / T_fluid, and the same line per part (cells-<case>-<part>, part =
coupling, membrane, contact, indicator: the difference between consecutive variants; membrane
splits further into the styles, LAMMPS's Bond timer of the membrane run, and fix bloodlb/cell,
the rest), and cells-<case>-all for everything but the fluid with the indicator (contrast less
fluid; the first line stays the full variant's, as in earlier rounds).
Per variant the fastest of the repeats counts; the slowest is in the CSV to show the noise.
LAMMPS's timer breakdown (Bond, Neigh, Comm, Modify) of every run goes to the CSV as well.
With --baseline <lmp> every run is made with that binary too, right before the same run with
this one (A B A B ..., so both see the same load), and reported as case <case>_baseline; the
split CSV then has both, each with CPU times (loop time x LAMMPS's CPU share) beside the wall
times. The full variant prints its number of contacts and their energy at the end.
With --fused this binary's membrane and full runs use fix bloodlb/cell fused yes (the local area
term of angle bloodlb/area in the fix's pass over the triangles; the baseline's inputs stay
without it), and --styles adds the term "fused" (that angle style and fix together, Modify less
the no-term run's, against the sum of the angle and cell terms).
With --styles it measures instead each membrane force alone, without the fluid: the first
--styles-cells cells of the same lattice, moved by fix nve (dt 1e-4, no list rebuilds), one
variant per term (bond wlc/pow, angle bloodlb/area, dihedral bloodlb/bending, fix bloodlb/cell;
the others zero styles), timed by LAMMPS's timer full breakdown: the Bond section for a style,
the Modify section less that of the variant with no term for the fix. It prints
  bench cells-style-<term>: ns_per_vertex_step=<wall> cpu_ns_per_vertex_step=<wall x %CPU>
(%CPU of the section: on a shared machine the CPU time is the steadier number) and writes
<build-dir>/bench/cells_styles.csv.
Numbers to <build-dir>/bench/cells.csv (one row per case and variant) and
<build-dir>/bench/cells_split.csv (the cost split per case); inputs and logs to
<build-dir>/bench/cells_runs/.
"""

import argparse
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import run_fluid as rf  # noqa: E402  (same MPI runner, parsers and conventions)

NX, NY, NZ = 128, 128, 80
DX = 1.0 / 3.0
NCELL = 208
NV = 613
SLOTS = (5, 5, 9)            # cell lattice in x, y, z
DT = 0.0154321               # tau = 0.5 + 3 nu dt / dx^2 ~ 1 for plasma
ETA = 1.2
# vertices at the box edge move EDGE_STEP um a step, as in examples/blood_shear (gdot Ly dt / 2)
EDGE_STEP = 0.02
ERATE = 2.0 * EDGE_STEP / (NY * DX * DT)
SKIN = 0.5                   # examples/blood_shear's neighbor skin
# the healthy cell (potentials/rbc_healthy.micro; unittest/membrane/mbtest.py HEALTHY)
MEMBRANE = dict(mu0=6.3e-3, temp=310.0, x0=0.4545, m=2.0, kd=6.3e-3, kc=2.4e-4, ka=0.3087, kv=0.315)
CONTACT = "strength 1.0e-3"
GHOST = 2.5                  # > contact range + lmax + skin, and any bond/angle/dihedral span
STEPS = {False: 40, True: 10}
WARMUP = 5
VARIANTS = ("fluid", "ibm", "membrane", "full", "contrast")
LAMBDA = 5.0                 # the paper's viscosity ratio (examples/blood_shear)
DEFAULT_RANKS = (1, 2)

SECTION_RE = rf.section_res(("Bond", "Neigh", "Comm", "Modify", "Other"))
# timer full: min, avg, max, %varavg, %CPU
FULL_RE = {name: re.compile(r"^" + name + r"\s*\|\s*[\d.eE+-]+\s*\|\s*([\d.eE+-]+)\s*\|\s*[\d.eE+-]+\s*\|"
                            r"\s*[\d.]+\s*\|\s*([\d.]+)\s*\|", re.M)
           for name in ("Bond", "Modify")}
STYLE_TERMS = ("none", "bond", "angle", "dihedral", "cell")
FUSED_TERM = "fused"    # --fused: angle bloodlb/area + fix bloodlb/cell fused yes (the two in one pass)
STYLE_STEPS = {False: 100, True: 20}


def mesh_extent(mol):
    """Half-extents of the molecule's coordinates about their mean (the disc's radius and
    half-thickness)."""
    xs, sec = [], None
    for line in open(mol):
        w = line.split()
        if not w:
            continue
        if w[0] in ("Coords", "Types", "Bonds", "Angles", "Dihedrals", "Molecules", "Masses"):
            sec = w[0]
            continue
        if sec == "Coords" and len(w) >= 4:
            xs.append([float(v) for v in w[1:4]])
    lo = [min(p[d] for p in xs) for d in range(3)]
    hi = [max(p[d] for p in xs) for d in range(3)]
    return [(h - l) / 2 for l, h in zip(lo, hi)], len(xs)


def cells_input(variant, steps, ranks, mol, slots, fused=False):
    L = (NX * DX, NY * DX, NZ * DX)
    lines = [f"# fix bloodlb cells benchmark: {variant} (generated by bench/run_cells.py)",
             "units micro", "atom_style bloodlb/membrane", "boundary p p p",
             "processors 1 * *", "newton on on",
             f"region box prism 0 {L[0]!r} 0 {L[1]!r} 0 {L[2]!r} 0 0 0",
             "create_box 1 box bond/types 1 angle/types 1 dihedral/types 1 extra/bond/per/atom 10 "
             "extra/angle/per/atom 10 extra/dihedral/per/atom 24 extra/special/per/atom 60",
             "mass 1 1.0", f"timestep {DT}", f"comm_modify cutoff {GHOST}",
             # without a pair style LAMMPS would bin the whole box as one (bins = 1 1 1) and
             # every build of a full list (the contact fix's before it binned its own atoms)
             # would be quadratic in the atoms; kept so that older binaries run the same input
             f"neighbor {SKIN} bin", "neigh_modify every 1 delay 0 check yes binsize 1.0"]
    if variant != "fluid":
        lines.append(f"molecule rbc {mol}")
        lines += [f"create_atoms 0 single {x!r} {y!r} {z!r} mol rbc 4321 rotate 0 0 0 1 remap yes units box"
                  for x, y, z in slots]
        p = MEMBRANE
        if variant == "ibm":
            lines += ["bond_style zero", "bond_coeff *", "angle_style zero", "angle_coeff *",
                      "dihedral_style zero", "dihedral_coeff *"]
        else:
            lines += ["bond_style wlc/pow",
                      f"bond_coeff 1 mu0 {p['mu0']} temp {p['temp']} x0 {p['x0']} m {p['m']}",
                      "angle_style bloodlb/area", f"angle_coeff 1 kd {p['kd']}",
                      "dihedral_style bloodlb/bending", f"dihedral_coeff 1 kc {p['kc']}",
                      f"fix cell all bloodlb/cell ka {p['ka']} kv {p['kv']}" + (" fused yes" if fused else "")]
    lines.append(f"fix fl all bloodlb/fluid dx {DX!r} viscosity {ETA} density 1.0 init couette")
    if variant != "fluid":
        lines.append("fix ibm all bloodlb/ibm fluid fl")
    if variant in ("full", "contrast"):
        lines.append(f"fix touch all bloodlb/contact {CONTACT}")
    if variant == "contrast":
        lines.append(f"fix inner all bloodlb/contrast fluid fl lambda {LAMBDA}")
    lines += [f"fix sh all deform 1 xy erate {ERATE} remap v",
              "thermo_style custom step atoms xy", "thermo 0",
              f"run {WARMUP}", f"run {steps}"]
    if variant == "full":    # the contacts and its list builds since the timed run's setup
        lines.append('print "contact: $(f_touch[1]) contacts, energy $(f_touch), lists made $(f_touch[4])"')
    lines.append("")
    return "\n".join(lines)


def styles_input(term, steps, mol, slots):
    """The membrane alone: one term on (none: all zero), fix nve with a tiny step."""
    L = (NX * DX, NY * DX, NZ * DX)
    p = MEMBRANE
    lines = [f"# membrane term alone: {term} (generated by bench/run_cells.py --styles)",
             "units micro", "atom_style bloodlb/membrane", "boundary p p p", "newton on on",
             f"region box prism 0 {L[0]!r} 0 {L[1]!r} 0 {L[2]!r} 0 0 0",
             "create_box 1 box bond/types 1 angle/types 1 dihedral/types 1 extra/bond/per/atom 10 "
             "extra/angle/per/atom 10 extra/dihedral/per/atom 24 extra/special/per/atom 60",
             "mass 1 1.0", f"comm_modify cutoff {GHOST}",
             "neighbor 0.3 bin", "neigh_modify every 1 delay 0 check yes binsize 1.0",
             f"molecule rbc {mol}"]
    lines += [f"create_atoms 0 single {x!r} {y!r} {z!r} mol rbc 4321 rotate 0 0 0 1 remap yes units box"
              for x, y, z in slots]
    lines += (["bond_style wlc/pow", f"bond_coeff 1 mu0 {p['mu0']} temp {p['temp']} x0 {p['x0']} m {p['m']}"]
              if term == "bond" else ["bond_style zero", "bond_coeff *"])
    lines += (["angle_style bloodlb/area", f"angle_coeff 1 kd {p['kd']}"]
              if term in ("angle", FUSED_TERM) else ["angle_style zero", "angle_coeff *"])
    lines += (["dihedral_style bloodlb/bending", f"dihedral_coeff 1 kc {p['kc']}"]
              if term == "dihedral" else ["dihedral_style zero", "dihedral_coeff *"])
    if term == "cell":
        lines.append(f"fix cell all bloodlb/cell ka {p['ka']} kv {p['kv']}")
    if term == FUSED_TERM:
        lines.append(f"fix cell all bloodlb/cell ka {p['ka']} kv {p['kv']} fused yes")
    lines += ["fix nve all nve", "timestep 1.0e-4", "thermo_style custom step atoms", "thermo 0",
              "timer full", f"run {WARMUP}", f"run {steps}", ""]
    return "\n".join(lines)


def run_styles(args, rundir, mol, slots, verts, bdir):
    steps = STYLE_STEPS[args.quick]
    inputs = {}
    terms = STYLE_TERMS + ((FUSED_TERM,) if args.fused else ())
    for t in terms:
        inputs[t] = rundir / f"in.style_{t}"
        inputs[t].write_text(styles_input(t, steps, mol.name, slots))
    res = {t: [] for t in terms}
    for r in range(args.repeat):
        for t in terms:
            log = rundir / f"log.style_{t}.{r}"
            out = rf.run_mpi(args, 1, [str(args.lmp), "-in", inputs[t].name, "-log", "none"], log, rundir)
            sec = {}
            for name, rx in FULL_RE.items():
                m = rx.findall(out)
                if not m:
                    sys.exit(f"run_cells: no '{name}' timer line (log: {log})")
                sec[name] = (float(m[-1][0]), float(m[-1][1]) / 100.0)    # wall, CPU share
            res[t].append(sec)
    rows = []
    for t in terms[1:]:
        sect = "Modify" if t in ("cell", FUSED_TERM) else "Bond"

        def cost(sec, none):
            wall, share = sec[sect]
            if sect == "Modify":    # less fix nve's
                return wall - none["Modify"][0], wall * share - none["Modify"][0] * none["Modify"][1]
            return wall, wall * share
        # per repeat, against the same round's no-term run; the fastest round counts
        costs = [cost(res[t][r], res["none"][r]) for r in range(args.repeat)]
        wall, cpu = min(costs)
        n = verts * steps
        print(f"bench cells-style-{t}: ns_per_vertex_step={1e9 * wall / n:.1f} "
              f"cpu_ns_per_vertex_step={1e9 * cpu / n:.1f}", flush=True)
        rows.append(dict(term=t, vertices=verts, steps=steps, ns_per_vertex_step=1e9 * wall / n,
                         cpu_ns_per_vertex_step=1e9 * cpu / n,
                         ns_max=1e9 * max(c[0] for c in costs) / n,
                         cpu_ns_max=1e9 * max(c[1] for c in costs) / n))
    out = bdir / "bench" / f"{args.out}_styles.csv"
    rf.write_csv(out, rows)
    rf.note(f"run_cells: wrote {out}")


def slot_centres(half):
    """SLOTS lattice of cell centres in the box, the first NCELL; fails if the discs would overlap."""
    L = (NX * DX, NY * DX, NZ * DX)
    sp = [L[d] / SLOTS[d] for d in range(3)]
    for d in range(3):
        if 2 * half[d] >= sp[d]:
            sys.exit(f"run_cells: cells ({2 * half[d]:.3f} um along axis {d}) do not fit the "
                     f"slot spacing {sp[d]:.3f} um")
    out = [((i + 0.5) * sp[0], (j + 0.5) * sp[1], (k + 0.5) * sp[2])
           for k in range(SLOTS[2]) for j in range(SLOTS[1]) for i in range(SLOTS[0])]
    return out[:NCELL], [sp[d] - 2 * half[d] for d in range(3)]


REBUILD_RE = re.compile(r"^Neighbor list builds = (\d+)", re.M)
LISTS_RE = re.compile(r"^contact: .* lists made (\S+)", re.M)


def run_once(args, ranks, inp, steps, log, rundir):
    """run_timed's (loop, sections, atoms, cpu), the sections with the timed run's LAMMPS
    re-neighbourings ("reneigh") and the contact fix's list builds ("lists", nan without)."""
    res = rf.run_timed(args, ranks, inp, steps, log, rundir, SECTION_RE)
    text = Path(log).read_text() if Path(log).exists() else ""
    builds = REBUILD_RE.findall(text)
    lists = LISTS_RE.findall(text)
    res[1]["reneigh"] = int(builds[-1]) if builds else -1
    res[1]["lists"] = float(lists[-1]) if lists else math.nan
    return res


def report(case, ranks, steps, verts, nodes, res, rows, split):
    """Lines and CSV rows of one case from its runs res[variant] = [(loop, sections, atoms, cpu)]."""
    best = {v: min(res[v], key=lambda x: x[0]) for v in VARIANTS}
    T = {v: best[v][0] for v in VARIANTS}
    # CPU time: loop time x LAMMPS's CPU share, the fastest of the repeats
    C = {v: min(x[0] * x[3] / 100.0 for x in res[v]) for v in VARIANTS}
    for v in VARIANTS:
        ts = [x[0] for x in res[v]]
        t, sec, atoms, cpu = best[v]
        rows.append(dict(case=case, ranks=ranks, variant=v, steps=steps, atoms=atoms,
                         loop_s_min=t, loop_s_max=max(ts), ms_per_step=1e3 * t / steps,
                         bond_s=sec["Bond"], neigh_s=sec["Neigh"], comm_s=sec["Comm"],
                         modify_s=sec["Modify"], other_s=sec["Other"], cpu_pct=cpu, cpu_s_min=C[v],
                         reneighbourings=sec["reneigh"], contact_lists_made=sec["lists"]))
    t_node = T["fluid"] / (nodes * steps)

    def line(name, dt, ratio=None):
        x = dt / (verts * steps)
        tail = f" step_ratio_to_fluid={ratio:.3f}" if ratio is not None else ""
        print(f"bench cells-{name}: ns_per_vertex_step={1e9 * x:.1f} "
              f"vertex_to_node_ratio={x / t_node:.2f}{tail}", flush=True)

    line(case, T["full"] - T["fluid"], T["full"] / T["fluid"])
    styles = best["membrane"][1]["Bond"]
    parts = {"coupling": T["ibm"] - T["fluid"], "membrane": T["membrane"] - T["ibm"],
             "membrane_styles": styles, "membrane_cellfix": T["membrane"] - T["ibm"] - styles,
             "contact": T["full"] - T["membrane"], "indicator": T["contrast"] - T["full"],
             "all": T["contrast"] - T["fluid"]}
    for name, dt in parts.items():
        line(f"{case}-{name}", dt)
    full_sec = best["full"][1]
    # noise: the spread of the repeats of the whole scene and of the fluid alone
    spread = {v: (max(x[0] for x in res[v]) / T[v] - 1) for v in VARIANTS}
    c_node = C["fluid"] / (nodes * steps)
    split.append(dict(case=case, ranks=ranks, steps=steps, vertices=verts, nodes=nodes,
                      ns_per_node_step=1e9 * t_node,
                      fluid_ms=1e3 * T["fluid"] / steps,
                      coupling_ms=1e3 * parts["coupling"] / steps,
                      membrane_styles_ms=1e3 * styles / steps,
                      membrane_cellfix_ms=1e3 * parts["membrane_cellfix"] / steps,
                      contact_ms=1e3 * parts["contact"] / steps,
                      indicator_ms=1e3 * parts["indicator"] / steps,
                      comm_ms_in_full=1e3 * full_sec["Comm"] / steps,
                      neigh_ms_in_full=1e3 * full_sec["Neigh"] / steps,
                      reneighbourings_in_full=full_sec["reneigh"], contact_lists_made=full_sec["lists"],
                      full_ms=1e3 * T["full"] / steps,
                      step_ratio_to_fluid=T["full"] / T["fluid"],
                      cpu_ns_per_node_step=1e9 * c_node,
                      cpu_coupling_ms=1e3 * (C["ibm"] - C["fluid"]) / steps,
                      cpu_membrane_ms=1e3 * (C["membrane"] - C["ibm"]) / steps,
                      cpu_contact_ms=1e3 * (C["full"] - C["membrane"]) / steps,
                      cpu_indicator_ms=1e3 * (C["contrast"] - C["full"]) / steps,
                      cpu_all_vertex_to_node_ratio=(C["contrast"] - C["fluid"]) / verts / (C["fluid"] / nodes),
                      cpu_vertex_to_node_ratio=(C["full"] - C["fluid"]) / verts / (C["fluid"] / nodes),
                      cpu_contact_node_eq_per_vertex=(C["full"] - C["membrane"]) / verts / (C["fluid"] / nodes),
                      repeat_spread_fluid=spread["fluid"], repeat_spread_full=spread["full"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build-dir", type=Path, default=rf.REPO / "build",
                    help="CMake build directory holding lmp and rbc_mesh (default: %(default)s)")
    ap.add_argument("--lmp", type=Path, help="LAMMPS executable (default: <build-dir>/lmp)")
    ap.add_argument("--rbc-mesh", type=Path, help="the mesh tool (default: <build-dir>/rbc_mesh)")
    ap.add_argument("--quick", action="store_true", help="fewer steps (smoke test)")
    ap.add_argument("--ranks", default=",".join(map(str, DEFAULT_RANKS)),
                    help="comma-separated MPI rank counts (default: %(default)s)")
    ap.add_argument("--repeat", type=int,
                    help="LAMMPS runs per variant, the fastest counts (default: 2, 1 with --quick)")
    ap.add_argument("--mpirun", default="mpirun", help="MPI launcher (default: %(default)s)")
    ap.add_argument("--timeout", type=float, default=900, help="seconds per run (default: %(default)s)")
    ap.add_argument("--styles", action="store_true",
                    help="each membrane force alone, without the fluid, on --styles-cells cells")
    ap.add_argument("--styles-cells", type=int, default=50,
                    help="cells of the lattice for --styles (default: %(default)s)")
    ap.add_argument("--fused", action="store_true",
                    help="this binary's membrane runs with fix bloodlb/cell fused yes (the local area term in the "
                         "fix's triangle pass; not the baseline's), and --styles times that pair as term 'fused'")
    ap.add_argument("--out", default="cells", help="name of the CSVs and run directory (default: %(default)s)")
    ap.add_argument("--baseline", type=Path,
                    help="another LAMMPS executable (e.g. a copy of main's build/lmp) run before each run of "
                         "this one, reported as case <case>_baseline")
    args = ap.parse_args()
    if args.repeat is None:
        args.repeat = 1 if args.quick else 2
    if args.repeat < 1:
        sys.exit("run_cells: --repeat must be at least 1")
    try:
        ranks_list = [int(r) for r in args.ranks.split(",") if r.strip()]
    except ValueError:
        sys.exit(f"run_cells: --ranks expects comma-separated integers, got '{args.ranks}'")
    if not ranks_list or any(r < 1 for r in ranks_list):
        sys.exit(f"run_cells: --ranks expects positive rank counts, got '{args.ranks}'")
    bdir = args.build_dir.resolve()
    args.lmp = (args.lmp or bdir / "lmp").resolve()
    tool = (args.rbc_mesh or bdir / "rbc_mesh").resolve()
    binaries = [("", args.lmp)]
    if args.baseline:
        binaries.insert(0, ("_baseline", args.baseline.resolve()))
    for exe in [b for _, b in binaries] + [tool]:
        if not os.access(exe, os.X_OK):
            sys.exit(f"run_cells: {exe} missing; build it with: make build")
    steps = STEPS[args.quick]

    rundir = bdir / "bench" / (f"{args.out}_styles_runs" if args.styles else f"{args.out}_runs")
    shutil.rmtree(rundir, ignore_errors=True)
    rundir.mkdir(parents=True)
    # the spread mesh takes a while to anneal: made once per build directory
    cached = bdir / "bench" / f"rbc{NV}_spread.mol"
    if not cached.exists():
        subprocess.run([str(tool), "--mesh", "spread", "--nv", str(NV), "--out", str(cached)],
                       check=True, stdout=subprocess.PIPE)
    mol = rundir / f"rbc{NV}.mol"
    shutil.copy(cached, mol)
    half, nv = mesh_extent(mol)
    if nv != NV:
        sys.exit(f"run_cells: the mesh has {nv} vertices, expected {NV}")
    slots, gaps = slot_centres(half)
    if args.styles:
        if not 1 <= args.styles_cells <= NCELL:
            sys.exit(f"run_cells: --styles-cells expects 1 to {NCELL}, got {args.styles_cells}")
        run_styles(args, rundir, mol, slots[:args.styles_cells], args.styles_cells * NV, bdir)
        return
    nodes, verts = NX * NY * NZ, NCELL * NV
    rf.note(f"run_cells: {NCELL} cells x {NV} vertices = {verts} in {NX}x{NY}x{NZ} = {nodes} nodes "
            f"(vertices/nodes {verts / nodes:.4f}); cell {2 * half[0]:.3f} x {2 * half[1]:.3f} x "
            f"{2 * half[2]:.3f} um, gaps between slots {gaps[0]:.3f} {gaps[1]:.3f} {gaps[2]:.3f} um; "
            f"{steps} timed steps")
    busy = rf.other_running()
    if busy:
        rf.note(f"run_cells: warning: {busy} other runnable process(es) now; numbers may be noisy")

    rows, split = [], []
    for ranks in ranks_list:
        inputs = {}
        for v in VARIANTS:
            inp = rundir / f"in.np{ranks}_{v}"
            inp.write_text(cells_input(v, steps, ranks, mol.name, slots, fused=args.fused))
            inputs[v] = inp
            if args.baseline:    # the baseline binary may not know this binary's keywords
                base = rundir / f"in.np{ranks}_{v}_baseline"
                base.write_text(cells_input(v, steps, ranks, mol.name, slots))
                inputs[(v, "_baseline")] = base
        res = {(b, v): [] for b, _ in binaries for v in VARIANTS}
        for r in range(args.repeat):
            for v in VARIANTS:
                for b, exe in binaries:    # baseline first, then this binary: same load
                    case = f"np{ranks}{b}"
                    log = rundir / f"log.{case}_{v}.{r}"
                    args.lmp = exe
                    try:
                        res[(b, v)].append(run_once(args, ranks, inputs.get((v, b), inputs[v]), steps, log, rundir))
                    except rf.RunError as e:
                        sys.exit(f"run_cells: {case} {v}: {e}")
                    t, sec, atoms, cpu = res[(b, v)][-1]
                    if cpu < rf.BUSY_CPU_PCT:
                        rf.note(f"run_cells: {case} {v} run {r}: {cpu:.0f}% CPU (busy machine)")
        for b, _ in binaries:
            report(f"np{ranks}{b}", ranks, steps, verts, nodes, {v: res[(b, v)] for v in VARIANTS}, rows, split)

    out = bdir / "bench" / f"{args.out}.csv"
    rf.write_csv(out, rows)
    out2 = bdir / "bench" / f"{args.out}_split.csv"
    rf.write_csv(out2, split)
    rf.note(f"run_cells: wrote {out} and {out2}")


if __name__ == "__main__":
    main()
