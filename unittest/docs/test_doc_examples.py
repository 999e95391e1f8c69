"""Every LAMMPS example in README.md and doc/*.rst runs as written, so a doc example cannot rot.

Extraction: Markdown fences tagged ```lammps in README.md, and `.. code-block:: LAMMPS` directives
(any case) in doc/*.rst. The count of each is checked against a plain count of the opening lines,
so an example the extractor misses fails the test instead of going untested.

Each block is run whole, as one input, a few steps, in a scratch directory holding the mesh tool's
642-vertex cell (rbc642.mol), the mesh tool's `--n 4` cell as rbc.mol (the name the docs use)
and a link to potentials/. A block is usually a fragment, so what it
leaves out and needs is added around it, by these rules and nothing else:
  * before it: its own set-up commands (units, atom_style, boundary, ...) if it creates no box;
    `units micro` and `atom_style bloodlb/membrane` unless it sets them; a periodic
    16 x 16 x 12 box (2 atom types, 3 bond/angle/dihedral types) unless it creates one, or just
    `region box` if it creates a box from a region it does not define;
  * after its create_box (or the added box): one cell (molecule rbc, type 1) if it uses a membrane
    style or fix and places none itself; 20 point particles of the last atom type (in a slab
    clear of the cell) if it names a group it does not define; each such group (type 1 for a
    membrane group -- of fix bloodlb/cell, fix bloodlb/contact, compute bloodlb/cell, dump
    bloodlb/vtp or after `membrane` -- otherwise the particles);
    `comm_modify cutoff 3.0` unless set; a fluid `fix <id> all bloodlb/fluid dx 0.5 viscosity 1.2`
    (timestep 0.01) for each `fluid <id>` it names and does not define;
  * after it: `mass t 1.0` for each atom type it leaves unset; with a cell, the membrane styles and
    the healthy-cell coefficients (potentials/rbc_healthy.micro's values) for each type it leaves
    unset; `run 2` unless it runs.
A block passes when LAMMPS ends normally with no ERROR line.
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def markdown_blocks(path):
    """(line, text) of every ```lammps fence."""
    out, lines = [], open(path).read().splitlines()
    i = 0
    while i < len(lines):
        m = re.match(r"^\s*(```+|~~~+)\s*(\S*)", lines[i])
        if not m:
            i += 1
            continue
        fence, info, start = m.group(1), m.group(2).lower(), i
        body = []
        i += 1
        while i < len(lines) and not lines[i].strip().startswith(fence):
            body.append(lines[i])
            i += 1
        i += 1
        if info == "lammps":
            out.append((start + 1, "\n".join(body)))
    return out


def rst_blocks(path):
    """(line, text) of every `.. code-block:: LAMMPS` directive, its body dedented."""
    out, lines = [], open(path).read().splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^(\s*)\.\.\s+code-block::\s*lammps\s*$", line, re.IGNORECASE)
        if not m:
            continue
        indent = len(m.group(1))
        j = i + 1
        while j < len(lines) and (not lines[j].strip() or re.match(r"^\s+:\w[\w-]*:", lines[j])):
            j += 1    # blank lines and directive options
        body = []
        while j < len(lines) and (not lines[j].strip() or len(lines[j]) - len(lines[j].lstrip()) > indent):
            body.append(lines[j])
            j += 1
        while body and not body[-1].strip():
            body.pop()
        width = min((len(b) - len(b.lstrip()) for b in body if b.strip()), default=0)
        out.append((i + 1, "\n".join(b[width:] for b in body)))
    return out


def commands(text):
    """The block's commands as lists of words: continuation lines joined, comments dropped."""
    cmds, cur = [], ""
    for line in text.splitlines():
        line = line.split("#", 1)[0].rstrip()
        if line.endswith("&"):
            cur += line[:-1] + " "
            continue
        cur += line
        if cur.strip():
            cmds.append(cur.split())
        cur = ""
    if cur.strip():
        cmds.append(cur.split())
    return cmds


def type_set(spec, n):
    """Types named by a LAMMPS type argument (3, *, 2*, *4, 1*3) among 1..n."""
    if "*" not in spec:
        return {int(spec)} if spec.isdigit() else set()
    lo, hi = spec.split("*")
    return set(range(int(lo) if lo else 1, (int(hi) if hi else n) + 1))


