#!/usr/bin/env python3
"""single() of bond wlc/pow and angle bloodlb/area where the references come from x0.

LAMMPS's drivers test single() only in atom_style molecular, which has no x0, so the
membrane YAML files skip it (the fourmol ones with fixed l0/A0 cover that branch). Here the
membrane system of the YAML tests is run with compute bond/local and angle/local, which call
single() per bond and per angle: their sums must equal the styles' energies from compute(),
before and after a few MD steps (the cell straddles the periodic boundary, so single() sees
the bond partners through closest_image / minimum_image)."""
import argparse
import os
import re
import sys

from bloodlb import run_lammps

ap = argparse.ArgumentParser()
ap.add_argument("--lmp", required=True)
ap.add_argument("--inputs", required=True, help="folder with in.membrane and data.membrane")
ap.add_argument("--workdir", required=True)
args = ap.parse_args()
os.makedirs(args.workdir, exist_ok=True)

script = f"""
variable input_dir index {args.inputs}
include {args.inputs}/in.membrane
# read with zero styles (the data file's coefficients are theirs), then switch
bond_style wlc/pow
bond_coeff 1 mu0 1.0 kBT 0.1
bond_coeff 2 mu0 2.5 kBT 0.2 x0 0.4 m 2.5
angle_style bloodlb/area
angle_coeff 1 kd 5.0
angle_coeff 2 kd 12.0
compute bl all bond/local engpot
compute bs all reduce sum c_bl
compute al all angle/local eng
compute as all reduce sum c_al
fix 1 all nve
thermo_style custom step ebond eangle c_bs c_as
thermo_modify format float %.17g norm no
thermo 5
run 10
"""
out = run_lammps(args.lmp, args.workdir, script, "single")
rows = re.findall(r"^\s*(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", out, re.M)
rows = [r for r in rows if r[0] in ("0", "5", "10")]
if len(rows) != 3:
    print(out[-3000:])
    sys.exit("expected thermo rows at steps 0, 5, 10")
worst = 0.0
for step, eb, ea, sb, sa in rows:
    eb, ea, sb, sa = map(float, (eb, ea, sb, sa))
    rb, ra = abs(sb - eb) / abs(eb), abs(sa - ea) / abs(ea)
    worst = max(worst, rb, ra)
    print(f"step {step}: bond compute {eb:.15g} single {sb:.15g} (rel {rb:.1e}); "
          f"angle compute {ea:.15g} single {sa:.15g} (rel {ra:.1e})")
    if not (eb > 0 and ea > 0):
        sys.exit("energies must be positive for this stretched cell")
if worst > 1e-12:
    sys.exit(f"single() disagrees with compute(): relative {worst:.2e} > 1e-12")
print(f"ok: max relative difference {worst:.1e}")
