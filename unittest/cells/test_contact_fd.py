"""fix bloodlb/contact in LAMMPS: forces against its energy, for two 162-vertex cells in near
contact across the periodic and sheared boundary of a tilted box (the contact sits at the box's
lower corner, so it straddles the x, the sheared y and the z boundaries).

1. Central differences of the energy (step h = 1e-6 um) against the force on every vertex of
   both cells in one random configuration (vertices moved at random, cell B turned), and on the
   loaded vertices and 20 others in a second one: the
   truncation error is ~h^2/delta^2 ~ 1e-11 and the round-off eps * E / h ~ 1e-10 of the force
   scale, so max |F + dE/dx| / max |F| < 1e-6 leaves room only for a wrong force (a missing
   gradient term is of order 1, a wrong cell pairing or a lost ghost force too).
2. The forces sum to zero and carry no torque (unwrapped positions); the virial of fix_modify
   virial yes equals sum x (x) F.
3. No self-contact: one cell squashed flat (its two faces closer than the cutoff) has zero energy
   and force, while two such cells stacked within the cutoff do touch."""
import numpy as np

from contacttest import DX, EPS, Checks, gap, header, parse_args, read_dump, run_lammps, two_cells

a = parse_args()
ck = Checks()
H = 1e-6


def fix_lines(extra=""):
    return f"""fix c mem bloodlb/contact strength {EPS} range {DX!r} {extra}
fix_modify c energy yes virial yes
compute p all pressure NULL virial
thermo_style custom step pe f_c f_c[1] f_c[2] f_c[3] c_p[1] c_p[2] c_p[3] c_p[4] c_p[5] c_p[6] vol
thermo_modify format float %.17g
run 0 post no
write_dump all custom f.dump id mol xu yu zu fx fy fz modify format float %.17g sort id
print "E0 $(f_c:%.17g)"
"""


def fd_body(ids):
    s = "group gfd empty\n"
    for i in ids:
        s += f"group gfd clear\ngroup gfd id {i}\n"
        for d in range(3):
            mv = [0.0, 0.0, 0.0]
            mv[d] = H
            s += f"displace_atoms gfd move {mv[0]} {mv[1]} {mv[2]} units box\nrun 0 post no\n"
            s += f'print "EP {i} {d} $(f_c:%.17g)"\n'
            mv[d] = -2 * H
            s += f"displace_atoms gfd move {mv[0]} {mv[1]} {mv[2]} units box\nrun 0 post no\n"
            s += f'print "EM {i} {d} $(f_c:%.17g)"\n'
            mv[d] = H
            s += f"displace_atoms gfd move {mv[0]} {mv[1]} {mv[2]} units box\n"
    return s


