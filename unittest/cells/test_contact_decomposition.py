"""fix bloodlb/contact: the same energy and forces on 1 and 2 ranks (processor grids 2x1x1,
1x2x1, 1x1x2) and with newton_bond off, to round-off, for two 162-vertex cells whose contact sits
at the lower corner of a tilted (xy) box: across the periodic x and z boundaries, the sheared y
boundary, and for every grid a rank boundary (the periodic one between the two ranks)."""
import numpy as np

from contacttest import DX, EPS, Checks, header, parse_args, read_dump, run_lammps, two_cells

a = parse_args()
ck = Checks()
names, XA, XB, T = two_cells(a, g0=0.06, seed=4)
BODY = f"""fix c mem bloodlb/contact strength {EPS} range {DX!r}
fix_modify c energy yes
run 0 post no
write_dump all custom f.dump id fx fy fz modify format float %.17g sort id
print "E0 $(f_c:%.17g) $(f_c[1]) $(f_c[2]:%.17g)"
"""


def run(name, np_=1, **kw):
    out = run_lammps(a.lmp, a.workdir, header(names, XA, XB, **kw) + BODY, name, np_=np_)
    d = read_dump(f"{a.workdir}/f.dump")
    E = [float(v) for v in next(l for l in out.splitlines() if l.startswith("E0 ")).split()[1:]]
    return np.stack([d["fx"], d["fy"], d["fz"]], 1), E


F0, E0 = run("one")
ck.check(E0[0] > 0 and E0[1] >= 10 and np.abs(F0).max() > 0,
         f"1 rank: E = {E0[0]:.6g}, {E0[1]:.0f} contacts, smallest separation {E0[2]:.4g}")
for tag, kw, np_ in (("newton_bond off", dict(newton="off"), 1), ("2 ranks 2x1x1", dict(procs="2 1 1"), 2),
                     ("2 ranks 1x2x1", dict(procs="1 2 1"), 2), ("2 ranks 1x1x2", dict(procs="1 1 2"), 2)):
    F, E = run(tag.replace(" ", "_"), np_=np_, **kw)
    dev = np.abs(F - F0).max() / np.abs(F0).max()
    dE = abs(E[0] - E0[0]) / E0[0]
    ck.check(dev < 1e-13 and dE < 1e-13 and E[1] == E0[1],
             f"{tag}: forces within {dev:.1e}, energy within {dE:.1e} of 1 rank (relative), {E[1]:.0f} contacts")
ck.finish()
