"""fix bloodlb/ibm: 1 rank and 2 ranks (processor grids 2x1x1, 1x2x1 and 1x1x2) give the same vertex
trajectories, for a deformed cell in Lees-Edwards shear that lies across the sheared y boundary
(which is also a rank boundary on 1x2x1), across the x split of 2x1x1 and the z split of 1x1x2;
with the 2-point stencil (the default) on every grid and the 4-point one on 2x1x1. Sums over ranks
(the spread forces, the membrane's ghost forces) change their order with the grid, so the
agreement is to round-off, not bit for bit."""
import numpy as np
from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args, read_dump, run_lammps

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4, name="ico")
DX, DT, STEPS, GDOT = 0.8, 0.0889, 300, 0.02
p = {k: (v * 20.0 if k in ("mu0", "kd", "kc", "ka", "kv") else v) for k, v in HEALTHY.items()}


def run(procs, nranks, stencil="2"):
    tag = procs.replace(" ", "") + "_" + stencil
    s = cell_input(mol, p=p, half=9.6, center=(0.3, 7.5, 0.2), mass=1.0)
    s = s.replace("boundary p p p", f"boundary p p p\nprocessors {procs}")
    s += f"""displace_atoms all random 0.15 0.15 0.15 17 units box
timestep {DT}
fix fl all bloodlb/fluid dx {DX} viscosity 1.2 density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl stencil {stencil}
fix shear all deform 1 xy erate {GDOT} remap v
thermo 100
write_dump all custom start_{tag}.dump id x modify sort id format float %.17g
run {STEPS}
write_dump all custom traj_{tag}.dump id xu yu zu vx vy vz modify sort id format float %.17g
"""
    run_lammps(a.lmp, a.workdir, s, f"decomp_{tag}", np_=nranks)
    d = read_dump(f"{a.workdir}/traj_{tag}.dump")
    return np.stack([d[c] for c in ("xu", "yu", "zu")], axis=1), np.stack([d[c] for c in ("vx", "vy", "vz")], axis=1)


x1, v1 = run("1 1 1", 1)
y0 = 7.5
# the cell has moved with the shear and crossed the y boundary: some vertices above it
ck.check(x1[:, 1].max() > 9.6, f"vertices beyond the sheared boundary (max unwrapped y {x1[:, 1].max():.3f})")
ck.check(abs(x1[:, 0].mean() - 0.3 - GDOT * y0 * STEPS * DT) < 0.01 * GDOT * y0 * STEPS * DT,
         f"the cell is advected by the shear: x centre moved {x1[:, 0].mean() - 0.3:.4f} "
         f"(gamma_dot y t = {GDOT * y0 * STEPS * DT:.4f})")
x0 = read_dump(f"{a.workdir}/start_111_2.dump")["x"]
ck.check(x0.min() < 0.0 < x0.max(), "the cell starts across the x split of 2x1x1 (x = 0)")
x4, v4 = run("1 1 1", 1, "4")
ck.check(np.abs(x4 - x1).max() > 1e-6, f"stencil 4 moves the cell differently (max difference {np.abs(x4 - x1).max():.2e})")
for procs, stencil, xr, vr in (("2 1 1", "2", x1, v1), ("1 2 1", "2", x1, v1), ("1 1 2", "2", x1, v1),
                               ("2 1 1", "4", x4, v4)):
    x2, v2 = run(procs, 2, stencil)
    dx = np.abs(x2 - xr).max()
    dv = np.abs(v2 - vr).max() / np.abs(vr).max()
    ck.check(dx <= 1e-12 * 10.0 and dv <= 1e-10,
             f"stencil {stencil}, {procs}: max |x - x(1 rank)| = {dx:.2e}, max |v - v(1 rank)| / max |v| = {dv:.2e}")
ck.finish()
