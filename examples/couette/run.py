#!/usr/bin/env python3
"""Run the Lees-Edwards Couette example and print the fluid's profile against the analytic one.

The start-up from rest follows u(y,t) = U (y/L - 1/2) + sum_n U/(n pi) sin(2 pi n y/L)
exp(-4 pi^2 n^2 nu t/L^2) (Wagner & Pagonabarraga 2002); by the end it is the linear profile."""
import argparse
import os
import sys

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "python"))
from bloodlb import run_input  # noqa: E402
from vti import read_vti  # noqa: E402  (tools/, found through bloodlb)

ap = argparse.ArgumentParser()
ap.add_argument("--lmp", default=os.path.join(here, "..", "..", "build", "lmp"))
ap.add_argument("--np", type=int, default=1)
a = ap.parse_args()
out = os.path.join(here, "out")
os.makedirs(out, exist_ok=True)
run_input(a.lmp, os.path.join(here, "in.couette"), out, log=os.path.join(out, "log.lammps"), np_=a.np,
          echo=None, show=True)

mu, rho = 1.2, 1.0
nu = mu / rho
for step in (2000, 4000):
    d = read_vti(os.path.join(out, f"couette.{step}.vti"))
    ny = d["density"].shape[1]
    dx = d["spacing"][1]
    L = ny * dx
    U = 1.0e-3 * L
    t = d["time"]
    y = (np.arange(ny) + 0.5) * dx
    n = np.arange(1, 2001)[:, None]
    exact = U * (y / L - 0.5) + (U / (n * np.pi) * np.sin(2 * np.pi * n * y / L)
                                 * np.exp(-4 * np.pi**2 * n**2 * nu * t / L**2)).sum(axis=0)
    ux = d["velocity"][..., 0].mean(axis=(0, 2))
    print(f"\nstep {step}, t = {t:.4g} us, nu t / L^2 = {nu * t / L**2:.3f}, U = {U:.5g} um/us")
    print(f"{'y (um)':>10} {'u_x LB':>14} {'u_x exact':>14} {'error/U':>10}")
    for j in range(0, ny, 2):
        print(f"{y[j]:10.4f} {ux[j]:14.6e} {exact[j]:14.6e} {(ux[j] - exact[j]) / U:10.2e}")
    print(f"max |error| / U = {np.abs(ux - exact).max() / U:.2e}")
print(f"\nVTK fields for ParaView: {out}/couette.*.vti")
