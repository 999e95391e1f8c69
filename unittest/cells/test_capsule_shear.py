"""A spherical capsule in Lees-Edwards shear, small deformation (the fast guard of
examples/capsule_shear; the scene is examples/capsule_shear/capsule.py): 642-vertex geodesic
sphere of vertex radius a = 4 dx in a periodic box of 8a, Re = gdot a^2 / nu = 0.1, lambda = 1,
membrane wlc/pow + local area, no bending, about four strains.

Theory (Barthes-Biesel & Rallison 1981, first order in Ca = mu gdot a / G_s, independent of
the viscosity ratio): D = (5/8) Ca (3 + G_s/K_s), inclination 45 degrees - O(Ca).

1. The membrane's moduli on this mesh, without fluid: the energies of an affine dilation and
   an affine traceless strain give K_s and G_s equal to the mapped ones within 0.5% (measured
   0.02%: the wlc/pow mapping with the mesh's uneven-edge factor, doc/bond_wlc_pow.rst).
2. The capsule's hydrodynamic radius a_h from its Stokes drag in the same lattice (Hasimoto's
   periodic correction): between a and a + 1 dx. The immersed boundary's trilinear stencil
   spreads each vertex over two lattice spacings, so the fluid sees a sphere about 0.45 dx
   larger than the vertices (4.45-4.48 at a = 4); the deformation is driven by the traction on
   that sphere, so the theory is taken at Ca_h = mu gdot a_h / G_s.
3. D at Ca = 0.025, K_s = 3 G_s, against the theory at Ca_h within 5% (measured -1.4% with the
   a_h of this test; against the vertex radius it is +12%; the other Ca in
   doc/cells_validation.rst). a_h itself moves by about 2% with the length of the drag run and
   the membrane's stiffness (4.45-4.56 dx), which the 5% covers.
   (Not asserted: the theory's dependence on K_s. D(K_s = 2 G_s) / D(K_s = 3 G_s) should be
   (3 + 1/2) / (3 + 1/3) = 1.05; measured 1.015 at Ca 0.025 and 1.020 at 0.05, not understood
   yet, see doc/cells_validation.rst.)
4. Inclination: the linear membrane dynamics with the rotation kept (capsule.linear_response:
   the l = 2 relaxation under the sphere's single layer, whose phase lag behind the rotating
   strain is the O(Ca) correction to 45 degrees, 115.7 degrees x Ca for K_s = 3 G_s) at Ca_h:
   the measured deficit 45 - theta within 15% of the theory's at Ca = 0.025 and 0.05
   (measured -8%; the mesh ripple of theta is about 0.3 degrees, 10% of the deficit at 0.025,
   and a_h carries 2%).
5. Volume kept within 0.5% and D steady: its change over the last mesh period (4 pi / 5 strains,
   the membrane's tank-treading bringing the mesh back to itself) below 3%.
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, "..", "..", "examples", "capsule_shear")))
import capsule  # noqa: E402
from lbtest import Checks  # noqa: E402
from mbtest import parse_args  # noqa: E402

a = parse_args()
ck = Checks()
A, BOX, RE = 4.0, 32, 0.1
STRAINS = 1.0 + capsule.MESH_PERIOD + 0.3
for ks in (3.0, 2.0):
    p = capsule.parameters(A, 0.025, RE, ks_over_gs=ks)
    K, G = capsule.affine_moduli(a.lmp, os.path.join(a.workdir, f"moduli{ks}"), p)
    ck.check(abs(K / p["ks"] - 1) < 0.005 and abs(G / p["gs"] - 1) < 0.005,
             f"K_s/G_s = {ks}: measured K_s {K:.6e} (mapped {p['ks']:.6e}), G_s {G:.6e} (mapped {p['gs']:.6e})")
ah, u = capsule.hydrodynamic_radius(a.lmp, os.path.join(a.workdir, "drag"), capsule.parameters(A, 0.025, RE), BOX)
ck.check(A < ah < A + 1.0, f"hydrodynamic radius a_h = {ah:.4f} dx between a = {A} and a + 1")

res = {}
for ca, ks in ((0.025, 3.0), (0.05, 3.0)):
    p = capsule.parameters(A, ca, RE, ks_over_gs=ks)
    r = capsule.run(a.lmp, os.path.join(a.workdir, f"ca{ca}_k{ks}"), p, BOX, STRAINS, "capsule")
    s = capsule.steady(r)
    s["dV"] = r["volume"][-1] / r["volume"][0] - 1
    res[(ca, ks)] = s
    th = capsule.bbr_deformation(ca, ks)
    print(f"Ca {ca} K_s/G_s {ks}: D = {s['D']:.5f} (theory {th:.5f} at a, {th * ah / A:.5f} at a_h), "
          f"theta = {s['theta']:.2f} deg, drift {s['drift']:+.4f}, dV/V {s['dV']:+.5f}")
    ck.check(abs(s["dV"]) < 0.005 and abs(s["drift"]) < 0.03,
             f"Ca {ca}, K_s {ks} G_s: volume change {s['dV']:+.2e} (0.5%), D drift over a period {s['drift']:+.4f} (3%)")

th = capsule.bbr_deformation(0.025, 3.0) * ah / A
r1 = res[(0.025, 3.0)]["D"] / th
ck.check(abs(r1 - 1) <= 0.05, f"D / D_BBR(Ca_h) at Ca 0.025: {r1:.4f} (5%; against the vertex radius "
         f"{r1 * ah / A:.4f})")
for ca in (0.025, 0.05):
    th_meas = res[(ca, 3.0)]["theta"]
    th_lin = capsule.linear_response(ca * ah / A, 3.0)[1]
    q = (45 - th_meas) / (45 - th_lin)
    ck.check(abs(q - 1) <= 0.15, f"inclination at Ca {ca}: {th_meas:.2f} deg, theory at Ca_h {th_lin:.2f}: "
             f"deficit ratio {q:.3f} (15%)")
ck.finish()
