#!/usr/bin/env python3
"""Measure the lattice self-mobility constant g of fix bloodlb/np's two-way coupling.

A point particle that pushes the fluid with force F through the trilinear spreading is carried
along by the flow of its own force: at steady state its velocity is v = F (1/zeta + mu_self)
with, on this lattice, mu_self = 1/(g eta dx) in an unbounded fluid (Ahlrichs & Duenweg 1999).
In a periodic cube of side L whose net force is balanced by a uniform body force, a point
force's self-mobility is lower by Hasimoto's 2.837/(6 pi eta L), so

    1/(g eta dx) = v/F - 1/zeta + 2.837/(6 pi eta L).

The tool drags one particle (fix addforce, no noise to speak of, no friction correction:
friction_g none) along a direction that crosses the lattice cells obliquely, so that the
average over the run is the average over sub-lattice positions, in cubes of several sizes,
and prints g for each and their mean.

  lattice_friction.py --lmp build/lmp [--sizes 16 24 32] [--tau 1.0] [--steps 20000]
"""
import argparse
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from bloodlb import HASIMOTO, read_dump, run_lammps  # noqa: E402


def run(lmp, L, tau, steps, workdir, np_=1):
    mu = (tau - 0.5) / 3.0      # lattice units: dx = dt = rho = 1
    a = 0.3                     # bare radius; enters only through the known 1/zeta
    F = 2e-4 * np.array([1.0, 0.6180339887, 0.3819660113])
    V = float(L) ** 3
    script = f"""units lj
atom_style atomic
boundary p p p
region box block 0 {L} 0 {L} 0 {L}
create_box 1 box
create_atoms 1 single 0.37 0.21 0.13
mass 1 1.0
timestep 1.0
comm_modify cutoff 1.0
fix fl all bloodlb/fluid dx 1.0 tau {tau} density 1.0 force {-F[0] / V!r} {-F[1] / V!r} {-F[2] / V!r}
fix np all bloodlb/np fluid fl temp 1e-300 seed 1 radius {a} coupling two-way friction_g none
fix push all addforce {F[0]!r} {F[1]!r} {F[2]!r}
dump d all custom {steps // 40} dump.drag id xu yu zu
dump_modify d format float %.16g
thermo {steps // 4}
run {steps}
"""
    try:
        run_lammps(lmp, workdir, script, f"drag{L}", np_=np_)
    except RuntimeError as e:
        sys.exit(str(e))
    steps_, X = read_dump(os.path.join(workdir, "dump.drag"))
    rows = np.column_stack([steps_, X[:, 0, :]])
    second = rows[len(rows) // 2:]   # after the box-scale flow has developed (L^2/nu steps)
    v = np.array([np.polyfit(second[:, 0], second[:, 1 + d], 1)[0] for d in range(3)])
    Fn = np.linalg.norm(F)
    mob = v @ F / Fn**2
    zeta = 6 * np.pi * mu * a
    mu_self = mob - 1 / zeta + HASIMOTO / (6 * np.pi * mu * L)
    return 1.0 / (mu * mu_self), mob, zeta


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--sizes", type=int, nargs="+", default=[16, 24, 32])
    ap.add_argument("--tau", type=float, default=1.0)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--workdir", default=None)
    a = ap.parse_args()
    wd = a.workdir or tempfile.mkdtemp(prefix="lattice_friction.")
    os.makedirs(wd, exist_ok=True)
    gs = []
    for L in a.sizes:
        g, mob, zeta = run(a.lmp, L, a.tau, a.steps, wd)
        gs.append(g)
        print(f"L = {L:3d}: mobility {mob:.6g} (bare 1/zeta {1 / zeta:.6g}), g = {g:.4f}")
    print(f"g = {np.mean(gs):.4f} (spread {np.ptp(gs):.4f} over L = {a.sizes}, tau = {a.tau})")
    return gs


if __name__ == "__main__":
    main()
