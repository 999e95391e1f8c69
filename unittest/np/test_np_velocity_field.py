"""fix bloodlb/np one-way: the fluid velocity a particle moves with is the interpolation of the
fluid's own velocity field at it, on 1 rank and on the processor grids 2x1x1, 1x2x1 and 1x1x2,
for stencils reaching across the rank splits, the periodic x and z ends (the wrapped columns)
and the sheared y boundary (a node beyond y is the image row shifted by the tilt, interpolated
between two nodes, its x velocity jumping by the image velocity -U below and +U above).

The halo of the velocity field is filled only where the particles' stencils reach (each rank
asks its neighbours for those rows): a node missed there would leave a stale or zero value in a
particle's velocity. A random fluid in a tilted, sheared box; tracers at (practically) zero
temperature, so that the displacement in the second step is u(x) dt. The reference is
interpolated here from the velocity field the fluid writes after the first step (VTK) and the
geometry of the images, independently of the package's halo field."""
import numpy as np

from bloodlb import grid_input
from lbtest import Checks, parse_args, read_dump, read_vti, run_lammps, sheared_stencil, write_particles

a = parse_args()
ck = Checks()
NX, NY, NZ, TILT, ERATE = 20, 12, 10, 3.4, 0.002
rng = np.random.default_rng(23)
pos = rng.uniform(0.15, 0.85, size=(30, 3)) * [NX, NY, NZ]
# stencils across every boundary (at least 0.1 inside it, so that no particle crosses one in a
# step): sheared y below and above, periodic x and z, the rank splits at x = 10, y = 6, z = 5,
# and corners
near = [(0, 0.2), (1, 0.15), (1, NY - 0.3), (0, NX - 0.2), (2, 0.3), (2, NZ - 0.15), (0, 10.1), (1, 5.9),
        (2, 5.2), (1, 0.4), (1, NY - 0.45)]
for n, (d, v) in enumerate(near):
    pos[n, d] = v
    pos[n + len(near), d] = v
    pos[n + len(near), (d + 1) % 3] = [0.2, 0.3, 0.4][d]
pos[-1] = [0.15, 0.2, 0.25]
pos[-2] = [NX - 0.3, NY - 0.2, NZ - 0.3]
pos[:, 0] += TILT * pos[:, 1] / NY    # inside the tilted cell
N = len(pos)
write_particles(f"{a.workdir}/atoms.data", pos, (NX, NY, NZ), TILT)


def interpolate(u, p, stencil, tilt, U):
    out = np.zeros(3)
    for k, j, w, xs, side in sheared_stencil(p, stencil, (NX, NY, NZ), tilt):
        v = sum(wa * u[k, j, i] for i, wa in xs)
        v[0] += side * U    # an image row moves with -U below, +U above
        out += w * v
    return out


def run(procs, stencil):
    tag = f"{procs.replace(' ', '')}_{stencil}"
    s, nranks = grid_input(procs)
    s += f"""fix fl all bloodlb/fluid dx 1.0 tau 0.9 density 1.0 init random 0.01 0.01 7 vtk 1 field_{tag}
fix shear all deform 1 xy erate {ERATE} remap v
fix np all bloodlb/np fluid fl temp 1e-300 seed 5 radius 0.1 coupling one-way stencil {stencil}
dump d all custom 1 traj_{tag}.dump id xu yu zu
dump_modify d sort id format float %.17g
run 2
"""
    run_lammps(a.lmp, a.workdir, s, f"velocity_{tag}", np_=nranks, timeout=300)
    _, fr = read_dump(f"{a.workdir}/traj_{tag}.dump")
    return fr, read_vti(f"{a.workdir}/field_{tag}.1.vti")["velocity"]


ref = None
for stencil in ("2", "4"):
    for procs in ("1 1 1", "2 1 1", "1 2 1", "1 1 2"):
        fr, u = run(procs, stencil)
        moved = fr[2] - fr[1]    # the second step: the field the first step left
        tilt = TILT + ERATE * NY * 1.0
        want = np.array([interpolate(u, p, stencil, tilt, ERATE * NY) for p in fr[1]])
        err = np.abs(moved - want).max()
        scale = np.abs(want).max()
        ck.check(err <= 1e-9 * scale, f"stencil {stencil}, processors {procs}: displacements vs the interpolated "
                 f"fluid velocity: max difference {err:.2e} (largest velocity {scale:.2e})")
        if procs == "1 1 1":
            # the images matter: without the jump and the shift the reference is off
            plain = np.array([interpolate(u, p, stencil, 0.0, 0.0) for p in fr[1]])
            ck.check(np.abs(plain - want).max() > 1e3 * max(err, 1e-15),
                     f"stencil {stencil}: stencils reach across the sheared boundary (image terms "
                     f"{np.abs(plain - want).max():.2e})")
ck.finish()
