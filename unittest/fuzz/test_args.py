"""Fuzz the argument lists of every user-facing style of the package and of the mesh tool.

From one valid argument list per style (each first run as a control: it must pass) the driver
generates bad ones: every value replaced by NaN, inf, 1e400, trailing text, a word, and by zero
or a negative number where those are out of range; integers given as 1.5, 2x, 1e3 or beyond
INT_MAX; every keyword without its value(s), at the end or in the middle; required keywords
left out; keywords given twice; an unknown keyword; a dangling value. Each case must stop with
a non-zero exit, no signal, no hang (timeout), exactly one ERROR line that names the argument
(its keyword, the bad text or its position) and no NaN anywhere else in the output. Every
twentieth case also runs on 2 ranks. Cases run in parallel, six at a time."""
import concurrent.futures as cf
import os
import re
import subprocess

from mbtest import Checks, cell_input, make_mesh, parse_args  # noqa: E402

a = parse_args()
ck = Checks()
TIMEOUT = 60
mol, _ = make_mesh(a, n=2)

BAD_REAL = ["nan", "-inf", "1e400", "1.0x", "abc"]
BAD = {
    "real": BAD_REAL,
    "pos": BAD_REAL + ["0", "-1"],
    "nonneg": BAD_REAL + ["-1"],
    "unit": BAD_REAL + ["0", "1"],    # (0, 1)
    "frac": BAD_REAL + ["1", "-0.1"],                # [0, 1)
    "frac1": BAD_REAL + ["0", "1.5"],                # (0, 1]
    "gt1": BAD_REAL + ["1", "0.5"],
    "deg": BAD_REAL + ["-180", "181"],        # (-180, 180]
    "int1": ["0", "-1", "1.5", "2x", "99999999999", "abc"],
    "int0": ["-1", "1.5", "99999999999"],
    "word": ["maybe", "1.0"],
    "id": ["nope"],
    "text": [],    # free text (a file prefix): nothing to break
}

# --- scenes: everything up to the style's command, and what follows it ------------------------
FLUID_SCENE = """units lj
atom_style atomic
boundary p p p
comm_modify cutoff 1.0
region box prism 0 4 0 6 0 4 0 0 0
create_box 1 box
mass 1 1.0
create_atoms 1 random 10 5 NULL
timestep 1.0
"""
NP_SCENE = FLUID_SCENE + "fix fl all bloodlb/fluid dx 1.0 tau 1.0\n"
MEMBRANE_SCENE = cell_input(mol)
IBM_SCENE = MEMBRANE_SCENE + "timestep 0.01\nfix fl all bloodlb/fluid dx 0.5 viscosity 1.2 density 1.0\n"
MORSE_SCENE = (cell_input(mol, terms=(), half=6.0).replace("create_box 1 box", "create_box 2 box")
               + """mass 2 1.0
create_atoms 2 single 5.5 5.5 5.5 units box
group mem type 1
group np type 2
timestep 0.0154321
fix fl all bloodlb/fluid dx 0.3333333333333333 viscosity 1.2 density 1.0
fix np np bloodlb/np fluid fl temp 310 seed 7 radius 0.05
""")


def line_replacing(scene, prefix, new):
    """The scene with its line starting with `prefix` replaced by `new`."""
    lines = scene.splitlines()
    k = next(i for i, l in enumerate(lines) if l.startswith(prefix))
    lines[k] = new
    return "\n".join(lines) + "\n"


