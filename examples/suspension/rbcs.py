"""A reduced concentrated suspension of red blood cells in Lees-Edwards shear, in lattice units
(dx = dt = 1, density 1, viscosity mu = 1/6): the scene, its membrane coefficients from the
capillary number, and the overlap check. Used by run.py here and by
unittest/cells/test_no_overlap.py (one place for both).

Cells: the mesh tool's biconcave cell (162 vertices, --n 4), packed without overlap by
python/bloodlb_pack.py in a periodic cube of 16 dx (the smallest the packer allows for cells of
radius ~4 dx: twice a diameter), so that the cell radius a = 3.91 * scale dx comes out of phi
and the number of cells (about 4 dx, mean edge about 1 dx: one lattice spacing per edge, the
low end for the immersed boundary). Membrane: the healthy cell's ratios (potentials/
rbc_healthy.micro: k_d = mu0, k_c = 2.4e-4 / 6.3e-3 um^2 mu0, global k_a = 49 mu0, k_v =
50 mu0 / um), scaled with G_s = mu0 = mu gdot a / Ca, so Ca = mu gdot a / G_s is the paper's
Ca_G (area and volume terms floored, CA_AREA below). Contact: fix bloodlb/contact within one lattice spacing, its strength from the viscous
force scale (see contact_strength). Viscosity ratio: fix bloodlb/contrast lambda.
"""
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
if os.path.join(ROOT, "python") not in sys.path:
    sys.path.insert(0, os.path.join(ROOT, "python"))
import bloodlb_pack as bpk  # noqa: E402
from bloodlb import winding_number  # noqa: E402

MU = 1.0 / 6.0
# The membrane's area is held by the local and global area terms (k_d, k_a) and its volume by
# k_v, at the healthy ratios to G_s; at high Ca those become so soft that the cells' area grows
# without bound (24% in 2 strains at Ca = 5.5, then the run blows up), while a real bilayer's
# area modulus is thousands of G_s. So k_d, k_a, k_v take the G_s of Ca = CA_AREA when Ca is
# larger. The bending modulus k_c takes the G_s of Ca = CA_BEND when Ca is larger: with the
# healthy k_c / G_s the 162-vertex membrane crumples (an inverted triangle after about 2
# strains at Ca = 0.55 and at 5.5), wrinkles it cannot resolve. The shear modulus alone sets Ca.
CA_AREA = 0.55
CA_BEND = 0.055
R0 = 3.91    # the mesh tool's cell radius (um at scale 1)
BOX = 16.0


def build(workdir, rbc_mesh, n_cells, phi, seed=1, box=BOX, n=4):
    """Mesh, packing and data file (workdir/cells.data); returns the scene's geometry."""
    os.makedirs(workdir, exist_ok=True)
    mol = os.path.join(workdir, f"rbc{n}.mol")
    subprocess.run([rbc_mesh, "--n", str(n), "--out", mol], check=True, stdout=subprocess.PIPE)
    X, topo = bpk.read_molecule(mol)
    tri = topo["angles"][:, 1:]
    p = bpk.pack(X, tri, n_cells, (box,) * 3, phi=phi, seed=seed)
    bpk.write_data(os.path.join(workdir, "cells.data"), p, topo)
    edges = np.linalg.norm(p["X"][topo["bonds"][:, 1]] - p["X"][topo["bonds"][:, 2]], axis=1)
    return dict(n_cells=n_cells, phi=p["phi"], scale=p["scale"], a=R0 * p["scale"], box=box, tri=tri,
                nv=len(X), edge=edges.mean(), edge_max=edges.max(), pack_seconds=p["seconds"])


def contact_strength(gdot, a, delta=1.0):
    """The contact energy scale eps: eps / delta, the force on one vertex at contact, is the
    Stokes drag 6 pi mu a (gdot a) that pushes two cells together at the shear velocity across a
    cell, shared by the about (a / delta)^2 vertices of a contact patch of the cell's size (a
    vertex per delta^2): eps = 6 pi mu gdot delta^3, whatever a."""
    return 6.0 * np.pi * MU * gdot * delta ** 3


# the single changes of run.py --vary (doc/cells_validation.rst, why dense boxes folded): factors
# on the contact strength, k_c and k_d, the contact range and cutoff (dx), the bending reference
VARY = dict(contact=1.0, kc=1.0, kd=1.0, range=0.0, theta0="")


