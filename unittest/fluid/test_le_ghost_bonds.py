"""Bonded forces across the sheared boundary see their ghost images at the tilt of the step.

LAMMPS computes the forces of t + dt before fix deform moves the box to t + dt, so without
fix bloodlb/fluid's post_integrate the ghost image of an atom across the sheared y boundary
lags one step's slide, U dt, behind, and a bond spanning the boundary feels a spurious stretch.
Lees-Edwards shear is homogeneous, so a bond spanning the boundary and the same bond inside the
box, both carried by the affine flow (fix nve, velocities gamma_dot (y - y_c), a weak harmonic
bond), must have the same energy at every step, to round-off, including the step fix deform
flips the box (its pre_exchange sets the tilt of t again there, and the fluid fix's pre_neighbor
advances it and the ghosts made across the boundary). Without the advance the two energies differ
by up to 0.16 of the largest bond energy over the run (0.066 on the flip step alone). On 1 rank and on 2 ranks split along y
(the spanning bond then crosses ranks too)."""
import numpy as np
from lbtest import Checks, parse_args, run_lammps, thermo

a = parse_args()
w = a.workdir
ck = Checks()
L, LZ, ERATE, DT, STEPS = 10.0, 6.0, 0.01, 0.1, 600
YC = L / 2


def script(spanning):
    # pair A spans the sheared boundary: atom 1 near the top, atom 2 near the bottom (its image
    # sits at y = L + 0.2); pair B is the same bond inside the box. Only one of them is bonded.
    atoms = [(4.0, L - 0.2), (4.3, 0.2), (4.0, 5.0), (4.3, 5.4)]
    lines = [f"create_atoms 1 single {x} {y} 3.0" for x, y in atoms]
    vel = [f"set atom {i + 1} vx {ERATE * (y - YC)!r}" for i, (x, y) in enumerate(atoms)]
    bond = "1 2" if spanning else "3 4"
    return f"""units lj
atom_style bond
boundary p p p
region box prism 0 {L} 0 {L} 0 {LZ} 0 0 0
create_box 1 box bond/types 1 extra/bond/per/atom 1 extra/special/per/atom 1
mass 1 1.0
""" + "\n".join(lines + vel) + f"""
create_bonds single/bond 1 {bond}
bond_style harmonic
bond_coeff 1 1e-3 0.5
special_bonds lj/coul 0 1 1
comm_modify cutoff 2.0
neighbor 0.5 bin
neigh_modify every 1 delay 0 check yes
timestep {DT}
fix fl all bloodlb/fluid dx 1.0 tau 0.8
fix sh all deform 1 xy erate {ERATE} remap v
fix nve all nve
thermo_style custom step xy ebond
thermo_modify format float %.17g
thermo 1
run {STEPS}
"""


res = {}
for np_ in (1, 2):
    for spanning in (True, False):
        out = run_lammps(a.lmp, w, script(spanning), f"{'span' if spanning else 'inside'}_np{np_}", np_=np_)
        res[(np_, spanning)] = thermo(out)[-1]

for np_ in (1, 2):
    A, B = res[(np_, True)], res[(np_, False)]
    ea, eb = A["E_bond"], B["E_bond"]
    scale = np.abs(eb).max()
    flips = np.nonzero(np.abs(np.diff(A["Xy"])) > L / 2)[0] + 1    # thermo rows after a flip
    ck.check(len(flips) == 1, f"{np_} rank(s): the box flipped once (at step {A['Step'][flips]})")
    rel = np.abs(ea - eb) / scale
    ck.check(rel.max() < 1e-9, f"{np_} rank(s): spanning and inner bond energies agree at every step "
             f"(max relative difference {rel.max():.1e}, on the flip step {rel[flips].max():.1e}; bond "
             f"energy up to {scale:.2e})")
    # the bond was strained: the test would see a lag of U dt (a relative stretch of ~2%)
    ck.check(scale > 1e-7, f"{np_} rank(s): the affine flow stretched the bond (energy {scale:.2e})")
for spanning in (True, False):
    d = np.abs(res[(1, spanning)]["E_bond"] - res[(2, spanning)]["E_bond"]).max() / scale
    ck.check(d < 1e-12, f"{'spanning' if spanning else 'inner'} bond: 1 vs 2 ranks agree ({d:.1e})")
ck.finish()
