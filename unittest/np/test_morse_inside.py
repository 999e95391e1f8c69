"""fix bloodlb/morse and NPs inside a cell (a rigid 162-vertex RBC; the python winding number and
distance of morsetest are the independent references):

1. NPs placed inside the cell stop the run at setup with one ERROR that gives their number and
   their atom IDs and cell, on 1 rank and on 2 ranks whose boundary cuts the cell (no hang).
2. With 'inside move' they are moved out: afterwards every NP is outside (winding number 0), each
   moved one at r0 from the surface (python distance), the others did not move, and the log
   says how many were moved.
3. The distance is signed: an NP that the membrane passes in one step (the cell moved by fix
   move through an NP at rest, as a large step would carry an NP through the membrane) is 20 nm
   inside; the fix reports the signed distance -20 nm (f_morse[2], = minus the python distance),
   one inside contact (f_morse[6]), the Morse energy of r = -20 nm, and a force of the Morse
   magnitude pointing out of the cell (+z through the top face); an unsigned distance gives
   +20 nm and pushes the NP further in (-z)."""
import re

import numpy as np

from morsetest import (BETA, DE, DT, R0, RIGID_MEMBRANE_SETUP, Checks, mesh_distance, morse_force, parse_args, rbc_mesh,
                       read_dump, run_lammps, thermo, winding_number)

a = parse_args()
ck = Checks()
mol, X, T = rbc_mesh(a, n=4)
Xc = X - X.mean(axis=0)

# NPs: two inside the thick rim, one inside near the dimple, three outside
P = np.array([[2.6, 0.3, 0.1], [-2.4, -1.1, -0.2], [0.9, 0.0, 0.0],
              [5.0, 0.0, 0.0], [0.0, 0.0, 2.0], [-1.0, 4.6, 0.3]])
wn0 = winding_number(P, Xc, T)
inside0 = wn0 > 0.5
ck.check(list(inside0) == [True, True, True, False, False, False],
         f"python winding numbers of the placed NPs: {np.round(wn0, 6).tolist()}")
nv = len(X)
ids_inside = [nv + 1 + k for k in np.nonzero(inside0)[0]]


def script(extra="", procs="* * *", np_atoms=P, move_cell=None, steps=0):
    s = f"""units micro
atom_style bloodlb/membrane
boundary p p p
processors {procs}
atom_modify map array sort 0 0.0
region box block -6 6 -6 6 -4 4
create_box 2 box bond/types 1 angle/types 1 dihedral/types 1 extra/bond/per/atom 10 &
  extra/angle/per/atom 10 extra/dihedral/per/atom 24 extra/special/per/atom 60
molecule rbc {mol}
create_atoms 0 single 0 0 0 mol rbc 4321 rotate 0 0 0 1 units box
"""
    s += "".join(f"create_atoms 2 single {p[0]!r} {p[1]!r} {p[2]!r} units box\n" for p in np_atoms)
    s += RIGID_MEMBRANE_SETUP
    if move_cell is not None:
        s += f"fix mv mem move linear 0 0 {move_cell!r}\n"
        s += f"fix morse np bloodlb/morse membrane mem De {DE!r} beta {BETA} r0 {R0!r} implicit no {extra}\n"
    else:
        s += f"""fix fl all bloodlb/fluid dx 0.333333333333 viscosity 1.2 density 1.0
fix np np bloodlb/np fluid fl temp 310 seed 5 radius 0.05
fix morse np bloodlb/morse membrane mem De {DE!r} beta {BETA} r0 {R0!r} {extra}
"""
    s += f"""fix_modify morse energy yes
variable fx equal fx[{nv + 1}]
variable fy equal fy[{nv + 1}]
variable fz equal fz[{nv + 1}]
thermo_style custom step f_morse f_morse[1] f_morse[2] f_morse[6] v_fx v_fy v_fz
thermo_modify format float %.15g
thermo 1
dump d np custom 1 np.dump id x y z
dump_modify d format float %.17g sort id
run {steps}
"""
    return s


