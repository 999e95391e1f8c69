"""A time step too large for the membrane is reported, not a silent blow-up: the bond that
reaches the WLC divergence l = l_max stops the run with an ERROR naming the bond, the length
and the step (and, in a minimization, points at min_modify dmax), and no NaN is ever printed. At a stable step the same cell conserves energy."""
from mbtest import Checks, cell_input, make_mesh, parse_args, run_lammps, thermo

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4)
BASE = cell_input(mol, center=(0.0, 9.5, 0.0)) + \
    "displace_atoms all random 0.03 0.03 0.03 3 units box\nfix nve all nve\n" \
    "thermo_style custom step pe etotal\nthermo 10\nthermo_modify format float %.12g\n"

for dt in (5.0, 20.0):
    out = run_lammps(a.lmp, a.workdir, BASE + f"timestep {dt}\nrun 2000\n", f"dt{dt:g}", expect_fail=True)
    err = [l for l in out.splitlines() if l.startswith("ERROR")]
    ok = bool(err) and "Bond wlc/pow: bond " in err[0] and ">= l_max" in err[0] and " at step " in err[0]
    ck.check(ok, f"dt = {dt:g}: {err[0] if err else 'no ERROR; tail ' + out[-300:]!r}")
    ck.check("nan" not in out.lower(), f"dt = {dt:g}: no NaN in the output")

# in a minimization the step is set by min_modify dmax, and the message says so
out = run_lammps(a.lmp, a.workdir, BASE.replace("fix nve all nve\n", "") +
                 "min_style fire\nmin_modify dmax 0.5\ntimestep 5.0\nminimize 0 1e-8 2000 4000\n",
                 "min_dmax", expect_fail=True)
err = [l for l in out.splitlines() if l.startswith("ERROR")]
ck.check(bool(err) and ">= l_max" in err[0] and "min_modify dmax" in err[0],
         f"minimize with dmax 0.5: {err[0] if err else 'no ERROR; tail ' + out[-300:]!r}")

out = run_lammps(a.lmp, a.workdir, BASE + "timestep 0.25\nrun 2000\n", "dt0.25")
t = thermo(out)[-1]
drift = abs(t["TotEng"] - t["TotEng"][0]).max() / abs(t["PotEng"][0] - t["PotEng"].min())
ck.check(len(t["Step"]) == 201 and drift < 0.02,
         f"dt = 0.25: 2000 steps, total energy within {drift:.1e} of the start "
         "(relative to the released potential energy)")
ck.finish()