for seed, g0, every in ((1, 0.08, True), (2, 0.15, False)):
    names, XA, XB, T = two_cells(a, g0=g0, seed=seed)
    nv = 2 * len(XA)
    if every:
        ids = list(range(1, nv + 1))
    else:    # the vertices under load (from a first run) and 20 others
        out = run_lammps(a.lmp, a.workdir, header(names, XA, XB) + fix_lines(), f"ref{seed}")
        d = read_dump(f"{a.workdir}/f.dump")
        fv = np.linalg.norm(np.stack([d["fx"], d["fy"], d["fz"]], 1), axis=1)
        free = np.flatnonzero(fv == 0)
        ids = sorted([int(i) + 1 for i in np.flatnonzero(fv > 0)] +
                     [int(i) + 1 for i in np.random.default_rng(seed).choice(free, 20, replace=False)])
    out = run_lammps(a.lmp, a.workdir, header(names, XA, XB) + fix_lines() + "thermo_style custom step\n"
                     + fd_body(ids), f"fd{seed}")
    d = read_dump(f"{a.workdir}/f.dump")
    F = np.stack([d["fx"], d["fy"], d["fz"]], 1)
    P = np.vstack([XA, XB])    # as placed: the images in contact (dump's xu differ by box vectors)
    lines = out.splitlines()
    ep = {(int(l.split()[1]), int(l.split()[2])): float(l.split()[3]) for l in lines if l.startswith("EP ")}
    em = {(int(l.split()[1]), int(l.split()[2])): float(l.split()[3]) for l in lines if l.startswith("EM ")}
    E0 = float(next(l for l in lines if l.startswith("E0 ")).split()[1])
    G = np.array([[(ep[(i, c)] - em[(i, c)]) / (2 * H) for c in range(3)] for i in ids])
    fmax = np.abs(F).max()
    err = np.abs(F[np.array(ids) - 1] + G).max() / fmax
    row = next(l for l in lines if l.split()[:1] == ["0"] and len(l.split()) == 13).split()
    ncontact, smin = int(float(row[3])), float(row[4])
    nloaded = int((np.linalg.norm(F, axis=1) > 1e-9 * fmax).sum())
    ck.check(err < 1e-6 and ncontact >= 10 and E0 > 0 and 0 < smin < DX,
             f"seed {seed}, gap {g0}: E = {E0:.6g}, {ncontact} contacts (smallest {smin:.4g}), {nloaded} of {nv} "
             f"vertices loaded; max |F + dE/dx| / max |F| = {err:.1e} over {'all ' if every else ''}{len(ids)} vertices")
    net = np.abs(F.sum(0)).max() / fmax
    tq = np.abs(np.cross(P, F).sum(0)).max() / (fmax * np.abs(P).max())
    ck.check(net < 1e-13 and tq < 1e-13, f"  net force {net:.1e}, net torque {tq:.1e} (relative)")
    # virial: units micro have nktv2p = 1; c_p = W / V for zero velocities
    W = np.einsum("ia,ib->ab", P, F)
    Wv = np.array([W[0, 0], W[1, 1], W[2, 2], W[0, 1], W[0, 2], W[1, 2]])
    cp = np.array([float(v) for v in row[6:12]]) * float(row[12])
    dev = np.abs(cp - Wv).max() / np.abs(Wv).max()
    ck.check(dev < 1e-10, f"  virial equals sum x (x) F within {dev:.1e} (relative)")

# no self-contact: a cell squashed to 0.1 of its thickness (faces ~0.1 um apart) feels nothing;
# two of them 0.1 um apart do
names, XA, XB, T = two_cells(a, seed=3, noise=0.0)
flat = []
for Y in (XA, XB):
    c = Y.mean(axis=0)
    Z = Y.copy()
    Z[:, 1] = c[1] + 0.1 * (Y[:, 1] - c[1])
    flat.append(Z)
flat[1][:, 1] -= gap(flat[0], flat[1], T) - 0.1
for name, Y in zip(names, flat):
    src = open(f"{a.workdir}/{name}").read().splitlines()
    i = src.index("Coords") + 2
    for k in range(len(Y)):
        src[i + k] = f"{k + 1} {Y[k][0]!r} {Y[k][1]!r} {Y[k][2]!r}"
    open(f"{a.workdir}/{name}", "w").write("\n".join(src) + "\n")
out = run_lammps(a.lmp, a.workdir, header(names[:1], *flat) + fix_lines(), "self")
d = read_dump(f"{a.workdir}/f.dump")
F = np.stack([d["fx"], d["fy"], d["fz"]], 1)
E = float(next(l for l in out.splitlines() if l.startswith("E0 ")).split()[1])
ck.check(E == 0.0 and np.abs(F).max() == 0.0, f"one flattened cell (faces ~0.1 um apart): energy {E}, "
         f"max |F| {np.abs(F).max()}: no self-contact")
out = run_lammps(a.lmp, a.workdir, header(names, *flat) + fix_lines(), "self2")
E = float(next(l for l in out.splitlines() if l.startswith("E0 ")).split()[1])
ck.check(E > 0.0, f"two such cells 0.1 um apart: energy {E:.4g} > 0")
ck.finish()
