"""fix bloodlb/ibm, rigid limit: a stiff cell (the mesh tool's biconcave disc, 162 vertices,
radius 3.9 = 4.9 dx, symmetry axis along the vorticity z, moduli such that Ca = eta gdot R / mu0
~ 1e-3) in Lees-Edwards shear at Re = gdot R^2 / nu ~ 1e-2.

1. It spins with omega_z = gamma_dot / 2. For a body of revolution (here 5-fold symmetric) with
   its axis along the vorticity, the strain of the flow exerts no torque about the axis, so this
   holds in Stokes flow whatever its size: the trilinear stencil's effective-radius bias does not
   enter. What remains is O(Ca) from the membrane's compliance, O(Re), the Lees-Edwards images
   (their stresslets give vorticity O((R/L)^3) ~ 1% here, with a small prefactor) and the
   lattice's sub-grid position dependence of the interpolated velocity: 2% (the issue's target)
   covers them. omega = L_z / I_zz from the vertex positions and velocities relative to the
   centre; for a rigid rotation it is exact, and strain adds nothing for this symmetric body.
   The velocities that remain after the rigid motion is taken out must be small (a passive
   tracer would keep the strain, gamma_dot R / 2, and have the same omega).
2. It advects with the local fluid velocity: Lees-Edwards shear is homogeneous in the sheared
   frame, so a body at y_c moves at gamma_dot y_c (y from the box centre, where the LE frame is
   at rest), with no y or z drift: checked to 1% of gamma_dot R.
"""
import numpy as np
from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args, read_dump, run_lammps

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4, name="ico")
DX, DT, STEPS, GDOT, ETA, R = 0.8, 0.0889, 600, 5e-4, 1.2, 3.91
YC = 2.0
STIFF = 400.0
# shear and local area moduli (and bending) STIFF times the healthy cell's; the global area and
# volume terms, stiff per unit of mu0 already, 20 times: stiffer ones need a smaller timestep
p = {k: (v * STIFF if k in ("mu0", "kd", "kc") else v * 20.0 if k in ("ka", "kv") else v)
     for k, v in HEALTHY.items()}
ca = ETA * GDOT * R / p["mu0"]
print(f"Ca = {ca:.2e}, Re = {GDOT * R * R / ETA:.2e}, mu0 dt / (eta dx) = {p['mu0'] * DT / (ETA * DX):.3f}")

s = cell_input(mol, p=p, half=9.6, center=(0.3, YC, 0.2), mass=1.0)
s += f"""timestep {DT}
fix fl all bloodlb/fluid dx {DX} viscosity {ETA} density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl
fix shear all deform 1 xy erate {GDOT} remap v
thermo 100
run {STEPS}
write_dump all custom end.dump id xu yu zu vx vy vz modify sort id format float %.17g
"""
run_lammps(a.lmp, a.workdir, s, "rigid")
d = read_dump(f"{a.workdir}/end.dump")
X = np.stack([d[c] for c in ("xu", "yu", "zu")], axis=1)
V = np.stack([d[c] for c in ("vx", "vy", "vz")], axis=1)
xc, vc = X.mean(axis=0), V.mean(axis=0)
r, w = X - xc, V - vc
omega = np.sum(r[:, 0] * w[:, 1] - r[:, 1] * w[:, 0]) / np.sum(r[:, 0] ** 2 + r[:, 1] ** 2)
print(f"omega_z = {omega:.6e}, -gamma_dot/2 = {-GDOT / 2:.6e}")
# x velocity gdot y: the vorticity is -gdot along z
ck.check(abs(omega / (-GDOT / 2) - 1) <= 0.02, f"spin omega_z / (-gamma_dot/2) = {omega / (-GDOT / 2):.5f} (2%)")
# a tracer that only followed the flow would show the same omega (the rotational part of simple
# shear is gamma_dot/2): what makes it a rigid body is that the strain part of the vertex
# velocities, gamma_dot R / 2 for a tracer, is gone, to O(Ca)
rigid = np.stack([-omega * r[:, 1], omega * r[:, 0], np.zeros(len(r))], axis=1)
resid = np.sqrt(np.mean(np.sum((w - rigid) ** 2, axis=1))) / (GDOT * R)
ck.check(resid <= 0.02, f"rms non-rigid vertex velocity {resid:.2e} of gamma_dot R (a tracer: about 0.4; 2%)")
want = np.array([GDOT * xc[1], 0.0, 0.0])
err = np.abs(vc - want).max() / (GDOT * R)
ck.check(err <= 0.01, f"centre velocity {vc} at y_c = {xc[1]:.4f} against (gamma_dot y_c, 0, 0) = {want}: "
         f"{err:.2e} of gamma_dot R (1%)")
ck.finish()
