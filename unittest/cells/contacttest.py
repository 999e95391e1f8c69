"""Shared set-up of the fix bloodlb/contact drivers (unittest/cells/test_contact*.py): two cells
from the mesh tool facing each other across the periodic and sheared (y) boundary of a tilted
box, written as molecule files with the actual coordinates; a rigid membrane (zero bonded styles
keep the topology the fix reads). Mesh reading, distances and the winding number come from
unittest/np/morsetest.py."""
import os

import numpy as np

import bloodlb
import morsetest
from morsetest import Checks, mesh_distance, read_dump, read_mol, run_lammps, winding_number  # noqa: F401


def parse_args():
    """--lmp, --workdir and --rbc-mesh (ctest passes the mesh tool to every cells test)."""
    return bloodlb.parse_args(("--rbc-mesh", "the mesh tool"))


DX = 1.0 / 3.0       # the paper's lattice spacing: the contact range
EPS = 1.0e-3         # strength (units micro: 1e-3 pg um^2/us^2 = 1e-18 J, ~230 kT)
BOX = "region box prism -8 8 -6 6 -6 6 3.0 0 0"


def rot(axis, ang):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(ang) * K + (1 - np.cos(ang)) * K @ K


def gap(XA, XB, T):
    """smallest vertex-surface distance between the two cells (both ways)"""
    return min(mesh_distance(XB, XA, T).min(), mesh_distance(XA, XB, T).min())


def two_cells(a, n=4, g0=0.12, noise=0.03, seed=1, centre=(-8.0, -6.0, -6.0)):
    """Cell A below and cell B above the plane y = centre[1], axes along y, B slightly turned,
    vertices moved at random by up to `noise`, at the smallest gap g0 (bisection). Returns the
    molecule file names and both coordinate sets."""
    mol, X, T = morsetest.rbc_mesh(a, n=n)
    rng = np.random.default_rng(seed)
    X = X - X.mean(axis=0)
    R = rot([1, 0, 0], -np.pi / 2)    # disc axis z -> y
    XA = X @ R.T + rng.uniform(-noise, noise, X.shape)
    XB = X @ (rot(rng.normal(size=3), 0.15) @ R).T + rng.uniform(-noise, noise, X.shape)
    c = np.asarray(centre, float)
    lo, hi = 0.0, 6.0
    for _ in range(60):
        D = 0.5 * (lo + hi)
        g = gap(XA, XB + [0, D, 0], T)
        lo, hi = (D, hi) if g < g0 else (lo, D)
    D = 0.5 * (lo + hi)
    XA = XA + c - [0, 0.5 * D, 0]
    XB = XB + c + [0, 0.5 * D, 0]
    src = open(os.path.join(a.workdir, mol)).read().splitlines()
    names = []
    for name, Y in (("cellA", XA), ("cellB", XB)):
        i = src.index("Coords") + 2
        out = src[:i] + [f"{k + 1} {y[0]!r} {y[1]!r} {y[2]!r}" for k, y in enumerate(Y)] + src[i + len(Y):]
        with open(os.path.join(a.workdir, name + ".mol"), "w") as f:
            f.write("\n".join(out) + "\n")
        names.append(name + ".mol")
    return names, XA, XB, T


def header(names, XA, XB, procs="* * *", newton="on", box=BOX):
    s = f"""units micro
atom_style bloodlb/membrane
boundary p p p
newton on {newton}
processors {procs}
atom_modify map array sort 0 0.0
{box}
create_box 2 box bond/types 1 angle/types 1 dihedral/types 1 extra/bond/per/atom 10 &
  extra/angle/per/atom 10 extra/dihedral/per/atom 24 extra/special/per/atom 60
"""
    for k, (name, Y) in enumerate(zip(names, (XA, XB))):
        c = Y.mean(axis=0)
        s += f"molecule m{k} {name}\n"
        s += f"create_atoms 0 single {c[0]!r} {c[1]!r} {c[2]!r} mol m{k} {4321 + k} rotate 0 0 0 1 remap yes units box\n"
    return s + morsetest.RIGID_MEMBRANE_SETUP
