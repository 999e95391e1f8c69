"""Shared helpers for the membrane-style test drivers (bond wlc/pow, angle bloodlb/area,
dihedral bloodlb/bending, fix bloodlb/cell, atom_style bloodlb/membrane): build an RBC mesh
with the mesh tool, write the LAMMPS input for one cell, run LAMMPS, read its output."""
import os
import subprocess

import numpy as np

import bloodlb
from bloodlb import Checks, run_lammps, thermo  # noqa: F401  (the drivers take them from here)

# Healthy cell in units micro (potentials/rbc_healthy.micro has the sources)
HEALTHY = dict(mu0=6.3e-3, temp=310.0, x0=0.4545, m=2.0, kd=6.3e-3, kc=2.4e-4,
               ka=0.3087, kv=0.315)


def parse_args():
    return bloodlb.parse_args(("--rbc-mesh", "the mesh tool (build/rbc_mesh)"))


def make_mesh(a, n=4, name="rbc"):
    """Generate the cell with the mesh tool: returns (molecule file name, rest values dict)."""
    mol = f"{name}{n}.mol"
    subprocess.run([a.rbc_mesh, "--n", str(n), "--out", os.path.join(a.workdir, mol)],
                   check=True, stdout=subprocess.PIPE)
    rest = {}
    sec = None
    with open(os.path.join(a.workdir, mol[:-4] + ".rest")) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "#":
                if "total_area" in w:
                    rest["area"] = float(w[w.index("total_area") + 1])
                    rest["volume"] = float(w[w.index("total_volume") + 1])
                continue
            if len(w) == 2 and w[0] in ("bonds", "angles", "dihedrals"):
                sec = w[0]
                rest[sec] = []
            else:
                rest[sec].append(float(w[1]))
    return mol, {k: np.array(v) if isinstance(v, list) else v for k, v in rest.items()}


def cell_input(mol, terms=("bond", "area", "bend", "cell"), newton="on", tilt=0.0,
               center=(0.0, 0.0, 0.0), rot=(0, 0, 0, 1), p=HEALTHY, half=10.0,
               cellopts=None, mass=0.5):
    """One cell from the molecule file in a periodic box [-half, half]^3 (xy tilt `tilt`),
    with the chosen terms on (the others zero). Ends before any run."""
    q = " ".join(str(v) for v in rot)    # angle (degrees) and axis
    s = f"""units micro
atom_style bloodlb/membrane
boundary p p p
newton on {newton}
region box prism {-half} {half} {-half} {half} {-half} {half} {tilt} 0 0
create_box 1 box bond/types 1 angle/types 1 dihedral/types 1 extra/bond/per/atom 10 &
  extra/angle/per/atom 10 extra/dihedral/per/atom 24 extra/special/per/atom 60
molecule rbc {mol}
create_atoms 0 single {center[0]} {center[1]} {center[2]} mol rbc 4321 rotate {q} remap yes units box
mass 1 {mass}
special_bonds lj/coul 0 1 1
comm_modify cutoff 4.0
atom_modify sort 0 0.0
"""
    if "bond" in terms:
        s += f"bond_style wlc/pow\nbond_coeff 1 mu0 {p['mu0']} temp {p['temp']} x0 {p['x0']} m {p['m']}\n"
    else:
        s += "bond_style zero\nbond_coeff *\n"
    if "area" in terms:
        s += f"angle_style bloodlb/area\nangle_coeff 1 kd {p['kd']}\n"
    else:
        s += "angle_style zero\nangle_coeff *\n"
    if "bend" in terms:
        s += f"dihedral_style bloodlb/bending\ndihedral_coeff 1 kc {p['kc']}\n"
    else:
        s += "dihedral_style zero\ndihedral_coeff *\n"
    if "cell" in terms or "cellarea" in terms or "cellvolume" in terms:
        ka = p["ka"] if ("cell" in terms or "cellarea" in terms) else 0.0
        kv = p["kv"] if ("cell" in terms or "cellvolume" in terms) else 0.0
        s += f"fix cell all bloodlb/cell {cellopts or f'ka {ka} kv {kv}'}\nfix_modify cell energy yes\n"
    s += "thermo_modify norm no\n"
    return s


# (single-snapshot dumps here: the last snapshot is the only one)
read_dump = bloodlb.dump_columns


def deformed_run(a, s, name, nproc, thermo_keys, during=""):
    """The decomposition tests' run of input s (a cell_input): every vertex displaced at random,
    `run 0` with thermo_keys (LAMMPS keywords), the forces dumped; then 400 damped steps from a
    small random velocity (`during`: more commands for them, e.g. a fix deform) and the unwrapped
    positions dumped. Returns dict(t0, t1: the two runs' thermo, F, X: forces and positions by ID)."""
    s += ("displace_atoms all random 0.08 0.08 0.08 11 units box\n"
          f"thermo_style custom step {thermo_keys}\n"
          "thermo_modify format float %.17g\nrun 0\n"
          f"write_dump all custom f.{name}.dump id fx fy fz modify sort id format float %.17g\n"
          f"velocity all create 1e-3 5 loop geom\nfix nve all nve\nfix damp all viscous 0.1\n{during}"
          "timestep 0.25\nthermo 100\nrun 400\n"
          f"write_dump all custom x.{name}.dump id xu yu zu modify sort id format float %.17g\n")
    if nproc == 2:
        s = s.replace("boundary p p p", "boundary p p p\nprocessors 1 2 1")
    out = run_lammps(a.lmp, a.workdir, s, name, np_=nproc)
    t = thermo(out)
    d0 = read_dump(f"{a.workdir}/f.{name}.dump")
    d1 = read_dump(f"{a.workdir}/x.{name}.dump")
    return dict(t0=t[0], t1=t[1], F=np.stack([d0[c] for c in ("fx", "fy", "fz")], 1),
                X=np.stack([d1[c] for c in ("xu", "yu", "zu")], 1))


def energies(output, key="E="):
    """Values printed by `print "E= $(pe:%.17g)"` lines, in order."""
    return [float(l.split()[1]) for l in output.splitlines() if l.startswith(key)]


def molecule_counts(path):
    """The header counts of a LAMMPS molecule file: {'atoms': n, 'bonds': n, ...}."""
    n = {}
    for line in open(path):
        w = line.split()
        if len(w) == 2 and w[1] in ("atoms", "bonds", "angles", "dihedrals"):
            n[w[1]] = int(w[0])
    return n


def stretch_rows(output):
    """The STRETCH lines of examples/rbc_stretch/in.rbc_stretch ("STRETCH key value key value
    ...") as a list of dicts, one per force."""
    rows = []
    for line in output.splitlines():
        if line.startswith("STRETCH"):
            w = line.split()
            rows.append({w[k]: float(w[k + 1]) for k in range(1, len(w) - 1, 2)})
    return rows


def mills_data():
    """Mills et al. 2004 (the copy kept with examples/rbc_stretch): rows of force, D_T mean, min,
    max, D_A mean, min, max, as in the file's columns."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples",
                        "rbc_stretch", "mills2004-rbc-stretching.csv")
    return np.loadtxt([l for l in open(path) if not l.startswith("#")][1:], delimiter=",")
