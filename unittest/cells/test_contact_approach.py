"""fix bloodlb/contact: two cells (162 vertices, each moved rigidly: fix aveforce gives every
vertex its cell's mean force, so the cells translate without turning or deforming; fix setforce
keeps them on their axis, y) driven head-on against each other by
opposite constant forces, with a viscous drag, come to rest in contact without overlapping:

1. they stop (the gap changes by < 1e-4 of the range over the last quarter of the run) at a
   smallest separation between 0 and the range (one lattice spacing);
2. no vertex of either cell is inside the other: the winding number of the other cell's closed
   surface (unittest/np/morsetest.py, independent of the fix) is < 1/2 at every vertex, and the
   fix saw no vertex on the inner side of a membrane at any thermo output (vector element 3);
3. at rest the contact forces balance the drive: the total contact force on each cell is minus
   its drive along the axis to 1e-4 (the drag of what motion is left is far below that)."""
import numpy as np

from contacttest import DX, EPS, Checks, header, parse_args, read_dump, run_lammps, two_cells, winding_number

a = parse_args()
ck = Checks()
names, XA, XB, T = two_cells(a, g0=1.0, seed=6, centre=(0.0, 0.0, 0.0))
NV = len(XA)
FTOT = 5.0e-3      # drive on each cell (force units); ~40% of the contact's force at half the range
GAMMA = 0.2        # drag per vertex: overdamped against the contact's stiffness
NSTEP = 6000
body = f"""group A molecule 1
group B molecule 2
timestep 2.0
fix c mem bloodlb/contact strength {EPS} range {DX!r}
fix_modify c energy yes
fix move mem nve
fix visc mem viscous {GAMMA}
fix pa A addforce 0 {FTOT / NV!r} 0
fix pb B addforce 0 {-FTOT / NV!r} 0
fix side mem setforce 0.0 NULL 0.0
fix ra A aveforce 0.0 0.0 0.0
fix rb B aveforce 0.0 0.0 0.0
thermo_style custom step pe f_c f_c[1] f_c[2] f_c[3]
thermo_modify format float %.12g
thermo {NSTEP // 8}
run {NSTEP}
write_dump all custom end.dump id mol xu yu zu modify format float %.17g sort id
unfix pa
unfix pb
unfix visc
unfix side
unfix ra
unfix rb
compute fa A reduce sum fx fy fz
compute fb B reduce sum fx fy fz
thermo_style custom step c_fa[1] c_fa[2] c_fa[3] c_fb[1] c_fb[2] c_fb[3]
run 0 post no
print "FA $(c_fa[1]:%.17g) $(c_fa[2]:%.17g) $(c_fa[3]:%.17g)"
print "FB $(c_fb[1]:%.17g) $(c_fb[2]:%.17g) $(c_fb[3]:%.17g)"
"""
out = run_lammps(a.lmp, a.workdir, header(names, XA, XB) + body, "approach")
rows = out.split("Step PotEng f_c")[1].split("Loop time")[0].splitlines()[1:]
rows = [r.split() for r in rows if r.strip()]
step = np.array([int(r[0]) for r in rows])
smin = np.array([float(r[4]) for r in rows])
ninside = np.array([float(r[5]) for r in rows])
last = smin[step >= 0.75 * NSTEP]
ck.check(0.0 < smin[-1] < DX and np.ptp(last) < 1e-4 * DX,
         f"stopped at a smallest separation {smin[-1]:.5g} (range {DX:.4g}); change over the last quarter "
         f"{np.ptp(last):.1e}; separations along the run {np.array2string(smin, precision=3)}")
d = read_dump(f"{a.workdir}/end.dump")
P = np.stack([d["xu"], d["yu"], d["zu"]], 1)
PA, PB = P[:NV], P[NV:]
wA = winding_number(PA, PB, T)    # vertices of A in B's surface
wB = winding_number(PB, PA, T)
ck.check(max(wA.max(), wB.max()) < 0.5 and ninside.max() == 0,
         f"no vertex inside the other cell: largest winding number {max(wA.max(), wB.max()):.2e}; "
         f"vertices on the inner side seen by the fix: {ninside.max():.0f}")
FA = np.array([float(v) for v in next(l for l in out.splitlines() if l.startswith("FA ")).split()[1:]])
FB = np.array([float(v) for v in next(l for l in out.splitlines() if l.startswith("FB ")).split()[1:]])
dev = max(abs(FA[1] + FTOT), abs(FB[1] - FTOT)) / FTOT
ck.check(dev < 1e-4, f"contact force on A {FA[1]:.6g}, on B {FB[1]:.6g} balance the drives +-{FTOT}: "
         f"within {dev:.1e} (relative)")
ck.finish()
