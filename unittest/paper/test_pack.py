"""Packer (python/bloodlb_pack.py, tools/blood_pack.py): 22 cells of the mesh tool's 162-vertex
mesh packed at phi = 0.45 in a periodic box. Checked independently of the packer's smooth-shape
distance, on the meshes themselves (unittest/np/morsetest.py: exact point-triangle distance and
winding number): no vertex of a cell inside another cell (every periodic image), the requested
clearance between membranes, phi = N V_mesh / V_box exactly (from the written data file), every
NP outside every cell by the requested margin; LAMMPS reads the data file (atoms, molecules,
cell volumes of fix bloodlb/cell's compute); the same seed gives the same file, another seed
another; bad inputs name the argument."""
import filecmp
import os
import subprocess
import sys

import numpy as np

import bloodlb
import bloodlb_pack as bp
from morsetest import Checks, mesh_distance, run_lammps, winding_number

a = bloodlb.parse_args(("--rbc-mesh", "the mesh tool"))
c = Checks()
mol = os.path.join(a.workdir, "rbc162.mol")
subprocess.run([a.rbc_mesh, "--n", "4", "--out", mol], check=True, stdout=subprocess.PIPE)
X, topo = bp.read_molecule(mol)
tri = topo["angles"][:, 1:]
V0 = bp.mesh_volume(X - X.mean(0), tri)
N, PHI, CLEAR, NPM = 22, 0.45, 0.1, 0.06
L = np.array([16.2, 16.2, N * V0 / PHI / 16.2 ** 2 * 1.03])    # mesh scaled by 1.03^(1/3)
tool = os.path.join(bloodlb.TOOLS, "blood_pack.py")
data = os.path.join(a.workdir, "pack.data")
out = subprocess.run([sys.executable, tool, "--mol", mol, "--box", *map(str, L), "--phi", str(PHI),
                      "--cells", str(N), "--nps", "3000", "--np-margin", str(NPM), "--clearance", str(CLEAR),
                      "--seed", "7", "--out", data, "--png", os.path.join(a.workdir, "pack.png"), "--quiet"],
                     capture_output=True, text=True)
print(out.stdout.strip(), out.stderr[-2000:])
c.check(out.returncode == 0, "blood_pack.py packs 22 cells at phi = 0.45")


def read_data(path):
    lines = open(path).read().splitlines()
    i = lines.index("Atoms # bloodlb/membrane") + 2
    rows = []
    while i < len(lines) and lines[i].strip():
        rows.append(lines[i].split())
        i += 1
    A = np.array(rows, float)
    return A[np.argsort(A[:, 0])]


A = read_data(data)
cells = [A[A[:, 1] == m] for m in range(1, N + 1)]
nps = A[A[:, 2] == 2][:, 4:7]
# unwrapped positions from wrapped ones and image flags must equal the reference x0
xw = A[:, 4:7] + A[:, 10:13] * L
c.check(np.abs(xw - A[:, 7:10]).max() < 1e-9 and (A[:, 4:7] >= 0).all() and (A[:, 4:7] < L).all(),
        "positions wrapped into the box, image flags unwrap them to x0")
Y = [m[:, 7:10] for m in cells]                  # unwrapped cell meshes (atom order = mesh order)
vol = np.array([bp.mesh_volume(y - y.mean(0), tri) for y in Y])
phi = vol.sum() / L.prod()
c.check(abs(phi - PHI) < 1e-12, f"phi = N V_mesh / V_box = {phi:.15f} (target {PHI})")
c.check(all(len(m) == len(X) for m in cells) and len(nps) == 3000, "22 cells of 162 vertices, 3000 NPs")

inside, gap = 0.0, np.inf
cen = np.array([y.mean(0) for y in Y])
for i in range(N):
    for j in range(N):
        if i == j:
            continue
        d = cen[i] - cen[j]
        d -= L * np.round(d / L)
        if np.linalg.norm(d) > 2 * 4.2:
            continue
        P = Y[i] - cen[i] + d + cen[j]            # cell i at its image nearest to cell j
        inside = max(inside, winding_number(P, Y[j], tri).max())
        gap = min(gap, mesh_distance(P, Y[j], tri).min())
