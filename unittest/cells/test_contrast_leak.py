"""fix bloodlb/contrast, leak-free in flow: a 642-vertex cell (the mesh tool's biconcave disc,
R0 = 3.91 um = 8.7 dx, the paper's resolution), two-way coupled by fix bloodlb/ibm, at lambda = 5
in Lees-Edwards shear at Ca ~ 30 (it deforms), placed across the sheared y boundary and tilted
out of the shear plane so that its vertices cross that boundary as it turns.

1. `check 1`: at every step the fix compares the phase bytes the fluid uses with a cast from
   scratch (no node flagged outside every cell, none inside unflagged) and the flagged volume
   with the mesh volume (2%); a failure would end the run with an ERROR. The run must finish
   and the fix must report one check per step.
2. The run really exercises the wrap: vertices changed their y image during it.
3. The fluid's .vti interior field holds exactly the nodes the fix counts (at the first and the
   last step), and that count times dx^3 is the volume of the final mesh (numpy, from the dumped
   unwrapped positions) within 2%.
4. 1 rank and 2 ranks (1x2x1, the split at the sheared boundary and through the cell) flag the
   same number of nodes and move the vertices alike (to round-off: sums over ranks change
   order)."""
import os

import numpy as np
from lbtest import read_vti
from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args, read_dump, run_lammps, thermo

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=8, name="ico")
DX, HALF, ETA = 0.45, 9.9, 1.2
DT = DX * DX / (3 * ETA * 2)    # tau = 1 (plasma), tau_in = 3 at lambda = 5
STEPS, GDOT = 300, 0.05
print(f"Ca = {ETA * GDOT * 3.91 / HEALTHY['mu0']:.1f}, strain {GDOT * STEPS * DT:.2f}")


def run(procs, nranks):
    tag = procs.replace(" ", "")
    s = cell_input(mol, half=HALF, center=(0.3, 7.5, 0.2), rot=(35, 1, 0.3, 0), mass=1.0)
    s = s.replace("boundary p p p", f"boundary p p p\nprocessors {procs}")
    s += f"""timestep {DT}
write_dump all custom start_{tag}.dump id iy modify sort id
fix fl all bloodlb/fluid dx {DX} viscosity {ETA} density 1.0 init couette vtk {STEPS} fl_{tag}
fix ibm all bloodlb/ibm fluid fl
fix shear all deform 1 xy erate {GDOT} remap v
fix ct all bloodlb/contrast fluid fl lambda 5 check 1
thermo_style custom step f_ct[1] f_ct[2] f_ct[3]
thermo_modify format float %.17g
thermo 50
run {STEPS}
write_dump all custom end_{tag}.dump id xu yu zu iy modify sort id format float %.17g
"""
    out = run_lammps(a.lmp, a.workdir, s, f"leak_{tag}", np_=nranks)
    d = read_dump(f"{a.workdir}/end_{tag}.dump")
    d0 = read_dump(f"{a.workdir}/start_{tag}.dump")
    x = np.stack([d[c] for c in ("xu", "yu", "zu")], axis=1)
    return (thermo(out)[-1], x, d["iy"], d0["iy"], read_vti(os.path.join(a.workdir, f"fl_{tag}.{STEPS}.vti")),
            read_vti(os.path.join(a.workdir, f"fl_{tag}.0.vti")))


t1, x1, iy1, iy01, v1, v10 = run("1 1 1", 1)
last = {k: t1[k][-1] for k in t1}
ck.check(last["f_ct[3]"] == STEPS + 1, f"{last['f_ct[3]']:.0f} leak checks passed (one per step and the one at the start of the run)")
ck.check(max(t1["f_ct[2]"]) <= 0.02, f"worst flagged-volume error {max(t1['f_ct[2]']):.4f} at a check (2%)")
changed = int(np.sum(iy1 != iy01))
ck.check(changed > 0 and len(set(iy1)) > 1,
         f"{changed} vertices changed their y image during the run, the cell straddles the sheared boundary "
         f"at the end (y images {sorted(set(iy1.astype(int)))})")
# the final mesh volume from the dumped positions (triangles from the molecule file's angles)
tri = []
with open(os.path.join(a.workdir, mol)) as f:
    lines = f.read().splitlines()
k = lines.index("Angles") + 2
while k < len(lines) and lines[k].split():
    w = lines[k].split()
    tri.append([int(w[2]) - 1, int(w[3]) - 1, int(w[4]) - 1])
    k += 1
tri = np.array(tri)
p = x1[tri] - x1.mean(0)
vol = abs(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6)
inside = v1["interior"]
n_vti = int(inside.sum())
ck.check(set(np.unique(inside)) <= {0.0, 1.0}, "the interior field holds 0 and 1 only")
ck.check(n_vti == last["f_ct[1]"], f"interior field: {n_vti} nodes, the fix counts {last['f_ct[1]']:.0f}")
ck.check(int(v10["interior"].sum()) == t1["f_ct[1]"][0],
         f"the .vti of the run's first step shows the cells too: {int(v10['interior'].sum())} nodes")
ck.check(abs(n_vti * DX ** 3 / vol - 1) <= 0.02,
         f"interior volume {n_vti * DX ** 3:.3f} against the mesh volume {vol:.3f} (2%)")
# the contrast changed the flow: the shape at lambda = 5 differs from a passive mesh's; that it
# is the right physics is unittest/core's two-viscosity Couette test

t2, x2, iy2, _, v2, _ = run("1 2 1", 2)
ck.check(np.array_equal(t2["f_ct[1]"], t1["f_ct[1]"]), f"2 ranks (1x2x1) flag the same node counts at every thermo step")
err = np.abs(x2 - x1).max()
ck.check(err <= 1e-9, f"2 ranks: vertex positions agree to {err:.2e} (1e-9)")
ck.check(np.array_equal(v2["interior"], inside), "2 ranks: the same interior field")
ck.finish()