# commands that must come before a box is created (single-line in the docs)
SETUP = {"units", "atom_style", "dimension", "boundary", "processors", "atom_modify", "newton"}
MEMBRANE = {"bond_style", "angle_style", "dihedral_style", "bond_coeff", "angle_coeff", "dihedral_coeff"}
MEMBRANE_FIXES = {"bloodlb/cell", "bloodlb/morse", "bloodlb/contact"}
MEMBRANE_OUTPUT = {"bloodlb/cell", "bloodlb/vtp"}    # compute and dump styles of membrane groups
STYLES = [("bond", "wlc/pow", "mu0 6.3e-3 temp 310 x0 0.4545 m 2"), ("angle", "bloodlb/area", "kd 6.3e-3"),
          ("dihedral", "bloodlb/bending", "kc 2.4e-4")]
BOX = ("region box prism 0 16 0 16 0 12 0 0 0\n"
       "create_box 2 box bond/types 3 angle/types 3 dihedral/types 3 extra/bond/per/atom 10 &\n"
       "  extra/angle/per/atom 10 extra/dihedral/per/atom 24 extra/special/per/atom 60\n")


def complete(text):
    """The block with what it needs around it (see the module docstring)."""
    cmds = commands(text)
    words = {c[0] for c in cmds}
    styles = {w for c in cmds for w in c[1:4]}
    pre, scene, post = [], [], []
    if "units" not in words:
        pre.append("units micro")
    if "atom_style" not in words:
        pre.append("atom_style bloodlb/membrane")
    ntypes, nbt = 2, {"bond": 3, "angle": 3, "dihedral": 3}
    box = next((c for c in cmds if c[0] == "create_box"), None)
    if box is None:
        pre.append(BOX)
    else:
        ntypes = int(box[1])
        for k in nbt:
            nbt[k] = int(box[box.index(f"{k}/types") + 1]) if f"{k}/types" in box else 0
        if "region" not in words:
            pre.append("region box prism 0 16 0 16 0 12 0 0 0")
    own_cell = "molecule" in words
    cell = own_cell or bool(words & MEMBRANE) or bool(styles & MEMBRANE_FIXES)
    if cell and not own_cell:
        scene += ["molecule rbc rbc642.mol", "create_atoms 0 single 8 8 6 mol rbc 4321 units box"]
    # groups the block uses but does not define
    defined = {c[1] for c in cmds if c[0] == "group"} | {"all"}
    membrane = {c[2] for c in cmds if c[0] == "fix" and c[3] == "bloodlb/contact"}
    membrane |= {c[1] for c in cmds if c[0] == "fix" and c[3] == "bloodlb/cell"}
    membrane |= {c[2] for c in cmds if c[0] in ("compute", "dump") and len(c) > 3 and c[3] in MEMBRANE_OUTPUT}
    membrane |= {c[i + 1] for c in cmds for i, w in enumerate(c[:-1]) if w == "membrane"}
    used = [c[2] for c in cmds if c[0] in ("fix", "compute", "dump") and len(c) > 2]
    used += sorted(membrane)
    missing = [g for g in dict.fromkeys(used) if g not in defined]
    if any(g not in membrane for g in missing):
        where = "nps" if box is None else "NULL"
        if box is None:
            scene.append("region nps block 0 16 0 16 0.5 2.5 units box")
        scene.append(f"create_atoms {ntypes} random 20 4711 {where}")
    for g in missing:
        scene.append(f"group {g} type {1 if g in membrane else ntypes}")
    if "comm_modify" not in words:
        scene.append("comm_modify cutoff 3.0")
    fluids = {c[1] for c in cmds if c[0] == "fix" and len(c) > 3 and c[3] == "bloodlb/fluid"}
    # the value of a 'fluid' keyword (keyword/value pairs after the style)
    wanted = {c[i + 1] for c in cmds if c[0] == "fix" for i in range(4, len(c) - 1, 2) if c[i] == "fluid"}
    if wanted - fluids and "timestep" not in words:
        scene.append("timestep 0.01")
    for fid in sorted(wanted - fluids):
        scene.append(f"fix {fid} all bloodlb/fluid dx 0.5 viscosity 1.2 density 1.0")
    # per-type settings a run needs
    massed = set()
    for c in cmds:
        if c[0] == "mass":
            massed |= type_set(c[1], ntypes)
    post += [f"mass {t} 1.0" for t in range(1, ntypes + 1) if t not in massed]
    if cell:
        for kind, style, coeff in STYLES:
            if f"{kind}_style" not in words:
                post.append(f"{kind}_style {style}")
            done = set()
            for c in cmds:
                if c[0] == f"{kind}_coeff":
                    done |= type_set(c[1], nbt[kind])
            post += [f"{kind}_coeff {t} {coeff}" for t in range(1, nbt[kind] + 1) if t not in done]
    if "run" not in words:
        post.append("run 2")
    head, tail = text, ""
    if box is not None:
        # split after the block's create_box command (with its continuation lines)
        lines, n = text.splitlines(), 0
        for k, line in enumerate(lines):
            if line.split("#", 1)[0].split()[:1] == ["create_box"]:
                n = k
                while lines[n].split("#", 1)[0].rstrip().endswith("&"):
                    n += 1
                break
        head, tail = "\n".join(lines[:n + 1]), "\n".join(lines[n + 1:])
        return "\n".join(pre + [head] + scene + [tail] + post) + "\n"
    # no box of its own: its set-up commands go before the added box, the rest after the scene
    lines = text.splitlines()
    setup = [k for k, c in enumerate(lines) if c.split("#", 1)[0].split()[:1] and
             c.split("#", 1)[0].split()[0] in SETUP]
    first = "\n".join(lines[k] for k in setup)
    rest = "\n".join(line for k, line in enumerate(lines) if k not in setup)
    return "\n".join([first] + pre + scene + [rest] + post) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--rbc-mesh", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    passed = failed = 0

    def check(ok, what):
        nonlocal passed, failed
        print(("PASS " if ok else "FAIL ") + what, flush=True)
        passed, failed = passed + ok, failed + (not ok)

    blocks = []
    readme = os.path.join(ROOT, "README.md")
    md = markdown_blocks(readme)
    fences = sum(1 for line in open(readme) if re.match(r"^\s*```+\s*lammps\s*$", line, re.IGNORECASE))
    check(len(md) == fences and len(md) >= 1, f"README.md: {len(md)} LAMMPS blocks of {fences} ```lammps fences")
    blocks += [("README.md", ln, t) for ln, t in md]
    for path in sorted(glob.glob(os.path.join(ROOT, "doc", "*.rst"))):
        rb = rst_blocks(path)
        n = sum(1 for line in open(path) if re.match(r"^\s*\.\.\s+code-block::\s*lammps\s*$", line, re.I))
        if n or rb:
            check(len(rb) == n and all(t.strip() for _, t in rb),
                  f"{os.path.relpath(path, ROOT)}: {len(rb)} non-empty blocks of {n} directives")
        blocks += [(os.path.relpath(path, ROOT), ln, t) for ln, t in rb]

    scratch = os.path.join(a.workdir, "run")
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    for n, mol in (("8", "rbc642.mol"), ("4", "rbc.mol")):
        subprocess.run([a.rbc_mesh, "--n", n, "--out", os.path.join(scratch, mol)], check=True,
                       stdout=subprocess.DEVNULL)
    os.symlink(os.path.join(ROOT, "potentials"), os.path.join(scratch, "potentials"))
    for src, ln, text in blocks:
        name = f"{os.path.basename(src).split('.')[0]}_{ln}"
        inp = os.path.join(scratch, f"in.{name}")
        with open(inp, "w") as f:
            f.write(complete(text))
        try:
            p = subprocess.run([a.lmp, "-in", inp, "-log", f"log.{name}", "-echo", "both"], cwd=scratch,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
            out, rc = p.stdout, p.returncode
        except subprocess.TimeoutExpired:
            out, rc = "timed out after 120 s", -1
        err = [line for line in out.splitlines() if line.startswith("ERROR")]
        ok = rc == 0 and not err and "Loop time" in out
        check(ok, f"{src}:{ln} runs" + ("" if ok else f" (input {inp}): {err[0] if err else out[-400:]!r}"))
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed or not passed else 0)


if __name__ == "__main__":
    main()
