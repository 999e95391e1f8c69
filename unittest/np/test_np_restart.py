"""fix bloodlb/np with coupling two-way, restarted mid-run, continues the uninterrupted
trajectory: 40 Brownian particles pushed by fix addforce (so that the spread forces drive the
fluid), in a Lees-Edwards sheared box, 2N steps in one go against N steps + write_restart +
read_restart (fixes re-specified) + N steps, the second half on 1 rank and on 2 (processors 2 1 1
and 1 2 1). The particles at 2N must sit where the uninterrupted run puts them and the fluid's
momentum must match, to round-off (1e-12 of the box and of the momentum scale: read_restart
remaps wrapped positions through the tilted box's lamda coordinates, and 2 ranks sum the spread
forces in another order; measured 2e-14). The coupled state a restart must carry: the last
step's spread force, which defines the fluid velocity u = (J + F/2)/rho the particles move with
after it (fix bloodlb/fluid writes it), the populations, and the noise's step. The test also
checks that the coupling acts: the same run one-way ends a lattice spacing away."""
import numpy as np

from lbtest import HEADER, Checks, parse_args, read_dump, run_lammps, thermo

a = parse_args()
ck = Checks()
L, N, STEPS, ERATE = 12, 40, 200, 0.002
rng = np.random.default_rng(5)
pos = rng.uniform(0, L, size=(N, 3))
with open(f"{a.workdir}/atoms.data", "w") as f:
    f.write(f"particles\n\n{N} atoms\n1 atom types\n\n0 {L} xlo xhi\n0 {L} ylo yhi\n0 {L} zlo zhi\n"
            "0 0 0 xy xz yz\n\nMasses\n\n1 1.0\n\nAtoms # atomic\n\n")
    for i, r in enumerate(pos):
        f.write(f"{i + 1} 1 {r[0]!r} {r[1]!r} {r[2]!r}\n")

FIXES = """fix fl all bloodlb/fluid dx 1.0 tau 1.0 init couette
fix shear all deform 1 xy erate {erate} remap v
fix np all bloodlb/np fluid fl temp 3e-3 seed 11 radius 0.2 coupling {coupling} friction_g 20
fix push all addforce 2e-3 1e-3 -5e-4
thermo_style custom step f_fl[2] f_fl[3] f_fl[4]
thermo_modify format float %.17g
thermo {every}
"""


def run(tag, steps, nranks=1, procs="1 1 1", coupling="two-way", restart_in=None, restart_out=None):
    if restart_in:
        s = f"processors {procs}\nread_restart {restart_in}\ncomm_modify cutoff 1.0\n"
    else:
        s = HEADER.replace("boundary p p p\n", f"boundary p p p\nprocessors {procs}\n") + "read_data atoms.data\n"
    s += "timestep 1.0\nneigh_modify every 1 delay 0 check yes\n"
    s += FIXES.format(erate=ERATE, coupling=coupling, every=STEPS // 2)
    s += f"dump d all custom {steps} traj_{tag}.dump id xu yu zu\ndump_modify d sort id format float %.17g\n"
    s += f"run {steps}\n" + (f"write_restart {restart_out}\n" if restart_out else "")
    out = run_lammps(a.lmp, a.workdir, s, f"np_restart_{tag}", np_=nranks, timeout=300)
    _, fr = read_dump(f"{a.workdir}/traj_{tag}.dump")
    return fr[-1][:, :3], thermo(out)[-1]


x_ref, t_ref = run("full", STEPS)
p_ref = np.array([t_ref[f"f_fl[{k}]"][-1] for k in (2, 3, 4)])
x_one, _ = run("oneway", STEPS, coupling="one-way")
d1 = np.abs(x_one - x_ref).max()
ck.check(d1 > 1e-6, f"two-way ends elsewhere than one-way (max difference {d1:.2e}): the coupling acts")

run("first", STEPS // 2, restart_out="np.restart")
# the fluid's momentum scale: the particles' total pushing force over the run
scale = N * np.linalg.norm([2e-3, 1e-3, -5e-4]) * STEPS
for procs, nranks in (("1 1 1", 1), ("2 1 1", 2), ("1 2 1", 2)):
    tag = "second_" + procs.replace(" ", "")
    x, t = run(tag, STEPS // 2, nranks, procs, restart_in="np.restart")
    dx = np.abs(x - x_ref).max()
    dp = np.abs(np.array([t[f"f_fl[{k}]"][-1] for k in (2, 3, 4)]) - p_ref).max()
    ck.check(dx <= 1e-12 * L and dp <= 1e-12 * scale,
             f"restart at step {STEPS // 2}, second half on {procs}: max |x - x(uninterrupted)| = {dx:.2e}, "
             f"fluid momentum off by {dp:.2e} (scale {scale:.2e})")
ck.finish()
