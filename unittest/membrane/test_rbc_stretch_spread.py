"""Optical-tweezers stretching (Mills et al. 2004) at the paper's resolution, 613 vertices, on
meshes spread by the mesh tool (`rbc_mesh --mesh spread`), with
examples/rbc_stretch/in.rbc_stretch:

* the tool gives exactly 613 vertices (1833 edges, 1222 triangles) for every seed, and the
  seeds give different meshes;
* the mean over 8 meshes (seeds 1-8, the ensemble of examples/rbc_stretch/run.py) of the axial
  and transverse diameters lies within the experimental range at 16, 19.3, 47.2, 108.9 and
  192.7 pN (19.3 pN is the force where the 642-vertex icosphere's transverse diameter leaves
  the range);
* the mesh noise is bounded: at 19.3 pN the members' D_T agree within 0.1 um, and at every
  force their D_A within 2%."""
import concurrent.futures
import os
import shutil
import subprocess

import numpy as np

from mbtest import Checks, mills_data, molecule_counts, parse_args, run_lammps, stretch_rows

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, "..", "..")
a = parse_args()
ck = Checks()
shutil.copy(os.path.join(root, "potentials", "rbc_healthy.micro"), a.workdir)
with open(os.path.join(root, "examples", "rbc_stretch", "in.rbc_stretch")) as f:
    base = f.read()
exp = mills_data()
forces = [0, 16.0, 19.3, 47.2, 108.9, 192.7]


def stretch(seed):
    """Mesh the cell with `seed`, pull it through `forces`: one array per STRETCH key."""
    mol = f"spread613_s{seed}.mol"
    subprocess.run([a.rbc_mesh, "--mesh", "spread", "--nv", "613", "--seed", str(seed), "--out",
                    os.path.join(a.workdir, mol)], check=True, stdout=subprocess.PIPE)
    s = (f"variable mol index {mol}\nvariable pot index rbc_healthy.micro\n"
         f"variable F index {' '.join(str(f) for f in forces)}\n" + base)
    rows = stretch_rows(run_lammps(a.lmp, a.workdir, s, f"spread_s{seed}"))
    return mol, {k: np.array([r[k] for r in rows]) for k in rows[0]}    # one array per key


# two serial runs at a time: ctest runs the tests one after another on a 2-core machine
with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
    results = list(ex.map(stretch, range(1, 9)))
members, coords = [], []
for seed, (mol, m) in enumerate(results, start=1):
    n = molecule_counts(os.path.join(a.workdir, mol))
    ck.check(n == dict(atoms=613, bonds=1833, angles=1222, dihedrals=1833),
             f"seed {seed}: {n} (613 vertices, 3 Nv - 6 edges, 2 Nv - 4 triangles)")
    coords.append(open(os.path.join(a.workdir, mol)).read().split("Coords")[1].split("Types")[0])
    members.append(m)
ck.check(len(set(coords)) == 8, f"{len(set(coords))} different meshes from 8 seeds")

for i, F in enumerate(forces[1:], start=1):
    e = exp[np.argmin(abs(exp[:, 0] - F))]
    da = np.array([m["DA"][i] for m in members])
    dt = np.array([m["DT"][i] for m in members])
    ck.check(e[5] <= da.mean() <= e[6] and e[2] <= dt.mean() <= e[3],
             f"F {F:6.1f} pN: mean D_A {da.mean():.3f} in [{e[5]:.3f}, {e[6]:.3f}], mean D_T "
             f"{dt.mean():.3f} in [{e[2]:.3f}, {e[3]:.3f}] (members D_T {' '.join(f'{v:.3f}' for v in dt)})")
    ck.check(np.ptp(da) < 0.02 * da.mean(), f"F {F:6.1f} pN: members' D_A within {np.ptp(da):.3f} um "
             f"(< 2% of {da.mean():.2f})")
    if F == 19.3:
        ck.check(np.ptp(dt) < 0.1, f"19.3 pN: members' D_T within {np.ptp(dt):.3f} um (< 0.1)")
ck.check(all(m["fnorm"][1:].max() < 1.01e-8 for m in members), "every state relaxed to a force 2-norm < 1e-8")
ck.finish()
