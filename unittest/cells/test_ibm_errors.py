"""fix bloodlb/ibm: every bad argument and every instability ends the run with one LAMMPS ERROR
line (error->all: 'ERROR:', the same on every rank) naming what is wrong.

Instabilities are provoked, on 2 ranks: a large force on one vertex (its fluid velocity then
moves it more than maxmove dx in the next step), an infinite force (fix addforce with an
overflowing variable), a timestep too large for the shear rate, and a small maxmove. (A NaN
position set before a run is caught by LAMMPS itself, "Non-numeric atom coords", at setup; in a
run the vertices move only by this fix, whose non-finite velocities are caught first.) Each message names the cell (molecule ID), the vertex (atom ID) and the step.
"""
from mbtest import HEALTHY, Checks, cell_input, make_mesh, parse_args

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4, name="ico")
p = {k: (v * 20.0 if k in ("mu0", "kd", "kc", "ka", "kv") else v) for k, v in HEALTHY.items()}


def base(procs="1 1 1", dt=0.0889):
    s = cell_input(mol, p=p, half=9.6, center=(0.3, 0.1, 0.2), mass=1.0)
    s = s.replace("boundary p p p", f"boundary p p p\nprocessors {procs}")
    return s + f"timestep {dt}\nfix fl all bloodlb/fluid dx 0.8 viscosity 1.2 density 1.0 init couette\n"


IBM = "fix ibm all bloodlb/ibm "
cases = [
    ("no_fluid", IBM + "maxmove 0.2\n", "Fix bloodlb/ibm: missing 'fluid <fix-ID>'"),
    ("value_missing", IBM + "fluid\n", "'fluid' expects 1 value, got nothing"),
    ("maxmove_zero", IBM + "fluid fl maxmove 0\n", "'maxmove' expects a number in (0, 1] (as a fraction of the lattice spacing), got '0'"),
    ("maxmove_big", IBM + "fluid fl maxmove 1.5\n", "'maxmove' expects a number in (0, 1]"),
    ("maxmove_text", IBM + "fluid fl maxmove small\n", "'maxmove' expects a number in (0, 1]"),
    ("unknown_keyword", IBM + "fluid fl colour red\n", "unknown keyword 'colour' (expected fluid, maxmove, stencil, every or drag)"),
    ("drag_zero", IBM + "fluid fl drag 0\n", "'drag' expects"),
    ("drag_word", IBM + "fluid fl drag fast\n", "got 'fast'"),
    ("fluid_missing", IBM + "fluid nope\nrun 1\n", "fluid fix 'nope' does not exist"),
    ("fluid_wrong_style", IBM + "fluid cell\nrun 1\n", "fix 'cell' is a bloodlb/cell, not a bloodlb/fluid"),
    ("second_integrator", IBM + "fluid fl\nfix nve all nve\nrun 1\n",
     "fix nve (nve) also integrates atoms of group all"),
    ("remap_x", IBM + "fluid fl\nfix shear all deform 1 xy erate 0.02 remap x\nrun 1\n",
     "fix shear (deform) must use 'remap v'"),
    ("stencil_value", IBM + "fluid fl stencil peskin\n", "'stencil' expects 2, 3, 4 or cos, got 'peskin'"),
    ("every_zero", IBM + "fluid fl every 0\n", "'every' expects a positive integer"),
    ("every_real", IBM + "fluid fl every 2.5\n", "'every' expects a positive integer"),
    ("every_two_schedules", "group a id <= 10\ngroup b id > 10\nfix ibm a bloodlb/ibm fluid fl every 5\n"
     "fix ibm2 b bloodlb/ibm fluid fl every 4\nrun 1\n",
     "hold the membrane forces with different 'every' (5 and 4)"),
]
for name, body, expect in cases:
    ck.error(a.lmp, a.workdir, base() + body, name, expect)
# drag auto takes the friction from the bonds' rest lengths: point particles have none
ck.error(a.lmp, a.workdir, "units micro\natom_style atomic\nregion box block 0 8 0 8 0 8\ncreate_box 1 box\n"
         "create_atoms 1 single 4 4 4\nmass 1 1.0\ntimestep 0.01\n"
         "fix fl all bloodlb/fluid dx 0.5 viscosity 1.2 density 1.0\n" + IBM + "fluid fl drag auto\nrun 1\n",
         "drag_auto_no_bonds", "drag auto takes each vertex's friction from its bonds' rest lengths")

# instabilities, on 2 ranks split along y (the cell lies across the split)
unstable = [
    ("big_force", base("1 2 1") + IBM + "fluid fl\ngroup one id 5\nfix push one addforce 1.0e3 0 0\nrun 50\n",
     ["vertex 5 of cell 1 would move", "lattice spacings in one step at step 2 (maxmove 0.1)", "timestep"]),
    ("inf_force", base("1 2 1") + IBM + "fluid fl\ngroup one id 7\nvariable big equal 1e308*1e308\n"
     "fix push one addforce v_big 0 0\nrun 50\n",
     ["vertex 7 of cell 1 has a non-finite force (inf, ", "at step 1", "timestep"]),
    ("large_timestep", base("1 2 1", dt=0.5) + IBM + "fluid fl\nfix shear all deform 1 xy erate 0.05 remap v\nrun 5\n",
     ["of cell 1 would move", "at step 1 (maxmove 0.1)", "smaller timestep"]),
    ("maxmove", base("1 2 1") + IBM + "fluid fl maxmove 0.001\nfix shear all deform 1 xy erate 0.02 remap v\nrun 5\n",
     ["of cell 1 would move", "at step 1 (maxmove 0.001)"]),
]
for name, script, expects in unstable:
    line = ck.error(a.lmp, a.workdir, script, name, expects[0], np_=2)
    ck.check(line is not None and line.startswith("ERROR: ") and all(e in line for e in expects),
             f"{name}: one collective ERROR with {expects}")
ck.finish()
