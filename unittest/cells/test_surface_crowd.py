"""The point-surface fixes in a crowd like the cells benchmark's: eight 162-vertex cells turned at
random (explicit create_atoms rotations, the same on every processor grid), overlapping, several
wrapped across the periodic boundaries of a tilted (xy) box, many vertices inside other cells,
and NPs just outside the membranes.
1. fix bloodlb/contact: its contact count, smallest signed distance and count of vertices inside
   another cell against an independent count (numpy: every vertex against every other cell's
   triangles at all 27 images, the closest one; inside by winding number);
2. fix bloodlb/morse: its NP-cell contacts (distance < r0) and smallest distance against the same
   count for the NPs;
both on 1 rank and on 2 ranks (2x1x1, 1x2x1, 1x1x2), the scene itself (positions) and the
energies the same on every grid."""
import numpy as np

from contacttest import DX, EPS, Checks, parse_args, read_dump, run_lammps, winding_number
import morsetest
from morsetest import BETA, DE, R0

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


def script(procs, nps=()):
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
    for p in nps:
        s += f"create_atoms 2 single {p[0]!r} {p[1]!r} {p[2]!r} remap yes units box\n"
    s += morsetest.RIGID_MEMBRANE_SETUP + f"fix c mem bloodlb/contact strength {EPS} range {DX!r}\n"
    if len(nps):
        s += f"fix m np bloodlb/morse membrane mem De {DE!r} beta {BETA} r0 {R0!r} implicit no\n"
    return s + f"""run 0 post no
write_dump all custom f.dump id mol x y z ix iy iz modify format float %.17g sort id
print "E0 $(f_c:%.17g) $(f_c[1]) $(f_c[2]:%.17g) $(f_c[3])"
""" + ('print "M0 $(f_m:%.17g) $(f_m[1]) $(f_m[2]:%.17g) $(f_m[6])"\n' if len(nps) else "")


def run(name, procs, np_, nps=()):
    out = run_lammps(a.lmp, a.workdir, script(procs, nps), name, np_=np_)
    d = read_dump(f"{a.workdir}/f.dump")
    vals = {k: [float(v) for v in l.split()[1:]] for l in out.splitlines() for k in ("E0", "M0")
            if l.startswith(k + " ")}
    return d, vals["E0"], vals.get("M0")


H = np.array([[L[0], 0, 0], [TILT, L[1], 0], [0, 0, L[2]]])    # rows: box vectors a, b, c
SHIFTS = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)]) @ H


def whole_cells(d):
    """the vertices (type 1, the first atoms) with each cell whole, and their molecule IDs"""
    m = d["mol"] > 0
    x = np.stack([d["x"], d["y"], d["z"]], 1) + np.stack([d["ix"], d["iy"], d["iz"]], 1) @ H
    return x[m], d["mol"][m].astype(int)


def reference(d):
    """contacts (vertex, other cell) within the range, smallest signed distance, inside count"""
    xu, mol = whole_cells(d)
    nv = len(X0)
    shifts = SHIFTS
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


def np_reference(P, d):
    """NP-cell pairs within r0 and the smallest NP-membrane distance (the NPs are outside)"""
    xu, mol = whole_cells(d)
    nv = len(X0)
    dist = np.stack([np.stack([morsetest.mesh_distance(P, xu[(m - 1) * nv:m * nv] + sh, T) for sh in SHIFTS], 1).min(1)
                     for m in range(1, mol.max() + 1)], 1)
    return int((dist < R0).sum()), dist.min()


# the cells alone, for their positions
d0, _, _ = run("cells", "* * *", 1)
n, smin, inside = reference(d0)
ck.check(n >= 100 and inside >= 10,
         f"the scene: {n} vertex-cell contacts, {inside} of vertices inside another cell")
# NPs within 0.1 um or so of the membranes, those outside every cell (fix bloodlb/morse refuses
# NPs inside a cell)
xu, cmol = whole_cells(d0)
P = xu[rng.choice(len(xu), 400, replace=False)] + rng.normal(scale=0.05, size=(400, 3))
out = np.ones(len(P), bool)
for m in range(1, cmol.max() + 1):
    for sh in SHIFTS:
        out &= np.abs(winding_number(P, xu[cmol == m] + sh, T)) < 0.5
P = P[out]
nm, dm = np_reference(P, d0)
ck.check(nm >= 50, f"the NPs: {len(P)} outside the cells, {nm} NP-cell pairs within r0 = {R0:.3g}")
E0 = M0 = None
for procs, np_ in (("* * *", 1), ("2 1 1", 2), ("1 2 1", 2), ("1 1 2", 2)):
    d, E, M = run("g" + procs.replace(" ", "").replace("*", "x"), procs, np_, P)
    E0, M0 = E0 or E, M0 or M
    same = all(np.array_equal(d[c][:len(xu)], d0[c]) for c in ("x", "y", "z", "mol"))
    dE, dM = abs(E[0] - E0[0]) / E0[0], abs(M[0] - M0[0]) / M0[0]
    where = "1 rank" if np_ == 1 else f"2 ranks {procs}"
    ck.check(same and E[1] == n and E[3] == inside and abs(E[2] - smin) < 1e-12 and dE < 1e-12,
             f"{where}: cells {'the same' if same else 'DIFFERENT'}; contact: {E[1]:.0f} contacts (reference {n}), "
             f"{E[3]:.0f} inside (reference {inside}), smallest {E[2]:.12g} (reference {smin:.12g}), energy within "
             f"{dE:.1e} of 1 rank")
    ck.check(M[1] == nm and abs(M[2] - dm) < 1e-12 and M[3] == 0 and dM < 1e-12,
             f"{where}: morse: {M[1]:.0f} contacts (reference {nm}), smallest {M[2]:.12g} (reference {dm:.12g}), "
             f"{M[3]:.0f} inside, energy within {dM:.1e} of 1 rank")
ck.finish()
