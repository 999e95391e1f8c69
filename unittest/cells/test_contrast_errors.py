"""fix bloodlb/contrast: bad set-ups end the run with one LAMMPS ERROR line naming what is wrong,
on every rank at once; and the leak check can fail: `debug_leak N` flags one node outside every
cell at step N, and the check of that step must stop the run naming the step and the node, on 1
and on 2 ranks (the node lies on rank 0, the error comes from all). (The argument lists are
fuzzed in fuzz.args.)"""
from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args, run_lammps, thermo

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4, name="ico")
p = {k: (v * 20.0 if k in ("mu0", "kd", "kc", "ka", "kv") else v) for k, v in HEALTHY.items()}


def base(procs="1 1 1"):
    s = cell_input(mol, p=p, half=9.6, center=(0.3, 0.1, 0.2), mass=1.0)
    s = s.replace("boundary p p p", f"boundary p p p\nprocessors {procs}")
    return s + "timestep 0.0889\nfix fl all bloodlb/fluid dx 0.8 viscosity 1.2 density 1.0 init couette\n"


CT = "fix ct all bloodlb/contrast "
cases = [
    ("no_fluid", CT + "lambda 5\n", "Fix bloodlb/contrast: missing 'fluid <fix-ID>'"),
    ("no_lambda", CT + "fluid fl\n", "Fix bloodlb/contrast: missing 'lambda <ratio>'"),
    ("lambda_zero", CT + "fluid fl lambda 0\n", "'lambda' expects a positive number"),
    ("fluid_missing", CT + "fluid nope lambda 5\nrun 1\n", "fluid fix 'nope' does not exist"),
    ("fluid_wrong_style", CT + "fluid cell lambda 5\nrun 1\n", "fix 'cell' is a bloodlb/cell, not a bloodlb/fluid"),
    ("two_on_one_fluid", CT + "fluid fl lambda 5\nfix ct2 all bloodlb/contrast fluid fl lambda 2\nrun 1\n",
     "one fix bloodlb/contrast per fluid"),
    # a hole in the mesh: the angles (triangles) of the vertices near the rim point +x turned off
    ("open_mesh", "region hole sphere 4.2 0.1 0.2 1.2 units box\ngroup hole region hole\n"
     "delete_bonds hole angle 1\n" + CT + "fluid fl lambda 5\nrun 1\n",
     "the mesh of cell 1 is not closed: edge"),
]
for name, body, expect in cases:
    ck.error(a.lmp, a.workdir, base() + body, name, expect)

no_mol = """units lj
atom_style atomic
region box block 0 4 0 4 0 4
create_box 1 box
mass 1 1.0
fix fl all bloodlb/fluid dx 1.0 tau 1.0
fix ct all bloodlb/contrast fluid fl lambda 5
"""
ck.error(a.lmp, a.workdir, no_mol, "no_molecules", "needs molecule IDs")

for procs, n in (("1 1 1", 1), ("1 2 1", 2)):
    s = base(procs) + CT + "fluid fl lambda 5 check 1 debug_leak 3\nfix ibm all bloodlb/ibm fluid fl\nrun 10\n"
    line = ck.error(a.lmp, a.workdir, s, f"debug_leak_np{n}", "leak check failed at step 3: 1 node(s) flagged", np_=n)
    ck.check(line is not None and "first: node 0 0 0" in line,
             f"{n} rank(s): the failing check names the node (rank 0's first outside node, global 0 0 0)")
# without debug_leak the same run passes every check (the control of the case above)
o = run_lammps(a.lmp, a.workdir, base("1 2 1") + CT + "fluid fl lambda 5 check 1\nfix ibm all bloodlb/ibm fluid fl\n"
               "thermo_style custom step f_ct[3]\nrun 10\n", "control", np_=2)
ck.check(thermo(o)[-1]["f_ct[3]"][-1] == 11, "control: 11 checks pass without debug_leak")
ck.finish()
