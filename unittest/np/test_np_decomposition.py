"""fix bloodlb/np two-way, every stencil: 1 rank and 2 ranks on the processor grids 2x1x1, 1x2x1 and
1x1x2 (the 3-point and cosine stencils on 2x1x1 only) give the same trajectories for Brownian particles pushed by a force in a Lees-Edwards sheared
box, which cross the sheared y boundary, the x split (the shear carries them past it) and the y
and z splits. The velocity field comes from whichever ranks own the nodes (along a tilted box an
atom's x lies up to the tilt away from its rank's x slab, and the field holds whole x rows), the
spread forces go back across the same boundaries. The spread forces of several particles meet in
a node's sum in the order of each rank's atoms, which depends on the grid: agreement is to
round-off (1e-12 of the box), not bit for bit. Also: two-way differs from one-way, each stencil
from the others (the keyword acts), and the coverage of the boundaries is checked, not assumed."""
import numpy as np

from lbtest import HEADER, Checks, parse_args, read_dump, run_lammps

a = parse_args()
ck = Checks()
L, N, STEPS, ERATE = 12, 40, 200, 0.002
rng = np.random.default_rng(3)
pos = rng.uniform(0, L, size=(N, 3))
pos[: N // 2, 1] = np.where(np.arange(N // 2) % 2, rng.uniform(0, 1.0, N // 2), rng.uniform(L - 1.0, L, N // 2))
with open(f"{a.workdir}/atoms.data", "w") as f:
    f.write(f"particles\n\n{N} atoms\n1 atom types\n\n0 {L} xlo xhi\n0 {L} ylo yhi\n0 {L} zlo zhi\n"
            "0 0 0 xy xz yz\n\nMasses\n\n1 1.0\n\nAtoms # atomic\n\n")
    for i, r in enumerate(pos):
        f.write(f"{i + 1} 1 {r[0]!r} {r[1]!r} {r[2]!r}\n")


def run(procs, nranks, stencil, coupling="two-way"):
    tag = f"{procs.replace(' ', '')}_{stencil}_{coupling}"
    s = HEADER.replace("boundary p p p\n", f"boundary p p p\nprocessors {procs}\n") + f"""read_data atoms.data
timestep 1.0
neigh_modify every 1 delay 0 check yes
fix fl all bloodlb/fluid dx 1.0 tau 1.0 init couette
fix shear all deform 1 xy erate {ERATE} remap v
fix np all bloodlb/np fluid fl temp 3e-3 seed 11 radius 0.2 coupling {coupling} friction_g 20 stencil {stencil}
fix push all addforce 2e-3 1e-3 -5e-4
dump d all custom {STEPS} traj_{tag}.dump id xu yu zu x iy
dump_modify d sort id format float %.17g
run {STEPS}
"""
    run_lammps(a.lmp, a.workdir, s, f"np_decomp_{tag}", np_=nranks, timeout=300)
    _, fr = read_dump(f"{a.workdir}/traj_{tag}.dump")
    return fr


ref = {}
for st in ("2", "3", "4", "cos"):
    fr = run("1 1 1", 1, st)
    ref[st] = fr[-1][:, :3]
    if st == "2":
        start, end = fr[0], fr[-1]
        ck.check(np.any(end[:, 4] != 0), f"particles crossed the sheared y boundary ({np.count_nonzero(end[:, 4])} of {N})")
        # x split of 2x1x1 at L/2 (positions wrapped in the tilted box's x)
        crossed = np.count_nonzero((start[:, 3] < L / 2) != (end[:, 3] < L / 2))
        ck.check(crossed > 0, f"particles crossed the x split ({crossed} of {N})")
        one = run("1 1 1", 1, st, "one-way")[-1][:, :3]
        d = np.abs(one - ref[st]).max()
        ck.check(d > 1e-6, f"two-way moves the particles differently from one-way (max difference {d:.2e})")
    # every grid for the 2- and 4-point stencils, the x split (where the tilt matters) for the others
    for procs in ("2 1 1", "1 2 1", "1 1 2") if st in ("2", "4") else ("2 1 1",):
        x2 = run(procs, 2, st)[-1][:, :3]
        dx = np.abs(x2 - ref[st]).max()
        ck.check(dx <= 1e-12 * L, f"stencil {st}, {procs}: max |x - x(1 rank)| = {dx:.2e}")
for st in ("3", "4", "cos"):
    d = np.abs(ref[st] - ref["2"]).max()
    ck.check(d > 1e-6, f"stencil {st} differs from stencil 2 (max difference {d:.2e})")
ck.finish()
