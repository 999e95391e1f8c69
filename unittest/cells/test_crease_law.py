"""A crease under a sustained load: the fold that stopped the crowded blood scene
(doc/blood_scene.rst, "Why 10 strains"), reduced to one edge of dihedral_style bloodlb/bending.

Two flat triangles (i,j,k), (k,j,l) share the edge j-k along x; j, k, l are fixed, the wing i is
held at its distance from the edge by two stiff bonds, and a constant torque tau about the edge
(fix addforce, always tangent to the wing's circle) turns it against the bending energy, with
friction (fix viscous) so it comes to rest where the bending torque dU/dd equals tau (d the
crease, theta - theta0 with theta0 = 0). Closed forms (core/membrane.h):
  cos (Fedosov): dU/dd = k_b sin d         -> rest at asin(tau/k_b), none for tau > k_b: the wing
                                              turns over (a fold) whatever the friction
  tan:           dU/dd = 4 k_b sin d / (1 + cos d)^2 -> a rest angle for every tau
Asserted: below k_b both laws rest at their closed-form angles; at tau = 1.5 k_b and 6 k_b the
cosine law folds (the wing passes 180 degrees) and the tangent law rests at its closed-form
angle (59.1 and 101.0 degrees). The last assertion fails without the tangent law: this is the
mechanism that ended the demo scene's longer runs."""
import math
import os

import numpy as np

from celltest import Checks, parse_args, run_lammps, thermo

a = parse_args()
ck = Checks()
H = math.sqrt(3) / 2          # the wing's distance from the edge
KB = 1.0                      # k_b = 2 k_c / sqrt(3)
KC = KB * math.sqrt(3) / 2

DATA = f"""crease (test_crease_law.py)

4 atoms
2 bonds
1 dihedrals
1 atom types
1 bond types
1 dihedral types

-5 5 xlo xhi
-5 5 ylo yhi
-5 5 zlo zhi

Masses

1 1.0

Atoms # molecular

1 1 1 0.5 {H!r} 0.0
2 1 1 0.0 0.0 0.0
3 1 1 1.0 0.0 0.0
4 1 1 0.5 {-H!r} 0.0

Bonds

1 1 1 2
2 1 1 3

Dihedrals

1 1 1 2 3 4
"""


def closed_form(law, tau):
    """The rest crease (radians) of each law under torque tau, None if there is none."""
    if law == "cos":
        return math.asin(tau / KB) if tau <= KB else None
    lo, hi = 0.0, math.pi - 1e-12       # 4 sin d / (1 + cos d)^2 grows monotonically on (0, pi)
    for _ in range(200):
        m = 0.5 * (lo + hi)
        if 4 * KB * math.sin(m) / (1 + math.cos(m)) ** 2 < tau:
            lo = m
        else:
            hi = m
    return 0.5 * (lo + hi)


def run(law, tau):
    d = os.path.join(a.workdir, f"{law}_{tau:g}")
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "crease.data"), "w") as f:
        f.write(DATA)
    F = tau / H
    script = f"""units lj
atom_style molecular
boundary f f f
read_data crease.data
bond_style harmonic
bond_coeff 1 2000.0 1.0
dihedral_style bloodlb/bending
dihedral_coeff 1 kc {KC!r} theta0 0 law {law}
special_bonds lj/coul 0 1 1
comm_modify cutoff 3.0
group wing id 1
# the torque tau about the edge (the x axis through j and k): a force F = tau/h tangent to the
# wing's circle, whatever its angle
variable r atom sqrt(y*y+z*z)
variable fy atom -{F!r}*z/v_r
variable fz atom {F!r}*y/v_r
fix push wing addforce 0.0 v_fy v_fz
fix move wing nve
fix damp wing viscous 2.0
timestep 0.002
variable wx equal x[1]
variable wy equal y[1]
variable wz equal z[1]
thermo_style custom step v_wx v_wy v_wz pe
thermo_modify format float %.12g
thermo 200
run 40000
"""
    run_lammps(a.lmp, d, script, "crease")
    t = thermo(open(os.path.join(d, "log.crease")).read())[-1]
    psi = np.unwrap(np.arctan2(t["v_wz"], t["v_wy"]))     # the wing's turn about the edge = |d|
    return np.abs(psi), np.hypot(t["v_wy"], t["v_wz"])


for tau in (0.5, 1.5, 6.0):
    for law in ("cos", "tan"):
        psi, r = run(law, tau)
        want = closed_form(law, tau)
        ck.check(abs(r - H).max() < 0.01, f"{law}, tau {tau:g} k_b: the wing stays at its distance from the edge "
                                           f"(max deviation {abs(r - H).max():.2e})")
        if want is None:
            ck.check(psi.max() > math.pi, f"{law}, tau {tau:g} k_b: no rest angle, the wing turns over (a fold): "
                                          f"largest crease {math.degrees(psi.max()):.1f} degrees")
        else:
            tail = psi[-20:]
            ck.check(abs(tail.mean() - want) < 1e-4 and np.ptp(tail) < 1e-4,
                     f"{law}, tau {tau:g} k_b: rests at {math.degrees(tail.mean()):.4f} degrees, closed form "
                     f"{math.degrees(want):.4f}")
            ck.check(psi.max() < math.pi, f"{law}, tau {tau:g} k_b: never folds (largest crease "
                                          f"{math.degrees(psi.max()):.1f} degrees)")
ck.finish()