# (style name, scene, command head, groups, required keywords, where the command goes)
# groups: (keyword, [(value, kind, label)]); a keyword of None is a positional value
STYLES = [
    ("fix bloodlb/fluid", FLUID_SCENE, "fix fl all bloodlb/fluid", [
        ("dx", [("1.0", "pos", "dx")]),
        ("viscosity", [("0.1", "pos", "viscosity")]),
        ("density", [("1.0", "pos", "density")]),
        ("force", [("1e-6", "real", "force fx"), ("0", "real", "force fy"), ("0", "real", "force fz")]),
        ("init", [("random", "word", "init"), ("0.01", "nonneg", "init random velocity amplitude"),
                  ("0.01", "frac", "init random density amplitude"), ("5", "int1", "init random seed")]),
        ("vtk", [("1000", "int1", "vtk"), ("fl", "text", "vtk")]),
        ("mach", [("0.1", "pos", "mach")]),
        ("precision", [("fp32", "word", "precision")]),
    ], {"dx", "viscosity"}, None),
    ("fix bloodlb/np", NP_SCENE, "fix np all bloodlb/np", [
        ("fluid", [("fl", "id", "fluid")]),
        ("temp", [("1e-4", "pos", "temp")]),
        ("seed", [("5", "int1", "seed")]),
        ("radius", [("0.5", "pos", "radius")]),
        ("coupling", [("one-way", "word", "coupling")]),
        ("friction_g", [("auto", "pos", "friction_g")]),
        ("stencil", [("2", "word", "stencil")]),
    ], {"fluid", "temp", "seed", "radius"}, None),
    ("compute msd/nonaffine", NP_SCENE, "compute c all msd/nonaffine", [], set(), None),
    ("fix bloodlb/morse", MORSE_SCENE, "fix m np bloodlb/morse", [
        ("membrane", [("mem", "id", "membrane")]),
        ("De", [("4.28e-7", "pos", "De")]),
        ("beta", [("3.84", "pos", "beta")]),
        ("r0", [("0.06", "pos", "r0")]),
        ("lmax", [("2.5", "pos", "lmax")]),
        ("skin", [("0.03", "nonneg", "skin")]),
        ("implicit", [("yes", "word", "implicit")]),
        ("np", [("np", "id", "np")]),
        ("inside", [("error", "word", "inside")]),
    ], {"membrane", "De", "beta", "r0"}, None),
    ("fix bloodlb/ibm", IBM_SCENE, "fix ibm all bloodlb/ibm", [
        ("fluid", [("fl", "id", "fluid")]),
        ("maxmove", [("0.2", "frac1", "maxmove")]),
        ("stencil", [("cos", "word", "stencil")]),
        ("every", [("5", "int1", "every")]),
        ("drag", [("auto", "pos", "drag")]),
    ], {"fluid"}, None),
    ("fix bloodlb/contrast", IBM_SCENE, "fix ct all bloodlb/contrast", [
        ("fluid", [("fl", "id", "fluid")]),
        ("lambda", [("5", "pos", "lambda")]),
        ("every", [("2", "int1", "every")]),
        ("check", [("0", "int0", "check")]),
        ("debug_leak", [("100", "int0", "debug_leak")]),
    ], {"fluid", "lambda"}, None),
    ("compute bloodlb/stress", IBM_SCENE, "compute st all bloodlb/stress", [
        ("fluid", [("fl", "id", "fluid")]),
    ], set(), None),
    ("compute bloodlb/cell", MEMBRANE_SCENE, "compute shape all bloodlb/cell", [
        ("shape", [("vertices", "word", "shape")]),
    ], set(), None),
    ("fix bloodlb/cell", MEMBRANE_SCENE, "fix cell all bloodlb/cell", [
        ("ka", [("4.9e-1", "nonneg", "ka")]),
        ("kv", [("9.0e1", "nonneg", "kv")]),
        ("check", [("100", "int0", "check")]),
        ("vlimit", [("0.5", "pos", "vlimit")]),
        ("fused", [("no", "word", "fused")]),
    ], set(), "fix cell all bloodlb/cell"),
    ("bond_coeff wlc/pow", MEMBRANE_SCENE, "bond_coeff 1", [
        ("mu0", [("6.3e-3", "pos", "mu0")]),
        ("temp", [("310", "pos", "temp")]),
        ("x0", [("0.4545", "unit", "x0")]),
        ("m", [("2", "gt1", "m")]),
        ("l0", [("2.0", "pos", "l0")]),    # l_max = l0 / x0 above every edge
    ], {"mu0", "temp"}, "bond_coeff 1"),
    ("angle_coeff bloodlb/area", MEMBRANE_SCENE, "angle_coeff 1", [
        ("kd", [("6.3e-3", "nonneg", "kd")]),
        ("A0", [("0.5", "pos", "A0")]),
    ], {"kd"}, "angle_coeff 1"),
    ("dihedral_coeff bloodlb/bending", MEMBRANE_SCENE, "dihedral_coeff 1", [
        ("kc", [("2.4e-4", "nonneg", "kc")]),
        ("theta0", [("6.27", "deg", "theta0")]),
        ("law", [("tan", "word", "law")]),
    ], {"kc"}, "dihedral_coeff 1"),
]


