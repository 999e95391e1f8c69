"""Lees-Edwards images with a field that varies along x: a box with a static tilt xy = L_x/4
against an untilted box four times as tall that holds the four images explicitly.

The tilted box's periodicity is f(r + b) = f(r) with b = (xy, L_y, 0): the image above is the
box shifted by +xy in x. The tall box (L_x, 4 L_y, L_z) holds the images n = 0..3 one above the
other, image n shifted by n xy, and 4 xy = L_x makes it an ordinary periodic box. A two-way
pulled particle (its force pushes the fluid) in the tilted box, and one in each image of the
tall box, drive a flow that varies along x and y, on top of a shear wave u_x ~ sin(2 pi y/L_y);
the particle starts next to the sheared boundary and crosses it, so its stencil spreads and
interpolates across the offset images. xy is a whole number of lattice spacings, so nothing is
interpolated: the fields and trajectories must agree to round-off. A wrong image direction
(-xy) or offset would put the particle's wake, and the particle, in the wrong place by
L_x/4."""
import os

import numpy as np
from lbtest import Checks, parse_args, read_vti, run_lammps

a = parse_args()
w = a.workdir
ck = Checks()
NX, NY, NZ, STEPS = 16, 8, 6, 600
XY = NX / 4
P0 = np.array([5.3, NY - 0.55, 2.7])      # next to the sheared boundary y = L_y
F = (1.1e-3, 1.7e-3, -0.4e-3)              # pulls it up across the boundary, and along x


def run(tag, images):
    ly = NY * (1 if images == 1 else 4)
    tilt = XY if images == 1 else 0.0
    starts = [P0 + n * np.array([XY, NY, 0.0]) for n in range(images)]
    for p in starts:
        p[0] %= NX
    atoms = "".join(f"create_atoms 1 single {p[0]!r} {p[1]!r} {p[2]!r}\n" for p in starts)
    run_lammps(a.lmp, w, f"""units lj
atom_style atomic
boundary p p p
atom_modify map array
comm_modify cutoff 1.0
region box prism 0 {NX} 0 {ly} 0 {NZ} {tilt} 0 0
create_box 1 box
{atoms}mass 1 1.0
timestep 1.0
neighbor 0.5 bin
neigh_modify every 1 delay 0 check yes
fix fl all bloodlb/fluid dx 1.0 tau 0.8 init wave 0.01 {images} vtk {STEPS} {tag}
fix np all bloodlb/np fluid fl temp 1e-300 seed 1 radius 0.3 coupling two-way
fix push all addforce {F[0]!r} {F[1]!r} {F[2]!r}
dump d all custom 100 traj.{tag} id xu yu zu
dump_modify d sort id format float %.17g
thermo 0
run {STEPS}
""", tag)
    frames = []
    with open(os.path.join(w, f"traj.{tag}")) as f:
        lines = f.read().splitlines()
    for i, line in enumerate(lines):
        if line.startswith("ITEM: ATOMS"):
            frames.append(np.array([[float(v) for v in r.split()[1:]] for r in lines[i + 1:i + 1 + images]]))
    return read_vti(os.path.join(w, f"{tag}.{STEPS}.vti")), np.array(frames)


tilted, Xa = run("tilted", 1)
tall, Xb = run("tall", 4)
ua, ub = tilted["velocity"], tall["velocity"]    # (z, y, x, component)
ra, rb = tilted["density"], tall["density"]
s = int(round(XY))
scale = np.abs(ua).max()
du = dr = 0.0
for n in range(4):
    # tall-box node (i + n s, j + n N_y) is the tilted box's node (i, j)
    layer_u = np.roll(ub[:, n * NY:(n + 1) * NY, :, :], -n * s, axis=2)
    layer_r = np.roll(rb[:, n * NY:(n + 1) * NY, :], -n * s, axis=2)
    du = max(du, np.abs(layer_u - ua).max() / scale)
    dr = max(dr, np.abs(layer_r - ra).max())
# the wrong direction (image shifted by -xy) would differ by the wake's size
wrong = max(np.abs(np.roll(ub[:, n * NY:(n + 1) * NY], +n * s, axis=2) - ua).max() for n in (1, 3)) / scale
varies = np.abs(ua - ua.mean(axis=2, keepdims=True)).max() / scale
print(f"fields: max |du|/max|u| = {du:.2e}, max |drho| = {dr:.2e}; with the image shifted the other "
      f"way {wrong:.2e}; x variation of u {varies:.2e} of its maximum")
ck.check(varies > 1e-3 and wrong > 1e-4, f"the flow varies along x ({varies:.1e}) and a wrong image "
         f"direction would show ({wrong:.1e})")
ck.check(du < 1e-12 and dr < 1e-12, f"tilted box vs its 4 images: velocity {du:.1e}, density {dr:.1e}")
ck.check(Xa[-1, 0, 1] > NY + 0.3, f"the particle crossed the sheared boundary (y from {P0[1]} to "
         f"{Xa[-1, 0, 1]:.4f} unwrapped)")
dx_traj = np.abs(Xb[:, 0, :] - Xa[:, 0, :]).max()
ck.check(dx_traj < 1e-12, f"particle trajectory, tilted box vs image 0 of the tall box: {dx_traj:.1e}")
# the other three images move exactly as image 0, shifted by n b (x modulo L_x)
dimg = 0.0
for n in range(1, 4):
    d = Xb[:, n, :] - Xb[:, 0, :] - np.array([n * XY, n * NY, 0.0])
    d[:, 0] = (d[:, 0] + NX / 2) % NX - NX / 2
    dimg = max(dimg, np.abs(d).max())
ck.check(dimg < 1e-12, f"the tall box's four particles are images of each other: {dimg:.1e}")
ck.finish()
