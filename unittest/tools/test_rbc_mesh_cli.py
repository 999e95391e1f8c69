#!/usr/bin/env python3
"""The mesh tool's command line (build/rbc_mesh): --mesh spread writes exactly --nv vertices with
the topology of a closed triangulated sphere (E = 3V - 6, F = 2V - 4) and records its seed; the
same seed gives the same file, another seed another mesh; bad arguments exit with status 2 and
a message naming the argument, without writing a file; the report's phi of 208 such cells in the
paper's box agrees with the volume in the rest file.
Usage: test_rbc_mesh_cli.py --tool build/rbc_mesh --workdir DIR"""
import argparse
import os
import re
import subprocess

from mbtest import Checks, molecule_counts  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--tool", required=True)
ap.add_argument("--workdir", required=True)
a = ap.parse_args()
os.makedirs(a.workdir, exist_ok=True)
ck = Checks()


def tool(*args):
    return subprocess.run([a.tool] + [str(x) for x in args], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True)


mol = lambda name: os.path.join(a.workdir, name)
r = tool("--mesh", "spread", "--nv", 100, "--seed", 3, "--iterations", 500, "--out", mol("s3.mol"))
ck.check(r.returncode == 0, f"spread 100 vertices: exit {r.returncode} {r.stderr.strip()}")
n = molecule_counts(mol("s3.mol"))
ck.check(n == dict(atoms=100, bonds=294, angles=196, dihedrals=294), f"counts {n}")
ck.check("seed 3" in open(mol("s3.mol")).readline(), "the molecule file's header records the seed")
ck.check("valence" in r.stdout and "affine shear modulus" in r.stdout,
         "the report has the valences and the affine shear modulus")
ck.check(os.path.exists(mol("s3.rest")), "the rest file is written beside it")
# the report's volume against the paper's suspension (208 cells at phi 0.4 in 128 x 128 x 80
# lattice units of 1/3 um, printed as 42.7 x 42.7 x 26.7 um^3): recomputed from the rest file
V = float(open(mol("s3.rest")).read().split("total_volume")[1].split()[0])
line = next((l for l in r.stdout.splitlines() if "such cells fill phi" in l), "")
m = re.search(r"phi = ([0-9.]+) of that box \(([0-9.]+) of", line)
phi_printed, phi_exact = (float(m.group(1)), float(m.group(2))) if m else (0, 0)
ck.check(abs(phi_printed - 208 * V / (42.7 * 42.7 * 26.7)) < 1e-4 and
         abs(phi_exact - 208 * V / (128 * 128 * 80 / 27)) < 1e-4 and
         f"{100 * (V / 93.6 - 1):+.2f}%" in r.stdout,
         f"the report gives the volume against the paper's 93.6 um^3 and the phi of 208 cells: {line.strip()!r}")
tool("--mesh", "spread", "--nv", 100, "--seed", 3, "--iterations", 500, "--out", mol("s3b.mol"))
tool("--mesh", "spread", "--nv", 100, "--seed", 4, "--iterations", 500, "--out", mol("s4.mol"))
body = lambda p: open(mol(p)).read().split("\n", 1)[1]
ck.check(body("s3.mol") == body("s3b.mol"), "the same seed gives the same mesh")
ck.check(body("s3.mol") != body("s4.mol"), "another seed gives another mesh")

for args, msg in [(["--mesh", "spread", "--n", 8], "--mesh spread needs --nv NV"),
                  (["--mesh", "spread", "--nv", 11], "--mesh spread needs --nv NV with NV >= 12"),
                  (["--mesh", "cube", "--nv", 100], "--mesh must be icosphere or spread, not cube"),
                  (["--mesh"], "--mesh expects a value, got 'nothing'"),
                  (["--mesh", "spread", "--nv", 100, "--seed", -1], "--seed expects an integer >= 0, got '-1'"),
                  (["--nv", "6x0"], "--nv expects a positive integer, got '6x0'"),
                  (["--nv", 100, "--scale", "big"], "--scale expects a positive number, got 'big'"),
                  (["--nv", 100, "--scale", 0], "--scale expects a positive number, got '0'"),
                  (["--nv", 100, "--smooth", -1], "--smooth expects an integer >= 0, got '-1'")]:
    out = mol("bad.mol")
    if os.path.exists(out):
        os.remove(out)
    r = tool(*args, "--out", out) if args != ["--mesh"] else tool(*args)
    ck.check(r.returncode == 2 and msg in r.stderr and not os.path.exists(out),
             f"{' '.join(map(str, args))}: exit {r.returncode}, '{r.stderr.strip().splitlines()[0]}'")
ck.finish()