def flat(groups):
    out = []
    for key, vals in groups:
        if key is not None:
            out.append(key)
        out += [v for v, _, _ in vals]
    return out


def gen_cases(style, groups, required):
    """(case name, token list, names any of which the ERROR line must quote)"""
    cases = []
    for gi, (key, vals) in enumerate(groups):
        for vi, (v, kind, label) in enumerate(vals):
            for bad in BAD[kind]:
                g = [(k, list(vs)) for k, vs in groups]
                g[gi][1][vi] = (bad, kind, label)
                # a word of a choice shifts what follows: the message names the choice
                cases.append((f"{key}={bad}", flat(g), [label, bad]))
        # the keyword without its values, at the end and in the middle
        cases.append((f"{key}_last_novalue", flat(groups[:gi]) + [key], [key]))
        if gi + 1 < len(groups):
            rest = flat(groups[gi + 1:])
            cases.append((f"{key}_mid_novalue", flat(groups[:gi]) + [key] + rest, [key] + rest))
        if len(vals) > 1:
            cases.append((f"{key}_short", flat(groups[:gi]) + [key] + [v for v, _, _ in vals[:-1]], [key]))
        if key in required:
            cases.append((f"no_{key}", flat(groups[:gi] + groups[gi + 1:]), [key]))
        cases.append((f"{key}_twice", flat(groups) + flat([groups[gi]]), [key]))
    cases.append(("unknown_keyword", flat(groups) + ["colour", "red"], ["colour"]))
    cases.append(("dangling_value", flat(groups) + ["1.0"], ["1.0"]))
    if not groups:
        cases.append(("no_arguments_taken", ["foo"], ["foo"]))
    return cases


def script_for(scene, head, tokens, replace):
    cmd = head + " " + " ".join(tokens)
    if replace:
        return line_replacing(scene, replace, cmd) + "run 0\n"
    return scene + cmd + "\nrun 0\n"


NAN = re.compile(r"\bnan\b", re.IGNORECASE)


