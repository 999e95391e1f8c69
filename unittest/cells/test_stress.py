"""compute bloodlb/stress: the cells' particle stress -sum (x_i - c) f_i / V.

1. Contract: two capsules (162 vertices, one across the sheared y boundary and the periodic x
   boundary) in a sheared fluid, after 120 steps: the compute's six components equal numpy's
   evaluation from a dump of the same step (unwrapped positions, per-atom forces, molecule
   IDs), to 1e-10 of the largest, on 1 rank and on 2 (processors 1 2 1, the cell across the
   split); a cell pushed by fix addforce (net force) must give the same as numpy about its
   centroid, not about the origin.
2. Physics, a single stiff sphere (642-vertex capsule, radius a = 4 dx, Ca = 0.01, box 8a, Re
   0.01): Batchelor's stresslet of a rigid sphere in simple shear, S_xy = (20/3) pi mu a_h^3
   gdot/2, with a_h the sphere's hydrodynamic radius. The immersed boundary's stencil makes
   a_h larger than the vertices' radius a (by about half a lattice spacing), so a_h is
   measured independently in the same lattice, from the Stokes drag of the same capsule
   pulled through the periodic box (fix addforce on its vertices, the fluid's net force
   balanced by a uniform body force), with Hasimoto's periodic correction U = F / (6 pi mu
   a_h) (1 - 2.837 a_h/L + 4.19 (a_h/L)^3 - 27.4 (a_h/L)^6). The stresslet must then agree
   within 5%: the capsule's O(Ca) deformation, the periodic images at phi = 1% and the
   slow last approach to steady state (0.6% between steps 2400 and 3000) are below that; with
   a in place of a_h it would be 40% off.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, "..", "..", "examples", "capsule_shear")))
import capsule  # noqa: E402
from bloodlb import dump_columns  # noqa: E402
from lbtest import Checks, run_lammps, thermo  # noqa: E402
from mbtest import parse_args  # noqa: E402

a = parse_args()
ck = Checks()

# 1. contract
L, RAD = 16, 3.0
p = capsule.parameters(RAD, 0.1, 2.0e-3 * RAD ** 2 / capsule.MU, level=2)
capsule.write_molecule(os.path.join(a.workdir, "capsule2.mol"), 2, RAD)
head = capsule.scene(p, L, 1.0).split("timestep")[0]
head = head.replace(f"create_atoms 0 single {L / 2} {L / 2} {L / 2} mol cap 1 remap yes units box",
                    "create_atoms 0 single 0.5 0.6 8.0 mol cap 1 remap yes units box\n"
                    "create_atoms 0 single 8.5 9.0 8.0 mol cap 2 remap yes units box")
for np_, grid, push in ((1, "1 1 1", ""), (2, "1 2 1", ""),
                        (1, "1 1 1", "group two molecule 2\nfix push two addforce 1e-4 -2e-4 5e-5\n")):
    tag = f"contract_{np_}{'_push' if push else ''}"
    s = head.replace("processors 1 * *", f"processors {grid}") + f"""timestep 1.0
fix fl all bloodlb/fluid dx 1.0 viscosity {capsule.MU!r} density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl
{push}fix shear all deform 1 xy erate {p['gdot']!r} remap v
compute st all bloodlb/stress
thermo_style custom step c_st[1] c_st[2] c_st[3] c_st[4] c_st[5] c_st[6]
thermo_modify format float %.17g
thermo 120
run 120
write_dump all custom {tag}.dump id mol xu yu zu fx fy fz modify sort id format float %.17g
"""
    out = run_lammps(a.lmp, a.workdir, s, tag, np_=np_)
    t = thermo(out)[-1]
    got = np.array([t[f"c_st[{k}]"][-1] for k in range(1, 7)])
    d = dump_columns(f"{a.workdir}/{tag}.dump")
    X = np.stack([d[c] for c in ("xu", "yu", "zu")], 1)
    F = np.stack([d[c] for c in ("fx", "fy", "fz")], 1)
    S = np.zeros((3, 3))
    for m in (1, 2):
        sel = d["mol"] == m
        r = X[sel] - X[sel].mean(0)
        S += r.T @ F[sel]
    S = -0.5 * (S + S.T) / L ** 3
    want = np.array([S[0, 0], S[1, 1], S[2, 2], S[0, 1], S[0, 2], S[1, 2]])
    err = np.abs(got - want).max() / np.abs(want).max()
    ck.check(err < 1e-10 and np.abs(want).max() > 0, f"{tag}: compute = numpy -sum r f / V to {err:.1e} "
             f"(xy {got[3]:.4e})")

# 2. one stiff sphere: drag -> a_h, shear -> stresslet
A, BOX = 4.0, 32
p = capsule.parameters(A, 0.01, 0.01)
capsule.write_molecule(os.path.join(a.workdir, "capsule3.mol"), 3, A)
ah, u = capsule.hydrodynamic_radius(a.lmp, os.path.join(a.workdir, "drag"), p, BOX)
head = capsule.scene(p, BOX, 1.0).split("timestep")[0]
print(f"drag: U = {u:.6e}, hydrodynamic radius a_h = {ah:.4f} = {ah / A:.4f} a")
ck.check(A < ah < A + 1.0, f"a_h = {ah:.3f} dx between a = {A} and a + 1 dx (the trilinear stencil's reach)")
s = head + f"""timestep 1.0
fix fl all bloodlb/fluid dx 1.0 viscosity {capsule.MU!r} density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl
fix shear all deform 1 xy erate {p['gdot']!r} remap v
compute st all bloodlb/stress
thermo_style custom step c_st[4]
thermo_modify format float %.12g
thermo 100
run 2400
"""
sxy = thermo(run_lammps(a.lmp, a.workdir, s, "shear"))[-1]["c_st[4]"][-1] * BOX ** 3
bat = 20.0 / 3.0 * np.pi * capsule.MU * ah ** 3 * p["gdot"] / 2
ck.check(abs(sxy / bat - 1) < 0.05, f"stresslet S_xy = {sxy:.5e} against Batchelor with a_h: {bat:.5e} "
         f"(ratio {sxy / bat:.4f}, 5%; with a: {sxy / (bat * (A / ah) ** 3):.3f})")
ck.finish()
