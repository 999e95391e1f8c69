"""fix bloodlb/contact: candidate lists kept between steps (keyword skin) give the energy of
lists made every step. Two 162-vertex cells in contact across the sheared y boundary of a tilted
box, with no LAMMPS re-neighbouring during the run (neigh_modify every 1000 check no), so only the
skin criterion (twice the largest displacement relative to the box's deformation since the lists
were made, plus what that deformation does to the listed pairs, beyond the skin) decides when
they are made again:
  move:  cell B moves onto A by 0.015 um a step (fix move), 40 steps, 0.6 um in all (six times
         the skin, 0.1 um): the lists must be made exactly when B has moved more than the skin
         relative to A since the last time, at the steps a numpy replay of the rule gives;
  shear: both cells still, the box sheared (fix deform xy erate, remap v) so that the image of A
         that B faces slides by 0.05 um a step along x, 2 um in all (eight times the skin, 0.25
         um): only ghost atoms move (the owned ones fall behind the box's deformation), so lists
         that watched owned atoms alone would never be made again (and B would keep A's old
         triangles). The few vertices of A on B's side of the
         boundary are sheared away from the rest of their cell with the box (the membrane is
         rigid, no integrator): 'lmax' allows the edges that stretches.
Each run with its skin against skin 0 (lists made every step) step by step: energy and number of
contacts, bit for bit; the move's end also against brute force (every vertex, every triangle).
On 1 rank and on 2 ranks split across the sheared boundary (1x2x1).
  reneigh: the lists kept across LAMMPS re-neighbourings (mapped by atom ID to the new local
         indices, points that came from another rank searched there): LAMMPS re-neighbours every
         step (neigh_modify every 1 check no), both cells drift by 0.02 um a step along x and z
         (across the periodic x and z boundaries and the ranks' boundaries of 2x1x1 and 1x1x2),
         B comes down onto A across the sheared y boundary (1x2x1's boundary) as in 'move', and
         the box is sheared. Skin 0.3 against skin 0, step by step: energy and contacts bit for
         bit, and every atom's force at every step bit for bit (a triangle lost or a corner at a wrong
         image in the mapping changes them), on 1 rank and 2x1x1, 1x2x1, 1x1x2; most
         re-neighbourings only mapped the lists, and on 2 ranks points were searched on arrival."""
import numpy as np

from bloodlb import thermo
from contacttest import DX, EPS, Checks, header, parse_args, run_lammps, two_cells
from morsetest import mesh_distance

a = parse_args()
ck = Checks()
G1, V, STEPS, SKIN = 0.05, 0.015, 40, 0.1
V_SHEAR, SKIN_SHEAR = 0.05, 0.25
names, XA, XB, T = two_cells(a, g0=G1, seed=11)
# B starts STEPS * V higher in y and comes down by exactly that
SHIFT = V * STEPS
start = XB + [0.0, SHIFT, 0.0]
with open(f"{a.workdir}/{names[1]}") as f:
    src = f.read().splitlines()
i0 = src.index("Coords") + 2
src[i0:i0 + len(XB)] = [f"{k + 1} {y[0]!r} {y[1]!r} {y[2]!r}" for k, y in enumerate(start)]
with open(f"{a.workdir}/cellB_skin.mol", "w") as f:
    f.write("\n".join(src) + "\n")

LY = 12.0    # the box of contacttest.BOX


W, V_RENEIGH, SKIN_RENEIGH = 0.02, 0.004, 0.3


def body(case, skin, name=""):
    neigh = "neigh_modify every 1000 delay 0 check no"
    lmax, dump = "", ""
    if case == "move":
        motion = f"fix mv B move linear 0.0 {-V!r} 0.0"
    elif case == "shear":
        motion = f"comm_modify cutoff 4.5\nfix sh all deform 1 xy erate {V_SHEAR / LY!r} remap v"
        lmax = " lmax 3.5"
    else:
        neigh = "neigh_modify every 1 delay 0 check no"
        motion = (f"group A molecule 1\nfix mva A move linear {W!r} 0.0 {W!r}\n"
                  f"fix mvb B move linear {W!r} {-V!r} {W!r}\n"
                  f"fix sh all deform 1 xy erate {V_RENEIGH / LY!r} remap v")
        lmax = " lmax 2.0"
        dump = (f"dump f all custom 1 {name}.forces id fx fy fz\n"
                f"dump_modify f sort id format float %.17g\n")
    return f"""group B molecule 2
{neigh}
timestep 1.0
{motion}
fix c mem bloodlb/contact strength {EPS} range {DX!r} skin {skin!r}{lmax}
{dump}thermo_style custom step f_c f_c[1] f_c[4] f_c[5] f_c[6] xy
thermo_modify format float %.17g
thermo 1
run {STEPS}
"""


def phi(s):
    return EPS * (np.exp(-s / DX) - np.exp(-DX / DX) * (1.0 + (DX - s) / DX))


def builds_of_rule():
    """the steps at which the skin rule makes the lists in the move case: B at n V below its
    start at step n, A still, lists made at setup (step 0) and whenever the displacements' range
    (B's relative to A's) exceeds SKIN"""
    last, made = 0, [0]
    for n in range(1, STEPS + 1):
        if (n - last) * V > SKIN:
            made.append(n)
            last = n
    return made


dA = mesh_distance(XA, XB, T)
dB = mesh_distance(XB, XA, T)
d = np.concatenate([dA[dA < DX], dB[dB < DX]])
E_ref, n_ref = phi(d).sum(), len(d)
rule = builds_of_rule()