def run_case(job):
    name, script, names, ranks = job
    inp = os.path.join(a.workdir, f"in.{name}")
    with open(inp, "w") as f:
        f.write(script)
    cmd = [a.lmp, "-in", inp, "-log", "none", "-echo", "none"]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks), "--oversubscribe"] + cmd
    try:
        p = subprocess.run(cmd, cwd=a.workdir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return name, None, "timeout", ranks
    return name, p.returncode, p.stdout, ranks


def verdict(name, rc, out, names, expect_fail=True):
    if rc is None:
        return False, "hang (timeout)"
    if rc < 0 or rc >= 128 or "signal" in out.lower() or "AddressSanitizer" in out:
        return False, f"crash (exit {rc}): {out[-300:]!r}"
    err = [l for l in out.splitlines() if l.startswith("ERROR")]
    other = [l for l in out.splitlines() if not l.startswith(("ERROR", "Last command"))]
    if any(NAN.search(l) for l in other):
        return False, "NaN in output: " + next(l for l in other if NAN.search(l))
    if not expect_fail:
        return (rc == 0 and not err), f"control exit {rc}, {err[:1]}"
    if rc == 0:
        return False, "no error (exit 0)"
    if len(err) != 1:
        return False, f"{len(err)} ERROR lines: {err[:3]!r} tail {out[-200:]!r}"
    if not any(f"'{n}" in err[0] or (f" {n} " in err[0]) for n in names):
        return False, f"ERROR does not name any of {names}: {err[0]!r}"
    return True, err[0]


jobs, want = [], {}
for style, scene, head, groups, required, replace in STYLES:
    tag = style.split()[1].replace("/", "_")
    jobs.append((f"{tag}.control", script_for(scene, head, flat(groups), replace), [], 1))
    want[f"{tag}.control"] = (None, False)
    for k, (cname, tokens, names) in enumerate(gen_cases(style, groups, required)):
        name = f"{tag}.{cname}".replace("/", "_")
        s = script_for(scene, head, tokens, replace)
        jobs.append((name, s, names, 1))
        want[name] = (names, True)
        if k % 20 == 0:
            # split along y: the fluid-coupled fixes need whole x rows on each rank
            jobs.append((name + ".np2", "processors 1 2 1\n" + s, names, 2))
            want[name + ".np2"] = (names, True)

# style settings that take nothing
for style, line in [("bond", "bond_style wlc/pow"), ("angle", "angle_style bloodlb/area"),
                    ("dihedral", "dihedral_style bloodlb/bending")]:
    name = f"{style}_style.extra"
    jobs.append((name, line_replacing(MEMBRANE_SCENE, line, line + " 1.0") + "run 0\n", ["1.0"], 1))
    want[name] = (["1.0"], True)

# most of a case's wall time is MPI start-up waiting, not CPU: more in flight than cores
with cf.ThreadPoolExecutor(max_workers=6) as ex:
    results = list(ex.map(run_case, jobs))

failed = []
for name, rc, out, ranks in results:
    names, expect_fail = want[name]
    ok, why = verdict(name, rc, out, names or [], expect_fail)
    if not ok:
        failed.append(f"{name}: {why}")
lmp_cases = sum(1 for j in jobs if not j[0].endswith(".control"))
ck.check(not failed, f"LAMMPS: {lmp_cases} bad argument lists ({sum(1 for j in jobs if j[3] > 1)} "
                     f"on 2 ranks) and {sum(1 for j in jobs if j[0].endswith('.control'))} controls")
for f in failed[:40]:
    print("  FAIL", f)

# --- the mesh tool ---------------------------------------------------------------------------
MESH = [("--n", "2", "int1"), ("--scale", "1.0", "pos"), ("--smooth", "2", "int0"),
        ("--iterations", "10", "int0"), ("--seed", "3", "int0"), ("--mesh", "icosphere", "word")]
out_mol = os.path.join(a.workdir, "fuzz_mesh.mol")


def mesh_run(args):
    try:
        p = subprocess.run([a.rbc_mesh] + args, cwd=a.workdir, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return None, "", ""
    return p.returncode, p.stdout, p.stderr


def mesh_flat(opts):
    return [w for o, v, _ in opts for w in (o, v)] + ["--out", out_mol]


rc, _, err = mesh_run(mesh_flat(MESH))
ck.check(rc == 0, f"rbc_mesh control runs (exit {rc}) {err.strip()[:200]}")
mesh_cases = []
for i, (opt, v, kind) in enumerate(MESH):
    for bad in BAD[kind]:
        o = list(MESH)
        o[i] = (opt, bad, kind)
        mesh_cases.append((f"{opt}={bad}", mesh_flat(o), [opt]))
    mesh_cases.append((f"{opt}_novalue", mesh_flat(MESH[:i]) + [opt], [opt]))
    mesh_cases.append((f"{opt}_twice", mesh_flat(MESH) + [opt, v], [opt]))
mesh_cases.append(("unknown", mesh_flat(MESH) + ["--colour", "red"], ["--colour"]))
mesh_failed = []
with cf.ThreadPoolExecutor(max_workers=2) as ex:
    for (name, args, names), (rc, out, err) in zip(mesh_cases, ex.map(mesh_run, [c[1] for c in mesh_cases])):
        lines = err.strip().splitlines()
        if rc is None:
            mesh_failed.append(f"{name}: hang")
        elif rc != 2:
            mesh_failed.append(f"{name}: exit {rc} (want 2) {err.strip()[:200]!r}")
        elif len(lines) != 1 or not lines[0].startswith("rbc_mesh: ") or not any(n in lines[0] for n in names):
            mesh_failed.append(f"{name}: stderr {lines[:3]!r}")
ck.check(not mesh_failed, f"rbc_mesh: {len(mesh_cases)} bad argument lists")
for f in mesh_failed[:20]:
    print("  FAIL", f)
print(f"fuzz: {lmp_cases + len(mesh_cases)} bad argument lists in all")
ck.finish()
