"""fix bloodlb/fluid velocity points: the sweep writes no velocity, and the nodes the particles'
stencils reach (on the rank, or asked for by a neighbour for its halo) are computed after it from
the stored populations and the step's force. The trajectories must be those of velocity sweep
(the sweep writes every node) bit for bit: two-way Brownian particles pushed by a force in a
random fluid in a tilted, sheared box, with stencils across the sheared y boundary (images
interpolated between two nodes), the periodic ends and the rank splits, for the 2-, 3- and
4-point stencils on 1 rank and the processor grids 2x1x1, 1x2x1 and 1x1x2. A node missed (not
computed, or computed without the spread force of the step) leaves a stale or different value
in a particle's velocity. The fluid's 9th output counts the nodes made after the sweep: 0 with
velocity sweep, a few per particle with velocity points (the keyword acts)."""
import numpy as np

from bloodlb import grid_input
from lbtest import Checks, parse_args, read_dump, run_lammps, thermo, write_particles

a = parse_args()
ck = Checks()
NX, NY, NZ, TILT, ERATE, STEPS = 20, 12, 10, 3.4, 0.002, 12
rng = np.random.default_rng(41)
N = 48
pos = rng.uniform(0.0, 1.0, size=(N, 3)) * [NX, NY, NZ]
# a third within a node of the sheared y ends, others near the x, y and z splits and ends
pos[0:16:2, 1] = rng.uniform(0.05, 1.0, 8)
pos[1:16:2, 1] = rng.uniform(NY - 1.0, NY - 0.05, 8)
pos[16:22, 0] = rng.uniform(NX / 2 - 1.0, NX / 2 + 1.0, 6)
pos[22:28, 0] = rng.uniform(-1.0, 1.0, 6) % NX
pos[28:34, 1] = rng.uniform(NY / 2 - 1.0, NY / 2 + 1.0, 6)
pos[34:40, 2] = rng.uniform(NZ / 2 - 1.0, NZ / 2 + 1.0, 6)
pos[40:46, 2] = rng.uniform(-1.0, 1.0, 6) % NZ
pos[:, 0] += TILT * pos[:, 1] / NY    # inside the tilted cell
write_particles(f"{a.workdir}/atoms.data", pos, (NX, NY, NZ), TILT)


def run(procs, stencil, mode):
    tag = f"{procs.replace(' ', '')}_{stencil}_{mode}"
    s, nranks = grid_input(procs)
    s += f"""fix fl all bloodlb/fluid dx 1.0 tau 0.9 density 1.0 init random 0.01 0.01 7 velocity {mode}
fix shear all deform 1 xy erate {ERATE} remap v
fix np all bloodlb/np fluid fl temp 1e-4 seed 5 radius 0.2 coupling two-way friction_g 20 stencil {stencil}
fix push all addforce 2e-3 1e-3 -5e-4
thermo_style custom step f_fl[9]
thermo 1
dump d all custom 1 traj_{tag}.dump id xu yu zu
dump_modify d sort id format float %.17g
run {STEPS}
"""
    out = run_lammps(a.lmp, a.workdir, s, f"sparse_{tag}", np_=nranks, timeout=300)
    _, fr = read_dump(f"{a.workdir}/traj_{tag}.dump")
    return np.array(fr), thermo(out)[-1]["f_fl[9]"]


for stencil in ("2", "3", "4"):
    for procs in ("1 1 1", "2 1 1", "1 2 1", "1 1 2"):
        dense, made_dense = run(procs, stencil, "sweep")
        sparse, made = run(procs, stencil, "points")
        same = dense.shape == sparse.shape and np.array_equal(dense, sparse)
        diff = np.abs(dense - sparse).max() if dense.shape == sparse.shape else np.inf
        ck.check(same, f"stencil {stencil}, processors {procs}: velocity points gives the trajectories of "
                 f"velocity sweep bit for bit over {STEPS} steps (max difference {diff:.2e})")
        width = {"2": 2, "3": 3, "4": 4}[stencil]
        # after every step: each particle's stencil (some shared, some beyond the rank), and none
        # made when the sweep writes the field
        ck.check(np.all(made_dense == 0) and np.all(made[1:] >= N * width ** 3 // 2)
                 and np.all(made[1:] <= 4 * N * width ** 3),
                 f"stencil {stencil}, processors {procs}: nodes made after the sweep: {int(made[-1])} with "
                 f"velocity points ({N} particles of {width ** 3} nodes), {int(made_dense.max())} with velocity sweep")
        moved = np.abs(sparse[-1] - sparse[0]).max()
        ck.check(moved > 1e-3, f"stencil {stencil}, processors {procs}: the particles moved ({moved:.2e})")
ck.finish()
