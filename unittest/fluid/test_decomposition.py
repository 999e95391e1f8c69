"""Decomposition invariance: 1 rank, 2 ranks as 2x1x1, 1x2x1 and 1x1x2, and 4 ranks as 4x1x1 and
2x2x1 give the same fields bit for bit, with Lees-Edwards shear whose tilt flips several times
during the run, a body force and a random initial field. With 2 ranks along x the offset image of
the sheared boundary spans both ranks; along y the two sheared boundaries belong to different
ranks. With x split and y not (2x1x1, 4x1x1) the images fill their own x halo columns and go with
the x faces in one round of messages; 4x1x1 (2-3 nodes per rank) has each image row come from up
to three ranks; 2x2x1 is the x split that still takes its corners from the x faces."""
import numpy as np
from lbtest import HEADER, Checks, box, parse_args, read_vti, run_lammps, thermo

a = parse_args()
ck = Checks()
nx, ny, nz, steps = 10, 8, 6, 400
# the tilt grows by erate Ly = 0.064 per step (the image speed U, Mach 0.11): it passes Lx/2 = 5
# first after 78 steps, then every Lx/U = 156 steps, so the box flips at steps ~78, 234 and 390
erate = 8e-3
fields = {}
GRIDS = [(1, "1 1 1"), (2, "2 1 1"), (2, "1 2 1"), (2, "1 1 2"), (4, "4 1 1"), (4, "2 2 1")]
for np_, grid in GRIDS:
    tag = "g" + grid.replace(" ", "")
    out = run_lammps(a.lmp, a.workdir, HEADER + f"processors {grid}\n" + box(nx, ny, nz) + f"""
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau 0.75 force 1e-6 0 -1e-6 init random 0.02 0.02 3 vtk {steps} {tag}
fix sh all deform 1 xy erate {erate} remap v flip yes
thermo_style custom step xy f_fl[7]
thermo 10
run {steps}
""", tag, np_)
    fields[grid] = read_vti(f"{a.workdir}/{tag}.{steps}.vti")
    if grid == "1 1 1":
        xy = thermo(out)[0]["Xy"]
        flips = int(np.sum(np.diff(xy) < 0))    # a flip is the only way the tilt can decrease
ref = fields["1 1 1"]
scale = np.abs(ref["velocity"]).max()
for _, grid in GRIDS[1:]:
    d = fields[grid]
    du = np.abs(d["velocity"] - ref["velocity"]).max() / scale
    dr = np.abs(d["density"] - ref["density"]).max()
    ck.check(du == 0 and dr == 0, f"processors {grid}: max |du|/max|u| = {du:.1e}, max |drho| = {dr:.1e} (0 expected)")
ck.check(flips == 3 and np.abs(xy).max() <= nx / 2 + erate * ny,    # (one step past Lx/2 at most)
         f"the box flipped {flips} times (3 expected), |xy| <= Lx/2 throughout")
ck.check(abs(ref["offset"]) > 0, f"the image was offset ({ref['offset']:.4f})")
ck.finish()
