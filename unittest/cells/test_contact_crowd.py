"""fix bloodlb/contact in a crowd like the cells benchmark's: eight 162-vertex cells turned at
random (explicit create_atoms rotations, the same on every processor grid), overlapping, several
wrapped across the periodic boundaries of a tilted (xy) box, many vertices inside other cells.
Its contact count, smallest signed distance and count of vertices inside another cell against an
independent count (numpy: every vertex against every other cell's triangles at all 27 images, the
closest one; inside by winding number), on 1 rank and on 2 ranks (2x1x1, 1x2x1, 1x1x2); the scene
itself (positions) and the energy the same on every grid."""
import numpy as np

from contacttest import DX, EPS, Checks, parse_args, read_dump, run_lammps, winding_number
import morsetest

a = parse_args()
ck = Checks()
mol, X0, T = morsetest.rbc_mesh(a, n=4)
L = (16.0, 14.0, 9.0)
TILT = 2.5
rng = np.random.default_rng(7)
# a 2 x 2 x 2 lattice closer than a cell's diameter, shifted so that cells straddle x = 0, y = 0
# and z = 0 (remap yes wraps part of their vertices)
CENTRES = [((i + 0.1) * L[0] / 2, (j + 0.05) * L[1] / 2, (k + 0.02) * L[2] / 2)
           for k in range(2) for j in range(2) for i in range(2)]
TURNS = [(rng.uniform(0, 360), *rng.normal(size=3)) for _ in CENTRES]


def script(procs):
    s = f"""units micro
atom_style bloodlb/membrane
boundary p p p
newton on on
processors {procs}
atom_modify map array sort 0 0.0
region box prism 0 {L[0]} 0 {L[1]} 0 {L[2]} {TILT} 0 0
create_box 2 box bond/types 1 angle/types 1 dihedral/types 1 extra/bond/per/atom 10 &
  extra/angle/per/atom 10 extra/dihedral/per/atom 24 extra/special/per/atom 60
molecule rbc {mol}
"""
    for c, r in zip(CENTRES, TURNS):
        s += (f"create_atoms 0 single {c[0]!r} {c[1]!r} {c[2]!r} mol rbc 4321 "
              f"rotate {r[0]!r} {r[1]!r} {r[2]!r} {r[3]!r} remap yes units box\n")
    return s + morsetest.RIGID_MEMBRANE_SETUP + f"""fix c mem bloodlb/contact strength {EPS} range {DX!r}
run 0 post no
write_dump all custom f.dump id mol x y z ix iy iz modify format float %.17g sort id
print "E0 $(f_c:%.17g) $(f_c[1]) $(f_c[2]:%.17g) $(f_c[3])"
"""


def run(name, procs, np_):
    out = run_lammps(a.lmp, a.workdir, script(procs), name, np_=np_)
    d = read_dump(f"{a.workdir}/f.dump")
    E = [float(v) for v in next(l for l in out.splitlines() if l.startswith("E0 ")).split()[1:]]
    return d, E


def reference(d):
    """contacts (vertex, other cell) within the range, smallest signed distance, inside count"""
    h = np.array([[L[0], 0, 0], [TILT, L[1], 0], [0, 0, L[2]]])    # rows: box vectors a, b, c
    x = np.stack([d["x"], d["y"], d["z"]], 1)
    img = np.stack([d["ix"], d["iy"], d["iz"]], 1)
    xu = x + img @ h    # each cell whole
    mol = d["mol"].astype(int)
    nv = len(X0)
    shifts = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)]) @ h
    n, smin, inside = 0, np.inf, 0
    for m in range(1, mol.max() + 1):
        Y = xu[(m - 1) * nv:m * nv]
        P = xu[mol != m]
        dist = np.stack([morsetest.mesh_distance(P, Y + s, T) for s in shifts], 1)
        k = dist.argmin(1)
        dmin = dist[np.arange(len(P)), k]
        hit = dmin < DX
        for p, kk, dd in zip(P[hit], k[hit], dmin[hit]):
            w = winding_number(p[None, :], Y + shifts[kk], T)[0]
            s = -dd if abs(w) > 0.5 else dd
            inside += s < 0
            smin = min(smin, s)
        n += int(hit.sum())
    return n, smin, inside


d0, E0 = run("one", "* * *", 1)
n, smin, inside = reference(d0)
ck.check(n >= 100 and inside >= 10 and E0[0] > 0,
         f"the scene: {n} contacts, {inside} of vertices inside another cell, energy {E0[0]:.6g}")
ck.check(E0[1] == n and E0[3] == inside and abs(E0[2] - smin) < 1e-12,
         f"1 rank: {E0[1]:.0f} contacts (reference {n}), {E0[3]:.0f} inside (reference {inside}), smallest "
         f"signed distance {E0[2]:.12g} (reference {smin:.12g})")
for procs in ("2 1 1", "1 2 1", "1 1 2"):
    d, E = run("g" + procs.replace(" ", ""), procs, 2)
    same = all(np.array_equal(d[c], d0[c]) for c in ("x", "y", "z", "mol"))
    dE = abs(E[0] - E0[0]) / E0[0]
    ck.check(same and E[1] == n and E[3] == inside and abs(E[2] - smin) < 1e-12 and dE < 1e-12,
             f"2 ranks {procs}: scene {'the same' if same else 'DIFFERENT'}, {E[1]:.0f} contacts, {E[3]:.0f} "
             f"inside, smallest {E[2]:.12g}, energy within {dE:.1e} of 1 rank")
ck.finish()
