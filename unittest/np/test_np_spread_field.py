"""fix bloodlb/np two-way: the force the fluid receives, node by node, is the particles' forces
spread with the stencil's weights, on 1 rank and on the processor grids 2x1x1 (an x split at a
node that is not a multiple of 8), 1x2x1 and 1x1x2, with stencils reaching across the rank splits,
the periodic x and z ends and the sheared y boundary (a tilted box: a stencil node beyond y is the
image row shifted by the tilt, its force shared by the two owner nodes that image lies between;
also where those owner nodes run past the x end).

One step from a fluid at rest (density 1, lattice units dx = dt = 1): the collision adds each
node's force F to its momentum, so the velocity written after the step is F/2 at every node. The
reference is computed here from the particles' positions and forces and the geometry of the
images alone, independently of the package's halo field, reduce and per-node force storage (held
in chunks of the sweep's vector width: a misplaced, missing or doubled node force shows)."""
import numpy as np

from bloodlb import grid_input
from lbtest import Checks, parse_args, read_vti, run_lammps, sheared_stencil, write_particles

a = parse_args()
ck = Checks()
NX, NY, NZ, TILT = 20, 12, 10, 3.4    # tilt: 3 lattice spacings and 0.4 of one
rng = np.random.default_rng(17)
pos = rng.uniform(0, 1, size=(40, 3)) * [NX, NY, NZ]
# stencils across every boundary: sheared y (both sides), periodic x and z, the rank splits at
# x = 10, y = 6, z = 5, and a corner
near = [(0, 0.2), (1, 0.1), (1, NY - 0.3), (0, NX - 0.2), (2, 0.3), (2, NZ - 0.1), (0, 10.1), (1, 5.9), (2, 5.2)]
for n, (d, v) in enumerate(near):
    pos[n, d] = v
    pos[n + len(near), d] = v
    pos[n + len(near), (d + 1) % 3] = [0.1, 0.2, 0.4][d]
pos[-1] = [0.05, 0.1, 0.15]
pos[:, 0] += TILT * pos[:, 1] / NY    # inside the tilted cell
# stencils reaching across the sheared boundary whose image nodes run past the x end (the
# reduce sends the owner nodes of a halo row's extent, which then wrap): below at x node 16.3
# (images x + 3.4), above at 2.3 (images x - 3.4)
pos = np.vstack([pos, [16.8 + TILT * 0.2 / NY, 0.2, 4.3], [NX + 2.8, NY - 0.2, 6.7]])
N = len(pos)
force = rng.uniform(-1e-4, 1e-4, size=(N, 3))
write_particles(f"{a.workdir}/atoms.data", pos, (NX, NY, NZ), TILT)


def reference(stencil):
    field = np.zeros((NZ, NY, NX, 3))
    for p, F in zip(pos, force):
        for k, j, w, xs, _ in sheared_stencil(p, stencil, (NX, NY, NZ), TILT):
            for i, wa in xs:
                field[k, j, i] += wa * w * F
    return field


def run(procs, stencil):
    tag = f"{procs.replace(' ', '')}_{stencil}"
    s, nranks = grid_input(procs)
    # one constant force per atom: set as its velocity, stored once, read back by addforce
    s += "".join(f"set atom {i + 1} vx {F[0]!r} vy {F[1]!r} vz {F[2]!r}\n" for i, F in enumerate(force))
    s += f"""fix keep all store/state 0 vx vy vz
variable gx atom f_keep[1]
variable gy atom f_keep[2]
variable gz atom f_keep[3]
fix fl all bloodlb/fluid dx 1.0 tau 1.0 density 1.0 vtk 1 field_{tag}
fix np all bloodlb/np fluid fl temp 1e-300 seed 5 radius 0.1 coupling two-way friction_g 20 stencil {stencil}
fix push all addforce v_gx v_gy v_gz
run 1
"""
    run_lammps(a.lmp, a.workdir, s, f"spread_{tag}", np_=nranks, timeout=300)
    return read_vti(f"{a.workdir}/field_{tag}.1.vti")["velocity"]


for stencil in ("2", "4"):
    ref = reference(stencil)
    scale = np.abs(ref).max()
    total = ref.reshape(-1, 3).sum(axis=0)
    ck.check(np.allclose(total, force.sum(axis=0), rtol=0, atol=1e-15),
             f"stencil {stencil}: the reference's weights sum to one (total {total} vs {force.sum(axis=0)})")
    for procs in ("1 1 1", "2 1 1", "1 2 1", "1 1 2"):
        got = 2.0 * run(procs, stencil)
        err = np.abs(got - ref).max()
        ck.check(err <= 1e-9 * scale, f"stencil {stencil}, processors {procs}: node forces vs the spread of the "
                 f"particles' forces: max difference {err:.2e} (largest node force {scale:.2e})")
ck.finish()
