"""compute bloodlb/stress with 'fluid': the fluid's mean viscous stress with each node's own
viscosity, in a layered Couette flow under Lees-Edwards shear whose steady state is analytic.

A closed cuboid 'cell' (8 vertices, 12 triangles as angles) reaching past the periodic x and z
extent and spanning 8 < y < 24 of a 4 x 32 x 4 lattice makes fix bloodlb/contrast flag the 16
node layers between as cytoplasm: a slab of viscosity lambda mu between plasma layers, the
vertices held still (no integrator, no coupling). In the steady state the shear stress is
uniform and the two layers act in series, sigma_xy = U / (h_in / (lambda mu) + h_out / mu),
U = gdot L_y. Checks:
1. lambda = 5: the compute's fluid sigma_xy (its 10th value) equals the series law to 1e-9
   (BGK is exact for the piecewise-linear profile; the start's transient has decayed to ~1e-11);
   a stress counting every node with the plasma's viscosity would be 1/3 low, so the check
   fails unless each node's own viscosity enters. sigma_xz and sigma_yz vanish (z -> -z), and
   the particle part (no membrane forces) is zero.
2. lambda = 1 through the contrast fix equals no contrast fix bit for bit (all 12 values and the
   fluid's own outputs), and both give mu gdot to 1e-9 (plain Couette flow).
3. The compute does not change the trajectory: the fluid's outputs with and without it are the
   same bits.
4. 2 ranks (processors 1 2 1: the split at y = 16, through the slab) agree with 1 rank to 1e-12.
5. fix ave/time (scheduled on its own steps) reads the same value as thermo at the end.
6. Bad input: an unknown keyword, a missing or wrong fluid fix ID, each one ERROR naming it.
"""
import os

import numpy as np
from celltest import parse_args, write_data
from lbtest import Checks, run_lammps, thermo

a = parse_args()
ck = Checks()
NX, NY, NZ, Y0, Y1 = 4, 32, 4, 8.0, 24.0
GDOT, TAU, STEPS = 1.0e-3, 1.0, 4000
MU = (TAU - 0.5) / 3.0    # dx = dt = rho = 1

# the cuboid: x and z one spacing beyond the box on each side, y from Y0 to Y1
c = np.array([[x, y, z] for x in (-1.0, NX + 1.0) for y in (Y0, Y1) for z in (-1.0, NZ + 1.0)])
quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
tri = [t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]
write_data(os.path.join(a.workdir, "slab.data"), [{"x": c, "tri": tri}], ((NX, NY, NZ), 0.0))


def run(name, lam=None, compute=True, procs="1 1 1", nranks=1, extra=""):
    s = f"""units lj
atom_style full
boundary p p p
processors {procs}
read_data slab.data
angle_style zero
angle_coeff *
comm_modify cutoff 18.0
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau {TAU} init couette
fix shear all deform 1 xy erate {GDOT} remap v
"""
    if lam is not None:
        s += f"fix ct all bloodlb/contrast fluid fl lambda {lam}\n"
    cols = "f_fl[1] f_fl[2] f_fl[3] f_fl[4] f_fl[5] f_fl[8]"
    if compute:
        s += "compute st all bloodlb/stress fluid fl\n"
        s += f"fix av all ave/time 1 1 {STEPS // 4} c_st[10]\n"
        cols += " " + " ".join(f"c_st[{k}]" for k in range(1, 13)) + " f_av"
    s += f"thermo_style custom step {cols}\nthermo_modify format float %.17g\nthermo {STEPS // 4}\n"
    s += extra + f"run {STEPS}\n"
    return thermo(run_lammps(a.lmp, a.workdir, s, name, np_=nranks, timeout=300))[-1]


U = GDOT * NY
h_in = Y1 - Y0
series = U / (h_in / (5 * MU) + (NY - h_in) / MU)

t5 = run("lam5", 5)
s10 = t5["c_st[10]"][-1]
ck.check(abs(s10 / series - 1) < 1e-9,
         f"lambda 5: fluid sigma_xy {s10:.12g} vs the series law {series:.12g} "
         f"({s10 / series - 1:+.1e}); one viscosity everywhere gives {MU * GDOT:.6g}")
others = max(abs(t5[f"c_st[{k}]"][-1]) for k in (11, 12))
ck.check(others < 1e-12 * series, f"lambda 5: sigma_xz and sigma_yz vanish (largest {others:.1e}; z -> -z symmetry)")
print("normal components (BGK's O(gdot^2) normal stresses): " +
      ", ".join(f"{n} {t5[f'c_st[{k}]'][-1]:.3e}" for n, k in (("xx", 7), ("yy", 8), ("zz", 9))))
part = max(abs(t5[f"c_st[{k}]"][-1]) for k in range(1, 7))
ck.check(part == 0.0, f"lambda 5: particle stress {part:.1e} (no membrane forces)")
ck.check(t5["f_av"][-1] == s10, f"fix ave/time on its own steps reads {t5['f_av'][-1]:.17g}, thermo {s10:.17g}")

t1 = run("lam1", 1)
t0 = run("none")
same = all(np.array_equal(t1[k], t0[k]) for k in t0)
ck.check(same, "lambda 1 through fix bloodlb/contrast equals no contrast fix bit for bit "
         f"(every thermo column at every output step; sigma_xy {t0['c_st[10]'][-1]:.17g} vs {t1['c_st[10]'][-1]:.17g})")
ck.check(abs(t0["c_st[10]"][-1] / (MU * GDOT) - 1) < 1e-9,
         f"no contrast: fluid sigma_xy {t0['c_st[10]'][-1]:.12g} = mu gdot {MU * GDOT:.12g}")

tn = run("nocompute", 5, compute=False)
fl = ["f_fl[1]", "f_fl[2]", "f_fl[3]", "f_fl[4]", "f_fl[5]", "f_fl[8]"]
ck.check(all(np.array_equal(tn[k], t5[k]) for k in fl),
         "the compute leaves the fluid's trajectory bit for bit as it is without it")

t2 = run("lam5_np2", 5, procs="1 2 1", nranks=2)
d = max(abs(t2[f"c_st[{k}]"][-1] - t5[f"c_st[{k}]"][-1]) for k in range(7, 13))
ck.check(d < 1e-12 * series, f"2 ranks (1x2x1, split through the slab) vs 1: largest difference {d:.1e}")

for name, line, expect in [
        ("bad_key", "compute st all bloodlb/stress fluids fl", "Compute bloodlb/stress: unknown keyword 'fluids'"),
        ("bad_noid", "compute st all bloodlb/stress fluid", "Compute bloodlb/stress: 'fluid' expects 1 value"),
        ("bad_fix", "compute st all bloodlb/stress fluid nope", "Compute bloodlb/stress: fluid fix 'nope' does not exist"),
        ("bad_style", "compute st all bloodlb/stress fluid shear", "Compute bloodlb/stress: fix 'shear' is a deform, not a bloodlb/fluid")]:
    s = f"""units lj
atom_style full
boundary p p p
read_data slab.data
angle_style zero
angle_coeff *
comm_modify cutoff 3.0
fix fl all bloodlb/fluid dx 1.0 tau {TAU}
fix shear all deform 1 xy erate {GDOT} remap v
{line}
thermo_style custom step c_st[1]
run 0
"""
    ck.error(a.lmp, a.workdir, s, name, expect)
ck.finish()
