"""fix bloodlb/ibm drag: the vertices' friction with the fluid, and the inverted-triangle stop it
removes (doc/cells_validation.rst, "Why cells in flow folded").

1. The contract: a 162-vertex cell at its rest shape (every membrane force zero) in a fluid at
   rest, pushed by fix addforce F on every vertex: after one step each vertex moves with
   exactly u + F / zeta_i = F / zeta_i (the fluid is at rest where that step's velocity is
   interpolated), with zeta_i = 2 sqrt(3) pi mu l_i, l_i the mean rest length of vertex i's
   bonds computed here from the mesh (drag auto), or the given value (drag 7.5); and the fluid's
   momentum after that step is still (1 - 1/2) N F dt: the force spread does not change.
2. The guard: one healthy cell at Ca_G = 1.1 (2000/s, lambda 1, per-edge bending reference; the
   examples/rbc_shear scene), 8 strains. Without drag (the vertices move with the interpolated
   fluid) fix bloodlb/cell stops the run on an inverted triangle (at strain 5.5 when this test
   was written); with drag auto it runs the 8 strains, its volume within 1%, and in every dumped
   frame (every 0.05 strain, here from the mesh) each triangle's normal is within 90 degrees of
   the sum of its vertices' normals, the check's criterion.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, "..", "..", "examples", "rbc_shear")))
import rbc  # noqa: E402
from bloodlb import dump_columns, read_dump  # noqa: E402
from bloodlb_pack import read_molecule  # noqa: E402
from lbtest import Checks  # noqa: E402
from mbtest import HEALTHY, cell_input, parse_args, run_lammps, thermo  # noqa: E402

a = parse_args()
ck = Checks()
mol = os.path.abspath(rbc.make_mesh(a.rbc_mesh, a.workdir))
X0, topo = read_molecule(mol)
tri, bonds = topo["angles"][:, 1:], topo["bonds"][:, 1:]
NV, MU, DT = len(X0), 1.2, 0.05
F = np.array([2.0e-3, -1.0e-3, 0.5e-3])

# 1. one step from rest
l = np.linalg.norm(X0[bonds[:, 0]] - X0[bonds[:, 1]], axis=1)
lsum, cnt = np.zeros(NV), np.zeros(NV)
for k in (0, 1):
    np.add.at(lsum, bonds[:, k], l)
    np.add.at(cnt, bonds[:, k], 1)
zeta_auto = 2 * np.sqrt(3) * np.pi * MU * lsum / cnt
for drag, zeta in (("auto", zeta_auto), ("7.5", np.full(NV, 7.5))):
    s = cell_input(mol, half=8.0, center=(0.3, 0.1, -0.2))
    s += f"""timestep {DT}
fix fl all bloodlb/fluid dx 0.8 viscosity {MU} density 1.0
fix ibm all bloodlb/ibm fluid fl drag {drag}
fix push all addforce {F[0]!r} {F[1]!r} {F[2]!r}
thermo_style custom step f_fl[2] f_fl[3] f_fl[4]
thermo_modify format float %.17g
thermo 1
dump d all custom 1 dump.v{drag} id vx vy vz
dump_modify d format float %.17g
run 1
"""
    th = thermo(run_lammps(a.lmp, a.workdir, s, f"step_{drag}"))[0]
    c = dump_columns(os.path.join(a.workdir, f"dump.v{drag}"))
    V = np.stack([c["vx"], c["vy"], c["vz"]], axis=1)
    err = np.abs(V * zeta[:, None] - F[None, :]).max() / np.abs(F).max()
    ck.check(err < 1e-9, f"drag {drag}: v = F / zeta_i after one step from rest to {err:.2e} "
                         f"(zeta from {zeta.min():.4g} to {zeta.max():.4g})")
    P = np.array([th["f_fl[2]"][-1], th["f_fl[3]"][-1], th["f_fl[4]"][-1]])
    perr = np.abs(P - 0.5 * NV * F * DT).max() / np.abs(0.5 * NV * F * DT).max()
    ck.check(perr < 1e-12, f"drag {drag}: fluid momentum (n - 1/2) N F dt after one step to {perr:.2e}")

# 2. the guard at Ca_G = 1.1
n0 = np.cross(X0[tri[:, 1]] - X0[tri[:, 0]], X0[tri[:, 2]] - X0[tri[:, 0]])
A0 = 0.5 * np.linalg.norm(n0, axis=1)


def worst_cosine(Y):
    n = np.cross(Y[tri[:, 1]] - Y[tri[:, 0]], Y[tri[:, 2]] - Y[tri[:, 0]])
    vn = np.zeros((NV, 3))
    for k in range(3):
        np.add.at(vn, tri[:, k], n)
    s = vn[tri].sum(axis=1)
    return float(((n * s).sum(1) / (np.linalg.norm(n, axis=1) * np.linalg.norm(s, axis=1))).min()), \
        float((0.5 * np.linalg.norm(n, axis=1) / A0).min())


p = rbc.parameters(2000.0, 8.0)
for drag in ("none", "auto"):
    work = os.path.join(a.workdir, f"ca1.1_{drag}")
    try:
        r = rbc.run(a.lmp, work, mol, p, theta0="reference", lam=1.0, drag=drag)
        err = None
    except RuntimeError:
        err = [ln for ln in open(os.path.join(work, "log.rbc")) if ln.startswith("ERROR")]
        err = err[0] if err else "no ERROR line"
    if drag == "none":
        ck.check(err is not None and "inverted triangle" in err,
                 f"without drag the cell folds: {err.strip()[:160] if err else 'ran the 8 strains'}")
        continue
    ck.check(err is None, f"drag auto runs 8 strains at Ca_G 1.1{': ' + err.strip()[:160] if err else ''}")
    if err is None:
        steps, X = read_dump(os.path.join(work, "dump.rbc"))
        worst = [worst_cosine(Y) for Y in X]
        cmin, amin = min(w[0] for w in worst), min(w[1] for w in worst)
        ck.check(cmin > 0.0, f"drag auto: worst triangle-to-vertex-normal cosine over {len(X)} frames {cmin:.3f} "
                             f"(> 0; smallest A/A0 {amin:.3f})")
        dV = r["thermo"]["c_c[1][18]"][-1] / r["thermo"]["c_c[1][18]"][0] - 1
        ck.check(abs(dV) < 0.01, f"drag auto: volume change {dV:+.2e} (1%)")
ck.finish()
