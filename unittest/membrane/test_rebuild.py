"""The membrane styles and fix bloodlb/cell keep per-list values (rest lengths and WLC/POW
parameters, rest areas, cos/sin of the rest angles, the triangles' local indices) from one
neighbour-list build to the next. The contract: a trajectory does not depend on when the lists
are rebuilt. A perturbed cell relaxing under every term (fix nve) is run twice, once with the
lists rebuilt and the atoms re-sorted in memory every step (every local index changes, so a
value kept past a rebuild would belong to another bond, triangle or dihedral), once with no
rebuild at all; final positions and energies must agree to round-off. The cell drifts 6 um
(12 sort bins) meanwhile, so the sorted order does change; on 1 rank and on 2 ranks with the
cell across the rank boundary (atoms migrate at the rebuilds too)."""
import numpy as np

from mbtest import Checks, cell_input, make_mesh, parse_args, read_dump, run_lammps, thermo

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4)
for nproc in (1, 2):
    final = {}
    for mode in ("every", "never"):
        s = cell_input(mol, center=(0.0, 0.0, 0.0), rot=(25, 1, 2, 0))
        if nproc == 2:
            s = s.replace("boundary p p p", "boundary p p p\nprocessors 2 1 1")
        if mode == "every":
            s = s.replace("atom_modify sort 0 0.0", "atom_modify sort 1 0.5")
            neigh = "neigh_modify every 1 delay 0 check no"
        else:
            neigh = "neigh_modify every 100000 delay 0 check no"
        s += f"""{neigh}
displace_atoms all random 0.05 0.05 0.05 5 units box
velocity all set 0.01 0.004 0.0 units box
fix nve all nve
timestep 2.0
thermo_style custom step pe ebond eangle edihed f_cell
thermo_modify format float %.17g
thermo 300
run 300
write_dump all custom end.dump id x y z modify sort id format float %.17g
"""
        out = run_lammps(a.lmp, a.workdir, s, f"rebuild_{mode}_np{nproc}", np_=nproc)
        t = thermo(out)[-1]
        d = read_dump(f"{a.workdir}/end.dump")
        builds = [int(l.split("=")[1]) for l in out.splitlines() if l.startswith("Neighbor list builds")]
        ck.check(builds[-1] == (300 if mode == "every" else 0),
                 f"{nproc} rank(s), {mode}: {builds[-1]} list builds in 300 steps")
        final[mode] = (np.stack([d[c] for c in ("x", "y", "z")], axis=1), t)
    (xa, ta), (xb, tb) = final["every"], final["never"]
    dx = np.abs(xa - xb).max()
    de = max(abs(ta[k][-1] / tb[k][-1] - 1) for k in ("PotEng", "E_bond", "E_angle", "E_dihed", "f_cell"))
    # (the bond energy has a large constant part: the perturbation shows in the other terms)
    change = abs(ta["E_angle"][-1] / ta["E_angle"][0] - 1)
    ck.check(change > 0.1, f"{nproc} rank(s): the cell moves (local-area energy changed by {change:.2f} of its start)")
    ck.check(dx < 1e-9 and de < 1e-9,
             f"{nproc} rank(s): lists rebuilt and atoms re-sorted every step vs never: positions "
             f"{dx:.1e} um apart, energies {de:.1e} relative (1e-9)")
ck.finish()