# 1. the ERROR, on 1 and 2 ranks (processors 1 2 1: the boundary y = 0 cuts the cell)
for n, procs in ((1, "* * *"), (2, "1 2 1")):
    out = run_lammps(a.lmp, a.workdir, script(procs=procs), f"inside_error_{n}", np_=n, expect_fail=True)
    err = [l for l in out.splitlines() if l.startswith("ERROR")]
    ids = [int(v) for v in re.findall(r"atom (\d+) in cell", err[0])] if err else []
    ck.check(len(err) == 1 and f"{len(ids_inside)} NP atoms of group 'np' are inside a cell" in err[0]
             and ids == ids_inside and "in cell 1 at" in err[0] and "inside move" in err[0],
             f"{n} rank(s): one ERROR naming the {len(ids_inside)} NPs {ids_inside} inside cell 1: "
             f"{err[0] if err else out[-300:]!r}")

# 2. 'inside move'
out = run_lammps(a.lmp, a.workdir, script("inside move"), "inside_move")
d = read_dump(f"{a.workdir}/np.dump")
Q = np.stack([d["x"], d["y"], d["z"]], 1)
wn = winding_number(Q, Xc, T)
dist = mesh_distance(Q, Xc, T)
moved = np.linalg.norm(Q - P, axis=1)
ck.check(np.all(np.abs(wn) < 1e-9), f"after 'inside move' every NP is outside: winding numbers {np.round(wn, 9).tolist()}")
ck.check(np.allclose(dist[inside0], R0, rtol=0, atol=1e-12),
         f"each moved NP is at r0 = {R0} from the surface: {dist[inside0].tolist()}")
ck.check(np.all(moved[~inside0] == 0.0) and np.all(moved[inside0] > 0.0),
         f"only the NPs that were inside moved (by {np.round(moved, 4).tolist()} um)")
ck.check(f"moved {inside0.sum()} NP atoms from inside cells" in out, "the log says how many were moved")

# 3. the signed distance and the outward force, with the cell moved up through an NP at rest
top = Xc[np.linalg.norm(Xc[:, :2], axis=1) < 1e-9][:, 2].max()    # the pole vertex of the top dimple
v = 0.05 / DT    # the cell moves 50 nm in one step
p1 = np.array([[0.0, 0.0, top + 0.03]])
out = run_lammps(a.lmp, a.workdir, script(np_atoms=p1, move_cell=v, steps=1), "inside_signed")
th = thermo(out)[0]
ref = -mesh_distance(p1, Xc + np.array([0.0, 0.0, 0.05]), T)[0]
ck.check(winding_number(p1, Xc + np.array([0.0, 0.0, 0.05]), T)[0] > 0.5 and abs(ref + 0.02) < 1e-9,
         f"after one step the NP is inside the cell, {ref * 1e3:.3f} nm (python)")
E = np.exp(-BETA * (ref - R0))
U = DE * (1 - E) ** 2
F = morse_force(np.array(ref))
ck.check(abs(th["f_morse[2]"][1] - ref) < 1e-9 and th["f_morse[6]"][1] == 1 and th["f_morse[1]"][1] == 1,
         f"signed contact distance {th['f_morse[2]'][1]!r} (python {ref!r}), one inside contact")
ck.check(abs(th["f_morse"][1] / U - 1) < 1e-9, f"energy {th['f_morse'][1]:.9g} = U(r) {U:.9g}")
ck.check(abs(th["v_fz"][1] / F - 1) < 1e-9 and abs(th["v_fx"][1]) < 1e-9 * F and abs(th["v_fy"][1]) < 1e-9 * F,
         f"force on the NP ({th['v_fx'][1]:.3g}, {th['v_fy'][1]:.3g}, {th['v_fz'][1]:.9g}): outwards (+z), |f(r)| = {F:.9g}")
ck.check("is inside cell 1" in out, "the fix warns that an NP is inside a cell")
ck.finish()
