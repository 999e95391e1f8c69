"""A spherical capsule in Lees-Edwards shear at viscosity ratio lambda = 5 (fix bloodlb/contrast),
small deformation: the scene of examples/capsule_shear (capsule.py: 642-vertex geodesic sphere of
vertex radius a = 4 dx, box 8a, Re = gdot a^2 / nu = 0.1, K_s = 3 G_s, no bending).

Theory: the linear membrane dynamics with the rotation kept, for a drop of viscosity ratio lambda
(capsule.linear_response(ca, ks, lam): the l = 2 membrane displacement moving with the surface
velocity of Lamb's solution inside and outside the sphere under its elastic load). Its steady D
is Barthes-Biesel & Rallison's first-order D, the same for every lambda; at Ca = 0.025 the
rotation lowers it by 3.6% at lambda = 5 (0.5% at lambda = 1), and the inclination deficit
45 - theta is 2.7 times lambda = 1's (307.7 degrees x Ca against 115.4).

1. D at Ca = 0.025 against that theory at the hydrodynamic radius a_h (measured from the
   capsule's Stokes drag in the same lattice, as cells.capsule_shear does) within 5%, the bound
   and the reason of cells.capsule_shear at lambda = 1 (measured -3.8% with a_h = 4.56). This
   checks that the contrast leaves the first-order D alone; D alone would not notice a
   contrast that did nothing (lambda = 1's D is 2% above this theory), the inclination does.
2. The inclination deficit 45 - theta against the theory at a_h, its relative error within
   1 - (a/a_h)^3 (32%), and beyond the lambda = 1 theory's deficit (which a missing contrast
   would give: 3.3 degrees against 8.7). The bound is the contrast's interface offset:
   fix bloodlb/contrast gives the viscous interior to the nodes inside the vertex mesh (radius
   a), while the fluid sees the membrane at a_h, so the shell a < r < a_h, that fraction of
   the hydrodynamic interior, keeps the plasma's viscosity (measured -27%).
3. Volume within 0.5% and D steady over the last mesh period (3%), as at lambda = 1.
4. Rigid limit at lambda = 5: a stiff capsule (Ca = 0.004, Re = 0.04) spins at gdot/2 within
   2% (a sphere in Stokes shear turns at half the shear rate whatever its interior viscosity;
   omega_z = L_z / I_zz of the vertices from compute bloodlb/cell, averaged over the last strain:
   the samples, every 50 steps, spread over -1.6% to +2.4%, a ripple not analysed; measured
   mean +0.9%): the viscous interior turns with the membrane, without a torque of its own.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, "..", "..", "examples", "capsule_shear")))
import capsule  # noqa: E402
from lbtest import Checks  # noqa: E402
from mbtest import parse_args  # noqa: E402

a = parse_args()
ck = Checks()
A, BOX, RE, LAM, CA, KS = 4.0, 32, 0.1, 5.0, 0.025, 3.0
STRAINS = 1.0 + capsule.MESH_PERIOD + 0.3
ah, u = capsule.hydrodynamic_radius(a.lmp, os.path.join(a.workdir, "drag"), capsule.parameters(A, CA, RE), BOX)
ck.check(A < ah < A + 1.0, f"hydrodynamic radius a_h = {ah:.4f} dx between a = {A} and a + 1")

p = capsule.parameters(A, CA, RE, ks_over_gs=KS)
r = capsule.run(a.lmp, os.path.join(a.workdir, "lambda5"), p, BOX, STRAINS, "capsule", lam=LAM)
s = capsule.steady(r)
dV = r["volume"][-1] / r["volume"][0] - 1
ck.check(abs(dV) < 0.005 and abs(s["drift"]) < 0.03,
         f"lambda {LAM}: volume change {dV:+.2e} (0.5%), D drift over a period {s['drift']:+.4f} (3%)")
D5, th5 = capsule.linear_response(CA * ah / A, KS, LAM)
D1, th1 = capsule.linear_response(CA * ah / A, KS, 1.0)
print(f"lambda {LAM}, Ca {CA}: D = {s['D']:.5f}, theta = {s['theta']:.2f} deg; theory at Ca_h = {CA * ah / A:.4f}: "
      f"D {D5:.5f}, theta {th5:.2f} (lambda 1: D {D1:.5f}, theta {th1:.2f})")
ck.check(abs(s["D"] / D5 - 1) <= 0.05, f"D / D_theory(lambda {LAM}, Ca_h) = {s['D'] / D5:.4f} (5%)")
q = (45 - s["theta"]) / (45 - th5)
shell = 1 - (A / ah) ** 3
ck.check(abs(q - 1) <= shell and 45 - s["theta"] > 45 - th1,
         f"inclination deficit {45 - s['theta']:.2f} deg against the theory's {45 - th5:.2f} at lambda {LAM}: ratio "
         f"{q:.3f} (bound 1 - (a/a_h)^3 = {shell:.3f}), and beyond lambda 1's {45 - th1:.2f}")

# rigid limit at lambda = 5: G_s dt / (mu dx) = gdot a / Ca = 0.42, stable with the trilinear stencil
pr = capsule.parameters(A, 0.004, 0.04)
rr = capsule.run(a.lmp, os.path.join(a.workdir, "rigid"), pr, BOX, 1.5, "rigid", lam=LAM)
sel = rr["strain"] >= 0.5
w = rr["omega"][sel] / (-pr["gdot"] / 2)
ck.check(abs(w.mean() - 1) <= 0.02,
         f"stiff capsule (Ca 0.004, D {rr['D'][-1]:.4f}) at lambda {LAM}: mean omega_z / (-gdot/2) over the last strain "
         f"{w.mean():.4f} (2%; the samples, every 50 steps, {w.min():.4f} - {w.max():.4f})")
ck.finish()
