"""fix bloodlb/ibm: the fluid receives exactly the sum of the vertex forces (the trilinear
weights of a point sum to one), whatever the membrane does.

1. Internal forces only (bonds, area, bending, cell area/volume) on a deformed cell in a periodic
   fluid without shear: the total fluid momentum stays zero to round-off while the cell relaxes.
2. The same with a constant external force F on every vertex (fix addforce): between any two
   outputs the fluid momentum grows by exactly the impulse N F (t2 - t1), to round-off. Its value
   after n >= 1 steps is (n - 1/2) N F dt: Guo forcing adds F dt per collision, and the
   momentum the fluid fix reports, rho u with u = (sum f c + F/2)/rho, is taken on populations
   that already hold the whole of the last step's force, so it is half an impulse behind.
Both on 2 ranks split along y, with the cell across the rank boundary.
"""
import numpy as np
from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args, run_lammps, thermo

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4, name="ico")
DX, DT, STEPS, NV = 0.8, 0.0889, 200, 162
FEXT = np.array([1.0e-3, 2.0e-3, -1.5e-3])
p = {k: (v * 20.0 if k in ("mu0", "kd", "kc", "ka", "kv") else v) for k, v in HEALTHY.items()}


def run(name, extra):
    s = cell_input(mol, p=p, half=9.6, center=(0.3, 0.1, -0.2), mass=1.0)
    s = s.replace("boundary p p p", "boundary p p p\nprocessors 1 2 1")
    s += f"""displace_atoms all random 0.15 0.15 0.15 17 units box
timestep {DT}
fix fl all bloodlb/fluid dx {DX} viscosity 1.2 density 1.0
fix ibm all bloodlb/ibm fluid fl
{extra}
thermo_style custom step f_fl[2] f_fl[3] f_fl[4] pe
thermo_modify format float %.17g
thermo 20
run {STEPS}
"""
    return thermo(run_lammps(a.lmp, a.workdir, s, name, np_=2))[0]


th = run("internal", "")
P = np.stack([th["f_fl[2]"], th["f_fl[3]"], th["f_fl[4]"]], axis=1)
pe = th["PotEng"]
# round-off on the scale of the impulse of the external-force run below
scale = np.linalg.norm(FEXT) * NV * DT
ck.check(pe[-1] < pe[0], f"the deformed cell relaxes: pe {pe[0]:.6g} -> {pe[-1]:.6g}")
ck.check(np.abs(P).max() <= 1e-12 * scale * STEPS,
         f"internal forces only: max |P_fluid| = {np.abs(P).max():.3e} (impulse scale of run 2: "
         f"{scale * STEPS:.3e})")

th = run("external", f"fix push all addforce {FEXT[0]!r} {FEXT[1]!r} {FEXT[2]!r}")
P = np.stack([th["f_fl[2]"], th["f_fl[3]"], th["f_fl[4]"]], axis=1)
n = th["Step"]
J = NV * FEXT * DT
# (step 0 is the state before any force)
err_diff = np.abs(np.diff(P[1:], axis=0) - np.diff(n[1:])[:, None] * J).max()
err_abs = np.abs(P[1:] - (n[1:, None] - 0.5) * J).max()
ck.check(err_diff <= 1e-12 * np.abs(P).max(),
         f"external force: dP between outputs = N F dt dn to {err_diff:.3e} (|P| up to {np.abs(P).max():.4g})")
ck.check(err_abs <= 1e-12 * np.abs(P).max(),
         f"external force: P(n) = (n - 1/2) N F dt to {err_abs:.3e}")
ck.finish()