c.check(inside < 0.5, f"no vertex inside another cell's mesh (largest winding number {inside:.2e})")
c.check(gap >= CLEAR, f"smallest vertex-membrane distance between cells {gap:.4f} >= clearance {CLEAR}")
wn, dmin = 0.0, np.inf
for j in range(N):
    d = nps - cen[j]
    d -= L * np.round(d / L)
    near = np.linalg.norm(d, axis=1) < 4.5
    P = d[near] + cen[j]
    if len(P):
        wn = max(wn, winding_number(P, Y[j], tri).max())
        dmin = min(dmin, mesh_distance(P, Y[j], tri).min())
c.check(wn < 0.5 and dmin >= NPM, f"every NP outside every cell (winding {wn:.1e}), nearest membrane {dmin:.4f} >= {NPM}")
# uniform NPs outside the cells: their density in x, y, z slabs has no structure beyond noise
# is not asserted here (the cells make real structure); the fraction of the box they can reach is
h = np.histogram(nps[:, 0], bins=4, range=(0, L[0]))[0]
c.check(h.min() > 0, f"NPs spread over the box {h.tolist()}")

# LAMMPS reads it: atoms, molecules, and the cell volumes of compute bloodlb/cell
script = f"""units micro
atom_style bloodlb/membrane
boundary p p p
read_data {data}
bond_style zero
bond_coeff *
angle_style zero
angle_coeff *
dihedral_style zero
dihedral_coeff *
special_bonds lj/coul 0 1 1
comm_modify cutoff 4.0
group mem type 1
compute cell mem bloodlb/cell
fix out mem ave/time 1 1 1 c_cell[*] mode vector file cells.txt format ' %.17g'
variable nmol equal count(mem)/{len(X)}
run 0
print "ATOMS $(atoms) NMOL $(v_nmol)"
"""
txt = run_lammps(a.lmp, a.workdir, script, "read")
line = [l for l in txt.splitlines() if l.startswith("ATOMS")]
c.check(bool(line) and line[0].split() == ["ATOMS", str(N * len(X) + 3000), "NMOL", str(N)],
        f"LAMMPS reads the data file: {line}")
rows = [l.split() for l in open(os.path.join(a.workdir, "cells.txt")) if not l.startswith("#")]
rows = np.array([r[1:] for r in rows if len(r) > 3], float)
c.check(len(rows) == N and np.abs(rows[:, 17] - vol).max() < 1e-9 * vol.max(),
        f"compute bloodlb/cell volumes = the meshes' (sum / box = {rows[:, 17].sum() / L.prod():.12f})")

# reproducible with a seed (a quick, dilute packing), and another seed gives another
runs = []
for k, seed in enumerate((3, 3, 4)):
    path = os.path.join(a.workdir, f"seed{k}.data")
    subprocess.run([sys.executable, tool, "--mol", mol, "--box", "17", "17", "17", "--phi", "0.1",
                    "--nps", "50", "--seed", str(seed), "--out", path, "--quiet"], check=True, stdout=subprocess.PIPE)
    runs.append(path)
c.check(filecmp.cmp(runs[0], runs[1], shallow=False), "same seed: identical data file")
c.check(not filecmp.cmp(runs[0], runs[2], shallow=False), "another seed: another packing")

for args, word in ((["--phi", "0.5"], "phi must be in (0, 0.45]"), (["--phi", "0.3", "--box", "12", "17", "17"], "box:"),
                   (["--phi", "0.3", "--cells", "0"], "n_cells must be a positive integer")):
    full = ["--mol", mol, "--box", "17", "17", "17", "--out", os.path.join(a.workdir, "bad.data")] + args
    r = subprocess.run([sys.executable, tool] + full, capture_output=True, text=True)
    c.check(r.returncode != 0 and word in r.stderr, f"{' '.join(args)}: {r.stderr.strip()}")
c.finish()
