"""Cost rates (tools/blood_rates.py) time the table's scene: every LAMMPS run of the chain gets
the -var values the table runner gives that row (tools/blood_table.py, scene_input), including
the setting's optional keys (IB stencil, viscosity ratio and its interval, contact range, bending
law, drag), and the chain runs through (2 steps per variant, one round, a 5-cell scene)."""
import os
import sys

import bloodlb
from bloodlb import Checks

a = bloodlb.parse_args(("--rbc-mesh", "the mesh tool"))
c = Checks()
sys.path.insert(0, bloodlb.TOOLS)
import blood_rates as br  # noqa: E402
import blood_table as bt  # noqa: E402

KEYS = dict(stencil=4, lam=3.0, lam_every=2, contact_range=1.0, law="cos", drag="auto")
bt.SETTINGS["tiny"].update(KEYS)
seen = []
launch = br.launch


def spy(cmd, cwd=None, **kw):
    seen.append(list(cmd))
    return launch(cmd, cwd=cwd, **kw)


br.launch = spy
out = os.path.join(a.workdir, "rates")
rates = br.main(["--row", "1000,0.1", "--setting", "tiny", "--steps", "2", "--repeat", "1", "--np", "1",
                 "--lmp", a.lmp, "--rbc-mesh", a.rbc_mesh, "--out", out])
c.check(len(seen) == len(br.CHAIN) and set(rates) == {"node", "vertex", "ibm", "contact", "np", "morse"},
        f"the chain ran: {len(seen)} LAMMPS runs, rates {sorted(rates)}")

row = bt.parse_row("1000,0.1")
with open(os.path.join(out, bt.row_name(row) + "_tiny", "scene.json")) as f:
    import json
    scene = json.load(f)
_, want = bt.scene_input(scene, steps=2, g21=0)
for k, cmd in enumerate(seen):
    got = {cmd[i + 1]: cmd[i + 2] for i in range(len(cmd) - 2) if cmd[i] == "-var"}
    diff = {v: (got.get(v), str(want[v])) for v in want if got.get(v) != str(want[v])}
    c.check(not diff, f"variant {br.CHAIN[k][0]}: the table runner's -var values ({diff or 'all equal'})")
got = {seen[0][i + 1]: seen[0][i + 2] for i in range(len(seen[0]) - 2) if seen[0][i] == "-var"}
c.check(got.get("stencil") == "4" and got.get("lam") == "3.0" and got.get("lam_every") == "2"
        and got.get("crange") == "1.0" and got.get("law") == "cos" and got.get("drag") == "auto",
        f"the setting's optional keys reach LAMMPS: {[(k, got.get(k)) for k in ('stencil', 'lam', 'lam_every', 'crange', 'law', 'drag')]}")
# each variant's input lacks the fixes the chain has dropped by then and keeps the others (the
# contact fix is defined inside an if/else of in.blood_shear: a pattern on "fix touch" alone missed it)
FIXES = {"-morse": "wall", "-contact": "touch", "-np": "np", "-membrane": "shape", "-ibm": "ibm"}
src = os.path.join(bloodlb.TOP, "examples", "blood_shear", "in.blood_shear")
for k, (name, _, _) in enumerate(br.CHAIN):
    dst = os.path.join(a.workdir, f"in.variant{k}")
    br.variant_input(src, dst, k)
    text = open(dst).read()
    dropped = {FIXES[n] for n, _, _ in br.CHAIN[1:k + 1]}
    bad = [f for f in FIXES.values() if (('fix ' + f + ' ') in text or ('fix             ' + f + ' ') in text) == (f in dropped)]
    c.check(not bad and text.count(" else ") == open(src).read().count(" else ") - (1 if "touch" in dropped else 0),
            f"variant {name}: drops {sorted(dropped) or 'nothing'}, keeps the rest ({bad or 'as expected'})")
c.finish()
