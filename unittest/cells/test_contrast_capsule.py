"""fix bloodlb/contrast on a capsule in shear (qualitative, issue 10's lambda dependence): a
spherical capsule (a 162-vertex geodesic sphere of radius a = 4 dx, bonds only: bond wlc/pow, no
bending, no global area or volume term), two-way coupled by fix bloodlb/ibm, in Lees-Edwards
shear at Ca = eta gamma_dot a / mu0 = 0.2, run for 6 strain units at lambda = 1 (no contrast) and
lambda = 5. A more viscous interior resists the tank-treading flow inside the capsule: the
boundary-integral and finite-element studies (e.g. Ramanujan & Pozrikidis 1998, Foessel et al. 2011) show the steady Taylor
deformation D and the inclination to the flow both decrease with lambda at a given Ca. The test
asserts that ordering on the means over the last two strain units, each difference beyond the
spread of the averaged values (their max - min over those two strain units), and that both runs
have settled (the mean of the last strain unit within 5% of the one before). The numbers go to
doc/viscosity_contrast.rst; the quantitative comparison at lambda = 1 is examples/capsule_shear."""
import os

import numpy as np
from celltest import icosphere
from mbtest import HEALTHY, Checks, cell_input, parse_args, run_lammps, thermo

a = parse_args()
ck = Checks()
DX, ETA, HALF, A, CA = 0.5, 1.2, 6.0, 2.0, 0.2
DT = DX * DX / (6 * ETA)          # tau = 1 (plasma); tau_in = 3 at lambda = 5
GDOT = 2e-3 / DT                  # 2e-3 per lattice step
MU0 = ETA * GDOT * A / CA
STRAIN = 6.0
STEPS = int(round(STRAIN / (GDOT * DT)))
EVERY = 50

x, tri = icosphere(2)
x = x * A
edges = sorted({tuple(sorted((int(t[i]), int(t[(i + 1) % 3])))) for t in tri for i in range(3)})
mol = "capsule.mol"
with open(os.path.join(a.workdir, mol), "w") as f:
    f.write(f"# spherical capsule, radius {A}\n\n{len(x)} atoms\n{len(edges)} bonds\n{len(tri)} angles\n\nCoords\n\n")
    f.write("".join(f"{i + 1} {p[0]!r} {p[1]!r} {p[2]!r}\n" for i, p in enumerate(x)))
    f.write("\nTypes\n\n" + "".join(f"{i + 1} 1\n" for i in range(len(x))))
    f.write("\nBonds\n\n" + "".join(f"{k + 1} 1 {i + 1} {j + 1}\n" for k, (i, j) in enumerate(edges)))
    f.write("\nAngles\n\n" + "".join(f"{k + 1} 1 {t[0] + 1} {t[1] + 1} {t[2] + 1}\n" for k, t in enumerate(tri)))
print(f"Ca = {CA}, gamma_dot = {GDOT:.4g}/us, mu0 = {MU0:.4g}, {STEPS} steps, Re = {GDOT * A * A / ETA:.3f}, "
      f"mu0 dt / (eta dx) = {MU0 * DT / (ETA * DX):.3f}")


def run(lam):
    s = cell_input(mol, terms=("bond",), p=dict(HEALTHY, mu0=MU0), half=HALF, center=(0.1, 0.2, 0.3), mass=1.0)
    s += f"""timestep {DT}
fix fl all bloodlb/fluid dx {DX} viscosity {ETA} density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl
fix shear all deform 1 xy erate {GDOT} remap v
"""
    if lam != 1:
        s += f"fix ct all bloodlb/contrast fluid fl lambda {lam}\n"
    s += f"""compute c all bloodlb/cell
thermo_style custom step c_c[1][15] c_c[1][16]
thermo_modify format float %.10g
thermo {EVERY}
run {STEPS}
"""
    t = thermo(run_lammps(a.lmp, a.workdir, s, f"capsule_lambda{lam}"))[-1]
    strain = t["Step"] * GDOT * DT
    return strain, t["c_c[1][15]"], t["c_c[1][16]"]


res = {}
for lam in (1, 5):
    strain, D, th = run(lam)
    last2 = strain > STRAIN - 2.0
    last, prev = strain > STRAIN - 1.0, (strain > STRAIN - 2.0) & (strain <= STRAIN - 1.0)
    res[lam] = dict(D=D[last2].mean(), th=th[last2].mean(), Dspread=np.ptp(D[last2]), thspread=np.ptp(th[last2]))
    print(f"lambda = {lam}: D = {res[lam]['D']:.4f} (spread {res[lam]['Dspread']:.4f}), inclination "
          f"{res[lam]['th']:.2f} deg (spread {res[lam]['thspread']:.2f})")
    for name, v in (("D", D), ("inclination", th)):
        m1, m0 = v[last].mean(), v[prev].mean()
        ck.check(abs(m1 / m0 - 1) <= 0.05, f"lambda = {lam}: {name} settled: last strain unit {m1:.4f}, the one "
                 f"before {m0:.4f} (5%)")
dD = res[1]["D"] - res[5]["D"]
dth = res[1]["th"] - res[5]["th"]
ck.check(dD > res[1]["Dspread"] + res[5]["Dspread"],
         f"D drops with lambda: {res[1]['D']:.4f} at 1, {res[5]['D']:.4f} at 5 (by {dD:.4f}, beyond the spreads)")
ck.check(dth > res[1]["thspread"] + res[5]["thspread"],
         f"inclination drops with lambda: {res[1]['th']:.2f} deg at 1, {res[5]['th']:.2f} deg at 5 (by {dth:.2f})")
ck.finish()