for tag, procs, np_ in (("1 rank", "* * *", 1), ("2 ranks 1x2x1", "1 2 1", 2)):
    for case in ("move", "shear"):
        mols = [names[0], "cellB_skin.mol"] if case == "move" else names
        runs = {}
        sk = SKIN if case == "move" else SKIN_SHEAR
        for skin in (0.0, sk):
            script = header(mols, XA, start if case == "move" else XB, procs=procs) + body(case, skin)
            name = f"skin_{case}_{skin}_{np_}"
            out = run_lammps(a.lmp, a.workdir, script, name, np_=np_)
            runs[skin] = thermo(out)[-1]
            nre = next((int(l.split("=")[1]) for l in out.splitlines() if l.startswith("Neighbor list builds")), -1)
            ck.check(nre == 0, f"{tag} {case} skin {skin}: {nre} LAMMPS re-neighbourings in the run")
        r0, r1 = runs[0.0], runs[sk]
        E0, E1 = r0["f_c"], r1["f_c"]
        scale = max(np.abs(E0).max(), 1e-300)
        dev = np.abs(E1 - E0).max() / scale
        ck.check(len(E0) == STEPS + 1 and dev == 0.0 and np.array_equal(r0["f_c[1]"], r1["f_c[1]"]),
                 f"{tag} {case}: energy with skin {sk} within {dev:.1e} (relative) of skin 0 at each of "
                 f"{len(E0)} steps, contacts {r1['f_c[1]'][0]:.0f} -> {r1['f_c[1]'][-1]:.0f} equal at every step")
        # the move starts out of range; the slide keeps the discs facing each other (about 5%)
        ck.check(E0.max() > 0 and np.ptp(E0) > (0.5 if case == "move" else 0.01) * E0.max(),
                 f"{tag} {case}: the energy changes during the run ({E0.min():.4g} to {E0.max():.4g})")
        b0, b1 = int(r0["f_c[4]"][-1]), int(r1["f_c[4]"][-1])
        # fix deform moves the box at the end of a step: step 1 sees the set-up's geometry
        ck.check(b0 == STEPS + (case == "move"),
                 f"{tag} {case}: skin 0 made the lists {b0} times in {STEPS} steps + setup")
        if case == "move":
            made = np.flatnonzero(np.diff(np.concatenate([[0], r1["f_c[4]"]])) > 0)
            ck.check(b1 == len(rule) and list(made) == rule,
                     f"{tag} move: skin {SKIN} made the lists {b1} times, at steps {list(made)}; "
                     f"the rule gives {rule}")
            ck.check(abs(E1[-1] - E_ref) <= 1e-10 * E_ref and r1["f_c[1]"][-1] == n_ref,
                     f"{tag} move: energy at the end {E1[-1]:.12g} ({r1['f_c[1]'][-1]:.0f} contacts), "
                     f"brute force {E_ref:.12g} ({n_ref})")
        else:
            xy = next(v for k, v in r1.items() if k.lower() == "xy")
            slide = xy[-1] - xy[0]
            ck.check(3 <= b1 <= STEPS // 2,
                     f"{tag} shear: skin {sk} made the lists {b1} times while the image slid "
                     f"{slide:.3f} um (ghosts only)")
# kept across re-neighbourings: the same run with skin 0 and SKIN_RENEIGH, bit for bit
for tag, procs, np_ in (("1 rank", "* * *", 1), ("2 ranks 2x1x1", "2 1 1", 2), ("2 ranks 1x2x1", "1 2 1", 2),
                        ("2 ranks 1x1x2", "1 1 2", 2)):
    runs, forces, nre = {}, {}, {}
    for skin in (0.0, SKIN_RENEIGH):
        name = f"skin_reneigh_{skin}_{procs.replace(' ', '').replace('*', 'a')}"
        script = header(["cellA.mol", "cellB_skin.mol"], XA, start, procs=procs) + body("reneigh", skin, name)
        out = run_lammps(a.lmp, a.workdir, script, name, np_=np_)
        runs[skin] = thermo(out)[-1]
        nre[skin] = next((int(l.split("=")[1]) for l in out.splitlines() if l.startswith("Neighbor list builds")), -1)
        with open(f"{a.workdir}/{name}.forces") as f:
            forces[skin] = f.read()
    r0, r1 = runs[0.0], runs[SKIN_RENEIGH]
    same = all(np.array_equal(r0[k], r1[k]) for k in ("f_c", "f_c[1]"))
    ck.check(len(r0["f_c"]) == STEPS + 1 and same and r0["f_c"].max() > 0 and np.ptp(r0["f_c"]) > 0.5 * r0["f_c"].max(),
             f"{tag} reneigh: energy ({r0['f_c'].min():.4g} to {r0['f_c'].max():.4g}) and contacts "
             f"({r1['f_c[1]'][0]:.0f} -> {r1['f_c[1]'][-1]:.0f}) with skin {SKIN_RENEIGH} equal to skin 0 bit for bit "
             f"at each of {len(r0['f_c'])} steps")
    nf = forces[0.0].count("ITEM: ATOMS")
    ck.check(forces[0.0] == forces[SKIN_RENEIGH] and nf == STEPS + 1,
             f"{tag} reneigh: every atom's force at each of {nf} steps equal bit for bit")
    b1, m1, arr = int(r1["f_c[4]"][-1]), int(r1["f_c[5]"][-1]), int(r1["f_c[6]"][-1])
    ck.check(nre[0.0] == STEPS and nre[SKIN_RENEIGH] == STEPS and b1 + m1 >= STEPS and m1 >= STEPS // 2 and
             b1 < STEPS // 2 and (arr > 0 or np_ == 1),
             f"{tag} reneigh: {nre[SKIN_RENEIGH]} re-neighbourings; the lists made {b1} times, mapped {m1} times; "
             f"{arr} points searched on arrival from another rank")
ck.finish()
