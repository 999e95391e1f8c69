"""fix bloodlb/contrast and restart: the fix stores nothing; at every setup (a restart, a new run)
it casts the cells from scratch, which equals its incremental state, so a run resumed from a
restart file written in the middle of a run continues the uninterrupted trajectory as well as it
does without the contrast: a deformed cell in Lees-Edwards shear, 2 ranks (1x2x1), restart file
written at step 40 of 80 by `restart`, within the run (no setup there).

Without the contrast, fix bloodlb/ibm with the fluid does not resume bit for bit today (the
vertices end about 1e-5 apart after 40 steps; not this fix's doing, and not looked into here), so
the test asserts that the contrast adds nothing to that: the resumed run at lambda = 5 is as close
to its uninterrupted run (within twice the distance) as the one without contrast is to its own, the
flagged node counts agree exactly, and the contrast itself moves the vertices by more than a
thousand times that distance (lambda = 5 against no contrast), so flags lost or changed on the
restart would show. (No leak check here: cells.contrast_leak and cells.contrast_volume check.)"""
import numpy as np
from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args, read_dump, run_lammps, thermo

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4, name="ico")
p = {k: (v * 5.0 if k in ("mu0", "kd", "kc", "ka", "kv") else v) for k, v in HEALTHY.items()}
DT, GDOT = 0.0889, 0.02
FIXES = """fix fl all bloodlb/fluid dx 0.8 viscosity 1.2 density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl
fix shear all deform 1 xy erate {gdot} remap v
"""
CONTRAST = """fix ct all bloodlb/contrast fluid fl lambda 5
thermo_style custom step f_ct[1]
thermo 10
"""
END = "write_dump all custom end_{}.dump id xu yu zu modify sort id format float %.17g\n"


def fixes(lam):
    return FIXES.format(gdot=GDOT) + (CONTRAST if lam != 1 else "")


def full(lam, name, restart=""):
    s = cell_input(mol, p=p, half=9.6, center=(0.3, 7.5, 0.2), rot=(30, 1, 0, 0), mass=1.0)
    s = s.replace("boundary p p p", "boundary p p p\nprocessors 1 2 1")
    s += f"timestep {DT}\n" + fixes(lam) + restart + "run 80\n" + END.format(name)
    out = run_lammps(a.lmp, a.workdir, s, name, np_=2)
    d = read_dump(f"{a.workdir}/end_{name}.dump")
    return thermo(out)[-1], np.stack([d[c] for c in ("xu", "yu", "zu")], axis=1)


def resumed(lam, name, restart):
    s = f"""units micro
atom_style bloodlb/membrane
processors 1 2 1
read_restart {restart}
special_bonds lj/coul 0 1 1
comm_modify cutoff 4.0
atom_modify sort 0 0.0
fix cell all bloodlb/cell ka {p['ka']} kv {p['kv']}
fix_modify cell energy yes
""" + fixes(lam) + "run 40\n" + END.format(name)
    out = run_lammps(a.lmp, a.workdir, s, name, np_=2)
    d = read_dump(f"{a.workdir}/end_{name}.dump")
    return thermo(out)[-1], np.stack([d[c] for c in ("xu", "yu", "zu")], axis=1)


t_full, x_full = full(5, "full", restart="restart 40 mid.*.restart\n")
t_res, x_res = resumed(5, "resumed", "mid.40.restart")
_, x_one = full(1, "lambda1", restart="restart 40 mid1.*.restart\n")
_, x_one_res = resumed(1, "resumed1", "mid1.40.restart")
base = np.abs(x_one_res - x_one).max()
err = np.abs(x_res - x_full).max()
eff = np.abs(x_one - x_full).max()
ck.check(err <= 2 * base + 1e-12, f"resumed at step 40: vertex positions at step 80 agree to {err:.2e}; "
         f"without contrast {base:.2e}")
ck.check(eff >= 1e3 * max(err, base), f"lambda = 5 against no contrast moves the vertices by {eff:.2e}")
ck.check(t_res["f_ct[1]"][-1] == t_full["f_ct[1]"][-1],
         f"flagged nodes at step 80: {t_res['f_ct[1]'][-1]:.0f} resumed, {t_full['f_ct[1]'][-1]:.0f} uninterrupted")
ck.finish()
