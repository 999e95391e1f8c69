#!/usr/bin/python3
"""Relative viscosity of a dilute suspension of stiff capsules against Einstein.

N capsules (642-vertex spheres of vertex radius a = 4 dx, Ca = 0.01, the scene of
examples/capsule_shear/capsule.py) at random non-overlapping positions in a periodic box,
Lees-Edwards shear at Re = 0.01, lambda = 1, fix bloodlb/contact against overlaps. The
particle stress from compute bloodlb/stress gives eta_r = 1 + sigma^p_xy / (mu gdot), compared
with Einstein's 1 + 5/2 phi (and Batchelor & Green's + 5.2 phi^2) at the hydrodynamic volume
fraction phi_h = N 4/3 pi a_h^3 / V, a_h the capsule's radius measured from its Stokes drag
(capsule.hydrodynamic_radius), and at the vertices' phi for comparison.

  run.py [--n 4] [--box 32] [--steps 3000] [--seed 3]
The log of the default run is kept here; the scratch files go to build/suspension.
"""
import argparse
import datetime
import os
import shutil
import sys

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))
sys.path.insert(0, os.path.join(root, "examples", "capsule_shear"))
import capsule  # noqa: E402
from bloodlb import run_lammps, thermo  # noqa: E402


def place(n, box, rad, gap, rng):
    """n centres in the periodic cube, every pair (minimum image) at least 2 rad + gap apart,
    and every centre at least rad + gap from the sheared y boundary (whose ghost images lag a
    step, doc/cells_validation.rst)."""
    pts = []
    while len(pts) < n:
        p = rng.uniform(0, box, 3)
        if not (rad + gap < p[1] < box - rad - gap):
            continue
        if all(np.linalg.norm((p - q + box / 2) % box - box / 2) >= 2 * rad + gap for q in pts):
            pts.append(p)
    return np.array(pts)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--lmp", default=os.path.join(root, "build", "lmp"))
    ap.add_argument("--scratch", default=os.path.join(root, "build", "suspension"))
    ap.add_argument("--n", type=int, default=4)
    ap.add_argument("--box", type=int, default=32)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=3)
    a = ap.parse_args()
    A = 4.0
    p = capsule.parameters(A, 0.01, 0.01)
    ah, _ = capsule.hydrodynamic_radius(a.lmp, os.path.join(a.scratch, "drag"), p, 8 * int(A))
    work = os.path.join(a.scratch, "shear")
    os.makedirs(work, exist_ok=True)
    capsule.write_molecule(os.path.join(work, "capsule3.mol"), 3, A)
    c = place(a.n, a.box, A, 1.5, np.random.default_rng(a.seed))
    head = capsule.scene(p, a.box, 1.0).split("timestep")[0]
    head = head.replace(f"create_atoms 0 single {a.box / 2} {a.box / 2} {a.box / 2} mol cap 1 remap yes units box",
                        "\n".join(f"create_atoms 0 single {x!r} {y!r} {z!r} mol cap {k + 1} remap yes units box"
                                  for k, (x, y, z) in enumerate(c)))
    s = head + f"""timestep 1.0
fix fl all bloodlb/fluid dx 1.0 viscosity {capsule.MU!r} density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl
fix touch all bloodlb/contact strength 1e-4
fix shear all deform 1 xy erate {p['gdot']!r} remap v
compute st all bloodlb/stress
thermo_style custom step c_st[4] f_touch
thermo_modify format float %.10g
thermo 100
run {a.steps}
"""
    out = run_lammps(a.lmp, work, s, "suspension")
    stamp = datetime.date.today().strftime("%d%b%y")
    shutil.copy(os.path.join(work, "log.suspension"), os.path.join(here, f"log.{stamp}.suspension.g++.1"))
    t = thermo(out)[-1]
    n3 = len(t["Step"]) // 3
    sxy = t["c_st[4]"][-n3:].mean()
    eta = 1 + sxy / (capsule.MU * p["gdot"])
    V = a.box ** 3
    phi_h, phi_a = a.n * 4 / 3 * np.pi * ah ** 3 / V, a.n * 4 / 3 * np.pi * A ** 3 / V
    print(f"{a.n} capsules, box {a.box}^3, a = {A} dx, a_h = {ah:.3f} dx (drag), Ca 0.01, Re 0.01, "
          f"{a.steps} steps (last third averaged)")
    print(f"phi_h = {phi_h:.4f} (vertex radius: {phi_a:.4f})")
    print(f"eta_r = {eta:.4f}   (eta_r - 1 = {eta - 1:.4f})")
    print(f"Einstein 1 + 2.5 phi_h = {1 + 2.5 * phi_h:.4f}; + 5.2 phi_h^2 = {1 + 2.5 * phi_h + 5.2 * phi_h ** 2:.4f}; "
          f"with the vertex phi: {1 + 2.5 * phi_a:.4f}")
    print(f"(eta_r - 1) / (2.5 phi_h) = {(eta - 1) / (2.5 * phi_h):.4f}")


if __name__ == "__main__":
    main()