def script(g, ca, gdot, steps, lam=5.0, contact=True, dump_every=0, thermo_every=100, ibm="", vary=None,
           drag="auto"):
    """LAMMPS input: the packed cells (cells.data) sheared at gdot for `steps` at capillary
    number ca and viscosity ratio lam; thermo: step, strain, sigma^p_xy and the fluid's sigma^f_xy
    (compute bloodlb/stress, each node with its own viscosity), contact energy, largest |V/V0 - 1| and |A/A0 - 1|. dump_every > 0: unwrapped vertex positions
    to cells.dump (for the overlap check and fold.py). vary: changes of VARY's keys. drag: fix
    bloodlb/ibm's friction coupling, auto by default: without it (none) the cells of a dense box
    fold within 1.5-2 strains (doc/cells_validation.rst); ibm: its other keywords."""
    v = dict(VARY, **(vary or {}))
    gs = MU * gdot * g["a"] / ca
    s = g["scale"]
    # area and volume: the healthy ratios, but never softer than at Ca = CA_AREA (see the top)
    ga = max(gs, MU * gdot * g["a"] / CA_AREA)
    gb = max(gs, MU * gdot * g["a"] / CA_BEND)
    mu0, kc, kd, ka, kv = gs, 2.4e-4 / 6.3e-3 * s ** 2 * gb * v["kc"], ga * v["kd"], 49.0 * ga, 50.0 * ga / s
    lmax = 2.5 * g["edge_max"]    # (the search must allow the edges cells stretched at high Ca reach)
    skin = 1.0    # vertices move up to gdot L / 2 dt per step: rebuild every ~10 steps, not every 2
    rng = float(v["range"]) or 1.0
    cut = rng + lmax + skin + 0.5
    out = f"""units lj
atom_style bloodlb/membrane
boundary p p p
processors * * 1
atom_modify map array sort 0 0.0
read_data cells.data
mass 1 1.0
mass 2 1.0
bond_style wlc/pow
bond_coeff 1 mu0 {mu0!r} kBT 1.0 x0 0.4545 m 2
angle_style bloodlb/area
angle_coeff 1 kd {kd!r}
dihedral_style bloodlb/bending
dihedral_coeff 1 kc {kc!r}{f" theta0 {v['theta0']}" if v["theta0"] else ""}
special_bonds lj/coul 0 1 1
neighbor {skin!r} bin
neigh_modify every 1 delay 0 check yes
comm_modify cutoff {cut!r}
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 viscosity {MU!r} density 1.0 init couette
fix shape all bloodlb/cell ka {ka!r} kv {kv!r}
fix ibm all bloodlb/ibm fluid fl drag {drag} {ibm}
"""
    if contact:
        out += (f"fix touch all bloodlb/contact strength {v['contact'] * contact_strength(gdot, g['a'])!r} lmax {lmax!r}"
                + (f" range {rng!r} cutoff {rng!r}" if v["range"] else "") + "\n"
                "fix_modify touch energy yes\n")
    if lam != 1.0:
        out += f"fix inner all bloodlb/contrast fluid fl lambda {lam!r}\n"
    out += f"""fix shear all deform 1 xy erate {gdot!r} remap v
compute st all bloodlb/stress fluid fl
variable strain equal step*{gdot!r}
thermo_style custom step v_strain c_st[4] c_st[10] {'f_touch' if contact else 'pe'} f_shape[4] f_shape[3]
thermo_modify format float %.10g
thermo {thermo_every}
"""
    if dump_every:
        out += (f"dump d all custom {dump_every} cells.dump id mol xu yu zu\n"
                "dump_modify d sort id format float %.10g\n")
    return out + f"run {steps}\n"


def frames(path):
    """Every frame of cells.dump: (step, xy tilt, box lengths (3,), molecule IDs (N,), unwrapped
    positions (N, 3)), atoms in ID order."""
    out = []
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            b = [list(map(float, lines[i + 5 + k].split())) for k in range(3)]
            xy = b[0][2] if len(b[0]) > 2 else 0.0
            # LAMMPS writes the bounding box of a triclinic box: undo its tilt offsets
            lo_x, hi_x = b[0][0] - min(0.0, xy), b[0][1] - max(0.0, xy)
            L = np.array([hi_x - lo_x, b[1][1] - b[1][0], b[2][1] - b[2][0]])
            cols = lines[i + 8].split()[2:]
            rows = np.array([lines[i + 9 + k].split() for k in range(n)], float)
            rows = rows[np.argsort(rows[:, cols.index("id")])]
            X = rows[:, [cols.index(c) for c in ("xu", "yu", "zu")]]
            out.append((step, xy, L, rows[:, cols.index("mol")].astype(int), X))
            i += 9 + n
        else:
            i += 1
    return out


def deepest_overlap(X, mol, tri, L, xy):
    """The largest winding number of any cell's mesh around any vertex of another cell, over the
    images of the sheared periodic box near it (image (i, j, k) shifts by i Lx + j xy, j Ly,
    k Lz), and the pair (cell, other cell) it belongs to. tri: one cell's triangles (zero-based,
    cells are consecutive blocks of nv atoms in ID order). 1 is a vertex inside another cell, 0
    none (a vertex on the other surface is 1/2)."""
    ids = np.unique(mol)
    nv = len(X) // len(ids)
    C = X.reshape(len(ids), nv, 3)
    cen = C.mean(axis=1)
    rad = np.linalg.norm(C - cen[:, None, :], axis=2).max()
    worst, pair = 0.0, None
    for p in range(len(ids)):
        for q in range(len(ids)):
            if p == q:
                continue
            d = cen[q] - cen[p]
            jz0, jy0 = np.round(d[2] / L[2]), np.round(d[1] / L[1])
            for jz in (jz0 - 1, jz0, jz0 + 1):
                for jy in (jy0 - 1, jy0, jy0 + 1):
                    jx0 = np.round((d[0] - jy * xy) / L[0])
                    for jx in (jx0 - 1, jx0, jx0 + 1):
                        s = np.array([jx * L[0] + jy * xy, jy * L[1], jz * L[2]])
                        if np.linalg.norm(d - s) >= 2.0 * rad:
                            continue
                        Q = C[q] - s
                        # only vertices of p within the other cell's bounding box can be inside it
                        near = np.all((C[p] > Q.min(axis=0)) & (C[p] < Q.max(axis=0)), axis=1)
                        if not near.any():
                            continue
                        w = winding_number(C[p][near], Q, tri).max()
                        if w > worst:
                            worst, pair = w, (int(ids[p]), int(ids[q]))
    return worst, pair
