"""The per-element references survive write_restart/read_restart and write_data/read_data:
after a cell has deformed and drifted across the periodic boundaries, the reference positions
x0 (and all coefficients, 'theta0 sphere' too) read back give the same energies and forces, and
the data file's Atoms lines carry x0 after the coordinates."""
import numpy as np

from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args, read_dump, run_lammps, thermo

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4)
TH = ("thermo_style custom step pe ebond eangle edihed f_cell\nthermo_modify norm no format float %.17g\n")
FIX = f"fix cell all bloodlb/cell ka {HEALTHY['ka']} kv {HEALTHY['kv']}\nfix_modify cell energy yes\n"
DUMP = "write_dump all custom f.{}.dump id fx fy fz modify sort id format float %.17g\n"

def round_trip(mode, coeff=""):
    """Write a strained cell (dihedral_coeff ... coeff), read it back from the restart and the data
    file: energies and forces must be the same."""
    s = cell_input(mol, tilt=2.0, center=(8.5, 0.0, 0.0)).replace(
        f"dihedral_coeff 1 kc {HEALTHY['kc']}", f"dihedral_coeff 1 kc {HEALTHY['kc']}{coeff}")
    s += ("displace_atoms all random 0.05 0.05 0.05 9 units box\nvelocity all set 0.02 0.01 0 units box\n"
          "fix nve all nve\ntimestep 0.25\nrun 400\nunfix nve\n" + TH + "run 0\n" + DUMP.format("before") +
          "write_restart cell.restart\nwrite_data cell.data\n")
    out = run_lammps(a.lmp, a.workdir, s, f"write{mode}")
    before = thermo(out)[-1]
    F0 = read_dump(f"{a.workdir}/f.before.dump")
    cases = {"restart": HEAD + "read_restart cell.restart\n" + AFTER + DUMP.format("restart"),
             "data": HEAD + "bond_style wlc/pow\nangle_style bloodlb/area\ndihedral_style bloodlb/bending\n"
                     "read_data cell.data\n" + AFTER + DUMP.format("data")}
    for name, s in cases.items():
        t = thermo(run_lammps(a.lmp, a.workdir, s, f"read_{name}{mode}"))[-1]
        F = read_dump(f"{a.workdir}/f.{name}.dump")
        de = max(abs(t[k][0] - before[k][0]) / abs(before[k][0]) for k in ("PotEng", "E_bond", "E_angle", "E_dihed", "f_cell"))
        df = max(np.abs(F[c] - F0[c]).max() for c in ("fx", "fy", "fz")) / np.abs(F0["fx"]).max()
        ck.check(de < 1e-10 and df < 1e-10,    # round-off: atoms come back in another order
                 f"{name}{mode}: energies (local area {t['E_angle'][0]:.3e}, bending {t['E_dihed'][0]:.3e}, "
                 f"cell {t['f_cell'][0]:.3e}) to {de:.1e}, forces to {df:.1e}")
    ck.check(min(before[k][0] for k in ("E_angle", "E_dihed", "f_cell")) > 1e-6,
             f"{mode.strip('_') or 'per-edge theta0'}: the written cell is strained (the references are not its current shape)")


HEAD = "units micro\natom_style bloodlb/membrane\n"
AFTER = "special_bonds lj/coul 0 1 1\ncomm_modify cutoff 4.0\n" + FIX + TH + "run 0\n"
round_trip("_sphere", " theta0 sphere")
ck.check("theta0 sphere" in open(f"{a.workdir}/cell.data").read(), "the data file keeps 'theta0 sphere'")
round_trip("")    # last: the Atoms section below is this file's

# Atoms section: id mol type q x y z x0 y0 z0 ix iy iz, with x0 the (unwrapped) rest shape
lines = open(f"{a.workdir}/cell.data").read().splitlines()
i = next(k for k, l in enumerate(lines) if l.startswith("Atoms"))
rows = []
for l in lines[i + 2:]:
    if not l.strip():
        break
    rows.append([float(v) for v in l.split()])
rows = np.array(rows)
ck.check(rows.shape[1] == 13 and "bloodlb/membrane" in lines[i], f"Atoms lines have {rows.shape[1]} columns "
         f"({lines[i]!r})")
x0 = rows[np.argsort(rows[:, 0]), 7:10]
molx = np.array([[float(v) for v in l.split()[1:4]] for l in open(f"{a.workdir}/{mol}").read().split("Coords")[1].split("Types")[0].strip().splitlines()])
d0 = np.linalg.norm(x0[:, None, :] - x0[None, :, :], axis=2)
dm = np.linalg.norm(molx[:, None, :] - molx[None, :, :], axis=2)
ck.check(np.abs(d0 - dm).max() < 1e-9, f"x0 is the molecule file's rest shape (all pair distances to "
         f"{np.abs(d0 - dm).max():.1e})")
ck.finish()
